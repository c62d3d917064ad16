"""Stability and bifurcation analysis of the trailer's rectilinear motion (paper §3 and beyond).

One import point for three layers that do not import this module (so no circle):

- ``trailer_gym.trailer.linear``: M, C, K of eq. (10) from the derived model, characteristic roots (eq. 16),
  the closed-form critical stiffnesses of eqs. (14), (17), (18), the unstable speed window (Fig. 5b)
  and the RK4 step limit.
- ``trailer_gym.trailer.hopf``: Hopf points of the rectilinear motion along the speed and the first
  Lyapunov coefficient (criticality) from the nonlinear right-hand side (eqs. 2-9).
- ``trailer_gym.trailer.continuation``: the limit-cycle branch born at a Hopf point, by shooting and
  pseudo-arclength continuation, with Floquet multipliers, folds of cycles and wheel lift-off.
"""

from __future__ import annotations

from trailer_gym.trailer.continuation import BranchEvent, BranchPoint, PeriodicBranch, periodic_orbits
from trailer_gym.trailer.hopf import (HopfCriticality, HopfPoint, criticality, first_lyapunov_coefficient, hopf_points,
                   lyapunov_coefficient, smooth_vector_field)
from trailer_gym.trailer.linear import (COORDINATES_3DOF, COORDINATES_4DOF, characteristic_roots, critical_stiffnesses,
                     critical_stiffnesses_numeric, linearize, rightmost_root, rk4_stable_dt, state_matrix,
                     unstable_speed_range)

__all__ = [
    "COORDINATES_3DOF", "COORDINATES_4DOF", "linearize", "state_matrix", "characteristic_roots", "rightmost_root",
    "unstable_speed_range", "rk4_stable_dt", "critical_stiffnesses", "critical_stiffnesses_numeric",
    "HopfPoint", "HopfCriticality", "hopf_points", "first_lyapunov_coefficient", "criticality",
    "lyapunov_coefficient", "smooth_vector_field",
    "PeriodicBranch", "BranchPoint", "BranchEvent", "periodic_orbits",
]
