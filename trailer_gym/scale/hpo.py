"""Hyperparameter search on Ray Tune: Optuna's TPE sampler, ASHA early stopping, the best configuration in zoo format.

    python -m trailer_gym.scale.hpo --env TrailerSpeed-v0 --algo ppo --trials 32 --timesteps 200000 --segments 4 \\
        [--space agents/hyperparams/search/ppo.yml] [--address auto|ray://HOST:10001] [--seed 0] [-- TRAIN.PY ARGS]
    python train.py --env TrailerSpeed-v0 --algo ppo -conf runs/hpo/NAME/best_ppo.yml     # train with the winner

The search space is a YAML file beside the hyperparameters (``agents/hyperparams/search/<algo>.yml``),
keyed by env id like ``agents/hyperparams/<algo>.yml``; each key is a fixed value or one of
``{loguniform: [lo, hi]}``, ``{uniform: [lo, hi]}``, ``{quniform: [lo, hi, q]}``, ``{randint: [lo, hi]}``
(hi excluded) or ``{choice: [a, b, ...]}``; keys it does not name keep the values of the base file.

Each trial trains through ``trailer_gym.rl.training.main`` (the train.py entry) in ``--segments`` pieces:
segment i trains to i/segments of ``--timesteps`` (``--resume`` from the previous piece's model,
VecNormalize statistics and optimiser: the training continues, it does not restart) and reports the
mean return of its last evaluation (the EvalCallback on the fixed evaluation seeds); ASHA stops
the weak trials after the first segments. The best trial (by its last report) is written as
``best_<algo>.yml``: the base file's entry for the env with the winning values, in the zoo format
that ``train.py -conf`` and ``rl_zoo3.train -conf`` read. ``results.csv`` lists every trial.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from pathlib import Path
from typing import Any

import yaml
from ray import tune

from trailer_gym.rl.config import ALGOS
from trailer_gym.rl.paths import repo_root
from trailer_gym.scale.sweep import import_training, canonical_env

SPACE_DIR = repo_root() / "agents" / "hyperparams" / "search"
METRIC = "eval_mean_reward"
_DISTRIBUTIONS = {"loguniform": 2, "uniform": 2, "quniform": 3, "randint": 2, "choice": None}


def load_space(path: str | Path, env_id: str) -> dict[str, Any]:
    """The search space of ``env_id`` in ``path`` as Tune distributions (fixed values as they are)."""
    table = yaml.safe_load(Path(path).read_text()) or {}
    if env_id not in table:
        raise KeyError(f"{path} has no search space for {env_id}; known: {sorted(table)}")
    return {key: to_distribution(key, spec) for key, spec in (table[env_id] or {}).items()}


def to_distribution(key: str, spec: Any):
    if not isinstance(spec, dict):
        return spec
    if len(spec) != 1 or next(iter(spec)) not in _DISTRIBUTIONS:
        raise ValueError(f"search space {key}: expected one of {sorted(_DISTRIBUTIONS)} (or a fixed value), got {spec!r}")
    kind, args = next(iter(spec.items()))
    if not isinstance(args, list) or not args or (_DISTRIBUTIONS[kind] and len(args) != _DISTRIBUTIONS[kind]):
        raise ValueError(f"search space {key}: {kind} needs a list of {_DISTRIBUTIONS[kind] or 'values'}, got {args!r}")
    if kind == "choice":
        return tune.choice(args)
    lo, hi = float(args[0]), float(args[1])
    if not lo < hi or (kind == "loguniform" and lo <= 0):
        raise ValueError(f"search space {key}: {kind} bounds must satisfy 0 < lo < hi (log) or lo < hi, got {args!r}")
    if kind == "loguniform":
        return tune.loguniform(lo, hi)
    if kind == "uniform":
        return tune.uniform(lo, hi)
    if kind == "quniform":
        return tune.quniform(lo, hi, float(args[2]))
    return tune.randint(int(lo), int(hi))


def _plain(value: Any) -> Any:
    """numpy scalars -> Python numbers (for YAML and the train.py command line)."""
    return value.item() if hasattr(value, "item") else value


def zoo_entry(algo: str, env_id: str, best: dict[str, Any], base_file: str | Path | None = None) -> dict[str, Any]:
    """The base file's entry for env_id with the best values: what train.py -conf reads."""
    base_file = Path(base_file) if base_file else repo_root() / "agents" / "hyperparams" / f"{algo}.yml"
    table = yaml.safe_load(base_file.read_text()) or {}
    entry = dict(table.get(env_id) or {})
    entry.update({k: _plain(v) for k, v in best.items()})
    return entry


def write_best(path: Path, algo: str, env_id: str, best: dict[str, Any], score: float, base_file=None) -> Path:
    entry = zoo_entry(algo, env_id, best, base_file)
    header = (f"# Best of a Ray Tune + Optuna search (python -m trailer_gym.scale.hpo): {METRIC} {score:.6g}.\n"
              f"# python train.py --env {env_id} --algo {algo} -conf {path}\n")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(header + yaml.safe_dump({env_id: entry}, sort_keys=False))
    return path


def _last_eval(run: Path) -> float | None:
    import numpy as np

    path = run / "evaluations.npz"
    if not path.exists():
        return None
    return float(np.load(path)["results"].mean(axis=1)[-1])


def split_hyperparams_args(train_args: list[str]) -> tuple[list[str], dict[str, Any]]:
    """(train.py arguments without --hyperparams/--params, the KEY=VALUE overrides they held, parsed as YAML)."""
    rest, fixed, i = [], {}, 0
    while i < len(train_args):
        if train_args[i] in ("--hyperparams", "--params"):
            i += 1
            while i < len(train_args) and not train_args[i].startswith("-") and "=" in train_args[i]:
                key, value = train_args[i].split("=", 1)
                fixed[key.strip()] = yaml.safe_load(value)
                i += 1
            continue
        rest.append(train_args[i])
        i += 1
    return rest, fixed


def _override(key: str, value: Any) -> str:
    return f"{key}={yaml.safe_dump(_plain(value), default_flow_style=True).strip().removesuffix('...').strip()}"


def hpo_trial(config: dict) -> None:
    """One configuration: ``segments`` train.py runs, each resuming the previous one; a report after each."""
    if os.path.isdir(config.get("cwd", "")):
        os.chdir(config["cwd"])
    training = import_training(config["repo"])
    trial_dir = Path(tune.get_context().get_trial_dir())
    train_args, fixed = split_hyperparams_args(config["train_args"])
    hp = {**fixed, **{k: _plain(v) for k, v in config["hp"].items()}}
    overrides = [_override(k, v) for k, v in hp.items()]
    segments, total = int(config["segments"]), int(config["timesteps"])
    previous, score = None, -math.inf
    for i in range(1, segments + 1):
        target = total * i // segments
        run = trial_dir / f"segment{i}"
        argv = ["--env", config["env"], "--algo", config["algo"], "--seed", str(config["seed"]), "--run-dir", str(run),
                "--timesteps", str(target), "--eval-freq", str(max(1, (total // segments) // 2)),
                "--threads", str(config["cpus"]), "--no-progress-bar", *train_args,
                "--hyperparams", *overrides]
        if previous is not None:
            argv += ["--resume", str(previous / "model.zip")]
        try:
            training.main(argv)
        except SystemExit as exc:
            raise RuntimeError(f"train.py {' '.join(argv)} exited with status {exc.code}") from None
        value = _last_eval(run)
        score = score if value is None else value
        tune.report({METRIC: score, "timesteps": target, "segment": i, "run_dir": str(run)})
        previous = run


def best_result(results):
    """The best last report among the trials that went furthest (ASHA's survivors: an early-stopped trial's
    short training is not compared with a full one)."""
    done = [r for r in results if r.error is None and r.metrics and r.metrics.get(METRIC) is not None]
    if not done:
        raise RuntimeError("no trial of the search reported a result; see the errors in results.csv")
    furthest = max(r.metrics["segment"] for r in done)
    return max((r for r in done if r.metrics["segment"] == furthest), key=lambda r: r.metrics[METRIC])


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m trailer_gym.scale.hpo",
                                description="Ray Tune + Optuna hyperparameter search with ASHA early stopping; "
                                            "arguments after -- go to train.py.")
    p.add_argument("--env", required=True)
    p.add_argument("--algo", default="ppo", choices=ALGOS)
    p.add_argument("--space", default=None, help="search-space YAML (default agents/hyperparams/search/ALGO.yml)")
    p.add_argument("-conf", "--conf-file", default=None, help="base hyperparameters (default agents/hyperparams/ALGO.yml)")
    p.add_argument("--trials", type=int, default=16, help="configurations to try")
    p.add_argument("--timesteps", type=int, default=100_000, help="training steps of a trial that is never stopped")
    p.add_argument("--segments", type=int, default=4, help="reports per trial (ASHA's rungs)")
    p.add_argument("--grace", type=int, default=1, help="segments every trial gets before ASHA may stop it")
    p.add_argument("--seed", type=int, default=0, help="training seed of every trial and Optuna's sampler seed")
    p.add_argument("--cpus-per-trial", type=int, default=1)
    p.add_argument("--max-concurrent", type=int, default=0, help="trials at once (0: as the CPUs allow)")
    p.add_argument("--address", default=None, help="Ray cluster: auto, HOST:6379 or ray://HOST:10001")
    p.add_argument("--name", default=None)
    p.add_argument("--storage", default=None, help="Tune storage path (default runs/hpo of the checkout)")
    p.add_argument("--verbose", type=int, default=1)
    return p


def main(argv: list[str] | None = None) -> int:
    """Console entry: the search, exit status 0 (``search`` returns the best-configuration file)."""
    search(argv)
    return 0


def search(argv: list[str] | None = None) -> Path:
    import ray
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search.optuna import OptunaSearch

    argv = sys.argv[1:] if argv is None else list(argv)
    train_args: list[str] = []
    if "--" in argv:
        i = argv.index("--")
        argv, train_args = argv[:i], argv[i + 1:]
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.segments < 1 or args.trials < 1 or args.timesteps < args.segments:
        parser.error("--trials and --segments must be >= 1 and --timesteps >= --segments")
    env_id = canonical_env(args.env)
    space = load_space(args.space or SPACE_DIR / f"{args.algo}.yml", env_id)
    storage = str(Path(args.storage or repo_root() / "runs" / "hpo").resolve())
    name = args.name or f"{args.algo}_{env_id.split('/')[-1]}_hpo"
    out = Path(storage) / name
    if not ray.is_initialized():
        ray.init(address=args.address, include_dashboard=False if args.address is None else None)
    import optuna

    searcher = OptunaSearch(sampler=optuna.samplers.TPESampler(seed=args.seed))  # metric, mode: TuneConfig
    scheduler = ASHAScheduler(time_attr="training_iteration", max_t=args.segments, grace_period=args.grace,
                              reduction_factor=2)
    param_space = {"hp": space, "env": env_id, "algo": args.algo, "seed": args.seed, "segments": args.segments,
                   "timesteps": args.timesteps, "train_args": train_args + (["-conf", str(Path(args.conf_file).resolve())]
                                                                           if args.conf_file else []),
                   "cpus": args.cpus_per_trial, "repo": str(repo_root()), "cwd": os.getcwd()}
    tuner = tune.Tuner(
        tune.with_resources(hpo_trial, {"cpu": args.cpus_per_trial}), param_space=param_space,
        tune_config=tune.TuneConfig(metric=METRIC, mode="max", search_alg=searcher, scheduler=scheduler,
                                    num_samples=args.trials, trial_dirname_creator=lambda t: f"trial_{t.trial_id}",
                                    max_concurrent_trials=args.max_concurrent or None),
        run_config=tune.RunConfig(name=name, storage_path=storage, verbose=args.verbose,
                                  failure_config=tune.FailureConfig(max_failures=2)))
    results = tuner.fit()
    rows = []
    for r in results:
        m = r.metrics or {}
        rows.append({**{k: _plain(v) for k, v in r.config["hp"].items()}, METRIC: m.get(METRIC),
                     "segments": m.get("segment"), "error": "" if r.error is None else str(r.error).splitlines()[-1]})
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    best = best_result(results)
    fixed = split_hyperparams_args(train_args)[1]
    path = write_best(out / f"best_{args.algo}.yml", args.algo, env_id, {**fixed, **best.config["hp"]},
                      best.metrics[METRIC], args.conf_file)
    print(f"best {METRIC} {best.metrics[METRIC]:.4g} after {best.metrics['timesteps']} steps: {best.config['hp']}")
    print(f"written {path}; train with: python train.py --env {env_id} --algo {args.algo} -conf {path}", flush=True)
    return path


if __name__ == "__main__":
    sys.exit(main())
