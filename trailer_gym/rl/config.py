"""What a training run is configured from: the env id, the hyperparameter file, the run defaults and
the command line's value types.

Hyperparameters come from ``agents/hyperparams/<algo>.yml`` (rl-baselines3-zoo format: one entry
per env id with ``n_envs``, ``n_timesteps``, ``policy``, ``normalize`` and the algorithm's keyword
arguments; ``policy_kwargs`` / ``normalize`` may be Python-literal strings, learning rates
``lin_<x>`` linear schedules, ``noise_type`` / ``noise_std`` the TD3/SAC action noise, ``frame_stack``
the number of latest observations the policy sees side by side). Every key
can be overridden from the command line (``--hyperparams key=value``, the value parsed as YAML).
"""

from __future__ import annotations

import argparse
import ast
import re
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import trailer_gym  # noqa: F401  (registers the ids)
from trailer_gym.rl.paths import HYPERPARAMS_DIR
from trailer_gym.rl.residual_hyperparams import KEYS as RESIDUAL_KEYS

DEFAULT_ENV = "trailer_gym/TrailerSpeed-v0"
ALGOS = ("ppo", "sac", "td3", "recurrent_ppo", "tqc")  # sb3-contrib: RecurrentPPO (LSTM), TQC
OFF_POLICY = ("sac", "td3", "tqc")  # the algorithms with a replay buffer
RUN_DEFAULTS = {"seed": 0, "vec": "native", "eval_freq": 10_000, "eval_episodes": 8, "checkpoint_freq": 50_000}
ZOO_KEYS = {"n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "noise_type", "noise_std", "frame_stack",
            *RESIDUAL_KEYS}
# rl-zoo3 keys this trainer does not apply: refused by name rather than silently dropped
UNAPPLIED_ZOO_KEYS = {"env_wrapper": "wrap the env in its own registered id", "callback": "not supported",
                      "normalize_kwargs": "put the VecNormalize arguments in normalize itself"}


def canonical_id(env_id: str) -> str:
    """Accept ``TrailerSpeed-v0`` for ``trailer_gym/TrailerSpeed-v0``."""
    if env_id in gym.registry:
        return env_id
    namespaced = f"trailer_gym/{env_id}"
    if namespaced in gym.registry:
        return namespaced
    raise ValueError(f"unknown env id {env_id!r}")


# ---------------------------------------------------------------------------------------- hyperparameters
def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """``["key=value", ...]`` -> {key: value parsed as YAML}."""
    out: dict[str, Any] = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--hyperparams expects key=value, got {item!r}")
        key, value = item.split("=", 1)
        out[key.strip()] = yaml.safe_load(value)
    return out


def load_hyperparams(algo: str, env_id: str, overrides: dict[str, Any] | None = None,
                     path: str | Path | None = None) -> dict[str, Any]:
    """The entry of ``env_id`` in ``path`` (default agents/hyperparams/<algo>.yml), updated by ``overrides``."""
    path = Path(path) if path else HYPERPARAMS_DIR / f"{algo}.yml"
    with open(path) as fh:
        table = yaml.safe_load(fh)
    if env_id not in table:
        raise KeyError(f"{path} has no entry for {env_id}; known: {sorted(table)}")
    hp = dict(table[env_id])
    hp.update(overrides or {})
    return hp


def check_applied(hp: dict[str, Any], where: str) -> None:
    """Refuse the rl-zoo3 keys that this trainer would otherwise ignore."""
    for key, instead in UNAPPLIED_ZOO_KEYS.items():
        if key in hp:
            raise ValueError(f"{where}: hyperparameter {key!r} is not applied by trailer_gym's trainer ({instead})")


def frame_stack(hp: dict[str, Any]) -> int:
    """The number of observations the policy sees at once (rl-zoo3's ``frame_stack``; 1 without it)."""
    n = hp.get("frame_stack", 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:  # YAML's 4, not 4.0, "4" or true
        raise ValueError(f"hyperparameter frame_stack: must be an integer >= 1, got {n!r}")
    return n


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


# ---------------------------------------------------------------------------------------- command line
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


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` shows every default (argparse.ArgumentDefaultsHelpFormatter), except a None one: those
    arguments say in their help what leaving them out means."""

    def _get_help_string(self, action):
        if action.default is None:
            return action.help
        return super()._get_help_string(action)
