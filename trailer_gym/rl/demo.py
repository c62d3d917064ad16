"""End-to-end demo: train PPO briefly on TrailerSpeed-v0, evaluate it against the baselines.

    python train.py --demo                  # or: python -m trailer_gym.rl.demo
    python train.py --demo --timesteps 40000 --episodes 32 --out runs/demo

Trains PPO (agents/hyperparams/ppo.yml, native vector env, 8 members) for ``--timesteps`` steps
(default 150 000: under a minute at ~4000 steps/s on 2 cores), then runs the trained model (best of the fixed-seed
EvalCallback) and the env's default baselines (``baselines.DEFAULT_BASELINES``; on TrailerSpeed-v0 "none":
hold the speed, "brake": brake to 6 m/s at the first yaw-rate oscillation, "sway_control": a production-style
trailer sway mitigation) on the same held-out episodes; prints the table and writes results.md,
results.csv, time_histories.png and success_map.png into ``<out>/eval``. A small budget: the
agent is expected to be still far from the braking rule; the point is the pipeline.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from trailer_gym.rl.baselines import DEFAULT_BASELINES
from trailer_gym.rl.config import ALGOS, DEFAULT_ENV, canonical_id, positive_int
from trailer_gym.rl.evaluation import evaluate
from trailer_gym.rl.protocol import TEST_SEED
from trailer_gym.rl.runs import new_run_dir
from trailer_gym.rl.training import train


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(prog="train.py --demo", description="train PPO briefly, evaluate against the baselines",
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--env", default=DEFAULT_ENV)
    p.add_argument("--algo", default="ppo", choices=ALGOS)
    p.add_argument("--timesteps", type=positive_int, default=150_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=positive_int, default=32)
    p.add_argument("--out", default="runs/demo")
    p.add_argument("--no-progress-bar", action="store_true")
    args = p.parse_args(argv)
    env_id = canonical_id(args.env)
    out = Path(args.out)
    t0 = time.time()
    run = train(env_id, args.algo, timesteps=args.timesteps, seed=args.seed, vec="native",
                run_dir=new_run_dir(out, "train"),  # train, train-1, ...: a run folder is never reused
                progress_bar=not args.no_progress_bar, eval_freq=10_000, eval_episodes=8,
                checkpoint_freq=max(10_000, args.timesteps // 2), command=f"trailer_gym.rl.demo {' '.join(argv or [])}")
    t_train = time.time() - t0
    print(f"trained {args.algo} for {args.timesteps} steps in {t_train:.0f} s ({args.timesteps / t_train:.0f} steps/s): {run}")
    text = evaluate(env_id, [f"{args.algo}={run}", *DEFAULT_BASELINES[env_id]], episodes=args.episodes,
                    seed=TEST_SEED, out=out / "eval")
    print(f"demo done in {time.time() - t0:.0f} s")
    return text


if __name__ == "__main__":
    main()
