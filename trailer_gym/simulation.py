"""Former path of :mod:`trailer_gym.trailer.simulation`, kept so that existing imports keep working (the same module object)."""

import sys

from trailer_gym.trailer import simulation

sys.modules[__name__] = simulation
