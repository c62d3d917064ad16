"""Linear stability analysis against the paper (eqs. 11-18, Fig. 5) and the reference values of docs/model.md#reference-values."""

import math

import numpy as np
import pytest

from conftest import random_params
from trailer_gym import TrailerParams
from trailer_gym.trailer import analysis
from trailer_gym.trailer import kernel as core
from trailer_gym.trailer.road import NO_OBSTACLE


def corrected_paper_matrices(p: TrailerParams, v: float):
    """Eqs. (11)-(13) typed from the paper, with the three corrections of docs/model.md#corrections-to-the-printed-matrices."""
    l, b, e, f, h, m, g, k, c, k1, c1 = p.l, p.b, p.e, p.f, p.h, p.m, p.g, p.k, p.c, p.k1, p.c1
    Tx, Ty, Tz = p.theta_x, p.theta_y, p.theta_z
    s = p.B * p.C * p.D * m * g
    M = np.array([
        [m * (e - l) ** 2 + Tz, 0, m * f * (l - e), m * (e - l)],
        [0, m * f**2 + m * (e - l) ** 2 + Ty, 0, 0],
        [m * f * (l - e), 0, m * f**2 + Tx, -m * f],
        [m * (e - l), 0, -m * f, m],
    ])
    C = np.array([
        [s * l * (l - e) / v, 0, s * h * (e - l) / v, s * (e - l) / v],
        [0, 2 * c * l**2, 0, 0],
        [s * h * (e - l) / v, 0, (2 * b**2 * c * l * v + s * h**2 * (l - e)) / (l * v), s * h * (l - e) / (l * v)],
        [s * (e - l) / v, 0, s * h * (l - e) / (l * v), c1 + s * (l - e) / (l * v)],  # C34, C44 corrected
    ])
    K = np.array([
        [s * (l - e), 0, m * g * (e - l), 0],
        [0, 2 * l**2 * k - m * g * f, 0, 0],
        [s * h * (e - l) / l, 0, 2 * b**2 * k - m * g * f, 0],
        [s * (e - l) / l, 0, m * g * (l - e) / l, k1],  # K41 corrected
    ])
    return M, C, K


@pytest.mark.parametrize("seed", range(6))
def test_linearize_matches_corrected_paper_matrices(seed):
    rng = np.random.default_rng(seed)
    rigid = seed % 2 == 1
    p = random_params(rng, rigid=rigid)
    v = rng.uniform(3, 40)
    expected = corrected_paper_matrices(p.replace(k1=1.0) if rigid else p, v)
    n = 3 if rigid else 4
    for got, want, name in zip(analysis.linearize(p, v), expected, "MCK"):
        assert got.shape == (n, n)
        np.testing.assert_allclose(got, want[:n, :n], rtol=1e-10, atol=1e-9 * np.abs(want).max(), err_msg=name)


def test_printed_matrices_are_defective(params):
    """Used literally, the printed C and K give a spurious real unstable root (docs/model.md#corrections-to-the-printed-matrices)."""
    M, C, K = corrected_paper_matrices(params, 20.0)
    l, e, h, s = params.l, params.e, params.h, params.B * params.C * params.D * params.m * params.g
    C[2, 3] = C[3, 2] = s * h * (e - l) / (l * 20.0)
    C[3, 3] = (params.c1 * l * 20.0 + s * h**2 * (l - e)) / (l * 20.0)
    K[3, 0] = s * h * (e - l) / l
    roots = np.linalg.eigvals(analysis.state_matrix(M, C, K))
    worst = roots[np.argmax(roots.real)]
    assert worst.real > 10 and abs(worst.imag) < 1e-6
    assert analysis.rightmost_root(params, 20.0).real < 0.1


@pytest.mark.parametrize("rigid", [False, True])
def test_finite_difference_jacobian_of_rhs_matches_linearization(params, rigid):
    p = params.replace(k1=math.inf, k=75000.0) if rigid else params
    v = 17.0
    M, C, K = analysis.linearize(p, v)
    A = analysis.state_matrix(M, C, K)
    coords = [0, 1, 2] if rigid else [0, 1, 2, 3]
    idx = coords + [4 + i for i in coords]  # rows of x = [q, q_d, s, v] that form [q, q_d]
    x0 = np.zeros(10)
    x0[9] = v
    J = np.empty((len(idx), len(idx)))
    for col, i in enumerate(idx):
        h = 1e-6
        xp, xm = x0.copy(), x0.copy()
        xp[i] += h
        xm[i] -= h
        fp, _ = core.rhs(xp, 0.0, p.to_array(), NO_OBSTACLE)
        fm, _ = core.rhs(xm, 0.0, p.to_array(), NO_OBSTACLE)
        J[:, col] = (fp[0, idx] - fm[0, idx]) / (2 * h)
    np.testing.assert_allclose(J, A, rtol=1e-5, atol=1e-5 * np.abs(A).max())


def test_critical_stiffness_reference_values(params):
    k_cr, k_cr1, k_cr2 = analysis.critical_stiffnesses(params)
    assert k_cr == pytest.approx(1635.0, rel=1e-12)
    assert k_cr1 == pytest.approx(30656.25, rel=1e-12)
    k2_ref = analysis.critical_stiffnesses(params.replace(theta_x=1754.0, theta_z=2971.0))[2]
    assert k2_ref == pytest.approx(114746, abs=5)  # docs/model.md#reference-values


@pytest.mark.parametrize("seed,v", [(0, 7.0), (1, 20.0), (3, 35.0)])
def test_critical_stiffnesses_from_roots_match_closed_forms(seed, v):
    p = TrailerParams() if seed == 0 else random_params(np.random.default_rng(seed))
    closed = analysis.critical_stiffnesses(p)
    assert closed[2] > closed[1]  # root counting finds k_cr2 only above k_cr1 (about 4 in 5 random trailers)
    numeric = analysis.critical_stiffnesses_numeric(p, v)
    np.testing.assert_allclose(numeric, closed, rtol=1e-6)


def test_a_dynamic_loss_below_the_static_one_is_named():
    p = random_params(np.random.default_rng(2))  # k_cr2 < k_cr1
    assert analysis.critical_stiffnesses(p)[2] < analysis.critical_stiffnesses(p)[1]
    with pytest.raises(ValueError, match="below the static one"):
        analysis.critical_stiffnesses_numeric(p, 20.0)


def test_unstable_speed_window_of_fig5b(params):
    windows = analysis.unstable_speed_range(params)
    assert len(windows) == 1
    lo, hi = windows[0]
    assert lo == pytest.approx(10.0, abs=0.2) and hi == pytest.approx(26.0, abs=0.2)
    assert analysis.rightmost_root(params, 0.5 * (lo + hi)).real > 0
    assert analysis.rightmost_root(params, lo - 0.5).real < 0 < analysis.rightmost_root(params, lo + 0.5).real


def test_rigid_hitch_removes_the_speed_window(params):
    rigid = params.replace(k1=math.inf, k=75000.0)
    assert analysis.rightmost_root(rigid, 20.0).real == pytest.approx(-0.48, abs=0.02)  # docs/model.md#reference-values
    assert analysis.unstable_speed_range(rigid) == []
    # ... and small suspension damping brings the dynamic (rocking) instability back
    assert analysis.rightmost_root(rigid.replace(c=100.0), 20.0).real > 0


def test_calibration_reproduces_the_default_inertias(params):
    from trailer_gym.trailer.calibration import calibrate

    result = calibrate()
    for name, value in result.items():
        assert getattr(params, name) == pytest.approx(value, abs=0.06), name


def test_linearize_rejects_bad_speed(params):
    with pytest.raises(ValueError, match="v must be"):
        analysis.linearize(params, 0.0)
