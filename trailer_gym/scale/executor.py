"""``RayExecutor``: the chunks of a ``trailer_gym.trailer.sweeps`` sweep as Ray tasks (Ray Core, no pool of our own)."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence

import ray

from trailer_gym.common.executors import SweepError


class RayExecutor:
    """``executor(fn, arg_tuples)`` for ``trailer_gym.trailer.sweeps``: one Ray task per chunk.

    ``address``: None starts Ray on this machine unless ``RAY_ADDRESS`` names a cluster (Ray's own
    rule); "auto" joins the cluster this machine is part of; "ray://HOST:10001" a remote head through
    Ray Client. Ray is initialised on the first call unless it already is (then it is used as is).

    ``max_retries``: how often Ray re-runs a chunk whose worker process or node died (the chunks
    are pure functions, so a re-run gives the same bits). A chunk that *raises* is not retried
    (``retry_exceptions=False``): the exception is collected and, once every other chunk finished,
    raised as ``SweepError`` with the original exception per failed chunk.
    ``num_cpus``: the CPU share each chunk declares (a chunk runs one kernel call on one thread
    below 32 members; set it to the numba threads a larger chunk uses).
    """

    def __init__(self, address: str | None = None, max_retries: int = 3, num_cpus: float = 1.0,
                 init_kwargs: dict | None = None):
        self.address = address
        self.max_retries = int(max_retries)
        self.num_cpus = float(num_cpus)
        self.init_kwargs = dict(init_kwargs or {})
        self.last_nodes: list[str] = []  # node id that returned each chunk of the last call

    def ensure_initialized(self) -> None:
        if not ray.is_initialized():
            kwargs = dict(self.init_kwargs)
            kwargs.setdefault("log_to_driver", False)
            if self.address is None and not os.environ.get("RAY_ADDRESS"):
                kwargs.setdefault("include_dashboard", False)
            ray.init(address=self.address, **kwargs)

    def __call__(self, fn: Callable, arg_tuples: Sequence[tuple]) -> list:
        self.ensure_initialized()
        task = ray.remote(_run_chunk).options(num_cpus=self.num_cpus, max_retries=self.max_retries,
                                              retry_exceptions=False)
        refs = [task.remote(fn, *args) for args in arg_tuples]
        results: list = [None] * len(refs)
        nodes: list = [None] * len(refs)
        errors: dict[int, BaseException] = {}
        for i, ref in enumerate(refs):  # every chunk is waited for, failed or not
            try:
                nodes[i], results[i] = ray.get(ref)
            except ray.exceptions.RayTaskError as exc:  # the chunk's own exception
                errors[i] = exc.as_instanceof_cause()
            except ray.exceptions.RayError as exc:  # retries exhausted (worker or node lost every time)
                errors[i] = exc
        self.last_nodes = nodes
        if errors:
            raise SweepError(errors, results)
        return results


def _run_chunk(fn: Callable, *args):
    return ray.get_runtime_context().get_node_id(), fn(*args)
