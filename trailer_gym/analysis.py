"""Former path of :mod:`trailer_gym.trailer.analysis`, kept so that existing imports keep working (the same module object)."""

import sys

from trailer_gym.trailer import analysis

sys.modules[__name__] = analysis
