"""Gymnasium environments: API compliance, determinism, vector == N single envs, rewards, bad input."""

import copy
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import trailer_gym  # noqa: F401
from trailer_gym.registration import ENVS

IDS = list(ENVS)
MODES = ["full", "sensors"]
# short, eventful episodes for the equivalence tests: big obstacles soon, some roll over, some not
# (a tight roll limit makes the trailers' episodes end at different steps)
EVENTFUL = {
    "trailer_gym/TrailerSpeed-v0": dict(obstacle_diameter=(0.05, 0.25), obstacle_distance=(1.0, 4.0),
                                        load_height=(1.1, 1.2), roll_limit=0.025),
    "trailer_gym/TrailerHitchDamper-v0": dict(obstacle_diameter=(0.05, 0.25), obstacle_distance=(1.0, 4.0),
                                              load_height=(1.1, 1.2), roll_limit=0.025),
    "trailer_gym/SuitcaseSpeed-v0": dict(obstacle_diameter=(0.01, 0.04), obstacle_distance=(0.1, 0.5),
                                         desired_speed=(1.2, 2.0)),
}
for _base in ("TrailerSpeed", "TrailerHitchDamper", "SuitcaseSpeed"):  # the realistic variants: the same scenarios
    EVENTFUL[f"trailer_gym/{_base}Realistic-v0"] = EVENTFUL[f"trailer_gym/{_base}-v0"]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("obs_mode", MODES)
def test_gymnasium_env_checker(env_id, obs_mode):
    env = gym.make(env_id, obs_mode=obs_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning is left unexplained: there are none
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("obs_mode", MODES)
def test_sb3_env_checker(env_id, obs_mode):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id, obs_mode=obs_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(env, warn=True)
    env.close()


def _rollout(env, seed, n_steps, actions):
    obs, info = env.reset(seed=seed)
    out = [obs]
    for a in actions[:n_steps]:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.append(obs, [r, term, trunc]))
        if term or trunc:
            obs, info = env.reset()
            out.append(obs)
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_seeded_determinism(env_id):
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (120, 1)).astype(np.float32)
    a = _rollout(gym.make(env_id, **EVENTFUL[env_id]), 3, 120, actions)
    b = _rollout(gym.make(env_id, **EVENTFUL[env_id]), 3, 120, actions)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("env_id", IDS)
def test_reset_draws_differ_with_seed_and_options_fix_them(env_id):
    env = gym.make(env_id)
    infos = [env.reset(seed=s)[1] for s in range(5)]
    assert len({round(i["obstacle_d0"], 9) for i in infos}) == 5
    _, info = env.reset(seed=0, options={"d0": 0.02, "v_des": 18.0 if "Trailer" in env_id else 1.5})
    assert info["obstacle_d0"] == 0.02
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"speed": 3})


@pytest.mark.parametrize("env_id", IDS)
def test_reward_is_the_sum_of_its_components(env_id):
    env = gym.make(env_id, **EVENTFUL[env_id])
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    for _ in range(200):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        parts = sum(v for k, v in info.items() if k.startswith("reward_"))
        assert r == pytest.approx(parts, rel=1e-12, abs=1e-12)
        assert np.isfinite(r) and np.all(np.isfinite(obs))
        assert isinstance(term, bool) and isinstance(trunc, bool)
        if term:
            assert info["termination_cause"] != "" and info["reward_termination"] < 0
            env.reset()
        else:
            assert info["termination_cause"] == ""


@pytest.mark.parametrize("env_id", IDS)
def test_observations_are_fresh_arrays(env_id):
    env = gym.make(env_id)
    o1, _ = env.reset(seed=0)
    o2, *_ = env.step(env.action_space.sample())
    o3, *_ = env.step(env.action_space.sample())
    assert not np.shares_memory(o1, o2) and not np.shares_memory(o2, o3)
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    v1, _ = venv.reset(seed=0)
    v2, *_ = venv.step(venv.action_space.sample())
    assert not np.shares_memory(v1, v2)


def _compare_infos(a, b):
    assert set(a) == set(b), set(a) ^ set(b)
    for key in a:
        if isinstance(a[key], dict):
            _compare_infos(a[key], b[key])
        elif key == "final_obs":
            for x, y in zip(a[key], b[key]):
                if x is None or y is None:
                    assert x is None and y is None
                else:
                    np.testing.assert_array_equal(x, y)
        else:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_native_vector_env_equals_n_single_envs(env_id, mode):
    """Step for step, including envs that end at different steps (staggered autoresets)."""
    n, steps, limit = 4, 90, 25
    kwargs = EVENTFUL[env_id]
    native = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", max_episode_steps=limit,
                          autoreset_mode=mode, **kwargs)
    sync = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, max_episode_steps=limit, **kwargs)] * n,
                                    autoreset_mode=mode)
    assert native.metadata["autoreset_mode"] == mode
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, (steps, n, 1)).astype(np.float32)
    o1, i1 = native.reset(seed=11)
    o2, i2 = sync.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    _compare_infos(i1, i2)
    ends = np.zeros(n, dtype=int)
    first_end = np.full(n, -1)
    for k, a in enumerate(actions):
        r1 = native.step(a)
        r2 = sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        _compare_infos(r1[4], r2[4])
        done = r1[2] | r1[3]
        first_end[(first_end < 0) & done] = k
        ends += done
    assert ends.min() >= 2 and len(set(first_end)) > 1  # repeated episode ends, at staggered steps


@pytest.mark.parametrize("env_id", IDS)
def test_pickle_and_deepcopy(env_id):
    env = gym.make(env_id)
    env.reset(seed=2)
    a = env.action_space.sample()
    clone = copy.deepcopy(env)
    again = pickle.loads(pickle.dumps(env))
    results = [e.step(a) for e in (env, clone, again)]
    for r in results[1:]:
        np.testing.assert_array_equal(r[0], results[0][0])
        assert r[1] == results[0][1]


@pytest.mark.parametrize("env_id", IDS)
def test_bad_input_gets_a_clear_error(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(TypeError, match="unknown argument"):
        gym.make(env_id, not_a_field=1)
    with pytest.raises(ValueError):
        gym.make(env_id, control_dt=-1.0)
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 1), dtype=np.float32))


def test_make_works_without_a_prior_import():
    code = ("import gymnasium as gym; env = gym.make('trailer_gym:trailer_gym/TrailerSpeed-v0'); "
            "env.reset(seed=0); import trailer_gym.registration as r; r.register_envs(); r.register_envs()")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_registered_step_limits_are_the_tasks_episode_lengths():
    from trailer_gym.envs import suitcase_task, trailer_task  # registration.py states them as literals

    for env_id, kwargs in ENVS.items():
        task = suitcase_task if "Suitcase" in env_id else trailer_task
        assert kwargs["max_episode_steps"] == task.EPISODE_STEPS, env_id


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(env_id=st.sampled_from(IDS), seed=st.integers(0, 2**31 - 1), scale=st.floats(0.0, 1.0),
       randomize=st.booleans())
def test_fuzz_random_actions_stay_finite_or_end_with_a_cause(env_id, seed, scale, randomize):
    kwargs = {"domain_randomization": randomize} if "Trailer" in env_id else {}
    env = gym.make(env_id, max_episode_steps=60, **kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(60):
        obs, r, term, trunc, info = env.step((scale * rng.uniform(-1, 1, 1)).astype(np.float32))
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        assert env.observation_space.contains(obs)
        if term:
            assert info["termination_cause"]
            break
        if trunc:
            break


def test_sb3_subproc_vec_env_runs_the_envs():
    vec_env = pytest.importorskip("stable_baselines3.common.vec_env")
    # spawned workers start empty: the "module:id" form imports trailer_gym there
    env = vec_env.SubprocVecEnv([lambda: gym.make("trailer_gym:trailer_gym/TrailerSpeed-v0")] * 2, start_method="spawn")
    try:
        obs = env.reset()
        obs, reward, done, info = env.step(np.zeros((2, 1), dtype=np.float32))
        assert obs.shape == (2, 10) and np.all(np.isfinite(reward))
    finally:
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_parallel_vector_env_equals_single_envs(env_id):
    """40 members take the parallel kernels (>= 32): still equal to single envs step for step."""
    n = 40
    native = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **EVENTFUL[env_id])
    singles = [gym.make(env_id, **EVENTFUL[env_id]) for _ in range(n)]
    obs = native.reset(seed=3)[0]
    np.testing.assert_array_equal(obs, np.stack([e.reset(seed=3 + i)[0] for i, e in enumerate(singles)]))
    rng = np.random.default_rng(0)
    for _ in range(15):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        o, r, term, trunc, _ = native.step(a)
        ref = [e.step(a[i]) for i, e in enumerate(singles)]
        done = term | trunc
        for i, (oi, ri, ti, tri, _) in enumerate(ref):
            if not done[i]:
                np.testing.assert_array_equal(o[i], oi)
            assert r[i] == ri and term[i] == ti
        if done.any():
            break
