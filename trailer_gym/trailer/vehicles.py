"""Random trailers from realistic ranges: the envs' domain randomisation and the tests' random vehicles.

``VEHICLE_RANGES`` is the table of docs/model.md#realistic-parameter-ranges (single-axle car
trailers); ``random_vehicle`` draws one vehicle from it.
"""

from __future__ import annotations

import numpy as np

from trailer_gym.trailer.params import TrailerParams

# name: (low, high), in the order random_vehicle draws them (changing it changes every env episode).
# Field names of TrailerParams are drawn as themselves; the others are derived inputs:
#   hitch_share  e / l (the static hitch load is m g e / l), e = hitch_share * l
#   box_*        a homogeneous load box of length, width, height [m], giving theta_x, theta_y, theta_z
#   BCD          the normalised cornering stiffness B C D [1/rad]: B = BCD / (C D)
VEHICLE_RANGES = {
    "m": (500.0, 3500.0),
    "l": (2.5, 5.0),
    "hitch_share": (0.04, 0.12),
    "box_length": (2.0, 5.5), "box_width": (1.5, 2.3), "box_height": (1.0, 2.0),
    "b": (0.7, 1.0),
    "h": (0.3, 0.6),
    "k": (2e4, 1e5),
    "c": (1e3, 6e3),
    "k1": (5e3, 1e5),
    "BCD": (6.0, 20.0),
}
LOG_UNIFORM = frozenset({"k1"})  # drawn uniformly in log; everything else uniformly
_DERIVED = ("hitch_share", "box_length", "box_width", "box_height", "BCD")


def random_vehicle(rng: np.random.Generator, base: TrailerParams = TrailerParams(),
                   ranges: dict[str, tuple[float, float]] = VEHICLE_RANGES) -> TrailerParams:
    """``base`` with the quantities of ``ranges`` drawn from rng, one scalar draw each in table order.

    ``ranges`` may add TrailerParams fields (drawn as themselves, after the table's) or leave out
    derived inputs (then e, the inertias or B keep base's values). A rigid hitch (k1 = inf) in
    ``base`` stays rigid; k1 is still drawn, so the other draws do not depend on it.
    """
    draw = {name: float(np.exp(rng.uniform(np.log(lo), np.log(hi)))) if name in LOG_UNIFORM else rng.uniform(lo, hi)
            for name, (lo, hi) in ranges.items()}
    changes = {name: value for name, value in draw.items() if name not in _DERIVED}
    if base.rigid_hitch:
        changes.pop("k1", None)
    l = changes.get("l", base.l)
    if "hitch_share" in draw:
        changes["e"] = draw["hitch_share"] * l
    if "box_length" in draw:
        m, L, W, H = changes.get("m", base.m), draw["box_length"], draw["box_width"], draw["box_height"]
        changes.update(theta_x=m * (W**2 + H**2) / 12, theta_y=m * (L**2 + H**2) / 12, theta_z=m * (L**2 + W**2) / 12)
    if "BCD" in draw:
        changes["B"] = draw["BCD"] / (changes.get("C", base.C) * changes.get("D", base.D))
    return base.replace(**changes)


def randomized_vehicle(base: TrailerParams, rng: np.random.Generator) -> TrailerParams:
    """``random_vehicle(rng, base)`` under the envs' earlier name and argument order."""
    return random_vehicle(rng, base)
