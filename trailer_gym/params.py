"""Former path of :mod:`trailer_gym.trailer.params`, kept so that existing imports keep working (the same module object)."""

import sys

from trailer_gym.trailer import params

sys.modules[__name__] = params
