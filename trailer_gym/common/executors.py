"""How a sweep's chunks are run: the executor protocol, the in-process executor and the sweep error.

An executor is ``executor(fn, arg_tuples) -> [fn(*args) for args in arg_tuples]`` in order; every
chunk runs even when another raises, and then ``SweepError`` reports the failed ones. The in-process
``serial`` lives here; ``trailer_gym.scale.RayExecutor`` (the [scale] extra) runs chunks as Ray
tasks. Both ``trailer_gym.trailer.sweeps`` and ``trailer_gym.scale`` import this module, not each other.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

Executor = Callable[[Callable, Sequence[tuple]], list]


class SweepError(RuntimeError):
    """Some chunks of a sweep raised; ``errors`` maps the chunk index to its exception. The other
    chunks ran to the end (their results are in ``results``, None where a chunk failed)."""

    def __init__(self, errors: dict[int, BaseException], results: list):
        self.errors, self.results = errors, results
        index, exc = next(iter(errors.items()))
        lines = str(exc).strip().splitlines() or [""]  # a remote error's text ends with the original "Type: message"
        text = lines[-1] if len(lines) > 1 else f"{type(exc).__name__}: {lines[0]}"
        super().__init__(f"{len(errors)} of {len(results)} sweep chunks failed; chunk {index}: {text}")


def serial(fn: Callable, arg_tuples: Sequence[tuple]) -> list:
    """The in-process executor: every chunk in turn; a failing chunk does not stop the others."""
    results: list = []
    errors: dict[int, BaseException] = {}
    for i, args in enumerate(arg_tuples):
        try:
            results.append(fn(*args))
        except Exception as exc:  # noqa: BLE001 - collected and re-raised as SweepError below
            results.append(None)
            errors[i] = exc
    if errors:
        raise SweepError(errors, results)
    return results
