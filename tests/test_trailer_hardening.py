"""Trailer side of the hardening: bounded rewards, limits that end meaningless states, bad input named."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import trailer_gym  # noqa: F401
from trailer_gym import Obstacle, SpeedProfile, TrailerParams, initial_state, simulate, simulate_batch
from trailer_gym.trailer import analysis
from trailer_gym.envs.trailer_task import REWARD_TERMS, Range, TrailerTaskConfig

# the Rewards tables of the env specs (defaults), written out: the test must not read them from the code
DOCUMENTED_BOUNDS = {
    "trailer_gym/TrailerSpeed-v0": dict(progress=(0, 1.4), roll=(-12.5, 0), yaw_rate=(-12.5, 0), hitch=(-5, 0),
                                        load_transfer=(-0.5, 0), hitch_force=(0, 0), effort=(-0.05, 0),
                                        termination=(-100, 0), total=(-100.05, 1.4)),
    "trailer_gym/TrailerHitchDamper-v0": dict(progress=(0, 0), roll=(-12.5, 0), yaw_rate=(-12.5, 0), hitch=(-5, 0),
                                              load_transfer=(-0.5, 0), hitch_force=(-12.5, 0), effort=(0, 0),
                                              termination=(-100, 0), total=(-100, 0)),
}


@pytest.mark.parametrize("env_id", sorted(DOCUMENTED_BOUNDS))
def test_reward_terms_stay_within_their_documented_bounds_under_fuzzing(env_id):
    """Bang-bang actions on randomised vehicles (the runs that reached |u| = 2.8 m and -27,089 per step)."""
    env = gym.make_vec(env_id, num_envs=64, vectorization_mode="vector_entry_point", domain_randomization=True,
                       autoreset_mode=AutoresetMode.SAME_STEP, load_height=(0.9, 1.6))
    bounds = DOCUMENTED_BOUNDS[env_id]
    coded = env.unwrapped.config.reward_bounds()
    assert coded.keys() == bounds.keys() and all(coded[t] == pytest.approx(bounds[t]) for t in bounds)
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    sign = rng.choice([-1.0, 1.0], 64)
    seen = {t: [np.inf, -np.inf] for t in bounds}
    causes = set()
    for _ in range(300):
        sign = np.where(rng.random(64) < 0.3, -sign, sign)
        _, reward, terminated, truncated, info = env.step(sign[:, None].astype(np.float32))
        done = terminated | truncated
        final = info.get("final_info", {})
        for t in REWARD_TERMS:
            values = np.where(done, final.get(f"reward_{t}", info[f"reward_{t}"]), info[f"reward_{t}"]) if final \
                else info[f"reward_{t}"]
            seen[t] = [min(seen[t][0], values.min()), max(seen[t][1], values.max())]
        seen["total"] = [min(seen["total"][0], reward.min()), max(seen["total"][1], reward.max())]
        causes |= {str(c) for c in final.get("termination_cause", [])[terminated]} if final else set()
    for t, (lo, hi) in bounds.items():
        assert lo - 1e-9 <= seen[t][0] and seen[t][1] <= hi + 1e-9, (t, seen[t], (lo, hi))
    assert causes - {""}, "the fuzzing should end some episodes by a failure"


def test_hitch_travel_beyond_its_limit_ends_the_run(params):
    res = simulate(params, 2.0, x0=initial_state(20.0, u=0.3, u_d=2.0), hitch_limit=0.4)
    assert res.status == "hitch_overtravel" and 0 < res.status_time < 0.2
    assert np.abs(res.q[:, 3]).max() <= 0.4 and res.t[-1] < res.status_time


def test_domain_randomisation_keeps_a_rigid_hitch():
    env = gym.make("trailer_gym/TrailerSpeed-v0", domain_randomization=True,
                   vehicle=TrailerParams(k1=math.inf, k=75000.0))
    env.reset(seed=3)
    assert math.isinf(env.unwrapped.task.params[0, 8])


def _call(fn):
    return fn


P = TrailerParams()
RIGID = TrailerParams(k1=math.inf, k=75000.0)  # the 3-DoF model: no hitch damper
BAD_INPUTS = [  # (call, exception, words the message must contain)
    (lambda: simulate(P, 1.0, roll_limit=math.nan), ValueError, "roll_limit"),
    (lambda: simulate(P, 1.0, pitch_limit=-1.0), ValueError, "pitch_limit"),
    (lambda: simulate(P, 1.0, yaw_limit=4.0), ValueError, "yaw_limit"),
    (lambda: simulate(P, 1.0, hitch_limit=math.nan), ValueError, "hitch_limit"),
    (lambda: simulate(P, 0.01, dt=0.05), ValueError, "dt must be a finite number in"),
    (lambda: simulate(P, 1.0, dt="1ms"), TypeError, "dt must be a finite number"),
    (lambda: simulate(P, math.inf), ValueError, "t_end"),
    (lambda: simulate(P, 1.0, x0=np.zeros(9)), ValueError, "x0 must have shape"),
    (lambda: simulate(P, 1.0, x0=initial_state(0.0)), ValueError, "x0's speed entry"),
    (lambda: simulate(P, 1.0, obstacle="left"), TypeError, "obstacle"),
    (lambda: simulate(P, 1.0, obstacle=0.1), TypeError, "obstacle"),
    (lambda: simulate(P, 1.0, record_every=0), ValueError, "record_every must be an integer >= 1"),
    (lambda: simulate(P, 1.0, record_every=2.5), TypeError, "record_every must be an integer"),
    (lambda: simulate(P, 1.0, speed=-3.0), ValueError, "speed"),
    (lambda: simulate(P, 1.0, speed=SpeedProfile(20.0, math.nan)), ValueError, "acceleration"),
    (lambda: simulate(P, 1.0, speed=SpeedProfile(20.0, lambda t: math.inf)), ValueError, "acceleration"),
    (lambda: simulate("trailer", 1.0), TypeError, "params"),
    (lambda: simulate_batch([], 1.0), ValueError, "batch sizes"),
    (lambda: simulate_batch([P, P], 1.0, obstacle=[None]), ValueError, "batch sizes"),
    (lambda: TrailerParams(l=1e300), ValueError, "TrailerParams.l"),
    (lambda: TrailerParams(m=math.inf), ValueError, "TrailerParams.m"),
    (lambda: TrailerParams(k1=math.nan), ValueError, "TrailerParams.k1"),
    (lambda: Obstacle(0.1, side="middle"), ValueError, "Obstacle.side"),
    (lambda: Obstacle(math.nan), ValueError, "Obstacle.diameter"),
    (lambda: Obstacle(0.1, distance=math.inf), ValueError, "Obstacle.distance"),
    (lambda: analysis.unstable_speed_range(P, resolution=0), ValueError, "resolution"),
    (lambda: analysis.unstable_speed_range(P, resolution=-1.0), ValueError, "resolution"),
    (lambda: analysis.unstable_speed_range(P, v_min=30.0, v_max=10.0), ValueError, "v_min"),
    (lambda: analysis.critical_stiffnesses_numeric(P, k_max=0), ValueError, "k_max"),
    (lambda: analysis.rk4_stable_dt(P, -1.0), ValueError, "v"),
    (lambda: analysis.linearize(P, math.nan), ValueError, "v"),
    (lambda: TrailerTaskConfig(c1_max=math.inf), ValueError, "c1_max"),
    (lambda: TrailerTaskConfig(c1_max=math.nan), ValueError, "c1_max"),
    (lambda: TrailerTaskConfig(c1_max=-1.0), ValueError, "c1_max"),
    (lambda: TrailerTaskConfig(substeps=2.5), TypeError, "substeps"),
    (lambda: TrailerTaskConfig(substeps=1), ValueError, "substeps"),
    (lambda: TrailerTaskConfig(domain_randomization="yes"), TypeError, "domain_randomization"),
    (lambda: TrailerTaskConfig(desired_speed="fast"), TypeError, "desired_speed"),
    (lambda: TrailerTaskConfig(roll_limit=math.nan), ValueError, "roll_limit"),
    (lambda: TrailerTaskConfig(hitch_limit=0.0), ValueError, "hitch_limit"),
    (lambda: TrailerTaskConfig(w_roll=-1.0), ValueError, "w_roll"),
    (lambda: TrailerTaskConfig(obs_mode="pixels"), ValueError, "obs_mode"),
    (lambda: Range(2.0, 1.0), ValueError, "Range.high"),
    (lambda: Range(math.nan, 1.0), ValueError, "Range.low"),
    (lambda: gym.make("trailer_gym/TrailerSpeed-v0", c1_max=math.nan), ValueError, "c1_max"),
    (lambda: TrailerTaskConfig(control="damper", vehicle=RIGID), ValueError, "vehicle: the damper task needs a compliant"),
    (lambda: gym.make("trailer_gym/TrailerHitchDamper-v0", vehicle=RIGID), ValueError, "needs a compliant hitch"),
    (lambda: gym.make_vec("trailer_gym/TrailerHitchDamperRealistic-v0", 2, vectorization_mode="vector_entry_point",
                          vehicle=RIGID), ValueError, "needs a compliant hitch"),
    (lambda: TrailerTaskConfig(vehicle=TrailerParams(k1=1e9)), ValueError, "vehicle: control_dt / substeps"),
]
S, D = "trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0"
# config ranges refused at gym.make (10 km/s, 1e308 weights, a damper stiffer than the RK4 step, ...)
BAD_CONFIGS = [  # (env id, kwargs, exception, regex the message must match)
    (S, dict(desired_speed=(1e4, 1e4)), ValueError, r"desired_speed must lie in \[min_speed, 60.0\]"),
    (S, dict(desired_speed=(20.0, 61.0)), ValueError, r"desired_speed must lie in \[min_speed, 60.0\]"),
    (D, dict(desired_speed=1e300), ValueError, r"desired_speed must lie in \[min_speed, 60.0\]"),
    (S, dict(w_roll=1e308), ValueError, r"w_roll must be a finite number in \[0.0, 1000000.0\]"),
    (S, dict(w_progress=1e308), ValueError, r"w_progress must be a finite number in \[0.0, 1000000.0\]"),
    (S, dict(w_effort=1e308), ValueError, r"w_effort must be a finite number in \[0.0, 1000000.0\]"),
    (D, dict(w_hitch_force=math.inf), ValueError, r"w_hitch_force must be a finite number in \[0.0, 1000000.0\]"),
    (S, dict(termination_penalty=1e308), ValueError,
     r"termination_penalty must be a finite number in \[0.0, 1000000.0\]"),
    (S, dict(max_accel=1e300), ValueError, r"max_accel must be a finite number in \[0.01, 100.0\] m/s\^2"),
    (S, dict(max_brake=1e-300), ValueError, r"max_brake must be a finite number in \[0.01, 100.0\] m/s\^2"),
    (S, dict(speed_margin=1e300), ValueError, r"speed_margin must be a finite number in \[0.0, 40.0\] m/s"),
    (D, dict(c1_max=1e7), ValueError, r"c1_max \(vehicle\): control_dt / substeps .* c1 = c1_max = 1e\+07"),
    (D, dict(c1_max=2e9), ValueError, r"c1_max must be a finite number in \(0.0, 1000000000.0\]"),
    (S, dict(obstacle_distance=(-10.0, -5.0)), ValueError, r"obstacle_distance must lie in \[0, 10000\] m"),
    (D, dict(obstacle_distance=(1e5, 1e6)), ValueError, r"obstacle_distance must lie in \[0, 10000\] m"),
    (S, dict(load_height=(1.0, 1e3)), ValueError, r"load_height must lie in \(-h, 100\] = \(-0.5, 100\] m"),
    (S, dict(load_height=-0.45, domain_randomization=True), ValueError,
     r"load_height must lie in \(-h, 100\] = \(-0.3, 100\] m \(h: the lowest h domain_randomization draws"),
    (S, dict(control_dt=1e-320), ValueError, r"control_dt must be a finite number >= 0.0001 s"),
    (D, dict(control_dt=0.0), ValueError, r"control_dt must be a finite number >= 0.0001 s"),
]
RESET_OPTIONS = [
    (dict(d0=math.nan), ValueError, "option d0"),
    (dict(d0=0.7), ValueError, "option d0"),
    (dict(v0=1e9), ValueError, "option v0"),
    (dict(v0=math.nan), ValueError, "option v0"),
    (dict(v_des="fast"), TypeError, "option v_des"),
    (dict(side="up"), ValueError, "option side"),
    (dict(distance=-1.0), ValueError, "option distance"),
    (dict(load_height=-1.0), ValueError, "option load_height"),
    (dict(perturbation={"phi": math.nan}), ValueError, "perturbation"),
    (dict(perturbation={"roll": 0.1}), ValueError, "perturbation"),
    (dict(vehicle="heavy"), TypeError, "option vehicle"),
    (dict(vehicle=TrailerParams(k1=1e9)), ValueError, "option vehicle: control_dt / substeps"),  # RK4 unstable
    (dict(vehicle=TrailerParams(), load_height=1.0), ValueError, "vehicle and load_height exclude each other"),
    (dict(speed=20.0), ValueError, "unknown reset option"),
    (dict(v_des=1e6), ValueError, r"option v_des must be a finite number in \[5.0, 60.0\] m/s"),
    (dict(distance=1e5), ValueError, r"option distance must be a finite number in \[0.0, 10000.0\] m"),
    (dict(load_height=1e3), ValueError, r"option load_height must be a finite number in \(-0.5, 100.0\] m"),
]


@pytest.mark.parametrize("call, exc, words", BAD_INPUTS, ids=[w for _, _, w in BAD_INPUTS])
def test_bad_input_raises_an_error_naming_the_argument(call, exc, words):
    with pytest.raises(exc, match=words.replace("(", r"\(")):
        call()


@pytest.mark.parametrize("env_id", ["trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0"])
@pytest.mark.parametrize("options, exc, words", RESET_OPTIONS, ids=[str(o) for o, _, _ in RESET_OPTIONS])
def test_bad_reset_options_name_the_option(env_id, options, exc, words):
    env = gym.make(env_id)
    with pytest.raises(exc, match=words):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize("vector", [False, True])
def test_a_damper_env_refuses_a_rigid_hitch_as_a_reset_option(vector):
    env = (gym.make_vec("trailer_gym/TrailerHitchDamper-v0", 2, vectorization_mode="vector_entry_point") if vector
           else gym.make("trailer_gym/TrailerHitchDamper-v0"))
    with pytest.raises(ValueError, match="option vehicle: the damper task needs a compliant hitch"):
        env.reset(seed=0, options={"vehicle": RIGID})
    gym.make("trailer_gym/TrailerSpeed-v0").reset(seed=0, options={"vehicle": RIGID})  # the speed task tows one


@pytest.mark.parametrize("env_id, kwargs, exc, words", BAD_CONFIGS,
                         ids=[f"{e.split('/')[1]}-{sorted(k)}" for e, k, _, _ in BAD_CONFIGS])
def test_bad_config_is_refused_at_make_naming_the_field_and_range(env_id, kwargs, exc, words):
    with pytest.raises(exc, match=words):
        gym.make(env_id, **kwargs)


def test_the_largest_allowed_config_keeps_every_reward_bound_finite():
    """The upper ends of the new ranges together: reward_bounds() (the env spec's table) stays finite."""
    top = dict(max_accel=100.0, max_brake=0.01, speed_margin=40.0, termination_penalty=1e6,
               **{f"w_{t}": 1e6 for t in REWARD_TERMS[:-1]})
    for control in ("speed", "damper"):
        bounds = TrailerTaskConfig(control=control, **top).reward_bounds()
        assert all(math.isfinite(x) for pair in bounds.values() for x in pair), bounds


NOT_A_DICT = [5, "ab", [("v0", 20.0)]]


@pytest.mark.parametrize("vector", [False, True])
@pytest.mark.parametrize("options", NOT_A_DICT, ids=[type(o).__name__ for o in NOT_A_DICT])
def test_reset_options_must_be_a_dict(options, vector):
    env = gym.make_vec(S, 2, vectorization_mode="vector_entry_point") if vector else gym.make(S)
    with pytest.raises(TypeError, match=r"reset options must be a dict or None, got .*\(" + type(options).__name__):
        env.reset(seed=0, options=options)


SEED_IDS = ["trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0", "trailer_gym/TrailerSpeedRealistic-v0",
            "trailer_gym/TrailerHitchDamperRealistic-v0", "trailer_gym/SuitcaseSpeed-v0",
            "trailer_gym/SuitcaseSpeedRealistic-v0"]


@pytest.mark.parametrize("env_id", SEED_IDS)
def test_numpy_integer_seeds_draw_the_same_episode_as_python_ints(env_id):
    single = gym.make(env_id)
    _, info = single.reset(seed=np.int64(3))
    assert info == single.reset(seed=3)[1]
    vec = gym.make_vec(env_id, 2, vectorization_mode="vector_entry_point")
    obs_np, _ = vec.reset(seed=[np.int64(3), np.uint8(4)])
    obs_py, _ = vec.reset(seed=[3, 4])
    np.testing.assert_array_equal(obs_np, obs_py)
    with pytest.raises(TypeError, match=r"seed\[1\] must be an integer >= 0"):
        vec.reset(seed=[3, np.float64(4.0)])


@pytest.mark.parametrize("vector", [False, True])
@pytest.mark.parametrize("env_id", [S, "trailer_gym/SuitcaseSpeed-v0"])
def test_a_ragged_action_names_action(env_id, vector):
    env = gym.make_vec(env_id, 2, vectorization_mode="vector_entry_point") if vector else gym.make(env_id)
    env.reset(seed=0)
    shape = r"\(2, 1\)" if vector else r"\(1,\)"
    with pytest.raises(ValueError, match=r"action must have shape " + shape + r" \(a ragged nested sequence"):
        env.step([[1.0], [2.0, 3.0]])
