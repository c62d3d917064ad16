"""Symbolic derivation of the towed-trailer model of Horvath & Takacs (2020).

Offline only (needs sympy, the ``[derive]`` extra); runtime code imports the generated modules in
``trailer_gym.trailer._generated`` instead.

Geometry (docs/model.md#geometry-and-sign-conventions, which reproduces the paper's eqs. 11-13)::

             z (body)                     ground frame: X forward, Y left, Z up
             ^                            hitch A = (s(t), u, h), ds/dt = v, dv/dt = a
             |   C = (-(l-e), 0, f)       body rotation R = Rz(psi) Ry(theta) Rx(phi)
     L,R ----+---------------- A  -> x    struts along body z from L/R = (-l, +-b, 0)
     |<------------ l ------------->|     to the tyre contact T on the road

The equations are Lagrange's equations of the second kind (eq. 2) with the kinetic energy of
eq. (3), the body angular velocity of eq. (4) and the inertia tensor of eq. (5); the generalized
forces come from the virtual power of eq. (6). Beyond the paper:

- the towing speed v(t) is an input with acceleration a = dv/dt: the Lagrangian depends on v, so
  d/dt(dT/dq_dot) contains a * d2T/(dq_dot dv), the inertial forcing of a prescribed hitch;
- the road height z_w, its rate zd_w and its slope zs_w = dz/dX under each tyre are inputs
  (obstacle crossing). The road is read below the strut top, at ground-X X_w(q, s): z_w is a
  holonomic function of the coordinates, so the contact's partial velocities carry the slope term
  zs_w dX_w/dq_dot (the runtime passes zd_w = zs_w dX_w/dt, the same chain rule).

For speed, the force laws (eqs. 7-9) are not expanded into the generated code: it emits the
mass matrix, the velocity-product/inertial terms, the gravity forces and, per wheel, the strut
length, its rate, the tyre contact velocity and the partial velocities onto which the forces
project. The runtime evaluates eqs. (7)-(9) on those numbers and assembles Q = sum J^T F.
``full_model`` builds the same force laws symbolically; tests compare the two.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

# Orders shared with the generated modules and with TrailerParams.to_array().
KINEMATIC_PARAMS = ("l", "b", "e", "f", "h", "m", "theta_x", "theta_y", "theta_z", "g")
FORCE_PARAMS = ("k", "c", "k1", "c1", "B", "C", "D", "E", "eps", "eps_force")
WHEELS = ("R", "L")  # right wheel (y = -b) first, then left (y = +b)


@dataclass(frozen=True)
class Symbols:
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    v: sp.Symbol
    a: sp.Symbol
    road: dict[str, tuple[sp.Symbol, sp.Symbol, sp.Symbol]]  # wheel -> (z_road, its rate, its slope dz/dX)
    p: dict[str, sp.Symbol]


def make_symbols(rigid_hitch: bool) -> Symbols:
    names = ["psi", "theta", "phi"] + ([] if rigid_hitch else ["u"])
    q = tuple(sp.Symbol(n, real=True) for n in names)
    qd = tuple(sp.Symbol(n + "d", real=True) for n in names)
    qdd = tuple(sp.Symbol(n + "dd", real=True) for n in names)
    road = {w: tuple(sp.Symbol(prefix + w, real=True) for prefix in ("z", "zd", "zs")) for w in WHEELS}
    p = {n: sp.Symbol(n, positive=True) for n in KINEMATIC_PARAMS + FORCE_PARAMS}
    return Symbols(q, qd, qdd, sp.Symbol("v", positive=True), sp.Symbol("a", real=True), road, p)


def _rot(axis: int, angle: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(angle), sp.sin(angle)
    if axis == 0:
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == 1:
        return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@dataclass(frozen=True)
class Kinematics:
    """Everything the runtime needs, as sympy expressions (see module docstring)."""

    sym: Symbols
    mass_matrix: sp.Matrix  # M(q), eq. (2)-(5)
    inertial: sp.Matrix  # d/dt(dT/dqd) - dT/dq - M qdd: velocity products and towing acceleration
    gravity: sp.Matrix  # generalized force of G in eq. (6)
    wheels: dict[str, dict[str, sp.Expr | sp.Matrix]]  # per wheel, see derive_kinematics


def _collect_rates(expr: sp.Expr, rates: list[sp.Symbol]) -> sp.Expr:
    """Write expr as a polynomial in the rates with simplified angle-dependent coefficients."""
    poly = sp.Poly(sp.expand(expr), *rates)
    return sp.Add(*(sp.factor(sp.trigsimp(coef)) * sp.Mul(*(r**k for r, k in zip(rates, powers)))
                    for powers, coef in poly.terms()))


def derive_kinematics(rigid_hitch: bool) -> Kinematics:
    """Kinematics and Lagrangian terms, with vectors in yaw-frame components.

    Vectors are resolved in the frame turned by psi about Z (the ground is yaw-invariant), so psi
    enters only through the hitch velocity v_A = [v, u_dot, 0]; the results equal those in ground
    components (the projections in eq. 6 and eq. 8 are frame-independent) but print far shorter.
    """
    S = make_symbols(rigid_hitch)
    P = S.p
    psi, theta, phi = S.q[:3]
    psid = S.qd[0]
    tilt = _rot(1, theta) * _rot(0, phi)  # R = Rz(psi) * tilt
    R = _rot(2, psi) * tilt
    e_Z = sp.Matrix([0, 0, 1])
    # towing velocity [v, 0, 0] and the u partial velocity E_Y, both in yaw components (Rz^T)
    v_tow = sp.Matrix([S.v * sp.cos(psi), -S.v * sp.sin(psi), 0])
    du = sp.Matrix([sp.sin(psi), sp.cos(psi), 0])

    def partials(w: sp.Matrix) -> list[sp.Matrix]:
        """d v_P / d q_dot_k for the point at A + Rz w (w in yaw components)."""
        cols = [e_Z.cross(w), sp.diff(w, theta), sp.diff(w, phi)]
        return cols + ([] if rigid_hitch else [du])

    def velocity(w: sp.Matrix, extra=None) -> sp.Matrix:
        """Ground velocity (yaw components) of that point; v_A = [v, u_dot, 0] is in it."""
        out = v_tow + sum((J * qdk for J, qdk in zip(partials(w), S.qd)), sp.zeros(3, 1))
        return out if extra is None else out + extra

    # Eq. (4): body angular velocity from skew(omega) = R^T dR/dt.
    Rdot = sum((sp.diff(R, qk) * qdk for qk, qdk in zip(S.q[:3], S.qd[:3])), sp.zeros(3, 3))
    W = sp.simplify(R.T * Rdot)
    omega = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
    thd, phd = S.qd[1], S.qd[2]
    eq4 = sp.Matrix([
        phd - psid * sp.sin(theta),
        thd * sp.cos(phi) + psid * sp.cos(theta) * sp.sin(phi),
        psid * sp.cos(theta) * sp.cos(phi) - thd * sp.sin(phi),
    ])
    assert sp.simplify(omega - eq4) == sp.zeros(3, 1), "rotation convention must reproduce eq. (4)"

    # Eq. (3): kinetic energy; v_C = v_A + omega x r_AC.
    w_C = tilt * sp.Matrix([-(P["l"] - P["e"]), 0, P["f"]])
    v_C = velocity(w_C)
    Theta = sp.diag(P["theta_x"], P["theta_y"], P["theta_z"])  # eq. (5)
    T = (P["m"] * v_C.dot(v_C) + (eq4.T * Theta * eq4)[0]) / 2

    # Eq. (2): d/dt dT/dqd_k - dT/dq_k = M qdd + inertial, with dv/dt = a.
    n = len(S.q)
    dT_dqd = [sp.diff(T, qdk) for qdk in S.qd]
    M = sp.Matrix(n, n, lambda i, j: sp.trigsimp(sp.expand(sp.diff(dT_dqd[i], S.qd[j]))))
    inertial = sp.Matrix([
        _collect_rates(
            sum(sp.diff(dT_dqd[i], qj) * qdj for qj, qdj in zip(S.q, S.qd))
            + sp.diff(dT_dqd[i], S.v) * S.a
            - sp.diff(T, S.q[i]),
            list(S.qd) + [S.v, S.a],
        )
        for i in range(n)
    ])
    gravity = sp.Matrix([-P["m"] * P["g"] * J[2] for J in partials(w_C)])

    e_z = tilt * e_Z  # strut direction (body z)
    e_lat, e_long = sp.Matrix([0, 1, 0]), sp.Matrix([1, 0, 0])  # eq. (8), in yaw components
    wheels = {}
    for w, y in zip(WHEELS, (-P["b"], P["b"])):
        z_road, zd_road, slope = S.road[w]
        top = tilt * sp.Matrix([-P["l"], y, 0])  # strut top R or L on the chassis, from A
        d = (P["h"] + top[2] - z_road) / e_z[2]  # strut length down to the road: T_Z = z_road
        contact = top - d * e_z  # tyre contact T, from A
        d_rate = sp.diff(d, theta) * thd + sp.diff(d, phi) * phd + sp.diff(d, z_road) * zd_road
        v_T = velocity(contact, sp.diff(contact, z_road) * zd_road)
        v_top = velocity(top)
        x_top_rate = sp.simplify(sp.expand(sp.cos(psi) * v_top[0] - sp.sin(psi) * v_top[1]))
        # z_road = z(X_top(q, s)): the contact's partial velocities include d contact/dz * z' dX_top/dq_dot,
        # the q_dot-gradient of the road term in v_T (and in d_rate), so that eq. (6) is the exact
        # virtual power of a contact that follows the road
        J_contact = [J + sp.diff(contact, z_road) * slope * sp.diff(x_top_rate, qdk)
                     for J, qdk in zip(partials(contact), S.qd)]
        wheels[w] = {
            "d": d,
            "d_rate": d_rate,
            "v_lat": v_T.dot(e_lat),
            "v_long": v_T.dot(e_long),
            # partial velocities projected on the force directions of eq. (6)
            "J_tyre": sp.Matrix([e_lat.dot(J) for J in J_contact]),
            "J_susp": sp.Matrix([e_z.dot(J) for J in partials(top)]),
            # ground-X position of the strut top ahead of the hitch, and its ground-X speed: where
            # the wheel meets the road profile
            "x_top": sp.simplify(sp.cos(psi) * top[0] - sp.sin(psi) * top[1]),
            "x_top_rate": x_top_rate,
        }
    return Kinematics(S, M, inertial, gravity, wheels)


def heaviside(x: sp.Expr, width: sp.Expr) -> sp.Expr:
    """Smoothed step of eq. (9): H(x) = (1 + tanh(x / width)) / 2."""
    return (1 + sp.tanh(x / width)) / 2


def magic_formula(alpha: sp.Expr, load: sp.Expr, P: dict[str, sp.Symbol]) -> sp.Expr:
    """Eq. (7): Pacejka's lateral tyre force."""
    Ba = P["B"] * alpha
    return load * P["D"] * sp.sin(P["C"] * sp.atan(Ba - P["E"] * (Ba - sp.atan(Ba))))


def static_free_length(P: dict[str, sp.Symbol]) -> sp.Expr:
    """Spring free length making q = 0 an equilibrium (paper §3)."""
    return P["h"] + P["m"] * P["g"] * (P["l"] - P["e"]) / (2 * P["k"] * P["l"])


def generalized_forces(kin: Kinematics, smooth: bool = True) -> sp.Matrix:
    """Q of eq. (6) with the force laws (7)-(9); ``smooth=False`` sets every H to 1 (loaded wheels)."""
    S, P = kin.sym, kin.sym.p
    L0 = static_free_length(P)
    Q = kin.gravity
    for w in WHEELS:
        W = kin.wheels[w]
        spring = P["k"] * (L0 - W["d"]) - P["c"] * W["d_rate"]  # (v_T - v_R).e_z = -d_rate
        if smooth:
            F_susp = spring * heaviside(L0 - W["d"], P["eps"]) * heaviside(spring, P["eps_force"])
        else:
            F_susp = spring
        alpha = -sp.atan(W["v_lat"] / W["v_long"])  # eq. (8)
        Q = Q + W["J_susp"] * F_susp + W["J_tyre"] * magic_formula(alpha, F_susp, P)
    if len(S.q) == 4:  # lateral hitch spring-damper at A, along E_Y
        Q = Q + sp.Matrix([0, 0, 0, -P["k1"] * S.q[3] - P["c1"] * S.qd[3]])
    return Q


def linear_mck(kin: Kinematics) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """Eqs. (10)-(13): M, C, K of the rectilinear motion, from the nonlinear model.

    The smoothing steps of eq. (9) are taken as 1: at the equilibrium both springs are compressed by
    m g (l-e) / (2 k l) >> eps, where H and its slope differ from 1 and 0 by < exp(-300).
    """
    S = kin.sym
    f = generalized_forces(kin, smooth=False) - kin.inertial
    at_rest = {x: 0 for x in S.q + S.qd + (S.a,) + tuple(z for pair in S.road.values() for z in pair)}
    n = len(S.q)

    def jac(wrt):
        return sp.Matrix(n, n, lambda i, j: sp.simplify(-sp.diff(f[i], wrt[j]).xreplace(at_rest)))

    return kin.mass_matrix.xreplace(at_rest).applyfunc(sp.simplify), jac(S.qd), jac(S.q)
