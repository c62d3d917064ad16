"""Is the gated residual's gain a rule's? `careful_until_rocked` with a looser calm threshold.

    python bench/suitcase_calm.py [--blocks validation test] [--calms 0.3 0.6 1.0 2.0 1e9]

`careful_until_rocked` (trailer_gym.rl.baselines.CarefulUntilRocked) speeds up once a felt bump has calmed:
|omega_x| below ``calm`` (0.3 rad/s, careful_then_fast's value). The residual over it with
``residual_from_rocked`` corrects only between the rocking and that latch, and its policies mostly speed up
there. This prints, per ``calm``, how often the rule with that threshold beats the rule as registered on each
block's 100 episodes of SuitcaseSpeedRealistic-v0 (docs/benchmark.md#suitcasespeedrealistic-v0). The baseline
``careful_until_rocked_tuned`` is the same rule with its pace and calm tuned on training seeds instead.
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import trailer_gym  # noqa: F401
from trailer_gym.rl.baselines import CarefulUntilRocked
from trailer_gym.rl.evaluation import rollout
from trailer_gym.rl.protocol import BLOCKS

ENV_ID = "trailer_gym/SuitcaseSpeedRealistic-v0"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--blocks", nargs="+", choices=["validation", "test"], default=["validation", "test"])
    parser.add_argument("--calms", type=float, nargs="+", default=[0.3, 0.6, 1.0, 2.0, 1e9])
    args = parser.parse_args(argv)
    task = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point").task  # the rule reads its config
    for block in args.blocks:
        seeds = list(BLOCKS[block])
        rule, _ = rollout(ENV_ID, "careful_until_rocked", seeds)
        print(f"{ENV_ID}, {block} block ({seeds[0]}-{seeds[-1]}): careful_until_rocked mean {rule.returns.mean():.2f}, "
              f"{int(rule.failed.sum())} failures")
        for calm in args.calms:
            ro, _ = rollout(ENV_ID, "", seeds, controller=CarefulUntilRocked(task, calm=calm))
            gain = ro.returns - rule.returns
            print(f"  calm {calm:8.3g} rad/s: wins {int((gain > 0).sum()):3d}  losses {int((gain < 0).sum()):3d}  "
                  f"ties {int((gain == 0).sum()):3d}  mean {ro.returns.mean():.2f}  failures {int(ro.failed.sum())}")


if __name__ == "__main__":
    main()
