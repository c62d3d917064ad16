"""Where does a residual agent win and lose against its rule? The same trained policy with its correction gated.

    python bench/residual_gates.py [--model agents/trained/SuitcaseSpeedRealistic-v0] [--block validation|test]

For a residual agent over `careful_until_rocked` (trailer_gym.rl.residual), it prints how often the agent beats,
ties and loses to the rule on the block's 100 episodes as trained, and with each gate of ResidualAction switched
on as well, nothing retrained: `residual_until_latch` (no correction once the rule has latched) and
`residual_from_rocked` (none before the rule has felt the bump). The gates were chosen with it on the validation
block (docs/benchmark.md#suitcasespeedrealistic-v0, agents/results/README.md).
"""

from __future__ import annotations

import argparse

import numpy as np

import trailer_gym  # noqa: F401
from trailer_gym.rl.evaluation import ModelController, rollout
from trailer_gym.rl.protocol import BLOCKS

GATES = ("until_latch", "from_rocked")


def tally(returns: np.ndarray, rule: np.ndarray) -> str:
    gain = returns - rule
    wins, losses, ties = int((gain > 0).sum()), int((gain < 0).sum()), int((gain == 0).sum())
    return (f"wins {wins:3d}  losses {losses:3d}  ties {ties:3d}  (wins + ties / 2) / n = "
            f"{(wins + ties / 2) / len(gain):.3f}  mean {returns.mean():.2f}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="agents/trained/SuitcaseSpeedRealistic-v0", help="a residual agent's run")
    parser.add_argument("--env", default="trailer_gym/SuitcaseSpeedRealistic-v0")
    parser.add_argument("--block", choices=["validation", "test"], default="validation")
    args = parser.parse_args(argv)
    seeds = list(BLOCKS[args.block])
    ctl = ModelController(args.model)
    trained = ctl.residual_settings
    if trained is None:
        parser.error(f"--model {args.model}: not a residual agent")
    rule, _ = rollout(args.env, trained.base, seeds)
    print(f"{args.env}, {args.block} block ({seeds[0]}-{seeds[-1]}): {trained.base} mean {rule.returns.mean():.2f}, "
          f"{int(rule.failed.sum())} failures; {args.model} against it:")
    variants = []
    for gates in ((), *((g,) for g in GATES), GATES):
        settings = trained._replace(**{g: True for g in gates})
        if settings not in variants:  # a gate the agent was trained with adds nothing
            variants.append(settings)
    for settings in variants:
        ctl.residual_settings = settings  # attach() (in rollout) binds these settings
        ro, _ = rollout(args.env, "", seeds, controller=ctl)
        on = "+".join(g for g in GATES if getattr(settings, g)) or "none"
        what = "as trained" if settings == trained else "added"
        print(f"  gates {on:24s} ({what:10s}) {tally(ro.returns, rule.returns)}  failures {int(ro.failed.sum())}")


if __name__ == "__main__":
    main()
