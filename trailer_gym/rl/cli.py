"""The training side's command-line entry points: ``train.py`` / ``trailer-gym-train``,
``evaluate.py`` / ``trailer-gym-evaluate`` and ``trailer-gym-report`` (pyproject.toml's
``[project.scripts]``). Each returns an exit status, never the value its ``main`` returns for
callers in Python (a console script passes the return value to ``sys.exit``)."""

from __future__ import annotations

import sys


def train(argv: list[str] | None = None) -> int:
    """One training run (``trailer_gym.rl.training``); with ``--sweep`` a Ray Tune sweep
    (``trailer_gym.scale.sweep``, docs/scale.md), with ``--demo`` the end-to-end demo
    (``trailer_gym.rl.demo``, its own options)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if "--sweep" in argv:
        from trailer_gym.scale.sweep import main as sweep_main

        return sweep_main(argv)
    if "--demo" in argv:
        from trailer_gym.rl.demo import main as demo_main

        demo_main([a for a in argv if a != "--demo"])
        return 0
    from trailer_gym.rl.training import main as train_main

    train_main(argv)  # exits with INTERRUPTED_EXIT itself after a SIGINT
    return 0


def evaluate(argv: list[str] | None = None) -> int:
    """Models and baselines on the same held-out episodes (``trailer_gym.rl.evaluation``)."""
    from trailer_gym.rl.evaluation import main as evaluate_main

    evaluate_main(argv)
    return 0


def report(argv: list[str] | None = None) -> int:
    """The benchmark report from the committed summaries (``trailer_gym.rl.report``)."""
    from trailer_gym.rl.report import main as report_main

    report_main(argv)
    return 0
