#!/usr/bin/env python
"""Evaluate models and baselines on the same held-out episodes:

    python evaluate.py --env TrailerSpeed-v0 --model runs/RUN none brake --episodes 32 --seed 20000

Thin entry point; the logic is in ``trailer_gym/rl/evaluation.py`` (``python evaluate.py --help``).
"""

from trailer_gym.rl.evaluation import main

if __name__ == "__main__":
    main()
