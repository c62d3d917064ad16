"""Evaluate trained models and baselines on the same held-out episodes (``python evaluate.py``).

Every controller runs on one native vector env whose member i is seeded ``seed + i`` (one episode
each; default seeds the test block, ``protocol.TEST_SEED`` on), so all controllers meet exactly the
same vehicles, speeds and obstacles. The per-episode metrics and the table (results.md,
results.csv) come from ``trailer_gym.rl.metrics``. Plots: time histories of every controller on the same
episode (seed ``seed``; psi, phi, speed or c1, wheel loads) and a success map over (v0, d0) per
controller (reset options on a grid, ``--map-reps`` seeds per cell; success:
``metrics.SUCCESS_DEFINITION``). ``--video`` records one episode per controller with RecordVideo
where the env can render (guarded).
"""

from __future__ import annotations

import argparse
import inspect
import sys
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
import yaml
from stable_baselines3.common.vec_env.stacked_observations import StackedObservations

import trailer_gym  # noqa: F401

from trailer_gym.rl.baselines import BASELINE_NAMES, DEFAULT_BASELINES, KNOWS, is_baseline, is_damper, make_baseline
from trailer_gym.envs.suitcase_task import OBSERVABLE_NAMES
from trailer_gym.rl.config import (ALGOS, ConfigError, DefaultsHelpFormatter, canonical_id, env_arg, frame_stack,
                                   non_negative_int, parse_literal, positive_int)
from trailer_gym.rl.metrics import SUCCESS_DEFINITION, Rollout, episode_metrics, still_snaking, write_table
from trailer_gym.rl.protocol import TEST_SEED
from trailer_gym.rl.residual import ResidualAction
from trailer_gym.rl.residual_hyperparams import residual_settings
from trailer_gym.rl.runs import RunError, algo_class, find_vecnormalize, load_model, load_vecnormalize


# ---------------------------------------------------------------------------------------- controllers

def default_obs_mode(env_id: str) -> str | None:
    """The obs_mode an env id uses without arguments (the realistic ids: "sensors"), from its signature."""
    from gymnasium.envs.registration import load_env_creator

    creator = load_env_creator(gym.spec(canonical_id(env_id)).entry_point)
    param = inspect.signature(creator).parameters.get("obs_mode")
    return None if param is None else param.default


class ControllerState(NamedTuple):
    """What a ModelController carries from one step to the next (each None where the model has none)."""

    model: Any  # the policy's own (RecurrentPPO's LSTM state)
    base: np.ndarray | None  # the residual's baseline's memory
    frames: StackedObservations | None  # the latest ``frame_stack`` observations, as VecFrameStack keeps them


class ModelController:
    """An SB3 model plus its VecNormalize observation statistics, with the baselines' predict.

    The statistics must exist (``best_vecnormalize.pkl`` beside best_model.zip, ``vecnormalize.pkl``
    beside model.zip, ``rl_model_vecnormalize_<N>_steps.pkl`` beside a checkpoint) unless
    ``unnormalized`` says the model was trained without VecNormalize: a model fed raw observations
    that it learned normalised gives meaningless numbers, so a missing file is an error, and an
    unreadable one names the file."""

    def __init__(self, path: str | Path, name: str | None = None, unnormalized: bool = False):
        path = Path(path)
        run = path if path.is_dir() else path.parent
        if path.is_dir():
            zips = [path / "best_model.zip", path / "model.zip"]
            path = next((z for z in zips if z.exists()), None)
            if path is None:
                raise FileNotFoundError(f"no best_model.zip or model.zip in {run}")
        elif not path.exists():
            raise FileNotFoundError(f"no model file {path}")
        stats_path = find_vecnormalize(path, unnormalized)
        config_dir = run.parent if run.name == "checkpoints" else run
        self.config = (yaml.safe_load((config_dir / "config.yml").read_text())
                       if (config_dir / "config.yml").exists() else {})
        algo = self.config.get("algo")
        candidates = [algo] if algo else list(ALGOS)
        last = None
        for a in candidates:
            cls = algo_class(a)
            try:
                model = load_model(cls, path, device="cpu")
            except Exception as exc:  # noqa: BLE001 - try the next algorithm
                last = exc
                continue
            # guessing, the policy decides: SAC.load takes a TQC file (and TQC.load a SAC one) without complaint
            if algo or type(model.policy) in cls.policy_aliases.values():
                self.model = model
                break
            last = TypeError(f"its policy is a {type(model.policy).__name__}, not {a}'s")
        else:
            raise RuntimeError(f"cannot load {path}: {last}")
        self.obs_rms = None
        if stats_path is not None:
            self.vecnorm = load_vecnormalize(stats_path)
            self.obs_rms = self.vecnorm if self.vecnorm.norm_obs else None
        self.name = name or (run.name if path.name in ("best_model.zip", "model.zip") else path.stem)
        hp = self.config.get("hyperparams") or {}
        self.residual_settings = residual_settings(hp)
        self.residual = None  # bound to an env's task by attach()
        self.n_stack = frame_stack(hp)

    def attach(self, env, env_id: str) -> None:
        """Check ``env`` (``check_env``) and bind a residual agent's baseline to its task."""
        self.check_id(env_id)  # before the baseline is bound: a wrong env is named as such
        if self.residual_settings is not None:
            s = self.residual_settings
            self.residual = ResidualAction(make_baseline(s.base, env, env_id), s.scale, **s.switches())
        self.check_env(env, env_id)

    def check_id(self, env_id: str) -> None:
        trained_id = self.config.get("env_id")
        if trained_id and canonical_id(trained_id) != canonical_id(env_id):
            raise RunError(f"model {self.name} was trained on {trained_id}, not {env_id}: pass --env {trained_id}")

    def check_env(self, env, env_id: str) -> None:
        """Refuse an env the model was not trained for (another id, another obs_mode or observation
        shape) with a message naming what the model expects, before a broadcast error could."""
        self.check_id(env_id)
        trained_id = self.config.get("env_id")
        env_kwargs = (self.config.get("hyperparams") or {}).get("env_kwargs") or {}
        if isinstance(env_kwargs, str):
            env_kwargs = parse_literal(env_kwargs) or {}
        expected_mode = env_kwargs.get("obs_mode", default_obs_mode(trained_id or env_id)) if self.config else None
        task = getattr(env, "task", None) or getattr(getattr(env, "unwrapped", None), "task", None)
        config = getattr(task, "config", None)
        mode = getattr(config, "obs_mode", None)
        odometer, expected_odometer = getattr(config, "observe_distance", False), env_kwargs.get("observe_distance", False)
        space = getattr(env, "single_observation_space", None) or env.observation_space
        model_shape = (self.model.observation_space.shape[0] // self.n_stack,)  # one frame
        if self.residual is not None and self.residual.extra:  # residual_observe: the base's entries follow the env's
            model_shape = (model_shape[0] - self.residual.extra,)
        if (expected_mode is not None and mode is not None and expected_mode != mode) or \
                odometer != expected_odometer or tuple(space.shape) != model_shape:
            expected = expected_mode or "the one giving observations of shape " + str(model_shape)
            hint = f"obs_mode: {expected_mode or 'full'}" + (", observe_distance: true" if expected_odometer else "")
            raise RunError(f"model {self.name} was trained with obs_mode {expected!r}, observe_distance "
                           f"{expected_odometer} (observations of shape {model_shape}), but the env has obs_mode "
                           f"{mode!r}, observe_distance {odometer} (shape {tuple(space.shape)}): evaluate it with "
                           f"--env-kwargs '{{{hint}}}'")

    def predict(self, obs, state: ControllerState | None = None, episode_start=None, deterministic: bool = True):
        """The model's action; a residual agent's (config ``residual``): its baseline's plus the
        correction. The model sees what it saw in training: the observation (a residual's with the
        baseline's entries appended), its latest ``frame_stack`` stacked (a new episode's with zeros
        before its first), normalised."""
        if self.residual_settings is not None and self.residual is None:
            raise RunError(f"model {self.name} corrects baseline {self.residual_settings.base!r}: attach(env, env_id) "
                           "binds that baseline to an env first")
        seen = np.asarray(obs, dtype=np.float32)
        model_state, base_state, frames = state if state is not None else ControllerState(None, None, None)
        if self.residual is not None:
            base, base_state = self.residual.propose(seen, base_state, episode_start)
            seen = self.residual.observation(seen, base, base_state)
        if self.n_stack > 1:
            seen, frames = self.stack(seen, frames, episode_start)
        action, model_state = self.model.predict(self.normalize(seen), state=model_state, episode_start=episode_start,
                                                 deterministic=deterministic)
        if self.residual is not None:
            action = self.residual.combine(base, action, base_state)
        return action, ControllerState(model_state, base_state, frames)

    def stack(self, seen: np.ndarray, frames: StackedObservations | None, episode_start) -> tuple:
        """``seen`` appended to ``frames`` (SB3's VecFrameStack buffer), or a new stack for a new batch."""
        batch = seen.reshape(-1, seen.shape[-1])
        if frames is None:
            space = gym.spaces.Box(-np.inf, np.inf, batch.shape[1:], np.float32)
            frames = StackedObservations(len(batch), self.n_stack, space)
            stacked = frames.reset(batch)
        else:
            starts = np.zeros(len(batch), bool) if episode_start is None else np.asarray(episode_start, bool)
            # a finished episode's last observation is not needed here (update warns without one)
            stacked, _ = frames.update(batch, starts, [{"terminal_observation": frame} for frame in batch])
        return stacked.reshape(seen.shape[:-1] + (stacked.shape[-1],)).copy(), frames

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        return self.obs_rms.normalize_obs(obs).astype(np.float32) if self.obs_rms is not None else obs


def make_controller(spec: str, env, env_id: str, unnormalized: bool = False):
    """A baseline by name (``BASELINE_NAMES``, ``constant:<c1>``) or a model (run folder or .zip), optionally
    labelled ``LABEL=...``; anything else is an error listing the valid baseline names."""

    label, _, target = spec.partition("=") if "=" in spec and not spec.startswith("constant:") else ("", "", spec)
    if not is_baseline(target) and not Path(target).exists():
        raise RunError(f"--model {spec!r}: neither a baseline ({baseline_help()}) nor an existing run folder or "
                       "model .zip")
    try:
        if is_baseline(target):
            ctl = make_baseline(target, env, env_id)
        else:
            ctl = ModelController(target, unnormalized=unnormalized)
            ctl.attach(env, env_id)
    except ValueError as exc:  # a baseline (a model's residual one) this env refuses, e.g. constant:<c1> off range
        raise RunError(f"--model {spec!r}: {exc}") from exc
    if label:
        ctl.name = label
    return ctl


def baseline_help() -> str:
    """The valid baseline names, per env id (for messages and --help)."""
    per_env = "; ".join(f"{k.split('/')[-1]}: {', '.join(v)}" for k, v in DEFAULT_BASELINES.items())
    knows = "; ".join(f"{name}: {KNOWS[name]}" for name in sorted(KNOWS))
    return f"{', '.join(sorted(BASELINE_NAMES))} or constant:<c1 N s/m> (damper); defaults {per_env}; what each knows: {knows}"


def check_inputs(env_id: str, specs: list[str], env_kwargs: dict, unnormalized: bool = False) -> dict:
    """The env (``env_kwargs``) and every controller built once on a one-member vector env, so that a bad
    --env-kwargs (ConfigError) or --model (RunError) is refused before anything is written. Returns the
    models by spec, loaded once for the rollouts (a baseline is bound to its env: each rollout builds its own)."""
    try:
        venv = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point", **env_kwargs)
    except (TypeError, ValueError, gym.error.Error) as exc:
        raise ConfigError(f"--env-kwargs {env_kwargs!r}: {exc}" if env_kwargs else f"--env {env_id}: {exc}") from exc
    try:
        controllers = {spec: make_controller(spec, venv, env_id, unnormalized) for spec in specs}
    finally:
        venv.close()
    return {spec: ctl for spec, ctl in controllers.items() if isinstance(ctl, ModelController)}


def env_kwargs_arg(text: str) -> dict:
    """argparse type of ``--env-kwargs``: a YAML mapping of env arguments (empty: none), else a usage error."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise argparse.ArgumentTypeError(f"not YAML: {' '.join(str(exc).split())}") from None
    if value is None:
        return {}
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise argparse.ArgumentTypeError(f"must be a YAML mapping of env arguments such as '{{obs_mode: sensors}}', "
                                         f"got {text!r}")
    return value


# ---------------------------------------------------------------------------------------- rollouts
def reset_members(venv, seeds: list[int], options: list[dict | None] | None = None) -> np.ndarray:
    """Reset member i of a trailer_gym native vector env with seed i and its own options."""
    obs, _ = venv.reset_members(seeds, options or [None] * venv.num_envs)
    return obs


def _true_angles(task) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(task, "x"):
        return task.x[:, 0].copy(), task.x[:, 2].copy()
    psi, phi = OBSERVABLE_NAMES.index("psi"), OBSERVABLE_NAMES.index("phi")  # the suitcase's
    return task.observables[:, psi].copy(), task.observables[:, phi].copy()


def rollout(env_id: str, controller_spec: str, seeds: list[int], options: list[dict | None] | None = None,
            env_kwargs: dict | None = None, controller=None, unnormalized: bool = False) -> tuple[Rollout, Any]:
    """One episode per member (member i: seeds[i], options[i]); records the histories of all."""
    n = len(seeds)
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **(env_kwargs or {}))
    ctl = controller or make_controller(controller_spec, venv, env_id, unnormalized)
    if isinstance(ctl, ModelController):
        ctl.attach(venv, env_id)
    obs = reset_members(venv, seeds, options)
    task = venv.task
    damper = is_damper(task)
    dt = task.config.control_dt
    alive = np.ones(n, bool)
    failed = np.zeros(n, bool)
    returns = np.zeros(n)
    length = np.zeros(n, dtype=int)
    causes = [""] * n
    hist = {k: [] for k in ("psi", "phi", "speed", "c1", "acceleration", "load_transfer", "load_right", "load_left",
                            "alive")}
    state, start = None, np.ones(n, bool)
    for _ in range(venv.max_episode_steps):
        action, state = ctl.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(n, bool)
        obs, r, term, trunc, info = venv.step(np.asarray(action, dtype=np.float32).reshape(n, -1))
        psi, phi = _true_angles(task)
        returns += np.where(alive, r, 0.0)
        length += alive
        for i in np.flatnonzero(alive & term):
            causes[i] = info["termination_cause"][i]
        failed |= alive & term
        hist["alive"].append(alive.copy())
        hist["psi"].append(psi)
        hist["phi"].append(phi)
        hist["speed"].append(np.asarray(info["speed"], float))
        hist["acceleration"].append(np.asarray(info.get("acceleration", np.zeros(n)), float))
        hist["c1"].append(np.asarray(info.get("c1", np.full(n, np.nan)), float))
        hist["load_transfer"].append(np.asarray(info.get("load_transfer", np.full(n, np.nan)), float))
        loads = getattr(task, "loads", None)
        hist["load_right"].append(loads[:, 0].copy() if loads is not None else np.full(n, np.nan))
        hist["load_left"].append(loads[:, 1].copy() if loads is not None else np.full(n, np.nan))
        alive &= ~(term | trunc)
        if not alive.any():
            break
    venv.close()
    return Rollout(dt, returns, failed, causes, length, {k: np.array(v) for k, v in hist.items()}, damper), ctl


# ---------------------------------------------------------------------------------------- plots
def plot_histories(histories: dict[str, Rollout], out: Path, member: int = 0, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(histories.values()))
    damper = first.damper
    has_loads = np.isfinite(first.hist["load_right"]).any()
    panels = ["psi", "phi", "c1" if damper else "speed"] + (["loads"] if has_loads else [])
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for name, ro in histories.items():
        h = ro.hist
        L = max(1, int(ro.length[member]))
        t = np.arange(1, L + 1) * ro.dt
        for ax, p in zip(axes, panels):
            if p in ("psi", "phi"):
                ax.plot(t, np.degrees(h[p][:L, member]), label=name)
            elif p == "loads":
                line, = ax.plot(t, h["load_right"][:L, member] / 1000, label=f"{name} right")
                ax.plot(t, h["load_left"][:L, member] / 1000, "--", color=line.get_color(), label=f"{name} left")
            else:
                ax.plot(t, h[p][:L, member], label=name)
    labels = {"psi": "yaw psi [deg]", "phi": "roll phi [deg]", "speed": "speed v [m/s]", "c1": "damper c1 [N s/m]",
              "loads": "wheel loads [kN]"}
    for ax, p in zip(axes, panels):
        ax.set_ylabel(labels[p])
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    path = out / "time_histories.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def map_grid(env_id: str, nv: int, nd: int) -> tuple[np.ndarray, np.ndarray]:
    if "Suitcase" in env_id:
        return np.linspace(1.0, 2.0, nv), np.linspace(0.005, 0.04, nd)
    if "Damper" in env_id:
        return np.linspace(12.0, 26.0, nv), np.linspace(0.05, 0.25, nd)
    return np.linspace(15.0, 27.0, nv), np.linspace(0.05, 0.25, nd)


def cell_extent(x: np.ndarray, y: np.ndarray) -> list[float]:
    """imshow extent that centres each cell on its grid value (half a spacing beyond the end points)."""
    def edges(g):
        g = np.asarray(g, float)
        half = (g[1] - g[0]) / 2 if g.size > 1 else max(abs(g[0]) * 0.05, 0.5)
        return [g[0] - half, g[-1] + half]

    return [*edges(x), *edges(y)]


def success_maps(env_id: str, specs: list[str], controllers: dict, out: Path, nv: int, nd: int, reps: int, seed: int,
                 env_kwargs: dict | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v_grid, d_grid = map_grid(env_id, nv, nd)
    cells = [(v, d) for v in v_grid for d in d_grid]
    seeds, options = [], []
    for c, (v, d) in enumerate(cells):
        for r in range(reps):
            seeds.append(seed + 1000 + r)  # the same seeds (load height, side, distance) in every cell
            options.append({"v0": float(v), "v_des": float(v), "d0": float(d)})
    fig, axes = plt.subplots(1, len(specs), figsize=(3.4 * len(specs), 3.2), squeeze=False, layout="constrained")
    for ax, spec in zip(axes[0], specs):
        ctl = controllers[spec]
        # a baseline is bound to its task: rollout builds a fresh one on its own env
        bound = ctl if isinstance(ctl, ModelController) else None
        ro, _ = rollout(env_id, spec, seeds, options, env_kwargs, controller=bound)
        ok = (~ro.failed & ~still_snaking(ro)).reshape(len(cells), reps).mean(axis=1).reshape(nv, nd)
        im = ax.imshow(ok.T, origin="lower", aspect="auto", vmin=0, vmax=1, cmap="RdYlGn",
                       extent=cell_extent(v_grid, d_grid * 100))
        ax.set_xticks(v_grid)
        ax.set_yticks(d_grid * 100)
        ax.tick_params(labelsize=7)
        ax.set_title(getattr(ctl, "name", spec), fontsize=8)
        ax.set_xlabel("v0 [m/s]")
        ax.set_ylabel("d0 [cm]")
    fig.colorbar(im, ax=axes[0].tolist(), label=f"success rate ({reps} seeds per cell)")
    fig.suptitle(SUCCESS_DEFINITION, fontsize=8)
    path = out / "success_map.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def record_videos(env_id: str, controllers: dict, out: Path, seed: int, env_kwargs: dict | None = None) -> None:
    try:
        from gymnasium.wrappers import RecordVideo

        for spec, ctl in controllers.items():
            env = RecordVideo(gym.make(env_id, render_mode="rgb_array", **(env_kwargs or {})), str(out / "videos"),
                              name_prefix=getattr(ctl, "name", spec).replace("/", "_").replace(" ", "_"),
                              episode_trigger=lambda e: True)
            c = ctl if isinstance(ctl, ModelController) else make_controller(spec, env, env_id)
            if isinstance(c, ModelController):
                c.attach(env, env_id)
            obs, _ = env.reset(seed=seed)
            state, done = None, False
            while not done:
                a, state = c.predict(obs, state)
                obs, _, term, trunc, _ = env.step(a)
                done = term or trunc
            env.close()
    except Exception as exc:  # noqa: BLE001 - rendering is optional (pygame/moviepy, a renderer)
        print(f"video skipped: {type(exc).__name__}: {exc}", file=sys.stderr)


# ---------------------------------------------------------------------------------------- main
def evaluate(env_id: str, specs: list[str], episodes: int = 32, seed: int = TEST_SEED, out: str | Path | None = None,
             env_kwargs: dict | None = None, plots: bool = True, success_map: bool = True, map_shape=(5, 4),
             map_reps: int = 2, video: bool = False, quiet: bool = False, unnormalized: bool = False) -> str:
    """``unnormalized``: the models were trained without VecNormalize (else their statistics must exist)."""

    env_id = canonical_id(env_id)
    if not specs and env_id not in DEFAULT_BASELINES:
        raise ConfigError(f"--env {env_id} has no default baselines: name the controllers with --model")
    specs = list(specs) or DEFAULT_BASELINES[env_id]
    env_kwargs = {} if env_kwargs is None else env_kwargs
    if not isinstance(env_kwargs, dict) or not all(isinstance(k, str) for k in env_kwargs):
        raise ConfigError(f"--env-kwargs must map argument names to values, got {env_kwargs!r}")
    models = check_inputs(env_id, specs, env_kwargs, unnormalized)  # before the output folder is made
    out = Path(out or Path("runs") / "eval" / env_id.split("/")[-1])
    out.mkdir(parents=True, exist_ok=True)
    seeds = list(range(seed, seed + episodes))
    rows, histories, controllers = {}, {}, {}
    for spec in specs:
        ro, ctl = rollout(env_id, spec, seeds, env_kwargs=env_kwargs, controller=models.get(spec),
                          unnormalized=unnormalized)
        name = getattr(ctl, "name", spec)
        if name in rows:
            name = f"{name} ({spec})"
        rows[name] = episode_metrics(ro)
        histories[name] = ro
        controllers[spec] = ctl
    effort_unit = "c1 N s/m" if next(iter(histories.values())).damper else "|a| m/s^2"
    title = f"{env_id}: {episodes} episodes, seeds {seed}..{seed + episodes - 1}"
    text = write_table(rows, out, title, effort_unit)
    if plots:
        plot_histories(histories, out, 0, f"{env_id}, seed {seed}")
        if success_map:
            success_maps(env_id, specs, controllers, out, map_shape[0], map_shape[1], map_reps, seed, env_kwargs)
    if video:
        record_videos(env_id, controllers, out, seed, env_kwargs)
    if not quiet:
        print(text)
        print(f"written to {out}/ (results.md, results.csv" + (", time_histories.png, success_map.png)" if plots else ")"))
    return text


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description="Evaluate models and baselines on the same held-out episodes.",
                                formatter_class=DefaultsHelpFormatter)
    p.add_argument("--env", type=env_arg, default="trailer_gym/TrailerSpeed-v0", help="env id (namespace optional)")
    p.add_argument("--model", nargs="*", default=[], metavar="PATH|BASELINE|LABEL=PATH",
                   help="run folders, model .zip files or baseline names; baselines: " + baseline_help().replace("%", "%%")
                   + "; none given: the env's defaults")
    p.add_argument("--episodes", type=positive_int, default=32, help="held-out episodes per controller (>= 1)")
    p.add_argument("--seed", type=non_negative_int, default=TEST_SEED, help="first episode seed (>= 0)")
    p.add_argument("--out", default=None, help="output folder; default runs/eval/<env>")
    p.add_argument("--env-kwargs", type=env_kwargs_arg, default=None,
                   help="YAML dict of env arguments, e.g. '{obs_mode: sensors}'")
    p.add_argument("--no-plots", action="store_true", help="table only")
    p.add_argument("--no-map", action="store_true", help="skip the (v0, d0) success map")
    p.add_argument("--map-grid", default="5x4", help="v0 x d0 cells of the success map")
    p.add_argument("--map-reps", type=positive_int, default=2, help="seeds per success-map cell")
    p.add_argument("--unnormalized", action="store_true",
                   help="the models were trained without VecNormalize (else missing statistics are an error)")
    p.add_argument("--video", action="store_true", help="record one episode per controller (needs a renderer)")
    return p


def main(argv: list[str] | None = None) -> str:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        nv, nd = (int(x) for x in args.map_grid.lower().split("x"))
        if nv < 1 or nd < 1:
            raise ValueError
    except ValueError:
        parser.error(f"argument --map-grid: must be NVxND with integers >= 1, got {args.map_grid!r}")
    try:
        return evaluate(args.env, args.model, args.episodes, args.seed, args.out, args.env_kwargs, not args.no_plots,
                        not args.no_map, (nv, nd), args.map_reps, args.video, unnormalized=args.unnormalized)
    except ConfigError as exc:  # found before the output folder: a usage error
        parser.error(str(exc))
    except (RunError, FileNotFoundError) as exc:
        parser.exit(2, f"evaluate.py: error: {exc}\n")
