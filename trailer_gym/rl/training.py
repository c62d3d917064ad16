"""Training logic behind ``python train.py`` (SB3 PPO / SAC / TD3 on the trailer_gym envs).

Hyperparameters: ``trailer_gym.rl.config`` (agents/hyperparams/<algo>.yml, rl-baselines3-zoo format,
``--hyperparams key=value`` overrides). Each run writes into its own, new folder
(``runs/<algo>_<env>_s<seed>_<time>_<microseconds>``, created atomically so two runs started together
never share one, unless ``--run-dir``, which must not hold a run already; ``trailer_gym.rl.runs``):
config.yml (the resolved configuration), command.txt, tb/ (tensorboard: SB3's scalars plus the
mean of every ``info["reward_*"]`` component and the failure rate), checkpoints/ (model and
VecNormalize every ``checkpoint_freq`` steps), best_model.zip + best_vecnormalize.pkl (the
``EvalCallback`` on a fixed set of validation seeds, ``protocol.VALIDATION_SEED`` on), evaluations.npz,
model.zip, vecnormalize.pkl and (SAC, TD3, TQC) replay_buffer.pkl (final).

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
import datetime as dt
import os
import shlex
import signal
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import trailer_gym  # noqa: F401  (registers the ids)
from trailer_gym.common.validation import integer
from trailer_gym.rl.config import (ALGOS, DEFAULT_ENV, OFF_POLICY, RUN_DEFAULTS, ConfigError, DefaultsHelpFormatter,
                                   canonical_id, check_applied, check_hyperparams, conf_file_arg, env_arg, frame_stack,
                                   load_hyperparams, non_negative_int, override_arg, parse_literal, parse_overrides,
                                   positive_int, split_hyperparams)
from trailer_gym.rl.paths import RUNS_DIR
from trailer_gym.rl.protocol import TRAIN_SEEDS, VALIDATION_SEED
from trailer_gym.rl.residual_hyperparams import residual_settings
from trailer_gym.rl.runs import (RunError, algo_class, claim_run_dir, evaluation_summary, find_vecnormalize,
                                 is_latest_state, load_model, load_replay_buffer, load_vecnormalize, new_run_dir,
                                 replay_buffer_of, resume_model_path, resumed_config, save_state, versions)

INTERRUPTED_EXIT = 130  # the shell's status for a SIGINT: the run did not reach its step target


# ---------------------------------------------------------------------------------------- environments
def is_native(env_id: str) -> bool:
    """A trailer_gym id with a native vector env (one numba kernel for all members)."""
    spec = gym.spec(env_id)
    return spec.vector_entry_point is not None and env_id.startswith("trailer_gym/")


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
    """VecNormalize over ``venv`` (none where ``normalize`` is empty); for evaluation frozen, rewards raw."""
    from stable_baselines3.common.vec_env import VecNormalize

    if not normalize:
        return venv
    if not training:
        return VecNormalize(venv, training=False, norm_obs=normalize.get("norm_obs", True), norm_reward=False,
                            gamma=gamma)
    return VecNormalize(venv, gamma=gamma, **normalize)


def stack_frames(venv, n_stack: int):
    """VecFrameStack over ``venv``, below VecNormalize: SB3's off-policy algorithms store VecNormalize's
    unnormalised observations, which above it would be one frame wide (SB3 issue #693)."""
    from stable_baselines3.common.vec_env import VecFrameStack

    return VecFrameStack(venv, n_stack) if n_stack > 1 else venv


# ---------------------------------------------------------------------------------------- run
def train(env_id: str | None = None, algo: str | None = None, timesteps: int | None = None,
          n_envs: int | None = None, seed: int | None = None, vec: str | None = None,
          hyperparams: dict[str, Any] | None = None, run_dir: str | Path | None = None,
          progress_bar: bool = True, resume: str | Path | None = None, eval_freq: int | None = None,
          eval_episodes: int | None = None, checkpoint_freq: int | None = None, threads: int = 1, verbose: int = 0,
          command: str | None = None, conf_file: str | Path | None = None, unnormalized: bool = False,
          interrupted: list | None = None, fresh_replay_buffer: bool = False) -> Path:
    """Train one agent; returns the run folder (see the module docstring for its content).

    A new run: ``env_id`` (default TrailerSpeed-v0), ``algo`` (default ppo) and the settings left
    None take the defaults of ``config.RUN_DEFAULTS``. ``resume``: the run's own env, algorithm,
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
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.utils import set_random_seed

    from trailer_gym.rl.callbacks import (FixedSeedEvalCallback, RewardComponentsCallback, SaveVecNormalizeCallback,
                                          SigintFlag, StopOnSigint)
    from trailer_gym.rl.residual import ResidualVecEnv, check_residual_env

    torch.set_num_threads(max(1, threads))
    resumed, resumed_dir = {}, None
    if resume:
        resume = resume_model_path(resume)
        resumed, resumed_dir = resumed_config(resume)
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
    where = f"{algo} hyperparameters of {env_id}"
    check_applied(hp, where)
    if n_envs is not None:
        hp["n_envs"] = n_envs
    if timesteps is not None:
        hp["n_timesteps"] = timesteps
    hp.setdefault("n_envs", 1)
    hp.setdefault("n_timesteps", 100_000)  # 1e5: the most common n_timesteps of agents/hyperparams/*.yml
    hp = check_hyperparams(hp, algo, where)  # keys and values, before a run folder is made
    try:  # residual_hyperparams / residual raise ValueError: a usage error here, before a run folder
        residual = residual_settings(hp)
        if residual is not None:
            check_residual_env(residual, env_id, parse_literal(hp.get("env_kwargs") or {}))
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from exc
    n_stack = frame_stack(hp)
    if residual is not None and not (vec == "native" and is_native(env_id)):
        raise ConfigError(f"hyperparameter residual={residual.base!r} needs the native vector env (--vec native), "
                          f"got --vec {vec}")
    seed = integer("--seed", seed)
    if not (TRAIN_SEEDS.start <= seed and seed + hp["n_envs"] <= TRAIN_SEEDS.stop):
        # members reset with seed + i: past the training block they would meet validation or test episodes
        raise ConfigError(f"--seed must lie in [{TRAIN_SEEDS.start}, {TRAIN_SEEDS.stop - hp['n_envs']}] with "
                         f"{hp['n_envs']} envs (episode seeds seed .. seed + n_envs - 1 stay in the training block "
                         f"{TRAIN_SEEDS.start}-{TRAIN_SEEDS.stop - 1}), got {seed!r}")
    if unnormalized:
        hp["normalize"] = False
    stats_path = buffer_path = None
    if resume:  # every file the resume needs, checked before a run folder is made
        if parse_literal(hp.get("normalize", False)):
            stats_path = find_vecnormalize(resume)
        if algo in OFF_POLICY and not fresh_replay_buffer:
            buffer_path = replay_buffer_of(resume)
            if not buffer_path.exists():
                raise RunError(f"--resume {resume}: its replay buffer {buffer_path} is missing (the run would "
                               "restart from an empty buffer; pass --fresh-replay-buffer to do that on purpose)")
    continue_in_place = bool(resume) and run_dir is None and is_latest_state(resume, resumed_dir)
    if continue_in_place:
        run = resumed_dir
    elif run_dir is None:
        stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
        run = new_run_dir(RUNS_DIR, f"{algo}_{env_id.split('/')[-1]}_s{seed}_{stamp}")
    else:
        run = claim_run_dir(run_dir)
    config = {"env_id": env_id, "algo": algo, "seed": seed, "vec": vec, "n_timesteps": hp["n_timesteps"],
              "n_envs": hp["n_envs"], "eval_freq": eval_freq, "eval_episodes": eval_episodes, "eval_seed": VALIDATION_SEED,
              "checkpoint_freq": checkpoint_freq, "resume": str(resume) if resume else None,
              "hyperparams": hp, "versions": versions()}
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
    eval_venv = make_vec(env_id, min(eval_episodes, 8), VALIDATION_SEED, vec, zoo["env_kwargs"])
    if residual is not None:  # below VecNormalize: the baseline reads the env's own observations
        venv, eval_venv = (ResidualVecEnv(v, residual.base, residual.scale, env_id, **residual.switches())
                           for v in (venv, eval_venv))
    venv, eval_venv = stack_frames(venv, n_stack), stack_frames(eval_venv, n_stack)  # below VecNormalize too
    cls = algo_class(algo)
    if resume:
        if stats_path is not None:
            venv = load_vecnormalize(stats_path, venv)
            venv.training = True
        model = load_model(cls, resume, env=venv, tensorboard_log=str(run / "tb"))
        model.set_random_seed(seed)
        if buffer_path is not None:
            load_replay_buffer(model, buffer_path)
        remaining = max(0, hp["n_timesteps"] - model.num_timesteps)
    else:
        venv = wrap_normalize(venv, zoo["normalize"], gamma)
        model = cls(zoo.get("policy", "MlpPolicy"), venv, seed=seed, tensorboard_log=str(run / "tb"), verbose=verbose,
                    **kwargs)
        remaining = hp["n_timesteps"]
    eval_venv = wrap_normalize(eval_venv, zoo["normalize"], gamma, training=False)

    n = hp["n_envs"]
    cbs = [RewardComponentsCallback(),
           CheckpointCallback(save_freq=max(checkpoint_freq // n, 1), save_path=str(run / "checkpoints"),
                              save_vecnormalize=True, save_replay_buffer=algo in OFF_POLICY)]
    if eval_freq > 0:
        cbs.append(FixedSeedEvalCallback(eval_venv, n_eval_episodes=eval_episodes, eval_freq=max(eval_freq // n, 1),
                          best_model_save_path=str(run), log_path=str(run), deterministic=True, verbose=0,
                          callback_on_new_best=SaveVecNormalizeCallback(run / "best_vecnormalize.pkl"),
                                         eval_seed=VALIDATION_SEED))

    with SigintFlag() as sigint:
        print(f"training {algo} on {env_id} for {remaining} steps: {run}", flush=True)
        model.learn(total_timesteps=remaining, callback=CallbackList([*cbs, StopOnSigint(sigint)]),
                    progress_bar=progress_bar, reset_num_timesteps=not resume, tb_log_name="tb")
        save_state(model, run)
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


# ---------------------------------------------------------------------------------------- CLI
RESUMED = "the resumed run's value, else"


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description="Train an SB3 agent on a trailer_gym env (see trailer_gym/rl/training.py "
                                            "and agents/README.md). With --resume, the arguments whose default "
                                            "names the resumed run come from its config.yml.",
                                formatter_class=DefaultsHelpFormatter)
    p.add_argument("--env", type=env_arg, default=None,
                   help=f"env id (namespace optional); default: {RESUMED} {DEFAULT_ENV}")
    p.add_argument("--algo", default=None, choices=ALGOS, help=f"algorithm; default: {RESUMED} ppo")
    p.add_argument("--timesteps", "-n", type=positive_int, default=None,
                   help="override n_timesteps (>= 1; with --resume the new total step target)")
    p.add_argument("--n-envs", type=positive_int, default=None, help="override n_envs (>= 1)")
    p.add_argument("--seed", type=non_negative_int, default=None,
                   help=f"training seed, 0 .. 10000 - n_envs (the training block of episode seeds); default: {RESUMED} 0")
    p.add_argument("--vec", default=None, choices=["dummy", "subproc", "native"],
                   help=f"vector env; default: {RESUMED} native (dummy for non-trailer_gym ids)")
    p.add_argument("--hyperparams", "--params", nargs="*", type=override_arg, default=[], metavar="KEY=VALUE",
                   help="override hyperparameters (values parsed as YAML)")
    p.add_argument("-conf", "--conf-file", type=conf_file_arg, default=None, help="hyperparameter file; default agents/hyperparams/ALGO.yml")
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
    p.add_argument("--sweep", action="store_true",
                   help="a Ray Tune sweep of runs instead of one (trailer_gym/scale/sweep.py, docs/scale.md; "
                        "`python train.py --sweep --help` lists its options)")
    return p


def main(argv: list[str] | None = None) -> Path | None:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.demo:  # train.py runs trailer_gym.rl.demo itself (the demo imports this module, not the other way round)
        build_parser().error("--demo: run python train.py --demo (trailer_gym/rl/demo.py), not trailer_gym.rl.training.main")
    if args.sweep:
        build_parser().error("--sweep: run python train.py --sweep (trailer_gym/scale/sweep.py), not "
                             "trailer_gym.rl.training.main")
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
    except ConfigError as exc:  # found before a run folder: a usage error
        parser.error(str(exc))
    except RunError as exc:
        parser.exit(2, f"train.py: error: {exc}\n")
    print(f"run folder: {run}")
    if interrupted:
        sys.exit(INTERRUPTED_EXIT)
    return run
