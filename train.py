#!/usr/bin/env python
"""Train an agent on a trailer_gym env: ``python train.py --env TrailerSpeed-v0 --algo ppo [--timesteps N]``.

Thin entry point (also installed as ``trailer-gym-train``): ``trailer_gym.rl.cli.train``, which runs
``trailer_gym/rl/training.py`` (``python train.py --help``), ``--demo`` the end-to-end demo of
``trailer_gym/rl/demo.py`` and ``--sweep`` the Ray Tune sweep of ``trailer_gym/scale/sweep.py``.
"""

import sys

from trailer_gym.rl.cli import train

if __name__ == "__main__":
    sys.exit(train())
