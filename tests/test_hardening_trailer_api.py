"""Bad input to the trailer's Python API (simulate, analysis, sweeps, Obstacle, SpeedProfile) is refused where
it enters, naming the argument and its range; NumPy scalars pass where Python numbers do."""

import math

import numpy as np
import pytest

from trailer_gym import Obstacle, SpeedProfile, TrailerParams, initial_state, simulate, simulate_batch
from trailer_gym.trailer import analysis, sweeps
from trailer_gym.trailer.hopf import lyapunov_coefficient, smooth_vector_field
from trailer_gym.trailer.params import MAX_SPEED
from trailer_gym.trailer.simulation import MAX_ANGLE_LIMIT, MAX_RECORDS, MAX_STEPS

P = TrailerParams()
NAN = math.nan
FIELD = smooth_vector_field(P, 10.0)

BAD = [  # (id, call, exception, regex the message must match)
    # item 1: the step count t_end / dt and the recorded samples are capped
    ("steps dt=1e-9", lambda: simulate(P, 1.0, dt=1e-9), ValueError, r"t_end / dt must be <= MAX_STEPS = 1e\+07"),
    ("steps t_end=1e7", lambda: simulate(P, 1e7, record_every=10**9),
     ValueError, r"t_end = 10000000.0 s / dt = 0.001 s = 1e\+10 steps"),
    ("steps t_end=1e9", lambda: simulate(P, 1e9), ValueError, r"t_end / dt must be <= MAX_STEPS"),
    ("steps dt=1e-300", lambda: simulate(P, 1.0, dt=1e-300), ValueError, r"t_end / dt must be <= MAX_STEPS"),
    ("steps batch", lambda: simulate_batch([P, P], 1e5, dt=1e-3), ValueError, r"t_end / dt must be <= MAX_STEPS"),
    ("records batch", lambda: simulate_batch(P, 1000.0, n=200), ValueError,
     r"record_every: 200 run\(s\) x 100001 records .* exceed MAX_RECORDS = 1e\+07 .* record_every >= 21"),
    # item 5: the angle limits stop at pi/2
    ("roll_limit pi", lambda: simulate(P, 0.01, roll_limit=math.pi),
     ValueError, r"roll_limit must be .* \(0.0, 1.5708\]"),
    ("pitch_limit 2", lambda: simulate(P, 0.01, pitch_limit=2.0),
     ValueError, r"pitch_limit must be .* \(0.0, 1.5708\]"),
    ("yaw_limit pi", lambda: simulate(P, 0.01, yaw_limit=math.pi), ValueError, r"yaw_limit must be .* \(0.0, 1.5708\]"),
    ("roll_limit str", lambda: simulate(P, 0.01, roll_limit="1"), TypeError, r"roll_limit must be a finite number"),
    # item 9: speeds up to MAX_SPEED = 100 m/s
    ("speed 1e8", lambda: simulate(P, 0.5, speed=1e8, obstacle=Obstacle(0.2, distance=1.0)), ValueError,
     r"speed must be a finite number in \(0.0, 100.0\] m/s"),
    ("speed profile v0", lambda: simulate(P, 0.1, speed=SpeedProfile(150.0)), ValueError,
     r"speed \(SpeedProfile.v0\) must be a finite number in \(0.0, 100.0\]"),
    ("speed x0", lambda: simulate(P, 0.1, x0=initial_state(150.0)), ValueError,
     r"x0's speed entry \(x0\[9\], v\) must be <= MAX_SPEED = 100.0 m/s"),
    ("speed x0 batch", lambda: simulate_batch(P, 0.1, x0=np.stack([initial_state(20.0), initial_state(1e6)])),
     ValueError, r"x0's speed entry .* <= MAX_SPEED"),
    ("speed reached", lambda: simulate(P, 5.0, speed=SpeedProfile(95.0, 2.0)), ValueError,
     r"speed: the SpeedProfile \(v0 = 95.0 m/s\) reaches 105 m/s by t_end = 5 s, above MAX_SPEED"),
    ("speed reached callable", lambda: simulate(P, 5.0, speed=SpeedProfile(95.0, lambda t: 2.0)), ValueError,
     r"speed: the SpeedProfile .* reaches 105 m/s"),
    # item 16: SpeedProfile's kinds
    ("accel str", lambda: SpeedProfile(20.0, "1"), TypeError, r"SpeedProfile.acceleration must be a real number"),
    ("accel bool", lambda: SpeedProfile(20.0, True), TypeError, r"SpeedProfile.acceleration must be a real number"),
    ("accel None", lambda: SpeedProfile(20.0, None), TypeError, r"SpeedProfile.acceleration must be a real number"),
    ("v0 str", lambda: SpeedProfile("20"), TypeError, r"SpeedProfile.v0 must be a real number"),
    ("accel returns str", lambda: simulate(P, 0.01, speed=SpeedProfile(20.0, lambda t: "x")), TypeError,
     r"speed \(SpeedProfile.acceleration\(0\)\) must be a real number"),
    ("accel returns None", lambda: simulate(P, 0.01, speed=SpeedProfile(20.0, lambda t: None if t > 0.004 else 0.0)),
     TypeError, r"speed \(SpeedProfile.acceleration\(0.005\)\) must be a real number"),
    # item 17: the batch size n
    ("n float", lambda: simulate_batch(P, 0.01, n=2.5), TypeError, r"n must be an integer >= 1, got 2.5"),
    ("n str", lambda: simulate_batch(P, 0.01, n="3"), TypeError, r"n must be an integer >= 1, got '3'"),
    ("n bool", lambda: simulate_batch(P, 0.01, n=True), TypeError, r"n must be an integer >= 1, got True"),
    ("n zero", lambda: simulate_batch(P, 0.01, n=0), ValueError, r"n must be an integer >= 1, got 0"),
    ("params str batch", lambda: simulate_batch("abc", 0.01), TypeError, r"params must be a TrailerParams"),
    # item 15: Obstacle's fields by name
    ("obstacle str", lambda: Obstacle("0.1"), TypeError, r"Obstacle.diameter must be a finite number in \(0.0, 0.6\)"),
    ("obstacle None", lambda: Obstacle(None), TypeError, r"Obstacle.diameter must be a finite number"),
    ("obstacle bool", lambda: Obstacle(True, tyre_radius=1.0), TypeError, r"Obstacle.diameter must be a finite number"),
    ("obstacle distance str", lambda: Obstacle(0.1, distance="5"), TypeError, r"Obstacle.distance must be a finite"),
    ("obstacle side list", lambda: Obstacle(0.1, side=["left"]), TypeError, r"Obstacle.side must be one of"),
    ("obstacle tyre huge", lambda: Obstacle(0.1, tyre_radius=1e300), ValueError,
     r"Obstacle.tyre_radius must be a finite number in \(0.0, 10.0\] m"),
    # items 3, 4, 14, 19, 20: hopf_points
    ("hopf grid", lambda: analysis.hopf_points(P, 1, 60, resolution=1e-9), ValueError,
     r"resolution must be >= \(v_max - v_min\) / 1e\+06 = 5.9e-05 m/s"),
    ("hopf xtol nan", lambda: analysis.hopf_points(P, 5, 30, xtol=NAN), ValueError,
     r"xtol must be a finite number in \[3e-13, 0.25\] m/s"),
    ("hopf xtol 0", lambda: analysis.hopf_points(P, 5, 30, xtol=0.0), ValueError, r"xtol must be a finite number in"),
    ("hopf xtol coarse", lambda: analysis.hopf_points(P, 5, 30, xtol=1.0), ValueError, r"xtol .* got 1.0"),
    ("hopf xtol str", lambda: analysis.hopf_points(P, 5, 30, xtol="1e-6"), TypeError, r"xtol must be a finite number"),
    ("hopf max_iter bool", lambda: analysis.hopf_points(P, 5, 30, max_iter=True), TypeError,
     r"max_iter must be an integer >= 1"),
    ("hopf v_min str", lambda: analysis.hopf_points(P, "5", 30),
     TypeError, r"v_min must be a finite number in \(0.0, 100.0\)"),
    ("hopf v_min bool", lambda: analysis.hopf_points(P, True, 30), TypeError, r"v_min must be a finite number"),
    ("hopf v_min None", lambda: analysis.hopf_points(P, None, 30), TypeError, r"v_min must be a finite number"),
    ("hopf v_max huge", lambda: analysis.hopf_points(P, 5, 1e300), ValueError, r"v_max must be .* \(5.0, 100.0\]"),
    ("hopf resolution str", lambda: analysis.hopf_points(P, 5, 30, resolution="0.1"), TypeError,
     r"resolution must be a finite number"),
    ("hopf params str", lambda: analysis.hopf_points("P", 5, 30), TypeError, r"params must be a TrailerParams"),
    # item 19: the other analysis functions check params
    ("linearize params", lambda: analysis.linearize("P", 10.0), TypeError, r"params must be a TrailerParams"),
    ("unstable params", lambda: analysis.unstable_speed_range("P"), TypeError, r"params must be a TrailerParams"),
    ("rk4 params", lambda: analysis.rk4_stable_dt("P", 10.0), TypeError, r"params must be a TrailerParams"),
    ("rk4 params list", lambda: analysis.rk4_stable_dt([P], 10.0), TypeError, r"params must be a TrailerParams"),
    ("critical params", lambda: analysis.critical_stiffnesses("P"), TypeError, r"params must be a TrailerParams"),
    ("critical numeric params", lambda: analysis.critical_stiffnesses_numeric("P"), TypeError, r"params must be a"),
    ("criticality params", lambda: analysis.criticality("P", 10.0), TypeError, r"params must be a TrailerParams"),
    # item 20: unstable_speed_range, lyapunov_coefficient, periodic_orbits
    ("unstable huge", lambda: analysis.unstable_speed_range(P, 1, 1e300, 1e299), ValueError,
     r"v_max must be a finite number in \(1.0, 100.0\]"),
    ("lyapunov nan", lambda: lyapunov_coefficient(FIELD, np.full(8, NAN)), ValueError,
     r"x0 must be a finite 1-D array .* non-finite"),
    ("lyapunov shape", lambda: lyapunov_coefficient(FIELD, np.zeros(3)), ValueError,
     r"x0 \(shape \(3,\)\) is not a state of field"),
    ("lyapunov str", lambda: lyapunov_coefficient(FIELD, "ab"), TypeError, r"x0 must be a finite 1-D array"),
    ("lyapunov field", lambda: lyapunov_coefficient("F", np.zeros(8)), TypeError, r"field must be a callable"),
    ("lyapunov h str", lambda: lyapunov_coefficient(FIELD, np.zeros(8), h="1"),
     TypeError, r"h must be a finite number"),
    ("orbits v_bounds str", lambda: analysis.periodic_orbits(P, 10.0, 20.0, v_bounds="ab"), TypeError,
     r"v_bounds must be None or a pair \(lo, hi\)"),
    ("orbits v_bounds 3", lambda: analysis.periodic_orbits(P, 10.0, 20.0, v_bounds=(1, 2, 3)), TypeError,
     r"v_bounds must be None or a pair"),
    ("orbits v_bounds order", lambda: analysis.periodic_orbits(P, 10.0, 20.0, v_bounds=(5, 1)), ValueError,
     r"v_bounds\[1\] must be a finite number > 5.0"),
    ("orbits liftoff str", lambda: analysis.periodic_orbits(P, 10.0, 20.0, stop_at_liftoff="no"), TypeError,
     r"stop_at_liftoff must be a bool"),
    ("orbits ds str", lambda: analysis.periodic_orbits(P, 10.0, 20.0, ds="0.1"),
     TypeError, r"ds must be a finite number"),
    ("orbits max_steps float", lambda: analysis.periodic_orbits(P, 10.0, 20.0, max_steps=2.0), TypeError,
     r"max_steps must be an integer >= 1"),
    # item 24: sweeps check their arguments before any chunk runs
    ("chart window 0", lambda: sweeps.nonlinear_chart(P, "v", [20.0], "k", [6e4], t_settle=0.5, window=0.0),
     ValueError, r"window must be a finite number in \(0.0, 0.5\] s"),
    ("chart window nan", lambda: sweeps.nonlinear_chart(P, "v", [20.0], "k", [6e4], t_settle=0.5, window=NAN),
     ValueError, r"window must be a finite number in \(0.0, 0.5\] s"),
    ("chart empty axis", lambda: sweeps.nonlinear_chart(P, "v", [], "k", [6e4], t_settle=0.5, window=0.1),
     ValueError, r"xs \(v\) must be a non-empty 1-D sequence"),
    ("chart speed axis", lambda: sweeps.nonlinear_chart(P, "v", [200.0], "k", [6e4], t_settle=0.5, window=0.1),
     ValueError, r"xs \(v\) \(each value\) must be a finite number in \(0.0, 100.0\]"),
    ("chart same axes", lambda: sweeps.nonlinear_chart(P, "k", [1e4], "k", [6e4]), ValueError,
     r"x_name and y_name must differ"),
    ("chart t_settle steps", lambda: sweeps.nonlinear_chart(P, "v", [20.0], "k", [6e4], t_settle=1e6), ValueError,
     r"t_settle / dt must be <= MAX_STEPS"),
    ("chart records", lambda: sweeps.nonlinear_chart(P, "v", np.linspace(5, 30, 30), "k", np.linspace(3e4, 8e4, 30),
                                                     t_settle=150.0, chunk_size=1000), ValueError,
     r"chunk_size: 900 runs per call x 15001 records exceed MAX_RECORDS"),
    ("stability no speeds", lambda: sweeps.stability_chart(P, [1.0], [1.0], []), ValueError,
     r"speeds must be a non-empty 1-D sequence"),
    ("stability e", lambda: sweeps.stability_chart(P, [1.0, 5.0], [1.0], [10.0]),
     ValueError, r"TrailerParams.e must be"),
    ("criticality v_max", lambda: sweeps.criticality_chart(P, [1.0], [1.0], 1.0, 1e300, 1.0), ValueError,
     r"v_max must be"),
    ("fresh window", lambda: sweeps.fresh_starts(P, [10.0], [1.0], 0.5, 0.0, 1e-3), ValueError, r"window must be"),
    ("sweeps seed str", lambda: sweeps.bifurcation_sweeps(P, [10.0], 0.5, 0.1, 1e-3, "a", 20.0), TypeError,
     r"seed_deg must be a finite number in \(-90.0, 90.0\)"),
]


@pytest.mark.parametrize("call, exc, words", [row[1:] for row in BAD], ids=[row[0] for row in BAD])
def test_bad_input_is_refused_naming_the_argument_and_its_range(call, exc, words):
    with pytest.raises(exc, match=words):
        call()


def test_the_caps_cover_the_documented_uses():
    """The figures' longest runs (150 s at 2 ms in chunks of 64, recorded every 10 ms) stay inside the caps."""
    assert 150.0 / 2e-3 <= MAX_STEPS and 64 * (1 + 150.0 / 0.01) <= MAX_RECORDS
    assert MAX_ANGLE_LIMIT == math.pi / 2 and MAX_SPEED == 100.0


ACCEPTED = [  # (id, call): edge values and NumPy scalars that must work
    ("limits at pi/2",
     lambda: simulate(P, 0.01, roll_limit=math.pi / 2, pitch_limit=math.pi / 2, yaw_limit=math.pi / 2)),
    ("speed at MAX_SPEED", lambda: simulate(P, 0.01, speed=MAX_SPEED)),
    ("numpy speed", lambda: simulate(P, 0.01, speed=np.float32(20.0), dt=np.float64(1e-3))),
    ("numpy n", lambda: simulate_batch(P, 0.01, n=np.int64(1))),
    ("numpy obstacle", lambda: Obstacle(np.float32(0.1), distance=np.int64(3), tyre_radius=np.float64(0.3))),
    ("numpy profile", lambda: simulate(P, 0.01, speed=SpeedProfile(np.float32(20.0), np.int64(-1)))),
    ("hopf numpy max_iter", lambda: analysis.hopf_points(P, 5, 30, max_iter=np.int64(50))),
    ("criticality numpy h", lambda: analysis.criticality(P, analysis.hopf_points(P, 5, 15)[0].v, h=np.float32(4e-3))),
]


@pytest.mark.parametrize("call", [row[1] for row in ACCEPTED], ids=[row[0] for row in ACCEPTED])
def test_edge_values_and_numpy_scalars_are_accepted(call):
    call()


def test_record_every_beyond_the_run_records_its_start_and_end():
    """(item 18) record_every = 10**30 raised OverflowError in the kernel; it records what n_steps would."""
    huge, exact = simulate(P, 0.1, record_every=10**30), simulate(P, 0.1, record_every=100)
    assert huge.ok and np.array_equal(huge.t, exact.t) and np.array_equal(huge.q, exact.q) and len(huge.t) == 2


@pytest.mark.parametrize("kw, converged", [(dict(xtol=0.1), True), (dict(max_iter=5), False),
                                           (dict(max_iter=10), False), (dict(xtol=0.1, max_iter=np.int64(1)), False)])
def test_hopf_points_returns_unconverged_points_flagged(kw, converged):
    """(item 4) a loose xtol or a short max_iter returned [] (the points were dropped as not on the axis)."""
    points = analysis.hopf_points(P, 5, 30, **kw)
    assert [round(p.v) for p in points] == [10, 26]  # the calibrated window of Fig. 5b (docs/model.md)
    assert all(p.converged is converged for p in points)
    assert all(abs(p.v - ref.v) <= 0.25 / 2 for p, ref in zip(points, analysis.hopf_points(P, 5, 30)))
