"""Environment speed: env.step calls per second, beside CartPole-v1 measured in the same run.

    python bench/bench_envs.py [--steps 20000] [--num-envs 256] [--repeats 5]

Single envs come from gym.make (with Gymnasium's default wrappers, as users get them); vector envs
from gym.make_vec: trailer_gym's native vector envs (vector_entry_point) and CartPole's native
vector env. Random actions drawn beforehand; episodes autoreset. Medians of the repeats.
"""

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import trailer_gym  # noqa: F401  (registers the ids)

IDS = ["CartPole-v1", "trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0", "trailer_gym/SuitcaseSpeed-v0"]


def single_rate(env_id: str, steps: int, repeats: int) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    rates = []
    for _ in range(repeats):
        env.reset(seed=0)
        start = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates)


def vector_rate(env_id: str, num_envs: int, steps: int, repeats: int) -> float:
    mode = "vector_entry_point"
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    env.reset(seed=0)
    for a in actions[:5]:
        env.step(a)
    rates = []
    for _ in range(repeats):
        env.reset(seed=0)
        start = time.perf_counter()
        for a in actions:
            env.step(a)
        rates.append(num_envs * steps / (time.perf_counter() - start))
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--num-envs", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    vec_steps = max(20, args.steps // args.num_envs * 4)
    print(f"single: {args.steps} steps; vector: {args.num_envs} envs x {vec_steps} steps; median of {args.repeats}")
    ref_single = ref_vec = None
    for env_id in IDS:
        s = single_rate(env_id, args.steps, args.repeats)
        v = vector_rate(env_id, args.num_envs, vec_steps, args.repeats)
        if env_id == "CartPole-v1":
            ref_single, ref_vec = s, v
        print(f"{env_id:36s} single {s:10.0f} steps/s ({s / ref_single:5.2f} x CartPole)   "
              f"vector {v:11.0f} env-steps/s ({v / ref_vec:5.2f} x CartPole)")


if __name__ == "__main__":
    main()
