"""Simulate the spatial suitcase (``spatial``): initial states, obstacles, recorded histories."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from trailer_gym.common.validation import integer, one_of, real, step_count
from trailer_gym.trailer.simulation import SpeedProfile, result_repr
from trailer_gym.common.status import Status
from trailer_gym.suitcase import spatial as S
from trailer_gym.suitcase.params import SuitcaseParams

WHEEL_NAMES = ("right", "left")
SIDES = {"right": S.RIGHT, "left": S.LEFT}


@dataclass(frozen=True)
class SuitcaseObstacle:
    """A cylinder of diameter ``diameter`` [m] on the belt under one wheel (the seed paper's Fig. 2).

    ``distance`` [m]: belt travel until that wheel meets the cylinder's axis. The profile is the
    one a wheel of the suitcase's ``wheel_radius`` traces (docs/suitcase.md#obstacle-profile), so d0 must stay below 2 r_w.
    """

    diameter: float
    side: str = "left"
    distance: float = 0.3

    def __post_init__(self) -> None:
        one_of("SuitcaseObstacle.side", self.side, tuple(SIDES))
        object.__setattr__(self, "diameter", real("SuitcaseObstacle.diameter", self.diameter, 0.0, None,
                                                  low_open=True, unit="m"))
        object.__setattr__(self, "distance", real("SuitcaseObstacle.distance", self.distance, 0.0, None, unit="m"))

    def to_array(self, params: SuitcaseParams) -> np.ndarray:
        if not self.diameter < 2 * params.wheel_radius:
            raise ValueError(f"SuitcaseObstacle.diameter must be below 2 * wheel_radius = {2 * params.wheel_radius} m, "
                             f"got {self.diameter}")
        lead_in = 2.0 * math.sqrt(params.wheel_radius * self.diameter / 2)  # the traced profile starts this far ahead
        if not self.distance > lead_in:
            raise ValueError(f"SuitcaseObstacle.distance must exceed the profile's lead-in 2 sqrt(r_w d0 / 2) = "
                             f"{lead_in:.4g} m (the wheel would start on the obstacle), got {self.distance}")
        return np.array([SIDES[self.side], -params.l_h + self.distance, self.diameter / 2, params.wheel_radius])


NO_OBSTACLE = np.array([-1.0, 0.0, 0.01, 0.03])


@dataclass(frozen=True)
class SuitcaseEvent:
    time: float
    kind: str  # "impact", "lift-off", "kink" (the wheel passes an edge of the obstacle) or "overturn"
    wheel: str | None


@dataclass(frozen=True, repr=False)
class SuitcaseResult:
    """Histories (first axis: record times): orientation angles [rad] of R = Rz(psi) Ry(theta) Rx(phi),
    wheel heights above the road [m] and normal forces [N] (columns right, left), the lateral no-slip
    force [N], the motion state (``spatial.MODE_NAMES``); the located events; the final status
    (a :class:`trailer_gym.common.status.Status`, the trailer's words: "ok", "rolled_over" -- formerly
    "overturned", which still compares equal --, "diverged" or "event_overflow") and its time; ``painleve`` counts switches
    where no contact set was consistent (rigid no-slip contact; docs/suitcase.md#painleve-type-case)."""

    t: np.ndarray
    psi: np.ndarray
    theta: np.ndarray
    phi: np.ndarray
    wheel_heights: np.ndarray
    normal_forces: np.ndarray
    lateral_force: np.ndarray
    mode: np.ndarray
    state: np.ndarray
    events: list[SuitcaseEvent]
    status: str
    status_time: float | None
    painleve: int

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def overturned(self) -> bool:
        """The suitcase fell over sideways (status "rolled_over")."""
        return self.status == "rolled_over"

    def __repr__(self) -> str:
        return result_repr(self) + f" [{len(self.events)} events]"


def suitcase_initial_state(params: SuitcaseParams, speed: float, psi: float = 0.0, lift: float = 0.0,
                           lifted_wheel: str = "left") -> np.ndarray:
    """Rectilinear motion at ``speed`` with yaw ``psi``, optionally tilted about the axis from A to the
    other wheel until ``lifted_wheel`` is ``lift`` metres above the road (the seed paper's "initial
    tilting angle"), with the velocities that the remaining contacts allow."""
    if not isinstance(params, SuitcaseParams):
        raise TypeError(f"params must be a SuitcaseParams, got {type(params).__name__}")
    speed = real("speed", speed, 0.0, MAX_SPEED, unit="m/s")
    psi = real("psi", psi, -math.pi, math.pi, unit="rad")
    lift = real("lift", lift, 0.0, None, unit="m")
    one_of("lifted_wheel", lifted_wheel, tuple(SIDES))
    p = params.to_array()
    y = np.zeros(S.N_STATE)
    y[0:4] = S.quaternion(psi, params.pitch0, 0.0)
    y[8] = speed
    if lift > 0:
        j = SIDES[lifted_wheel]
        R0 = np.array(S.rotation(y[0:4])).reshape(3, 3)
        pivot = R0 @ np.array(S.body_points(p)[1 - j])
        axis = pivot / np.linalg.norm(pivot)
        q0 = np.array(y[0:4])

        def rotated(angle: float) -> np.ndarray:
            half = 0.5 * angle
            qa = np.array([math.cos(half), *(math.sin(half) * axis)])
            w1, x1, y1, z1 = qa
            w2, x2, y2, z2 = q0
            return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                             w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])

        def height(angle: float) -> float:
            yy = y.copy()
            yy[0:4] = rotated(angle)
            return S.geometry(yy, p, NO_OBSTACLE)[5][j] - lift

        sign = 1.0 if height(1e-3) > height(0.0) else -1.0
        angles = np.linspace(0.0, math.pi / 2, 91)
        reach = [height(sign * a) for a in angles]
        if max(reach) < 0:
            raise ValueError(f"lift must be below {max(reach) + lift:.3f} m for this suitcase, got {lift}")
        top = int(np.argmax(np.array(reach) >= 0))
        angle = brentq(lambda a: height(sign * a), 0.0, angles[top])
        y[0:4] = rotated(sign * angle)
    mode = S.touching_wheels(y, p, NO_OBSTACLE)
    y = S.project_velocity(y, mode, p, NO_OBSTACLE)
    if not np.all(np.isfinite(y)):  # SuitcaseParams' bounds keep this away; blame params, not a caller's x0
        raise ValueError(f"params give a non-finite initial state (speed {speed} m/s, lift {lift} m): {params!r} "
                         f"is outside what the model can compute in double precision")
    return y


MAX_SPEED = 10.0  # [m/s] the model is a hand-pulled suitcase: a sprint is the fastest pull
# RK4 steps of one run: ~20 s of kernel at its ~0.5 M steps/s (measured: 60 s of rolling at dt = 1 ms in
# 0.11 s on a shared core), as planar_rocking's 1e7; the longest default run, 3600 s at 1 ms, is 3.6e6
MAX_STEPS = 10**7
# recorded rows of one run: ~3 GB at the ~760 B a row costs (measured with tracemalloc); 3600 s recorded
# at every 1 ms step is 3.6e6 rows
MAX_RECORDS = 4 * 10**6
# located events of one run: a 24 MB buffer (3 float64 a row), 100 x the default 10000; a settled
# suitcase has none, a rocking one a few per second (settle_speed ends Zeno sequences)
MAX_EVENTS = 10**6


def max_step(params: SuitcaseParams) -> float:
    """The largest RK4 step [s] ``simulate_suitcase`` accepts for ``params``.

    Between events the contact constraints are held by the Baumgarte law e'' + kd e' + kp e = 0 (e a
    constraint error), whose modes s^2 + kd s + kp = 0 are the stiffest of the model (20 1/s, a
    double root, for the defaults; the free rocking is ~6 1/s). RK4 is stable for |s| dt <= 2.78, but
    the mode is then barely damped; at |s| dt <= 0.5 its per-step amplification is within 3e-4 of the
    exact exp(s dt), so the limit is 0.5 / max|s| (25 ms for the defaults). Measured with
    bench/fuzz_envs.py --ids SuitcaseSpeed-v0 --wheels (bang-bang walkers over random obstacles): no fuzzed SuitcaseSpeed episode
    diverges at 25 ms steps; at 50 ms some do, at 100 ms (control_dt = 1.0 with 10 sub-steps) 14 of 32.
    """
    kp, kd = params.baumgarte_p, params.baumgarte_d
    disc = kd * kd - 4.0 * kp
    fastest = (kd + math.sqrt(disc)) / 2.0 if disc >= 0 else math.sqrt(kp)
    return 0.5 / fastest


def simulate_suitcase(params: SuitcaseParams, t_end: float, speed: float | SpeedProfile = 1.0,
                      obstacle: SuitcaseObstacle | None = None, x0: np.ndarray | None = None,
                      dt: float = 1e-3, lateral_hand_acceleration: float = 0.0, record_every: int = 1,
                      max_events: int = 10000) -> SuitcaseResult:
    """Simulate the suitcase pulled at ``speed`` [m/s] (or a ``SpeedProfile``; the hand may also
    accelerate sideways by ``lateral_hand_acceleration`` m/s^2), from ``x0`` (default: rectilinear
    motion; see ``suitcase_initial_state``), for ``t_end`` seconds with RK4 steps of ``dt``.

    Allowed: 0 < t_end <= 3600 s; 0 < dt <= ``max_step(params)``; speed (and a SpeedProfile's v0) in
    [0, MAX_SPEED] m/s, its acceleration finite (a constant or a callable of t returning one, checked
    at every step); |lateral_hand_acceleration| <= 100 m/s^2; record_every an integer >= 1 (every
    record_every-th step is recorded, and the last); max_events an integer in [1, MAX_EVENTS = 1e6]
    (more events end the run with status "event_overflow"). At most MAX_STEPS = 1e7 steps
    (t_end / dt) and MAX_RECORDS = 4e6 recorded rows (t_end / (dt record_every)). Anything else
    raises TypeError or ValueError naming the argument.
    """
    if not isinstance(params, SuitcaseParams):
        raise TypeError(f"params must be a SuitcaseParams, got {type(params).__name__}")
    t_end = real("t_end", t_end, 0.0, 3600.0, low_open=True, unit="s")
    limit = max_step(params)
    dt = real("dt", dt, 0.0, limit, low_open=True, unit="s (the RK4 limit of the constraint stabilisation, max_step)")
    n_steps = step_count(t_end, dt, MAX_STEPS, "~20 s of kernel time per run")  # dt = 1e-9 s: half an hour
    record_every = integer("record_every", record_every, 1)
    n_rows = 1 + -(-n_steps // record_every)  # the start, every record_every-th step and the last
    if n_rows > MAX_RECORDS:
        raise ValueError(f"t_end / (dt * record_every) must be at most {MAX_RECORDS:.0e} recorded rows (MAX_RECORDS), "
                         f"got {n_rows:.3g} (t_end = {t_end} s, dt = {dt} s, record_every = {record_every}); "
                         f"raise record_every")
    max_events = integer("max_events", max_events, 1, MAX_EVENTS)  # MAX_EVENTS: 10**12 asked numpy for 21.8 TiB
    lateral_hand_acceleration = real("lateral_hand_acceleration", lateral_hand_acceleration, -100.0, 100.0,
                                     unit="m/s^2")
    if obstacle is not None and not isinstance(obstacle, SuitcaseObstacle):
        raise TypeError(f"obstacle must be a SuitcaseObstacle or None, got {type(obstacle).__name__}")
    if isinstance(speed, SpeedProfile):
        profile = speed
        real("speed (SpeedProfile.v0)", profile.v0, 0.0, MAX_SPEED, unit="m/s")
        if not callable(profile.acceleration):
            real("speed (SpeedProfile.acceleration)", profile.acceleration, unit="m/s^2")
    else:
        profile = SpeedProfile(real("speed", speed, 0.0, MAX_SPEED, unit="m/s"))
    p = params.to_array()
    obst = NO_OBSTACLE if obstacle is None else obstacle.to_array(params)
    y = suitcase_initial_state(params, profile.v0) if x0 is None else np.array(x0, dtype=np.float64)
    if y.shape != (S.N_STATE,) or not np.all(np.isfinite(y)):  # only a caller's x0 (the default raised above)
        raise ValueError(f"x0 must be a finite array of shape ({S.N_STATE},), got shape {y.shape}"
                         + ("" if y.shape != (S.N_STATE,) else " with non-finite entries"))
    touching = S.touching_wheels(y, p, obst)
    mode, _ = S.consistent_mode(y, touching, 0.0, 0.0, p, obst)
    events = np.zeros((max_events, 3))
    stats = np.zeros(1, dtype=np.int64)
    callable_accel = callable(profile.acceleration)
    rows, times, modes, states = [], [], [], []
    t, n_events, status = 0.0, 0, S.OK

    def accel_at(t: float) -> float:
        return real(f"speed (SpeedProfile.acceleration({t:g}))", profile.acceleration(t), unit="m/s^2")

    def record(y, mode, a):
        rows.append(S.observe(y, mode, a, lateral_hand_acceleration, p, obst))
        times.append(t)
        modes.append(mode)
        states.append(y.copy())

    a = accel_at(0.0) if callable_accel else float(profile.acceleration)
    record(y, mode, a)
    step = 0
    chunk = 1 if callable_accel else record_every
    while step < n_steps and status == S.OK:
        m = min(chunk, n_steps - step)
        a = accel_at(step * dt) if callable_accel else float(profile.acceleration)
        y, mode, t, n_events, status = S.advance(y, mode, t, dt, m, a, lateral_hand_acceleration, p, obst,
                                                 events, n_events, stats)
        step += m
        if status != S.DIVERGED and (step % record_every == 0 or step == n_steps or status != S.OK):
            record(y, mode, a)
    obs = np.array(rows)
    ev = [SuitcaseEvent(float(tt), S.EVENT_NAMES[int(k)], None if w < 0 else WHEEL_NAMES[int(w)])
          for tt, k, w in events[:n_events]]
    return SuitcaseResult(
        t=np.array(times), psi=obs[:, 0], theta=obs[:, 1], phi=obs[:, 2], wheel_heights=obs[:, 3:5],
        normal_forces=obs[:, 5:7], lateral_force=obs[:, 7], mode=np.array(modes), state=np.array(states),
        events=ev, status=Status(S.STATUS_NAMES[status]), status_time=None if status == S.OK else float(t),
        painleve=int(stats[0]),
    )
