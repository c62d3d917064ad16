"""Former path of :mod:`trailer_gym.trailer.derivation` (``python -m trailer_gym.derivation`` still runs it)."""
