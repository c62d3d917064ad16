"""Simulate the trailer: fixed-step RK4 over a batch, with recorded time histories.

``simulate`` runs one trailer, ``simulate_batch`` many (each with its own parameters, initial
state and obstacle) through the same compiled kernel, so batch == single exactly.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from trailer_gym.common.validation import instance, integer, real, real_type
from trailer_gym.common.validation import step_count as checked_step_count
from trailer_gym.trailer.analysis import rk4_stable_dt
from trailer_gym.trailer import kernel as core
from trailer_gym.trailer.road import NO_OBSTACLE, Obstacle
from trailer_gym.trailer.params import MAX_SPEED, TrailerParams
from trailer_gym.common.status import Status

DEFAULT_ROLL_LIMIT = math.pi / 3  # [rad] past any static tipping angle, short of the strut singularity at pi/2
DEFAULT_PITCH_LIMIT = math.pi / 3  # [rad] tipped about the lateral axis (k < k_cr of eq. 14)
DEFAULT_YAW_LIMIT = math.pi / 2  # [rad] jack-knife: the tyre slip of eq. (8) loses its meaning
DEFAULT_HITCH_LIMIT = 1.0  # [m] the hitch spring-damper stands in for the towing car's rear: no car gives a metre
# [rad] the largest roll, pitch or yaw limit accepted: past 90 deg the strut meets the singularity e_z . E_Z -> 0
# (d unbounded) and the tyre slip of eq. (8) loses its meaning (docs/model.md#failure-limits); the trailer envs'
# config caps its limits at the same pi/2
MAX_ANGLE_LIMIT = math.pi / 2
# RK4 steps per run (t_end / dt): ~8 s of one trailer at the kernel's ~1.2 M steps/s (bench/bench_trailer.py),
# the same cap as the suitcase's planar_rocking (trailer_gym.suitcase.planar.MAX_STEPS); the documented runs
# (README, docs, the figures' 150 s at 2 ms, the tests' 5 s at 25 us) take at most 2e5
MAX_STEPS = 10_000_000
# recorded samples of one call, all members together: 96 bytes each (10 states and 2 loads in float64), so
# ~1 GB; the figures' largest chunk (64 runs of 150 s recorded every 10 ms) records 9.6e5
MAX_RECORDS = 10_000_000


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

    def __post_init__(self) -> None:
        # the kinds only (a string, a bool or None is refused by name): the ranges are the simulator's
        # (the trailer's and the suitcase's differ), checked by simulate / simulate_suitcase
        object.__setattr__(self, "v0", real_type("SpeedProfile.v0", self.v0, "a real number [m/s]"))
        if not callable(self.acceleration):
            object.__setattr__(self, "acceleration", real_type(
                "SpeedProfile.acceleration", self.acceleration, "a real number [m/s^2] or a callable of t [s]"))


@dataclass(frozen=True, repr=False)
class SimulationResult:
    """Recorded histories (first axis: record times) and how the run ended.

    ``q`` = [psi, theta, phi, u] [rad, rad, rad, m], ``qd`` their rates, ``wheel_loads`` the vertical
    tyre loads [right, left] in N (eq. 9), ``s`` the hitch travel [m], ``v`` the towing speed [m/s].
    Named columns: ``psi``, ``theta``, ``phi``, ``u`` (= ``q[:, 0..3]``) and their rates ``psi_d``,
    ``theta_d``, ``phi_d``, ``u_d`` (= ``qd[:, 0..3]``).
    ``status`` (a :class:`trailer_gym.common.status.Status`, the words shared with the suitcase) is "ok",
    "rolled_over", "pitched_over", "jackknifed", "diverged", "stopped" (the towing speed reached zero)
    or "hitch_overtravel" (|u| > hitch_limit); ``status_time`` [s] is the end of the step at which
    that was detected (None for ok). Records stop at the last valid state: nothing non-finite is
    returned.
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

    psi = property(lambda self: self.q[:, 0], doc="yaw (hitch) angle psi [rad] per record")
    theta = property(lambda self: self.q[:, 1], doc="pitch theta [rad] per record")
    phi = property(lambda self: self.q[:, 2], doc="roll phi [rad] per record")
    u = property(lambda self: self.q[:, 3], doc="lateral hitch displacement u [m] per record")
    psi_d = property(lambda self: self.qd[:, 0], doc="yaw rate [rad/s] per record")
    theta_d = property(lambda self: self.qd[:, 1], doc="pitch rate [rad/s] per record")
    phi_d = property(lambda self: self.qd[:, 2], doc="roll rate [rad/s] per record")
    u_d = property(lambda self: self.qd[:, 3], doc="lateral hitch velocity [m/s] per record")

    def __repr__(self) -> str:
        return result_repr(self)


def result_repr(res) -> str:
    """Compact repr of a simulation result: record count, time span, status (not the arrays)."""
    t = res.t
    span = f"t = {t[0]:.4g}..{t[-1]:.4g} s" if len(t) else "no records"
    when = "" if res.status_time is None else f" at {res.status_time:.4g} s"
    return f"{type(res).__name__}({len(t)} records, {span}, status={str(res.status)!r}{when})"


def _params_rows(params: TrailerParams | Sequence[TrailerParams], n: int) -> tuple[list[TrailerParams], np.ndarray]:
    plist = [params] * n if isinstance(params, TrailerParams) else list(params)
    if len(plist) != n or not all(isinstance(p, TrailerParams) for p in plist):
        raise TypeError(f"params must be a TrailerParams or a sequence of {n} TrailerParams")
    return plist, np.stack([p.to_array() for p in plist])


STEP_SAFETY = 2.0  # the controlled step keeps dt (or its substeps) this factor below the RK4 limit at low speed
_V_LINEAR = 1.0  # [m/s] below this the RK4 limit is proportional to v (tyre terms ~ 1/v), checked in tests
_V_TOP = MAX_SPEED  # [m/s] highest speed considered (params.MAX_SPEED)


@functools.lru_cache(maxsize=1024)
def resolved_speed(params: TrailerParams, dt: float) -> float:
    """The speed [m/s] above which a fixed RK4 step dt is resolved: STEP_SAFETY * dt <= the RK4
    stability limit of the linearised model (``analysis.rk4_stable_dt``). Below it the kernel
    subdivides each step in proportion (``trailer_gym.trailer.kernel``'s step-control note).

    Raises ValueError naming ``dt`` when no speed up to 100 m/s resolves it.
    """
    target = STEP_SAFETY * dt
    slope = rk4_stable_dt(params, _V_LINEAR) / _V_LINEAR
    v = target / slope
    if v <= _V_LINEAR:  # the proportional regime: one correction for the small curvature
        return max(v, target / (rk4_stable_dt(params, v) / v))
    if rk4_stable_dt(params, _V_TOP) < target:
        raise ValueError(f"dt must be <= {rk4_stable_dt(params, _V_TOP) / STEP_SAFETY:.4g} s for this trailer (half "
                         f"its RK4 stability limit at {_V_TOP} m/s, analysis.rk4_stable_dt), got {dt}")
    lo, hi = _V_LINEAR, _V_TOP
    for _ in range(40):  # bisection to 1e-10 of the bracket
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if rk4_stable_dt(params, mid) >= target else (mid, hi)
    return hi


def _initial_states(x0, n: int, profile_v0: float | None, plist: list[TrailerParams]) -> np.ndarray:
    if x0 is None:
        x = np.tile(initial_state(20.0 if profile_v0 is None else profile_v0), (n, 1))
    else:
        arr = np.asarray(x0, dtype=np.float64)
        if arr.shape not in ((core.N_STATE,), (n, core.N_STATE)):
            raise ValueError(f"x0 must have shape ({core.N_STATE},) or ({n}, {core.N_STATE}) "
                             f"({', '.join(core.STATE_NAMES)}), got {arr.shape}")
        x = np.array(np.broadcast_to(arr, (n, core.N_STATE)))
    if not np.all(np.isfinite(x)):
        raise ValueError("x0 must be finite")
    if not np.all(x[:, 9] > 0):
        raise ValueError(f"x0's speed entry (x0[9], v) must be > 0 m/s, got {x[:, 9].min()}")
    if not np.all(x[:, 9] <= MAX_SPEED):
        raise ValueError(f"x0's speed entry (x0[9], v) must be <= MAX_SPEED = {MAX_SPEED} m/s, got {x[:, 9].max()}")
    if profile_v0 is not None and x0 is not None and not np.allclose(x[:, 9], profile_v0, rtol=1e-12, atol=0):
        raise ValueError(f"x0's speed entry (x0[9] = {x[:, 9].tolist()}) disagrees with speed's v0 = {profile_v0} "
                         "m/s: pass speed=None to start at x0's speed")
    for row, p in zip(x, plist):
        if p.rigid_hitch:
            row[3] = row[7] = 0.0
    return x


def simulate_batch(params: TrailerParams | Sequence[TrailerParams], t_end: float, dt: float = 1e-3,
                   x0: np.ndarray | None = None, speed: float | SpeedProfile | None = None,
                   obstacle: Obstacle | Sequence[Obstacle | None] | None = None, record_every: int | None = None,
                   roll_limit: float = DEFAULT_ROLL_LIMIT, pitch_limit: float = DEFAULT_PITCH_LIMIT,
                   yaw_limit: float = DEFAULT_YAW_LIMIT, hitch_limit: float = DEFAULT_HITCH_LIMIT,
                   n: int | None = None) -> list[SimulationResult]:
    """Simulate a batch of trailers for ``t_end`` seconds with RK4 step ``dt``, in one kernel call.

    The batch size is ``n``, or len(params), len(obstacle) or len(x0) when those are sequences.
    ``x0`` (10,) or (n, 10) defaults to rectilinear motion at the speed's v0; ``speed`` is a constant
    speed [m/s] or a ``SpeedProfile`` shared by the batch (None: x0's speed entry, or 20 m/s without
    x0; a speed that disagrees with x0's is refused). Records every ``record_every`` steps (default:
    every 10 ms; a value above the run's step count records the start and the end only) and the last
    step. Steps are controlled inside the kernel: split where a wheel
    crosses a kink of the obstacle profile, subdivided below ``resolved_speed(params, dt)``; a run
    whose speed reaches zero ends with status "stopped".

    Allowed: 0 < dt <= t_end with t_end / dt <= ``MAX_STEPS`` (1e7) steps; at most ``MAX_RECORDS``
    (1e7) recorded samples over the batch; speeds (x0's, a constant ``speed``, a ``SpeedProfile``'s
    v0 and the speed it reaches by t_end) up to ``MAX_SPEED`` (100 m/s); roll, pitch and yaw limits in
    (0, pi/2] rad (``MAX_ANGLE_LIMIT``). Anything else raises TypeError or ValueError naming the argument.
    """
    t_end = real("t_end", t_end, 0.0, low_open=True, unit="s")
    dt = real("dt", dt, 0.0, t_end, low_open=True, unit="s (at most t_end)")
    n_steps = step_count(t_end, dt)
    for name, limit in (("roll_limit", roll_limit), ("pitch_limit", pitch_limit), ("yaw_limit", yaw_limit)):
        real(name, limit, 0.0, MAX_ANGLE_LIMIT, low_open=True,
             unit="rad (pi/2: the strut singularity and eq. 8's slip, docs/model.md#failure-limits)")
    hitch_limit = real("hitch_limit", hitch_limit, 0.0, low_open=True, finite=False, unit="m (math.inf: none)")
    if speed is None or isinstance(speed, SpeedProfile):
        profile = speed
    else:
        profile = SpeedProfile(real("speed", speed, 0.0, MAX_SPEED, low_open=True, unit="m/s (MAX_SPEED)"))
    if profile is not None:
        real("speed (SpeedProfile.v0)", profile.v0, 0.0, MAX_SPEED, low_open=True, unit="m/s (MAX_SPEED)")
    sizes = [len(params)] if not isinstance(params, (TrailerParams, str)) and hasattr(params, "__len__") else []
    if not (sizes or isinstance(params, TrailerParams)):
        raise TypeError(f"params must be a TrailerParams or a sequence of TrailerParams, got {type(params).__name__}")
    if obstacle is not None and not isinstance(obstacle, Obstacle):
        if isinstance(obstacle, str) or not hasattr(obstacle, "__len__"):
            raise TypeError(f"obstacle must be an Obstacle, None, or a sequence of those, got {obstacle!r}")
        sizes.append(len(obstacle))
    if x0 is not None and np.ndim(x0) == 2:
        sizes.append(len(x0))
    if n is not None:
        sizes.append(integer("n", n, 1))
    n = sizes[0] if sizes else 1
    if n < 1 or any(s_ != n for s_ in sizes):
        raise ValueError(f"batch sizes must agree and be >= 1, got {sizes}")
    plist, p_arr = _params_rows(params, n)
    v_resolved = np.array([resolved_speed(p, dt) for p in plist])
    obstacles = [obstacle] * n if obstacle is None or isinstance(obstacle, Obstacle) else list(obstacle)
    if not all(o is None or isinstance(o, Obstacle) for o in obstacles):
        raise TypeError("obstacle must be an Obstacle, None, or a sequence of those")
    o_arr = np.stack([NO_OBSTACLE if o is None else o.to_array(p.l) for o, p in zip(obstacles, plist)])
    x = _initial_states(x0, n, None if profile is None else profile.v0, plist)
    record_every = default_record_every(dt) if record_every is None else integer("record_every", record_every, 1)
    # every record_every >= n_steps records the same (the start and the last step): the kernel's int64 needs it
    record_every = min(record_every, n_steps)
    n_rec = 1 + -(-n_steps // record_every)
    if n * n_rec > MAX_RECORDS:
        least = -(-n_steps // max(1, MAX_RECORDS // n - 1))
        raise ValueError(f"record_every: {n} run(s) x {n_rec} records = {n * n_rec:.3g} samples exceed MAX_RECORDS = "
                         f"{MAX_RECORDS:.0e} (~1 GB); pass record_every >= {least} (got {record_every}) or shorten "
                         f"t_end = {t_end} s")
    accel = np.zeros(1) if profile is None else _acceleration_path(profile, n_steps, dt)

    rec_x, rec_loads = np.empty((n, n_rec, core.N_STATE)), np.empty((n, n_rec, 2))
    loads, status, steps = np.empty((n, 2)), np.zeros(n, dtype=np.int8), np.zeros(n, dtype=np.int64)
    core.advance(x, np.broadcast_to(accel, (n, accel.size)), p_arr, o_arr, dt, n_steps, roll_limit, pitch_limit,
                 yaw_limit, loads, status, steps, v_resolved=v_resolved, record_every=record_every,
                 records=(rec_x, rec_loads), hitch_limit=hitch_limit)
    rec_steps = np.minimum(np.arange(n_rec) * record_every, n_steps)
    results = []
    for j in range(n):
        failed = status[j] != core.OK
        keep = rec_steps < steps[j] if failed else slice(None)  # records before the step that failed
        xj = rec_x[j][keep]
        results.append(SimulationResult(
            t=rec_steps[keep] * dt, q=xj[:, 0:4], qd=xj[:, 4:8], s=xj[:, 8], v=xj[:, 9], wheel_loads=rec_loads[j][keep],
            status=Status(core.STATUS_NAMES[status[j]]), status_time=float(steps[j] * dt) if failed else None,
        ))
    return results


def default_record_every(dt: float) -> int:
    """The record interval in steps when none is given: every 10 ms."""
    return max(1, round(0.01 / dt))


def step_count(t_end: float, dt: float, t_name: str = "t_end") -> int:
    """RK4 steps of a run, ceil(t_end / dt); ValueError naming t_end (``t_name``) and dt beyond ``MAX_STEPS``."""
    return checked_step_count(t_end, dt, MAX_STEPS, "~8 s of kernel time per run", t_name)


def _acceleration_path(profile: SpeedProfile, n_steps: int, dt: float) -> np.ndarray:
    """The towing acceleration of every step (one value when it is a constant); ValueError naming ``speed``
    where the profile's speed would pass ``MAX_SPEED``."""
    if callable(profile.acceleration):
        fn, values = profile.acceleration, []
        for k in range(n_steps):
            a = fn(k * dt)
            if type(a) is not float:  # the plain case stays a fast append; anything else is checked by name
                a = real_type(f"speed (SpeedProfile.acceleration({k * dt:g}))", a, "a real number [m/s^2]")
            values.append(a)
        path = np.array(values, dtype=np.float64)
    else:
        path = np.array([float(profile.acceleration)])
    bad = np.flatnonzero(~np.isfinite(path))
    if bad.size:
        raise ValueError(f"speed profile acceleration must be finite, got {path[bad[0]]!r} at t = {bad[0] * dt}")
    # v is integrated exactly (dv/dt = a held over each step): its top speed is known before the run
    top = profile.v0 + (np.cumsum(path).max() * dt if path.size > 1 else max(0.0, path[0]) * n_steps * dt)
    if top > MAX_SPEED:
        raise ValueError(f"speed: the SpeedProfile (v0 = {profile.v0} m/s) reaches {top:.4g} m/s by t_end = "
                         f"{n_steps * dt:.6g} s, above MAX_SPEED = {MAX_SPEED} m/s")
    return path


def simulate(params: TrailerParams, t_end: float, dt: float = 1e-3, x0: np.ndarray | None = None,
             speed: float | SpeedProfile | None = None, obstacle: Obstacle | None = None,
             record_every: int | None = None, roll_limit: float = DEFAULT_ROLL_LIMIT,
             pitch_limit: float = DEFAULT_PITCH_LIMIT, yaw_limit: float = DEFAULT_YAW_LIMIT,
             hitch_limit: float = DEFAULT_HITCH_LIMIT) -> SimulationResult:
    """Simulate one trailer; see ``simulate_batch`` for the arguments."""
    instance("params", params, TrailerParams)
    if obstacle is not None and not isinstance(obstacle, Obstacle):
        raise TypeError(f"obstacle must be an Obstacle or None, got {obstacle!r}")
    if x0 is not None and np.ndim(x0) != 1:
        raise ValueError(f"x0 must have shape ({core.N_STATE},), got {np.shape(x0)}")
    return simulate_batch(params, t_end, dt, x0=x0, speed=speed, obstacle=obstacle, record_every=record_every,
                          roll_limit=roll_limit, pitch_limit=pitch_limit, yaw_limit=yaw_limit, hitch_limit=hitch_limit,
                          n=1)[0]
