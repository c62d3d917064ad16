"""The SuitcaseSpeed runaway of issue 10 and the documented bounds of every reward term.

The runaway: a wheel that had just left the road (a rocking transfer) started within the constraint
drift below it, its impact function started negative and never changed sign, and the wheel sank
through the road with no status to notice (normal forces of 30 kN, then 1e24 rad/s and a reward of
-1.3e48 with terminated=False).
"""

import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import trailer_gym  # noqa: F401
from trailer_gym.envs.suitcase_task import REWARD_TERMS, SuitcaseTaskConfig
from trailer_gym.envs.config import Range
from trailer_gym.suitcase import SuitcaseParams, simulate_suitcase, suitcase_initial_state
from trailer_gym.suitcase import spatial as S
from trailer_gym.suitcase.simulation import NO_OBSTACLE, max_step

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from fuzz_envs import fuzz  # noqa: E402

# the env spec's Rewards section, written out: the test must not read them from the code
DOCUMENTED_BOUNDS = dict(progress=(0, 3.5), roll=(-40.5, 0), yaw_rate=(-20, 0), effort=(-0.05, 0),
                         termination=(-100, 0), total=(-100.05, 3.5))
REPRODUCER = dict(v0=1.9786, v_des=1.9786, d0=0.012261, side="right", distance=1.99281)
ACTIONS = "--++++----+++-+--+---+--++++-+-++--+--+++---+---++++++-+++++++---++++--+--++"


def _free_wheel_depth(task) -> float:
    heights = S.geometry(task.Y[0], task.params[0], task.O[0])[5]
    return max([0.0] + [-heights[k] for k in range(2) if not task.modes[0] & (1 << k)])


@pytest.mark.parametrize("env_id", ["trailer_gym/SuitcaseSpeed-v0", "trailer_gym/SuitcaseSpeedRealistic-v0"])
def test_the_coded_reward_bounds_are_the_documented_ones(env_id):
    coded = gym.make(env_id).unwrapped.config.reward_bounds()
    assert coded.keys() == DOCUMENTED_BOUNDS.keys()
    assert all(coded[t] == pytest.approx(DOCUMENTED_BOUNDS[t]) for t in DOCUMENTED_BOUNDS), coded


def test_issue_reproducer_stays_on_the_road_and_bounded():
    env = gym.make("trailer_gym/SuitcaseSpeed-v0")
    bounds = DOCUMENTED_BOUNDS
    env.reset(seed=0, options=REPRODUCER)
    task = env.unwrapped.task
    rewards, depth, impacts = [], 0.0, 0
    for c in ACTIONS:
        _, r, term, trunc, info = env.step(np.array([1.0 if c == "+" else -1.0], dtype=np.float32))
        rewards.append(r)
        depth = max(depth, _free_wheel_depth(task))
        impacts += info["impacts"]
        assert bounds["total"][0] <= r <= bounds["total"][1]
        if term:
            assert info["termination_cause"] in ("tipped_over", "diverged")
            break
    assert impacts >= 4  # it did rock from wheel to wheel, the case that used to go wrong
    assert depth < 1e-6  # before the fix the right wheel sank 0.14 m into the road
    assert min(rewards) > -50


def test_fuzzed_episodes_keep_every_term_within_its_documented_bound():
    out = fuzz("trailer_gym/SuitcaseSpeed-v0", n_steps=32 * 150, n_envs=32, seed=7, wheels=True)  # 150 vector steps
    for term in REWARD_TERMS + ("total",):
        low, high = DOCUMENTED_BOUNDS[term]
        assert low <= out["low"][term] and out["high"][term] <= high, (term, out["low"][term], out["high"][term])
    # not trivially inside: the fuzz does tip suitcases over, rock them hard and brake fully
    assert out["causes"].get("rolled_over", 0) >= 3
    assert out["low"]["roll"] < -1.0 and out["low"]["effort"] == pytest.approx(-0.05)
    assert out["low"]["termination"] == -100.0
    assert "diverged" not in out["causes"] and out["deepest_free_wheel"] < 1e-6


def test_reward_bounds_follow_the_config():
    cfg = SuitcaseTaskConfig(w_roll=1.0, roll_ref=math.radians(5.0), max_accel=3.0, max_brake=1.5, w_effort=0.1,
                             speed_margin=1.0, min_speed=0.5, desired_speed=Range(1.0, 1.0))
    b = cfg.reward_bounds()
    assert b["roll"] == (pytest.approx(-(90 / 5) ** 2), 0.0)
    assert b["effort"] == (pytest.approx(-0.1 * 4.0), 0.0)
    assert b["progress"] == (0.0, pytest.approx(3.0))
    assert b["total"][0] == pytest.approx(-(max(324 + 20, 100) + 0.4))


def test_saturated_terms_stay_bounded_in_a_wild_state():
    """Roll and yaw-rate terms saturate: a state far outside any episode gives the bound, not 1e48."""
    env = gym.make("trailer_gym/SuitcaseSpeed-v0")
    env.reset(seed=1, options=dict(d0=0.0))
    task = env.unwrapped.task
    task.observables[0, 2], task.observables[0, 5] = 3.0, 80.0  # phi 172 deg, omega_z 80 rad/s
    reward = task.score(failed=np.zeros(1, bool), active=np.ones(1, bool))
    b, info = task.config.reward_bounds(), task.infos()
    assert info["reward_roll"][0] == pytest.approx(b["roll"][0])
    assert info["reward_yaw_rate"][0] == pytest.approx(b["yaw_rate"][0])
    assert b["total"][0] <= reward[0] <= b["total"][1]


def test_a_runaway_state_is_a_diverged_termination():
    env = gym.make("trailer_gym/SuitcaseSpeed-v0")
    env.reset(seed=2, options=dict(d0=0.0))
    task = env.unwrapped.task
    task.Y[0, 4:7] = (0.0, 0.0, 2 * S.OMEGA_LIMIT)  # a state no real suitcase reaches
    _, r, term, trunc, info = env.step(np.zeros(1, np.float32))
    assert term and not trunc and info["termination_cause"] == "diverged"
    assert info["reward_termination"] == -100.0 and np.isfinite(r)


def test_a_wheel_deep_in_the_road_is_diverged_not_ok():
    params = SuitcaseParams()
    p = params.to_array()
    y = suitcase_initial_state(params, 1.0, lift=0.02)
    y[4:7] = 0.0
    y[0:4] = S.quaternion(0.0, params.pitch0, -0.1)  # rolled so far that the left wheel is 3 cm down
    assert S.geometry(y, p, NO_OBSTACLE)[5][1] < -S.PENETRATION_LIMIT
    events, stats = np.zeros((16, 3)), np.zeros(1, np.int64)
    status = S.advance(y, S.RIGHT_ONLY, 0.0, 1e-3, 5, 0.0, 0.0, p, NO_OBSTACLE, events, 0, stats)[4]
    assert status == S.DIVERGED


def test_an_input_jump_that_unloads_a_wheel_lifts_it_off_at_once():
    """Before: the lift-off function started negative, never changed sign, and the wheel stayed down
    with a negative normal force for the rest of the run."""
    params = SuitcaseParams()
    p = params.to_array()
    y = suitcase_initial_state(params, 1.0)
    a_lat = 100.0
    assert S.dynamics(y, S.BOTH, 0.0, a_lat, p, NO_OBSTACLE)[1][0] < 0  # the right wheel is pulled off
    events, stats = np.zeros((16, 3)), np.zeros(1, np.int64)
    _, mode, _, n, status = S.advance(y, S.BOTH, 0.0, 1e-3, 1, 0.0, a_lat, p, NO_OBSTACLE, events, 0, stats)
    assert status == S.OK and mode == S.LEFT_ONLY
    assert n >= 1 and tuple(events[0]) == (0.0, S.LIFT_OFF, S.RIGHT)


def test_step_limit_is_the_documented_one():
    params = SuitcaseParams()
    assert max_step(params) == pytest.approx(0.025)  # 0.5 / 20 1/s, the Baumgarte double root
    simulate_suitcase(params, 0.05, dt=max_step(params))
    with pytest.raises(ValueError, match=r"^dt must be a finite number in \(0.0, 0.025\]"):
        simulate_suitcase(params, 1.0, dt=0.03)
    with pytest.raises(ValueError, match="control_dt / substeps must be <= 0.025"):
        gym.make("trailer_gym/SuitcaseSpeed-v0", control_dt=1.0)  # the issue's -4.4e224 setting
    env = gym.make("trailer_gym/SuitcaseSpeed-v0", control_dt=1.0, substeps=40)
    env.reset(seed=0, options=REPRODUCER)
    for c in ACTIONS[:8]:
        _, r, term, _, _ = env.step(np.array([1.0 if c == "+" else -1.0], dtype=np.float32))
        assert np.isfinite(r) and r > -101
        if term:
            break
