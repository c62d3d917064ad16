"""Road profile under the tyres: a cylindrical obstacle of diameter d0 under one wheel.

The tyre contact of the trailer model is a point (eq. 9 ends the strut on the road). A literal
point on a cylinder meets a vertical face: its height jumps and its rate, which feeds the damper of
eq. (9), is unbounded. We therefore let the point follow the obstacle's upper contour as seen by a
rolling tyre of radius r_w > r0 = d0/2: the path of the tyre's lowest point while it rolls over
the cylinder (docs/model.md#obstacle-contour-traced-by-a-rolling-tyre),

    dz(s) = sqrt((r_w + r0)^2 - s^2) + r0 - r_w   for |s| <= s_c = 2 sqrt(r_w r0), else 0,

with s the ground-X distance of the wheel from the cylinder axis. The height is continuous, peaks
at d0 (s = 0) and enters with the finite slope 2 sqrt(r_w r0) / (r_w - r0): a kick that grows with
speed, like the paper's obstacle on the belt. The profile is read below the strut top (the contact
lies h * theta behind it, a second-order shift).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from trailer_gym.common.contour import contour, contour_half_width
from trailer_gym.common.validation import one_of, real

NO_OBSTACLE = np.array([-1.0, 0.0, 0.0, 1.0])
SIDES = {"right": 0, "left": 1}
MAX_TYRE_RADIUS = 10.0  # [m] see Obstacle.__post_init__


@dataclass(frozen=True)
class Obstacle:
    """A cylinder of diameter ``diameter`` [m] lying across the path of one wheel.

    ``distance`` [m]: how far that wheel travels from its start (rest position of the axle, ground
    X = -l with the hitch at X = 0) to the cylinder's axis. ``tyre_radius`` [m]: radius of the rolling
    tyre that shapes the profile (default 0.3 m, a 13-14 inch trailer wheel; must exceed d0/2).
    """

    diameter: float
    side: str = "left"
    distance: float = 5.0
    tyre_radius: float = 0.3

    def __post_init__(self) -> None:
        # each field is refused by name (a string, a bool or None is not a length) and stored as a float
        one_of("Obstacle.side", self.side, tuple(SIDES))
        # 10 m: a wheel of 20 m diameter, far beyond any trailer tyre (like TrailerParams' generous _UPPER);
        # bounded so that the contour's (r_w + r0)^2 stays finite
        tyre_radius = real("Obstacle.tyre_radius", self.tyre_radius, 0.0, MAX_TYRE_RADIUS, low_open=True, unit="m")
        diameter = real("Obstacle.diameter", self.diameter, 0.0, 2 * tyre_radius, low_open=True, high_open=True,
                        unit="m (below 2 * tyre_radius)")
        distance = real("Obstacle.distance", self.distance, unit="m")
        for name, value in (("tyre_radius", tyre_radius), ("diameter", diameter), ("distance", distance)):
            object.__setattr__(self, name, value)

    def to_array(self, l: float) -> np.ndarray:
        """[wheel index, ground-X of the axis, r0, r_w] for the kernel (l: the trailer's towing length)."""
        return np.array([SIDES[self.side], -l + self.distance, self.diameter / 2, self.tyre_radius])

    def height(self, x: np.ndarray) -> np.ndarray:
        """Profile height [m] at ground-X positions ``x`` of the wheel (l = 0 frame: x from the axis)."""
        arr = self.to_array(0.0)
        arr[1] = 0.0
        return np.array([road_height(float(xi), arr, SIDES[self.side])[0] for xi in np.ravel(x)]).reshape(np.shape(x))


# Segments of a wheel's road: before the obstacle, on its contour, past it. The contour meets the
# flat road with a slope jump at its entry and exit (the kinks); a step that ends on a kink must see
# one side only, so the kernel evaluates the road on a fixed segment within each (sub)step.
BY_POSITION, BEFORE, ON_OBSTACLE, PAST = -1, 0, 1, 2
KINK_TOL = 1e-9  # [m] a read-out point this close to a kink belongs to the side it is moving to


@numba.njit(cache=True)
def road_height(x, obstacle, wheel, segment=BY_POSITION):
    """(height, d height / dx) of the road under ``wheel`` (0 right, 1 left) at ground-X ``x``.

    ``segment`` BY_POSITION: the profile at x; BEFORE or PAST: the flat road; ON_OBSTACLE: the
    contour, continued past its ends (``contour``).
    """
    if obstacle[0] != wheel or segment == BEFORE or segment == PAST:
        return 0.0, 0.0
    r0, rw = obstacle[2], obstacle[3]
    s = x - obstacle[1]
    if segment == BY_POSITION and abs(s) >= contour_half_width(r0, rw):
        return 0.0, 0.0
    height, slope, _ = contour(s, r0, rw)
    return height, slope


@numba.njit(cache=True)
def road_kinks(obstacle):
    """Ground-X of the entry and exit kinks of the contour (axis -+ 2 sqrt(r_w r0))."""
    half = contour_half_width(obstacle[2], obstacle[3])
    return obstacle[1] - half, obstacle[1] + half


@numba.njit(cache=True)
def road_segment(x, rate, obstacle):
    """Segment of the obstacle wheel's read-out point at ground-X x moving at ``rate`` [m/s]."""
    entry, exit_ = road_kinks(obstacle)
    if x < entry - KINK_TOL:
        return BEFORE
    if x <= entry + KINK_TOL:
        return ON_OBSTACLE if rate > 0.0 else BEFORE
    if x < exit_ - KINK_TOL:
        return ON_OBSTACLE
    if x <= exit_ + KINK_TOL:
        return PAST if rate > 0.0 else ON_OBSTACLE
    return PAST
