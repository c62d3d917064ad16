"""Limit cycles born at the Hopf points: shooting and pseudo-arclength continuation in the speed.

A periodic orbit x(t + T) = x(t) of the 8 dynamic states (eqs. 2-9 at constant v, flat road) is a
zero of the shooting map

    G(x0, T, v) = Phi_T(x0; v) - x0,   with a phase condition  f(x_ref) . (x0 - x_ref) = 0,

Phi_T the compiled fixed-step RK4 flow (``trailer_gym.trailer.kernel.step``, the integrator of
the paper's §4) with N steps of dt = T / N. The curve of zeros in (x0, T, v) is followed by
pseudo-arclength continuation (Keller): an Euler predictor along the tangent, a Newton corrector
on G, the phase condition and tau . (y - y_pred) = 0, so that folds of cycles are passed. The
monodromy matrix dPhi/dx0 comes from central finite differences run as one batch with the orbit;
its eigenvalues are the Floquet multipliers (one is the trivial 1; the cycle is stable when all
others lie inside the unit circle).

Along the branch: folds of cycles (the speed tangent changes sign: an unstable branch turns into
a stable one or back), branch points (a real multiplier crosses +1 without a fold; for this
left-right symmetric model a symmetry-breaking pitchfork of cycles), period doubling (a real multiplier crosses -1: det(M + I) changes sign),
torus / Neimark-Sacker points (a complex pair crosses the unit circle) and the first wheel
lift-off (the smaller wheel load over the orbit drops below 1 % of the static load). Past
lift-off the model is only smooth through the tanh widths eps of eq. (9): the branch depends on
eps there, so by default the continuation stops at lift-off.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from trailer_gym.trailer import kernel as kernel
from trailer_gym.trailer.road import NO_OBSTACLE
from trailer_gym.trailer.hopf import N_DYNAMIC, HopfCriticality, criticality, hopf_points
from trailer_gym.common.validation import boolean, instance, integer, real
from trailer_gym.trailer.params import MAX_SPEED, TrailerParams

LIFTOFF_FRACTION = 0.01  # a wheel counts as lifted below 1 % of its static load (as in the figures' Fig. 7a)


@dataclass(frozen=True)
class BranchPoint:
    """One converged periodic orbit: speed v [m/s], period [s], initial state x0 (8,), half peak-to-peak
    amplitude of each state (8,), roll amplitude max|phi| [deg], the smallest wheel load over the orbit
    [N], Floquet multipliers (8, largest modulus first; one is the trivial 1) and whether the
    cycle is stable (all non-trivial multipliers inside the unit circle)."""

    v: float
    period: float
    x0: np.ndarray
    amplitude: np.ndarray
    roll_amplitude_deg: float
    min_wheel_load: float
    multipliers: np.ndarray
    stable: bool
    newton_iterations: int


@dataclass(frozen=True)
class BranchEvent:
    """A special point between branch points index-1 and index (v and roll amplitude interpolated
    linearly in the test function): 'fold', 'period_doubling', 'torus', 'branch_point' (a real
    multiplier crosses +1 without a fold), 'hopf' (the branch ends at another Hopf point), 'stability_change' (the count of multipliers outside the
    unit circle changes: accompanies each of the others) and 'liftoff'."""

    kind: str
    v: float
    roll_amplitude_deg: float
    index: int


@dataclass
class PeriodicBranch:
    """The continued branch: ``points`` in continuation order, ``events``, why it stopped, the Hopf
    data it started from, the steps per period N of the shooting map and the wall time [s]."""

    hopf: HopfCriticality
    points: list[BranchPoint] = field(default_factory=list)
    events: list[BranchEvent] = field(default_factory=list)
    stop_reason: str = ""
    steps_per_period: int = 0
    wall_time: float = 0.0

    def _array(self, name):
        return np.array([getattr(p, name) for p in self.points])

    @property
    def v(self) -> np.ndarray:
        return self._array("v")

    @property
    def period(self) -> np.ndarray:
        return self._array("period")

    @property
    def roll_amplitude_deg(self) -> np.ndarray:
        return self._array("roll_amplitude_deg")

    @property
    def stable(self) -> np.ndarray:
        return self._array("stable")

    @property
    def min_wheel_load(self) -> np.ndarray:
        return self._array("min_wheel_load")

    def first(self, kind: str) -> BranchEvent | None:
        return next((e for e in self.events if e.kind == kind), None)


class _Shooter:
    """Batched shooting map on the compiled RK4 kernel."""

    def __init__(self, params: TrailerParams, n_steps: int, delta: float = 1e-6):
        self.rows, self.n, self.delta = params.to_array(), int(n_steps), delta

    def flow(self, x0: np.ndarray, v: np.ndarray, T: float, n_steps: int | None = None):
        m = x0.shape[0]
        full = np.zeros((m, kernel.N_STATE))
        full[:, :N_DYNAMIC] = x0
        full[:, 9] = v
        n = self.n if n_steps is None else n_steps
        x, loads, status, _ = kernel.step(full, 0.0, self.rows, NO_OBSTACLE, T / self.n, n,
                                          math.pi / 2, math.pi / 2, math.pi)
        return x[:, :N_DYNAMIC], loads, status

    def field(self, x: np.ndarray, v: float) -> np.ndarray:
        full = np.zeros((1, kernel.N_STATE))
        full[0, :N_DYNAMIC], full[0, 9] = x, v
        return kernel.rhs(full, 0.0, self.rows, NO_OBSTACLE)[0][0, :N_DYNAMIC]

    def linearised(self, x0: np.ndarray, T: float, v: float):
        """(Phi - x0, monodromy M, dPhi/dT, dPhi/dv, status ok) by central differences in one batch."""
        d, n = self.delta, N_DYNAMIC
        X = np.repeat(x0[None, :], 2 * n + 3, axis=0)
        V = np.full(2 * n + 3, v)
        X[1:n + 1] += d * np.eye(n)
        X[n + 1:2 * n + 1] -= d * np.eye(n)
        dv = 1e-6 * max(1.0, v)
        V[2 * n + 1], V[2 * n + 2] = v + dv, v - dv
        end, _, status = self.flow(X, V, T)
        dT = 1e-6 * T
        endT = self._time_derivative(x0, T, v, dT)
        M = (end[1:n + 1] - end[n + 1:2 * n + 1]).T / (2 * d)
        dPhi_dv = (end[2 * n + 1] - end[2 * n + 2]) / (2 * dv)
        return end[0] - x0, M, endT, dPhi_dv, bool(np.all(status == 0))

    def _time_derivative(self, x0, T, v, dT):
        rows = []
        for s in (1.0, -1.0):
            full = np.zeros((1, kernel.N_STATE))
            full[0, :N_DYNAMIC], full[0, 9] = x0, v
            rows.append(kernel.step(full, 0.0, self.rows, NO_OBSTACLE, (T + s * dT) / self.n, self.n,
                                    math.pi / 2, math.pi / 2, math.pi)[0][0, :N_DYNAMIC])
        return (rows[0] - rows[1]) / (2 * dT)

    def orbit(self, x0: np.ndarray, T: float, v: float) -> tuple[np.ndarray, np.ndarray]:
        """States (N + 1, 8) and wheel loads (N, 2) at every RK4 step of one period."""
        full = np.zeros((1, kernel.N_STATE))
        full[0, :N_DYNAMIC], full[0, 9] = x0, v
        states, loads = [x0.copy()], []
        for _ in range(self.n):
            full, load, _, _ = kernel.step(full, 0.0, self.rows, NO_OBSTACLE, T / self.n, 1,
                                           math.pi / 2, math.pi / 2, math.pi)
            states.append(full[0, :N_DYNAMIC].copy())
            loads.append(load[0])
        return np.array(states), np.array(loads)


def _nontrivial(mult: np.ndarray) -> np.ndarray:
    return np.delete(mult, int(np.argmin(np.abs(mult - 1.0))))


def _tests(mult: np.ndarray) -> tuple[int, float, int]:
    """(unstable multiplier count, det(M + I) sign, unstable complex count) of the non-trivial multipliers."""
    nt = _nontrivial(mult)
    outside = np.abs(nt) > 1.0
    complex_ = np.abs(nt.imag) > 1e-8
    return int(outside.sum()), float(np.sign(np.prod(nt + 1.0).real)), int((outside & complex_).sum())


def periodic_orbits(params: TrailerParams, v_start: float, v_stop: float, *, ds: float = 0.05,
                    ds_max: float = 1.0, ds_min: float = 1e-5, max_steps: int = 200, start_roll_deg: float = 0.3,
                    steps_per_period: int | None = None, dt_max: float = 2.5e-3, max_newton: int = 8,
                    tol: float = 1e-9, max_roll_deg: float = 45.0, stop_at_liftoff: bool = True,
                    v_bounds: tuple[float, float] | None = None) -> PeriodicBranch:
    """Continue the limit-cycle branch born at the Hopf point nearest v_start towards v_stop.

    The Hopf point is searched by ``hopf_points`` within 2 m/s of v_start; the branch starts on the
    normal-form cycle (first Lyapunov coefficient, ``hopf.criticality``) of roll amplitude
    ``start_roll_deg`` (0.3 deg: large against the Newton tolerance, small enough for the
    sqrt law), on the side where the normal form puts the cycles. It stops when v passes v_stop,
    leaves ``v_bounds`` (default: v_start and v_stop widened by 5 m/s), when the cycle shrinks back
    below twice the start amplitude after it had grown past four times it (the branch ends at
    another Hopf point: a 'hopf' event), after ``max_steps``
    accepted points, when the roll amplitude exceeds ``max_roll_deg``, when the step size falls
    below ``ds_min`` (Newton failing), or at the first wheel lift-off if ``stop_at_liftoff``.
    ``stop_reason`` says which.

    ds, ds_max, ds_min: arclength steps in the combined norm of (x0 [rad, rad/s, m, m/s], T [s],
    v [m/s]); the step grows x1.5 after a Newton convergence in <= 3 iterations and halves after
    a failure (``max_newton`` iterations, ``tol`` on the update's max-norm). steps_per_period N:
    default ceil(T_Hopf / dt_max) with dt_max = 2.5 ms (the RK4 step of the figures' Fig. 7a is
    2 ms; the linear RK4 limit, ``linear.rk4_stable_dt``, is far larger except at walking pace).
    Past lift-off (``stop_at_liftoff=False``) the tanh transitions of eq. (9) last a few ms: use
    about T / 2300 (~0.5 ms); at 2.5 ms the discrete map resolves them poorly and the branch
    turns ragged (spurious small folds and multiplier flicker). The smoothing width itself
    matters little there: eps = 1 mm and 0.5 mm give the same branch to ~1e-4 (tests).
    """
    instance("params", params, TrailerParams)
    v_start = real("v_start", v_start, 0.0, MAX_SPEED, low_open=True, unit="m/s (MAX_SPEED)")
    v_stop = real("v_stop", v_stop, 0.0, MAX_SPEED, low_open=True, unit="m/s (MAX_SPEED)")
    # (name, value, low, high): ranges far outside the useful (documented defaults in the middle)
    checked = {name: real(name, value, lo, hi) for name, value, lo, hi in (
        ("ds", ds, 1e-8, 10.0), ("ds_max", ds_max, 1e-8, 10.0), ("ds_min", ds_min, 1e-12, 1.0),
        ("start_roll_deg", start_roll_deg, 1e-4, 10.0), ("dt_max", dt_max, 1e-5, 0.05),
        ("tol", tol, 1e-14, 1e-3), ("max_roll_deg", max_roll_deg, 0.1, 80.0))}
    ds, ds_max, ds_min, start_roll_deg, dt_max, tol, max_roll_deg = checked.values()
    if not ds_min <= ds <= ds_max:
        raise ValueError(f"need ds_min <= ds <= ds_max, got {ds_min}, {ds}, {ds_max}")
    max_steps, max_newton = integer("max_steps", max_steps, 1), integer("max_newton", max_newton, 1)
    if steps_per_period is not None:  # 20 resolve a cycle poorly; 1e5 per period is ~1 s of kernel per Newton step
        steps_per_period = integer("steps_per_period", steps_per_period, 20, 100000)
    stop_at_liftoff = boolean("stop_at_liftoff", stop_at_liftoff)
    if v_bounds is None:
        lo_b, hi_b = max(0.5, min(v_start, v_stop) - 5.0), max(v_start, v_stop) + 5.0
    else:
        if isinstance(v_bounds, (str, bytes)) or not hasattr(v_bounds, "__len__") or len(v_bounds) != 2:
            raise TypeError(f"v_bounds must be None or a pair (lo, hi) of speeds [m/s], got {v_bounds!r}")
        lo_b = real("v_bounds[0]", v_bounds[0], 0.0, low_open=True, unit="m/s (v_bounds = (lo, hi), 0 < lo < hi)")
        hi_b = real("v_bounds[1]", v_bounds[1], lo_b, low_open=True, unit="m/s (v_bounds = (lo, hi), 0 < lo < hi)")

    t0 = time.perf_counter()
    found = hopf_points(params, max(0.1, v_start - 2.0), min(v_start + 2.0, MAX_SPEED), resolution=0.25)
    if not found:
        raise ValueError(f"no Hopf point within 2 m/s of v_start = {v_start} m/s")
    hp = min(found, key=lambda h: abs(h.v - v_start))
    crit = criticality(params, hp.v)
    branch = PeriodicBranch(hopf=crit)
    T_h = 2 * math.pi / crit.omega
    n = steps_per_period or max(200, math.ceil(T_h / dt_max))
    branch.steps_per_period = n
    sh = _Shooter(params, n)
    static = params.static_wheel_load

    # normal-form start: x0 = 2 rho Re(q), rho from the roll amplitude, v on the cycles' side
    q = crit.q
    rho = math.radians(start_roll_deg) / (2 * abs(q[2]))
    dv_drho2 = -crit.omega * crit.l1 / crit.dre_dv
    y = np.concatenate([2 * rho * q.real, [T_h, crit.v + dv_drho2 * rho**2]])
    tau = np.concatenate([2 * q.real, [0.0, 2 * rho * dv_drho2]])
    tau /= np.linalg.norm(tau)
    direction_stop = math.copysign(1.0, v_stop - crit.v)

    def correct(y_pred, tau_ref, x_ref, g_ref):
        yk = y_pred.copy()
        for it in range(1, max_newton + 1):
            x0, T, v = yk[:N_DYNAMIC], yk[N_DYNAMIC], yk[N_DYNAMIC + 1]
            if not (T > 0 and v > 0):
                return None
            res, M, dT, dv, ok = sh.linearised(x0, T, v)
            if not ok or not np.all(np.isfinite(M)):
                return None
            J = np.zeros((N_DYNAMIC + 2, N_DYNAMIC + 2))
            J[:N_DYNAMIC, :N_DYNAMIC] = M - np.eye(N_DYNAMIC)
            J[:N_DYNAMIC, N_DYNAMIC], J[:N_DYNAMIC, N_DYNAMIC + 1] = dT, dv
            J[N_DYNAMIC, :N_DYNAMIC] = g_ref
            J[N_DYNAMIC + 1] = tau_ref
            F = np.concatenate([res, [g_ref @ (x0 - x_ref), tau_ref @ (yk - y_pred)]])
            try:
                step = np.linalg.solve(J, -F)
            except np.linalg.LinAlgError:
                return None
            yk = yk + step
            if np.abs(step).max() < tol and np.abs(F[:N_DYNAMIC]).max() < 1e3 * tol:
                res, M, dT, dv, ok = sh.linearised(yk[:N_DYNAMIC], yk[N_DYNAMIC], yk[N_DYNAMIC + 1])
                return yk, M, dT, dv, it
        return None

    def tangent(M, dT, dv, g_ref, tau_prev):
        J = np.zeros((N_DYNAMIC + 2, N_DYNAMIC + 2))
        J[:N_DYNAMIC, :N_DYNAMIC] = M - np.eye(N_DYNAMIC)
        J[:N_DYNAMIC, N_DYNAMIC], J[:N_DYNAMIC, N_DYNAMIC + 1] = dT, dv
        J[N_DYNAMIC, :N_DYNAMIC] = g_ref
        J[N_DYNAMIC + 1] = tau_prev
        t = np.linalg.solve(J, np.eye(N_DYNAMIC + 2)[-1])
        t /= np.linalg.norm(t)
        return t if t @ tau_prev >= 0 else -t

    def record(yk, M, iters):
        x0, T, v = yk[:N_DYNAMIC], yk[N_DYNAMIC], yk[N_DYNAMIC + 1]
        states, loads = sh.orbit(x0, T, v)
        mult = np.linalg.eigvals(M)
        mult = mult[np.argsort(-np.abs(mult))]
        return BranchPoint(v=float(v), period=float(T), x0=x0.copy(),
                           amplitude=0.5 * (states.max(axis=0) - states.min(axis=0)),
                           roll_amplitude_deg=float(np.degrees(np.abs(states[:, 2]).max())),
                           min_wheel_load=float(loads.min()), multipliers=mult,
                           stable=_tests(mult)[0] == 0, newton_iterations=iters)

    y_pred, x_ref = y.copy(), y[:N_DYNAMIC].copy()
    g_ref = sh.field(x_ref, y[-1])
    h = ds
    out = correct(y_pred, tau, x_ref, g_ref)
    if out is None:
        branch.stop_reason = "the first orbit near the Hopf point did not converge"
        branch.wall_time = time.perf_counter() - t0
        return branch
    y, M, dT, dv, iters = out
    g_ref = sh.field(y[:N_DYNAMIC], y[-1])
    tau = tangent(M, dT, dv, g_ref, tau)
    branch.points.append(record(y, M, iters))
    prev_tau_v = tau[-1]
    reason = f"max_steps = {max_steps} reached"
    while len(branch.points) < max_steps:
        y_pred = y + h * tau
        out = correct(y_pred, tau, y[:N_DYNAMIC], g_ref)
        if out is None:
            h *= 0.5
            if h < ds_min:
                reason = f"Newton failed down to ds_min = {ds_min} at v = {y[-1]:.4f} m/s"
                break
            continue
        y, M, dT, dv, iters = out
        g_ref = sh.field(y[:N_DYNAMIC], y[-1])
        tau = tangent(M, dT, dv, g_ref, tau)
        point = record(y, M, iters)
        prev = branch.points[-1]
        branch.points.append(point)
        i = len(branch.points) - 1
        _events(branch, prev, point, prev_tau_v, tau[-1], i, LIFTOFF_FRACTION * static)
        prev_tau_v = tau[-1]
        if iters <= 3:
            h = min(ds_max, 1.5 * h)
        if max(q.roll_amplitude_deg for q in branch.points) > 4 * start_roll_deg and \
                point.roll_amplitude_deg < 2 * start_roll_deg:
            # the cycle shrank back to zero: the branch ends at another Hopf point (beyond it PALC
            # would run the same orbits again with the opposite phase)
            branch.events.append(BranchEvent(kind="hopf", v=point.v, roll_amplitude_deg=0.0, index=i))
            reason = f"reached the Hopf point near v = {point.v:.3f} m/s (amplitude back to zero)"
            break
        if direction_stop * (point.v - v_stop) >= 0:
            reason = f"reached v_stop = {v_stop} m/s"
            break
        if not lo_b <= point.v <= hi_b:
            reason = f"left v_bounds = ({lo_b}, {hi_b}) m/s"
            break
        if point.roll_amplitude_deg > max_roll_deg:
            reason = f"roll amplitude above max_roll_deg = {max_roll_deg}"
            break
        if stop_at_liftoff and branch.first("liftoff") is not None:
            reason = "first wheel lift-off (non-smooth regime beyond; stop_at_liftoff=True)"
            break
    branch.stop_reason = reason
    branch.wall_time = time.perf_counter() - t0
    return branch


def _interp(a: float, b: float, pa: BranchPoint, pb: BranchPoint) -> tuple[float, float]:
    s = a / (a - b) if a != b else 0.5
    return (pa.v + s * (pb.v - pa.v), pa.roll_amplitude_deg + s * (pb.roll_amplitude_deg - pa.roll_amplitude_deg))


def _events(branch: PeriodicBranch, a: BranchPoint, b: BranchPoint, tau_a: float, tau_b: float, i: int,
            lift_load: float) -> None:
    ta, tb = _tests(a.multipliers), _tests(b.multipliers)
    found = []
    if tau_a * tau_b < 0:
        found.append(("fold", tau_a, tau_b))
    if ta[1] != tb[1]:
        da = np.prod(_nontrivial(a.multipliers) + 1).real
        db = np.prod(_nontrivial(b.multipliers) + 1).real
        found.append(("period_doubling", da, db))
    if ta[2] != tb[2]:
        ma = max((abs(m) for m in _nontrivial(a.multipliers) if abs(m.imag) > 1e-8), default=1.0) - 1
        mb = max((abs(m) for m in _nontrivial(b.multipliers) if abs(m.imag) > 1e-8), default=1.0) - 1
        found.append(("torus", ma, mb))
    if ta[0] != tb[0]:
        found.append(("stability_change", 0.5, -0.5))
        if not found[:-1]:
            # a real multiplier crossed +1 away from a fold: a branch point of cycles (for this
            # left-right symmetric trailer, a symmetry-breaking pitchfork)
            found.append(("branch_point", 0.5, -0.5))
    if a.min_wheel_load >= lift_load > b.min_wheel_load and branch.first("liftoff") is None:
        found.append(("liftoff", a.min_wheel_load - lift_load, b.min_wheel_load - lift_load))
    for kind, fa, fb in found:
        v, amp = _interp(fa, fb, a, b)
        branch.events.append(BranchEvent(kind=kind, v=float(v), roll_amplitude_deg=float(amp), index=i))
