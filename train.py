#!/usr/bin/env python
"""Train an agent on a trailer_gym env: ``python train.py --env TrailerSpeed-v0 --algo ppo [--timesteps N]``.

Thin entry point; the logic is in ``agents/training.py`` (``python train.py --help``).
``python train.py --demo`` runs the end-to-end demo of ``agents/demo.py``.
"""

from agents.training import main

if __name__ == "__main__":
    main()
