"""What one rendered frame shows of a task member: a ``Scene`` in ground coordinates.

Ground frame: X forward, Y left, Z up (metres, newtons). Every point is the model's geometry at
true scale: ground = A + R p for a body point p, with A the hitch / handle point. Trailer: A =
(s, u, h), R = Rz(psi) Ry(theta) Rx(phi), strut tops at (-l, -+b, 0) (right first), struts along body
z down to the road; a strut longer than its free length L0 hangs the wheel above the road, and a
wheel without load counts as lifted. Suitcase: A = (X_A, u_A, H), R from the quaternion, point
wheels at (-l, -+b, 0). Shapes that the models leave open (load box, tyre size) are schematic.

Each task builds its scene in ``scene(i)`` with ``trailer_scene`` or ``suitcase_scene``;
``trailer_gym.envs.rendering`` draws it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trailer_gym.suitcase import spatial
from trailer_gym.suitcase.params import SuitcaseParams
from trailer_gym.trailer.kernel import STATE_NAMES
from trailer_gym.trailer.params import TrailerParams
from trailer_gym.trailer.road import road_height

WHEELS = ("right", "left")  # the order of every per-wheel array


@dataclass(frozen=True)
class SceneObstacle:
    """The cylinder across the path of one wheel."""

    wheel: int  # 0 right, 1 left
    axis_x: float  # [m] ground X of the cylinder's axis
    radius: float  # [m] r0 = d0 / 2
    reach: float  # [m] half-length of the contour a rolling tyre traces over it, 2 sqrt(r_w r0)

    @classmethod
    def from_row(cls, row: np.ndarray) -> SceneObstacle | None:
        """From the kernels' obstacle row [wheel index or -1, ground X of the axis, r0, r_w]; None: none."""
        wheel, axis_x, radius, tyre = (float(v) for v in finite(row))
        if int(round(wheel)) not in (0, 1) or radius <= 0:
            return None
        return cls(int(round(wheel)), axis_x, radius, 2.0 * math.sqrt(max(tyre * radius, 0.0)))


@dataclass(frozen=True)
class Scene:
    """Everything one frame draws (ground coordinates; per-wheel arrays in ``WHEELS`` order)."""

    kind: str  # "trailer" or "suitcase": the drawing scale and the towing car or walker
    title: str  # the env's name
    hitch: np.ndarray  # (3,) hitch / handle point A
    rotation: np.ndarray  # (3, 3) body rotation R
    body_box: np.ndarray  # (8, 3) corners of the load box / case, body frame
    centre_of_mass: np.ndarray  # (3,)
    wheel_tops: np.ndarray  # (2, 3) strut tops (trailer) or wheel points (suitcase)
    wheel_bottoms: np.ndarray  # (2, 3) lowest point of each wheel
    wheel_down: np.ndarray  # (2,) bool: the wheel is on the road
    road_height: np.ndarray  # (2,) [m] road under each wheel (above 0: on the obstacle)
    tyre_radius: float  # [m] as drawn
    tyre_width: float  # [m] as drawn
    wheel_loads: np.ndarray  # (2,) [N]
    static_load: float  # [N] both wheels together in rectilinear motion (the load bars' full scale)
    obstacle: SceneObstacle | None
    half_track: float  # [m] b
    speed: float  # [m/s]
    desired_speed: float  # [m/s]
    top_speed: float  # [m/s] full scale of the speed gauge
    acceleration: float  # [m/s^2]
    yaw: float  # [rad] psi
    pitch: float  # [rad] theta
    roll: float  # [rad] phi
    status: str  # "ok" or the failure, as the gauges print it
    lines: tuple[str, ...] = ()  # further gauge text
    damper: tuple[float, float, float] | None = None  # (c1, c1_min, c1_max) [N s/m] of the damper task
    lateral_ref: float = 0.0  # [m] ground Y the views follow

    @property
    def X(self) -> float:
        """Ground X of the hitch: where the views are centred."""
        return float(self.hitch[0])


def finite(a) -> np.ndarray:
    """float64 with non-finite entries set to 0: a failed state still draws."""
    return np.nan_to_num(np.asarray(a, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)


def rotation_zyx(psi: float, theta: float, phi: float) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi) (the trailer's body rotation, derivation module)."""
    cz, sz, cy, sy, cx, sx = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    Rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    return Rz @ Ry @ Rx


def box(x0, x1, y0, y1, z0, z1) -> np.ndarray:
    """The 8 corners of an axis-aligned box."""
    return np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], dtype=np.float64)


def trailer_scene(vehicle: TrailerParams, state: np.ndarray, wheel_loads: np.ndarray, obstacle_row: np.ndarray, *,
                  title: str, tyre_radius: float, desired_speed: float, top_speed: float, acceleration: float,
                  status: str, damper: tuple[float, float, float] | None = None) -> Scene:
    """A trailer member: ``state`` in ``kernel.STATE_NAMES`` order, its kernel obstacle row and wheel loads."""
    x = dict(zip(STATE_NAMES, finite(state)))
    psi, theta, phi, u = x["psi"], x["theta"], x["phi"], x["u"]
    l, b, e, f, h = vehicle.l, vehicle.b, vehicle.e, vehicle.f, vehicle.h
    weight = vehicle.m * vehicle.g
    R = rotation_zyx(psi, theta, phi)
    A = np.array([x["s"], u, h])
    road = finite(obstacle_row)
    loads = finite(wheel_loads)
    ez = R[:, 2]
    L0 = vehicle.free_length
    tops, bottoms, down, road_z = np.zeros((2, 3)), np.zeros((2, 3)), np.zeros(2, bool), np.zeros(2)
    for w, y in enumerate((-b, b)):
        top = A + R @ np.array([-l, y, 0.0])
        z_road = road_height(float(top[0]), road, w)[0]  # read below the strut top, as the kernel does
        d = (top[2] - z_road) / ez[2] if abs(ez[2]) > 1e-6 else L0
        tops[w], road_z[w] = top, z_road
        # off the road: the strut would stretch past its free length, or the tyre carries no load
        # (eq. 9: the damper can unload a wheel before the spring is at its free length)
        down[w] = d <= L0 + 1e-4 and loads[w] > 1e-3 * vehicle.m * vehicle.g
        bottoms[w] = top - min(d, L0) * ez  # a lifted wheel hangs at the free length
    front = -max(0.25 * l, 0.6)
    lines = (f"roll {math.degrees(phi):+5.1f} deg   yaw {math.degrees(psi):+5.1f} deg",
             f"pitch {math.degrees(theta):+5.1f} deg   hitch u {100 * u:+5.1f} cm")
    return Scene(
        kind="trailer", title=title, hitch=A, rotation=R, body_box=box(-l - 0.6, front, -(b + 0.2), b + 0.2, 0.0,
                                                                        max(2.0 * f, 0.4)),
        centre_of_mass=A + R @ np.array([-(l - e), 0.0, f]), wheel_tops=tops, wheel_bottoms=bottoms, wheel_down=down,
        road_height=road_z, tyre_radius=float(tyre_radius), tyre_width=0.2, wheel_loads=loads,
        static_load=weight * (l - e) / l, obstacle=SceneObstacle.from_row(road), half_track=b, speed=x["v"],
        desired_speed=float(desired_speed), top_speed=float(top_speed), acceleration=float(acceleration), yaw=psi,
        pitch=theta, roll=phi, status=status, lines=lines, damper=damper)


def suitcase_scene(vehicle: SuitcaseParams, quaternion: np.ndarray, hand: tuple[float, float], mode: int,
                   angles: tuple[float, float, float], wheel_loads: np.ndarray, obstacle_row: np.ndarray, *,
                   speed: float, desired_speed: float, top_speed: float, acceleration: float, status: str) -> Scene:
    """A suitcase member: body ``quaternion`` (w, x, y, z), ``hand`` = (X_A, u_A), contact ``mode``
    (``spatial.MODE_NAMES``), ``angles`` = (psi, theta, phi), normal loads and kernel obstacle row."""
    q = finite(quaternion)
    if not np.any(q):
        q = np.array([1.0, 0.0, 0.0, 0.0])
    q = q / np.linalg.norm(q)
    R = np.array(spatial.rotation((q[0], q[1], q[2], q[3]))).reshape(3, 3)
    l, b, e, f, H = vehicle.l, vehicle.b, vehicle.e, vehicle.f, vehicle.H
    hand_x, hand_y = (float(v) for v in finite(hand))
    A = np.array([hand_x, hand_y, H])
    road = finite(obstacle_row)
    tops, down, road_z = np.zeros((2, 3)), np.zeros(2, bool), np.zeros(2)
    for w, y in enumerate((-b, b)):
        tops[w] = A + R @ np.array([-l, y, 0.0])
        road_z[w] = spatial.profile(float(tops[w][0]), w, road)[0]
        down[w] = bool(mode >> w & 1)
    psi, theta, phi = finite(angles)
    zf = max(abs(2.0 * f), 0.04)
    # static share of the weight on the wheels in rectilinear motion (moments about the hand)
    th0 = vehicle.pitch0
    xc = -(l - e) * math.cos(th0) + f * math.sin(th0)
    contact = ("airborne", "right wheel only", "left wheel only", "both wheels")[mode & 3]
    if mode & 4:
        contact += ", sliding"
    lines = (f"roll {math.degrees(phi):+5.1f} deg   yaw {math.degrees(psi):+5.1f} deg",
             f"pitch {math.degrees(theta - th0):+5.1f} deg   {contact}")
    return Scene(
        kind="suitcase", title="SuitcaseSpeed", hitch=A, rotation=R,
        body_box=box(-l, -l + max(2.0 * e, 0.1), -(b + 0.03), b + 0.03, min(0.0, math.copysign(zf, f)),
                     max(0.0, math.copysign(zf, f))),
        centre_of_mass=A + R @ np.array([-(l - e), 0.0, f]), wheel_tops=tops, wheel_bottoms=tops.copy(),
        wheel_down=down, road_height=road_z, tyre_radius=vehicle.wheel_radius, tyre_width=0.025,
        wheel_loads=finite(wheel_loads), static_load=vehicle.m * vehicle.g * xc / (-l * math.cos(th0)),
        obstacle=SceneObstacle.from_row(road), half_track=b, speed=float(finite(speed)),
        desired_speed=float(desired_speed), top_speed=float(top_speed), acceleration=float(acceleration), yaw=psi,
        pitch=theta, roll=phi,
        status="tipped over" if status == "rolled_over" else status, lines=lines, lateral_ref=hand_y)
