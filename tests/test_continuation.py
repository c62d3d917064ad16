"""Limit-cycle continuation against brute force and against the Hopf normal form.

Brute force runs the compiled RK4 kernel directly with dt = 2 ms (the shooting map uses 2.5 ms,
so the two discretisations differ) from starts well off the continued cycle.
"""

import math

import numpy as np
import pytest

from trailer_gym import TrailerParams
from trailer_gym.trailer import analysis
from trailer_gym.trailer import kernel as kernel
from trailer_gym.trailer.road import NO_OBSTACLE

FIG7A = TrailerParams(k=75000.0)  # the seed paper's Fig. 7a trailer: supercritical lower edge near 7.7 m/s
SUBCRITICAL = TrailerParams(e=-0.5, f=0.25)  # low, rear-loaded centre of mass: subcritical near 4.45 m/s


@pytest.fixture(scope="module")
def fig7a_branch():
    return analysis.periodic_orbits(FIG7A, 7.7, 20.0)


@pytest.fixture(scope="module")
def subcritical_branch():
    return analysis.periodic_orbits(SUBCRITICAL, 4.45, 10.0, max_steps=8)


def _run(params, states, v, t_end, dt=2e-3, t_record=3.0):
    """Max |phi| over the last t_record seconds of brute-force runs from the given 8-state starts."""
    x = np.zeros((len(states), kernel.N_STATE))
    x[:, :8], x[:, 9] = states, v
    rows = params.to_array()
    x, _, status, _ = kernel.step(x, 0.0, rows, NO_OBSTACLE, dt, int(round((t_end - t_record) / dt)))
    amp = np.zeros(len(states))
    for _ in range(int(round(t_record / dt))):
        x, _, s, _ = kernel.step(x, 0.0, rows, NO_OBSTACLE, dt, 1)
        status = np.maximum(status, s)
        amp = np.maximum(amp, np.abs(x[:, 2]))
    return np.degrees(amp), status


def test_supercritical_branch_is_stable_and_born_at_the_hopf_point(fig7a_branch):
    b = fig7a_branch
    assert b.hopf.l1 < 0 and b.hopf.v == pytest.approx(7.7147, abs=1e-3)
    assert len(b.points) >= 8 and all(p.stable for p in b.points)
    assert np.all(np.diff(b.v) > 0)  # cycles on the linearly unstable side, v > v_H
    assert b.points[0].period == pytest.approx(2 * math.pi / b.hopf.omega, rel=1e-3)
    for p in b.points:
        assert np.min(np.abs(p.multipliers - 1.0)) < 1e-4  # the trivial multiplier of an autonomous cycle
    lift = b.first("liftoff")
    assert lift is not None and "lift-off" in b.stop_reason
    assert b.points[-1].min_wheel_load < 0.01 * FIG7A.static_wheel_load < b.points[-2].min_wheel_load


def test_supercritical_amplitude_matches_brute_force_attractors(fig7a_branch):
    """Starts at 0.6 x and 1.4 x the cycle both settle within 1 % of the continued amplitude (300 s)."""
    picked = [p for p in fig7a_branch.points if 8.0 < p.v < 8.4][:2]
    assert picked
    for p in picked:
        amp, status = _run(FIG7A, np.stack([0.6 * p.x0, 1.4 * p.x0]), p.v, 300.0)
        assert np.all(status == 0)
        assert amp == pytest.approx([p.roll_amplitude_deg] * 2, rel=0.01)
        assert amp[0] < p.roll_amplitude_deg < amp[1] or np.allclose(amp, p.roll_amplitude_deg, rtol=1e-3)


@pytest.mark.parametrize("which", ["fig7a", "subcritical"])
def test_l1_predicts_the_sqrt_growth_of_the_branch(which, fig7a_branch, subcritical_branch):
    """Near onset the continued roll amplitude follows 2 |q_phi| sqrt(-Re lambda' (v - v_H) / (omega l1))."""
    b = fig7a_branch if which == "fig7a" else subcritical_branch
    first = b.points[0]
    assert 0.25 < first.roll_amplitude_deg < 0.35
    ratios = [p.amplitude[2] / b.hopf.amplitude(p.v)[2] for p in b.points[:3]]
    assert ratios[0] == pytest.approx(1.0, abs=2e-3)
    assert all(abs(r - 1) < 0.01 for r in ratios)


def test_subcritical_branch_is_unstable_and_lies_on_the_stable_side(subcritical_branch):
    b = subcritical_branch
    assert b.hopf.l1 > 0 and b.hopf.dre_dv > 0
    assert all(not p.stable for p in b.points)
    assert all(p.v < b.hopf.v for p in b.points)  # below v_H, where the rectilinear motion is stable
    assert analysis.rightmost_root(SUBCRITICAL, b.points[-1].v).real < 0


def test_subcritical_cycle_separates_decay_from_growth(subcritical_branch):
    """Brute-force confirmation of the unstable branch: 10 % inside the cycle decays, 10 % outside grows."""
    p = next(p for p in subcritical_branch.points if p.roll_amplitude_deg > 2.0)
    amp, status = _run(SUBCRITICAL, np.stack([0.9 * p.x0, 1.1 * p.x0]), p.v, 25.0, t_record=p.period)
    inside, outside = amp
    assert status[0] == 0 and inside < 0.5 * p.roll_amplitude_deg
    assert status[1] != 0 or outside > 1.5 * p.roll_amplitude_deg


def test_bad_inputs():
    with pytest.raises(ValueError, match="no Hopf point"):
        analysis.periodic_orbits(FIG7A, 20.0, 30.0)
    with pytest.raises(ValueError, match="v_stop"):
        analysis.periodic_orbits(FIG7A, 7.7, -1.0)
    with pytest.raises(ValueError, match="ds must be"):
        analysis.periodic_orbits(FIG7A, 7.7, 20.0, ds=0.0)
    with pytest.raises(ValueError, match="max_steps"):
        analysis.periodic_orbits(FIG7A, 7.7, 20.0, max_steps=0)
    with pytest.raises(ValueError, match="steps_per_period"):
        analysis.periodic_orbits(FIG7A, 7.7, 20.0, steps_per_period=5)
    with pytest.raises(ValueError, match="k1"):
        analysis.periodic_orbits(FIG7A.replace(k1=math.inf), 7.7, 20.0)


@pytest.mark.slow
def test_smoothing_width_past_liftoff_changes_little():
    """Past the first lift-off the model is smooth only through eps (eq. 9): halving eps (1 -> 0.5 mm)
    moves the lift-off speed by < 0.01 m/s and the rocking amplitude 1.3 m/s further by < 0.1 %.
    A fine step (T / 2300 ~ 0.5 ms) resolves the tanh transitions; at 2.5 ms the branch turns ragged."""
    branches = [analysis.periodic_orbits(FIG7A.replace(eps=eps), 7.7, 11.1, stop_at_liftoff=False, ds_max=0.5,
                                         steps_per_period=2300) for eps in (1e-3, 5e-4)]
    lifts = [b.first("liftoff") for b in branches]
    assert all(lift is not None for lift in lifts)
    assert lifts[0].v == pytest.approx(lifts[1].v, abs=0.01)
    assert 9.0 < lifts[0].v < 11.0
    ends = [b.points[-1] for b in branches]
    assert all(e.v >= 11.1 and e.min_wheel_load < 0.01 * FIG7A.static_wheel_load for e in ends)
    amp_half = np.interp(ends[0].v, branches[1].v, branches[1].roll_amplitude_deg)
    assert amp_half == pytest.approx(ends[0].roll_amplitude_deg, rel=1e-3)
