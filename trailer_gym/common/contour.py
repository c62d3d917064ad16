"""Obstacle contour traced by a rolling wheel, shared by the trailer's road and the suitcase.

A wheel of radius r_w rolling over a cylinder of radius r0 < r_w that lies across its way moves
its lowest point along (docs/model.md#obstacle-contour-traced-by-a-rolling-tyre,
docs/suitcase.md#obstacle-profile)

    dz(s) = sqrt((r_w + r0)^2 - s^2) + r0 - r_w   for |s| <= s_c = 2 sqrt(r_w r0), else 0,

with s the ground distance of the wheel from the cylinder's axis: continuous, peaking at 2 r0
(s = 0), with slope jumps (kinks) where it meets the flat road at s = -+s_c.
"""

from __future__ import annotations

import math

import numba

# inlined at numba-IR level: a caller that drops the curvature does not compute it
_contour_jit = numba.njit(cache=True, error_model="numpy", inline="always")


@_contour_jit
def contour_half_width(r0, rw):
    """s_c = 2 sqrt(r_w r0): the contour meets the flat road at s = -+s_c."""
    return 2.0 * math.sqrt(rw * r0)


@_contour_jit
def contour(s, r0, rw):
    """(dz, dz/ds, d2z/ds2) of the contour at distance s from the axis, for any s.

    Beyond |s| = s_c the arc is continued (callers that hold a wheel on the obstacle through a
    whole step read it a little past the kinks), its square root kept >= (r_w - r0) / 2 so that
    it stays finite far out; within |s| <= s_c that bound is never reached.
    """
    rho2 = (rw + r0) ** 2
    root = math.sqrt(max(rho2 - s * s, 0.25 * (rw - r0) ** 2))
    return root + r0 - rw, -s / root, -rho2 / (root * root * root)
