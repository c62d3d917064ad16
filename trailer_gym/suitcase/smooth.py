"""The suitcase as the seed paper's compliant trailer model (its §1-2: one model for both).

The rigid unilateral contacts become stiff wheel springs (eq. 9), the no-slip wheels a tyre with a
high cornering stiffness (eq. 7), the spherical hand joint a rigid hitch (k1 = inf, 3 DoF). The
trailer model's body frame is level at rest, so the suitcase's geometry is re-expressed in the
level frame through its nominal pitch theta0 = -asin(H / l):

- towing length l_tr = l cos(theta0) (horizontal hand-to-axle distance), hitch height h = H;
- the centre of mass at the same point: e_tr = l_tr - horizontal(A to C), f_tr = height of C
  relative to A (negative: C below the hand);
- inertia: the suitcase's principal inertias rotated by theta0, keeping the diagonal (the product
  of inertia theta_xz that tilting creates has no place in eq. 5; this is the one approximation).

With both wheels down the two models agree (tested); after lift-off they differ in kind: the
springs let a landing wheel bounce and share load at once, where the rigid model has an inelastic
impact, and the tyre slips a little sideways under load where the rigid wheel cannot.
"""

from __future__ import annotations

import math

import numpy as np

from trailer_gym.common.validation import real
from trailer_gym.trailer.params import TrailerParams
from trailer_gym.suitcase.params import SuitcaseParams


def suitcase_as_trailer(params: SuitcaseParams, wheel_deflection: float = 5e-4, damping_ratio: float = 0.3,
                        cornering_stiffness: float = 60.0) -> TrailerParams:
    """TrailerParams that approximate ``params`` with compliant wheels.

    ``wheel_deflection`` [m]: static spring deflection (sets k); ``damping_ratio``: of the vertical
    wheel mode (sets c); ``cornering_stiffness`` [1/rad]: B of eq. (7) with C = 1.9, D = 1 (the
    slip stiffness B C D = 114 per unit load).
    """
    if not isinstance(params, SuitcaseParams):
        raise TypeError(f"params must be a SuitcaseParams, got {type(params).__name__}")
    wheel_deflection = real("wheel_deflection", wheel_deflection, 0.0, 0.5 * params.H, low_open=True, unit="m")
    damping_ratio = real("damping_ratio", damping_ratio, 0.0, None)
    cornering_stiffness = real("cornering_stiffness", cornering_stiffness, 0.0, None, low_open=True, unit="1/rad")
    th = params.pitch0
    c, s = math.cos(th), math.sin(th)
    l_h = params.l * c
    x_C = -(params.l - params.e) * c + params.f * s  # ground-X of C relative to A at rest
    z_C = (params.l - params.e) * s + params.f * c  # height of C relative to A
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    inertia = Ry @ np.diag([params.theta_x, params.theta_y, params.theta_z]) @ Ry.T
    e_tr = l_h + x_C
    load = params.m * params.g * (l_h - e_tr) / (2 * l_h)  # static load per wheel, m g (l - e) / (2 l)
    k = load / wheel_deflection
    c_susp = 2 * damping_ratio * math.sqrt(k * params.m / 2)
    return TrailerParams(
        l=l_h, b=params.b, e=e_tr, f=z_C, h=params.H, m=params.m, k=k, c=c_susp, k1=math.inf, c1=0.0,
        B=cornering_stiffness, C=1.9, D=1.0, E=0.97, theta_x=float(inertia[0, 0]), theta_y=float(inertia[1, 1]),
        theta_z=float(inertia[2, 2]), g=params.g, eps=wheel_deflection / 50,
    )
