"""Rendering: rgb_array frames, the headless human window, RecordVideo, the geometry behind the frames."""

import math
import os
import sys
import warnings

os.environ["SDL_VIDEODRIVER"] = "dummy"  # before pygame is imported: no window, no display needed
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

pygame = pytest.importorskip("pygame")

import trailer_gym  # noqa: E402, F401  (registers the ids)
from trailer_gym.envs import rendering  # noqa: E402
from trailer_gym.registration import ENVS  # noqa: E402

IDS = sorted(ENVS)
# an obstacle the vehicle meets within the first steps
EARLY_HIT = {
    "trailer_gym/TrailerSpeed-v0": {"d0": 0.2, "distance": 2.0, "side": "left"},
    "trailer_gym/TrailerHitchDamper-v0": {"d0": 0.2, "distance": 2.0, "side": "right"},
    "trailer_gym/SuitcaseSpeed-v0": {"d0": 0.015, "distance": 0.3, "side": "left"},
}
EARLY_HIT.update({k.replace("-v0", "Realistic-v0"): v for k, v in EARLY_HIT.items()})  # the realistic variants


def _action(env):
    return np.zeros(env.action_space.shape, dtype=np.float32)


@pytest.mark.parametrize("env_id", IDS)
def test_rgb_array_frames_follow_the_state(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (rendering.HEIGHT, rendering.WIDTH, 3) == (400, 600, 3)
    assert frame.dtype == np.uint8
    assert env.render().tobytes() == frame.tobytes()  # rendering does not change the state

    env.reset(seed=0, options=EARLY_HIT[env_id])
    first = env.render()
    frames = [first]
    for _ in range(12):
        _, _, terminated, truncated, _ = env.step(_action(env))
        frames.append(env.render())
        if terminated or truncated:
            break
    assert all(f.shape == first.shape and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[-1], first)
    assert sum(not np.array_equal(a, b) for a, b in zip(frames, frames[1:])) >= len(frames) - 2
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_human_mode_headless(env_id):
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0, options=EARLY_HIT[env_id])
    for _ in range(3):  # step() renders in human mode
        env.step(_action(env))
    assert env.render() is None
    assert pygame.display.get_init() and pygame.display.get_surface() is not None
    assert pygame.display.get_surface().get_size() == (rendering.WIDTH, rendering.HEIGHT)
    env.close()
    assert not pygame.display.get_init()
    env.close()  # closing twice is harmless


def test_render_without_mode_warns_and_returns_none():
    env = gym.make(IDS[0])
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.unwrapped.render() is None
    env.close()


def test_record_video(tmp_path):
    pytest.importorskip("moviepy")
    env_id = "trailer_gym/TrailerSpeed-v0"
    env = gym.make(env_id, render_mode="rgb_array", max_episode_steps=15)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # moviepy / imageio deprecation chatter
        env = gym.wrappers.RecordVideo(env, str(tmp_path), episode_trigger=lambda e: True, disable_logger=True)
        env.reset(seed=0, options=EARLY_HIT[env_id])
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(_action(env))
            done = terminated or truncated
        env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_trail_resets_on_a_new_episode():
    env = gym.make("trailer_gym/TrailerSpeed-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    for _ in range(5):
        env.step(_action(env))
        env.render()
    renderer = env.unwrapped.renderer
    assert list(renderer.trail_lengths().values()) == [6]
    env.render()  # the same state again adds nothing
    assert list(renderer.trail_lengths().values()) == [6]
    env.reset(seed=1)  # s jumps back to 0: a new trail
    env.render()
    assert list(renderer.trail_lengths().values()) == [1]
    env.close()


def test_trailer_geometry():
    env = gym.make("trailer_gym/TrailerSpeed-v0", render_mode="rgb_array")
    env.reset(seed=0, options={"d0": 0.2, "distance": 5.0, "side": "left"})
    task = env.unwrapped.task
    p = task.config.vehicle
    sc = task.scene(0)
    # rest: hitch at (0, 0, h), strut tops at (-l, -+b, h), wheels on the road below them
    np.testing.assert_allclose(sc.hitch, [0.0, 0.0, p.h], atol=1e-12)
    np.testing.assert_allclose(sc.wheel_tops, [[-p.l, -p.b, p.h], [-p.l, p.b, p.h]], atol=1e-12)
    np.testing.assert_allclose(sc.wheel_bottoms[:, 2], 0.0, atol=1e-9)
    assert sc.wheel_down.all()
    np.testing.assert_allclose(sc.centre_of_mass, [-(p.l - p.e), 0.0, p.h + task.episode[0]["load_height"]], atol=1e-12)
    assert sc.obstacle.wheel == 1 and sc.obstacle.axis_x == pytest.approx(-p.l + 5.0)
    # roll phi > 0 raises the left side; yaw psi > 0 swings the tail to the right (Y < 0)
    task.x[0, 2] = math.radians(5.0)
    sc = task.scene(0)
    assert sc.wheel_tops[1][2] > p.h > sc.wheel_tops[0][2]
    task.x[0, 2], task.x[0, 0] = 0.0, math.radians(10.0)
    sc = task.scene(0)
    assert sc.centre_of_mass[1] < 0 and sc.wheel_tops[0][1] < -p.b
    # a wheel whose strut would have to stretch past the free length hangs above the road
    task.x[0, 0], task.x[0, 2] = 0.0, math.radians(15.0)
    sc = task.scene(0)
    assert not sc.wheel_down[1] and sc.wheel_bottoms[1][2] > 0.01 and sc.wheel_down[0]
    env.close()


def test_suitcase_geometry():
    env = gym.make("trailer_gym/SuitcaseSpeed-v0", render_mode="rgb_array")
    env.reset(seed=0, options={"d0": 0.015, "distance": 0.3, "side": "right"})
    task = env.unwrapped.task
    veh = task.config.vehicle
    sc = task.scene(0)
    np.testing.assert_allclose(sc.hitch, [task.Y[0, 7], 0.0, veh.H], atol=1e-12)
    np.testing.assert_allclose(sc.wheel_tops[:, 2], 0.0, atol=1e-6)  # both wheels on the road
    np.testing.assert_allclose(sc.wheel_tops[:, 1], [-veh.b, veh.b], atol=1e-9)
    np.testing.assert_allclose(sc.hitch[0] - sc.wheel_tops[:, 0], veh.l_h, atol=1e-9)
    assert sc.wheel_down.all() and sc.obstacle.wheel == 0
    for _ in range(40):  # the right wheel hits the obstacle and the case rocks: a wheel leaves the road
        _, _, terminated, _, _ = env.step(_action(env))
        sc = task.scene(0)
        if not sc.wheel_down.all() or terminated:
            break
    assert not sc.wheel_down.all()
    lifted = int(np.flatnonzero(~sc.wheel_down)[0])
    assert sc.wheel_tops[lifted][2] > 1e-4
    env.close()


def test_missing_pygame_raises_dependency_not_installed(monkeypatch):
    env = gym.make("trailer_gym/SuitcaseSpeed-v0", render_mode="rgb_array")
    env.reset(seed=0)
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame -> ImportError
    with pytest.raises(gym.error.DependencyNotInstalled, match=r"pip install trailer_gym\[render\]"):
        rendering.Renderer(20).render(env.unwrapped.task.scene(0), "rgb_array")
    env.close()


def test_vector_members_render_separately():
    venv = gym.make_vec("trailer_gym/TrailerSpeed-v0", num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=[0, 1])
    renderer = rendering.Renderer(20)
    task = venv.unwrapped.task
    a, b = renderer.render(task.scene(0), member=0), renderer.render(task.scene(1), member=1)
    assert a.shape == b.shape == (400, 600, 3) and not np.array_equal(a, b)
    assert len(renderer.trail_lengths()) == 2
    renderer.close()
    venv.close()


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_render(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e12])
def test_a_failed_state_still_renders(bad):
    for env_id in ("trailer_gym/TrailerSpeed-v0", "trailer_gym/SuitcaseSpeed-v0"):
        env = gym.make(env_id, render_mode="rgb_array")
        env.reset(seed=0)
        task = env.unwrapped.task
        state = task.x if hasattr(task, "x") else task.Y
        state[0, :] = bad
        frame = env.render()
        assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
        env.close()
