"""Hopf points and the first Lyapunov coefficient: textbook systems with closed-form l1, then the trailer.

Closed forms (no value below is computed by the code under test):
- Hopf normal form x' = -w y + (a x - b y) r^2, y' = w x + (a y + b x) r^2: in complex form
  z' = i w z + (a + i b) z |z|^2 with |z| = r; with Kuznetsov's <q, q> = 1 the cycle coordinate is
  z / sqrt(2), so l1 = Re(c1) / w = 2 a / w.
- Any planar x' = -w y + f, y' = w x + g: Guckenheimer & Holmes (1983), eq. (3.4.11), gives the
  radial coefficient a (r' = a r^3); l1 = 2 a / w as above.
- x' = -y + s x z, y' = x, z' = -lam z + x^2 + y^2: the centre manifold is z = (x^2 + y^2) / lam
  exactly at second order (solved by hand), giving x' = -y + s x r^2 / lam, so a = s / (2 lam) and
  l1 = s / lam. It exercises the A^-1 B(q, conj q) centre-manifold term.
"""

import math

import numpy as np
import pytest

from trailer_gym import TrailerParams
from trailer_gym.trailer import analysis
from trailer_gym.trailer.hopf import lyapunov_coefficient


def _normal_form(w, a, b):
    def field(X):
        x, y = X[:, 0], X[:, 1]
        r2 = x * x + y * y
        return np.stack([-w * y + (a * x - b * y) * r2, w * x + (a * y + b * x) * r2], axis=1)
    return field


@pytest.mark.parametrize("a", [-0.7, 0.3])
def test_normal_form_both_signs(a):
    w = 1.3
    l1, err, omega, q, p = lyapunov_coefficient(_normal_form(w, a, 0.45), np.zeros(2))
    assert omega == pytest.approx(w, rel=1e-9)
    assert l1 == pytest.approx(2 * a / w, rel=1e-6)
    assert err < 1e-6 * abs(l1)
    assert np.vdot(q, q).real == pytest.approx(1.0) and np.vdot(p, q) == pytest.approx(1.0)


def test_planar_system_with_quadratic_terms_guckenheimer_holmes():
    w = 2.0
    a1, a2, a3, a4, a5 = 0.3, -0.7, 0.5, -0.4, 0.2
    b1, b2, b3, b4, b5 = -0.6, 0.25, 0.8, 0.1, -0.3

    def field(X):
        x, y = X[:, 0], X[:, 1]
        f = a1 * x**2 + a2 * x * y + a3 * y**2 + a4 * x**3 + a5 * x * y**2
        g = b1 * x**2 + b2 * x * y + b3 * y**2 + b4 * x**2 * y + b5 * y**3
        return np.stack([-w * y + f, w * x + g], axis=1)

    fxx, fxy, fyy, fxxx, fxyy = 2 * a1, a2, 2 * a3, 6 * a4, 2 * a5
    gxx, gxy, gyy, gxxy, gyyy = 2 * b1, b2, 2 * b3, 2 * b4, 6 * b5
    a = (fxxx + fxyy + gxxy + gyyy) / 16 + (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / (16 * w)
    l1 = lyapunov_coefficient(field, np.zeros(2))[0]
    assert l1 == pytest.approx(2 * a / w, rel=1e-6)


@pytest.mark.parametrize("s", [1.0, -1.0])
def test_three_dimensional_centre_manifold(s):
    lam = 0.8

    def field(X):
        x, y, z = X.T
        return np.stack([-y + s * x * z, x, -lam * z + x * x + y * y], axis=1)

    l1 = lyapunov_coefficient(field, np.zeros(3))[0]
    assert l1 == pytest.approx(s / lam, rel=1e-6)
    # without the z response fed back the reduced field has no cubic term at all: l1 = 0
    assert abs(lyapunov_coefficient(field, np.zeros(3), drop=(2,))[0]) < 1e-9


def test_vector_field_is_the_generated_linearisation(params):
    """The nonlinear kernel's finite-difference Jacobian at the rectilinear motion equals eqs. (10)-(13)."""
    v = 20.0
    field = analysis.smooth_vector_field(params, v)
    assert np.abs(field(np.zeros((1, 8)))).max() < 1e-12  # x = 0 is an exact equilibrium (paper §3)
    A = analysis.state_matrix(*analysis.linearize(params, v))
    h = 1e-6
    J = np.column_stack([(field(h * e[None]) - field(-h * e[None]))[0] / (2 * h) for e in np.eye(8)])
    assert np.abs(J - A).max() < 1e-6 * np.abs(A).max()


def test_hopf_points_of_the_default_trailer(params):
    """Fig. 5b: the window 10-26 m/s; the pair enters at 10 (d Re/dv > 0) and leaves at 26."""
    points = analysis.hopf_points(params, 1.0, 60.0)
    assert [round(h.v, 2) for h in points] == [10.0, 26.0]  # paper Fig. 5b (the inertias are calibrated to it)
    lo, hi = points
    assert lo.dre_dv > 0 > hi.dre_dv and lo.converged and hi.converged
    for hp in points:
        root = analysis.rightmost_root(params, hp.v)
        assert abs(root.real) < 1e-8 and hp.omega == pytest.approx(abs(root.imag), rel=1e-9)
        dv = 1e-3  # crossing speed against a plain difference of the rightmost root
        slope = (analysis.rightmost_root(params, hp.v + dv).real - analysis.rightmost_root(params, hp.v - dv).real) / (2 * dv)
        assert hp.dre_dv == pytest.approx(slope, rel=1e-4)
        assert hp.period == pytest.approx(2 * math.pi / hp.omega)


def test_l1_of_the_default_and_fig7a_trailers_is_negative_and_step_independent(params):
    for p in (params, params.replace(k=75000.0)):
        for hp in analysis.hopf_points(p, 1.0, 60.0):
            c = analysis.criticality(p, hp.v)
            assert c.l1 < 0 and not c.subcritical
            assert c.l1_error < 1e-5 * abs(c.l1)
            assert analysis.first_lyapunov_coefficient(p, hp.v, h=3e-3) == pytest.approx(c.l1, rel=1e-5)
            assert c.dre_dv == pytest.approx(hp.dre_dv, rel=1e-9)


def test_pitch_feedback_sets_the_sense_for_a_high_centre_of_mass():
    """The pitch mode is linearly decoupled (eq. 13); its nonlinear response to the snaking cycle makes
    l1 more negative. For e = 0, f = 1.5 m it flips the sense: without it the Hopf point would be subcritical."""
    p = TrailerParams(e=0.0, f=1.5)
    hp = analysis.hopf_points(p, 1.0, 60.0)[0]
    c = analysis.criticality(p, hp.v)
    assert c.l1 < 0 < c.l1_without_pitch


def test_a_subcritical_trailer_exists():
    """Low, rear-loaded centre of mass (f = 0.25 m, e = -0.5 m): the Hopf point near 4.5 m/s is subcritical."""
    p = TrailerParams(e=-0.5, f=0.25)
    (hp,) = analysis.hopf_points(p, 1.0, 60.0)
    assert 4.0 < hp.v < 5.0
    c = analysis.criticality(p, hp.v)
    assert c.subcritical and c.l1_error < 1e-4 * c.l1


def test_bad_inputs(params):
    with pytest.raises(ValueError, match="k1"):
        analysis.hopf_points(params.replace(k1=math.inf), 1.0, 60.0)
    with pytest.raises(ValueError, match="v_min"):
        analysis.hopf_points(params, 30.0, 20.0)
    with pytest.raises(ValueError, match="resolution"):
        analysis.hopf_points(params, 1.0, 60.0, resolution=-1.0)
    with pytest.raises(ValueError, match="max_iter"):
        analysis.hopf_points(params, 1.0, 60.0, max_iter=0)
    with pytest.raises(ValueError, match="not a Hopf point"):
        analysis.first_lyapunov_coefficient(params, 18.0)
    with pytest.raises(ValueError, match="v must be"):
        analysis.smooth_vector_field(params, -1.0)
    with pytest.raises(ValueError, match="drop"):
        lyapunov_coefficient(_normal_form(1.0, -1.0, 0.0), np.zeros(2), drop=(5,))
    with pytest.raises(ValueError, match="h must be"):
        lyapunov_coefficient(_normal_form(1.0, -1.0, 0.0), np.zeros(2), h=1.0)
