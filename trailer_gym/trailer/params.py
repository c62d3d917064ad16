"""Typed, frozen, validated parameters of the trailer model.

Field names are the paper's symbols (Horvath & Takacs 2020, Fig. 3 and eqs. 3-9). Defaults are the
Fig. 5 parameter set; the paper gives no inertia tensor, so ``theta_x`` and ``theta_z`` are
calibrated (docs/model.md#inertia-calibration) by ``python -m trailer_gym.trailer.calibration`` to put the 4-DoF model's
unstable speed window at the 10 and 26 m/s read off Fig. 5b.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from trailer_gym.common.validation import param_field as _p, require, require_rigid_body_inertia

FIG5 = "paper Fig. 5"
# Generous upper bounds of the fields that must be positive (c, c1 may be 0): far beyond any trailer
_UPPER = {"l": 100.0, "b": 100.0, "h": 100.0, "m": 1e6, "k": 1e9, "c": 1e9, "c1": 1e9, "B": 100.0, "C": 100.0,
          "D": 100.0, "theta_x": 1e9, "theta_y": 1e9, "theta_z": 1e9, "g": 100.0, "eps": 1.0}
# [m/s] (360 km/h) the highest towing speed the model is run or analysed at: simulation.resolved_speed checks
# the RK4 step's stability only up to this speed, and no road vehicle tows a trailer faster
MAX_SPEED = 100.0


def static_free_length(l, e, h, m, k, g):
    """Spring free length L0 = h + m g (l - e) / (2 k l) of eq. (9) that puts the strut at d = h under
    the static wheel load (paper §3) [m]. Plain arithmetic: the kernel compiles this same function."""
    return h + m * g * (l - e) / (2.0 * k * l)


@dataclass(frozen=True)
class TrailerParams:
    """Parameters of the 4-DoF trailer (SI units; see each field's metadata for meaning and source).

    ======== ======== ===================================================== ==========================
    field    unit     meaning                                               default source
    ======== ======== ===================================================== ==========================
    l        m        towing length, hitch A to axle                        Fig. 5
    b        m        half track width (track 2b)                           Fig. 5
    e        m        centre of mass ahead of the axle                      Fig. 5
    f        m        centre of mass above the roll axis (hitch height)     Fig. 5
    h        m        hitch / roll-axis / strut-top height above the road   Fig. 5
    m        kg       trailer mass                                          Fig. 5
    k        N/m      suspension + tyre stiffness per wheel, eq. (9)        Fig. 5
    c        N s/m    suspension + tyre damping per wheel, eq. (9)          Fig. 5
    k1       N/m      lateral hitch stiffness (inf: rigid hitch, 3 DoF)     Fig. 5b
    c1       N s/m    lateral hitch damping                                 Fig. 5b
    B        1/rad    Magic Formula stiffness factor, eq. (7)               Fig. 4
    C        1        Magic Formula shape factor                            Fig. 4
    D        1        Magic Formula peak factor (friction coefficient)      Fig. 4
    E        1        Magic Formula curvature factor (<= 1)                 Fig. 4
    theta_x  kg m^2   roll inertia about C, eq. (5)                         calibrated, model.md#inertia-calibration
    theta_y  kg m^2   pitch inertia about C                                 box of width 2.0 m
    theta_z  kg m^2   yaw inertia about C                                   calibrated, model.md#inertia-calibration
    g        m/s^2    gravitational acceleration                            model.md#parameters
    eps      m        smoothing width of H(L0 - d) in eq. (9)               model.md#suspension-law-and-smoothing
    eps_force N       smoothing width of H(F) in eq. (9); None: k * eps     model.md#suspension-law-and-smoothing
    ======== ======== ===================================================== ==========================

    Physically meaningless values raise ``ValueError`` naming the field and its allowed range.
    Unstable but possible values (e.g. k below the critical stiffnesses) are accepted.
    """

    l: float = _p(3.0, "m", "towing length, hitch A to axle", FIG5)
    b: float = _p(0.8, "m", "half track width", FIG5)
    e: float = _p(1.0, "m", "centre of mass ahead of the axle", FIG5)
    f: float = _p(1.0, "m", "centre of mass above the roll axis", FIG5)
    h: float = _p(0.5, "m", "hitch and strut-top height above the road", FIG5)
    m: float = _p(3000.0, "kg", "trailer mass", FIG5)
    k: float = _p(60000.0, "N/m", "suspension stiffness per wheel", FIG5)
    c: float = _p(6000.0, "N s/m", "suspension damping per wheel", FIG5)
    k1: float = _p(10000.0, "N/m", "lateral hitch stiffness; math.inf selects the rigid hitch", FIG5 + "b")
    c1: float = _p(100.0, "N s/m", "lateral hitch damping", FIG5 + "b")
    B: float = _p(10.0, "1/rad", "Magic Formula stiffness factor", "paper Fig. 4")
    C: float = _p(1.9, "1", "Magic Formula shape factor", "paper Fig. 4")
    D: float = _p(1.0, "1", "Magic Formula peak factor", "paper Fig. 4")
    E: float = _p(0.97, "1", "Magic Formula curvature factor", "paper Fig. 4")
    theta_x: float = _p(1754.4, "kg m^2", "roll inertia about C", "calibrated: python -m trailer_gym.trailer.calibration")
    theta_y: float = _p(2725.7, "kg m^2", "pitch inertia about C",
                        "theta_x + theta_z - m W^2/6, homogeneous box of width W = 2.0 m")
    theta_z: float = _p(2971.3, "kg m^2", "yaw inertia about C", "calibrated: python -m trailer_gym.trailer.calibration")
    g: float = _p(9.81, "m/s^2", "gravitational acceleration", "docs/model.md#parameters")
    eps: float = _p(1e-3, "m", "smoothing width of H(L0 - d), eq. (9)", "docs/model.md#suspension-law-and-smoothing (paper gives none)")
    eps_force: float | None = _p(None, "N", "smoothing width of H(F), eq. (9); None means k * eps",
                                 "docs/model.md#suspension-law-and-smoothing (paper gives none)")

    def __post_init__(self) -> None:
        for f_ in dataclasses.fields(self):
            value = getattr(self, f_.name)
            if f_.name == "eps_force" and value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise TypeError(f"TrailerParams.{f_.name} must be a real number, got {value!r}")
            object.__setattr__(self, f_.name, float(value))
        for name, top in _UPPER.items():  # beyond these no trailer exists and the arithmetic overflows
            nonnegative = name in ("c", "c1")
            self._require(name, lambda x: math.isfinite(x) and (x >= 0 if nonnegative else x > 0) and x <= top,
                          f"a finite number in {'[' if nonnegative else '('}0, {top:g}]")
        self._require("k1", lambda x: x > 0 and not math.isnan(x) and (x <= 1e12 or math.isinf(x)),
                      "in (0, 1e12] (math.inf for a rigid hitch)")
        self._require("E", lambda x: math.isfinite(x) and -100 <= x <= 1, "a finite number in [-100, 1] (Pacejka: E <= 1)")
        self._require("e", lambda x: math.isfinite(x) and -self.l < x < self.l,
                      f"in (-l, l) = ({-self.l}, {self.l}) m so that the wheels carry load")
        self._require("f", lambda x: math.isfinite(x) and -self.h < x <= 100, f"in (-h, 100] = ({-self.h}, 100] m (C above the road)")
        if self.eps_force is not None:
            self._require("eps_force", lambda x: math.isfinite(x) and x > 0, "a finite number > 0 or None")
        require_rigid_body_inertia(self)

    def _require(self, name: str, ok, allowed: str) -> None:
        require(self, name, ok, allowed)

    # derived quantities
    @property
    def rigid_hitch(self) -> bool:
        """k1 = inf: the 3-DoF model with u = 0 (paper §3.2)."""
        return math.isinf(self.k1)

    @property
    def force_smoothing(self) -> float:
        """Resolved smoothing width of H(F) in eq. (9) [N]."""
        return self.k * self.eps if self.eps_force is None else self.eps_force

    @property
    def free_length(self) -> float:
        """Static spring free length L0 (``static_free_length``) [m]."""
        return static_free_length(self.l, self.e, self.h, self.m, self.k, self.g)

    @property
    def static_wheel_load(self) -> float:
        """Vertical load on each tyre in rectilinear motion, m g (l - e) / (2 l) [N]."""
        return self.m * self.g * (self.l - self.e) / (2 * self.l)

    def replace(self, **changes) -> TrailerParams:
        return dataclasses.replace(self, **changes)

    def to_array(self) -> np.ndarray:
        """Values in ``PARAM_NAMES`` order (k1 = inf kept; eps_force resolved)."""
        values = {f_.name: getattr(self, f_.name) for f_ in dataclasses.fields(self)}
        values["eps_force"] = self.force_smoothing
        return np.array([values[n] for n in PARAM_NAMES], dtype=np.float64)


PARAM_NAMES = tuple(f_.name for f_ in dataclasses.fields(TrailerParams))
