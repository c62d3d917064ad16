"""Sensor noise and actuator lag: what the realistic variants add to a task (docs/model.md#realistic-variants).

Both are off by default (the v0 ids are unchanged, bit for bit). Noise is white and Gaussian, drawn
from the member's own episode generator once per control step (in ``step`` for the members that
stepped, in ``reset`` for a new episode), never in ``observe``, so that a vector env equals N
single envs whatever the autoreset mode. The lag is a first-order actuator, exact for a command held
over the control step: over a step of length dt from actuator value a0 towards command u,

    a(t) = u + (a0 - u) exp(-t / tau),   mean over the step = u + (a0 - u) (tau / dt) (1 - exp(-dt / tau)),

and the task applies that mean during the step (the speed, or the damping impulse, at the step's
end is then exact) and carries a(dt) to the next step.
"""

from __future__ import annotations

import math

import numpy as np


class ActuatorLag:
    """First-order lag of time constant ``tau`` [s] (0: none) at control step ``dt`` [s], per member."""

    def __init__(self, tau: float, dt: float, n: int, rest: float):
        self.tau, self.rest = tau, rest
        self.decay = math.exp(-dt / tau) if tau > 0 else 0.0
        self.mean_factor = tau / dt * (1.0 - self.decay) if tau > 0 else 0.0
        self.state = np.full(n, rest)

    @property
    def active(self) -> bool:
        return self.tau > 0

    def reset(self, i: int) -> None:
        self.state[i] = self.rest

    def apply(self, command: np.ndarray, active: np.ndarray) -> np.ndarray:
        """The mean actuator output over this step for ``command``; advances the members that step."""
        mean = command + (self.state - command) * self.mean_factor
        self.state = np.where(active, command + (self.state - command) * self.decay, self.state)
        return mean


class SensorNoise:
    """Per-member white noise on the observation columns, ``std`` in the observation's scaled units."""

    def __init__(self, std: np.ndarray, n: int):
        self.std = np.asarray(std, dtype=np.float64)
        self.on = bool(np.any(self.std > 0))
        self.sample = np.zeros((n, self.std.size))
        self.rngs: list[np.random.Generator | None] = [None] * n

    def reset(self, i: int, rng: np.random.Generator) -> None:
        """Member i starts an episode drawn from ``rng``: its noise stream continues that generator."""
        self.rngs[i] = rng
        if self.on:
            self.sample[i] = self.std * rng.standard_normal(self.std.size)

    def draw(self, active: np.ndarray) -> None:
        """New noise for the members that stepped."""
        if self.on:
            for i in np.flatnonzero(active):
                self.sample[i] = self.std * self.rngs[i].standard_normal(self.std.size)

    def add(self, obs: np.ndarray, bound: float) -> np.ndarray:
        """``obs`` (n, k) with the current noise added, clipped to +-bound (in place)."""
        if self.on:
            np.clip(obs + self.sample, -bound, bound, out=obs, casting="unsafe")
        return obs
