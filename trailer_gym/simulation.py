"""Simulate the trailer: fixed-step RK4 over a batch, with recorded time histories.

``simulate`` runs one trailer, ``simulate_batch`` many (each with its own parameters, initial
state and obstacle) through the same compiled kernel, so batch == single exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .analysis import rk4_stable_dt
from .dynamics import trailer as core
from .dynamics.road import NO_OBSTACLE, Obstacle
from .params import TrailerParams

DEFAULT_ROLL_LIMIT = math.pi / 3  # [rad] past any static tipping angle, short of the strut singularity at pi/2
DEFAULT_PITCH_LIMIT = math.pi / 3  # [rad] tipped about the lateral axis (k < k_cr of eq. 14)
DEFAULT_YAW_LIMIT = math.pi / 2  # [rad] jack-knife: the tyre slip of eq. (8) loses its meaning


def initial_state(speed: float, psi: float = 0.0, theta: float = 0.0, phi: float = 0.0, u: float = 0.0,
                  psi_d: float = 0.0, theta_d: float = 0.0, phi_d: float = 0.0, u_d: float = 0.0) -> np.ndarray:
    """Rectilinear motion at ``speed`` [m/s] (hitch at X = 0), optionally perturbed (angles in rad)."""
    return np.array([psi, theta, phi, u, psi_d, theta_d, phi_d, u_d, 0.0, speed], dtype=np.float64)


@dataclass(frozen=True)
class SpeedProfile:
    """Towing speed v(t): start at ``v0`` [m/s], accelerate by ``acceleration`` [m/s^2].

    ``acceleration`` is a constant or a function of time, sampled at the start of each RK4 step and
    held over it (the way a controller's command reaches the car).
    """

    v0: float
    acceleration: float | Callable[[float], float] = 0.0


@dataclass(frozen=True)
class SimulationResult:
    """Recorded histories (first axis: record times) and how the run ended.

    ``q`` = [psi, theta, phi, u] [rad, rad, rad, m], ``qd`` their rates, ``wheel_loads`` the vertical
    tyre loads [right, left] in N (eq. 9), ``s`` the hitch travel [m], ``v`` the towing speed [m/s].
    ``status`` is "ok", "rolled_over", "pitched_over", "jackknifed" or "diverged"; ``status_time`` [s] is when a failure
    was detected (None for ok). Records stop at the last valid state: nothing non-finite is returned.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    s: np.ndarray
    v: np.ndarray
    wheel_loads: np.ndarray
    status: str
    status_time: float | None

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def _params_rows(params: TrailerParams | Sequence[TrailerParams], n: int) -> tuple[list[TrailerParams], np.ndarray]:
    plist = [params] * n if isinstance(params, TrailerParams) else list(params)
    if len(plist) != n or not all(isinstance(p, TrailerParams) for p in plist):
        raise TypeError(f"params must be a TrailerParams or a sequence of {n} TrailerParams")
    return plist, np.stack([p.to_array() for p in plist])


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def simulate_batch(params: TrailerParams | Sequence[TrailerParams], t_end: float, dt: float = 1e-3,
                   x0: np.ndarray | None = None, speed: float | SpeedProfile = 20.0,
                   obstacle: Obstacle | Sequence[Obstacle | None] | None = None, record_every: int | None = None,
                   roll_limit: float = DEFAULT_ROLL_LIMIT, pitch_limit: float = DEFAULT_PITCH_LIMIT,
                   yaw_limit: float = DEFAULT_YAW_LIMIT,
                   n: int | None = None) -> list[SimulationResult]:
    """Simulate a batch of trailers for ``t_end`` seconds with RK4 step ``dt``.

    The batch size is ``n``, or len(params), len(obstacle) or len(x0) when those are sequences.
    ``x0`` (10,) or (n, 10) defaults to rectilinear motion at the speed's v0; ``speed`` is a constant
    speed [m/s] or a ``SpeedProfile`` shared by the batch. Records every ``record_every`` steps
    (default: every 10 ms).
    """
    t_end, dt = _check_positive("t_end", t_end), _check_positive("dt", dt)
    profile = speed if isinstance(speed, SpeedProfile) else SpeedProfile(float(speed))
    _check_positive("speed", profile.v0)
    sizes = [len(params)] if not isinstance(params, TrailerParams) else []
    if obstacle is not None and not isinstance(obstacle, Obstacle):
        sizes.append(len(obstacle))
    if x0 is not None and np.ndim(x0) == 2:
        sizes.append(len(x0))
    if n is not None:
        sizes.append(n)
    n = sizes[0] if sizes else 1
    if any(s_ != n for s_ in sizes):
        raise ValueError(f"batch sizes disagree: {sizes}")
    plist, p_arr = _params_rows(params, n)
    for p in set(plist):
        limit = rk4_stable_dt(p, profile.v0)
        if dt > limit:
            raise ValueError(f"dt = {dt} s exceeds the RK4 stability limit {limit:.4g} s of this trailer at "
                             f"v = {profile.v0} m/s (analysis.rk4_stable_dt); use a smaller dt")
    obstacles = [obstacle] * n if obstacle is None or isinstance(obstacle, Obstacle) else list(obstacle)
    o_arr = np.stack([NO_OBSTACLE if o is None else o.to_array(p.l) for o, p in zip(obstacles, plist)])
    x = np.tile(initial_state(profile.v0), (n, 1)) if x0 is None else np.array(np.broadcast_to(x0, (n, core.N_STATE)), dtype=np.float64)
    if not np.all(np.isfinite(x)):
        raise ValueError("x0 must be finite")
    for row, p in zip(x, plist):
        if p.rigid_hitch:
            row[3] = row[7] = 0.0
    record_every = max(1, round(0.01 / dt)) if record_every is None else int(record_every)
    if record_every < 1:
        raise ValueError(f"record_every must be >= 1, got {record_every}")
    n_steps = math.ceil(t_end / dt - 1e-9)
    callable_accel = callable(profile.acceleration)
    chunk = 1 if callable_accel else record_every

    loads, status, steps = np.empty((n, 2)), np.zeros(n, dtype=np.int8), np.zeros(n, dtype=np.int64)
    limits = (roll_limit, pitch_limit, yaw_limit)
    core.advance(x, np.zeros(n), p_arr, o_arr, dt, 0, *limits, loads, status, steps)  # loads at t = 0
    rec_t, rec_x, rec_loads = [0.0], [x.copy()], [loads.copy()]
    fail_step = np.full(n, -1)
    step = 0
    while step < n_steps:
        m = min(chunk, n_steps - step)
        a = float(profile.acceleration(step * dt)) if callable_accel else float(profile.acceleration)
        if not math.isfinite(a):
            raise ValueError(f"speed profile acceleration must be finite, got {a!r} at t = {step * dt}")
        before = status.copy()
        core.advance(x, np.full(n, a), p_arr, o_arr, dt, m, *limits, loads, status, steps)
        failed = (before == core.OK) & (status != core.OK)
        fail_step[failed] = step + steps[failed]  # the step whose end state failed
        step += m
        if step % record_every == 0 or step == n_steps:
            rec_t.append(step * dt)
            rec_x.append(x.copy())
            rec_loads.append(loads.copy())
        if np.all(status != core.OK):
            break
    t_all, x_all, l_all = np.array(rec_t), np.stack(rec_x, axis=1), np.stack(rec_loads, axis=1)
    results = []
    for j in range(n):
        keep = t_all < (fail_step[j] - 0.5) * dt if status[j] != core.OK else slice(None)
        xj = x_all[j][keep]
        results.append(SimulationResult(
            t=t_all[keep], q=xj[:, 0:4], qd=xj[:, 4:8], s=xj[:, 8], v=xj[:, 9], wheel_loads=l_all[j][keep],
            status=core.STATUS_NAMES[status[j]],
            status_time=None if status[j] == core.OK else float(fail_step[j] * dt),
        ))
    return results


def simulate(params: TrailerParams, t_end: float, dt: float = 1e-3, x0: np.ndarray | None = None,
             speed: float | SpeedProfile = 20.0, obstacle: Obstacle | None = None, record_every: int | None = None,
             roll_limit: float = DEFAULT_ROLL_LIMIT, pitch_limit: float = DEFAULT_PITCH_LIMIT,
             yaw_limit: float = DEFAULT_YAW_LIMIT) -> SimulationResult:
    """Simulate one trailer; see ``simulate_batch`` for the arguments."""
    if not isinstance(params, TrailerParams):
        raise TypeError(f"params must be a TrailerParams, got {type(params).__name__}")
    return simulate_batch(params, t_end, dt, x0=x0, speed=speed, obstacle=obstacle, record_every=record_every,
                          roll_limit=roll_limit, pitch_limit=pitch_limit, yaw_limit=yaw_limit, n=1)[0]
