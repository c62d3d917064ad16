"""Spatial towed suitcase: non-smooth, non-holonomic rigid body on two wheels (docs/suitcase.md).

A rigid body is pulled at its handle point A (a spherical joint moving at v_A = [v, u_d, 0], height
H) and rolls on two point-like wheel contacts without lateral slip. Four motion states: both wheels
down, right only, left only, airborne; the state changes at wheel impacts and lift-offs.

Equations (all vectors in ground components; docs/suitcase.md#equations-of-motion): Euler's equation about A,

    Theta_A^w omega_dot + omega x Theta_A^w omega = rho_C x (-m g Z - m a_A) + sum_k rho_k x F_k,

with the contact forces F_k = lambda_N d_k (normal, d_k the road normal) and lambda_S n (lateral, n
the axle direction projected on the ground, eq. 8 of the seed paper) of the active rows. Each
active row is an acceleration-level constraint with Baumgarte stabilisation (gains of
SuitcaseParams); with G the rows (rho_P x d)^T, the multipliers follow from the Schur complement
G W G^T lambda = beta - G W tau, W = (Theta_A^w)^-1. Both wheels down: normals at L and R and one
lateral row at the axle midpoint O (the two laterals coincide, docs/suitcase.md#constraints-and-baumgarte-stabilisation); one wheel: its normal and
lateral rows; airborne: none.

Events are located inside the RK4 step by regula falsi on the step length (not at the next grid
point): a free wheel meeting the road (impact), an active wheel's normal force turning negative
(lift-off), a rolling wheel passing a kink of the obstacle profile, the centre of mass passing the
vertical plane through A and the support wheel (overturn). After every switch the new contact set
is made consistent by enumeration (active normal forces >= 0, touching inactive wheels not
accelerating into the road); where no set is consistent (a Painleve-type case of rigid no-slip
contact) the touching wheels are kept and the case is counted.

Impact of wheel j (docs/suitcase.md#impact-law): impulses at A and j only; normal velocity -e_n times the approach velocity
(0 when that rebound is below ``settle_speed``: no Zeno chatter), lateral sticking at j. It
conserves the angular momentum about the axis A-j. If the other wheel would then still move into
the road or stay on it, the impulse is solved with both wheels (normals at L and R, lateral at O).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from trailer_gym.common.contour import contour, contour_half_width

# parameter indices (SUITCASE_PARAM_NAMES order)
_M, _L, _B, _E, _F, _H, _TX, _TY, _TZ, _RW, _G, _EN, _VS, _KP, _KD = range(15)
N_STATE = 11  # quaternion (4), omega (3, ground frame), X_A, v, u_A, u_A_d
RIGHT, LEFT = 0, 1
# modes: bit 0 right wheel down, bit 1 left wheel down, bit 2 lateral no-slip released (sliding)
AIRBORNE, RIGHT_ONLY, LEFT_ONLY, BOTH, SLIDING = 0, 1, 2, 3, 4
MODE_NAMES = ("airborne", "right", "left", "both", "airborne", "right sliding", "left sliding", "both sliding")
# event kinds
IMPACT, LIFT_OFF, OVERTURN, KINK, STICK = 0, 1, 2, 3, 4
EVENT_NAMES = ("impact", "lift-off", "overturn", "kink", "stick")
# run status
OK, OVERTURNED, DIVERGED, EVENT_OVERFLOW = 0, 1, 2, 3
STATUS_NAMES = ("ok", "rolled_over", "diverged", "event_overflow")  # trailer_gym.common.status: "overturned" before
# A free wheel's impact event fires IMPACT_DEPTH below min(0, the height at which it left the road)
# (``_height_refs``). A wheel leaves the road from within the constraint drift of it (g ~ -1e-9 m
# after a rocking transfer); with the threshold fixed at -1e-9 m its event function could start
# negative, never change sign, and the wheel sank through the road unnoticed: the SuitcaseSpeed
# runaway (normal forces of 30 kN on a 10 kg case, then an axle turned vertical and 1e24 rad/s).
IMPACT_DEPTH = 1e-9  # [m]
# Runaway limits: a state beyond them is reported as DIVERGED (never a silently wrong result).
PENETRATION_LIMIT = 1e-3  # [m] a free wheel this far below the road has passed through it
OMEGA_LIMIT = 100.0  # [rad/s] 16 turns per second: no hand-pulled suitcase spins like that

_jit = numba.njit(cache=True, error_model="numpy")


# ---------------------------------------------------------------- small vector algebra (tuples)
@_jit
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_jit
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_jit
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_jit
def _scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@_jit
def _matvec(R, x):
    return (R[0] * x[0] + R[1] * x[1] + R[2] * x[2],
            R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
            R[6] * x[0] + R[7] * x[1] + R[8] * x[2])


@_jit
def matTvec(R, x):
    """R^T x for a row-major 3x3 rotation R (a 9-tuple) and a 3-vector x: ground -> body components."""
    return (R[0] * x[0] + R[3] * x[1] + R[6] * x[2],
            R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
            R[2] * x[0] + R[5] * x[1] + R[8] * x[2])


@_jit
def rotation(q):
    """Row-major rotation matrix of the unit quaternion (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    return (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))


@_jit
def euler_angles(q):
    """(psi, theta, phi) of R = Rz(psi) Ry(theta) Rx(phi), the seed paper's convention (eq. 4)."""
    R = rotation(q)
    return math.atan2(R[3], R[0]), -math.asin(min(1.0, max(-1.0, R[6]))), math.atan2(R[7], R[8])


@_jit
def quaternion(psi, theta, phi):
    cz, sz = math.cos(psi / 2), math.sin(psi / 2)
    cy, sy = math.cos(theta / 2), math.sin(theta / 2)
    cx, sx = math.cos(phi / 2), math.sin(phi / 2)
    return (cz * cy * cx + sz * sy * sx, cz * cy * sx - sz * sy * cx,
            cz * sy * cx + sz * cy * sx, sz * cy * cx - cz * sy * sx)


# ---------------------------------------------------------------- road profile (docs/suitcase.md#obstacle-profile)
@_jit
def profile(x, wheel, obstacle):
    """(dz, dz/dx, d2z/dx2) of the road under ``wheel`` at ground X = x.

    obstacle = (wheel index or -1, ground X of the cylinder axis, r0, wheel radius r_w): the path
    of the contact point of a wheel of radius r_w rolling over a cylinder of radius r0 (docs/suitcase.md#obstacle-profile).
    """
    if obstacle[0] != wheel:
        return 0.0, 0.0, 0.0
    r0, rw = obstacle[2], obstacle[3]
    s = x - obstacle[1]
    if abs(s) >= contour_half_width(r0, rw):
        return 0.0, 0.0, 0.0
    return contour(s, r0, rw)


# ---------------------------------------------------------------- geometry of a state
@_jit
def body_points(p):
    """Body-frame positions (right contact, left contact, axle midpoint O, centre of mass C) from A,
    for the parameter array p (docs/suitcase.md#frames-and-coordinates)."""
    l, b, e, f = p[_L], p[_B], p[_E], p[_F]
    return (-l, -b, 0.0), (-l, b, 0.0), (-l, 0.0, 0.0), (-(l - e), 0.0, f)


@_jit
def inertia_about_A(p):
    """Theta_A = Theta_C + m (|p_C|^2 I - p_C p_C^T) in body axes, row-major (docs/suitcase.md#frames-and-coordinates)."""
    cx, cy, cz = -(p[_L] - p[_E]), 0.0, p[_F]
    m, r2 = p[_M], cx * cx + cy * cy + cz * cz
    return (p[_TX] + m * (r2 - cx * cx), -m * cx * cy, -m * cx * cz,
            -m * cy * cx, p[_TY] + m * (r2 - cy * cy), -m * cy * cz,
            -m * cz * cx, -m * cz * cy, p[_TZ] + m * (r2 - cz * cz))


@_jit
def _inv3(A):
    a, b, c, d, e, f, g, h, i = A
    co0, co1, co2 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co0 + b * co1 + c * co2
    r = 1.0 / det
    return (co0 * r, (c * h - b * i) * r, (b * f - c * e) * r,
            co1 * r, (a * i - c * g) * r, (c * d - a * f) * r,
            co2 * r, (b * g - a * h) * r, (a * e - b * d) * r)


@_jit
def _tensor_entry(R, T_body, i, j):
    s = 0.0
    for k in range(3):
        for n in range(3):
            s += R[3 * i + k] * T_body[3 * k + n] * R[3 * j + n]
    return s


@_jit
def _world_tensor(R, T_body):
    """R T R^T for a body-axes tensor T (row-major)."""
    return (_tensor_entry(R, T_body, 0, 0), _tensor_entry(R, T_body, 0, 1), _tensor_entry(R, T_body, 0, 2),
            _tensor_entry(R, T_body, 1, 0), _tensor_entry(R, T_body, 1, 1), _tensor_entry(R, T_body, 1, 2),
            _tensor_entry(R, T_body, 2, 0), _tensor_entry(R, T_body, 2, 1), _tensor_entry(R, T_body, 2, 2))


@_jit
def _axle_direction(R, omega):
    """n: the axle projected on the ground, normalized, and its rate n_dot (docs/suitcase.md#constraints-and-baumgarte-stabilisation, #equations-of-motion)."""
    y = (R[1], R[4], R[7])
    yh = (y[0], y[1], 0.0)
    norm = math.sqrt(yh[0] * yh[0] + yh[1] * yh[1])
    n = (yh[0] / norm, yh[1] / norm, 0.0)
    yd = _cross(omega, y)
    ydh = (yd[0], yd[1], 0.0)
    nd_par = _dot(n, ydh)
    nd = ((ydh[0] - n[0] * nd_par) / norm, (ydh[1] - n[1] * nd_par) / norm, 0.0)
    return n, nd


@_jit
def _wheel_geometry(y, k, rho, omega, vA, p, obstacle):
    vel = _add(vA, _cross(omega, rho))
    x = y[7] + rho[0]
    dz, slope, curv = profile(x, k, obstacle)
    d = (-slope, 0.0, 1.0)
    return p[_H] + rho[2] - dz, _dot(d, vel), d, curv * vel[0] * vel[0], x


@_jit
def geometry(y, p, obstacle):
    """Positions, velocities and road data of both wheels for state y (tuples, no allocation).

    Returns (R, rho (R, L, O, C), wheel heights g, their rates gd, road normals d, curvature terms
    dz'' X_dot^2, ground X of the wheels); the per-wheel entries are (right, left) pairs.
    """
    q = (y[0], y[1], y[2], y[3])
    omega = (y[4], y[5], y[6])
    R = rotation(q)
    pR, pL, pO, pC = body_points(p)
    rhoR, rhoL, rhoO, rhoC = _matvec(R, pR), _matvec(R, pL), _matvec(R, pO), _matvec(R, pC)
    vA = (y[8], y[10], 0.0)
    gR, gdR, dR, cR, xR = _wheel_geometry(y, 0, rhoR, omega, vA, p, obstacle)
    gL, gdL, dL, cL, xL = _wheel_geometry(y, 1, rhoL, omega, vA, p, obstacle)
    return R, rhoR, rhoL, rhoO, rhoC, (gR, gL), (gdR, gdL), (dR, dL), (cR, cL), (xR, xL)


@_jit
def _solve_small(M0, M1, M2, r, n):
    """Solve the n x n (n <= 3) system with rows M0, M1, M2 and right-hand side r (3-tuples; the
    first n entries used) by Gaussian elimination with partial pivoting. Returns a 3-tuple."""
    b0, b1, b2 = r[0], r[1], r[2]
    if n == 1:
        return (b0 / M0[0], 0.0, 0.0)
    if n == 2:
        if abs(M1[0]) > abs(M0[0]):
            M0, M1 = M1, M0
            b0, b1 = b1, b0
        fac = M1[0] / M0[0]
        m11 = M1[1] - fac * M0[1]
        b1 -= fac * b0
        x1 = b1 / m11
        return ((b0 - M0[1] * x1) / M0[0], x1, 0.0)
    piv = 0
    if abs(M1[0]) > abs(M0[0]):
        piv = 1
    if abs(M2[0]) > abs((M1 if piv == 1 else M0)[0]):
        piv = 2
    if piv == 1:
        M0, M1 = M1, M0
        b0, b1 = b1, b0
    elif piv == 2:
        M0, M2 = M2, M0
        b0, b2 = b2, b0
    fac = M1[0] / M0[0]
    M1 = (0.0, M1[1] - fac * M0[1], M1[2] - fac * M0[2])
    b1 -= fac * b0
    fac = M2[0] / M0[0]
    M2 = (0.0, M2[1] - fac * M0[1], M2[2] - fac * M0[2])
    b2 -= fac * b0
    if abs(M2[1]) > abs(M1[1]):
        M1, M2 = M2, M1
        b1, b2 = b2, b1
    fac = M2[1] / M1[1]
    m22 = M2[2] - fac * M1[2]
    b2 -= fac * b1
    x2 = b2 / m22
    x1 = (b1 - M1[2] * x2) / M1[1]
    s = b0 - M0[1] * x1
    s -= M0[2] * x2
    return (s / M0[0], x1, x2)


@_jit
def _normal_row(k, rho, omega, accel_A, kp, kd, geo):
    g, gd, d, curv = geo[5], geo[6], geo[7], geo[8]
    dk = d[k]
    row = _cross(rho, dk)
    centripetal = _cross(omega, _cross(omega, rho))
    return row, curv[k] - kd * gd[k] - kp * g[k] - _dot(dk, _add(accel_A, centripetal))


@_jit
def _constraint_rows(y, mode, accel_A, p, obstacle, geo):
    """Active rows G (three 3-tuples, first nc used), their acceleration-level right-hand sides beta
    (with Baumgarte terms) and the wheel of each normal row (-1: the lateral row)."""
    R, rhoR, rhoL, rhoO = geo[0], geo[1], geo[2], geo[3]
    omega = (y[4], y[5], y[6])
    vA = (y[8], y[10], 0.0)
    kp, kd = p[_KP], p[_KD]
    z3 = (0.0, 0.0, 0.0)
    G0, G1, G2 = z3, z3, z3
    b0, b1, b2 = 0.0, 0.0, 0.0
    w0, w1 = -1, -1
    nc = 0
    if mode & 1:
        G0, b0 = _normal_row(0, rhoR, omega, accel_A, kp, kd, geo)
        w0 = 0
        nc = 1
    if mode & 2:
        row, b = _normal_row(1, rhoL, omega, accel_A, kp, kd, geo)
        if nc == 0:
            G0, b0, w0 = row, b, 1
        else:
            G1, b1, w1 = row, b, 1
        nc += 1
    contacts = mode & BOTH
    if contacts != AIRBORNE and not (mode & SLIDING):
        n, nd = _axle_direction(R, omega)
        rho = rhoO if contacts == BOTH else (rhoR if contacts == RIGHT_ONLY else rhoL)
        vel = _add(vA, _cross(omega, rho))
        row = _cross(rho, n)
        centripetal = _cross(omega, _cross(omega, rho))
        b = -kd * _dot(n, vel) - _dot(nd, vel) - _dot(n, _add(accel_A, centripetal))
        if nc == 0:
            G0, b0 = row, b
        elif nc == 1:
            G1, b1 = row, b
        else:
            G2, b2 = row, b
        nc += 1
    return (G0, G1, G2), (b0, b1, b2), (w0, w1, -1), nc


@_jit
def _dynamics(y, mode, a_long, a_lat, p, obstacle, geo):
    """(omega_dot (3-tuple), normal forces (N_R, N_L), lateral force S, relative normal accelerations
    (right, left)) for state y in ``mode`` with its geometry ``geo``; no allocation."""
    R, rhoR, rhoL, rhoC = geo[0], geo[1], geo[2], geo[4]
    d, curv = geo[7], geo[8]
    omega = (y[4], y[5], y[6])
    accel_A = (a_long, a_lat, 0.0)
    TA = inertia_about_A(p)
    Tw = _world_tensor(R, TA)
    W = _world_tensor(R, _inv3(TA))
    m = p[_M]
    gravity_and_inertia = (-m * a_long, -m * a_lat, -m * p[_G])
    tau = _add(_cross(rhoC, gravity_and_inertia), _scale(-1.0, _cross(omega, _matvec(Tw, omega))))
    G, beta, wheel_of_row, nc = _constraint_rows(y, mode, accel_A, p, obstacle, geo)
    lam = (0.0, 0.0, 0.0)
    torque = tau
    if nc > 0:
        Wtau = _matvec(W, tau)
        G0, G1, G2 = G
        WG0 = _matvec(W, G0)
        M0 = (_dot(G0, WG0), 0.0, 0.0)
        M1 = (0.0, 0.0, 0.0)
        M2 = (0.0, 0.0, 0.0)
        r = (beta[0] - _dot(G0, Wtau), 0.0, 0.0)
        if nc == 2:
            WG1 = _matvec(W, G1)
            M0 = (M0[0], _dot(G0, WG1), 0.0)
            M1 = (_dot(G1, WG0), _dot(G1, WG1), 0.0)
            r = (r[0], beta[1] - _dot(G1, Wtau), 0.0)
        elif nc == 3:
            WG1 = _matvec(W, G1)
            WG2 = _matvec(W, G2)
            M0 = (M0[0], _dot(G0, WG1), _dot(G0, WG2))
            M1 = (_dot(G1, WG0), _dot(G1, WG1), _dot(G1, WG2))
            M2 = (_dot(G2, WG0), _dot(G2, WG1), _dot(G2, WG2))
            r = (r[0], beta[1] - _dot(G1, Wtau), beta[2] - _dot(G2, Wtau))
        lam = _solve_small(M0, M1, M2, r, nc)
        torque = _add(torque, _scale(lam[0], G0))
        if nc > 1:
            torque = _add(torque, _scale(lam[1], G1))
        if nc > 2:
            torque = _add(torque, _scale(lam[2], G2))
    wd = _matvec(W, torque)
    nR, nL, lateral = 0.0, 0.0, 0.0
    for i in range(nc):
        k = wheel_of_row[i]
        if k == 0:
            nR = lam[i] * math.sqrt(d[0][0] ** 2 + 1.0)
        elif k == 1:
            nL = lam[i] * math.sqrt(d[1][0] ** 2 + 1.0)
        else:
            lateral = lam[i]
    # d . r_ddot - dz'' X_dot^2 (excluding Baumgarte): > 0 means leaving the road
    acc = _add(_add(accel_A, _cross(wd, rhoR)), _cross(omega, _cross(omega, rhoR)))
    relR = d[0][0] * acc[0] + d[0][2] * acc[2] - curv[0]
    acc = _add(_add(accel_A, _cross(wd, rhoL)), _cross(omega, _cross(omega, rhoL)))
    relL = d[1][0] * acc[0] + d[1][2] * acc[2] - curv[1]
    return wd, (nR, nL), lateral, (relR, relL)


@_jit
def _state_rate(y, wd, a_long, a_lat):
    """y_dot (11-tuple); the quaternion rate with the angular velocity in ground components:
    q_dot = (0, omega) (x) q / 2."""
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    w0, w1, w2 = y[4], y[5], y[6]
    return (0.5 * (-w0 * q1 - w1 * q2 - w2 * q3), 0.5 * (w0 * q0 + w1 * q3 - w2 * q2),
            0.5 * (-w0 * q3 + w1 * q0 + w2 * q1), 0.5 * (w0 * q2 - w1 * q1 + w2 * q0),
            wd[0], wd[1], wd[2], y[8], a_long, y[10], a_lat)


@_jit
def _rate(y, mode, a_long, a_lat, p, obstacle):
    """y_dot (11-tuple) of state y (an array or an 11-tuple)."""
    geo = geometry(y, p, obstacle)
    wd = _dynamics(y, mode, a_long, a_lat, p, obstacle, geo)[0]
    return _state_rate(y, wd, a_long, a_lat)


@_jit
def dynamics(y, mode, a_long, a_lat, p, obstacle):
    """(y_dot (11), normal forces [N_R, N_L] (N), lateral force S (N), relative normal accelerations
    of both wheels (m/s^2)) for state y in ``mode``."""
    geo = geometry(y, p, obstacle)
    wd, normals, lateral, rel_acc = _dynamics(y, mode, a_long, a_lat, p, obstacle, geo)
    ydot = _to_array(_state_rate(y, wd, a_long, a_lat))
    return ydot, np.array([normals[0], normals[1]]), lateral, np.array([rel_acc[0], rel_acc[1]])


@_jit
def _to_tuple(y):
    return (y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], y[10])


@_jit
def _to_array(t):
    out = np.empty(N_STATE)
    _store(t, out)
    return out


@_jit
def _store(t, out):
    for i in range(N_STATE):
        out[i] = t[i]


@_jit
def _params_tuple(p):
    return (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14])


@_jit
def _axpy(y, a, k):
    """y + a k for 11-tuples (the RK4 stages, evaluated as NumPy's ``y + a * k``)."""
    return (y[0] + a * k[0], y[1] + a * k[1], y[2] + a * k[2], y[3] + a * k[3], y[4] + a * k[4],
            y[5] + a * k[5], y[6] + a * k[6], y[7] + a * k[7], y[8] + a * k[8], y[9] + a * k[9],
            y[10] + a * k[10])


@_jit
def _rk4_t(y, k1, mode, h, a_long, a_lat, p, obstacle):
    """One RK4 step of length h from the 11-tuple y with its rate k1 given; returns an 11-tuple."""
    hh = 0.5 * h
    k2 = _rate(_axpy(y, hh, k1), mode, a_long, a_lat, p, obstacle)
    k3 = _rate(_axpy(y, hh, k2), mode, a_long, a_lat, p, obstacle)
    k4 = _rate(_axpy(y, h, k3), mode, a_long, a_lat, p, obstacle)
    h6 = h / 6.0
    o = (y[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
         y[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
         y[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
         y[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
         y[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
         y[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
         y[6] + h6 * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6]),
         y[7] + h6 * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7]),
         y[8] + h6 * (k1[8] + 2.0 * k2[8] + 2.0 * k3[8] + k4[8]),
         y[9] + h6 * (k1[9] + 2.0 * k2[9] + 2.0 * k3[9] + k4[9]),
         y[10] + h6 * (k1[10] + 2.0 * k2[10] + 2.0 * k3[10] + k4[10]))
    norm = math.sqrt(o[0] ** 2 + o[1] ** 2 + o[2] ** 2 + o[3] ** 2)
    return (o[0] / norm, o[1] / norm, o[2] / norm, o[3] / norm, o[4], o[5], o[6], o[7], o[8], o[9], o[10])


# ---------------------------------------------------------------- events
N_EVENT_FUNCS = 8  # impact R, impact L, lift-off R, lift-off L, kink entry, kink exit, overturn, stick


@_jit
def _overturn_margin(y, mode, p, geo):
    """> 0 while C is on the inner side of the vertical plane through A and the support wheel."""
    mode &= BOTH
    if mode == BOTH:
        return 1.0
    R, rhoR, rhoL, rhoC, g = geo[0], geo[1], geo[2], geo[4], geo[5]
    support = RIGHT if (mode == RIGHT_ONLY or (mode == AIRBORNE and g[0] < g[1])) else LEFT
    rs = rhoR if support == RIGHT else rhoL
    ro = rhoL if support == RIGHT else rhoR
    nv = (-rs[1], rs[0], 0.0)  # Z x rho_support: horizontal normal of the plane
    side_other = _dot(nv, ro)
    return _dot(nv, rhoC) * (1.0 if side_other > 0 else -1.0)


@_jit
def _event_values_geo(y, mode, p, obstacle, geo, normals, gref):
    """The N_EVENT_FUNCS event functions (a tuple) from the geometry and the normal forces.

    gref: per wheel, min(0, its height when it last left the road): a free wheel's impact function is
    its height below that, + IMPACT_DEPTH, so it starts positive even when the wheel left the road
    from within the constraint drift below it."""
    g, xw = geo[5], geo[9]
    v0, v1, v2, v3, v4, v5, v7 = 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0
    tol_n = 1e-9 * p[_M] * p[_G]
    if mode & 1:
        v2 = normals[0] + tol_n  # lift-off when N turns negative
    else:
        v0 = g[0] - gref[0] + IMPACT_DEPTH  # impact when the free wheel reaches the road
    if mode & 2:
        v3 = normals[1] + tol_n
    else:
        v1 = g[1] - gref[1] + IMPACT_DEPTH
    k = int(obstacle[0])
    if k >= 0 and (mode & (1 << k)):
        s_c = contour_half_width(obstacle[2], obstacle[3])
        v4 = xw[k] - (obstacle[1] - s_c)
        v5 = xw[k] - (obstacle[1] + s_c)
    v6 = _overturn_margin(y, mode, p, geo)
    if mode & SLIDING:  # a sliding contact sticks again when its lateral velocity passes zero
        v7 = _lateral_slip(y, mode, geo)
    return (v0, v1, v2, v3, v4, v5, v6, v7)


@_jit
def _events_and_rate(y, mode, a_long, a_lat, p, obstacle, gref):
    """(event values at y, y_dot) as tuples, from one evaluation of the dynamics."""
    geo = geometry(y, p, obstacle)
    wd, normals, _, _ = _dynamics(y, mode, a_long, a_lat, p, obstacle, geo)
    return _event_values_geo(y, mode, p, obstacle, geo, normals, gref), _state_rate(y, wd, a_long, a_lat)


@_jit
def _event_value(y, mode, i, a_long, a_lat, p, obstacle, gref):
    """Event function i at y; the dynamics only where i needs a normal force."""
    geo = geometry(y, p, obstacle)
    normals = (0.0, 0.0)
    if (i == 2 or i == 3) and (mode & (1 << (i - 2))):
        normals = _dynamics(y, mode, a_long, a_lat, p, obstacle, geo)[1]
    return _event_values_geo(y, mode, p, obstacle, geo, normals, gref)[i]


@_jit
def _lateral_slip(y, mode, geo):
    R, rhoR, rhoL, rhoO = geo[0], geo[1], geo[2], geo[3]
    n, _ = _axle_direction(R, (y[4], y[5], y[6]))
    contacts = mode & BOTH
    rho = rhoO if contacts == BOTH else (rhoR if contacts == RIGHT_ONLY else rhoL)
    return _dot(n, _add((y[8], y[10], 0.0), _cross((y[4], y[5], y[6]), rho)))


@_jit
def _triggered(f0, f1, i):
    if i == 4 or i == 5:  # kinks: any sign change
        return (f0 > 0) != (f1 > 0)
    if i == 7:  # re-sticking: the slip velocity changes sign (not merely leaves zero after a switch)
        return abs(f0) > 1e-12 and (f0 > 0) != (f1 > 0)
    return f0 >= 0.0 and f1 < 0.0


@_jit
def _locate(y0, k1, mode, h, f0, f1, i, a_long, a_lat, p, obstacle, gref):
    """Step length in (0, h] at which event function i crosses zero (Illinois regula falsi); y0 and
    its rate k1: 11-tuples."""
    lo, hi, flo, fhi = 0.0, h, f0, f1
    side = 0
    t = h
    for _ in range(60):
        t = (lo * fhi - hi * flo) / (fhi - flo)
        if not (lo < t < hi):
            t = 0.5 * (lo + hi)
        ft = _event_value(_rk4_t(y0, k1, mode, t, a_long, a_lat, p, obstacle), mode, i, a_long, a_lat, p, obstacle,
                          gref)
        if (ft > 0) == (flo > 0):
            lo, flo = t, ft
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = t, ft
            if side == 1:
                flo *= 0.5
            side = 1
        if hi - lo < 1e-13 + 1e-10 * h:
            break
    return hi


# ---------------------------------------------------------------- impacts and contact sets
@_jit
def _impulse(y, rows_G, targets, nrows, p):
    """omega+ = omega- + W G^T (G W G^T)^-1 (c - G omega-)  (docs/suitcase.md#impact-law); rows_G, targets: 3-tuples."""
    R = rotation((y[0], y[1], y[2], y[3]))
    W = _world_tensor(R, _inv3(inertia_about_A(p)))
    omega = (y[4], y[5], y[6])
    G0, G1, G2 = rows_G
    WG0, WG1, WG2 = _matvec(W, G0), _matvec(W, G1), _matvec(W, G2)
    M0 = (_dot(G0, WG0), _dot(G0, WG1), _dot(G0, WG2))
    M1 = (_dot(G1, WG0), _dot(G1, WG1), _dot(G1, WG2))
    M2 = (_dot(G2, WG0), _dot(G2, WG1), _dot(G2, WG2))
    r = (targets[0] - _dot(G0, omega), targets[1] - _dot(G1, omega), targets[2] - _dot(G2, omega))
    mu = _solve_small(M0, M1, M2, r, nrows)
    dw = (0.0, 0.0, 0.0)
    for i in range(nrows):
        dw = _add(dw, _scale(mu[i], rows_G[i]))
    dw = _matvec(W, dw)
    out = y.copy()
    out[4], out[5], out[6] = y[4] + dw[0], y[5] + dw[1], y[6] + dw[2]
    return out


@_jit
def _impact_rows(y, wheels_mask, target_normal, p, obstacle, lateral=True):
    """Rows and targets (3-tuples) of an impulse with the normals of ``wheels_mask`` and
    (optionally) the lateral row."""
    geo = geometry(y, p, obstacle)
    R, rhoR, rhoL, rhoO, d = geo[0], geo[1], geo[2], geo[3], geo[7]
    omega = (y[4], y[5], y[6])
    vA = (y[8], y[10], 0.0)
    n, _ = _axle_direction(R, omega)
    z3 = (0.0, 0.0, 0.0)
    G0, G1, G2 = z3, z3, z3
    c0, c1, c2 = 0.0, 0.0, 0.0
    nr = 0
    if wheels_mask & 1:
        G0 = _cross(rhoR, d[0])
        c0 = target_normal[0] - _dot(d[0], vA)  # d . (v_A + omega x rho) = target
        nr = 1
    if wheels_mask & 2:
        row = _cross(rhoL, d[1])
        c = target_normal[1] - _dot(d[1], vA)
        if nr == 0:
            G0, c0 = row, c
        else:
            G1, c1 = row, c
        nr += 1
    if lateral:
        rho = rhoO if wheels_mask == BOTH else (rhoR if wheels_mask == RIGHT_ONLY else rhoL)
        row = _cross(rho, n)
        c = -_dot(n, vA)  # lateral sticking
        if nr == 0:
            G0, c0 = row, c
        elif nr == 1:
            G1, c1 = row, c
        else:
            G2, c2 = row, c
        nr += 1
    return (G0, G1, G2), (c0, c1, c2), nr


@_jit
def impact(y, mode, j, p, obstacle):
    """Impact of wheel j; returns (new state, new mode before the consistency check)."""
    geo = geometry(y, p, obstacle)
    gd = geo[6]
    approach = gd[j]
    rebound = -p[_EN] * approach
    if rebound < p[_VS]:
        rebound = 0.0
    target = (rebound, 0.0) if j == 0 else (0.0, rebound)
    other = 1 - j
    G, c, nr = _impact_rows(y, 1 << j, target, p, obstacle)
    y1 = _impulse(y, G, c, nr, p)
    new_mode = (1 << j) if rebound == 0.0 else AIRBORNE
    if mode & (1 << other):
        gd1 = geometry(y1, p, obstacle)[6]
        if gd1[other] > p[_VS]:
            pass  # rocking transfer: the other wheel leaves the road
        else:  # the other wheel stays down: impulse with both wheels
            G, c, nr = _impact_rows(y, BOTH, target, p, obstacle)
            y1 = _impulse(y, G, c, nr, p)
            new_mode = BOTH if rebound == 0.0 else (1 << other)
    return y1, new_mode


@_jit
def consistent_mode(y, touching, a_long, a_lat, p, obstacle):
    """The first consistent contact set within ``touching``: active normal forces >= 0, touching
    inactive wheels not accelerating into the road. Sticking sets are tried first, then airborne,
    then sets whose lateral no-slip is released (sliding: the Painleve-type case where rigid
    no-slip contact has no consistent solution; a vanishing normal load cannot hold the wheel
    sideways). Returns (mode, whether a sticking or airborne set was consistent)."""
    tol_f = 1e-9 * p[_M] * p[_G]
    geo = geometry(y, p, obstacle)
    candidates = (BOTH, RIGHT_ONLY, LEFT_ONLY, AIRBORNE, BOTH | SLIDING, RIGHT_ONLY | SLIDING, LEFT_ONLY | SLIDING)
    for mode in candidates:
        if ((mode & BOTH) & touching) != (mode & BOTH):
            continue
        _, normals, _, rel_acc = _dynamics(y, mode, a_long, a_lat, p, obstacle, geo)
        ok = True
        for k in range(2):
            if mode & (1 << k):
                ok = ok and normals[k] >= -tol_f
            elif touching & (1 << k):
                ok = ok and rel_acc[k] >= -1e-9
        if ok:
            return mode, not (mode & SLIDING)
    return touching, False


@_jit
def touching_wheels(y, p, obstacle):
    geo = geometry(y, p, obstacle)
    g, gd = geo[5], geo[6]
    mask = 0
    for k in range(2):
        if g[k] <= 1e-6 and gd[k] <= p[_VS]:
            mask |= 1 << k
    return mask


@_jit
def project_velocity(y, mode, p, obstacle):
    """Make omega satisfy the velocity constraints of ``mode`` (a metric projection, like an impulse)."""
    if mode & BOTH == AIRBORNE:
        return y.copy()
    G, c, nr = _impact_rows(y, mode & BOTH, (0.0, 0.0), p, obstacle, not (mode & SLIDING))
    return _impulse(y, G, c, nr, p)


# ---------------------------------------------------------------- the stepping loop
@_jit
def advance_inplace(y, mode, t, dt, n_steps, a_long, a_lat, p, obstacle, events, n_events, stats):
    """``advance`` on the array y in place. Returns (mode, t, n_events, status).

    The hot loop keeps the state, its rate and the event values in tuples (no allocation); the
    event values and the rate at the end of an event-free step are those at the start of the next
    one, so they are evaluated once per step (the dynamics that also give RK4's k1).
    """
    max_events = events.shape[0]
    p = _params_tuple(p)
    obstacle = (obstacle[0], obstacle[1], obstacle[2], obstacle[3])
    if (mode & BOTH) != BOTH and _overturn_margin(y, mode, p, geometry(y, p, obstacle)) < 0:
        return mode, t, n_events, OVERTURNED  # already past the static tipping plane
    yt = _to_tuple(y)
    gref = _height_refs(y, mode, (0.0, 0.0), BOTH, p, obstacle)
    f0, k1 = _events_and_rate(yt, mode, a_long, a_lat, p, obstacle, gref)
    if f0[2] < 0 or f0[3] < 0:
        # An active wheel's lift-off function is already negative where this call starts (the input
        # jumped: a new towing acceleration pulls the wheel off the road), so no sign change could
        # locate it: it lifts off here, at t.
        old = mode
        mode, n_events, overflow = _switch_at_start(y, mode, t, a_long, a_lat, p, obstacle, events, n_events,
                                                    stats)
        if overflow:
            return mode, t, n_events, EVENT_OVERFLOW
        gref = _height_refs(y, mode, gref, old, p, obstacle)
        yt = _to_tuple(y)
        f0, k1 = _events_and_rate(yt, mode, a_long, a_lat, p, obstacle, gref)
    cached = True  # f0 and k1 belong to (yt, mode)
    for _ in range(n_steps):
        remaining = dt
        for _sub in range(64):
            if not cached:
                f0, k1 = _events_and_rate(yt, mode, a_long, a_lat, p, obstacle, gref)
                cached = True
            y1 = _rk4_t(yt, k1, mode, remaining, a_long, a_lat, p, obstacle)
            f1, k1_next = _events_and_rate(y1, mode, a_long, a_lat, p, obstacle, gref)
            first, h_first = -1, remaining
            for i in range(N_EVENT_FUNCS):
                if _triggered(f0[i], f1[i], i):
                    h_i = _locate(yt, k1, mode, remaining, f0[i], f1[i], i, a_long, a_lat, p, obstacle, gref)
                    if h_i <= h_first:
                        first, h_first = i, h_i
            if first < 0:
                yt, k1, f0 = y1, k1_next, f1
                t += remaining
                break
            _store(_rk4_t(yt, k1, mode, h_first, a_long, a_lat, p, obstacle), y)
            cached = False
            t += h_first
            remaining -= h_first
            kind, wheel = KINK, -1
            mode_before = mode
            if first == 6:
                kind = OVERTURN
            elif first == 7:
                kind = STICK
                mode &= BOTH
                _store(project_velocity(y, mode, p, obstacle), y)
            elif first <= 1:
                kind, wheel = IMPACT, first
                y_new, mode = impact(y, mode, first, p, obstacle)
                _store(y_new, y)
            elif first <= 3:
                kind, wheel = LIFT_OFF, first - 2
                mode &= ~(1 << wheel)
            else:
                wheel = int(obstacle[0])
                gd = geometry(y, p, obstacle)[6]
                if gd[wheel] < -p[_VS]:  # the new slope points into the wheel's path: an impact
                    y_new, mode = impact(y, mode, wheel, p, obstacle)
                    _store(y_new, y)
                    kind = IMPACT
                elif gd[wheel] > p[_VS]:  # the road falls away faster than the wheel: airborne
                    mode &= ~(1 << wheel)
                    kind = LIFT_OFF
            if n_events < max_events:
                events[n_events, 0], events[n_events, 1], events[n_events, 2] = t, kind, wheel
                n_events += 1
            else:
                return mode, t, n_events, EVENT_OVERFLOW
            if kind == OVERTURN:
                return mode, t, n_events, OVERTURNED
            touching = (mode & BOTH) | touching_wheels(y, p, obstacle)
            new_mode, consistent = consistent_mode(y, touching, a_long, a_lat, p, obstacle)
            if not consistent:
                stats[0] += 1
            if new_mode != mode:
                _store(project_velocity(y, new_mode, p, obstacle), y)
            gref = _height_refs(y, new_mode, gref, mode_before, p, obstacle)
            mode = new_mode
            yt = _to_tuple(y)
            if remaining <= 1e-12 * dt:
                break
        _store(yt, y)
        if _runaway(yt, p, obstacle):
            return mode, t, n_events, DIVERGED
    return mode, t, n_events, OK


@_jit
def _height_refs(y, mode, gref, mode_before, p, obstacle):
    """gref of ``_event_values_geo`` after a switch from mode_before to mode: a wheel that has just left
    the road takes min(0, its height) now; other wheels keep theirs (0 while down)."""
    g = geometry(y, p, obstacle)[5]
    out0, out1 = gref[0], gref[1]
    if mode & 1:
        out0 = 0.0
    elif mode_before & 1:
        out0 = min(0.0, g[0])
    if mode & 2:
        out1 = 0.0
    elif mode_before & 2:
        out1 = min(0.0, g[1])
    return (out0, out1)


@_jit
def _runaway(yt, p, obstacle):
    """True if the state is non-finite or beyond the runaway limits: a wheel (free or not) more than
    PENETRATION_LIMIT below the road, or an angular speed above OMEGA_LIMIT."""
    total = 0.0
    for i in range(N_STATE):
        total += yt[i]
    if not math.isfinite(total):
        return True
    if yt[4] * yt[4] + yt[5] * yt[5] + yt[6] * yt[6] > OMEGA_LIMIT * OMEGA_LIMIT:
        return True
    g = geometry(yt, p, obstacle)[5]
    return g[0] < -PENETRATION_LIMIT or g[1] < -PENETRATION_LIMIT


@_jit
def _switch_at_start(y, mode, t, a_long, a_lat, p, obstacle, events, n_events, stats):
    """The consistent contact set at the start of ``advance_inplace`` (see there); an active wheel
    that it drops is recorded as a lift-off. Returns (mode, n_events, overflow)."""
    max_events = events.shape[0]
    touching = (mode & BOTH) | touching_wheels(y, p, obstacle)
    new_mode, consistent = consistent_mode(y, touching, a_long, a_lat, p, obstacle)
    if not consistent:
        stats[0] += 1
    for k in range(2):
        if (mode & (1 << k)) and not (new_mode & (1 << k)):
            if n_events >= max_events:
                return mode, n_events, True
            events[n_events, 0], events[n_events, 1], events[n_events, 2] = t, LIFT_OFF, k
            n_events += 1
    if new_mode != mode:
        _store(project_velocity(y, new_mode, p, obstacle), y)
    return new_mode, n_events, False


@_jit
def advance(y, mode, t, dt, n_steps, a_long, a_lat, p, obstacle, events, n_events, stats):
    """Advance one suitcase n_steps steps of dt with located events.

    events: (max, 3) array receiving (time, kind, wheel); n_events: events already stored; stats:
    [painleve count]. Returns (y, mode, t, n_events, status) with a new array y.
    """
    y_out = np.empty(N_STATE)
    _store(y, y_out)
    mode, t, n_events, status = advance_inplace(y_out, mode, t, dt, n_steps, a_long, a_lat, p, obstacle, events,
                                                 n_events, stats)
    return y_out, mode, t, n_events, status


@_jit
def observe(y, mode, a_long, a_lat, p, obstacle):
    """(psi, theta, phi, wheel heights [R, L], normal forces [R, L], lateral force)."""
    psi, theta, phi = euler_angles((y[0], y[1], y[2], y[3]))
    geo = geometry(y, p, obstacle)
    _, normals, lateral, _ = _dynamics(y, mode, a_long, a_lat, p, obstacle, geo)
    return psi, theta, phi, geo[5][0], geo[5][1], normals[0], normals[1], lateral


@_jit
def energy(y, p):
    """Kinetic energy relative to the hand point A plus gravitational energy (J)."""
    R = rotation((y[0], y[1], y[2], y[3]))
    Tw = _world_tensor(R, inertia_about_A(p))
    omega = (y[4], y[5], y[6])
    rhoC = _matvec(R, body_points(p)[3])
    return 0.5 * _dot(omega, _matvec(Tw, omega)) + p[_M] * p[_G] * (p[_H] + rhoC[2])


@_jit
def angular_momentum_about(y, p, axis):
    R = rotation((y[0], y[1], y[2], y[3]))
    Tw = _world_tensor(R, inertia_about_A(p))
    return _dot(axis, _matvec(Tw, (y[4], y[5], y[6])))
