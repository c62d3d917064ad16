"""Scale-out on Ray (the ``[scale]`` extra: ``ray[tune]``, ``optuna``); the only part of trailer_gym that imports Ray.

- ``RayExecutor``: runs the chunks of ``trailer_gym.trailer.sweeps`` as Ray tasks (``executor=RayExecutor()``).
- ``python -m trailer_gym.scale.sweep``: training sweeps, one Ray Tune trial per (env, algo, seed).
- ``python -m trailer_gym.scale.hpo``: hyperparameter search (Optuna sampler, ASHA early stopping).
- ``trailer_gym.scale.cluster``: a loopback Ray cluster of ``ray start`` nodes (tests, benchmarks).

Nothing in ``trailer_gym`` outside this subpackage imports it (tested).
"""

__all__ = ["RayExecutor"]


def __getattr__(name):  # lazy: trailer_gym.scale.cluster can set RAY_* variables before ray is imported
    if name == "RayExecutor":
        from trailer_gym.scale.executor import RayExecutor

        return RayExecutor
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
