"""Trailer environments: towing-speed control and a semi-active hitch damper."""

from __future__ import annotations

from typing import Any

from gymnasium.vector import AutoresetMode

from trailer_gym.envs.base import TaskEnv, TaskVectorEnv
from trailer_gym.envs.config import VECTOR_ENV_PARAMS, Range, build_config, document_config
from trailer_gym.envs.trailer_task import EPISODE_STEPS, TrailerTask, TrailerTaskConfig

_SPEED_DEFAULTS: dict[str, Any] = {"control": "speed"}
_DAMPER_DEFAULTS: dict[str, Any] = {"control": "damper", "desired_speed": Range(12.0, 26.0), "w_hitch_force": 0.5,
                                     "hitch_force_ref": 500.0}


# What a deployed controller faces (docs/model.md#realistic-variants): a vehicle it does not know,
# drawn per episode; sensors only, with noise; a lagged actuator.
_REALISTIC = {"obs_mode": "sensors", "domain_randomization": True, "roadworthy": True, "sensor_noise": 1.0}
_SPEED_REALISTIC_DEFAULTS = {**_SPEED_DEFAULTS, **_REALISTIC, "actuator_lag": 0.15}  # brake-pressure build-up
# the lag: a semi-active damper's response; the stroke sensor: the damper's own
_DAMPER_REALISTIC_DEFAULTS = {**_DAMPER_DEFAULTS, **_REALISTIC, "actuator_lag": 0.03, "stroke_sensor": True}


def _config(env_id: str, defaults: dict[str, Any], kwargs: dict[str, Any]) -> TrailerTaskConfig:
    return build_config(TrailerTaskConfig, env_id, defaults, kwargs, fixed={"control"})


class TrailerSpeedEnv(TaskEnv):
    """
    ## Description

    A car tows the 4-DoF trailer of Horvath & Takacs (2020) along a straight road; one wheel meets a
    cylindrical obstacle that knocks the trailer into snaking (yaw-hitch oscillation) and rocking
    (roll with alternating wheel lift-off). The agent commands the car's longitudinal acceleration.
    It should keep making progress near a desired cruising speed that lies in the trailer's unstable
    speed window, while suppressing snaking and rocking. Slowing down below the window damps the
    oscillation but costs progress; the legal limit (desired speed + 2 m/s) forbids escaping upwards.

    The default vehicle is the paper's Fig. 5 trailer *badly loaded*: the height f of its centre of
    mass above the hitch is drawn per episode from U(0.95, 1.15) m (the paper: 1.0 m). Higher loads
    widen the unstable window (7-44 m/s at f = 1.1) and make the obstacle's kick end in roll-over.
    Measured (bench/benchmark_difficulty.py, 128 episodes): without control 23 % of the episodes fail
    (roll-over or hitch overtravel) and 42 % more end in sustained snaking (|psi| > 3 deg in the last
    5 s); braking to 6 m/s at the first yaw-rate oscillation (|psi_d| > 0.05 rad/s) saves all of them,
    at 7.7 m/s mean speed.

    ## Action space

    `Box(-1, 1, (1,), float32)`: towing acceleration, a = action * 2.0 m/s^2 for action >= 0 and
    action * 6.0 m/s^2 (braking) below; the speed is kept in [5 m/s, v_des + 2 m/s] (the applied
    acceleration is reduced where it would leave that band). Out-of-range actions are clipped.

    ## Observation space

    `Box(-100, 100, (k,), float32)`, each entry the physical value divided by its scale and clipped
    to +-100 (`OBS_BOUND`; only a state far outside the model's meaning reaches it).

    `obs_mode="full"` (k = 10):

    | Num | Observation | Unit | Scale |
    |-----|-------------|------|-------|
    | 0 | yaw (hitch) angle psi | rad | 0.1 |
    | 1 | pitch theta | rad | 0.05 |
    | 2 | roll phi | rad | 0.1 |
    | 3 | lateral hitch displacement u | m | 0.05 |
    | 4-7 | rates of psi, theta, phi, u | rad/s, m/s | 0.5, 0.5, 0.5, 0.25 |
    | 8 | towing speed v | m/s | 10 |
    | 9 | desired speed v_des | m/s | 10 |

    `obs_mode="sensors"` (k = 6): what a car-trailer sensor set gives: yaw rate (0.5 rad/s), roll
    rate (0.5 rad/s), lateral acceleration of the trailer's centre of mass along its lateral axis
    (5 m/s^2; backward difference over the last 2.5 ms RK4 step), hitch angle psi (0.1 rad), speed
    and desired speed (10 m/s).

    ## Rewards

    Per step the sum of the terms reported in `info` (`reward_<term>`). Each quadratic penalty
    saturates at 25 squared reference units (`PENALTY_CAP`: 5 times its reference value), so every
    term has a fixed bound (defaults; weights are the `w_*` arguments):

    | term | formula | bounds |
    |------|---------|--------|
    | progress | `v / v_des`, v in [min_speed, v_des + speed_margin], v_des >= min_speed | [0, 1.4] (w_progress (1 + 2 / 5)) |
    | roll | `-0.5 min((phi / 10 deg)^2, 25)` | [-12.5, 0] (w_roll 25) |
    | yaw_rate | `-0.5 min((psi_d / 0.2 rad/s)^2, 25)` | [-12.5, 0] |
    | hitch | `-0.2 min((u / 0.05 m)^2, 25)` | [-5, 0] |
    | load_transfer | `-0.5 LTR^2`, LTR = min(abs(F_L - F_R) / (F_L + F_R), 1) (1 at wheel lift-off) | [-0.5, 0] |
    | hitch_force | 0 here (w_hitch_force = 0) | 0 |
    | effort | `-0.05 (a / 6 m/s^2)^2`, a in [-6, 2] m/s^2 | [-0.05, 0] |
    | termination | `-100` on the step that ends the episode by a failure (the state penalties are 0 then) | {-100, 0} |

    The total per step lies in [-100.05, 1.4] (`TrailerTaskConfig.reward_bounds()`).

    ## Starting state

    Rectilinear motion at v0 = v_des ~ U(15, 27) m/s; an obstacle of diameter d0 ~ U(0.05, 0.25) m
    under the left or right wheel (equal odds) after the wheel has travelled U(5, 20) m. All drawn
    from `reset(seed=...)`; `reset(options={...})` (a dict or None) fixes any of `v0, v_des` (v_des
    in [min_speed, 60] m/s), `d0, side, distance, load_height, vehicle` (a TrailerParams) or adds
    `perturbation` (initial_state keywords, e.g. `{"phi": 0.05}`).

    ## Episode end

    Termination: roll-over (|phi| > 35 deg, `rolled_over`), jack-knife (|psi| > 60 deg, `jackknifed`),
    pitch-over (|theta| > 30 deg, `pitched_over`), the hitch leaving its travel (|u| > 1 m,
    `hitch_overtravel`: the hitch spring-damper stands in for the car and means nothing beyond) or a
    non-finite state (`diverged`); `info["termination_cause"]` names it ("" otherwise).
    Truncation: 800 steps (40 s at 20 Hz).

    ## Arguments

    `gym.make("trailer_gym/TrailerSpeed-v0", **kwargs)` accepts every field of
    `TrailerTaskConfig` except `control` (unknown names raise TypeError): `obs_mode` ("full" or
    "sensors"), `vehicle` (TrailerParams), `load_height` (within (-h, 100] m; h the lowest drawn
    under `domain_randomization`), `desired_speed` (within [min_speed, 60] m/s, `MAX_DESIRED_SPEED`),
    `obstacle_diameter`, `obstacle_distance` (within [0, 1e4] m) ((low, high) in SI units),
    `domain_randomization` (draw mass, geometry, suspension, hitch stiffness and tyre from the
    realistic ranges of docs/model.md; a rigid hitch stays rigid), `control_dt` (0.05 s; >= 1e-4 s),
    `substeps` (20 RK4 steps; refused above the RK4 stability limit at `min_speed`, the damper task's
    at both `c1_min` and `c1_max`), `max_accel`, `max_brake` (within [0.01, 100] m/s^2), `min_speed`,
    `speed_margin` (within [0, 40] m/s: the top speed stays <= 100 m/s), the limits (`roll_limit`,
    `yaw_limit`, `pitch_limit` in rad, `hitch_limit` in m) and the reward weights and
    `termination_penalty` (within [0, 1e6], `MAX_WEIGHT`: every reward bound stays finite).
    Every value is checked where it enters: a wrong type raises TypeError and a value out of range
    ValueError, each naming the argument and its allowed range. `help(env.unwrapped.config)` lists
    the fields with their defaults.

    ## Version history

    - v0: initial version. Physics: obstacle kinks located and lift-off refined inside the RK4 step;
      reward penalties saturated; hitch travel limit (same id: the task is unchanged in intent).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs):
        config = _config("TrailerSpeed-v0", _SPEED_DEFAULTS, kwargs)
        self._setup(config, TrailerTask(config, 1), render_mode)


class TrailerHitchDamperEnv(TaskEnv):
    """
    ## Description

    The trailer of `TrailerSpeed-v0` towed at a constant speed drawn from U(12, 26) m/s (the paper's
    unstable window); the agent sets a semi-active lateral hitch damper c1(t) in [0, 20000] N s/m
    (dissipative only: it can only choose how hard to resist u_dot). The hitch force transmitted to
    the car, |k1 u + c1 u_d|, costs: a stiff damper stops the hitch motion but passes the trailer's
    sway to the car, a soft one lets snaking grow, so no constant setting is optimal.

    ## Action space

    `Box(-1, 1, (1,), float32)`: c1 = 0 + (action + 1) / 2 * 20000 N s/m.

    ## Observation space

    As `TrailerSpeed-v0` plus the current damper setting ((c1 - c1_min) / (c1_max - c1_min), in [0, 1], last entry):
    k = 11 (`obs_mode="full"`) or 7 (`"sensors"`).

    ## Rewards

    As `TrailerSpeed-v0` without progress and effort (both 0), plus hitch_force
    `-0.5 min((F_hitch / 500 N)^2, 25)` in [-12.5, 0]. The total per step lies in [-100, 0].
    Measured (bench/benchmark_difficulty.py, 128 episodes): c1 = 0 fails 73 % of the episodes; the
    best constant damper (2000-4000 N s/m) returns -6.7 on average; the on-off law "c1_max while the
    hitch moves away from the centre, c1_min otherwise" returns -3.6: no constant setting is optimal.

    ## Starting state

    As `TrailerSpeed-v0` (v0 = v_des, the towing speed).

    ## Episode end

    As `TrailerSpeed-v0` (a stopped trailer cannot occur: the speed is constant).

    ## Arguments

    As `TrailerSpeed-v0`; `c1_min`, `c1_max` set the damper range.

    ## Version history

    - v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs):
        config = _config("TrailerHitchDamper-v0", _DAMPER_DEFAULTS, kwargs)
        self._setup(config, TrailerTask(config, 1), render_mode)


REALISTIC_DOC = """
    ## Description

    `{base}` as a deployed controller would face it: every episode draws a new vehicle, unknown to
    the controller, from the realistic ranges of docs/model.md#realistic-parameter-ranges (mass
    500-3500 kg, towing length, hitch offset e, load box and so the inertias, track, strut height,
    suspension, hitch stiffness, tyre cornering stiffness; the load height f as in `{base}`), redrawn
    where the combination would snake even at the lowest towing speed of 5 m/s (`roadworthy`: about
    half of the raw draws do, mostly heavy trailers on a soft hitch, and no speed law could then
    help), and redrawn where the env's fixed RK4 substep cannot integrate it stably at its lowest
    speed (`TrailerTaskConfig.rk4_unstable`: a light trailer on a stiff damper; about 0.2 % of the
    damper variant's draws, none of the speed variant's in 3000); the controller sees the sensor
    observations only (`obs_mode="sensors"`) with white noise
    (`sensor_noise=1`: the standard deviations of `SENSOR_NOISE`, e.g. 0.002 rad/s on the rates,
    0.05 m/s^2 on the accelerations, 0.003 rad on the hitch angle, 0.05 m/s on the speed); and its
    actuator responds with a first-order lag of {lag_text}.

    ## Action space

    As `{base}`; the command reaches the vehicle through the lag (the mean of the lagged actuator over
    each control step is applied, trailer_gym.envs.sensors).

    ## Observation space

    {obs_text}

    ## Rewards

    As `{base}` (the same reward terms and bounds).

    ## Starting state

    As `{base}` (the same scenario draws; the vehicle drawn as above).

    ## Episode end

    As `{base}` (the same limits).

    ## Arguments

    As `{base}`; the realistic settings are the defaults here and can be changed by name
    (`sensor_noise`, `actuator_lag`, `domain_randomization`, `obs_mode`).

    ## Version history

    - v0: initial version. Since the 2026-12-25 round a drawn vehicle the RK4 substep cannot integrate is
      redrawn (before, held at c1_max, e.g. validation episode 10085 of the damper variant returned -9223
      instead of about -2.6, with no termination); an episode whose first draw passes is unchanged, as are
      all 100 test-block episodes.
    """


class TrailerSpeedRealisticEnv(TaskEnv):
    __doc__ = REALISTIC_DOC.format(
        base="TrailerSpeed-v0", lag_text="tau = 0.15 s (the build-up of brake pressure and engine torque)",
        obs_text="`Box(-100, 100, (7,), float32)`: the six sensor entries of `TrailerSpeed-v0` (yaw rate, roll "
                 "rate, lateral acceleration, hitch angle, speed, desired speed) plus the applied acceleration "
                 "(scale 2 m/s^2; a lagged drive's state, as an accelerometer gives it), each with its noise.")
    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs):
        config = _config("TrailerSpeedRealistic-v0", _SPEED_REALISTIC_DEFAULTS, kwargs)
        self._setup(config, TrailerTask(config, 1), render_mode)


class TrailerHitchDamperRealisticEnv(TaskEnv):
    __doc__ = REALISTIC_DOC.format(
        base="TrailerHitchDamper-v0", lag_text="tau = 0.03 s (a semi-active damper's response time)",
        obs_text="`Box(-100, 100, (9,), float32)`: the sensor entries of `TrailerHitchDamper-v0` (yaw rate, roll "
                 "rate, lateral acceleration, hitch angle, speed, desired speed), the damper's own stroke sensor "
                 "(`stroke_sensor`: the hitch displacement u, scale 0.05 m, and its rate u_d, 0.25 m/s) and the "
                 "applied damper setting, with noise on the measured ones.")
    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs):
        config = _config("TrailerHitchDamperRealistic-v0", _DAMPER_REALISTIC_DEFAULTS, kwargs)
        self._setup(config, TrailerTask(config, 1), render_mode)


class _TrailerVectorEnv(TaskVectorEnv):
    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    _env_id = ""
    _defaults: dict[str, Any] = {}

    def __init__(self, num_envs: int, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None, **kwargs):
        self._init_task(lambda: _config(self._env_id, self._defaults, kwargs), TrailerTask, num_envs, max_episode_steps,
                        EPISODE_STEPS, autoreset_mode, render_mode)


class TrailerSpeedVectorEnv(_TrailerVectorEnv):
    """Native vector version of `TrailerSpeedEnv` (same arguments plus num_envs, autoreset_mode)."""

    _env_id, _defaults = "TrailerSpeed-v0", _SPEED_DEFAULTS


class TrailerHitchDamperVectorEnv(_TrailerVectorEnv):
    """Native vector version of `TrailerHitchDamperEnv`."""

    _env_id, _defaults = "TrailerHitchDamper-v0", _DAMPER_DEFAULTS


class TrailerSpeedRealisticVectorEnv(_TrailerVectorEnv):
    """Native vector version of `TrailerSpeedRealisticEnv`."""

    _env_id, _defaults = "TrailerSpeedRealistic-v0", _SPEED_REALISTIC_DEFAULTS


class TrailerHitchDamperRealisticVectorEnv(_TrailerVectorEnv):
    """Native vector version of `TrailerHitchDamperRealisticEnv`."""

    _env_id, _defaults = "TrailerHitchDamperRealistic-v0", _DAMPER_REALISTIC_DEFAULTS


document_config(TrailerSpeedEnv, TrailerTaskConfig, _SPEED_DEFAULTS, {"control"})
document_config(TrailerHitchDamperEnv, TrailerTaskConfig, _DAMPER_DEFAULTS, {"control"})
document_config(TrailerSpeedVectorEnv, TrailerTaskConfig, _SPEED_DEFAULTS, {"control"}, VECTOR_ENV_PARAMS)
document_config(TrailerHitchDamperVectorEnv, TrailerTaskConfig, _DAMPER_DEFAULTS, {"control"}, VECTOR_ENV_PARAMS)
document_config(TrailerSpeedRealisticEnv, TrailerTaskConfig, _SPEED_REALISTIC_DEFAULTS, {"control"})
document_config(TrailerHitchDamperRealisticEnv, TrailerTaskConfig, _DAMPER_REALISTIC_DEFAULTS, {"control"})
document_config(TrailerSpeedRealisticVectorEnv, TrailerTaskConfig, _SPEED_REALISTIC_DEFAULTS, {"control"},
                VECTOR_ENV_PARAMS)
document_config(TrailerHitchDamperRealisticVectorEnv, TrailerTaskConfig, _DAMPER_REALISTIC_DEFAULTS, {"control"},
                VECTOR_ENV_PARAMS)
