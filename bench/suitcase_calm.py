"""How `careful_until_rocked`'s pace and calm threshold trade small gains against falls, block by block.

    python bench/suitcase_calm.py [--env SuitcaseSpeedRealistic-v0] [--blocks validation test train]
                                  [--rules 1.1:0.3 1.1:1.0 1.1:1.5 1.3:2.0]

`careful_until_rocked` (trailer_gym.rl.baselines.CarefulUntilRocked) walks at ``target`` (1.1 m/s) until the
bump is behind and the case calm, |omega_x| below ``calm`` (0.3 rad/s, careful_then_fast's value), then at the
top speed. The residual over it with ``residual_from_rocked`` corrects only between the rocking and that latch,
and its policies mostly speed up there; ``careful_until_rocked_tuned`` is the rule with both numbers tuned on
training seeds 0-31 (1.3 m/s and 2 rad/s on SuitcaseSpeedRealistic-v0). This prints, per ``PACE:CALM`` rule,
its mean return, its falls and how often it beats the registered rule on each block's episodes: the
validation and test blocks' 100, and 256 training episodes (seeds 100-355, outside the tuning seeds 0-31)
(docs/benchmark.md#suitcasespeedrealistic-v0).
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import trailer_gym  # noqa: F401
from trailer_gym.rl.baselines import CarefulUntilRocked
from trailer_gym.rl.evaluation import rollout
from trailer_gym.rl.protocol import BLOCKS

BLOCK_SEEDS = {"validation": BLOCKS["validation"], "test": BLOCKS["test"], "train": range(100, 356)}


def rule(text: str) -> tuple[float, float]:
    """argparse type: ``PACE:CALM`` [m/s, rad/s], both > 0."""
    try:
        pace, calm = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected PACE:CALM, e.g. 1.1:0.3, got {text!r}") from None
    if not (pace > 0 and calm > 0):
        raise argparse.ArgumentTypeError(f"PACE and CALM must be > 0, got {text!r}")
    return pace, calm


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="SuitcaseSpeedRealistic-v0", choices=["SuitcaseSpeed-v0",
                                                                               "SuitcaseSpeedRealistic-v0"])
    parser.add_argument("--blocks", nargs="+", choices=sorted(BLOCK_SEEDS), default=["validation", "test", "train"])
    parser.add_argument("--rules", type=rule, nargs="+", default=[(1.1, 0.3), (1.1, 1.0), (1.1, 1.5), (1.3, 2.0)])
    args = parser.parse_args(argv)
    env_id = f"trailer_gym/{args.env}"
    task = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point").task  # the rule reads its config
    for block in args.blocks:
        seeds = list(BLOCK_SEEDS[block])
        registered, _ = rollout(env_id, "careful_until_rocked", seeds)
        print(f"{env_id}, {block} block ({seeds[0]}-{seeds[-1]}): careful_until_rocked (1.1 m/s, calm 0.3 rad/s) "
              f"mean {registered.returns.mean():.2f}, {int(registered.failed.sum())} falls")
        for pace, calm in args.rules:
            ro, _ = rollout(env_id, "", seeds, controller=CarefulUntilRocked(task, pace, calm))
            gain = ro.returns - registered.returns
            print(f"  pace {pace:4.2f} m/s, calm {calm:5.2f} rad/s: mean {ro.returns.mean():7.2f}  falls "
                  f"{int(ro.failed.sum()):3d}  wins {int((gain > 0).sum()):3d}  losses {int((gain < 0).sum()):3d}  "
                  f"ties {int((gain == 0).sum()):3d}")


if __name__ == "__main__":
    main()
