"""``python -m trailer_gym.derivation``: the same command as ``python -m trailer_gym.trailer.derivation``."""

import sys

from trailer_gym.trailer.derivation.__main__ import main

if __name__ == "__main__":
    sys.exit(main())
