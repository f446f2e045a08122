"""Progress of a parallel job: one tqdm bar over the tasks' weights
(:mod:`hydrofem.utils.parallel`).

A task advances the bar with :func:`report_progress` (re-exported by
:mod:`hydrofem.utils.parallel`); :func:`reporting` points it at the running job's bar, in this
process
or, through a queue, from a worker.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence

#: ``report_progress`` target while a task runs: ``reporter(n)``; None when nobody listens.
_reporter: Callable[[int], None] | None = None

def report_progress(n: int = 1) -> None:
    """Advance the progress bar of the running :func:`run` by ``n`` units of the current task.

    A no-op outside a task and on the dask backends (not forwarded). A task never advances
    the bar beyond its own weight; on completion the bar is topped up to the full weight.
    """
    if _reporter is not None:
        _reporter(n)


@contextlib.contextmanager
def reporting(reporter: Callable[[int], None] | None):
    global _reporter
    previous, _reporter = _reporter, reporter
    try:
        yield
    finally:
        _reporter = previous


class Progress:
    """A tqdm bar over the tasks' weights, advanced per task and topped up on completion."""

    def __init__(self, weights: Sequence[float], enabled: bool, desc: str, unit: str):
        self.weights, self.enabled, self.desc, self.unit = weights, enabled, desc, unit
        self.counted = [0] * len(weights)
        self.finished = [False] * len(weights)
        self.bar = None

    def __enter__(self):
        from tqdm.auto import tqdm

        # disable=None: draw only when stderr is a terminal (no carriage returns in logs)
        self.bar = tqdm(total=sum(self.weights), disable=None if self.enabled else True,
                        desc=self.desc, unit=self.unit)
        return self

    def __exit__(self, *exc):
        self.bar.close()
        return False

    def advance(self, i: int, n: float) -> None:
        if self.finished[i]:  # a late message from a completed task
            return
        step = min(n, self.weights[i] - self.counted[i])
        if step > 0:
            self.counted[i] += step
            self.bar.update(step)

    def finish(self, i: int) -> None:
        self.advance(i, self.weights[i] - self.counted[i])
        self.finished[i] = True


def validated_weights(weights, n: int) -> list:
    if weights is None:
        return [1] * n
    try:
        values = [float(w) for w in weights]
    except (TypeError, ValueError):
        raise ValueError(f"weights must be numbers >= 0, got {weights!r}") from None
    if len(values) != n:
        raise ValueError(f"weights must give one number per task ({n}), got {len(values)}")
    if not all(math.isfinite(w) and w >= 0 for w in values):
        raise ValueError(f"weights must be finite numbers >= 0, got {values}")
    return [int(w) if w.is_integer() else w for w in values]
