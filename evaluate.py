#!/usr/bin/env python
"""Evaluate models and baselines on the same held-out episodes (the test block, ``protocol.TEST_SEEDS``):

    python evaluate.py --env TrailerSpeed-v0 --model runs/RUN none brake --episodes 32

Thin entry point (also installed as ``trailer-gym-evaluate``); the logic is in
``trailer_gym/rl/evaluation.py`` (``python evaluate.py --help``).
"""

import sys

from trailer_gym.rl.cli import evaluate

if __name__ == "__main__":
    sys.exit(evaluate())
