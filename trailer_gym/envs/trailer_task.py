"""Batched trailer tasks: towing-speed control and semi-active hitch damping.

Pure arrays over n members on the RK4 kernel of ``trailer_gym.trailer.kernel``; the Gymnasium
classes in ``trailer_gym.envs.trailer`` are thin shells over these.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import gymnasium as gym
import numba
import numpy as np

from trailer_gym.common.validation import boolean, integer, one_of, real
from trailer_gym.envs.config import OBS_BOUND, Range, range_field
from trailer_gym.envs.scene import Scene, trailer_scene
from trailer_gym.envs.sensors import ActuatorLag, SensorNoise
from trailer_gym.trailer.analysis import rightmost_root, rk4_stable_dt
from trailer_gym.trailer import kernel as core
from trailer_gym.trailer.road import NO_OBSTACLE, Obstacle
from trailer_gym.trailer.params import PARAM_NAMES, TrailerParams
from trailer_gym.trailer.simulation import initial_state, resolved_speed
from trailer_gym.trailer.vehicles import VEHICLE_RANGES, random_vehicle

REWARD_TERMS = ("progress", "roll", "yaw_rate", "hitch", "load_transfer", "hitch_force", "effort", "termination")
T = enum.IntEnum("RewardTerm", REWARD_TERMS, start=0)  # column of each term in the kernel's terms array
OUT_COLUMNS = ("load_transfer", "hitch_force", "failed")
O = enum.IntEnum("OutColumn", OUT_COLUMNS, start=0)
# the config values the step kernel reads, in the order of TrailerTask._constants()
TASK_CONSTANTS = ("speed_task", "max_accel", "max_brake", "control_dt", "min_speed", "speed_margin", "c1_min", "c1_max",
                  "substep_dt", "substeps", "roll_limit", "pitch_limit", "yaw_limit", "hitch_limit", "w_progress",
                  "w_roll", "w_yaw_rate", "w_hitch", "w_load_transfer", "w_hitch_force", "w_effort",
                  "termination_penalty", "roll_ref", "yaw_rate_ref", "hitch_ref", "hitch_force_ref")
C = enum.IntEnum("TaskConstant", TASK_CONSTANTS, start=0)
PENALTY_CAP = 25.0  # each quadratic penalty saturates at 25 reference units squared (5 x its reference value)
CAUSES = ("",) + core.STATUS_NAMES[1:]  # termination causes by kernel status
MAX_REDRAWS = 1000  # vehicle draws before giving up (about half the realistic draws are roadworthy)
EPISODE_STEPS = 800  # 40 s at the default 20 Hz (the registered time limit)
# Ranges of the config fields beyond "positive" (each checked in TrailerTaskConfig.__post_init__):
# the top of analysis.unstable_speed_range's default scan, above the 25-40 m/s critical speeds of real
# combinations (docs/model.md#realistic-parameter-ranges); also bounds the v_des reset option
MAX_DESIRED_SPEED = 60.0  # [m/s]
# the top towing speed v_des + speed_margin then stays <= 100 m/s, the highest speed the simulator's step
# control considers (trailer_gym.trailer.simulation.resolved_speed, params.MAX_SPEED)
MAX_SPEED_MARGIN = 40.0  # [m/s]
# max_accel and max_brake: 100 m/s^2 (~10 g) is past any tyre's grip; 0.01 m/s^2 keeps the effort bound's
# (max_accel / max_brake)^2 <= 1e8, so reward_bounds() stays finite
ACCEL_RANGE = (0.01, 100.0)  # [m/s^2]
# reward weights and termination_penalty: 1e4 x the largest default (100); with the bounds above every
# reward term and reward_bounds() stay finite (the speed task's progress bound is also bounded by min_speed,
# which the RK4 check keeps away from 0)
MAX_WEIGHT = 1e6
# 10 kHz, past any actuator's bandwidth; keeps render_fps = 1 / control_dt and the step control's
# resolved_speed(vehicle, control_dt / substeps) finite (1e-320 s overflowed there)
MIN_CONTROL_DT = 1e-4  # [s]
MAX_OBSTACLE_DISTANCE = 1e4  # [m] past the 4 km a default episode (40 s) covers at the top speed of 100 m/s
MAX_LOAD_HEIGHT = 100.0  # [m] TrailerParams.f's upper bound (trailer_gym/trailer/params.py)
MAX_C1 = 1e9  # [N s/m] TrailerParams.c1's upper bound: c1_max is applied as the vehicle's c1


@dataclass(frozen=True)
class TrailerTaskConfig:
    """Scenario, control and reward of a trailer task (all SI units; defaults documented in the env).

    ``control`` is "speed" (the action is the towing acceleration) or "damper" (the action is the
    lateral hitch damping c1 at constant speed).
    """

    control: str = "speed"  # "speed" or "damper" (fixed by the env id)
    obs_mode: str = "full"  # "full" state or "sensors"
    stroke_sensor: bool = False  # damper, sensors mode: also observe the damper's stroke u and rate u_d (its own sensor)
    vehicle: TrailerParams = field(default_factory=TrailerParams)  # the trailer (paper Fig. 5 + calibrated inertias)
    load_height: Range = range_field(0.95, 1.15)  # f [m] drawn per episode: how badly the trailer is loaded
    domain_randomization: bool = False  # also draw m, l, b, e, h, k, c, k1, B C D (docs/model.md#realistic-parameter-ranges)
    roadworthy: bool = False  # with domain_randomization: redraw a combination that snakes even at min_speed (docs/model.md#realistic-variants)
    desired_speed: Range = range_field(15.0, 27.0)  # [m/s]; the damper task tows at this speed
    obstacle_diameter: Range = range_field(0.05, 0.25)  # [m] d0 of the cylinder under one wheel
    obstacle_distance: Range = range_field(5.0, 20.0)  # [m] travelled by the wheel before the hit
    tyre_radius: float = 0.3  # [m] shapes the obstacle profile
    control_dt: float = 0.05  # [s] 20 Hz
    substeps: int = 20  # RK4 steps per control step (2.5 ms)
    max_accel: float = 2.0  # [m/s^2] at action +1
    max_brake: float = 6.0  # [m/s^2] at action -1
    min_speed: float = 5.0  # [m/s] lowest towing speed
    speed_margin: float = 2.0  # [m/s] the legal limit above the desired speed
    c1_min: float = 0.0  # [N s/m] damper setting at action -1 (damper task)
    c1_max: float = 20000.0  # [N s/m] damper setting at action +1 (damper task)
    roll_limit: float = math.radians(35.0)  # [rad] roll-over; past the static tipping angle atan(b / (h + f)) ~ 28 deg
    yaw_limit: float = math.radians(60.0)  # [rad] jack-knife
    hitch_limit: float = 1.0  # [m] lateral hitch travel; its spring-damper stands in for the car's rear
    pitch_limit: float = math.radians(30.0)  # [rad] pitch-over
    # The reward's weights and scales are this task's design, chosen (not tuned): one step at v_des earns 1, a
    # state at a reference scale costs its weight, so roll_ref of roll costs half a step's progress.
    w_progress: float = 1.0  # weight of the reward term progress (the unit: 1 per step at v = v_des)
    w_roll: float = 0.5  # weight of the reward term roll (chosen: half a step's progress at roll_ref)
    w_yaw_rate: float = 0.5  # weight of the reward term yaw_rate (chosen: as roll, at yaw_rate_ref)
    w_hitch: float = 0.2  # weight of the reward term hitch (chosen: below roll and yaw, the hitch travel is the car's)
    w_load_transfer: float = 0.5  # weight of the reward term load_transfer (chosen: half a step's progress at lift-off)
    w_hitch_force: float = 0.0  # the damper task sets 0.5 (as roll and yaw, at hitch_force_ref)
    w_effort: float = 0.05  # weight of the reward term effort (chosen: a tie-breaker, 1/20 step at full braking)
    termination_penalty: float = 100.0  # reward on the step that ends the episode by a failure is -this (chosen: 5 s of progress)
    roll_ref: float = math.radians(10.0)  # [rad] penalty scale of roll (chosen: a third of the roll-over limit)
    yaw_rate_ref: float = 0.2  # [rad/s] penalty scale of the yaw rate (chosen: a 2 deg swing of the ~5.5 rad/s snaking mode)
    hitch_ref: float = 0.05  # [m] penalty scale of the hitch displacement u (chosen: 5 cm of the car's rear)
    hitch_force_ref: float = 2000.0  # [N] penalty scale of the hitch force (the damper task sets 500 N)
    sensor_noise: float = 0.0  # multiple of SENSOR_NOISE added to the observations (0: exact; realistic ids: 1)
    actuator_lag: float = 0.0  # [s] first-order time constant of the actuator (0: instant; realistic ids: see env)

    def __post_init__(self):
        one_of("control", self.control, ("speed", "damper"))
        one_of("obs_mode", self.obs_mode, ("full", "sensors"))
        boolean("stroke_sensor", self.stroke_sensor)
        if not isinstance(self.vehicle, TrailerParams):
            raise TypeError(f"vehicle must be a TrailerParams, got {type(self.vehicle).__name__}")
        boolean("domain_randomization", self.domain_randomization)
        boolean("roadworthy", self.roadworthy)
        for name in ("load_height", "desired_speed", "obstacle_diameter", "obstacle_distance"):
            if not isinstance(getattr(self, name), Range):
                raise TypeError(f"{name} must be a Range(low, high), got {getattr(self, name)!r}")
        for name in ("min_speed", "tyre_radius", "roll_ref", "yaw_rate_ref", "hitch_ref", "hitch_force_ref",
                     "hitch_limit"):
            real(name, getattr(self, name), 0.0, low_open=True)
        real("control_dt", self.control_dt, MIN_CONTROL_DT, unit="s")
        for name in ("max_accel", "max_brake"):
            real(name, getattr(self, name), *ACCEL_RANGE, unit="m/s^2")
        for name in ("roll_limit", "yaw_limit", "pitch_limit"):
            real(name, getattr(self, name), 0.0, math.pi / 2, low_open=True, unit="rad")
        real("speed_margin", self.speed_margin, 0.0, MAX_SPEED_MARGIN, unit="m/s")
        real("c1_min", self.c1_min, 0.0, unit="N s/m")
        for name in ("termination_penalty",) + tuple(f"w_{t}" for t in REWARD_TERMS[:-1]):
            real(name, getattr(self, name), 0.0, MAX_WEIGHT)
        real("c1_max", self.c1_max, self.c1_min, MAX_C1, low_open=True, unit="N s/m (above c1_min)")
        integer("substeps", self.substeps, 1, 10_000)
        real("sensor_noise", self.sensor_noise, 0.0, 100.0, unit="(multiple of SENSOR_NOISE)")
        real("actuator_lag", self.actuator_lag, 0.0, 10.0, unit="s")
        if not (self.min_speed <= self.desired_speed.low and self.desired_speed.high <= MAX_DESIRED_SPEED):
            raise ValueError(f"desired_speed must lie in [min_speed, {MAX_DESIRED_SPEED}] = [{self.min_speed}, "
                             f"{MAX_DESIRED_SPEED}] m/s, got {self.desired_speed}")
        if not (self.obstacle_distance.low >= 0 and self.obstacle_distance.high <= MAX_OBSTACLE_DISTANCE):
            raise ValueError(f"obstacle_distance must lie in [0, {MAX_OBSTACLE_DISTANCE:g}] m, got "
                             f"{self.obstacle_distance}")
        if not (self.obstacle_diameter.low >= 0 and self.obstacle_diameter.high < 2 * self.tyre_radius):
            raise ValueError(f"obstacle_diameter must lie in [0, 2 tyre_radius) = [0, {2 * self.tyre_radius}) m "
                             f"(0: no obstacle), got {self.obstacle_diameter}")
        # the load height f is the vehicle's: TrailerParams.f in (-h, 100] (the centre of mass above the road);
        # with domain_randomization h is drawn per episode, so the lowest drawn h counts
        if self.domain_randomization:
            lowest_h, whose = VEHICLE_RANGES["h"][0], "the lowest h domain_randomization draws"
        else:
            lowest_h, whose = self.vehicle.h, "the vehicle's h"
        if not (self.load_height.low > -lowest_h and self.load_height.high <= MAX_LOAD_HEIGHT):
            raise ValueError(f"load_height must lie in (-h, {MAX_LOAD_HEIGHT:g}] = ({-lowest_h}, {MAX_LOAD_HEIGHT:g}] "
                             f"m (h: {whose}; the centre of mass stays above the road), got {self.load_height}")
        self.check_vehicle(self.vehicle)

    def check_vehicle(self, vehicle: TrailerParams, name: str = "vehicle") -> None:
        """Refuse a vehicle this task cannot simulate: a rigid hitch where the action sets the hitch damper
        (there is none to set), or one whose RK4 substep would be unstable at the lowest reachable speed.
        The damper task replaces the vehicle's c1 by the action's setting in [c1_min, c1_max], so it checks
        both ends (a stiff damper is a stiff mode: c1_max = 1e7 N s/m diverged within 22 steps)."""
        if self.control == "damper" and vehicle.rigid_hitch:
            raise ValueError(f"{name}: the damper task needs a compliant hitch (k1 finite), got k1 = {vehicle.k1}")
        unstable = self.rk4_unstable(vehicle, name)
        if unstable:
            label, damper, limit = unstable
            fix = " or lower c1_max" if label.startswith("c1_max") else ""
            raise ValueError(f"{label}: control_dt / substeps = {self.control_dt} / {self.substeps} = "
                             f"{self.substep_dt:.4g} s exceeds the RK4 stability limit {limit:.4g} s of the vehicle"
                             f"{damper} at its lowest reachable speed {self.lowest_speed} m/s (analysis.rk4_stable_dt): "
                             f"raise substeps to at least {math.ceil(self.control_dt / limit)}, lower control_dt{fix}")

    @property
    def lowest_speed(self) -> float:
        """[m/s] The lowest speed an episode reaches: min_speed (speed task), the lowest desired speed (damper task)."""
        return self.min_speed if self.control == "speed" else self.desired_speed.low

    def rk4_unstable(self, vehicle: TrailerParams, name: str = "vehicle") -> tuple[str, str, float] | None:
        """The first damper setting (both ends of the damper task's range) at which the RK4 substep exceeds
        ``vehicle``'s stability limit at ``lowest_speed``, as (label, setting text, limit [s]); None if none."""
        if self.control == "speed":
            settings = [(name, vehicle, "")]
        else:
            settings = [(name, vehicle.replace(c1=self.c1_min), f" with c1 = c1_min = {self.c1_min:g} N s/m"),
                        (f"c1_max ({name})", vehicle.replace(c1=self.c1_max),
                         f" with c1 = c1_max = {self.c1_max:g} N s/m (the damper at action +1)")]
        for label, setting, damper in settings:
            limit = rk4_stable_dt(setting, self.lowest_speed)
            if self.substep_dt > limit:
                return label, damper, limit
        return None

    def reward_bounds(self) -> dict[str, tuple[float, float]]:
        """Per-step bounds of each reward term and of the total (the env spec's Rewards table)."""
        speed = self.control == "speed"
        cap = PENALTY_CAP
        progress = (0.0, self.w_progress * (1.0 + self.speed_margin / self.min_speed)) if speed else (0.0, 0.0)
        effort = -self.w_effort * max(1.0, (self.max_accel / self.max_brake) ** 2) if speed else 0.0
        bounds = {"progress": progress, "roll": (-self.w_roll * cap, 0.0), "yaw_rate": (-self.w_yaw_rate * cap, 0.0),
                  "hitch": (-self.w_hitch * cap, 0.0), "load_transfer": (-self.w_load_transfer, 0.0),
                  "hitch_force": (-self.w_hitch_force * cap, 0.0), "effort": (effort, 0.0),
                  "termination": (-self.termination_penalty, 0.0)}
        penalties = sum(bounds[t][0] for t in ("roll", "yaw_rate", "hitch", "load_transfer", "hitch_force"))
        bounds["total"] = (min(penalties, -self.termination_penalty) + effort, progress[1])  # a failed step: no penalties
        return bounds

    @property
    def substep_dt(self) -> float:
        return self.control_dt / self.substeps


C1 = PARAM_NAMES.index("c1")  # column of the damper setting c1 in the kernel's parameter rows
PERTURBATION_NAMES = ("psi", "theta", "phi", "u", "psi_d", "theta_d", "phi_d", "u_d")  # initial_state's keywords
# a start beyond these is outside the model's meaning (the failure limits and the hitch travel)
PERTURBATION_LIMITS = dict(psi=math.pi / 2, theta=math.pi / 3, phi=math.pi / 3, u=1.0, psi_d=10.0, theta_d=10.0,
                           phi_d=10.0, u_d=10.0)
PERTURBATION_UNITS = dict(psi="rad", theta="rad", phi="rad", u="m", psi_d="rad/s", theta_d="rad/s", phi_d="rad/s",
                          u_d="m/s")


@numba.njit(cache=True)
def _lateral_velocity_of_C(x, p):
    """Ground velocity of the centre of mass C projected on the trailer's lateral direction."""
    psi, theta, phi = x[0], x[1], x[2]
    psid, thetad, phid = x[4], x[5], x[6]
    l, e, f = p[0], p[2], p[3]
    # eq. (4): body angular velocity
    wx = phid - psid * math.sin(theta)
    wy = thetad * math.cos(phi) + psid * math.cos(theta) * math.sin(phi)
    wz = psid * math.cos(theta) * math.cos(phi) - thetad * math.sin(phi)
    cx, cy, cz = -(l - e), 0.0, f
    vb = (wy * cz - wz * cy, wz * cx - wx * cz, wx * cy - wy * cx)  # omega x r_AC (body)
    cps, sps, cth, sth, cph, sph = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    # second row of R = Rz Ry Rx and the first, for the ground velocity
    vX = cps * cth * vb[0] + (cps * sth * sph - sps * cph) * vb[1] + (cps * sth * cph + sps * sph) * vb[2] + x[9]
    vY = sps * cth * vb[0] + (sps * sth * sph + cps * cph) * vb[1] + (sps * sth * cph - cps * sph) * vb[2] + x[7]
    return -sps * vX + cps * vY


RAW_COLUMNS = ("psi", "theta", "phi", "u", "psi_d", "theta_d", "phi_d", "u_d", "s", "v", "v_des", "a_lat", "c1", "accel")
# White-noise standard deviation of each observed quantity at sensor_noise = 1 (SI units; order-of-magnitude
# grades of automotive MEMS gyros and accelerometers, a hitch-angle encoder and a wheel-speed sensor at 20 Hz;
# docs/model.md#realistic-variants). Commanded or known values (v_des, c1) carry none.
SENSOR_NOISE = {"psi": 0.003, "theta": 0.003, "phi": 0.003, "u": 0.002, "psi_d": 0.002, "theta_d": 0.002,
                "phi_d": 0.002, "u_d": 0.01, "v": 0.05, "v_des": 0.0, "a_lat": 0.05, "c1": 0.0, "accel": 0.05}


@numba.njit(cache=True)
def _fill_observations(x, v_des, a_lat, accel, params, c1_min, c1_max, index, scale, bound, out):
    """out[j, i] = RAW_COLUMNS[index[i]] / scale[i], finite and clipped to +-bound."""
    for j in range(x.shape[0]):
        for i in range(index.shape[0]):
            k = index[i]
            if k < 10:
                value = x[j, k]
            elif k == 10:
                value = v_des[j]
            elif k == 11:
                value = a_lat[j]
            elif k == 12:
                value = (params[j, 9] - c1_min) / (c1_max - c1_min)
            else:
                value = accel[j]
            value /= scale[i]
            if not math.isfinite(value):  # only a member whose episode has just ended can get here
                value = 0.0
            out[j, i] = min(max(value, -bound), bound)


class TrailerTask:
    """n trailers under one TrailerTaskConfig (see module docstring)."""

    def __init__(self, config: TrailerTaskConfig, n: int):
        self.config, self.n = config, n
        self.vehicles = [config.vehicle] * n  # each member's episode vehicle (params rows: its kernel form)
        self.x = np.tile(initial_state(config.desired_speed.low), (n, 1))
        self.params = np.tile(config.vehicle.to_array(), (n, 1))
        self.obstacles = np.tile(Obstacle(config.obstacle_diameter.low).to_array(config.vehicle.l), (n, 1))
        self.v_des = np.full(n, config.desired_speed.low)
        self.v_resolved = np.full(n, resolved_speed(config.vehicle, config.substep_dt))  # low-speed substepping
        self.accel = np.zeros(n)
        self.loads = np.full((n, 2), config.vehicle.static_wheel_load)
        self.a_lat = np.zeros(n)
        self.status = np.zeros(n, dtype=np.int8)
        self._steps = np.zeros(n, dtype=np.int64)
        self.episode = [dict() for _ in range(n)]  # the drawn scenario of each member
        self._d0 = np.zeros(n)
        self.observation_space = self._observation_space()
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        raw = {name: i for i, name in enumerate(RAW_COLUMNS)}
        self._obs_index = np.array([raw[name] for name in self.obs_names])
        self._obs_scale = np.array([self.SCALES[name] for name in self.obs_names])
        self._obs = np.empty((n, len(self.obs_names)), dtype=np.float32)
        self._noise = SensorNoise([config.sensor_noise * SENSOR_NOISE[k] / self.SCALES[k] for k in self.obs_names], n)
        self._lag = ActuatorLag(config.actuator_lag, config.control_dt, n, 0.0 if config.control == "speed" else config.c1_min)
        self._k = self._constants()
        self._terms = np.zeros((n, len(REWARD_TERMS)))
        self._out = np.zeros((n, len(OUT_COLUMNS)))
        self._reward = np.zeros(n)
        self._failed = np.zeros(n, dtype=bool)
        # read-only views share memory: they see every in-place update of the arrays
        self._readonly = {name: core.readonly(getattr(self, attr)) for name, attr in
                          (("params", "params"), ("obstacles", "obstacles"), ("v_des", "v_des"), ("k", "_k"),
                           ("v_resolved", "v_resolved"))}

    # ------------------------------------------------------------------ spaces and observations
    OBS_FULL = ("psi", "theta", "phi", "u", "psi_d", "theta_d", "phi_d", "u_d", "v", "v_des", "c1")  # see RAW_COLUMNS
    OBS_SENSORS = ("psi_d", "phi_d", "a_lat", "psi", "v", "v_des", "c1")
    SCALES = {"psi": 0.1, "theta": 0.05, "phi": 0.1, "u": 0.05, "psi_d": 0.5, "theta_d": 0.5, "phi_d": 0.5,
              "u_d": 0.25, "v": 10.0, "v_des": 10.0, "a_lat": 5.0, "c1": 1.0, "accel": 2.0}

    @property
    def obs_names(self) -> tuple[str, ...]:
        names = self.OBS_FULL if self.config.obs_mode == "full" else self.OBS_SENSORS
        if self.config.control == "damper":  # the damper's own setting is its state (lagged or not)
            stroke = ("u", "u_d") if self.config.stroke_sensor and self.config.obs_mode == "sensors" else ()
            return names[:-1] + stroke + names[-1:]
        # a lagged drive: its applied acceleration (an accelerometer) is part of the state
        return names[:-1] + (("accel",) if self.config.actuator_lag > 0 else ())

    def _observation_space(self) -> gym.spaces.Box:
        k = len(self.obs_names)
        return gym.spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(k,), dtype=np.float32)

    def observe(self) -> np.ndarray:
        cfg = self.config
        _fill_observations(self.x, self.v_des, self.a_lat, self.accel, self.params, cfg.c1_min, cfg.c1_max,
                           self._obs_index, self._obs_scale, OBS_BOUND, self._obs)
        return self._noise.add(self._obs, OBS_BOUND).copy()

    # ------------------------------------------------------------------ episodes
    def reset_members(self, members, rngs, options) -> None:
        """Draw a new episode for each member ``members[k]`` from ``rngs[k]``, fixed by ``options[k]``."""
        for i, rng, opts in zip(members, rngs, options):
            self._draw_episode(i, rng, opts)

    def _redraw_until_acceptable(self, vehicle: TrailerParams, f: float, rng: np.random.Generator):
        """(vehicle, f) redrawn until the combination is stable at min_speed (with ``roadworthy``) and the config's
        RK4 substep is stable for it (``rk4_unstable``: the make-time check covers only the nominal vehicle, and a
        light draw on a stiff damper otherwise returned numerically spurious penalties). An episode whose first
        draw passes is unchanged (docs/model.md#realistic-variants)."""
        cfg = self.config
        for _ in range(MAX_REDRAWS):
            drawn = vehicle.replace(f=f)
            roadworthy = not cfg.roadworthy or rightmost_root(drawn, cfg.min_speed).real < 0
            if roadworthy and not cfg.rk4_unstable(drawn):
                return vehicle, f
            vehicle, f = random_vehicle(rng, cfg.vehicle), cfg.load_height.sample(rng)
        if not roadworthy:
            raise RuntimeError(f"roadworthy: no vehicle of {MAX_REDRAWS} draws is stable at min_speed = "
                               f"{cfg.min_speed} m/s; widen the ranges or raise min_speed")
        raise RuntimeError(f"no vehicle of {MAX_REDRAWS} draws is integrable with control_dt / substeps = "
                           f"{cfg.substep_dt:.4g} s at {cfg.lowest_speed} m/s (analysis.rk4_stable_dt); raise substeps")

    def _draw_episode(self, i: int, rng: np.random.Generator, options: dict | None) -> None:
        cfg = self.config
        if options is not None and not isinstance(options, dict):  # a list of pairs or a str is no options dict
            raise TypeError(f"reset options must be a dict or None, got {options!r} ({type(options).__name__})")
        opts = dict(options or {})
        unknown = set(opts) - {"v0", "v_des", "d0", "side", "distance", "load_height", "vehicle", "perturbation"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(map(str, unknown))}; allowed: v0, v_des, d0, side, "
                             "distance, load_height, vehicle, perturbation")
        # draw everything in a fixed order so that options do not shift the random stream
        vehicle = random_vehicle(rng, cfg.vehicle) if cfg.domain_randomization else cfg.vehicle
        f = cfg.load_height.sample(rng)
        if cfg.domain_randomization:
            vehicle, f = self._redraw_until_acceptable(vehicle, f, rng)
        v_des = cfg.desired_speed.sample(rng)
        d0 = cfg.obstacle_diameter.sample(rng)
        side = "left" if rng.random() < 0.5 else "right"
        distance = cfg.obstacle_distance.sample(rng)
        if "vehicle" in opts:
            if not isinstance(opts["vehicle"], TrailerParams):
                raise TypeError(f"option vehicle must be a TrailerParams, got {opts['vehicle']!r}")
            if "load_height" in opts:
                raise ValueError("options vehicle and load_height exclude each other: the vehicle's f is its load "
                                 "height (give vehicle.replace(f=...))")
            cfg.check_vehicle(opts["vehicle"], "option vehicle")
        f = real("option load_height", opts.get("load_height", f), -vehicle.h, MAX_LOAD_HEIGHT, low_open=True,
                 unit="m (above -h)")
        vehicle = opts.get("vehicle", vehicle.replace(f=f))
        v_des = real("option v_des", opts.get("v_des", v_des), cfg.min_speed, MAX_DESIRED_SPEED,
                     unit="m/s ([min_speed, MAX_DESIRED_SPEED])")
        v0 = real("option v0", opts.get("v0", v_des), cfg.min_speed, v_des + cfg.speed_margin,
                  unit="m/s ([min_speed, v_des + speed_margin])")
        d0 = real("option d0", opts.get("d0", d0), 0.0, 2 * cfg.tyre_radius, high_open=True,
                  unit="m ([0, 2 tyre_radius); 0: no obstacle)")
        distance = real("option distance", opts.get("distance", distance), 0.0, MAX_OBSTACLE_DISTANCE, unit="m")
        side = one_of("option side", opts.get("side", side), ("left", "right"))
        perturbation = opts.get("perturbation", {})
        if not isinstance(perturbation, dict) or set(perturbation) - set(PERTURBATION_NAMES):
            raise ValueError(f"option perturbation must be a dict with keys from {PERTURBATION_NAMES}, got {perturbation!r}")
        perturbation = {key: real(f"option perturbation[{key!r}]", value, -PERTURBATION_LIMITS[key],
                                  PERTURBATION_LIMITS[key], unit=PERTURBATION_UNITS[key])
                        for key, value in perturbation.items()}
        obstacle = Obstacle(d0, side=side, distance=distance, tyre_radius=cfg.tyre_radius) if d0 > 0 else None
        self.x[i] = initial_state(v0, **perturbation)
        if vehicle.rigid_hitch:
            self.x[i, 3] = self.x[i, 7] = 0.0
        self.params[i] = vehicle.to_array()
        self.vehicles[i] = vehicle
        if cfg.control == "damper":
            self.params[i, C1] = cfg.c1_min
        self.obstacles[i] = obstacle.to_array(vehicle.l) if obstacle else NO_OBSTACLE
        self.v_des[i] = v_des
        self.v_resolved[i] = resolved_speed(vehicle, cfg.substep_dt)
        self.accel[i] = 0.0
        self.status[i] = core.OK
        self.loads[i] = vehicle.static_wheel_load
        self.a_lat[i] = 0.0
        self.episode[i] = {"v0": v0, "v_des": v_des, "d0": d0, "side": side, "distance": distance, "load_height": vehicle.f}
        self._d0[i] = d0
        self._terms[i], self._out[i], self._failed[i] = 0.0, 0.0, False  # infos(): the reset info
        self._lag.reset(i)
        self._noise.reset(i, rng)  # after the episode's draws: noise never shifts them

    # ------------------------------------------------------------------ dynamics
    def _constants(self) -> np.ndarray:
        cfg = self.config
        derived = {"speed_task": 1.0 if cfg.control == "speed" else 0.0, "substep_dt": cfg.substep_dt,
                   "substeps": float(cfg.substeps)}
        return np.array([derived[name] if name in derived else getattr(cfg, name) for name in TASK_CONSTANTS])

    def step(self, actions: np.ndarray, active: np.ndarray):
        cfg = self.config
        act = actions[:, 0]
        if cfg.control == "damper":  # the action sets the damper of eq. (6)'s hitch force
            c1 = cfg.c1_min + 0.5 * (act + 1.0) * (cfg.c1_max - cfg.c1_min)
            if self._lag.active:
                c1 = self._lag.apply(c1, active)
            self.params[:, C1] = np.where(active, c1, self.params[:, C1])
        elif self._lag.active:  # lag the commanded acceleration, then map it back to the kernel's action scale
            a = self._lag.apply(np.where(act >= 0, act * cfg.max_accel, act * cfg.max_brake), active)
            act = np.where(a >= 0, a / cfg.max_accel, a / cfg.max_brake)
        if self.n >= core.PARALLEL_THRESHOLD:  # read-only inputs let the parallel kernel scale (core.readonly)
            ro = self._readonly
            _task_step_parallel(self.x, ro["params"], ro["obstacles"], ro["v_des"], ro["v_resolved"],
                                core.readonly(act), core.readonly(active), ro["k"], self.accel, self.loads, self.a_lat,
                                self.status, self._steps, self._terms, self._reward, self._out, *_NO_RECORDS)
        else:
            _task_step_serial(self.x, self.params, self.obstacles, self.v_des, self.v_resolved, act, active, self._k,
                              self.accel, self.loads, self.a_lat, self.status, self._steps, self._terms, self._reward,
                              self._out, *_NO_RECORDS)
        failed = self._out[:, O.failed] > 0
        self._failed = failed
        self._noise.draw(active)
        return self._reward.copy(), failed.copy()

    def infos(self) -> dict[str, np.ndarray]:
        """The info of every member's latest reset or step, as (n,) arrays."""
        causes = np.full(self.n, "", dtype=object)
        if self._failed.any():
            causes[self._failed] = [CAUSES[s] for s in self.status[self._failed]]
        infos = {f"reward_{key}": self._terms[:, i].copy() for i, key in enumerate(REWARD_TERMS)}
        infos.update(termination_cause=causes, speed=self.x[:, 9].copy(), v_des=self.v_des.copy(),
                     obstacle_d0=self._d0.copy(), load_transfer=self._out[:, O.load_transfer].copy(),
                     hitch_force=self._out[:, O.hitch_force].copy(), c1=self.params[:, C1].copy(), acceleration=self.accel.copy())
        return infos

    def scene(self, i: int) -> Scene:
        """Member i as a frame shows it (``trailer_gym.envs.scene``)."""
        cfg = self.config
        damper = cfg.control == "damper"
        return trailer_scene(
            self.vehicles[i], self.x[i], self.loads[i], self.obstacles[i],
            title="TrailerHitchDamper" if damper else "TrailerSpeed", tyre_radius=cfg.tyre_radius,
            desired_speed=self.v_des[i], top_speed=max(cfg.desired_speed.high, self.v_des[i]) + cfg.speed_margin,
            acceleration=self.accel[i], status=core.STATUS_NAMES[int(self.status[i])],
            damper=(float(self.params[i, C1]), float(cfg.c1_min), float(cfg.c1_max)) if damper else None)


def _task_step_body(x, params, obstacles, v_des, v_resolved, act, active, k, accel, loads, a_lat, status, steps, terms,
                    reward, out, no_rec_x, no_rec_loads):
    """One control step of every active member: action -> physics -> rewards (all in place).

    k: the task constants (``TASK_CONSTANTS``, index ``C``); terms: reward terms (``REWARD_TERMS``,
    index ``T``); out: per-member outputs (``OUT_COLUMNS``, index ``O``)."""
    speed_task = k[C.speed_task] > 0.5
    control_dt, substeps = k[C.control_dt], int(k[C.substeps])
    limits = (k[C.roll_limit], k[C.pitch_limit], k[C.yaw_limit], k[C.hitch_limit])
    n = x.shape[0]
    for j in numba.prange(n):
        reward[j] = 0.0
        for t in range(terms.shape[1]):
            terms[j, t] = 0.0
        for c in range(out.shape[1]):
            out[j, c] = 0.0
        if not active[j]:
            continue
        a = act[j]
        if speed_task:
            acc = a * k[C.max_accel] if a >= 0 else a * k[C.max_brake]
            v = x[j, 9]
            v_next = min(max(v + acc * control_dt, k[C.min_speed]), v_des[j] + k[C.speed_margin])
            accel[j] = (v_next - v) / control_dt  # the speed stays within the limits
        else:
            accel[j] = 0.0  # the damper task: c1 (params[j, 9]) was set from the action before the call
        p = params[j]
        pt, ot = core.params_tuple(p), core.obstacle_tuple(obstacles[j])
        dt = k[C.substep_dt]
        st, done = core.advance_member(x[j], accel[j:j + 1], pt, ot, dt, substeps - 1, limits, v_resolved[j],
                                       loads[j], 0, no_rec_x, no_rec_loads)
        if st == core.OK:
            before = _lateral_velocity_of_C(x[j], p)
            st, done = core.advance_member(x[j], accel[j:j + 1], pt, ot, dt, 1, limits, v_resolved[j], loads[j], 0,
                                           no_rec_x, no_rec_loads)
            if st == core.OK:
                a_lat[j] = (_lateral_velocity_of_C(x[j], p) - before) / dt
        status[j] = st
        if st != core.OK:
            for i in range(x.shape[1]):  # keep observations finite: the episode ends here
                if not math.isfinite(x[j, i]):
                    x[j, i] = 0.0
            out[j, O.failed] = 1.0
            terms[j, T.termination] = -k[C.termination_penalty]
        else:
            total = loads[j, 0] + loads[j, 1]
            # a lifted wheel's smoothed load can dip a few newtons below zero: keep the ratio in [0, 1]
            ltr = min(abs(loads[j, 1] - loads[j, 0]) / total, 1.0) if total > 1e-9 else 1.0
            force = 0.0 if math.isinf(p[8]) else abs(p[8] * x[j, 3] + p[9] * x[j, 7])
            out[j, O.load_transfer], out[j, O.hitch_force] = ltr, force
            terms[j, T.roll] = -k[C.w_roll] * _saturated_square(x[j, 2] / k[C.roll_ref])
            terms[j, T.yaw_rate] = -k[C.w_yaw_rate] * _saturated_square(x[j, 4] / k[C.yaw_rate_ref])
            terms[j, T.hitch] = -k[C.w_hitch] * _saturated_square(x[j, 3] / k[C.hitch_ref])
            terms[j, T.load_transfer] = -k[C.w_load_transfer] * ltr * ltr
            terms[j, T.hitch_force] = -k[C.w_hitch_force] * _saturated_square(force / k[C.hitch_force_ref])
        if speed_task:
            terms[j, T.progress] = k[C.w_progress] * x[j, 9] / v_des[j]
            terms[j, T.effort] = -k[C.w_effort] * (accel[j] / k[C.max_brake]) ** 2
        total_reward = 0.0
        for t in range(terms.shape[1]):
            total_reward += terms[j, t]
        reward[j] = total_reward


@numba.njit(cache=True)
def _saturated_square(r):
    """r^2 up to PENALTY_CAP: a penalty in reference units, bounded where the model runs wild."""
    return min(r * r, PENALTY_CAP)


_NO_RECORDS = (np.empty((0, core.N_STATE)), np.empty((0, 2)))  # the task records nothing inside the kernel
_task_step_serial = numba.njit(cache=True)(_task_step_body)
_task_step_parallel = numba.njit(cache=True, parallel=True)(_task_step_body)

