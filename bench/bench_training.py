"""PPO training speed on every trailer_gym env beside CartPole-v1 (same PPO settings, same run).

    python bench/bench_training.py [--timesteps 16384] [--n-envs 8] [--vec native] [--ids ...]

For each env id: PPO (MlpPolicy 64x64, n_steps 256, batch 256, 10 epochs, 1 torch thread) learns
``--timesteps`` steps on ``--n-envs`` envs (trailer_gym: the native vector env through the SB3
adapter; CartPole-v1: DummyVecEnv) and the frames per second (env steps / wall time, learning
included) are printed with the ratio to CartPole-v1. A warm-up run of 1 rollout compiles numba
first (not timed).
"""

from __future__ import annotations

import argparse
import time

import torch

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # the repo root holds agents/

from trailer_gym.rl.training import make_vec  # noqa: E402

IDS = ["trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0", "trailer_gym/SuitcaseSpeed-v0"]
SETTINGS = dict(n_steps=256, batch_size=256, n_epochs=10, learning_rate=3e-4, gamma=0.99, gae_lambda=0.95,
                policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64])))


def fps(env_id: str, timesteps: int, n_envs: int, vec: str, seed: int = 0) -> float:
    from stable_baselines3 import PPO

    venv = make_vec(env_id, n_envs, seed, vec if env_id.startswith("trailer_gym/") else "dummy")
    model = PPO("MlpPolicy", venv, seed=seed, verbose=0, **SETTINGS)
    model.learn(SETTINGS["n_steps"] * n_envs)  # warm-up: numba compilation, torch first calls
    t0 = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    dt = time.perf_counter() - t0
    venv.close()
    return timesteps / dt


def main(argv: list[str] | None = None) -> dict[str, float]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--timesteps", type=int, default=16_384)
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--vec", default="native", choices=["native", "dummy", "subproc"])
    p.add_argument("--ids", nargs="*", default=IDS)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    results = {"CartPole-v1": fps("CartPole-v1", args.timesteps, args.n_envs, "dummy")}
    for env_id in args.ids:
        results[env_id] = fps(env_id, args.timesteps, args.n_envs, args.vec)
    base = results["CartPole-v1"]
    print(f"PPO, {args.n_envs} envs, {args.timesteps} steps, vec={args.vec} (CartPole-v1: DummyVecEnv), 1 torch thread")
    print("| env | fps | ratio to CartPole-v1 |\n|---|---|---|")
    for env_id, f in results.items():
        print(f"| {env_id} | {f:.0f} | {f / base:.2f} |")
    return results


if __name__ == "__main__":
    main()
