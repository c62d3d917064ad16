"""Training logic behind ``python train.py`` (SB3 PPO / SAC / TD3 on the trailer_gym envs).

Hyperparameters come from ``agents/hyperparams/<algo>.yml`` (rl-baselines3-zoo format: one entry
per env id with ``n_envs``, ``n_timesteps``, ``policy``, ``normalize`` and the algorithm's keyword
arguments; ``policy_kwargs`` / ``normalize`` may be Python-literal strings, learning rates
``lin_<x>`` linear schedules, ``noise_type`` / ``noise_std`` the TD3/SAC action noise). Every key
can be overridden from the command line (``--hyperparams key=value``, the value parsed as YAML).

Each run writes into its own, new folder (``runs/<algo>_<env>_s<seed>_<time>_<microseconds>``, created
atomically so two runs started together never share one, unless ``--run-dir``, which must not hold
a run already):
config.yml (the resolved configuration), command.txt, tb/ (tensorboard: SB3's scalars plus the
mean of every ``info["reward_*"]`` component and the failure rate), checkpoints/ (model and
VecNormalize every ``checkpoint_freq`` steps), best_model.zip + best_vecnormalize.pkl (the
``EvalCallback`` on a fixed set of evaluation seeds), evaluations.npz, model.zip,
vecnormalize.pkl and (SAC, TD3) replay_buffer.pkl (final).

Ctrl-C (SIGINT) stops the run at the next environment step (an SB3 callback returning False), saves
model.zip, vecnormalize.pkl and replay_buffer.pkl as at the end, writes interrupted.txt and exits
with status 130; ``--resume RUN/model.zip`` (or ``--resume RUN``) continues it: the run's config
(hyperparameters, step target) is taken over, the weights, optimizer, step count, normalisation
statistics and replay buffer are loaded. A second Ctrl-C aborts at once without saving.
A missing or unreadable VecNormalize file (or replay buffer of an off-policy checkpoint) is an
error naming the file, unless ``--unnormalized`` says the model was trained without VecNormalize.
"""

from __future__ import annotations

import argparse
import ast
import datetime as _dt
import os
import pickle
import re
import shlex
import signal
import sys
import zipfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import trailer_gym  # noqa: F401  (registers the ids)
from trailer_gym.rl.paths import HYPERPARAMS_DIR, RUNS_DIR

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


def parse_literal(value: Any) -> Any:
    """Zoo-style string values: "dict(a=1, b=[2])" or "{'norm_obs': True}" -> Python objects."""
    if not isinstance(value, str):
        return value
    text = value.strip()
    if text.startswith("dict(") and text.endswith(")"):
        tree = ast.parse(text, mode="eval").body
        return {kw.arg: ast.literal_eval(kw.value) if not isinstance(kw.value, ast.Call) else parse_literal(ast.unparse(kw.value))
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
        kwargs["policy_kwargs"] = parse_literal(kwargs["policy_kwargs"])
    for key in ("learning_rate", "clip_range"):
        if key in kwargs:
            kwargs[key] = _schedule(kwargs[key])
    noise_type, noise_std = zoo.get("noise_type"), float(zoo.get("noise_std", 0.1))
    if noise_type == "normal":
        kwargs["action_noise"] = NormalActionNoise(np.zeros(action_dim), noise_std * np.ones(action_dim))
    elif noise_type == "ornstein-uhlenbeck":
        kwargs["action_noise"] = OrnsteinUhlenbeckActionNoise(np.zeros(action_dim), noise_std * np.ones(action_dim))
    normalize = parse_literal(zoo.get("normalize", False))
    if normalize is True:
        normalize = {"norm_obs": True, "norm_reward": True}
    zoo["normalize"] = dict(normalize) if normalize else {}
    zoo["env_kwargs"] = parse_literal(zoo.get("env_kwargs") or {})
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
        from trailer_gym.rl.sb3_vec_env import NativeVecEnv

        venv = VecMonitor(NativeVecEnv(env_id, n_envs, **env_kwargs))
        if seed is not None:
            venv.seed(seed)
        return venv
    cls = {"dummy": DummyVecEnv, "subproc": SubprocVecEnv}[vec]
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, vec_env_cls=cls, env_kwargs=env_kwargs,
                        wrapper_class=_IgnoreSigintInWorker if vec == "subproc" else None)


class _IgnoreSigintInWorker(gym.Wrapper):
    """Built inside each SubprocVecEnv worker: Ctrl-C in a terminal signals the whole process group,
    and a worker killed by it would take the main process's interrupt-and-save down with it
    (the main process stops the run and closes the workers)."""

    def __init__(self, env):
        import multiprocessing

        if multiprocessing.parent_process() is not None:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        super().__init__(env)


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


INTERRUPTED_EXIT = 130  # the shell's status for a SIGINT: the run did not reach its step target


class RunError(Exception):
    """A run cannot start or resume (a missing or unreadable file, a reused run folder)."""


def vecnormalize_candidates(model: Path) -> list[Path]:
    """Where the VecNormalize statistics of a saved model live, in order of preference:
    rl_model_vecnormalize_<N>_steps.pkl beside a checkpoint, best_vecnormalize.pkl beside
    best_model.zip, vecnormalize.pkl beside model.zip (and as the fall-back of any model)."""
    m = re.match(r"(.*)_(\d+)_steps\.zip$", model.name)
    if m:
        return [model.with_name(f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")]
    if model.name == "best_model.zip":
        return [model.with_name("best_vecnormalize.pkl"), model.with_name("vecnormalize.pkl")]
    return [model.with_name("vecnormalize.pkl")]


def replay_buffer_of(model: Path) -> Path:
    m = re.match(r"(.*)_(\d+)_steps\.zip$", model.name)
    if m:
        return model.with_name(f"{m.group(1)}_replay_buffer_{m.group(2)}_steps.pkl")
    return model.with_name("replay_buffer.pkl")


def find_vecnormalize(model: Path, unnormalized: bool = False) -> Path | None:
    """The statistics file of ``model``; None only where ``unnormalized`` (the user says there is none)."""
    if unnormalized:
        return None
    for cand in vecnormalize_candidates(model):
        if cand.exists():
            return cand
    raise RunError(f"no VecNormalize statistics for {model}: looked for "
                   f"{', '.join(str(c) for c in vecnormalize_candidates(model))}; pass --unnormalized if the model "
                   "was trained without VecNormalize")


def load_vecnormalize(path: Path, venv=None):
    """VecNormalize.load (or the bare pickle without venv), with an unreadable file named."""
    from stable_baselines3.common.vec_env import VecNormalize

    try:
        if venv is None:
            with open(path, "rb") as fh:
                return pickle.load(fh)
        return VecNormalize.load(str(path), venv)
    except (EOFError, pickle.UnpicklingError, AttributeError, ValueError, TypeError, IndexError) as exc:
        raise RunError(f"{path}: not a readable VecNormalize file (truncated or corrupt?): "
                       f"{type(exc).__name__}: {exc}") from exc


def load_model(cls, path: Path, **kwargs):
    """cls.load with an unreadable archive named."""
    try:
        return cls.load(str(path), **kwargs)
    except (zipfile.BadZipFile, EOFError, pickle.UnpicklingError, KeyError, ValueError, RuntimeError) as exc:
        raise RunError(f"{path}: not a readable {cls.__name__} model (truncated or corrupt?): "
                       f"{type(exc).__name__}: {exc}") from exc


def new_run_dir(base: Path, name: str) -> Path:
    """A folder that did not exist before: mkdir is atomic, so concurrent runs cannot share one."""
    base.mkdir(parents=True, exist_ok=True)
    for k in range(1000):
        run = base / (name if k == 0 else f"{name}-{k}")
        try:
            run.mkdir()
            return run
        except FileExistsError:
            continue
    raise RunError(f"cannot create a new run folder {base / name}-*")


def _claim_run_dir(run_dir: str | Path) -> Path:
    run = Path(run_dir)
    if run.exists() and (run / "config.yml").exists():
        raise RunError(f"--run-dir {run} already holds a run (config.yml); runs are never overwritten: choose "
                       "a new folder (or leave --run-dir out for a unique one)")
    run.mkdir(parents=True, exist_ok=True)
    return run


class _SigintStop:
    """While active, the first SIGINT only raises a flag (checked by the StopOnInterrupt callback at
    the next environment step, so the model, its statistics and the replay buffer stay consistent);
    a second one raises KeyboardInterrupt as usual."""

    def __init__(self):
        self.requested = False
        self._previous = None

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        print("\nSIGINT: stopping at the next step and saving the run (press Ctrl-C again to abort without saving)",
              file=sys.stderr, flush=True)

    def __enter__(self):
        try:
            self._previous = signal.signal(signal.SIGINT, self._handler)
        except ValueError:  # not the main thread: no handler, Ctrl-C behaves as before
            self._previous = None
        return self

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return False


def _resumed_config(resume: Path) -> tuple[dict, Path | None]:
    """The saved run's config.yml (RUN/model.zip, RUN/best_model.zip or RUN/checkpoints/*.zip) and RUN."""
    for folder in (resume.parent, resume.parent.parent):
        if (folder / "config.yml").exists():
            return yaml.safe_load((folder / "config.yml").read_text()) or {}, folder
    return {}, None


def _is_own_state(resume: Path, run: Path | None) -> bool:
    """RUN/model.zip or RUN/checkpoints/<checkpoint>.zip: the run's latest (or an earlier) state, which a
    resume continues in RUN itself; best_model.zip (an agent picked by evaluation) starts a new run."""
    if run is None:
        return False
    return resume == run / "model.zip" or (resume.parent == run / "checkpoints" and
                                           re.match(r".*_\d+_steps\.zip$", resume.name) is not None)


def resume_model_path(resume: str | Path) -> Path:
    """The model file a ``--resume`` names: a .zip, or RUN (its model.zip)."""
    resume = Path(resume)
    if resume.is_dir():
        if not (resume / "model.zip").exists():
            hint = (f"; it holds {resume / 'best_model.zip'}: pass that file to start a new run from it "
                    "(the committed agents in agents/trained hold only best_model.zip and no replay buffer: SAC/TD3 "
                    "also need --fresh-replay-buffer)"
                    if (resume / "best_model.zip").exists() else "")
            raise RunError(f"--resume {resume}: no model.zip in this folder{hint}")
        resume = resume / "model.zip"
    if not resume.exists():
        raise RunError(f"--resume {resume}: no such model file")
    return resume


RUN_DEFAULTS = {"seed": 0, "vec": "native", "eval_freq": 10_000, "eval_episodes": 8, "checkpoint_freq": 50_000}


def train(env_id: str | None = None, algo: str | None = None, timesteps: int | None = None,
          n_envs: int | None = None, seed: int | None = None, vec: str | None = None,
          hyperparams: dict[str, Any] | None = None, run_dir: str | Path | None = None,
          progress_bar: bool = True, resume: str | Path | None = None, eval_freq: int | None = None,
          eval_episodes: int | None = None, checkpoint_freq: int | None = None, threads: int = 1, verbose: int = 0,
          command: str | None = None, conf_file: str | Path | None = None, unnormalized: bool = False,
          interrupted: list | None = None, fresh_replay_buffer: bool = False) -> Path:
    """Train one agent; returns the run folder (see the module docstring for its content).

    A new run: ``env_id`` (default TrailerSpeed-v0), ``algo`` (default ppo) and the settings left
    None take the defaults of ``RUN_DEFAULTS``. ``resume``: the run's own env, algorithm,
    hyperparameters and settings are taken over (a different ``env_id`` or ``algo`` is an error);
    from RUN/model.zip or a checkpoint of RUN the training continues in RUN itself (config.yml
    updated, command.txt appended, tensorboard continued in RUN/tb), unless ``run_dir`` names a new
    folder; from anything else (best_model.zip, a committed agent) it needs a new folder (``run_dir``
    or a fresh one under runs/).
    ``interrupted``: a list that gets True appended if SIGINT stopped the run (it is saved all the same).
    ``fresh_replay_buffer``: resume an off-policy model that has no saved replay buffer (e.g. a committed
    best_model.zip) with an empty one instead of refusing.
    """
    import torch
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
    from stable_baselines3.common.utils import set_random_seed

    torch.set_num_threads(max(1, threads))
    resumed, resumed_dir = {}, None
    if resume:
        resume = resume_model_path(resume)
        resumed, resumed_dir = _resumed_config(resume)
        if resumed.get("algo") and algo is not None and resumed["algo"] != algo:
            raise RunError(f"--resume {resume}: the run was trained with --algo {resumed['algo']}, not {algo} "
                           f"(leave --algo out to continue it)")
        if resumed.get("env_id") and env_id is not None and canonical_id(env_id) != resumed["env_id"]:
            raise RunError(f"--resume {resume}: the run was trained on --env {resumed['env_id']}, not "
                           f"{canonical_id(env_id)} (leave --env out to continue it)")
        algo = resumed.get("algo") or algo  # the algorithm and env are the saved run's
        env_id = resumed.get("env_id") or env_id
    env_id = canonical_id(env_id or DEFAULT_ENV)
    algo = algo or "ppo"
    given = {"seed": seed, "vec": vec, "eval_freq": eval_freq, "eval_episodes": eval_episodes,
             "checkpoint_freq": checkpoint_freq}
    settings = {k: v if v is not None else resumed.get(k, RUN_DEFAULTS[k]) for k, v in given.items()}
    seed, vec, eval_freq, eval_episodes, checkpoint_freq = (settings[k] for k in given)
    if resumed.get("hyperparams") and conf_file is None:
        hp = {**resumed["hyperparams"], **(hyperparams or {})}
    else:
        hp = load_hyperparams(algo, env_id, hyperparams, conf_file)
    if n_envs is not None:
        hp["n_envs"] = n_envs
    if timesteps is not None:
        hp["n_timesteps"] = timesteps
    hp["n_envs"], hp["n_timesteps"] = int(hp.get("n_envs", 1)), int(float(hp.get("n_timesteps", 1e5)))
    if hp["n_envs"] < 1 or hp["n_timesteps"] < 1:
        raise ValueError(f"n_envs and n_timesteps must be >= 1, got {hp['n_envs']} and {hp['n_timesteps']}")
    if unnormalized:
        hp["normalize"] = False
    stats_path = buffer_path = None
    if resume:  # every file the resume needs, checked before a run folder is made
        if parse_literal(hp.get("normalize", False)):
            stats_path = find_vecnormalize(resume)
        if algo in ("sac", "td3") and not fresh_replay_buffer:
            buffer_path = replay_buffer_of(resume)
            if not buffer_path.exists():
                raise RunError(f"--resume {resume}: its replay buffer {buffer_path} is missing (the run would "
                               "restart from an empty buffer; pass --fresh-replay-buffer to do that on purpose)")
    continue_in_place = bool(resume) and run_dir is None and _is_own_state(resume, resumed_dir)
    if continue_in_place:
        run = resumed_dir
    elif run_dir is None:
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
        run = new_run_dir(RUNS_DIR, f"{algo}_{env_id.split('/')[-1]}_s{seed}_{stamp}")
    else:
        run = _claim_run_dir(run_dir)
    config = {"env_id": env_id, "algo": algo, "seed": seed, "vec": vec, "n_timesteps": hp["n_timesteps"],
              "n_envs": hp["n_envs"], "eval_freq": eval_freq, "eval_episodes": eval_episodes, "eval_seed": EVAL_SEED,
              "checkpoint_freq": checkpoint_freq, "resume": str(resume) if resume else None,
              "hyperparams": hp, "versions": _versions()}
    cmd_line = (command or " ".join(shlex.quote(a) for a in sys.argv)) + "\n"
    if continue_in_place:
        config["resumed"] = [*resumed.get("resumed", []), str(resume)]
        config["resume"] = resumed.get("resume")
        with open(run / "command.txt", "a") as fh:
            fh.write(cmd_line)
        (run / "interrupted.txt").unlink(missing_ok=True)
    else:
        (run / "command.txt").write_text(cmd_line)
    (run / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))

    set_random_seed(seed)
    env_kwargs = parse_literal(hp.get("env_kwargs") or {})
    venv = make_vec(env_id, hp["n_envs"], seed, vec, env_kwargs)
    zoo, kwargs = split_hyperparams(hp, int(np.prod(venv.action_space.shape)))
    gamma = float(kwargs.get("gamma", 0.99))
    eval_venv = make_vec(env_id, min(eval_episodes, 8), EVAL_SEED, vec, zoo["env_kwargs"])
    cls = algo_class(algo)
    if resume:
        if stats_path is not None:
            venv = load_vecnormalize(stats_path, venv)
            venv.training = True
        model = load_model(cls, resume, env=venv, tensorboard_log=str(run / "tb"))
        model.set_random_seed(seed)
        if buffer_path is not None:
            try:
                model.load_replay_buffer(str(buffer_path))
            except (EOFError, pickle.UnpicklingError, ValueError, zipfile.BadZipFile) as exc:
                raise RunError(f"{buffer_path}: not a readable replay buffer (truncated or corrupt?): {exc}") from exc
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

    class StopOnInterrupt(BaseCallback):
        """Ends learn() at the step after a SIGINT. SB3 checks callbacks after counting the step and
        before storing it: off-policy, the step's transition is stored here as SB3 would have done
        next (nothing lost); on-policy, the unfinished rollout is never trained on, so its steps are
        taken off the step count (a resume collects them again)."""

        def __init__(self, flag: _SigintStop):
            super().__init__(0)
            self.flag = flag

        def _on_step(self) -> bool:
            if not self.flag.requested:
                return True
            loc = self.locals
            if "replay_buffer" in loc and "buffer_actions" in loc:
                self.model._store_transition(loc["replay_buffer"], loc["buffer_actions"], loc["new_obs"],
                                             loc["rewards"], loc["dones"], loc["infos"])
            elif "rollout_buffer" in loc and "n_steps" in loc:
                self.model.num_timesteps -= (loc["n_steps"] + 1) * self.training_env.num_envs
            return False

    with _SigintStop() as sigint:
        print(f"training {algo} on {env_id} for {remaining} steps: {run}", flush=True)
        model.learn(total_timesteps=remaining, callback=CallbackList([*cbs, StopOnInterrupt(sigint)]),
                    progress_bar=progress_bar, reset_num_timesteps=not resume, tb_log_name="tb")
        _save(model, run)
    if sigint.requested:
        (run / "interrupted.txt").write_text(
            f"interrupted by SIGINT at {model.num_timesteps} of {hp['n_timesteps']} steps\n"
            f"continue with: python train.py --resume {run / 'model.zip'}\n")
        print(f"interrupted at {model.num_timesteps} steps; saved in {run}; continue with: "
              f"python train.py --resume {run / 'model.zip'}", flush=True)
        if interrupted is not None:
            interrupted.append(True)
    venv.close()
    eval_venv.close()
    summary = evaluation_summary(run, env_id)
    (run / "summary.txt").write_text(summary + "\n")
    print(summary, flush=True)
    return run


def evaluation_summary(run: Path, env_id: str) -> str:
    """What the run's EvalCallback measured (evaluations.npz): the last and the best mean return over
    the fixed evaluation episodes, and how to evaluate the run against the baselines."""
    path = run / "evaluations.npz"
    how = f"compare with the baselines: python evaluate.py --env {env_id} --model {run}"
    if not path.exists():
        return f"evaluation: none ran (--eval-freq 0 or fewer steps than --eval-freq); {how}"
    data = np.load(path)
    steps, results = data["timesteps"], data["results"]  # results: (evaluations, episodes)
    if len(steps) == 0:
        return f"evaluation: none ran; {how}"
    means, stds = results.mean(axis=1), results.std(axis=1)
    best = int(np.argmax(means))
    lengths = data["ep_lengths"] if "ep_lengths" in data else None
    last_len = f", mean length {lengths[-1].mean():.0f} steps" if lengths is not None else ""
    return (f"evaluation ({results.shape[1]} episodes, seeds {EVAL_SEED}..{EVAL_SEED + results.shape[1] - 1}): "
            f"last at step {int(steps[-1])}: return {means[-1]:.4g} +- {stds[-1]:.2g}{last_len}; "
            f"best at step {int(steps[best])}: {means[best]:.4g} +- {stds[best]:.2g} (best_model.zip); {how}")


def _save(model, run: Path) -> None:
    """model.zip, vecnormalize.pkl and (off-policy) replay_buffer.pkl: everything a resume needs."""
    model.save(str(run / "model.zip"))
    vn = model.get_vec_normalize_env()
    if vn is not None:
        vn.save(str(run / "vecnormalize.pkl"))
    if hasattr(model, "save_replay_buffer") and getattr(model, "replay_buffer", None) is not None:
        model.save_replay_buffer(str(run / "replay_buffer.pkl"))


def _versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    return {"trailer_gym": str(trailer_gym.__version__), "stable_baselines3": str(stable_baselines3.__version__),
            "torch": str(torch.__version__), "gymnasium": str(gym.__version__), "python": sys.version.split()[0]}


# ---------------------------------------------------------------------------------------- CLI
def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def non_negative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text}")
    return value


RESUMED = "the resumed run's value, else"


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` shows every default (argparse.ArgumentDefaultsHelpFormatter), except a None one: those
    arguments say in their help what leaving them out means."""

    def _get_help_string(self, action):
        if action.default is None:
            return action.help
        return super()._get_help_string(action)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description="Train an SB3 agent on a trailer_gym env (see trailer_gym/rl/training.py "
                                            "and agents/README.md). With --resume, the arguments whose default "
                                            "names the resumed run come from its config.yml.",
                                formatter_class=DefaultsHelpFormatter)
    p.add_argument("--env", default=None, help=f"env id (namespace optional); default: {RESUMED} {DEFAULT_ENV}")
    p.add_argument("--algo", default=None, choices=["ppo", "sac", "td3"], help=f"algorithm; default: {RESUMED} ppo")
    p.add_argument("--timesteps", "-n", type=positive_int, default=None,
                   help="override n_timesteps (>= 1; with --resume the new total step target)")
    p.add_argument("--n-envs", type=positive_int, default=None, help="override n_envs (>= 1)")
    p.add_argument("--seed", type=int, default=None, help=f"training seed; default: {RESUMED} 0")
    p.add_argument("--vec", default=None, choices=["dummy", "subproc", "native"],
                   help=f"vector env; default: {RESUMED} native (dummy for non-trailer_gym ids)")
    p.add_argument("--hyperparams", "--params", nargs="*", default=[], metavar="KEY=VALUE",
                   help="override hyperparameters (values parsed as YAML)")
    p.add_argument("-conf", "--conf-file", default=None, help="hyperparameter file; default agents/hyperparams/ALGO.yml")
    p.add_argument("--run-dir", default=None, help="a new run folder; default runs/<algo>_<env>_s<seed>_<date>-<time>-<microseconds> (with --resume "
                        "RUN/model.zip or a checkpoint: RUN itself)")
    p.add_argument("--resume", default=None, metavar="PATH",
                   help="continue from a saved model: a checkpoint .zip, RUN/model.zip (also after Ctrl-C) or RUN")
    p.add_argument("--unnormalized", action="store_true",
                   help="the model was trained without VecNormalize (else missing statistics are an error)")
    p.add_argument("--fresh-replay-buffer", action="store_true",
                   help="--resume an SAC/TD3 model without a saved replay buffer (e.g. agents/trained/*/best_model.zip) "
                        "with an empty one")
    p.add_argument("--eval-freq", type=non_negative_int, default=None,
                   help=f"steps between evaluations (0: none); default: {RESUMED} {RUN_DEFAULTS['eval_freq']}")
    p.add_argument("--eval-episodes", type=positive_int, default=None,
                   help=f"episodes per evaluation; default: {RESUMED} {RUN_DEFAULTS['eval_episodes']}")
    p.add_argument("--checkpoint-freq", type=positive_int, default=None,
                   help=f"steps between checkpoints; default: {RESUMED} {RUN_DEFAULTS['checkpoint_freq']}")
    p.add_argument("--threads", type=positive_int, default=1, help="torch threads (1 keeps runs reproducible and light)")
    p.add_argument("--no-progress-bar", action="store_true", help="no tqdm progress bar")
    p.add_argument("--verbose", type=int, default=0, help="SB3 verbosity (0, 1, 2)")
    p.add_argument("--demo", action="store_true", help="the end-to-end demo (trailer_gym/rl/demo.py) instead of one run")
    return p


def main(argv: list[str] | None = None) -> Path | None:
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser().parse_args(argv)
    if args.demo:  # train.py runs trailer_gym.rl.demo itself (the demo imports this module, not the other way round)
        build_parser().error("--demo: run python train.py --demo (trailer_gym/rl/demo.py), not trailer_gym.rl.training.main")
    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    interrupted: list = []
    try:
        run = train(env_id=args.env, algo=args.algo, timesteps=args.timesteps, n_envs=args.n_envs, seed=args.seed,
                    vec=args.vec, hyperparams=parse_overrides(args.hyperparams), run_dir=args.run_dir,
                    progress_bar=not args.no_progress_bar, resume=args.resume, eval_freq=args.eval_freq,
                    eval_episodes=args.eval_episodes, checkpoint_freq=args.checkpoint_freq, threads=args.threads,
                    verbose=args.verbose, command="python train.py " + " ".join(shlex.quote(a) for a in argv),
                    conf_file=args.conf_file, unnormalized=args.unnormalized, interrupted=interrupted,
                    fresh_replay_buffer=args.fresh_replay_buffer)
    except RunError as exc:
        build_parser().exit(2, f"train.py: error: {exc}\n")
    print(f"run folder: {run}")
    if interrupted:
        sys.exit(INTERRUPTED_EXIT)
    return run
