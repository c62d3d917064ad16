"""Run folders: creating one that no other run shares, finding what a saved model needs (its
VecNormalize statistics, its replay buffer, its run's config.yml), loading it with unreadable files
named, saving the state a resume needs, and summarising the run's evaluations.

A run folder (``runs/<algo>_<env>_s<seed>_<time>_<microseconds>`` or ``--run-dir``) holds config.yml
(the resolved configuration), command.txt, tb/, checkpoints/ (``rl_model_<N>_steps.zip`` with
``rl_model_vecnormalize_<N>_steps.pkl`` and, off-policy, ``rl_model_replay_buffer_<N>_steps.pkl``),
best_model.zip + best_vecnormalize.pkl, evaluations.npz, model.zip, vecnormalize.pkl and (SAC, TD3, TQC)
replay_buffer.pkl.
"""

from __future__ import annotations

import pickle
import re
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

import trailer_gym
from trailer_gym.rl.protocol import VALIDATION_SEED

CHECKPOINT = re.compile(r"(.*)_(\d+)_steps\.zip$")  # SB3 CheckpointCallback's model files


class RunError(Exception):
    """A run cannot start or resume (a missing or unreadable file, a reused run folder)."""


def algo_class(algo: str):
    """The SB3 class of ``ppo``, ``sac`` or ``td3``; sb3-contrib's RecurrentPPO or TQC for ``recurrent_ppo``
    or ``tqc``."""
    if algo in ("recurrent_ppo", "tqc"):  # RecurrentPPO: memory stands in for the sensors' hidden state
        from sb3_contrib import TQC, RecurrentPPO

        return {"recurrent_ppo": RecurrentPPO, "tqc": TQC}[algo]
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]


# ---------------------------------------------------------------------------------------- saved state
def vecnormalize_candidates(model: Path) -> list[Path]:
    """Where the VecNormalize statistics of a saved model live, in order of preference:
    rl_model_vecnormalize_<N>_steps.pkl beside a checkpoint, best_vecnormalize.pkl beside
    best_model.zip, vecnormalize.pkl beside model.zip (and as the fall-back of any model)."""
    m = CHECKPOINT.match(model.name)
    if m:
        return [model.with_name(f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")]
    if model.name == "best_model.zip":
        return [model.with_name("best_vecnormalize.pkl"), model.with_name("vecnormalize.pkl")]
    return [model.with_name("vecnormalize.pkl")]


def replay_buffer_of(model: Path) -> Path:
    """The replay buffer saved with ``model`` (a checkpoint's own, else replay_buffer.pkl beside it)."""
    m = CHECKPOINT.match(model.name)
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


def load_replay_buffer(model, path: Path) -> None:
    """model.load_replay_buffer with an unreadable file named."""
    try:
        model.load_replay_buffer(str(path))
    except (EOFError, pickle.UnpicklingError, ValueError, zipfile.BadZipFile) as exc:
        raise RunError(f"{path}: not a readable replay buffer (truncated or corrupt?): {exc}") from exc


def save_state(model, run: Path) -> None:
    """model.zip, vecnormalize.pkl and (off-policy) replay_buffer.pkl: everything a resume needs."""
    model.save(str(run / "model.zip"))
    vn = model.get_vec_normalize_env()
    if vn is not None:
        vn.save(str(run / "vecnormalize.pkl"))
    if hasattr(model, "save_replay_buffer") and getattr(model, "replay_buffer", None) is not None:
        model.save_replay_buffer(str(run / "replay_buffer.pkl"))


# ---------------------------------------------------------------------------------------- folders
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


def claim_run_dir(run_dir: str | Path) -> Path:
    """``--run-dir``: created if needed, refused if it holds a run already (runs are never overwritten)."""
    run = Path(run_dir)
    if run.exists() and (run / "config.yml").exists():
        raise RunError(f"--run-dir {run} already holds a run (config.yml); runs are never overwritten: choose "
                       "a new folder (or leave --run-dir out for a unique one)")
    run.mkdir(parents=True, exist_ok=True)
    return run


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


def resumed_config(resume: Path) -> tuple[dict, Path | None]:
    """The saved run's config.yml (RUN/model.zip, RUN/best_model.zip or RUN/checkpoints/*.zip) and RUN."""
    for folder in (resume.parent, resume.parent.parent):
        if (folder / "config.yml").exists():
            return yaml.safe_load((folder / "config.yml").read_text()) or {}, folder
    return {}, None


def is_latest_state(resume: Path, run: Path | None) -> bool:
    """RUN/model.zip or RUN/checkpoints/<checkpoint>.zip: the run's latest (or an earlier) state, which a
    resume continues in RUN itself; best_model.zip (an agent picked by evaluation) starts a new run."""
    if run is None:
        return False
    return resume == run / "model.zip" or (resume.parent == run / "checkpoints" and
                                           CHECKPOINT.match(resume.name) is not None)


def versions() -> dict[str, str]:
    """The package versions a run was trained with (written to config.yml)."""
    import stable_baselines3
    import torch

    return {"trailer_gym": str(trailer_gym.__version__), "stable_baselines3": str(stable_baselines3.__version__),
            "torch": str(torch.__version__), "gymnasium": str(gym.__version__), "python": sys.version.split()[0]}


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
    return (f"evaluation ({results.shape[1]} episodes, seeds {VALIDATION_SEED}..{VALIDATION_SEED + results.shape[1] - 1}): "
            f"last at step {int(steps[-1])}: return {means[-1]:.4g} +- {stds[-1]:.2g}{last_len}; "
            f"best at step {int(steps[best])}: {means[best]:.4g} +- {stds[best]:.2g} (best_model.zip); {how}")
