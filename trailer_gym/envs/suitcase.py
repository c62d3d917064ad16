"""Suitcase environments: the puller controls the walking acceleration of the rocking suitcase."""

from __future__ import annotations

from typing import Any

from gymnasium.vector import AutoresetMode

from trailer_gym.envs.base import TaskEnv, TaskVectorEnv
from trailer_gym.envs.config import VECTOR_ENV_PARAMS, build_config, document_config
from trailer_gym.envs.suitcase_task import EPISODE_STEPS, SuitcaseTask, SuitcaseTaskConfig


# What a deployed helper (a phone in the walker's pocket, a motorised case) faces: a case it does not
# know, drawn per episode; noisy sensors only; a pace that follows the command with a lag.
REALISTIC_DEFAULTS: dict[str, Any] = {"obs_mode": "sensors", "domain_randomization": True, "sensor_noise": 1.0,
                                      "actuator_lag": 0.2}


def _config(kwargs: dict[str, Any], defaults: dict[str, Any] | None = None,
            env_id: str = "SuitcaseSpeed-v0") -> SuitcaseTaskConfig:
    return build_config(SuitcaseTaskConfig, env_id, defaults or {}, kwargs)


class SuitcaseSpeedEnv(TaskEnv):
    """
    ## Description

    A walker pulls a two-wheeled cabin suitcase by its handle (the rigid, non-smooth, non-holonomic
    model of `trailer_gym.suitcase.spatial`: four motion states, wheel impacts and lift-offs located
    inside the step). A small cylindrical obstacle under one wheel sets it rocking from wheel to
    wheel; the faster the walk, the smaller the obstacle that tips it over (the seed paper's Fig.
    2b). The agent controls the walking acceleration: keep walking near a desired pace, don't let the
    suitcase tip over. Measured (bench/benchmark_difficulty.py, 128 episodes): walking at the desired
    pace tips 48 % of the suitcases over; slowing down only once it rocks still loses 31 % (the
    tip-over follows the bump within a fraction of a second); walking carefully at 0.6 m/s loses
    under 1 %, at a third of the progress. Knowing when to be careful is the task.

    ## Action space

    `Box(-1, 1, (1,), float32)`: a = action * 1.0 m/s^2 (>= 0) or action * 1.5 m/s^2 (slowing); the
    speed stays in [0.2 m/s, v_des + 0.5 m/s].

    ## Observation space

    `Box(-100, 100, (k,), float32)`, each entry the physical value divided by its scale and clipped
    to +-100 (`OBS_BOUND`, as the trailer envs; only a state far outside the model's meaning
    reaches it).

    `obs_mode="full"` (k = 10):

    | Num | Observation | Unit | Scale |
    |-----|-------------|------|-------|
    | 0 | handle yaw psi | rad | 0.2 |
    | 1 | pitch from the nominal, theta - theta0 | rad | 0.2 |
    | 2 | roll phi | rad | 0.2 |
    | 3-5 | body angular velocity omega_x, omega_y, omega_z | rad/s | 2 |
    | 6 | walking speed v | m/s | 1 |
    | 7 | desired speed v_des | m/s | 1 |
    | 8, 9 | right / left wheel on the ground | 0 or 1 | 1 |

    `obs_mode="sensors"` (k = 6):

    | Num | Observation | Unit | Scale |
    |-----|-------------|------|-------|
    | 0, 1 | gyro roll and yaw rates (body x, z) | rad/s | 2 |
    | 2 | roll phi | rad | 0.2 |
    | 3 | handle yaw psi | rad | 0.2 |
    | 4 | walking speed v | m/s | 1 |
    | 5 | desired speed v_des | m/s | 1 |

    `observe_distance=True` appends the distance walked since the start (m, scale 10; an odometer,
    k + 1). Without it no entry tells whether the bump is still ahead: the case rolls straight and
    level before the bump and after it, so a policy without memory cannot know when it may speed up.

    ## Rewards

    Per step the sum of the terms reported in `info` (`reward_<term>`), each bounded by a constant
    (`config.reward_bounds()`; defaults, their weights the `w_*` arguments):

    | term | formula | bounds |
    |------|---------|--------|
    | progress | `v / v_des`, v in [min_speed, v_des + speed_margin] | [0, 3.5] (w_progress (1 + speed_margin / min_speed); <= 1.5 for v_des >= 1 m/s) |
    | roll | `-0.5 (min(abs(phi), 90 deg) / 10 deg)^2` | [-40.5, 0] (w_roll (90 deg / roll_ref)^2) |
    | yaw_rate | `-0.2 (min(abs(omega_z), 10 rad/s) / 1 rad/s)^2` | [-20, 0] (w_yaw_rate (10 rad/s / yaw_rate_ref)^2) |
    | effort | `-0.05 (a / 1.5 m/s^2)^2`, a in [-1.5, 1] m/s^2 | [-0.05, 0] (w_effort (max(max_accel, max_brake) / max_brake)^2) |
    | termination | `-100` (termination_penalty) when the suitcase tips over or the simulation diverges (roll and yaw_rate are 0 then) | {-100, 0} |

    The total per step lies in [-100.05, 3.5] (-(max(roll + yaw_rate bounds, termination_penalty) +
    effort bound), progress bound). The saturations (90 deg: the case lies on its side; 10 rad/s:
    fuzzed episodes stay below 7 rad/s, bench/fuzz_envs.py --wheels) leave the terms unchanged in
    every state an episode really reaches.

    ## Starting state

    Rectilinear motion at v0 = v_des ~ U(1.0, 2.0) m/s; a cylinder of d0 ~ U(0.5, 4) cm under the
    left or right wheel after U(0.3, 2.0) m. `reset(options=...)` fixes `v0` (in [min_speed, v_des +
    speed_margin] m/s), `v_des` (in [min_speed, 5] m/s), `d0` (in [0, 1.5 wheel_radius] m; 0: no
    obstacle), `side` ("left" or "right"), `distance` (m; beyond the lead-in 2 sqrt(r_w d0 / 2) of the
    traced profile, else the wheel would start on it) or tilts the start by `lift` (>= 0)
    metres of the left wheel (below the static tipping lift). Other names, values or types raise
    ValueError / TypeError naming the option.

    ## Episode end

    Termination: the centre of mass passes the vertical plane through the hand and the support wheel
    ("rolled_over", as the trailer's; the former word "tipped_over" still compares equal, see
    `trailer_gym.common.status`), the simulation diverged ("diverged": a non-finite state, a free wheel more than
    1 mm below the road or an angular speed above 100 rad/s; see `trailer_gym.suitcase.spatial`) or
    more than 256 events in one control step ("event_overflow") (`info["termination_cause"]`).
    Truncation: 400 steps (20 s at 20 Hz).

    ## Arguments

    Every field of `SuitcaseTaskConfig`: `obs_mode` ("full" or "sensors"), `vehicle` (SuitcaseParams),
    `desired_speed` (within [min_speed, 5] m/s), `obstacle_diameter` (within (0, 1.5 wheel_radius] m),
    `obstacle_distance` (>= 0 m) (each a (low, high) pair or one number), `control_dt` (>= 1e-4 s),
    `substeps` (an integer >= 1, with control_dt / substeps <= `simulate_suitcase`'s step limit
    `max_step(vehicle)`, 25 ms for the default case), `max_accel`, `max_brake`, `min_speed`,
    `roll_ref`, `yaw_rate_ref` (> 0), `speed_margin`, reward weights, `termination_penalty` (>= 0),
    `observe_distance` (a bool).
    Wrong types (a string for a number, 2.5 for an integer) raise TypeError, out-of-range values
    (NaN included) ValueError, both naming the argument. The vector env also takes `num_envs` (an
    integer >= 1) and `max_episode_steps` (None: 400, else an integer >= 1).

    ## Version history

    - v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs):
        config = _config(kwargs)
        self._setup(config, SuitcaseTask(config, 1), render_mode)


class SuitcaseSpeedRealisticEnv(TaskEnv):
    """
    ## Description

    `SuitcaseSpeed-v0` as a deployed controller would face it: every episode draws a new case,
    unknown to the controller, from `SUITCASE_RANGES` (docs/suitcase.md#realistic-suitcases: box
    50-78 x 35-52 x 20-30 cm, 5-23 kg, handle pulled out 35-45 cm beyond the box, hand height
    0.72-0.84 m; uniform-box inertias); the controller sees the sensor observations only
    (`obs_mode="sensors"`) with white noise (`sensor_noise=1`: `SENSOR_NOISE`, 0.002 rad/s on the
    gyro rates, 0.005 rad on the angles, 0.05 m/s on the speed and 0.05 m/s^2 on the acceleration);
    the walking pace follows the command with a first-order lag of tau = 0.2 s.

    ## Action space

    As `SuitcaseSpeed-v0`; the commanded acceleration reaches the pace through the lag (the mean of
    the lagged value over each control step is applied, trailer_gym.envs.sensors).

    ## Observation space

    `Box(-100, 100, (7,), float32)`: the six sensor entries of `SuitcaseSpeed-v0` (roll and yaw
    rates, roll and handle yaw angles, speed, desired speed) plus the walking acceleration (m/s^2,
    scale 1; the lagged pace's state), each with its noise; `observe_distance=True` appends the
    odometer (m, 10; noise 0.02 m, drawn with the others, so the other entries' noise differs from
    the env without it).

    ## Rewards

    As `SuitcaseSpeed-v0` (the same terms and bounds).

    ## Starting state

    As `SuitcaseSpeed-v0` (the same scenario draws; the case itself is drawn as above).

    ## Episode end

    As `SuitcaseSpeed-v0`.

    ## Arguments

    As `SuitcaseSpeed-v0`, with the realistic settings as defaults (`domain_randomization`,
    `sensor_noise`, `actuator_lag`, `obs_mode` can be changed by name).

    ## Version history

    - v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs):
        config = _config(kwargs, REALISTIC_DEFAULTS, "SuitcaseSpeedRealistic-v0")
        self._setup(config, SuitcaseTask(config, 1), render_mode)


class SuitcaseSpeedRealisticVectorEnv(TaskVectorEnv):
    """Native vector version of `SuitcaseSpeedRealisticEnv`."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None, **kwargs):
        self._init_task(lambda: _config(kwargs, REALISTIC_DEFAULTS, "SuitcaseSpeedRealistic-v0"), SuitcaseTask,
                        num_envs, max_episode_steps, EPISODE_STEPS, autoreset_mode, render_mode)


class SuitcaseSpeedVectorEnv(TaskVectorEnv):
    """Native vector version of `SuitcaseSpeedEnv`."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None, **kwargs):
        self._init_task(lambda: _config(kwargs), SuitcaseTask, num_envs, max_episode_steps, EPISODE_STEPS,
                        autoreset_mode, render_mode)


document_config(SuitcaseSpeedEnv, SuitcaseTaskConfig)
document_config(SuitcaseSpeedVectorEnv, SuitcaseTaskConfig, extra=VECTOR_ENV_PARAMS)
document_config(SuitcaseSpeedRealisticEnv, SuitcaseTaskConfig, REALISTIC_DEFAULTS)
document_config(SuitcaseSpeedRealisticVectorEnv, SuitcaseTaskConfig, REALISTIC_DEFAULTS, extra=VECTOR_ENV_PARAMS)
