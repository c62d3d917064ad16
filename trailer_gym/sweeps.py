"""Former path of :mod:`trailer_gym.trailer.sweeps`, kept so that existing imports keep working (the same module object)."""

import sys

from trailer_gym.trailer import sweeps

sys.modules[__name__] = sweeps
