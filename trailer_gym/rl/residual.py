"""Residual policies: the agent learns a correction to a baseline controller's action.

    env action = clip(base(obs) + residual_scale * agent action, -1, 1)

Residual reinforcement learning (Johannink et al., "Residual Reinforcement Learning for Robot
Control", ICRA 2019, doi:10.1109/ICRA.2019.8794127; Silver et al., "Residual Policy Learning",
arXiv:1812.06298): the agent starts from the baseline's behaviour (a zero correction) instead of
from scratch, and it knows what the baseline knows (``baselines.KNOWS``) besides its observation.
The replay buffer and the policy see the agent's own action (the correction); the env sees the sum.

Set by hyperparameters (``--hyperparams residual=lqr_nominal residual_scale=0.5``), recorded in
the run's config.yml, so that evaluation (``evaluation.ModelController``) applies the same sum:
``residual`` (a baseline name), ``residual_scale`` (the correction's range in action units,
0 < scale <= 2; 2 reaches every action from any base; default 1) and ``residual_shield`` (speed
tasks only, default false): where the baseline brakes (a negative action, a deceleration), the sum
may brake harder but never less, so the agent cannot arrive at a bump or a sway faster than the
rule that brakes for it; elsewhere the correction is free. A post-posed shield in the sense of
Alshiekh et al., "Safe Reinforcement Learning via Shielding", AAAI 2018 (arXiv:1708.08611), with
the baseline's own braking as the safe set. ``residual_observe`` (default false): the agent's
observation is the env's followed by the baseline's action and what the baseline remembers
(``Baseline.features``: its latch; the distance walked and the rocked flag for the suitcase rules,
the yaw-rate envelopes of its whole window and of the window's older half for ``sway_control``),
so that the agent knows which phase the rule is in instead of guessing it from one observation.
``residual_until_latch`` (default false): the correction is zero once the baseline has latched (its
last phase: ``brake``'s braking, the suitcase rules' full pace once the bump is behind and the case
calm; ``sway_control``'s latch releases, so there: while it brakes), so the agent corrects the rule
only while it is still deciding. Chosen on the validation block: the committed
SuitcaseSpeedRealistic-v0 agent, with its correction zeroed there, lost to its rule on 7 of the 100
validation episodes instead of 15 (agents/results/README.md).
``residual_from_rocked`` (default false; over ``careful_until_rocked`` only): the correction is zero
until the rule has felt the bump (its rocked flag), so the agent meets the bump exactly as the rule
does and corrects only the walk after it. Chosen on the validation block: with its correction also
zeroed there, nothing retrained, the committed SuitcaseSpeedRealistic-v0 agent lost to its rule on 3
of the 100 validation episodes instead of 8 (``python bench/residual_gates.py``, agents/results/README.md).
Needs the native vector env (the baseline is bound to its batched task).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from trailer_gym.rl.baselines import Baseline, find_task, is_damper, make_baseline
from trailer_gym.rl.residual_hyperparams import ResidualSettings


def require_speed_task(task) -> None:
    """``residual_shield`` reads a negative action as braking: refuse a task whose action is not an acceleration."""
    if is_damper(task):
        raise ValueError("hyperparameter residual_shield: only for the speed tasks (there the action is an "
                         "acceleration, negative when braking), not for the hitch damper")


class ResidualAction:
    """The env action from a raw (unnormalised) observation batch and the agent's correction:
    ``propose`` (the baseline's action, once per step: it updates the baseline's memory), then
    ``combine``; ``observation`` is what an agent with ``observe`` sees."""

    def __init__(self, base: Baseline, scale: float, *, shield: bool = False, observe: bool = False,
                 until_latch: bool = False, from_rocked: bool = False):
        if shield:
            require_speed_task(base.task)
        if from_rocked:
            require_rocked_flag(base)
        self.base, self.scale, self.shield, self.observe = base, float(scale), bool(shield), bool(observe)
        self.until_latch, self.from_rocked = bool(until_latch), bool(from_rocked)
        self.extra = 1 + len(base.feature_high) if observe else 0  # observation entries beyond the env's

    def propose(self, obs: np.ndarray, state=None, episode_start=None):
        """The baseline's action (float32, the batch's shape) and its updated state."""
        base, state = self.base.predict(obs, state=state, episode_start=episode_start)
        return np.asarray(base, dtype=np.float32), state

    def combine(self, base: np.ndarray, correction: np.ndarray, state: np.ndarray | None = None) -> np.ndarray:
        """The env action from ``propose``'s action and state (``until_latch`` and ``from_rocked`` read it)."""
        correction = np.asarray(correction, dtype=np.float32).reshape(base.shape)
        for on, flag, gate in ((self.until_latch, "residual_until_latch", lambda s: self.base.latched(s)),
                               (self.from_rocked, "residual_from_rocked", lambda s: ~self.base.has_rocked(s))):
            if not on:
                continue
            if state is None:
                raise ValueError(f"{flag}: combine needs the baseline's state from propose")
            correction = np.where(np.reshape(gate(state), base.shape), 0.0, correction)
        action = np.clip(base + self.scale * correction, -1.0, 1.0)
        if self.shield:  # where the baseline brakes, brake at least as hard
            action = np.where(base < 0, np.minimum(action, base), action)
        return action.astype(np.float32)

    def observation(self, obs: np.ndarray, base: np.ndarray, state: np.ndarray) -> np.ndarray:
        """The agent's observation: the env's, then (with ``observe``) the baseline's action and features."""
        if not self.observe:
            return obs
        obs = np.asarray(obs, dtype=np.float32)
        batch = obs.reshape(-1, obs.shape[-1])
        seen = np.concatenate([batch, np.reshape(base, (len(batch), 1)), self.base.features(state)], axis=1)
        return seen.astype(np.float32).reshape(obs.shape[:-1] + (seen.shape[1],))

    def observation_space(self, space: gym.spaces.Box) -> gym.spaces.Box:
        """``space`` extended by the entries ``observation`` appends, with their bounds."""
        if not self.observe:
            return space
        high = np.asarray(self.base.feature_high, dtype=np.float32)
        return gym.spaces.Box(np.concatenate([space.low, [-1.0], np.zeros_like(high)]).astype(np.float32),
                              np.concatenate([space.high, [1.0], high]).astype(np.float32), dtype=np.float32)


def require_rocked_flag(base: Baseline | str) -> None:
    """``residual_from_rocked`` reads the rule's rocked flag: refuse a baseline that keeps none."""
    if not hasattr(base, "has_rocked"):
        raise ValueError(f"hyperparameter residual_from_rocked: only over a rule that remembers the rocking "
                         f"(careful_until_rocked), not {getattr(base, 'name', base)}")


def check_residual_env(settings: ResidualSettings, env_id: str, env_kwargs: dict | None = None) -> None:
    """The settings' fit to ``env_id`` built with the run's ``env_kwargs``, checked before a run starts (a run
    folder is made): a ``constant:<c1>`` base against this env's damper range, the shield, the rocked flag."""
    constant = settings.base.startswith("constant:")
    if settings.shield or settings.from_rocked or constant:
        env = gym.make(env_id, **(env_kwargs or {}))
        try:
            task = find_task(env)
            if constant:
                try:
                    make_baseline(settings.base, env, env_id)
                except ValueError as exc:
                    raise ValueError(f"hyperparameter residual={settings.base!r}: {exc}") from exc
            if settings.shield:
                require_speed_task(task)
            if settings.from_rocked:  # a damper rule keeps no rocked flag (and best_constant would search first)
                require_rocked_flag(settings.base if is_damper(task) else make_baseline(settings.base, env, env_id))
        finally:
            env.close()


class ResidualVecEnv(VecEnvWrapper):
    """An SB3 VecEnv whose actions are corrections to ``base``'s: below VecNormalize, so the
    baseline reads the env's own observations. The baseline acts on each observation as it arrives,
    so that an agent with ``observe`` sees that action before it corrects it."""

    def __init__(self, venv, base: str, scale: float, env_id: str, **switches: bool):
        """``switches``: ResidualAction's keyword-only booleans (``ResidualSettings.switches()``)."""
        residual = ResidualAction(make_baseline(base, venv, env_id), scale, **switches)
        super().__init__(venv, observation_space=residual.observation_space(venv.observation_space))
        self.residual = residual
        self._base = None  # the baseline's action on the latest observations
        self._state = None

    def reset(self):
        obs = self.venv.reset()
        self._base, self._state = self.residual.propose(obs, None, np.ones(self.num_envs, dtype=bool))
        return self.residual.observation(obs, self._base, self._state)

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(self.residual.combine(self._base, actions, self._state))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        dones = np.asarray(dones, dtype=bool)
        if self.residual.observe:  # a finished episode's last observation, as the agent would have seen it
            for i in np.flatnonzero(dones):
                last = infos[i].get("terminal_observation")
                if last is not None:
                    base, state = self.residual.propose(last[None], self._state[i:i + 1].copy(), np.zeros(1, bool))
                    infos[i]["terminal_observation"] = self.residual.observation(last[None], base, state)[0]
        self._base, self._state = self.residual.propose(obs, self._state, dones)  # a done member's obs starts anew
        return self.residual.observation(obs, self._base, self._state), rewards, dones, infos
