"""The SB3 callbacks of a training run beyond SB3's own (CheckpointCallback and EvalCallback are
used as they are), and the SIGINT handling that stops a run cleanly.

rl-zoo3's SaveVecNormalizeCallback is not used for the best model's statistics: it writes
``vecnormalize.pkl`` (the name of the run's final statistics) or step-numbered files, while a run
keeps ``best_vecnormalize.pkl`` beside best_model.zip; and rl_zoo3 is an optional extra.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

from trailer_gym.rl.protocol import VALIDATION_SEED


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

    def __init__(self, *args, eval_seed: int = VALIDATION_SEED, **kwargs):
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


class SigintFlag:
    """While active, the first SIGINT only raises a flag (checked by StopOnSigint at the next
    environment step, so the model, its statistics and the replay buffer stay consistent);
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


class StopOnSigint(BaseCallback):
    """Ends learn() at the step after a SIGINT. SB3 checks callbacks after counting the step and
    before storing it: off-policy, the step's transition is stored here as SB3 would have done
    next (nothing lost); on-policy, the unfinished rollout is never trained on, so its steps are
    taken off the step count (a resume collects them again)."""

    def __init__(self, flag: SigintFlag):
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

