"""The committed generated code is what the generator produces and agrees with the sympy model."""

import importlib
import math
import re

import numpy as np
import pytest

sp = pytest.importorskip("sympy")

from conftest import random_params  # noqa: E402
from trailer_gym.trailer.derivation import codegen  # noqa: E402
from trailer_gym.trailer.derivation.trailer import (  # noqa: E402
    FORCE_PARAMS, KINEMATIC_PARAMS, WHEELS, derive_kinematics, generalized_forces, linear_mck)
from trailer_gym.trailer import kernel as core  # noqa: E402
from trailer_gym.trailer.road import NO_OBSTACLE  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module", params=[False, True], ids=["4dof", "3dof"])
def model(request):
    rigid = request.param
    return rigid, derive_kinematics(rigid)


def test_regenerating_reproduces_the_committed_files(model):
    rigid, _ = model
    path = codegen.GENERATED_DIR / f"{codegen.module_name(rigid)}.py"
    committed = path.read_text()
    stamped = re.search(r"sympy (\S+);", committed).group(1)
    if stamped != sp.__version__:
        pytest.skip(f"generated with sympy {stamped}, installed {sp.__version__}: printed text may differ")
    assert codegen.render(rigid) == committed, "stale generated code: run python -m trailer_gym.trailer.derivation"


def _random_state(rng, n):
    q = rng.uniform(-0.3, 0.3, n)
    qd = rng.uniform(-1.0, 1.0, n)
    return q, qd


def test_generated_terms_match_the_symbolic_expressions(model):
    rigid, kin = model
    gen = importlib.import_module(f"trailer_gym.trailer._generated.{codegen.module_name(rigid)}")
    S = kin.sym
    names = [name for name, _ in codegen.eom_outputs(kin)]
    assert tuple(names) == gen.EOM_TERMS_OUTPUTS
    symbols = list(S.q) + list(S.qd) + [S.v, S.a] + [z for w in WHEELS for z in S.road[w]] + [
        S.p[n] for n in KINEMATIC_PARAMS]
    reference = sp.lambdify(symbols, [e for _, e in codegen.eom_outputs(kin)], "numpy")
    rng = np.random.default_rng(1)
    for trial in range(20):
        p = random_params(rng)
        q, qd = _random_state(rng, len(S.q))
        v, a = rng.uniform(1, 40), rng.uniform(-5, 5)
        road = rng.uniform(-0.05, 0.1, 6)  # height, rate and slope under each wheel
        pk = [getattr(p, n) for n in KINEMATIC_PARAMS]
        want = reference(*q, *qd, v, a, *road, *pk)
        trig = [f(x) for x in q[:3] for f in (math.sin, math.cos)]
        got = gen.eom_terms(*trig, *qd, v, a, *road, *pk)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-8)


def test_simulator_rhs_matches_the_symbolic_model(model):
    """Full right-hand side: sympy M^-1 (Q - inertial) with eqs. (7)-(9) vs the numba kernel."""
    rigid, kin = model
    S = kin.sym
    Q = generalized_forces(kin, smooth=True)
    args = list(S.q) + list(S.qd) + [S.v, S.a] + [S.p[n] for n in KINEMATIC_PARAMS + FORCE_PARAMS]
    flat = {z: 0 for w in WHEELS for z in S.road[w]}  # flat road
    f_M = sp.lambdify(args, kin.mass_matrix, "numpy")
    f_r = sp.lambdify(args, (Q - kin.inertial).xreplace(flat), "numpy")
    rng = np.random.default_rng(2)
    checked_lift_off = False
    for trial in range(25):
        p = random_params(rng, rigid=rigid)
        q, qd = _random_state(rng, len(S.q))
        q *= 0.3 if trial % 2 else 1.0  # a mix of both wheels loaded and one wheel in the air
        v, a = rng.uniform(2, 40), rng.uniform(-5, 5)
        values = [getattr(p, n) for n in KINEMATIC_PARAMS + FORCE_PARAMS[:-1]] + [p.force_smoothing]
        qdd_ref = np.linalg.solve(np.array(f_M(*q, *qd, v, a, *values), dtype=float),
                                  np.array(f_r(*q, *qd, v, a, *values), dtype=float).ravel())
        x = np.zeros(10)
        x[:3], x[4:7] = q[:3], qd[:3]
        if not rigid:
            x[3], x[7] = q[3], qd[3]
        x[9] = v
        xdot, loads = core.rhs(x, a, p.to_array(), NO_OBSTACLE)
        n = len(S.q)
        np.testing.assert_allclose(xdot[0, 4:4 + n], qdd_ref, rtol=1e-8, atol=1e-8 * np.abs(qdd_ref).max())
        checked_lift_off |= bool(np.any(loads < 1e-3))
    assert checked_lift_off, "the sample should include a wheel off the ground"


def test_symbolic_linearization_equals_corrected_eqs_11_to_13():
    """Exact symbolic comparison with eqs. (11)-(13) as corrected in docs/model.md#corrections-to-the-printed-matrices."""
    kin = derive_kinematics(False)
    M, C, K = linear_mck(kin)
    P, v = kin.sym.p, kin.sym.v
    l, b, e, f, h, m, g, k, c, k1, c1 = (P[n] for n in "l b e f h m g k c k1 c1".split())
    Tx, Ty, Tz = P["theta_x"], P["theta_y"], P["theta_z"]
    s = P["B"] * P["C"] * P["D"] * m * g
    M_ref = sp.Matrix([[m * (e - l) ** 2 + Tz, 0, m * f * (l - e), m * (e - l)],
                       [0, m * f**2 + m * (e - l) ** 2 + Ty, 0, 0],
                       [m * f * (l - e), 0, m * f**2 + Tx, -m * f],
                       [m * (e - l), 0, -m * f, m]])
    C_ref = sp.Matrix([[s * l * (l - e) / v, 0, s * h * (e - l) / v, s * (e - l) / v],
                       [0, 2 * c * l**2, 0, 0],
                       [s * h * (e - l) / v, 0, (2 * b**2 * c * l * v + s * h**2 * (l - e)) / (l * v),
                        s * h * (l - e) / (l * v)],
                       [s * (e - l) / v, 0, s * h * (l - e) / (l * v), c1 + s * (l - e) / (l * v)]])
    K_ref = sp.Matrix([[s * (l - e), 0, m * g * (e - l), 0],
                       [0, 2 * l**2 * k - m * g * f, 0, 0],
                       [s * h * (e - l) / l, 0, 2 * b**2 * k - m * g * f, 0],
                       [s * (e - l) / l, 0, m * g * (l - e) / l, k1]])
    for got, want in ((M, M_ref), (C, C_ref), (K, K_ref)):
        assert sp.simplify(got - want) == sp.zeros(4, 4)
