"""What the drawn-vehicle integrability check costs a reset (TrailerTaskConfig.rk4_unstable).

    python bench/bench_resets.py [--resets 200] [--repeats 3]

Under domain_randomization every drawn trailer is checked against the env's RK4 substep
(TrailerTaskConfig.rk4_unstable: two eigenvalue problems on the damper task). This times env.reset on the
randomised ids with the check and, in the same run, with it replaced by "stable", and prints the
medians and their ratio (docs/model.md#realistic-variants).
"""

import argparse
import statistics
import time

import gymnasium as gym

import trailer_gym  # noqa: F401  (registers the ids)
from trailer_gym.envs.trailer_task import TrailerTaskConfig

IDS = ["trailer_gym/TrailerSpeedRealistic-v0", "trailer_gym/TrailerHitchDamperRealistic-v0"]


def reset_time(env, resets: int, repeats: int) -> float:
    """Median over ``repeats`` of the mean seconds per env.reset over seeds 0 .. resets - 1."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for seed in range(resets):
            env.reset(seed=seed)
        times.append((time.perf_counter() - start) / resets)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resets", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    checked = TrailerTaskConfig.rk4_unstable
    for env_id in IDS:
        env = gym.make(env_id)  # its make-time check of the nominal vehicle runs with the real one
        with_check = reset_time(env, args.resets, args.repeats)
        TrailerTaskConfig.rk4_unstable = lambda self, vehicle, name="vehicle": None
        try:
            without = reset_time(env, args.resets, args.repeats)
        finally:
            TrailerTaskConfig.rk4_unstable = checked
        print(f"{env_id}: reset {with_check * 1e3:.2f} ms with the check, {without * 1e3:.2f} ms without "
              f"(x {with_check / without:.2f})")


if __name__ == "__main__":
    main()
