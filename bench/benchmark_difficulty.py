"""How hard are the default scenarios? Failure shares without control and with hand-written controllers.

    python bench/benchmark_difficulty.py [--episodes 256] [--seed 1000]

Runs full episodes on the native vector envs (each member one episode, ``trailer_gym.rl.evaluation.rollout``)
and prints, per controller: the share of episodes ending in a failure (roll-over, tip-over, jack-knife,
diverged), the share of the rest still snaking at the end (trailers: ``trailer_gym.rl.metrics.still_snaking``,
|psi| > 3 deg in the last 5 s), the mean return and the mean speed (the speed summed over the steps
alive, over the episode limit; averaged over the episodes that moved). The controllers are the baselines
of ``trailer_gym.rl.baselines`` (all on obs_mode="full"):

- TrailerSpeed: none (coast at the desired speed); brake (brake fully to 6 m/s once |psi_d| > 0.05
  rad/s, a tow-car sway-control rule, then hold).
- TrailerHitchDamper: constant c1 over a grid (the passive damper); on_off (c1 = c1_max while the
  hitch moves away from the centre, u u_d > 0, c1_min otherwise: a semi-active on-off law).
- SuitcaseSpeed: none; slow (slow to 0.6 m/s once |roll rate| > 1 rad/s); careful (walk at 0.6 m/s
  throughout).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import trailer_gym  # noqa: F401
from trailer_gym.rl.evaluation import rollout
from trailer_gym.rl.metrics import still_snaking

SPEED, DAMPER, SUITCASE = ("trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0",
                           "trailer_gym/SuitcaseSpeed-v0")


def run(env_id: str, baseline: str, episodes: int, seed: int) -> dict:
    """One episode per member, seeds seed .. seed + episodes - 1, of the baseline named ``baseline``."""
    ro, _ = rollout(env_id, baseline, list(range(seed, seed + episodes)))
    h = ro.hist
    steps = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point").max_episode_steps
    speed_sum = np.where(h["alive"], h["speed"], 0.0).sum(axis=0)
    snaking = ~ro.failed & still_snaking(ro) if env_id != SUITCASE else np.zeros(episodes, bool)
    return {"failed": ro.failed.mean(), "snaking": snaking.mean(), "return": ro.returns.mean(),
            "speed": speed_sum.sum() / max(1, (speed_sum > 0).sum()) / steps}


def rounded(result: dict) -> dict:
    return {k: round(float(v), 3) for k, v in result.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=1000)
    args = parser.parse_args()
    n, seed = args.episodes, args.seed

    print(f"{n} episodes each, seeds {seed}..{seed + n - 1}")
    print("TrailerSpeed-v0")
    for name in ("none", "brake"):
        print(f"  {name:8s}", rounded(run(SPEED, name, n, seed)))

    print("TrailerHitchDamper-v0")
    best = None
    for c in np.linspace(-1, 1, 11):
        c1 = (c + 1) / 2 * 20000
        res = run(DAMPER, f"constant:{float(c1)!r}", n, seed)
        print(f"  constant c1 = {c1:7.0f} N s/m", rounded(res))
        best = max(best or (res["return"], c1), (res["return"], c1))
    res = run(DAMPER, "on_off", n, seed)
    print("  switch (on-off)        ", rounded(res), f"best constant: {best}")

    print("SuitcaseSpeed-v0")
    for name in ("none", "slow", "careful"):
        print(f"  {name:8s}", rounded(run(SUITCASE, name, n, seed)))


if __name__ == "__main__":
    main()
