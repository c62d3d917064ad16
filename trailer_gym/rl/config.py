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
import difflib
import inspect
import numbers
import re
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import trailer_gym  # noqa: F401  (registers the ids)
from trailer_gym.common.validation import integer, one_of, real
from trailer_gym.rl.paths import HYPERPARAMS_DIR
from trailer_gym.rl.residual_hyperparams import KEYS as RESIDUAL_KEYS
from trailer_gym.rl.runs import RunError, algo_class

DEFAULT_ENV = "trailer_gym/TrailerSpeed-v0"
ALGOS = ("ppo", "sac", "td3", "recurrent_ppo", "tqc")  # sb3-contrib: RecurrentPPO (LSTM), TQC
OFF_POLICY = ("sac", "td3", "tqc")  # the algorithms with a replay buffer
RUN_DEFAULTS = {"seed": 0, "vec": "native", "eval_freq": 10_000, "eval_episodes": 8, "checkpoint_freq": 50_000}
ZOO_KEYS = {"n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "noise_type", "noise_std", "frame_stack",
            *RESIDUAL_KEYS}
# rl-zoo3 keys this trainer does not apply: refused by name rather than silently dropped
UNAPPLIED_ZOO_KEYS = {"env_wrapper": "wrap the env in its own registered id", "callback": "not supported",
                      "normalize_kwargs": "put the VecNormalize arguments in normalize itself"}
# algorithm arguments the trainer sets itself (a hyperparameter of that name would clash in cls(...))
TRAINER_SET_KEYS = {"seed": "--seed", "verbose": "--verbose", "tensorboard_log": "the run folder's tb/",
                    "env": "--env", "_init_setup_model": "SB3's own"}


class ConfigError(RunError, ValueError):
    """A run's configuration (command line, hyperparameter file or override) is invalid: found before a
    run or output folder is made. A RunError (train.py / evaluate.py answer it as a usage error, exit 2)
    and a ValueError (what Python callers caught before)."""


def canonical_id(env_id: str) -> str:
    """Accept ``TrailerSpeed-v0`` for ``trailer_gym/TrailerSpeed-v0``; an unknown id is a ConfigError
    listing the nearest registered ones."""
    if not isinstance(env_id, str):
        raise ConfigError(f"env id must be a string such as {DEFAULT_ENV!r}, got {env_id!r}")
    if env_id in gym.registry:
        return env_id
    namespaced = f"trailer_gym/{env_id}"
    if namespaced in gym.registry:
        return namespaced
    ours = sorted(k for k in gym.registry if k.startswith("trailer_gym/"))
    near = difflib.get_close_matches(namespaced, ours, n=3) or ours
    raise ConfigError(f"unknown env id {env_id!r}; trailer_gym ids{' nearest' if len(near) < len(ours) else ''}: "
                      f"{', '.join(k.split('/')[-1] for k in near)} (or any registered Gymnasium id)")


def env_arg(text: str) -> str:
    """argparse type of ``--env``: the canonical id, else a usage error naming the option."""
    try:
        return canonical_id(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


# ---------------------------------------------------------------------------------------- hyperparameters
def parse_override(item: str) -> tuple[str, Any]:
    """``"key=value"`` -> (key, value parsed as YAML); a ConfigError naming --hyperparams otherwise."""
    key, eq, value = str(item).partition("=")
    if not eq or not key.strip():
        raise ConfigError(f"--hyperparams expects KEY=VALUE (e.g. gamma=0.99), got {item!r}")
    try:
        return key.strip(), yaml.safe_load(value)
    except yaml.YAMLError as exc:
        raise ConfigError(f"--hyperparams {item!r}: the value is not YAML: {' '.join(str(exc).split())}") from None


def override_arg(text: str) -> str:
    """argparse type of each ``--hyperparams`` item: ``KEY=VALUE`` with a YAML value (kept as text,
    ``parse_overrides`` reads it), else a usage error."""
    try:
        parse_override(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """``["key=value", ...]`` -> {key: value parsed as YAML}."""
    return dict(parse_override(item) for item in items or [])


def read_hyperparams_file(path: str | Path) -> dict:
    """A hyperparameter file's table {env id: {key: value}}; a ConfigError naming the file otherwise."""
    try:
        with open(path) as fh:
            table = yaml.safe_load(fh)
    except OSError as exc:  # missing, a folder, unreadable
        raise ConfigError(f"hyperparameter file {str(path)!r}: cannot read it ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"hyperparameter file {str(path)!r}: not YAML: {' '.join(str(exc).split())}") from None
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise ConfigError(f"hyperparameter file {str(path)!r}: must map env ids to mappings of hyperparameters "
                          f"(agents/hyperparams/ppo.yml's format), got {type(table).__name__}")
    return table


def conf_file_arg(text: str) -> str:
    """argparse type of ``--conf-file``: a readable hyperparameter file, else a usage error."""
    try:
        read_hyperparams_file(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def load_hyperparams(algo: str, env_id: str, overrides: dict[str, Any] | None = None,
                     path: str | Path | None = None) -> dict[str, Any]:
    """The entry of ``env_id`` in ``path`` (default agents/hyperparams/<algo>.yml), updated by ``overrides``."""
    path = Path(path) if path else HYPERPARAMS_DIR / f"{algo}.yml"
    table = read_hyperparams_file(path)
    if env_id not in table:
        raise ConfigError(f"hyperparameter file {str(path)!r} has no entry for {env_id}; known: {sorted(table)}")
    hp = dict(table[env_id])
    hp.update(overrides or {})
    return hp


def check_applied(hp: dict[str, Any], where: str) -> None:
    """Refuse the rl-zoo3 keys that this trainer would otherwise ignore."""
    for key, instead in UNAPPLIED_ZOO_KEYS.items():
        if key in hp:
            raise ConfigError(f"{where}: hyperparameter {key!r} is not applied by trailer_gym's trainer ({instead})")


def frame_stack(hp: dict[str, Any]) -> int:
    """The number of observations the policy sees at once (rl-zoo3's ``frame_stack``; 1 without it)."""
    n = hp.get("frame_stack", 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:  # YAML's 4, not 4.0, "4" or true
        raise ConfigError(f"hyperparameter frame_stack: must be an integer >= 1, got {n!r}")
    return n


# ---------------------------------------------------------------------------------------- value checks
def _number(value: Any) -> Any:
    """A numeric string as its float: PyYAML reads 3e-4 and 1e6 (no dot) as strings (rl-zoo3's files write
    ``!!float 1e6`` for that; a ``--hyperparams n_timesteps=1e6`` cannot)."""
    if isinstance(value, str) and re.fullmatch(r"\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*", value):
        return float(value)
    return value


def _count(name: str, value: Any, low: int) -> int:
    """An integer >= low; a whole float (rl-zoo3's ``!!float 1e5``, Ray Tune's quniform) counts, 2.7 does not."""
    value = _number(value)
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, numbers.Integral)) and \
            float(value).is_integer():
        value = int(value)
    return integer(name, value, low)


def _rate(name: str, value: Any) -> Any:
    """A finite number > 0 or rl-zoo3's linear schedule ``lin_<start>`` (start finite > 0); kept as given
    (``split_hyperparams`` turns it into SB3's float or schedule)."""
    if isinstance(value, str) and value.startswith("lin_"):
        real(f"{name} (lin_<start>) start", _number(value[4:]), 0.0, low_open=True)
        return value
    real(name, _number(value), 0.0, low_open=True)
    return value


def _train_freq(name: str, value: Any) -> Any:
    """SB3's off-policy ``train_freq``: a count >= 1 of steps, or (count, "step" | "episode") (rl-zoo3's YAML
    list form becomes the tuple SB3 takes). 0 failed late, in SB3's collect_rollouts (an AssertionError after the
    run folder was made)."""
    value = parse_literal(value)
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise ValueError(f"{name} must be an integer >= 1 or [integer >= 1, 'step' | 'episode'], got {value!r}")
        return _count(f"{name}[0]", value[0], 1), one_of(f"{name}[1]", value[1], ("step", "episode"))
    return _count(name, value, 1)


def _gradient_steps(name: str, value: Any) -> int:
    """SB3's ``gradient_steps``: -1 (as many as env steps collected) or a count >= 1 (0 trains nothing)."""
    try:
        steps = _count(name, value, -1)
    except (TypeError, ValueError):
        steps = 0
    if steps == 0:
        raise ValueError(f"{name} must be -1 (one per env step collected) or an integer >= 1, got {value!r}")
    return steps


def _ent_coef(name: str, value: Any) -> Any:
    """The entropy coefficient: a finite number >= 0, or SAC / TQC's learned one, ``auto`` or ``auto_<init>``
    (init finite > 0; SB3 takes its log). Kept as given."""
    if isinstance(value, str) and value.startswith("auto"):
        if value != "auto":
            if not value.startswith("auto_"):
                raise ValueError(f"{name} must be a finite number >= 0.0, 'auto' or 'auto_<init>', got {value!r}")
            real(f"{name} (auto_<init>) init", _number(value[5:]), 0.0, low_open=True)
        return value
    real(name, _number(value), 0.0)
    return value


# key -> check of its value (returning the value train() uses). Ranges: SB3's argument docs.
VALUE_CHECKS = {
    # counts of envs, env steps, samples or passes: integers >= 1
    **{key: (lambda name, v: _count(name, v, 1))
       for key in ("n_envs", "n_timesteps", "n_steps", "batch_size", "buffer_size", "n_epochs")},
    "learning_starts": lambda name, v: _count(name, v, 0),  # 0: learn from the first step
    "learning_rate": _rate,
    "clip_range": _rate,  # PPO's clipping epsilon, also a schedule in rl-zoo3
    "gamma": lambda name, v: real(name, _number(v), 0.0, 1.0, low_open=True),  # a discount: > 1 diverges
    "gae_lambda": lambda name, v: real(name, _number(v), 0.0, 1.0),  # GAE's lambda (Schulman et al. 2016)
    "tau": lambda name, v: real(name, _number(v), 0.0, 1.0, low_open=True),  # soft update: 1 = hard copy
    "noise_std": lambda name, v: real(name, _number(v), 0.0),  # the action noise's std (action units)
    "noise_type": lambda name, v: one_of(name, v, ("normal", "ornstein-uhlenbeck")),  # split_hyperparams' two
    "train_freq": _train_freq,
    "gradient_steps": _gradient_steps,
    "ent_coef": _ent_coef,
}


def algo_keys(algo: str) -> set[str]:
    """The hyperparameters ``algo`` takes: its class's keyword arguments (less those the trainer sets),
    plus the rl-zoo3 / trailer_gym keys the trainer consumes itself (``ZOO_KEYS``)."""
    params = set(inspect.signature(algo_class(algo).__init__).parameters) - {"self", "policy"}
    return (params - set(TRAINER_SET_KEYS)) | ZOO_KEYS


def check_hyperparams(hp: dict[str, Any], algo: str, where: str) -> dict[str, Any]:
    """``hp`` with every key known to ``algo`` (``algo_keys``) and the values of ``VALUE_CHECKS`` in
    range (counts as int); a ConfigError naming the key and its range, or the nearest valid keys, else.
    Called before a run folder is made."""
    valid, cls = algo_keys(algo), algo_class(algo).__name__
    for key in hp:
        if key in TRAINER_SET_KEYS:
            raise ConfigError(f"{where}: hyperparameter {key!r} is set by train.py itself ({TRAINER_SET_KEYS[key]})")
        if key not in valid:
            near = difflib.get_close_matches(str(key), sorted(valid), n=3)
            raise ConfigError(f"{where}: unknown hyperparameter {key!r} (neither an argument of {cls} "
                              f"nor a key train.py reads itself); "
                              + (f"nearest: {', '.join(near)}" if near else f"valid: {', '.join(sorted(valid))}"))
    out = dict(hp)
    for key, check in VALUE_CHECKS.items():
        if key in out:
            try:
                value = check(f"hyperparameter {key}", out[key])
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"{where}: {exc}") from None
            out[key] = value  # counts as int ("1e6" -> 1000000), YAML's "1e-3" strings as float
    env_kwargs = parse_literal(out.get("env_kwargs") or {})
    if not isinstance(env_kwargs, dict):
        raise ConfigError(f"{where}: hyperparameter env_kwargs must be a mapping of env arguments, got {env_kwargs!r}")
    return out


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
    return _number(value)  # check_hyperparams' VALUE_CHECKS (_rate) has checked it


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
