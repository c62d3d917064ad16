import math

import numpy as np
import pytest

from trailer_gym import TrailerParams
from trailer_gym.trailer.vehicles import VEHICLE_RANGES, random_vehicle


@pytest.fixture
def params() -> TrailerParams:
    return TrailerParams()


# The envs' vehicle draw (VEHICLE_RANGES) keeps f (set per episode from the load height), c1 (the
# damper task's action) and the tyre's C, D, E at their defaults; the tests draw them too, to cover
# the model over the whole plausible range (B then follows from the drawn C D).
TEST_RANGES = VEHICLE_RANGES | {"f": (0.1, 1.0), "c1": (0.0, 500.0), "C": (1.3, 1.9), "D": (0.5, 1.0), "E": (0.0, 0.97)}


def random_params(rng: np.random.Generator, rigid: bool = False) -> TrailerParams:
    """A plausible random trailer (docs/model.md#realistic-parameter-ranges), stable or not."""
    return random_vehicle(rng, TrailerParams(k1=math.inf) if rigid else TrailerParams(), TEST_RANGES)
