"""Former path of :mod:`trailer_gym.trailer.calibration` (``python -m trailer_gym.calibration`` still runs it)."""

import sys

from trailer_gym.trailer import calibration

if __name__ == "__main__":
    sys.exit(calibration.main())
sys.modules[__name__] = calibration
