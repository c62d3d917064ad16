"""RL training, baselines and evaluation for trailer_gym (needs the ``[train]`` extra: torch, SB3).

``trailer_gym`` itself never imports this package.
"""
