"""Batched, pure trailer dynamics: right-hand side (eqs. 2-9) and fixed-step RK4 (paper §4).

State (``STATE_NAMES``, leading batch axis)::

    x = [psi, theta, phi, u, psi_d, theta_d, phi_d, u_d, s, v]

with s the travel of the hitch A along X (where the road profile is read) and v = ds/dt the
towing speed; the input is the towing acceleration a = dv/dt, held constant over each step. For a
rigid hitch (k1 = inf) the 3-DoF equations are used and u = u_d = 0 stay exactly zero.

Everything here is a pure function of arrays: params as ``TrailerParams.to_array()`` rows, road
obstacles as ``Obstacle.to_array()`` rows. numba compiles the hot loop; the generated modules give
the kinematics and the force laws of eqs. (7)-(9) are evaluated here on those numbers.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from trailer_gym.trailer.params import PARAM_NAMES
from trailer_gym.trailer._generated import trailer_3dof as _g3
from trailer_gym.trailer._generated import trailer_4dof as _g4
from trailer_gym.trailer.road import BEFORE, BY_POSITION, KINK_TOL, road_height, road_kinks, road_segment

STATE_NAMES = ("psi", "theta", "phi", "u", "psi_d", "theta_d", "phi_d", "u_d", "s", "v")
N_STATE = len(STATE_NAMES)

# Status codes per batch member (see ``STATUS_NAMES``); the first failure is latched. STOPPED: the
# towing speed reached zero (or the lowest speed the step can resolve, see ``_substeps``).
# HITCH_OVERTRAVEL: the lateral hitch travel u left the range in which its spring-damper stands in for
# the towing car (the model has lost its meaning there, though it stays finite).
STATUS_NAMES = ("ok", "rolled_over", "pitched_over", "jackknifed", "diverged", "stopped", "hitch_overtravel")
OK, ROLLED_OVER, PITCHED_OVER, JACKKNIFED, DIVERGED, STOPPED, HITCH_OVERTRAVEL = range(len(STATUS_NAMES))

_KERNEL_PARAMS = ("l", "b", "e", "f", "h", "m", "k", "c", "k1", "c1", "B", "C", "D", "E",
                  "theta_x", "theta_y", "theta_z", "g", "eps", "eps_force")  # unpacked by position in the kernel
if PARAM_NAMES != _KERNEL_PARAMS or any(g.EOM_TERMS_ARGS[-10:] != _KERNEL_PARAMS[:6] + _KERNEL_PARAMS[14:18] for g in (_g3, _g4)):
    raise ImportError("generated trailer modules do not match the parameter order; regenerate them")

_jit = numba.njit(cache=True, error_model="numpy")
# The right-hand side is inlined into the RK4 stage loop at numba-IR level: no calls that pass ~50
# values through memory, and LLVM hoists what depends on the parameters alone out of the step loop.
# Inlining changes no floating-point operation: results are bit-identical.
_inline = numba.njit(cache=True, error_model="numpy", inline="always")
# the generated terms stay out-of-line: inlining them too gains ~6 % but triples the cold compile (~43 s)
_eom4, _eom3 = _jit(_g4.eom_terms), _jit(_g3.eom_terms)
_tops4 = _inline(_g4.strut_tops)


@_inline
def _smooth_step(x, width):
    """H(x) = (1 + tanh(x / width)) / 2 of eq. (9); beyond |x| = 20 width tanh is +-1 in double."""
    r = x / width
    if r > 20.0:
        return 1.0
    if r < -20.0:
        return 0.0
    return 0.5 * (1.0 + math.tanh(r))


SMOOTHING_BAND = 4.0  # |x| / width below which H of eq. (9) is in transition (beyond it within 3.4e-4 of 0 or 1)
_H_BAND = 0.5 * (1.0 - math.tanh(SMOOTHING_BAND))  # H at -SMOOTHING_BAND widths: 3.35e-4


@_inline
def _suspension_force(compression, d_rate, k, c, eps, eps_force):
    """Eq. (9): F = (k (L0 - d) - c d_rate) H(L0 - d) H(k (L0 - d) - c d_rate), with
    (v_T - v_R) . e_z = -d_rate. It is also the vertical tyre load F_z of eq. (7).

    Also returns the wheel's contact regime: 1 loaded (both steps 1), 0 off (a step 0, F = 0), -1 in
    transition (lift-off or landing under way). Where it is in transition, or changes within a step,
    the force changes within about a millisecond and the step is refined (``_resolved_step``).
    """
    spring = k * compression - c * d_rate
    h_length, h_force = _smooth_step(compression, eps), _smooth_step(spring, eps_force)
    h = h_length * h_force  # 1 loaded, 0 off; in between a step is within SMOOTHING_BAND widths of its switch
    regime = 1 if h >= 1.0 - _H_BAND else (0 if h <= _H_BAND else -1)
    return spring * h_length * h_force, regime


@_inline
def _tyre_forces(v_lat_R, v_long_R, load_R, v_lat_L, v_long_L, load_L, B, C, D, E):
    """Eqs. (7)-(8): Magic Formula lateral forces at slips alpha = -atan(v_lat / v_long), both wheels.

    atan2 equals the paper's atan for v_long > 0 and stays bounded when a wheel rolls backwards.
    The two wheels are interleaved step by step so that their chains of library calls overlap.
    """
    BaR = -B * math.atan2(v_lat_R, v_long_R)
    BaL = -B * math.atan2(v_lat_L, v_long_L)
    aR = math.atan(BaR)
    aL = math.atan(BaL)
    aR = math.atan(BaR - E * (BaR - aR))
    aL = math.atan(BaL - E * (BaL - aL))
    return load_R * D * math.sin(C * aR), load_L * D * math.sin(C * aL)


@_inline
def _solve_ldlt(M00, M01, M02, M03, M11, M12, M13, M22, M23, M33, r0, r1, r2, r3):
    """Solve M x = r for symmetric positive definite 4x4 M by LDL^T, unrolled (no arrays).

    A 3x3 system is solved exactly by passing M03 = M13 = M23 = 0, M33 = 1, r3 = 0. A matrix that
    is not positive definite (a diverged state) gives NaN.
    """
    d0 = M00
    l10, l20, l30 = M01 / d0, M02 / d0, M03 / d0
    d1 = M11 - l10 * l10 * d0
    l21 = (M12 - l20 * l10 * d0) / d1
    l31 = (M13 - l30 * l10 * d0) / d1
    d2 = M22 - l20 * l20 * d0 - l21 * l21 * d1
    l32 = (M23 - l30 * l20 * d0 - l31 * l21 * d1) / d2
    d3 = M33 - l30 * l30 * d0 - l31 * l31 * d1 - l32 * l32 * d2
    if not (d0 > 0.0 and d1 > 0.0 and d2 > 0.0 and d3 > 0.0):
        return math.nan, math.nan, math.nan, math.nan
    y1 = r1 - l10 * r0
    y2 = r2 - l20 * r0 - l21 * y1
    y3 = r3 - l30 * r0 - l31 * y1 - l32 * y2
    x3 = y3 / d3
    x2 = y2 / d2 - l32 * x3
    x1 = y1 / d1 - l21 * x2 - l31 * x3
    x0 = r0 / d0 - l10 * x1 - l20 * x2 - l30 * x3
    return x0, x1, x2, x3


@_inline
def _contact_code(regime_R, regime_L):
    """Both wheels' regimes as one code: -1 if either is in transition, else 0..3."""
    return -1 if regime_R < 0 or regime_L < 0 else regime_R + 2 * regime_L


@_inline
def _kinematics(psi, theta, phi, u, psid, thetad, phid, ud, s, v, a, p, obstacle, segment):
    """``accelerations`` up to the tyre forces: (M upper triangle, generalized-force terms, tyre
    inputs (v_lat_R, v_long_R, F_R, v_lat_L, v_long_L, F_L), contact code (``_contact_code``)).
    ``segment``: see ``road_height``."""
    l, b, e, f, h, m, k, c, k1, c1, B, C, D, E, tx, ty, tz, g, eps, eps_force = p
    rigid = math.isinf(k1)
    if rigid:
        u = ud = 0.0
    sps, cps, sth, cth = math.sin(psi), math.cos(psi), math.sin(theta), math.cos(theta)
    sph, cph = math.sin(phi), math.cos(phi)

    # road under each tyre, read below the strut tops (x_top: ground-X offset from A)
    xR, xdR, xL, xdL = _tops4(sps, cps, sth, cth, sph, cph, psid, thetad, phid, v, l, b)
    zR, slopeR = road_height(s + xR, obstacle, 0, segment)
    zL, slopeL = road_height(s + xL, obstacle, 1, segment)
    zdR, zdL = slopeR * xdR, slopeL * xdL  # the road rate under a moving read-out point

    if rigid:
        (M00, M01, M02, M11, M12, M22, in0, in1, in2, gr0, gr1, gr2,
         dR, ddR, vlatR, vlongR, JtR0, JtR1, JtR2, JsR0, JsR1, JsR2,
         dL, ddL, vlatL, vlongL, JtL0, JtL1, JtL2, JsL0, JsL1, JsL2) = _eom3(
            sps, cps, sth, cth, sph, cph, psid, thetad, phid, v, a, zR, zdR, slopeR, zL, zdL, slopeL, l, b, e, f, h, m, tx,
            ty, tz, g)
        M03 = M13 = M23 = in3 = gr3 = JtR3 = JsR3 = JtL3 = JsL3 = 0.0
        M33 = 1.0  # the u row is removed: u_dd = 0 exactly
    else:
        (M00, M01, M02, M03, M11, M12, M13, M22, M23, M33, in0, in1, in2, in3, gr0, gr1, gr2, gr3,
         dR, ddR, vlatR, vlongR, JtR0, JtR1, JtR2, JtR3, JsR0, JsR1, JsR2, JsR3,
         dL, ddL, vlatL, vlongL, JtL0, JtL1, JtL2, JtL3, JsL0, JsL1, JsL2, JsL3) = _eom4(
            sps, cps, sth, cth, sph, cph, psid, thetad, phid, ud, v, a, zR, zdR, slopeR, zL, zdL, slopeL, l, b, e, f, h, m,
            tx, ty, tz, g)

    L0 = h + m * g * (l - e) / (2.0 * k * l)  # static free length (paper §3)
    FsR, regime_R = _suspension_force(L0 - dR, ddR, k, c, eps, eps_force)
    FsL, regime_L = _suspension_force(L0 - dL, ddL, k, c, eps, eps_force)
    hitch = 0.0 if rigid else -k1 * u - c1 * ud
    return ((M00, M01, M02, M03, M11, M12, M13, M22, M23, M33),
            (gr0, gr1, gr2, gr3, JsR0, JsR1, JsR2, JsR3, JtR0, JtR1, JtR2, JtR3,
             JsL0, JsL1, JsL2, JsL3, JtL0, JtL1, JtL2, JtL3, in0, in1, in2, in3, hitch),
            (vlatR, vlongR, FsR, vlatL, vlongL, FsL), _contact_code(regime_R, regime_L))


@_inline
def _generalized_accelerations(M, G, FsR, FtR, FsL, FtL):
    """``accelerations`` after the tyre forces: q_dd from M q_dd = Q - inertial."""
    (gr0, gr1, gr2, gr3, JsR0, JsR1, JsR2, JsR3, JtR0, JtR1, JtR2, JtR3,
     JsL0, JsL1, JsL2, JsL3, JtL0, JtL1, JtL2, JtL3, in0, in1, in2, in3, hitch) = G
    # eq. (6): Q = sum_P (d v_P / d q_dot)^T F_P; then M q_dd = Q - inertial (eq. 2)
    r0 = gr0 + JsR0 * FsR + JtR0 * FtR + JsL0 * FsL + JtL0 * FtL - in0
    r1 = gr1 + JsR1 * FsR + JtR1 * FtR + JsL1 * FsL + JtL1 * FtL - in1
    r2 = gr2 + JsR2 * FsR + JtR2 * FtR + JsL2 * FsL + JtL2 * FtL - in2
    r3 = gr3 + JsR3 * FsR + JtR3 * FtR + JsL3 * FsL + JtL3 * FtL + hitch - in3
    return _solve_ldlt(M[0], M[1], M[2], M[3], M[4], M[5], M[6], M[7], M[8], M[9], r0, r1, r2, r3)


@_inline
def accelerations(psi, theta, phi, u, psid, thetad, phid, ud, s, v, a, p, obstacle, segment=BY_POSITION):
    """Generalized accelerations, wheel loads and the contact code (``_contact_code``)
    (psi_dd, theta_dd, phi_dd, u_dd, F_R, F_L, contact).

    Scalars in, tuple out (p: the 20 parameters, obstacle: its 4 numbers, both tuples), so the hot
    loop allocates and reference-counts nothing. ``segment``: the road segment (``road_height``).
    """
    M, G, T, contact = _kinematics(psi, theta, phi, u, psid, thetad, phid, ud, s, v, a, p, obstacle, segment)
    FtR, FtL = _tyre_forces(T[0], T[1], T[2], T[3], T[4], T[5], p[10], p[11], p[12], p[13])
    q0, q1, q2, q3 = _generalized_accelerations(M, G, T[2], FtR, T[5], FtL)
    return q0, q1, q2, q3, T[2], T[5], contact


@_inline
def _tyre_forces_pair(T, p, U, q):
    """``_tyre_forces`` of two trailers (tyre inputs T, U as from ``_kinematics``; parameters p, q),
    the four wheels interleaved step by step: four independent chains of library calls overlap."""
    BaR = -p[10] * math.atan2(T[0], T[1])
    BaL = -p[10] * math.atan2(T[3], T[4])
    BbR = -q[10] * math.atan2(U[0], U[1])
    BbL = -q[10] * math.atan2(U[3], U[4])
    aR = math.atan(BaR)
    aL = math.atan(BaL)
    bR = math.atan(BbR)
    bL = math.atan(BbL)
    aR = math.atan(BaR - p[13] * (BaR - aR))
    aL = math.atan(BaL - p[13] * (BaL - aL))
    bR = math.atan(BbR - q[13] * (BbR - bR))
    bL = math.atan(BbL - q[13] * (BbL - bL))
    return (T[2] * p[12] * math.sin(p[11] * aR), T[5] * p[12] * math.sin(p[11] * aL),
            U[2] * q[12] * math.sin(q[11] * bR), U[5] * q[12] * math.sin(q[11] * bL))


@_jit
def _derivative(x, a, p, obstacle, out):
    """out = x_dot; returns the wheel loads (F_R, F_L)."""
    q0, q1, q2, q3, FR, FL, _ = accelerations(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9],
                                              a, p, obstacle)
    out[0], out[1], out[2], out[3] = x[4], x[5], x[6], x[7]
    out[4], out[5], out[6], out[7] = q0, q1, q2, q3
    out[8], out[9] = x[9], a
    return FR, FL


@_jit
def _status(x, limits, v_stop):
    roll_limit, pitch_limit, yaw_limit, hitch_limit = limits
    if x[9] <= v_stop:  # v is integrated exactly (dv/dt = a held per step): it stays finite
        return STOPPED
    total = 0.0
    for i in range(N_STATE):
        total += x[i]
    if not math.isfinite(total):  # a NaN or inf anywhere makes the sum non-finite
        return DIVERGED
    if abs(x[2]) > roll_limit:
        return ROLLED_OVER
    if abs(x[1]) > pitch_limit:
        return PITCHED_OVER
    if abs(x[0]) > yaw_limit:
        return JACKKNIFED
    if abs(x[3]) > hitch_limit:
        return HITCH_OVERTRAVEL
    return OK


@_inline
def _deriv(x, a, p, obstacle, segment):
    """x_dot of the state tuple x (a tuple), the wheel loads (F_R, F_L) and the contact code."""
    q0, q1, q2, q3, FR, FL, contact = accelerations(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9],
                                                    a, p, obstacle, segment)
    return (x[4], x[5], x[6], x[7], q0, q1, q2, q3, x[9], a), FR, FL, contact


@_inline
def _deriv_pair(x, a, p, obstacle, y, b, q, obstacle_b):
    """``_deriv`` of two trailers (x, a, p, obstacle and y, b, q, obstacle_b), their library calls
    interleaved stage by stage so that the two independent dependency chains overlap."""
    Mx, Gx, Tx, code_x = _kinematics(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], a, p, obstacle,
                                     BY_POSITION)
    My, Gy, Ty, code_y = _kinematics(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], b, q, obstacle_b,
                                     BY_POSITION)
    FtRx, FtLx, FtRy, FtLy = _tyre_forces_pair(Tx, p, Ty, q)
    x0, x1, x2, x3 = _generalized_accelerations(Mx, Gx, Tx[2], FtRx, Tx[5], FtLx)
    y0, y1, y2, y3 = _generalized_accelerations(My, Gy, Ty[2], FtRy, Ty[5], FtLy)
    return ((x[4], x[5], x[6], x[7], x0, x1, x2, x3, x[9], a), (y[4], y[5], y[6], y[7], y0, y1, y2, y3, y[9], b),
            code_x, code_y)


@_inline
def _axpy(x, c, k):
    """x + c * k on 10-tuples."""
    return (x[0] + c * k[0], x[1] + c * k[1], x[2] + c * k[2], x[3] + c * k[3], x[4] + c * k[4],
            x[5] + c * k[5], x[6] + c * k[6], x[7] + c * k[7], x[8] + c * k[8], x[9] + c * k[9])


def _rk4_step_body(x, a, p, obstacle, segment, dt):
    """One classical RK4 step of the state tuple x: x + dt/6 (k1 + 2 k2 + 2 k3 + k4), summed in that
    order, with the road held on ``segment``; returns (new x, whether a wheel's contact was in
    transition or changed regime at the stages: ``_suspension_force``). The four stages are a loop so
    that the machine code holds one copy of the right-hand side."""
    h = 0.5 * dt
    xs = ks = x
    code0, touched = 0, False
    for stage in range(4):
        k, _, _, code = _deriv(xs, a, p, obstacle, segment)
        if stage == 0:
            code0 = code
        touched = touched or code < 0 or code != code0
        if stage == 0:
            ks, xs = k, _axpy(x, h, k)
        elif stage == 1:
            ks, xs = _axpy(ks, 2.0, k), _axpy(x, h, k)
        elif stage == 2:
            ks, xs = _axpy(ks, 2.0, k), _axpy(x, dt, k)
        else:
            ks = _axpy(ks, 1.0, k)
    return _axpy(x, dt / 6.0, ks), touched


_rk4_step = _inline(_rk4_step_body)  # the hot loop's copy
# one out-of-line copy serves the rare controlled steps: every inlined copy of the right-hand side
# costs compile time (several inlined copies took the cold compile from ~20 s to minutes)
_rk4_step_called = _jit(_rk4_step_body)


@_jit
def _loads_at(x, p, obstacle):
    """Wheel loads (F_R, F_L) at the state tuple x."""
    _, FR, FL, _ = _deriv(x, 0.0, p, obstacle, BY_POSITION)
    return FR, FL


@_inline
def _rk4_step_pair(x, a, p, obstacle, y, b, q, obstacle_b, dt):
    """``_rk4_step`` of two trailers at once (``_deriv_pair``), both read by position."""
    h = 0.5 * dt
    xs = ks = x
    ys = ls = y
    touched_x = touched_y = False
    code0_x = code0_y = 0
    for stage in range(4):
        k, l, code_x, code_y = _deriv_pair(xs, a, p, obstacle, ys, b, q, obstacle_b)
        if stage == 0:
            code0_x, code0_y = code_x, code_y
        touched_x = touched_x or code_x < 0 or code_x != code0_x
        touched_y = touched_y or code_y < 0 or code_y != code0_y
        if stage == 0:
            ks, xs, ls, ys = k, _axpy(x, h, k), l, _axpy(y, h, l)
        elif stage == 1:
            ks, xs, ls, ys = _axpy(ks, 2.0, k), _axpy(x, h, k), _axpy(ls, 2.0, l), _axpy(y, h, l)
        elif stage == 2:
            ks, xs, ls, ys = _axpy(ks, 2.0, k), _axpy(x, dt, k), _axpy(ls, 2.0, l), _axpy(y, dt, l)
        else:
            ks, ls = _axpy(ks, 1.0, k), _axpy(ls, 1.0, l)
    return _axpy(x, dt / 6.0, ks), _axpy(y, dt / 6.0, ls), touched_x, touched_y


# ---------------------------------------------------------------------------------------- step control
# Three things make a plain fixed RK4 step wrong, and each is handled inside the step:
# - the obstacle contour's kinks (entry and exit slope jumps; through the damper of eq. 9 a load
#   jump): a step across one is first order, its error set by where the kink falls in the step.
#   The step is split at the time the wheel's read-out point crosses the kink, located on the
#   step fraction by the Illinois variant of regula falsi (the crossing is nearly linear in time),
#   and each piece sees one side of the profile only (``road_height``'s segment);
# - lift-off and landing: the smoothed steps H of eq. (9) switch a wheel's load within about a
#   millisecond (eps = 1 mm, eps_force = k eps). A step during which any RK4 stage finds one of them
#   in transition (``SMOOTHING_BAND``) is redone in BAND_SUBSTEPS equal pieces;
# - low speed: the tyre terms of eq. (8) grow as 1/v, and with them the RK4 stability limit shrinks
#   in proportion to v (analysis.rk4_stable_dt). Below ``v_resolved`` (the speed at which dt sits a
#   safety factor below that limit, computed by the caller) the step is cut into ceil(v_resolved / v)
#   equal substeps, capped at MAX_SUBSTEPS; below v_resolved / MAX_SUBSTEPS the run ends as STOPPED.
# Steps far from the obstacle, above v_resolved and with no transition are plain RK4 steps.
MAX_SUBSTEPS = 1000
BAND_SUBSTEPS = 8
MAX_KINKS_PER_STEP = 4  # entry and exit, in either direction
_LOCATE_ITERATIONS = 50


@_inline
def _readout(x, p, wheel):
    """Ground-X of the strut top of ``wheel`` (where its road is read) and its ground-X speed."""
    xR, xdR, xL, xdL = _tops4(math.sin(x[0]), math.cos(x[0]), math.sin(x[1]), math.cos(x[1]), math.sin(x[2]),
                              math.cos(x[2]), x[4], x[5], x[6], x[9], p[0], p[1])
    return (x[8] + xR, xdR) if wheel == 0 else (x[8] + xL, xdL)


@_inline
def _near_obstacle(x, p, obstacle, dt):
    """Whether a kink of the obstacle can be crossed in a step of dt from x (conservative).

    Over a step the read-out point moves by at most about dt (|v| + (l + b) |omega|), taken here
    with a factor of two. The strut tops lie within sqrt(l^2 + b^2) < l + b of the hitch in ground
    X: only inside that reach is the read-out point itself computed."""
    if obstacle[0] < 0.0:
        return False
    arm = p[0] + p[1]
    travel = 2.0 * dt * (abs(x[9]) + arm * (abs(x[4]) + abs(x[5]) + abs(x[6])) + 1.0)
    # the contour's half-width 2 sqrt(r_w r0) is below r_w + r0: a window without the square root
    if abs(x[8] - obstacle[1]) >= arm + obstacle[2] + obstacle[3] + travel:
        return False
    entry, exit_ = road_kinks(obstacle)
    X, _ = _readout(x, p, int(obstacle[0]))
    return abs(X - entry) < travel or abs(X - exit_) < travel


@_jit
def _kink_located_step(x, a, p, obstacle, dt):
    """One RK4 step of dt split at every kink that the obstacle wheel's read-out point crosses;
    returns (new x, whether a piece saw a smoothed step in transition)."""
    wheel = int(obstacle[0])
    X0, rate0 = _readout(x, p, wheel)
    segment = road_segment(X0, rate0, obstacle)
    remaining, touched = dt, False
    for _ in range(MAX_KINKS_PER_STEP):
        x1, t1 = _rk4_step_called(x, a, p, obstacle, segment, remaining)
        X1, rate1 = _readout(x1, p, wheel)
        direction = road_segment(X1, rate1, obstacle) - segment
        if direction == 0:
            return x1, touched or t1
        direction = 1 if direction > 0 else -1
        entry, exit_ = road_kinks(obstacle)
        kink = entry if (segment if direction > 0 else segment - 1) == BEFORE else exit_
        g0, g1 = (X0 - kink) * direction, (X1 - kink) * direction  # < 0 before the kink, > 0 past it
        if g1 <= 0.0:  # the step ends on the kink (within KINK_TOL): the next one starts past it
            return x1, touched or t1
        lo, hi, theta, xk, tk = 0.0, 1.0, 0.0, x, False
        if g0 < 0.0:
            side = 0
            for _ in range(_LOCATE_ITERATIONS):
                theta = hi - g1 * (hi - lo) / (g1 - g0)
                xk, tk = _rk4_step_called(x, a, p, obstacle, segment, theta * remaining)
                g = (_readout(xk, p, wheel)[0] - kink) * direction
                if abs(g) <= 0.25 * KINK_TOL or (hi - lo) * remaining < 1e-15:
                    break
                if g > 0.0:  # Illinois: halve the weight of an end point kept twice
                    hi, g1 = theta, g
                    if side == 1:
                        g0 *= 0.5
                    side = 1
                else:
                    lo, g0 = theta, g
                    if side == -1:
                        g1 *= 0.5
                    side = -1
        x, remaining, segment, touched = xk, remaining * (1.0 - theta), segment + direction, touched or tk
        if remaining <= 1e-15 * dt:
            return x, touched
        X0, rate0 = _readout(x, p, wheel)
    x, t1 = _rk4_step_called(x, a, p, obstacle, segment, remaining)
    return x, touched or t1


@_inline
def _piece(x, a, p, obstacle, h):
    """One RK4 step of h, split at kinks near the obstacle: (new x, transition seen)."""
    if _near_obstacle(x, p, obstacle, h):
        return _kink_located_step(x, a, p, obstacle, h)
    return _rk4_step_called(x, a, p, obstacle, BY_POSITION, h)


@_inline
def _resolved_step(x, a, p, obstacle, h):
    """``_piece``, redone in BAND_SUBSTEPS pieces when a smoothed step was in transition."""
    x1, touched = _piece(x, a, p, obstacle, h)
    if not touched:
        return x1
    hs = h / BAND_SUBSTEPS
    for _ in range(BAND_SUBSTEPS):
        x, _ = _piece(x, a, p, obstacle, hs)
    return x


@_inline
def _substeps(v, v_resolved):
    """RK4 substeps that keep a step resolved at speed v (see the step-control note above)."""
    if v >= v_resolved:
        return 1
    return MAX_SUBSTEPS if v * MAX_SUBSTEPS <= v_resolved else int(math.ceil(v_resolved / v))


@_jit
def _controlled_step(x, a, p, obstacle, dt, v_resolved):
    """One step of dt: subdivided at low speed, split at the obstacle's kinks, refined through
    lift-off and landing."""
    n = _substeps(x[9], v_resolved)
    h = dt / n
    for _ in range(n):
        x = _resolved_step(x, a, p, obstacle, h)
    return x


@_inline
def _plain(x, p, obstacle, dt, v_resolved):
    """Whether a plain RK4 step may do here: fast enough and no kink within reach (a transition of
    eq. 9's smoothing is only seen by the step itself)."""
    return x[9] >= v_resolved and not _near_obstacle(x, p, obstacle, dt)


# ---------------------------------------------------------------------------------------- runs
@_inline
def _accel_at(accel, step):
    """The towing acceleration of ``step``: a per-step path, or one value held throughout."""
    return accel[step] if accel.shape[0] > 1 else accel[0]


@_jit
def _record(rec_x, rec_loads, r, xt, p, obstacle):
    """Row r of the records: the state and its wheel loads."""
    for i in range(N_STATE):
        rec_x[r, i] = xt[i]
    rec_loads[r, 0], rec_loads[r, 1] = _loads_at(xt, p, obstacle)


@_jit
def _run(x, accel, p, obstacle, dt, step0, n_steps, limits, v_resolved, record_every, rec_x, rec_loads):
    """Steps step0 .. n_steps - 1 of the state tuple x; returns (x, status, steps taken in all),
    stopping at the first step whose end state fails (``_status``). With record_every > 0, row
    ceil(k / record_every) of rec_x / rec_loads receives the state after step k whenever k is a
    multiple of record_every or the last step."""
    v_stop = v_resolved / MAX_SUBSTEPS
    for step in range(step0, n_steps):
        a = _accel_at(accel, step)
        touched = True
        if _plain(x, p, obstacle, dt, v_resolved):
            xn, touched = _rk4_step(x, a, p, obstacle, BY_POSITION, dt)
        x = _controlled_step(x, a, p, obstacle, dt, v_resolved) if touched else xn
        status = _status(x, limits, v_stop)
        if status != OK:
            return x, status, step + 1
        if record_every > 0 and ((step + 1) % record_every == 0 or step + 1 == n_steps):
            _record(rec_x, rec_loads, (step + record_every) // record_every, x, p, obstacle)
    return x, OK, n_steps


@_jit
def _load_state(x, p):
    """The state row x as a tuple (rigid hitch: u = u_d = 0, also in x)."""
    if math.isinf(p[8]):  # rigid hitch: u stays exactly 0
        x[3] = x[7] = 0.0
    return (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9])


@_jit
def _store_state(x, xt, status, p, obstacle, loads):
    """x = xt; where status is OK, ``loads`` receives the wheel loads at that state."""
    for i in range(N_STATE):
        x[i] = xt[i]
    if status == OK:
        loads[0], loads[1] = _loads_at(xt, p, obstacle)


@_jit
def advance_member(x, accel, p, obstacle, dt, n_steps, limits, v_resolved, loads, record_every, rec_x, rec_loads):
    """Advance one trailer n_steps controlled RK4 steps in place; returns (status code, steps taken).

    x: its state row; accel: a per-step path (n_steps,) or one value (1,); p, obstacle: tuples
    (``params_tuple``, ``obstacle_tuple``); limits: (roll, pitch, yaw [rad], hitch travel [m]); v_resolved [m/s]: see
    the step-control note. Stops at the first step whose end state fails and leaves x there;
    ``loads`` receives the wheel loads at the final state. With record_every > 0, rec_x (rows >=
    1 + ceil(n_steps / record_every), 10) and rec_loads receive row 0 = the start and then every
    record_every-th step (``_run``); rows after a failure are left unwritten.
    """
    xt = _load_state(x, p)
    if record_every > 0:
        _record(rec_x, rec_loads, 0, xt, p, obstacle)
    xt, status, taken = _run(xt, accel, p, obstacle, dt, 0, n_steps, limits, v_resolved, record_every, rec_x,
                             rec_loads)
    _store_state(x, xt, status, p, obstacle, loads)
    return status, taken


@_jit
def _advance_pair(x, y, accel_x, accel_y, p, q, obstacle_x, obstacle_y, dt, n_steps, limits, v_res_x, v_res_y,
                  loads_x, loads_y, record_every, rec_x, rec_y, rec_loads_x, rec_loads_y):
    """``advance_member`` of two trailers, their plain steps taken together (``_rk4_step_pair``)
    while both are OK; a controlled step is taken alone; the survivor of a failure continues alone.
    Same operations per trailer as ``advance_member``: results are bit-identical."""
    stop_x, stop_y = v_res_x / MAX_SUBSTEPS, v_res_y / MAX_SUBSTEPS
    xt, yt = _load_state(x, p), _load_state(y, q)
    if record_every > 0:
        _record(rec_x, rec_loads_x, 0, xt, p, obstacle_x)
        _record(rec_y, rec_loads_y, 0, yt, q, obstacle_y)
    sx = sy = OK
    step = 0
    while step < n_steps and sx == OK and sy == OK:
        a, b = _accel_at(accel_x, step), _accel_at(accel_y, step)
        touched_x = touched_y = True
        if _plain(xt, p, obstacle_x, dt, v_res_x) and _plain(yt, q, obstacle_y, dt, v_res_y):
            xn, yn, touched_x, touched_y = _rk4_step_pair(xt, a, p, obstacle_x, yt, b, q, obstacle_y, dt)
        xt = _controlled_step(xt, a, p, obstacle_x, dt, v_res_x) if touched_x else xn
        yt = _controlled_step(yt, b, q, obstacle_y, dt, v_res_y) if touched_y else yn
        step += 1
        sx, sy = _status(xt, limits, stop_x), _status(yt, limits, stop_y)
        if record_every > 0 and (step % record_every == 0 or step == n_steps):
            r = (step + record_every - 1) // record_every
            if sx == OK:
                _record(rec_x, rec_loads_x, r, xt, p, obstacle_x)
            if sy == OK:
                _record(rec_y, rec_loads_y, r, yt, q, obstacle_y)
    nx = ny = step
    if sx == OK:
        xt, sx, nx = _run(xt, accel_x, p, obstacle_x, dt, step, n_steps, limits, v_res_x, record_every, rec_x,
                          rec_loads_x)
    if sy == OK:
        yt, sy, ny = _run(yt, accel_y, q, obstacle_y, dt, step, n_steps, limits, v_res_y, record_every, rec_y,
                          rec_loads_y)
    _store_state(x, xt, sx, p, obstacle_x, loads_x)
    _store_state(y, yt, sy, q, obstacle_y, loads_y)
    return sx, nx, sy, ny


@_jit
def params_tuple(pj):
    """A parameter row (``PARAM_NAMES`` order) as the tuple the kernel takes."""
    return (pj[0], pj[1], pj[2], pj[3], pj[4], pj[5], pj[6], pj[7], pj[8], pj[9],
            pj[10], pj[11], pj[12], pj[13], pj[14], pj[15], pj[16], pj[17], pj[18], pj[19])


@_jit
def obstacle_tuple(oj):
    """An obstacle row (``Obstacle.to_array``) as the tuple the kernel takes."""
    return (oj[0], oj[1], oj[2], oj[3])


def _make_advance(parallel: bool):
    @numba.njit(cache=True, parallel=parallel, error_model="numpy")
    def advance(x, accel, p, obstacle, dt, n_steps, limits, v_resolved, loads, status, steps, record_every, rec_x,
                rec_loads):
        # members are stepped in pairs (j, j + 1) whose independent chains of library calls overlap
        n = x.shape[0]
        for i in numba.prange((n + 1) // 2):
            j = 2 * i
            if j + 1 < n and status[j] == OK and status[j + 1] == OK:
                status[j], steps[j], status[j + 1], steps[j + 1] = _advance_pair(
                    x[j], x[j + 1], accel[j], accel[j + 1], params_tuple(p[j]), params_tuple(p[j + 1]),
                    obstacle_tuple(obstacle[j]), obstacle_tuple(obstacle[j + 1]), dt, n_steps, limits,
                    v_resolved[j], v_resolved[j + 1], loads[j], loads[j + 1], record_every, rec_x[j], rec_x[j + 1],
                    rec_loads[j], rec_loads[j + 1])
                continue
            for jj in range(j, min(j + 2, n)):
                if status[jj] != OK:
                    steps[jj] = 0
                    continue
                status[jj], steps[jj] = advance_member(
                    x[jj], accel[jj], params_tuple(p[jj]), obstacle_tuple(obstacle[jj]), dt, n_steps, limits,
                    v_resolved[jj], loads[jj], record_every, rec_x[jj], rec_loads[jj])

    return advance


_advance_serial = _make_advance(False)
_advance_parallel = _make_advance(True)
PARALLEL_THRESHOLD = 32  # below this batch size the threads cost more than they save (and suffer most on a busy machine)


def advance(x, accel, params, obstacles, dt, n_steps, roll_limit, pitch_limit, yaw_limit, loads, status, steps,
            v_resolved=None, record_every=0, records=None, hitch_limit=math.inf):
    """Advance every live member of the batch by ``n_steps`` controlled RK4 steps, in place (the kernel).

    x (n, 10), accel (n,) held over the call or (n, n_steps) per step, params (n, 20), obstacles
    (n, 4), loads (n, 2), status (n,) int8, steps (n,) int64 receives the steps each member took
    (fewer where it failed on the way), v_resolved (n,) [m/s] (None: no low-speed subdivision; only
    v <= 0 stops a member). With record_every > 0, ``records`` = (rec_x (n, R, 10), rec_loads (n, R, 2)),
    R >= 1 + ceil(n_steps / record_every), receives the start and every record_every-th state
    (``advance_member``). Members whose status is not OK are left untouched. This is the one hot
    loop: the envs, ``simulate`` and ``step`` call it.
    """
    n = x.shape[0]
    accel = np.asarray(accel, dtype=np.float64)
    accel = accel[:, None] if accel.ndim == 1 else accel
    v_resolved = np.zeros(n) if v_resolved is None else v_resolved
    rec_x, rec_loads = records if record_every > 0 else (np.empty((n, 0, N_STATE)), np.empty((n, 0, 2)))
    kernel = _advance_parallel if n >= PARALLEL_THRESHOLD else _advance_serial
    kernel(x, readonly(accel), readonly(params), readonly(obstacles), float(dt), int(n_steps),
           (float(roll_limit), float(pitch_limit), float(yaw_limit), float(hitch_limit)), readonly(np.asarray(v_resolved, dtype=np.float64)),
           loads, status, steps, int(record_every), rec_x, rec_loads)


def readonly(a: np.ndarray) -> np.ndarray:
    """A read-only view (no copy). The parallel kernels are passed their inputs this way: with
    writable inputs numba's prange loops here ran no faster on 2 threads than on one (measured
    1700x vs 3300x real time aggregate), presumably for possible aliasing with the outputs."""
    return np.broadcast_to(a, a.shape)


def step(x, accel, params, obstacles, dt, n_steps=1, roll_limit=math.pi / 3, pitch_limit=math.pi / 3,
         yaw_limit=math.pi / 2, v_resolved=None, hitch_limit=math.inf):
    """Pure batched step: returns (new x, wheel loads, status, steps taken); inputs are not modified.

    ``v_resolved`` (scalar or (n,)) [m/s]: below it steps are subdivided (see ``advance``); None: never.
    """
    x = np.array(x, dtype=np.float64, ndmin=2)
    n = x.shape[0]
    accel = np.ascontiguousarray(np.broadcast_to(np.asarray(accel, dtype=np.float64), (n,)))
    params = np.ascontiguousarray(np.broadcast_to(params, (n, len(PARAM_NAMES))), dtype=np.float64)
    obstacles = np.ascontiguousarray(np.broadcast_to(obstacles, (n, 4)), dtype=np.float64)
    v_res = None if v_resolved is None else np.ascontiguousarray(np.broadcast_to(np.asarray(v_resolved, float), (n,)))
    loads, status, steps = np.empty((n, 2)), np.zeros(n, dtype=np.int8), np.zeros(n, dtype=np.int64)
    advance(x, accel, params, obstacles, dt, n_steps, roll_limit, pitch_limit, yaw_limit, loads, status, steps,
            v_resolved=v_res, hitch_limit=hitch_limit)
    return x, loads, status, steps


def rhs(x, a, params, obstacles) -> tuple[np.ndarray, np.ndarray]:
    """Batched right-hand side: (x_dot (n, 10), wheel loads (n, 2)) for states x (n, 10)."""
    x, params, obstacles = np.atleast_2d(x), np.atleast_2d(params), np.atleast_2d(obstacles)
    n = x.shape[0]
    a = np.broadcast_to(np.asarray(a, dtype=np.float64), (n,))
    params = np.broadcast_to(params, (n, len(PARAM_NAMES)))
    obstacles = np.broadcast_to(obstacles, (n, 4))
    xdot, loads = np.empty((n, N_STATE)), np.empty((n, 2))
    for j in range(n):
        xj = np.array(x[j], dtype=np.float64)
        if math.isinf(params[j][8]):
            xj[3] = xj[7] = 0.0
        loads[j] = _derivative(xj, float(a[j]), tuple(map(float, params[j])), tuple(map(float, obstacles[j])), xdot[j])
    return xdot, loads
