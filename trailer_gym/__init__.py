"""trailer_gym: towed two-wheeled vehicles (Horvath & Takacs 2020) as a simulator and RL benchmark."""

from .dynamics.road import Obstacle
from .params import PARAM_NAMES, TrailerParams
from .simulation import SimulationResult, SpeedProfile, initial_state, simulate, simulate_batch

__version__ = "0.1.0"
__all__ = ["PARAM_NAMES", "Obstacle", "SimulationResult", "SpeedProfile", "TrailerParams", "initial_state",
           "simulate", "simulate_batch", "__version__"]
