"""pygame drawing of a ``Scene`` (``render_mode="rgb_array"`` or ``"human"``).

One 600 x 400 frame per call, three panels::

    +---------------------------------------------------------------+
    | TOP VIEW (ground X to the right, Y = left up), following the  |
    | hitch: towing car or walker, trailer / suitcase body with yaw |
    | psi and lateral hitch offset u, obstacle bar, wheel trail      |
    +--------------------------------------+------------------------+
    | REAR VIEW (looking forward, the       | GAUGES: speed with     |
    | vehicle's left on the left): roll phi,| v_des, acceleration,   |
    | wheels, road, lift, wheel-load bars   | damper c1, angles      |
    +--------------------------------------+------------------------+

The geometry comes from the task (``Task.scene``, ``trailer_gym.envs.scene``); the car and the
walker are schematic. A lifted wheel is drawn grey and leaves a gap in its trail.

pygame is imported lazily (the ``[render]`` extra); ``"human"`` works headless with
``SDL_VIDEODRIVER=dummy``.
"""

from __future__ import annotations

import math
import os
from collections import deque
from dataclasses import dataclass
from typing import Hashable

import numpy as np
from gymnasium.error import DependencyNotInstalled

from trailer_gym.envs.scene import Scene

WIDTH, HEIGHT = 600, 400  # frame size [px]; rgb_array frames are (HEIGHT, WIDTH, 3) uint8
TOP_H = 215  # height of the top view; below it the rear view (left) and the gauges (right)
REAR_W = 330
TRAIL_LENGTH = 48  # frames of wheel trail kept per task member

# (px per metre, screen x of the hitch in the top view, px per metre in the rear view)
_SCALES = {"trailer": (30.0, 360.0, 45.0), "suitcase": (170.0, 410.0, 160.0)}

# colours
_BG = (236, 236, 230)
_ROAD = (178, 180, 182)
_VERGE = (120, 165, 100)
_PAVEMENT = (205, 200, 190)
_MARK = (250, 250, 250)
_INK = (30, 30, 35)
_GREY = (110, 110, 115)
_CAR = (60, 100, 170)
_BODY = (214, 178, 112)
_BODY_EDGE = (120, 88, 40)
_TYRE = (35, 35, 35)
_OBST = (235, 125, 20)
_TRAIL_R = (200, 40, 40)
_TRAIL_L = (30, 90, 210)
_OK = (40, 150, 60)
_WARN = (210, 40, 40)
_PANEL = (248, 248, 244)


def import_pygame():
    """pygame, or DependencyNotInstalled naming the ``[render]`` extra."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as err:
        raise DependencyNotInstalled("pygame is not installed, run `pip install trailer_gym[render]`") from err
    return pygame


def _px(x: float, y: float) -> tuple[float, float]:
    """A screen point, bounded so that a wild (failed) state still draws."""
    return (min(max(float(x), -1e4), 1e4), min(max(float(y), -1e4), 1e4))


def _polygon(pg, surf, colour, points, width=0):
    """pygame.draw.polygon that skips a degenerate outline (a failed state squashed to a point)."""
    if len(points) >= 3:
        pg.draw.polygon(surf, colour, points, width)


def _hull(points) -> list[tuple[float, float]]:
    """Convex hull (monotone chain) of 2-D points, counter-clockwise."""
    pts = sorted(set((float(p[0]), float(p[1])) for p in points))
    if len(pts) <= 2:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


@dataclass
class _Trail:
    last_x: float
    points: deque  # of ((X, Y) or None, (X, Y) or None): right, left wheel; None while lifted


class Renderer:
    """Draws scenes into 600 x 400 frames; keeps a wheel trail per member and the window."""

    def __init__(self, fps: float = 20):
        self.fps = float(fps)
        self._pg = None
        self._surface = None
        self._window = None
        self._clock = None
        self._fonts: dict[int, object] = {}
        self._trails: dict[Hashable, _Trail] = {}

    # ---------------------------------------------------------------- public
    def render(self, sc: Scene, mode: str = "rgb_array", member: Hashable = 0):
        """Draw ``sc``: an (HEIGHT, WIDTH, 3) uint8 frame (``"rgb_array"``) or into the window
        (``"human"``, returns None); ``member`` names whose wheel trail the scene extends."""
        if mode not in ("rgb_array", "human"):
            raise ValueError(f"render mode must be 'rgb_array' or 'human', got {mode!r}")
        pg = self._init()
        trail = self._update_trail(member, sc)
        surf = self._surface
        surf.fill(_BG)
        self._top_view(surf, sc, trail)
        self._rear_view(surf, sc)
        self._gauges(surf, sc)
        if mode == "human":
            if self._window is None:
                pg.display.init()
                self._window = pg.display.set_mode((WIDTH, HEIGHT))
                pg.display.set_caption(f"trailer_gym {sc.title}")
                self._clock = pg.time.Clock()
            self._window.blit(surf, (0, 0))
            pg.event.pump()
            pg.display.flip()
            self._clock.tick(self.fps)
            return None
        return np.ascontiguousarray(np.transpose(pg.surfarray.array3d(surf), (1, 0, 2)), dtype=np.uint8)

    def trail_lengths(self) -> dict[Hashable, int]:
        """How many points each member's wheel trail holds now (a trail restarts when its scene jumps back)."""
        return {key: len(trail.points) for key, trail in self._trails.items()}

    def close(self) -> None:
        if self._window is not None and self._pg is not None:
            self._pg.display.quit()
        self._window = self._clock = None
        self._trails.clear()

    # ---------------------------------------------------------------- setup
    def _init(self):
        if self._pg is None:
            pg = import_pygame()
            self._pg = pg
            self._surface = pg.Surface((WIDTH, HEIGHT))
        pg = self._pg
        if not pg.font.get_init():
            pg.font.init()
            self._fonts.clear()
        return pg

    def _text(self, surf, text, pos, size=16, color=_INK, anchor="topleft"):
        font = self._fonts.get(size)
        if font is None:
            try:
                font = self._fonts[size] = self._pg.font.Font(None, size)
            except Exception:  # pragma: no cover - pygame built without font support
                return
        img = font.render(text, True, color)
        rect = img.get_rect(**{anchor: (int(pos[0]), int(pos[1]))})
        surf.blit(img, rect)

    # ---------------------------------------------------------------- trail
    def _update_trail(self, key: Hashable, sc: Scene) -> _Trail:
        trail = self._trails.get(key)
        if trail is None or sc.X < trail.last_x - 1e-9:  # first frame or a new episode
            trail = self._trails[key] = _Trail(sc.X, deque(maxlen=TRAIL_LENGTH))
        if not trail.points or sc.X > trail.last_x:
            trail.points.append(tuple((float(sc.wheel_bottoms[w][0]), float(sc.wheel_bottoms[w][1]))
                                      if sc.wheel_down[w] else None for w in range(2)))
        trail.last_x = sc.X
        return trail

    # ---------------------------------------------------------------- top view
    def _top_view(self, surf, sc: Scene, trail: _Trail):
        pg = self._pg
        k, x_hitch, _ = _SCALES[sc.kind]
        cy = TOP_H / 2
        clip = pg.Rect(0, 0, WIDTH, TOP_H)
        surf.set_clip(clip)

        def P(X, Y):
            return _px(x_hitch + (X - sc.X) * k, cy - (Y - sc.lateral_ref) * k)

        X_lo, X_hi = sc.X - x_hitch / k, sc.X + (WIDTH - x_hitch) / k
        if sc.kind == "trailer":
            half_lane, dash, period, tick = 1.75, 3.0, 9.0, 10.0
            surf.fill(_VERGE, clip)
            pg.draw.rect(surf, _ROAD, pg.Rect(0, P(0, half_lane + 1.0)[1], WIDTH, (2 * half_lane + 2.0) * k))
            pg.draw.line(surf, _MARK, (0, P(0, -half_lane)[1]), (WIDTH, P(0, -half_lane)[1]), 2)
            for X0 in np.arange(math.floor(X_lo / period) * period, X_hi + period, period):
                pg.draw.line(surf, _MARK, P(X0, half_lane), P(X0 + dash, half_lane), 2)
        else:
            half_lane, tick = 0.55, 1.0
            surf.fill(_VERGE, clip)
            pg.draw.rect(surf, _PAVEMENT, pg.Rect(0, P(0, half_lane)[1], WIDTH, 2 * half_lane * k))
            for X0 in np.arange(math.floor(X_lo / 0.5) * 0.5, X_hi + 0.5, 0.5):
                pg.draw.line(surf, (185, 180, 170), P(X0, half_lane), P(X0, -half_lane), 1)
        # distance ticks along the lower edge: the scrolling ground
        for X0 in np.arange(math.floor(X_lo / tick) * tick, X_hi + tick, tick):
            x0, _ = P(X0, 0)
            pg.draw.line(surf, _INK, (x0, TOP_H - 5), (x0, TOP_H), 2)
            self._text(surf, f"{X0:.0f} m", (x0, TOP_H - 6), 15, _INK, anchor="midbottom")

        # obstacle: a cylinder across the path of one wheel
        if sc.obstacle is not None:
            wheel, X_obs, r0 = sc.obstacle.wheel, sc.obstacle.axis_x, sc.obstacle.radius
            y_w = -sc.half_track if wheel == 0 else sc.half_track
            half = 0.45 * sc.half_track
            x0, y0 = P(X_obs - r0, y_w + half)
            x1, y1 = P(X_obs + r0, y_w - half)
            pg.draw.rect(surf, _OBST, pg.Rect(x0, y0, max(x1 - x0, 2), y1 - y0))
            pg.draw.rect(surf, (150, 70, 0), pg.Rect(x0, y0, max(x1 - x0, 2), y1 - y0), 1)

        # wheel trails, fading with age; gaps where the wheel was off the road
        pts = list(trail.points)
        n = len(pts)
        for w, col in ((0, _TRAIL_R), (1, _TRAIL_L)):
            for j in range(1, n):
                a, c = pts[j - 1][w], pts[j][w]
                if a is None or c is None:
                    continue
                t = j / n
                colour = tuple(int(bg + (fg - bg) * t) for fg, bg in zip(col, _ROAD))
                pg.draw.line(surf, colour, P(*a), P(*c), 2)

        # towing vehicle
        A2 = P(sc.hitch[0], sc.hitch[1])
        if sc.kind == "trailer":
            x0, y0 = P(sc.X + 0.9, 0.9)
            car = pg.Rect(x0, y0, 4.4 * k, 1.8 * k)
            pg.draw.rect(surf, _CAR, car, border_radius=6)
            pg.draw.rect(surf, (25, 45, 90), car, 2, border_radius=6)
            wx, wy0 = P(sc.X + 3.0, 0.75)
            pg.draw.rect(surf, (170, 200, 230), pg.Rect(wx, wy0, 0.5 * k, 1.5 * k))  # windscreen
            pg.draw.line(surf, _INK, P(sc.X, 0.0), P(sc.X + 0.9, 0.0), 3)  # tow bar to the ball
        else:
            sh = P(sc.X + 0.12, sc.hitch[1])
            pg.draw.ellipse(surf, (90, 90, 150), pg.Rect(sh[0] - 0.1 * k, sh[1] - 0.24 * k, 0.2 * k, 0.48 * k))
            pg.draw.circle(surf, (230, 190, 150), (sh[0] + 0.02 * k, sh[1]), 0.085 * k)  # head
            pg.draw.line(surf, (90, 90, 150), A2, P(sc.X + 0.12, sc.hitch[1] - 0.18), 4)  # arm

        # body: projection of the box on the ground
        corners = [sc.hitch + sc.rotation @ c for c in sc.body_box]
        hull = _hull([P(c[0], c[1]) for c in corners])
        if sc.kind == "trailer":  # drawbar from the hitch to the box front
            front = [sc.hitch + sc.rotation @ np.array([sc.body_box[:, 0].max(), y, 0.0])
                     for y in (-0.5 * sc.half_track, 0.5 * sc.half_track)]
            for pt in front:
                pg.draw.line(surf, _INK, A2, P(pt[0], pt[1]), 3)
        else:  # handle from the hand to the case
            end = sc.hitch + sc.rotation @ np.array([sc.body_box[:, 0].max(), 0.0, 0.0])
            pg.draw.line(surf, _INK, A2, P(end[0], end[1]), 3)
        _polygon(pg, surf, _BODY, hull)
        _polygon(pg, surf, _BODY_EDGE, hull, 2)
        # wheels (on top of the body, as seen through it): rectangles along the heading
        fwd = sc.rotation[:, 0][:2]
        fwd = fwd / (np.linalg.norm(fwd) or 1.0)
        side = np.array([-fwd[1], fwd[0]])
        for w in range(2):
            c = sc.wheel_bottoms[w][:2]
            lx, wy = sc.tyre_radius, max(0.5 * sc.tyre_width, 1.5 / k)
            quad = [c + sx * lx * fwd + sy * wy * side for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1))]
            _polygon(pg, surf, _TYRE if sc.wheel_down[w] else (150, 150, 150), [P(*q) for q in quad])
        pg.draw.circle(surf, _WARN, P(sc.centre_of_mass[0], sc.centre_of_mass[1]), 3)  # centre of mass
        if sc.kind == "trailer":
            pg.draw.line(surf, _WARN, P(sc.X, 0.0), A2, 2)  # lateral hitch offset u
        pg.draw.circle(surf, _INK, A2, 3)

        self._text(surf, f"{sc.title}  top view   X = {sc.X:7.1f} m", (6, 5), 17)
        scale_m = 1.0 if sc.kind == "trailer" else 0.1
        pg.draw.line(surf, _INK, (WIDTH - 12 - scale_m * k, 12), (WIDTH - 12, 12), 2)
        self._text(surf, f"{scale_m:g} m", (WIDTH - 16 - scale_m * k, 5), 16, anchor="topright")
        surf.set_clip(None)
        pg.draw.line(surf, _GREY, (0, TOP_H), (WIDTH, TOP_H), 1)

    # ---------------------------------------------------------------- rear view
    def _rear_view(self, surf, sc: Scene):
        pg = self._pg
        _, _, k = _SCALES[sc.kind]
        top, height = TOP_H + 1, HEIGHT - TOP_H - 1
        clip = pg.Rect(0, top, REAR_W, height)
        surf.set_clip(clip)
        surf.fill(_PANEL, clip)
        cx, ground = REAR_W / 2, top + height - 22
        Yc = sc.lateral_ref

        def P(Y, Z):  # looking forward along +X: the vehicle's left (+Y) is on the screen's left
            return _px(cx - (Y - Yc) * k, ground - Z * k)

        # road and the obstacle ahead of a wheel (behind the vehicle in this view)
        pg.draw.rect(surf, _ROAD, pg.Rect(0, ground, REAR_W, top + height - ground))
        if sc.obstacle is not None:
            wheel, X_obs, r0 = sc.obstacle.wheel, sc.obstacle.axis_x, sc.obstacle.radius
            y_w = -sc.half_track if wheel == 0 else sc.half_track
            if X_obs + sc.obstacle.reach >= sc.wheel_tops[wheel][0]:  # not yet passed
                half = 0.45 * sc.half_track
                x0, y0 = P(y_w + half, 2 * r0)
                x1, _ = P(y_w - half, 0)
                pg.draw.rect(surf, _OBST, pg.Rect(x0, y0, x1 - x0, ground - y0))
        # the road under each wheel: a raised patch where the wheel is on the obstacle
        for w in range(2):
            if sc.road_height[w] > 1e-6:
                Y = sc.wheel_bottoms[w][1]
                x0, y0 = P(Y + 0.6 * sc.tyre_width + 0.02, sc.road_height[w])
                x1, _ = P(Y - 0.6 * sc.tyre_width - 0.02, 0)
                pg.draw.rect(surf, (200, 95, 10), pg.Rect(x0, y0, x1 - x0, ground - y0 + 1))

        axle = sc.rotation[1:, 1]  # body y in (Y, Z)
        axle = axle / (np.linalg.norm(axle) or 1.0)
        up = np.array([-axle[1], axle[0]])

        def wheels():  # rectangles perpendicular to the projected axle, standing on their lowest point
            for w in range(2):
                b2 = sc.wheel_bottoms[w][1:]
                hw = 0.5 * max(sc.tyre_width, 3.0 / k)
                quad = [b2 + sa * hw * axle + su * 2 * sc.tyre_radius * up
                        for sa, su in ((1, 0), (1, 1), (-1, 1), (-1, 0))]
                _polygon(pg, surf, _TYRE if sc.wheel_down[w] else (120, 120, 120), [P(*q) for q in quad])

        # body: projection of the box on the Y-Z plane
        corners = [sc.hitch + sc.rotation @ c for c in sc.body_box]
        hull = _hull([P(c[1], c[2]) for c in corners])
        if sc.kind == "trailer":  # the box hides the tyre tops (wheel arches)
            wheels()
        _polygon(pg, surf, _BODY, hull)
        _polygon(pg, surf, _BODY_EDGE, hull, 2)
        if sc.kind == "suitcase":  # wheels at the case's lower edge, in front of it
            wheels()
        if sc.kind == "trailer":  # chassis between the strut tops, struts down to the wheels
            pg.draw.line(surf, _INK, P(*sc.wheel_tops[0][1:]), P(*sc.wheel_tops[1][1:]), 3)
            for w in range(2):
                hub = sc.wheel_bottoms[w][1:] + sc.tyre_radius * up
                pg.draw.line(surf, (70, 70, 70), P(*sc.wheel_tops[w][1:]), P(*hub), 3)
        else:  # handle up to the hand
            end = sc.hitch + sc.rotation @ np.array([sc.body_box[:, 0].max(), 0.0, 0.0])
            pg.draw.line(surf, _INK, P(end[1], end[2]), P(sc.hitch[1], sc.hitch[2]), 3)
            pg.draw.circle(surf, _INK, P(sc.hitch[1], sc.hitch[2]), 3)
        pg.draw.circle(surf, _WARN, P(sc.centre_of_mass[1], sc.centre_of_mass[2]), 3)
        # vertical reference through the axle midpoint, to read the roll
        mid = 0.5 * (sc.wheel_tops[0] + sc.wheel_tops[1])
        reference_top = sc.body_box[:, 2].max() + 0.2 * sc.half_track if sc.kind == "trailer" else sc.hitch[2]
        pg.draw.line(surf, _GREY, P(mid[1], 0.0), P(mid[1], reference_top), 1)

        # wheel-load bars: left wheel on the left, right wheel on the right
        bar_h = ground - top - 40
        for w, x0 in ((1, 8), (0, REAR_W - 26)):
            load = max(float(sc.wheel_loads[w]), 0.0)  # no "-0.0" from the smoothed force law
            frac = min(max(load / sc.static_load, 0.0), 1.0) if sc.static_load > 0 else 0.0
            rect = pg.Rect(x0, top + 24, 18, bar_h)
            pg.draw.rect(surf, (225, 225, 220), rect)
            pg.draw.rect(surf, _OK if 0.05 < frac < 0.95 else _WARN,
                         pg.Rect(x0, rect.bottom - frac * bar_h, 18, frac * bar_h))
            pg.draw.rect(surf, _GREY, rect, 1)
            ymid = rect.bottom - 0.5 * bar_h  # the static load of one wheel
            pg.draw.line(surf, _INK, (x0 - 3, ymid), (x0 + 21, ymid), 1)
            txt = f"{load / 1000:.1f}" if sc.kind == "trailer" else f"{load:.0f}"
            self._text(surf, txt, (x0 + 9, rect.bottom + 3), 14, _INK if sc.wheel_down[w] else _WARN, anchor="midtop")
            self._text(surf, "L" if w == 1 else "R", (x0 + 9, top + 8), 15, anchor="midtop")
        self._text(surf, f"rear view   roll {math.degrees(sc.roll):+.1f} deg", (34, top + 5), 16)
        unit = "kN" if sc.kind == "trailer" else "N"
        self._text(surf, f"wheel loads [{unit}]", (cx, top + height - 4), 14, _GREY, anchor="midbottom")
        surf.set_clip(None)
        pg.draw.line(surf, _GREY, (REAR_W, TOP_H), (REAR_W, HEIGHT), 1)

    # ---------------------------------------------------------------- gauges
    def _gauges(self, surf, sc: Scene):
        pg = self._pg
        x0, top = REAR_W + 12, TOP_H + 8
        w = WIDTH - x0 - 12
        y = top
        self._text(surf, f"speed {sc.speed:5.2f} m/s   target {sc.desired_speed:5.2f}", (x0, y), 17)
        y += 18
        bar = pg.Rect(x0, y, w, 14)
        pg.draw.rect(surf, (225, 225, 220), bar)
        frac = min(max(sc.speed / sc.top_speed, 0.0), 1.0)
        pg.draw.rect(surf, _CAR, pg.Rect(x0, y, frac * w, 14))
        pg.draw.rect(surf, _GREY, bar, 1)
        xd = x0 + min(max(sc.desired_speed / sc.top_speed, 0.0), 1.0) * w
        pg.draw.line(surf, _WARN, (xd, y - 3), (xd, y + 16), 3)
        self._text(surf, "0", (x0, y + 15), 15, _GREY)
        self._text(surf, f"{sc.top_speed:.4g} m/s", (x0 + w, y + 15), 15, _GREY, anchor="topright")
        y += 32
        if sc.damper is None:  # the damper task tows at a constant speed
            self._text(surf, f"acceleration {sc.acceleration:+5.2f} m/s^2", (x0, y), 16)
            y += 22
        else:
            c1, lo, hi = sc.damper
            self._text(surf, f"hitch damper c1 {c1:7.0f} N s/m", (x0, y), 16)
            y += 17
            bar = pg.Rect(x0, y, w, 12)
            pg.draw.rect(surf, (225, 225, 220), bar)
            frac = min(max((c1 - lo) / (hi - lo), 0.0), 1.0)
            pg.draw.rect(surf, (150, 90, 170), pg.Rect(x0, y, frac * w, 12))
            pg.draw.rect(surf, _GREY, bar, 1)
            self._text(surf, f"{lo:.0f}", (x0, y + 13), 15, _GREY)
            self._text(surf, f"{hi:.0f}", (x0 + w, y + 13), 15, _GREY, anchor="topright")
            y += 28
        for line in (*sc.lines, self._obstacle_line(sc)):
            self._text(surf, line, (x0, y), 16)
            y += 18
        ok = sc.status == "ok"
        self._text(surf, "running" if ok else sc.status.replace("_", " ").upper(), (x0, HEIGHT - 8),
                   18 if ok else 24, _OK if ok else _WARN, anchor="bottomleft")

    @staticmethod
    def _obstacle_line(sc: Scene) -> str:
        if sc.obstacle is None:
            return "no obstacle"
        wheel, X_obs, r0 = sc.obstacle.wheel, sc.obstacle.axis_x, sc.obstacle.radius
        d0 = f"{200 * r0:.0f} cm" if sc.kind == "trailer" else f"{2000 * r0:.0f} mm"
        ahead = X_obs - sc.wheel_tops[wheel][0]
        where = f"{ahead:.1f} m ahead" if ahead > 0 else "passed"
        return f"obstacle {d0}, {('right', 'left')[wheel]} wheel, {where}"
