"""The batched suitcase task: the puller controls the walking acceleration of the rocking suitcase.

Pure arrays over n members on the event-driven model of ``trailer_gym.suitcase.spatial``; the
Gymnasium classes in ``trailer_gym.envs.suitcase`` are thin shells over it.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import gymnasium as gym
import numba
import numpy as np

from trailer_gym.common.status import Status
from trailer_gym.common.validation import boolean, integer, one_of, real
from trailer_gym.envs.config import OBS_BOUND, Range, range_field
from trailer_gym.envs.scene import Scene, suitcase_scene
from trailer_gym.envs.sensors import ActuatorLag, SensorNoise
from trailer_gym.suitcase import spatial as S
from trailer_gym.suitcase.params import SuitcaseParams, randomized_suitcase
from trailer_gym.suitcase.simulation import NO_OBSTACLE, SIDES, SuitcaseObstacle, max_step, suitcase_initial_state

REWARD_TERMS = ("progress", "roll", "yaw_rate", "effort", "termination")
T = enum.IntEnum("SuitcaseRewardTerm", REWARD_TERMS, start=0)  # column of each term in the terms array
# the values _rewards reads, in the order of SuitcaseTask's reward constants
REWARD_CONSTANTS = ("w_progress", "w_roll", "roll_ref", "w_yaw_rate", "yaw_rate_ref", "w_effort", "max_brake",
                    "termination_penalty", "roll_saturation", "yaw_rate_saturation", "max_acceleration")
K = enum.IntEnum("SuitcaseRewardConstant", REWARD_CONSTANTS, start=0)
_REWARD_KEYS = tuple(f"reward_{t}" for t in REWARD_TERMS)
EPISODE_STEPS = 400  # 20 s at 20 Hz
MAX_EVENTS = 256  # per member and control step
MAX_DESIRED_SPEED = 5.0  # [m/s] a run; the basin of a 3 m/s walk is already below 1 mm (README)
# saturation of the quadratic reward terms (they keep their meaning below these; bounds: reward_bounds)
ROLL_SATURATION = math.pi / 2  # [rad] the suitcase lies on its side
YAW_RATE_SATURATION = 10.0  # [rad/s] far beyond any rocking (fuzzed episodes: |omega| below 7 rad/s, bench/fuzz_envs.py --wheels)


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
    # The reward's weights and scales are this task's design, chosen (not tuned), as the trailer task's.
    w_progress: float = 1.0  # weight of the reward term progress (the unit: 1 per step at v = v_des)
    w_roll: float = 0.5  # weight of the reward term roll (chosen: half a step's progress at roll_ref)
    w_yaw_rate: float = 0.2  # weight of the reward term yaw_rate (chosen: the handle's yaw is the walker's to bear)
    w_effort: float = 0.05  # weight of the reward term effort (chosen: a tie-breaker, 1/20 step at full braking)
    termination_penalty: float = 100.0  # reward on the step that ends the episode by a failure is -this (chosen: 5 s of progress)
    roll_ref: float = math.radians(10.0)  # [rad] penalty scale of roll (chosen: a rocking the walker notices)
    yaw_rate_ref: float = 1.0  # [rad/s] penalty scale of the yaw rate (chosen: a wobble of the handle)
    domain_randomization: bool = False  # draw the case per episode from SUITCASE_RANGES (docs/suitcase.md#realistic-suitcases)
    sensor_noise: float = 0.0  # multiple of SENSOR_NOISE added to the observations (0: exact; realistic id: 1)
    actuator_lag: float = 0.0  # [s] first-order lag of the walker's pace (0: instant; realistic id: 0.2)
    observe_distance: bool = False  # append the distance walked (an odometer): the only sign that the bump is behind

    def __post_init__(self):
        one_of("obs_mode", self.obs_mode, ("full", "sensors"))
        if not isinstance(self.vehicle, SuitcaseParams):
            raise TypeError(f"vehicle must be a SuitcaseParams, got {type(self.vehicle).__name__}")
        for name in ("control_dt", "max_accel", "max_brake", "min_speed", "roll_ref", "yaw_rate_ref"):
            real(name, getattr(self, name), 0.0, None, low_open=True)
        # 1e-4 s: 10 kHz, past any walker's pace control (as the trailer env's MIN_CONTROL_DT); keeps
        # render_fps = round(1 / control_dt) finite (1e-320 s overflowed in envs/base.py _setup)
        real("control_dt", self.control_dt, 1e-4, None, unit="s (10 kHz at most)")
        for name in ("speed_margin", "termination_penalty", "w_progress", "w_roll", "w_yaw_rate", "w_effort"):
            real(name, getattr(self, name), 0.0, None)
        integer("substeps", self.substeps, 1)
        boolean("domain_randomization", self.domain_randomization)
        boolean("observe_distance", self.observe_distance)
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


# columns of a state row Y (spatial.N_STATE): quaternion (w, x, y, z), omega (ground frame), X_A, v, u_A, u_A_d
QUATERNION, HAND_X, SPEED, HAND_Y = slice(0, 4), 7, 8, 9
# columns of _observables' rows (SuitcaseTask.observables): angles, body angular velocity, normal loads
OBSERVABLE_NAMES = ("psi", "theta", "phi", "omega_x", "omega_y", "omega_z", "load_right", "load_left")
OB = enum.IntEnum("SuitcaseObservable", OBSERVABLE_NAMES, start=0)
ANGLES, NORMAL_LOADS = slice(0, 3), slice(6, 8)
RAW_COLUMNS = ("psi", "theta", "phi", "omega_x", "omega_y", "omega_z", "v", "v_des", "right_down", "left_down", "accel",
               "distance")
# White-noise standard deviation at sensor_noise = 1 (SI units; phone-grade MEMS gyro and accelerometer, an
# attitude estimate, a wheel-speed count at 20 Hz; docs/suitcase.md#realistic-suitcases)
SENSOR_NOISE = {"psi": 0.005, "theta": 0.005, "phi": 0.005, "omega_x": 0.002, "omega_y": 0.002, "omega_z": 0.002,
                "v": 0.05, "v_des": 0.0, "right_down": 0.0, "left_down": 0.0, "accel": 0.05, "distance": 0.02}


@numba.njit(cache=True)
def _fill_observations(obs, Y, v_des, accel, modes, pitch0, x0, index, scale, bound, out):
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
            elif k == 11:
                value = Y[j, HAND_X] - x0[j]  # walked since the episode's start
            else:
                value = float((modes[j] >> (k - 8)) & 1)
            value /= scale[i]
            if not math.isfinite(value):
                value = 0.0
            out[j, i] = min(max(value, -bound), bound)


class SuitcaseTask:
    """n suitcases under one SuitcaseTaskConfig (see module docstring)."""

    OBS_FULL = ("psi", "theta", "phi", "omega_x", "omega_y", "omega_z", "v", "v_des", "right_down", "left_down")
    OBS_SENSORS = ("omega_x", "omega_z", "phi", "psi", "v", "v_des")
    SCALES = {"psi": 0.2, "theta": 0.2, "phi": 0.2, "omega_x": 2.0, "omega_y": 2.0, "omega_z": 2.0, "v": 1.0,
              "v_des": 1.0, "right_down": 1.0, "left_down": 1.0, "accel": 1.0, "distance": 10.0}

    def __init__(self, config: SuitcaseTaskConfig, n: int):
        self.config, self.n = config, n
        self.vehicles = [config.vehicle] * n  # each member's episode case
        self.params = np.tile(config.vehicle.to_array(), (n, 1))  # per member: drawn with domain_randomization
        self._pitch0 = np.full(n, config.vehicle.pitch0)
        self._start_x = np.zeros(n)  # HAND_X at the episode's start (the odometer's zero)
        self.Y = np.tile(suitcase_initial_state(config.vehicle, config.desired_speed.low), (n, 1))
        self.modes = np.full(n, S.BOTH, dtype=np.int64)
        self.times = np.zeros(n)
        self.O = np.tile(NO_OBSTACLE, (n, 1))
        self.v_des = np.full(n, config.desired_speed.low)
        self.accel = np.zeros(n)
        self.status = np.zeros(n, dtype=np.int64)
        self._events = np.zeros((n, MAX_EVENTS, 3))
        self._n_events = np.zeros(n, dtype=np.int64)
        self.observables = np.zeros((n, 8))
        self._terms = np.zeros((n, len(REWARD_TERMS)))
        self._reward = np.zeros(n)
        self._impacts = np.zeros(n, dtype=np.int64)
        self._failed = np.zeros(n, dtype=bool)
        self._d0 = np.zeros(n)
        self.episode = [dict() for _ in range(n)]
        names = self.OBS_FULL if config.obs_mode == "full" else self.OBS_SENSORS
        names += ("accel",) if config.actuator_lag > 0 else ()  # a lagged pace: its acceleration is state
        names += ("distance",) if config.observe_distance else ()
        self.obs_names = names
        self._scales = np.array([self.SCALES[k] for k in names])
        raw = {name: i for i, name in enumerate(RAW_COLUMNS)}
        self._obs_index = np.array([raw[name] for name in names])
        derived = {"roll_saturation": ROLL_SATURATION, "yaw_rate_saturation": YAW_RATE_SATURATION,
                   "max_acceleration": max(config.max_accel, config.max_brake)}
        self._reward_constants = np.array([derived[name] if name in derived else getattr(config, name)
                                           for name in REWARD_CONSTANTS])
        self.observation_space = gym.spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(len(names),), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._noise = SensorNoise([config.sensor_noise * SENSOR_NOISE[k] / self.SCALES[k] for k in names], n)
        self._lag = ActuatorLag(config.actuator_lag, config.control_dt, n, 0.0)
        self._refresh()

    def _refresh(self) -> None:
        _observables(self.Y, self.modes, self.accel, self.params, self.O, self.observables)

    def observe(self) -> np.ndarray:
        out = np.empty((self.n, len(self._obs_index)), dtype=np.float32)
        _fill_observations(self.observables, self.Y, self.v_des, self.accel, self.modes, self._pitch0, self._start_x,
                           self._obs_index, self._scales, OBS_BOUND, out)
        return self._noise.add(out, OBS_BOUND)

    def reset_members(self, members, rngs, options) -> None:
        """Draw a new episode for each member ``members[k]`` from ``rngs[k]``, fixed by ``options[k]``."""
        for i, rng, opts in zip(members, rngs, options):
            self._draw_episode(i, rng, opts)

    def _draw_episode(self, i: int, rng: np.random.Generator, options: dict | None) -> None:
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
        self.params[i], self._pitch0[i], self._start_x[i] = vehicle.to_array(), vehicle.pitch0, self.Y[i, HAND_X]
        self.O[i] = SuitcaseObstacle(d0, side, distance).to_array(vehicle) if d0 > 0 else NO_OBSTACLE
        touching = S.touching_wheels(self.Y[i], self.params[i], self.O[i])
        self.modes[i] = S.consistent_mode(self.Y[i], touching, 0.0, 0.0, self.params[i], self.O[i])[0]
        self.times[i] = 0.0
        self.v_des[i] = v_des
        self.accel[i] = 0.0
        self.status[i] = S.OK
        self.episode[i] = {"v0": v0, "v_des": v_des, "d0": d0, "side": side, "distance": distance}
        self._d0[i] = d0
        self.vehicles[i] = vehicle
        self._terms[i], self._impacts[i], self._failed[i] = 0.0, 0, False  # infos(): the reset info
        self._lag.reset(i)
        self._noise.reset(i, rng)  # after the episode's draws: noise never shifts them
        self._refresh()

    def step(self, actions: np.ndarray, active: np.ndarray):
        cfg = self.config
        act = actions[:, 0]
        a = np.where(act >= 0, act * cfg.max_accel, act * cfg.max_brake)
        if self._lag.active:
            a = self._lag.apply(a, active)
        v = self.Y[:, SPEED]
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
        reward = self.score(failed, active)
        self._failed = failed
        self._noise.draw(active)
        return reward, failed.copy()

    def score(self, failed: np.ndarray, active: np.ndarray) -> np.ndarray:
        """The rewards of the current observables and the last step's events and accelerations (their terms
        go to ``infos()``): (n,) floats; ``failed`` members get the termination penalty."""
        _rewards(self.Y, self.observables, self.accel, self.v_des, failed, active, self._events, self._n_events,
                 self._reward_constants, self._terms, self._reward, self._impacts)
        return self._reward.copy()

    def _cause(self, i: int) -> str:
        if not self._failed[i]:
            return ""
        return Status(S.STATUS_NAMES[self.status[i]])  # "rolled_over" (== "tipped_over", the former word)

    def infos(self) -> dict[str, np.ndarray]:
        """The info of every member's latest reset or step, as (n,) arrays."""
        infos = {name: self._terms[:, t].copy() for t, name in enumerate(_REWARD_KEYS)}
        infos.update(termination_cause=np.array([self._cause(i) for i in range(self.n)], dtype=object),
                     speed=self.Y[:, SPEED].copy(), v_des=self.v_des.copy(), obstacle_d0=self._d0.copy(),
                     impacts=self._impacts.copy(), acceleration=self.accel.copy())
        return infos

    def scene(self, i: int) -> Scene:
        """Member i as a frame shows it (``trailer_gym.envs.scene``)."""
        cfg, Y = self.config, self.Y[i]
        return suitcase_scene(
            self.vehicles[i], Y[QUATERNION], (Y[HAND_X], Y[HAND_Y]), int(self.modes[i]), self.observables[i, ANGLES],
            self.observables[i, NORMAL_LOADS], self.O[i], speed=Y[SPEED], desired_speed=self.v_des[i],
            top_speed=max(cfg.desired_speed.high, self.v_des[i]) + cfg.speed_margin, acceleration=self.accel[i],
            status=S.STATUS_NAMES[int(self.status[i])])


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


@numba.njit(cache=True)
def _rewards(Y, obs, accel, v_des, failed, active, events, n_events, k, terms, reward, impacts):
    """Reward terms (REWARD_TERMS order), their sum and the impacts of the last step, per member."""
    w_prog, w_roll, roll_ref = k[K.w_progress], k[K.w_roll], k[K.roll_ref]
    w_yaw, yaw_ref = k[K.w_yaw_rate], k[K.yaw_rate_ref]
    w_eff, max_brake, penalty = k[K.w_effort], k[K.max_brake], k[K.termination_penalty]
    roll_sat, yaw_sat, max_a = k[K.roll_saturation], k[K.yaw_rate_saturation], k[K.max_acceleration]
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
        terms[j, T.progress] = w_prog * Y[j, SPEED] / v_des[j]
        if failed[j]:
            terms[j, T.termination] = -penalty
        else:
            terms[j, T.roll] = -w_roll * (min(abs(obs[j, OB.phi]), roll_sat) / roll_ref) ** 2
            terms[j, T.yaw_rate] = -w_yaw * (min(abs(obs[j, OB.omega_z]), yaw_sat) / yaw_ref) ** 2
        terms[j, T.effort] = -w_eff * (min(abs(accel[j]), max_a) / max_brake) ** 2  # min: rounding of (v1 - v0) / dt
        total = 0.0
        for t in range(terms.shape[1]):
            if not math.isfinite(terms[j, t]):
                terms[j, t] = 0.0
            total += terms[j, t]
        reward[j] = total
