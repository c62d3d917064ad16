"""Training logic behind ``python train.py`` (SB3 PPO / SAC / TD3 on the trailer_gym envs).

Hyperparameters come from ``agents/hyperparams/<algo>.yml`` (rl-baselines3-zoo format: one entry
per env id with ``n_envs``, ``n_timesteps``, ``policy``, ``normalize`` and the algorithm's keyword
arguments; ``policy_kwargs`` / ``normalize`` may be Python-literal strings, learning rates
``lin_<x>`` linear schedules, ``noise_type`` / ``noise_std`` the TD3/SAC action noise). Every key
can be overridden from the command line (``--hyperparams key=value``, the value parsed as YAML).

Each run writes into its own folder (``runs/<algo>_<env>_s<seed>_<time>`` unless ``--run-dir``):
config.yml (the resolved configuration), command.txt, tb/ (tensorboard: SB3's scalars plus the
mean of every ``info["reward_*"]`` component and the failure rate), checkpoints/ (model and
VecNormalize every ``checkpoint_freq`` steps), best_model.zip + best_vecnormalize.pkl (the
``EvalCallback`` on a fixed set of evaluation seeds), evaluations.npz, model.zip and
vecnormalize.pkl (final).
"""

from __future__ import annotations

import argparse
import ast
import datetime as _dt
import os
import re
import shlex
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import trailer_gym  # noqa: F401  (registers the ids)

HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
RUNS_DIR = Path(__file__).resolve().parent.parent / "runs"
DEFAULT_ENV = "trailer_gym/TrailerSpeed-v0"
ZOO_KEYS = {"n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "noise_type", "noise_std",
            "normalize_kwargs", "frame_stack", "env_wrapper", "callback"}
EVAL_SEED = 10_000  # evaluation seeds EVAL_SEED, EVAL_SEED + 1, ... (held out from training seeds)


def canonical_id(env_id: str) -> str:
    """Accept ``TrailerSpeed-v0`` for ``trailer_gym/TrailerSpeed-v0``."""
    if env_id in gym.registry:
        return env_id
    namespaced = f"trailer_gym/{env_id}"
    if namespaced in gym.registry:
        return namespaced
    raise ValueError(f"unknown env id {env_id!r}")


def is_native(env_id: str) -> bool:
    spec = gym.spec(env_id)
    return spec.vector_entry_point is not None and env_id.startswith("trailer_gym/")


# ---------------------------------------------------------------------------------------- hyperparameters
def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--hyperparams expects key=value, got {item!r}")
        key, value = item.split("=", 1)
        out[key.strip()] = yaml.safe_load(value)
    return out


def load_hyperparams(algo: str, env_id: str, overrides: dict[str, Any] | None = None,
                     path: str | Path | None = None) -> dict[str, Any]:
    path = Path(path) if path else HYPERPARAMS_DIR / f"{algo}.yml"
    with open(path) as fh:
        table = yaml.safe_load(fh)
    if env_id not in table:
        raise KeyError(f"{path} has no entry for {env_id}; known: {sorted(table)}")
    hp = dict(table[env_id])
    hp.update(overrides or {})
    return hp


def _literal(value: Any) -> Any:
    """Zoo-style string values: "dict(a=1, b=[2])" or "{'norm_obs': True}" -> Python objects."""
    if not isinstance(value, str):
        return value
    text = value.strip()
    if text.startswith("dict(") and text.endswith(")"):
        tree = ast.parse(text, mode="eval").body
        return {kw.arg: ast.literal_eval(kw.value) if not isinstance(kw.value, ast.Call) else _literal(ast.unparse(kw.value))
                for kw in tree.keywords}
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return value


def _schedule(value: Any):
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value[4:])
        return lambda progress: progress * start
    return float(value) if isinstance(value, str) and re.fullmatch(r"[-+0-9.eE]+", value) else value


def split_hyperparams(hp: dict[str, Any], action_dim: int) -> tuple[dict[str, Any], dict[str, Any]]:
    """(zoo-level settings, algorithm keyword arguments)."""
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    zoo = {k: v for k, v in hp.items() if k in ZOO_KEYS}
    kwargs = {k: v for k, v in hp.items() if k not in ZOO_KEYS}
    if "policy_kwargs" in kwargs:
        kwargs["policy_kwargs"] = _literal(kwargs["policy_kwargs"])
    for key in ("learning_rate", "clip_range"):
        if key in kwargs:
            kwargs[key] = _schedule(kwargs[key])
    noise_type, noise_std = zoo.get("noise_type"), float(zoo.get("noise_std", 0.1))
    if noise_type == "normal":
        kwargs["action_noise"] = NormalActionNoise(np.zeros(action_dim), noise_std * np.ones(action_dim))
    elif noise_type == "ornstein-uhlenbeck":
        kwargs["action_noise"] = OrnsteinUhlenbeckActionNoise(np.zeros(action_dim), noise_std * np.ones(action_dim))
    normalize = _literal(zoo.get("normalize", False))
    if normalize is True:
        normalize = {"norm_obs": True, "norm_reward": True}
    zoo["normalize"] = dict(normalize) if normalize else {}
    zoo["env_kwargs"] = _literal(zoo.get("env_kwargs") or {})
    return zoo, kwargs


# ---------------------------------------------------------------------------------------- environments
def make_vec(env_id: str, n_envs: int, seed: int | None, vec: str = "native", env_kwargs: dict | None = None):
    """A monitored SB3 VecEnv: the native adapter, DummyVecEnv or SubprocVecEnv over single envs."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor

    env_kwargs = dict(env_kwargs or {})
    if vec == "native" and not is_native(env_id):
        vec = "dummy"
    if vec == "native":
        from .sb3_vec_env import NativeVecEnv

        venv = VecMonitor(NativeVecEnv(env_id, n_envs, **env_kwargs))
        if seed is not None:
            venv.seed(seed)
        return venv
    cls = {"dummy": DummyVecEnv, "subproc": SubprocVecEnv}[vec]
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, vec_env_cls=cls, env_kwargs=env_kwargs)


def wrap_normalize(venv, normalize: dict, gamma: float, training: bool = True):
    from stable_baselines3.common.vec_env import VecNormalize

    if not normalize:
        return venv
    if not training:
        return VecNormalize(venv, training=False, norm_obs=normalize.get("norm_obs", True), norm_reward=False,
                            gamma=gamma)
    return VecNormalize(venv, gamma=gamma, **normalize)


# ---------------------------------------------------------------------------------------- callbacks
def callbacks_module():
    from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

    class RewardComponentsCallback(BaseCallback):
        """Logs the mean of every ``info["reward_*"]`` over the rollout (``reward/<term>``) and the
        share of finished episodes that ended in a failure (``rollout/failure_rate``)."""

        def __init__(self, verbose: int = 0):
            super().__init__(verbose)
            self._sums: dict[str, float] = {}
            self._count = 0
            self._episodes = 0
            self._failures = 0

        def _on_step(self) -> bool:
            infos = self.locals.get("infos") or []
            dones = self.locals.get("dones")
            for i, info in enumerate(infos):
                for key, value in info.items():
                    if key.startswith("reward_"):
                        self._sums[key] = self._sums.get(key, 0.0) + float(value)
                if dones is not None and dones[i]:
                    self._episodes += 1
                    self._failures += bool(info.get("termination_cause", ""))
            self._count += len(infos)
            return True

        def _on_rollout_end(self) -> None:
            if self._count:
                for key, total in self._sums.items():
                    self.logger.record(f"reward/{key[7:]}", total / self._count)
            if self._episodes:
                self.logger.record("rollout/failure_rate", self._failures / self._episodes)
            self._sums, self._count = {}, 0
            self._episodes = self._failures = 0

    class FixedSeedEvalCallback(EvalCallback):
        """EvalCallback that re-seeds the evaluation env before each evaluation: every evaluation
        sees the same episodes (seeds eval_seed + i), so best_model is chosen on a fixed set."""

        def __init__(self, *args, eval_seed: int = EVAL_SEED, **kwargs):
            super().__init__(*args, **kwargs)
            self.eval_seed = eval_seed

        def _on_step(self) -> bool:
            if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
                self.eval_env.seed(self.eval_seed)
            return super()._on_step()

    class SaveVecNormalizeCallback(BaseCallback):
        """Called on a new best model: store the VecNormalize statistics beside it."""

        def __init__(self, path: Path):
            super().__init__(0)
            self.path = path

        def _on_step(self) -> bool:
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                vn.save(str(self.path))
            return True

    return RewardComponentsCallback, FixedSeedEvalCallback, SaveVecNormalizeCallback


# ---------------------------------------------------------------------------------------- run
def algo_class(algo: str):
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]


def _vecnormalize_of_checkpoint(path: Path) -> Path | None:
    m = re.match(r"(.*)_(\d+)_steps\.zip$", path.name)
    if m:
        cand = path.with_name(f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")
        if cand.exists():
            return cand
    for cand in (path.with_name("vecnormalize.pkl"), path.with_name("best_vecnormalize.pkl")):
        if cand.exists():
            return cand
    return None


def train(env_id: str = DEFAULT_ENV, algo: str = "ppo", timesteps: int | None = None, n_envs: int | None = None,
          seed: int = 0, vec: str = "native", hyperparams: dict[str, Any] | None = None, run_dir: str | Path | None = None,
          progress_bar: bool = True, resume: str | Path | None = None, eval_freq: int = 10_000,
          eval_episodes: int = 8, checkpoint_freq: int = 50_000, threads: int = 1, verbose: int = 0,
          command: str | None = None, conf_file: str | Path | None = None) -> Path:
    """Train one agent; returns the run folder (see the module docstring for its content)."""
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    env_id = canonical_id(env_id)
    torch.set_num_threads(max(1, threads))
    hp = load_hyperparams(algo, env_id, hyperparams, conf_file)
    if n_envs is not None:
        hp["n_envs"] = n_envs
    if timesteps is not None:
        hp["n_timesteps"] = timesteps
    hp["n_envs"], hp["n_timesteps"] = int(hp.get("n_envs", 1)), int(float(hp.get("n_timesteps", 1e5)))
    if run_dir is None:
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        run_dir = RUNS_DIR / f"{algo}_{env_id.split('/')[-1]}_s{seed}_{stamp}"
    run = Path(run_dir)
    run.mkdir(parents=True, exist_ok=True)
    config = {"env_id": env_id, "algo": algo, "seed": seed, "vec": vec, "n_timesteps": hp["n_timesteps"],
              "n_envs": hp["n_envs"], "eval_freq": eval_freq, "eval_episodes": eval_episodes, "eval_seed": EVAL_SEED,
              "checkpoint_freq": checkpoint_freq, "resume": str(resume) if resume else None,
              "hyperparams": hp, "versions": _versions()}
    (run / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    (run / "command.txt").write_text((command or " ".join(shlex.quote(a) for a in sys.argv)) + "\n")

    set_random_seed(seed)
    env_kwargs = _literal(hp.get("env_kwargs") or {})
    venv = make_vec(env_id, hp["n_envs"], seed, vec, env_kwargs)
    zoo, kwargs = split_hyperparams(hp, int(np.prod(venv.action_space.shape)))
    gamma = float(kwargs.get("gamma", 0.99))
    eval_venv = make_vec(env_id, min(eval_episodes, 8), EVAL_SEED, vec, zoo["env_kwargs"])
    cls = algo_class(algo)
    if resume:
        resume = Path(resume)
        stats = _vecnormalize_of_checkpoint(resume)
        if zoo["normalize"]:
            venv = VecNormalize.load(str(stats), venv) if stats else wrap_normalize(venv, zoo["normalize"], gamma)
            venv.training = True
        model = cls.load(str(resume), env=venv, tensorboard_log=str(run / "tb"))
        model.set_random_seed(seed)
        buffer = resume.with_name(resume.name.replace("_steps.zip", "_steps.pkl").replace("rl_model_", "rl_model_replay_buffer_"))
        if hasattr(model, "load_replay_buffer") and buffer != resume and buffer.exists():  # checkpoints only
            model.load_replay_buffer(str(buffer))
        remaining = max(0, hp["n_timesteps"] - model.num_timesteps)
    else:
        venv = wrap_normalize(venv, zoo["normalize"], gamma)
        model = cls(zoo.get("policy", "MlpPolicy"), venv, seed=seed, tensorboard_log=str(run / "tb"), verbose=verbose,
                    **kwargs)
        remaining = hp["n_timesteps"]
    eval_venv = wrap_normalize(eval_venv, zoo["normalize"], gamma, training=False)

    RewardCB, EvalCB, SaveVN = callbacks_module()
    n = hp["n_envs"]
    cbs = [RewardCB(),
           CheckpointCallback(save_freq=max(checkpoint_freq // n, 1), save_path=str(run / "checkpoints"),
                              save_vecnormalize=True, save_replay_buffer=algo != "ppo")]
    if eval_freq > 0:
        cbs.append(EvalCB(eval_venv, n_eval_episodes=eval_episodes, eval_freq=max(eval_freq // n, 1),
                          best_model_save_path=str(run), log_path=str(run), deterministic=True, verbose=0,
                          callback_on_new_best=SaveVN(run / "best_vecnormalize.pkl"), eval_seed=EVAL_SEED))
    model.learn(total_timesteps=remaining, callback=CallbackList(cbs), progress_bar=progress_bar,
                reset_num_timesteps=not resume, tb_log_name="tb")
    model.save(str(run / "model.zip"))
    vn = model.get_vec_normalize_env()
    if vn is not None:
        vn.save(str(run / "vecnormalize.pkl"))
    venv.close()
    eval_venv.close()
    return run


def _versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    return {"trailer_gym": str(trailer_gym.__version__), "stable_baselines3": str(stable_baselines3.__version__),
            "torch": str(torch.__version__), "gymnasium": str(gym.__version__), "python": sys.version.split()[0]}


# ---------------------------------------------------------------------------------------- CLI
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description="Train an SB3 agent on a trailer_gym env (see agents/training.py).")
    p.add_argument("--env", default=DEFAULT_ENV, help="env id (namespace optional), default %(default)s")
    p.add_argument("--algo", default="ppo", choices=["ppo", "sac", "td3"])
    p.add_argument("--timesteps", "-n", type=int, default=None, help="override n_timesteps")
    p.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--vec", default="native", choices=["dummy", "subproc", "native"])
    p.add_argument("--hyperparams", "--params", nargs="*", default=[], metavar="KEY=VALUE",
                   help="override hyperparameters (values parsed as YAML)")
    p.add_argument("-conf", "--conf-file", default=None, help="hyperparameter file (default agents/hyperparams/ALGO.yml)")
    p.add_argument("--run-dir", default=None, help="run folder (default runs/<algo>_<env>_s<seed>_<time>)")
    p.add_argument("--resume", default=None, metavar="PATH", help="continue from a checkpoint .zip")
    p.add_argument("--eval-freq", type=int, default=10_000, help="steps between evaluations (0: none)")
    p.add_argument("--eval-episodes", type=int, default=8)
    p.add_argument("--checkpoint-freq", type=int, default=50_000)
    p.add_argument("--threads", type=int, default=1, help="torch threads (1 keeps runs reproducible and light)")
    p.add_argument("--no-progress-bar", action="store_true")
    p.add_argument("--verbose", type=int, default=0)
    p.add_argument("--demo", action="store_true", help="the end-to-end demo (agents/demo.py) instead of one run")
    return p


def main(argv: list[str] | None = None) -> Path | None:
    argv = sys.argv[1:] if argv is None else argv
    args, rest = build_parser().parse_known_args(argv)
    if args.demo:
        from .demo import main as demo_main

        demo_main(rest)
        return None
    if rest:
        build_parser().error(f"unrecognized arguments: {' '.join(rest)}")
    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    run = train(env_id=args.env, algo=args.algo, timesteps=args.timesteps, n_envs=args.n_envs, seed=args.seed,
                vec=args.vec, hyperparams=parse_overrides(args.hyperparams), run_dir=args.run_dir,
                progress_bar=not args.no_progress_bar, resume=args.resume, eval_freq=args.eval_freq,
                eval_episodes=args.eval_episodes, checkpoint_freq=args.checkpoint_freq, threads=args.threads,
                verbose=args.verbose, command="python train.py " + " ".join(shlex.quote(a) for a in argv),
                conf_file=args.conf_file)
    print(f"run folder: {run}")
    return run
