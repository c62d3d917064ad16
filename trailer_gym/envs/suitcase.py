"""Suitcase environment: the puller controls the walking acceleration of the rocking suitcase."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numba
import numpy as np
from gymnasium.vector import AutoresetMode

from trailer_gym.common.validation import boolean, integer, one_of, real
from trailer_gym.common.status import Status
from trailer_gym.suitcase import spatial as S
from trailer_gym.suitcase.params import SuitcaseParams, randomized_suitcase
from trailer_gym.suitcase.simulation import NO_OBSTACLE, SIDES, SuitcaseObstacle, max_step, suitcase_initial_state
from trailer_gym.envs.sensors import ActuatorLag, SensorNoise
from trailer_gym.envs.base import VECTOR_ENV_PARAMS, TaskEnv, TaskVectorEnv, build_config, document_config
from trailer_gym.envs.trailer_task import OBS_BOUND, Range, range_field

REWARD_TERMS = ("progress", "roll", "yaw_rate", "effort", "termination")
_REWARD_KEYS = tuple(f"reward_{t}" for t in REWARD_TERMS)
EPISODE_STEPS = 400  # 20 s at 20 Hz
MAX_EVENTS = 256  # per member and control step
MAX_DESIRED_SPEED = 5.0  # [m/s] a run; the basin of a 3 m/s walk is already below 1 mm (README)
# saturation of the quadratic reward terms (they keep their meaning below these; bounds: reward_bounds)
ROLL_SATURATION = math.pi / 2  # [rad] the suitcase lies on its side
YAW_RATE_SATURATION = 10.0  # [rad/s] far beyond any rocking (fuzzed episodes stay below 5 rad/s)


@dataclass(frozen=True)
class SuitcaseTaskConfig:
    """Scenario, control and reward of the suitcase task (SI units; see SuitcaseSpeedEnv)."""

    obs_mode: str = "full"  # "full" state or "sensors" (gyro rates, roll and yaw angles, speeds)
    vehicle: SuitcaseParams = field(default_factory=SuitcaseParams)  # the suitcase (default cabin case)
    desired_speed: Range = range_field(1.0, 2.0)  # [m/s] brisk walking
    obstacle_diameter: Range = range_field(0.005, 0.04)  # [m] (< 1.5 wheel radii)
    obstacle_distance: Range = range_field(0.3, 2.0)  # [m] walked by the wheel before the bump
    control_dt: float = 0.05  # [s] 20 Hz
    substeps: int = 10  # 5 ms RK4 steps; events are located inside them
    max_accel: float = 1.0  # [m/s^2] at action +1
    max_brake: float = 1.5  # [m/s^2] at action -1
    min_speed: float = 0.2  # [m/s] slowest walk
    speed_margin: float = 0.5  # [m/s] above the desired speed
    w_progress: float = 1.0
    w_roll: float = 0.5
    w_yaw_rate: float = 0.2
    w_effort: float = 0.05
    termination_penalty: float = 100.0  # reward on the step that ends the episode by a failure is -this
    roll_ref: float = math.radians(10.0)  # [rad] penalty scale of roll
    yaw_rate_ref: float = 1.0  # [rad/s] penalty scale of the yaw rate
    domain_randomization: bool = False  # draw the case per episode from SUITCASE_RANGES (docs/suitcase.md#realistic-suitcases)
    sensor_noise: float = 0.0  # multiple of SENSOR_NOISE added to the observations (0: exact; realistic id: 1)
    actuator_lag: float = 0.0  # [s] first-order lag of the walker's pace (0: instant; realistic id: 0.2)

    def __post_init__(self):
        one_of("obs_mode", self.obs_mode, ("full", "sensors"))
        if not isinstance(self.vehicle, SuitcaseParams):
            raise TypeError(f"vehicle must be a SuitcaseParams, got {type(self.vehicle).__name__}")
        for name in ("control_dt", "max_accel", "max_brake", "min_speed", "roll_ref", "yaw_rate_ref"):
            real(name, getattr(self, name), 0.0, None, low_open=True)
        for name in ("speed_margin", "termination_penalty", "w_progress", "w_roll", "w_yaw_rate", "w_effort"):
            real(name, getattr(self, name), 0.0, None)
        integer("substeps", self.substeps, 1)
        boolean("domain_randomization", self.domain_randomization)
        real("sensor_noise", self.sensor_noise, 0.0, 100.0, unit="(multiple of SENSOR_NOISE)")
        real("actuator_lag", self.actuator_lag, 0.0, 10.0, unit="s")
        for name in ("desired_speed", "obstacle_diameter", "obstacle_distance"):
            if not isinstance(getattr(self, name), Range):
                raise TypeError(f"{name} must be a Range or a (low, high) pair, got {getattr(self, name)!r}")
        if not (self.min_speed <= self.desired_speed.low and self.desired_speed.high <= MAX_DESIRED_SPEED):
            raise ValueError(f"desired_speed must lie in [min_speed, {MAX_DESIRED_SPEED}] = [{self.min_speed}, "
                             f"{MAX_DESIRED_SPEED}] m/s, got {self.desired_speed}")
        if not (self.obstacle_diameter.low > 0 and self.obstacle_diameter.high <= 1.5 * self.vehicle.wheel_radius):
            raise ValueError(f"obstacle_diameter must lie in (0, 1.5 wheel_radius] = (0, "
                             f"{1.5 * self.vehicle.wheel_radius}] m, got {self.obstacle_diameter}")
        if not self.obstacle_distance.low >= 0:
            raise ValueError(f"obstacle_distance must lie in [0, inf) m, got {self.obstacle_distance}")
        limit = max_step(self.vehicle)
        if not self.control_dt / self.substeps <= limit:
            raise ValueError(f"control_dt / substeps must be <= {limit:.4g} s (simulate_suitcase's step limit for "
                             f"this vehicle), got {self.control_dt} / {self.substeps}; raise substeps to at least "
                             f"{math.ceil(self.control_dt / limit)}")

    def reward_bounds(self) -> dict[str, tuple[float, float]]:
        """[low, high] of every per-step reward term and of their sum (see SuitcaseSpeedEnv, Rewards).

        progress = w_progress v / v_des with min_speed <= v <= v_des + speed_margin after every step;
        roll and yaw_rate are quadratic in phi and omega_z saturated at ROLL_SATURATION and
        YAW_RATE_SATURATION; |a| <= max(max_accel, max_brake) (the speed starts inside the same band);
        termination = -termination_penalty or 0.
        """
        progress = self.w_progress * (1.0 + self.speed_margin / self.min_speed)
        roll = self.w_roll * (ROLL_SATURATION / self.roll_ref) ** 2
        yaw = self.w_yaw_rate * (YAW_RATE_SATURATION / self.yaw_rate_ref) ** 2
        effort = self.w_effort * (max(self.max_accel, self.max_brake) / self.max_brake) ** 2
        return {"progress": (0.0, progress), "roll": (-roll, 0.0), "yaw_rate": (-yaw, 0.0), "effort": (-effort, 0.0),
                "termination": (-self.termination_penalty, 0.0),
                "total": (-(max(roll + yaw, self.termination_penalty) + effort), progress)}

    @classmethod
    def field_names(cls) -> set[str]:
        return {f.name for f in dataclasses.fields(cls)}


@numba.njit(cache=True)
def _advance_serial(Y, modes, times, dt, n_steps, accel, P, O, events, n_events, status, active):
    stats = np.zeros(1, dtype=np.int64)  # painleve count (not used here)
    for j in range(Y.shape[0]):
        n_events[j] = 0
        if not active[j]:
            continue
        mode, t, ne, st = S.advance_inplace(Y[j], modes[j], times[j], dt, n_steps, accel[j], 0.0, P[j], O[j],
                                             events[j], 0, stats)
        modes[j], times[j], n_events[j], status[j] = mode, t, ne, st


@numba.njit(cache=True, parallel=True)
def _advance_parallel(Y, modes, times, dt, n_steps, accel, P, O, events, n_events, status, active):
    for j in numba.prange(Y.shape[0]):
        n_events[j] = 0
        if active[j]:
            stats = np.zeros(1, dtype=np.int64)
            mode, t, ne, st = S.advance_inplace(Y[j], modes[j], times[j], dt, n_steps, accel[j], 0.0, P[j], O[j],
                                                 events[j], 0, stats)
            modes[j], times[j], n_events[j], status[j] = mode, t, ne, st


PARALLEL_MIN_MEMBERS = 32  # members are independent: both variants give the same numbers


def _advance_batch(Y, modes, times, dt, n_steps, accel, P, O, events, n_events, status, active):
    if Y.shape[0] >= PARALLEL_MIN_MEMBERS and numba.get_num_threads() > 1:
        _advance_parallel(Y, modes, times, dt, n_steps, accel, P, O, events, n_events, status, active)
    else:
        _advance_serial(Y, modes, times, dt, n_steps, accel, P, O, events, n_events, status, active)


@numba.njit(cache=True)
def _observables(Y, modes, accel, P, O, out):
    """psi, theta, phi, body angular velocity (3), normal forces (2) per member."""
    for j in range(Y.shape[0]):
        psi, theta, phi, _, _, nR, nL, _ = S.observe(Y[j], modes[j], accel[j], 0.0, P[j], O[j])
        R = S.rotation((Y[j, 0], Y[j, 1], Y[j, 2], Y[j, 3]))
        wb = S.matTvec(R, (Y[j, 4], Y[j, 5], Y[j, 6]))
        out[j, 0], out[j, 1], out[j, 2] = psi, theta, phi
        out[j, 3], out[j, 4], out[j, 5] = wb
        out[j, 6], out[j, 7] = nR, nL


RAW_COLUMNS = ("psi", "theta", "phi", "omega_x", "omega_y", "omega_z", "v", "v_des", "right_down", "left_down", "accel")
# White-noise standard deviation at sensor_noise = 1 (SI units; phone-grade MEMS gyro and accelerometer, an
# attitude estimate, a wheel-speed count at 20 Hz; docs/suitcase.md#realistic-suitcases)
SENSOR_NOISE = {"psi": 0.005, "theta": 0.005, "phi": 0.005, "omega_x": 0.002, "omega_y": 0.002, "omega_z": 0.002,
                "v": 0.05, "v_des": 0.0, "right_down": 0.0, "left_down": 0.0, "accel": 0.05}


@numba.njit(cache=True)
def _fill_observations(obs, Y, v_des, accel, modes, pitch0, index, scale, bound, out):
    """out[j, i] = RAW_COLUMNS[index[i]] / scale[i], finite and clipped to +-bound."""
    for j in range(Y.shape[0]):
        for i in range(index.shape[0]):
            k = index[i]
            if k < 6:
                value = obs[j, k] - (pitch0[j] if k == 1 else 0.0)
            elif k == 6:
                value = Y[j, 8]
            elif k == 7:
                value = v_des[j]
            elif k == 10:
                value = accel[j]
            else:
                value = float((modes[j] >> (k - 8)) & 1)
            value /= scale[i]
            if not math.isfinite(value):
                value = 0.0
            out[j, i] = min(max(value, -bound), bound)


class SuitcaseTask:
    OBS_FULL = ("psi", "theta", "phi", "omega_x", "omega_y", "omega_z", "v", "v_des", "right_down", "left_down")
    OBS_SENSORS = ("omega_x", "omega_z", "phi", "psi", "v", "v_des")
    SCALES = {"psi": 0.2, "theta": 0.2, "phi": 0.2, "omega_x": 2.0, "omega_y": 2.0, "omega_z": 2.0, "v": 1.0,
              "v_des": 1.0, "right_down": 1.0, "left_down": 1.0, "accel": 1.0}

    def __init__(self, config: SuitcaseTaskConfig, n: int):
        self.config, self.n = config, n
        self.params = np.tile(config.vehicle.to_array(), (n, 1))  # per member: drawn with domain_randomization
        self._pitch0 = np.full(n, config.vehicle.pitch0)
        self.Y = np.tile(suitcase_initial_state(config.vehicle, config.desired_speed.low), (n, 1))
        self.modes = np.full(n, S.BOTH, dtype=np.int64)
        self.times = np.zeros(n)
        self.O = np.tile(NO_OBSTACLE, (n, 1))
        self.v_des = np.full(n, config.desired_speed.low)
        self.accel = np.zeros(n)
        self.status = np.zeros(n, dtype=np.int64)
        self._events = np.zeros((n, MAX_EVENTS, 3))
        self._n_events = np.zeros(n, dtype=np.int64)
        self._obs = np.zeros((n, 8))
        self._terms = np.zeros((n, len(REWARD_TERMS)))
        self._reward = np.zeros(n)
        self._impacts = np.zeros(n, dtype=np.int64)
        self._failed = np.zeros(n, dtype=bool)
        self._d0 = np.zeros(n)
        self.episode = [dict() for _ in range(n)]
        names = self.OBS_FULL if config.obs_mode == "full" else self.OBS_SENSORS
        names += ("accel",) if config.actuator_lag > 0 else ()  # a lagged pace: its acceleration is state
        self.obs_names = names
        self._scales = np.array([self.SCALES[k] for k in names])
        raw = {name: i for i, name in enumerate(RAW_COLUMNS)}
        self._obs_index = np.array([raw[name] for name in names])
        self._reward_constants = np.array([config.w_progress, config.w_roll, config.roll_ref, config.w_yaw_rate,
                                           config.yaw_rate_ref, config.w_effort, config.max_brake,
                                           config.termination_penalty, ROLL_SATURATION, YAW_RATE_SATURATION,
                                           max(config.max_accel, config.max_brake)])
        self.observation_space = gym.spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(len(names),), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._noise = SensorNoise([config.sensor_noise * SENSOR_NOISE[k] / self.SCALES[k] for k in names], n)
        self._lag = ActuatorLag(config.actuator_lag, config.control_dt, n, 0.0)
        self._refresh()

    def _refresh(self) -> None:
        _observables(self.Y, self.modes, self.accel, self.params, self.O, self._obs)

    def observe(self) -> np.ndarray:
        out = np.empty((self.n, len(self._obs_index)), dtype=np.float32)
        _fill_observations(self._obs, self.Y, self.v_des, self.accel, self.modes, self._pitch0, self._obs_index,
                           self._scales, OBS_BOUND, out)
        return self._noise.add(out, OBS_BOUND)

    def reset_member(self, i: int, rng: np.random.Generator, options: dict | None) -> None:
        cfg = self.config
        opts = _reset_options(options)
        vehicle = randomized_suitcase(cfg.vehicle, rng) if cfg.domain_randomization else cfg.vehicle
        v_des = cfg.desired_speed.sample(rng)
        d0 = cfg.obstacle_diameter.sample(rng)
        side = "left" if rng.random() < 0.5 else "right"
        distance = cfg.obstacle_distance.sample(rng)
        v_des = real("reset option v_des", opts.get("v_des", v_des), cfg.min_speed, MAX_DESIRED_SPEED, unit="m/s")
        v0 = real("reset option v0", opts.get("v0", v_des), cfg.min_speed, v_des + cfg.speed_margin,
                  unit="m/s (min_speed to v_des + speed_margin)")
        d0 = real("reset option d0", opts.get("d0", d0), 0.0, 1.5 * cfg.vehicle.wheel_radius,
                  unit="m (0: no obstacle; at most 1.5 wheel_radius)")
        side = one_of("reset option side", opts.get("side", side), tuple(SIDES))
        distance = real("reset option distance", opts.get("distance", distance), 0.0, None, unit="m")
        lift = real("reset option lift", opts.get("lift", 0.0), 0.0, None, unit="m")
        try:
            self.Y[i] = suitcase_initial_state(vehicle, v0, lift=lift)
        except ValueError as err:
            raise ValueError(f"reset option {err}") from None
        self.params[i], self._pitch0[i] = vehicle.to_array(), vehicle.pitch0
        self.O[i] = SuitcaseObstacle(d0, side, distance).to_array(vehicle) if d0 > 0 else NO_OBSTACLE
        touching = S.touching_wheels(self.Y[i], self.params[i], self.O[i])
        self.modes[i] = S.consistent_mode(self.Y[i], touching, 0.0, 0.0, self.params[i], self.O[i])[0]
        self.times[i] = 0.0
        self.v_des[i] = v_des
        self.accel[i] = 0.0
        self.status[i] = S.OK
        self.episode[i] = {"v0": v0, "v_des": v_des, "d0": d0, "side": side, "distance": distance}
        self._d0[i] = d0
        self._lag.reset(i)
        self._noise.reset(i, rng)  # after the episode's draws: noise never shifts them
        self._refresh()

    def member_info(self, i: int) -> dict:
        info = {f"reward_{t}": 0.0 for t in REWARD_TERMS}
        info.update(termination_cause="", speed=float(self.Y[i, 8]), v_des=float(self.v_des[i]),
                    obstacle_d0=float(self.episode[i].get("d0", 0.0)), impacts=0, acceleration=0.0)
        return info

    def step(self, actions: np.ndarray, active: np.ndarray):
        cfg = self.config
        act = actions[:, 0]
        a = np.where(act >= 0, act * cfg.max_accel, act * cfg.max_brake)
        if self._lag.active:
            a = self._lag.apply(a, active)
        v = self.Y[:, 8]
        v_next = np.clip(v + a * cfg.control_dt, cfg.min_speed, self.v_des + cfg.speed_margin)
        self.accel = np.where(active, (v_next - v) / cfg.control_dt, 0.0)
        status = self.status.copy()
        status[active] = S.OK
        _advance_batch(self.Y, self.modes, self.times, cfg.control_dt / cfg.substeps, cfg.substeps, self.accel,
                       self.params, self.O, self._events, self._n_events, status, active)
        failed = active & (status != S.OK)
        self.status = np.where(active, status, self.status)
        bad = failed & ~np.all(np.isfinite(self.Y), axis=1)
        if bad.any():  # keep the observation finite; the episode ends here
            self.Y[bad] = np.nan_to_num(self.Y[bad], nan=0.0, posinf=0.0, neginf=0.0)
            self.Y[bad, 0] = 1.0
        self._refresh()
        _rewards(self.Y, self._obs, self.accel, self.v_des, failed, active, self._events, self._n_events,
                 self._reward_constants, self._terms, self._reward, self._impacts)
        self._failed = failed
        self._noise.draw(active)
        return self._reward.copy(), failed.copy()

    def _cause(self, i: int) -> str:
        if not self._failed[i]:
            return ""
        return Status(S.STATUS_NAMES[self.status[i]])  # "rolled_over" (== "tipped_over", the former word)

    def step_infos(self) -> dict[str, np.ndarray]:
        infos = {name: self._terms[:, t].copy() for t, name in enumerate(_REWARD_KEYS)}
        infos.update(termination_cause=np.array([self._cause(i) for i in range(self.n)], dtype=object),
                     speed=self.Y[:, 8].copy(), v_des=self.v_des.copy(), obstacle_d0=self._d0.copy(),
                     impacts=self._impacts.copy(), acceleration=self.accel.copy())
        return infos

    def step_info(self, i: int) -> dict:
        terms = self._terms[i].tolist()
        info = {name: terms[t] for t, name in enumerate(_REWARD_KEYS)}
        info.update(termination_cause=self._cause(i), speed=float(self.Y[i, 8]), v_des=float(self.v_des[i]),
                    obstacle_d0=float(self._d0[i]), impacts=int(self._impacts[i]), acceleration=float(self.accel[i]))
        return info



RESET_OPTIONS = ("v0", "v_des", "d0", "side", "distance", "lift")


def _reset_options(options) -> dict:
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"reset options must be a dict or None, got {type(options).__name__}")
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise ValueError(f"unknown reset option(s) {sorted(map(str, unknown))}; allowed: {', '.join(RESET_OPTIONS)}")
    return dict(options)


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
    reaches it). `obs_mode="full"` (k = 10): handle yaw
    psi (rad, 0.2), pitch from the nominal theta - theta0 (rad, 0.2), roll phi (rad, 0.2), body
    angular velocity x, y, z (rad/s, 2), walking speed v and desired speed (m/s, 1), right / left wheel
    on the ground (0 or 1). `obs_mode="sensors"` (k = 6): the gyro's roll and yaw rates (body x, z;
    rad/s, 2), roll and handle yaw angles (rad, 0.2), speed and desired speed (m/s, 1).

    ## Rewards

    Sum of the `info["reward_<term>"]` terms, each bounded by a constant (`config.reward_bounds()`;
    defaults in brackets): progress `v / v_des` in [0, w_progress (1 + speed_margin / min_speed)]
    ([0, 3.5]; <= 1.5 for the default v_des >= 1 m/s): the speed stays in [min_speed, v_des +
    speed_margin]; roll `-0.5 (min(|phi|, 90 deg) / 10 deg)^2` in [-w_roll (90 deg / roll_ref)^2, 0]
    ([-40.5, 0]); yaw_rate `-0.2 (min(|omega_z|, 10 rad/s) / 1 rad/s)^2` in [-w_yaw_rate (10 rad/s /
    yaw_rate_ref)^2, 0] ([-20, 0]); effort `-0.05 (a / 1.5 m/s^2)^2` in [-w_effort (max(max_accel,
    max_brake) / max_brake)^2, 0] ([-0.05, 0]); termination `-100` (termination_penalty) when the
    suitcase tips over or the simulation diverges, else 0. roll and yaw_rate are 0 at a terminating
    step. Total in [-(max(roll + yaw_rate bounds, termination_penalty) + effort bound), progress bound]
    ([-100.05, 3.5]). The saturations (90 deg: the case lies on its side; 10 rad/s: fuzzed episodes
    stay below 7 rad/s) leave the terms unchanged in every state an episode really reaches.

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
    `obstacle_distance` (>= 0 m) (each a (low, high) pair or one number), `control_dt` (> 0 s),
    `substeps` (an integer >= 1, with control_dt / substeps <= `simulate_suitcase`'s step limit
    `max_step(vehicle)`, 25 ms for the default case), `max_accel`, `max_brake`, `min_speed`,
    `roll_ref`, `yaw_rate_ref` (> 0), `speed_margin`, reward weights, `termination_penalty` (>= 0).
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
    scale 1; the lagged pace's state), each with its noise.

    ## Rewards, Starting state, Episode end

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


@numba.njit(cache=True)
def _rewards(Y, obs, accel, v_des, failed, active, events, n_events, k, terms, reward, impacts):
    """Reward terms (REWARD_TERMS order), their sum and the impacts of the last step, per member."""
    w_prog, w_roll, roll_ref, w_yaw, yaw_ref, w_eff, max_brake, penalty = k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7]
    roll_sat, yaw_sat, max_a = k[8], k[9], k[10]
    for j in range(Y.shape[0]):
        for t in range(terms.shape[1]):
            terms[j, t] = 0.0
        reward[j] = 0.0
        impacts[j] = 0
        if not active[j]:
            continue
        for e in range(n_events[j]):
            if events[j, e, 1] == S.IMPACT:
                impacts[j] += 1
        terms[j, 0] = w_prog * Y[j, 8] / v_des[j]
        if failed[j]:
            terms[j, 4] = -penalty
        else:
            terms[j, 1] = -w_roll * (min(abs(obs[j, 2]), roll_sat) / roll_ref) ** 2
            terms[j, 2] = -w_yaw * (min(abs(obs[j, 5]), yaw_sat) / yaw_ref) ** 2
        terms[j, 3] = -w_eff * (min(abs(accel[j]), max_a) / max_brake) ** 2  # min: rounding of (v1 - v0) / dt
        total = 0.0
        for t in range(terms.shape[1]):
            if not math.isfinite(terms[j, t]):
                terms[j, t] = 0.0
            total += terms[j, t]
        reward[j] = total
