"""The rocking two-wheeled towed suitcase (docs/suitcase.md).

- ``spatial`` / ``simulate_suitcase``: the non-smooth, non-holonomic spatial model of docs/suitcase.md;
- ``planar_rocking``: the planar Suherman et al. (1997) oracle with delayed restoring moment (docs/suitcase.md#planar-oracle);
- ``critical_obstacle``: the largest survived obstacle at a speed, the basin of Fig. 2b.
"""

from trailer_gym.suitcase.basin import basin_boundary, critical_obstacle
from trailer_gym.suitcase.params import SUITCASE_PARAM_NAMES, SuitcaseParams
from trailer_gym.suitcase.planar import planar_rocking
from trailer_gym.suitcase.simulation import SuitcaseEvent, SuitcaseObstacle, SuitcaseResult, simulate_suitcase, suitcase_initial_state

__all__ = ["SUITCASE_PARAM_NAMES", "SuitcaseEvent", "SuitcaseObstacle", "SuitcaseParams", "SuitcaseResult",
           "basin_boundary", "critical_obstacle", "planar_rocking", "simulate_suitcase", "suitcase_initial_state"]
