"""What a forked start tells its parent after every IPOPT iteration: how far it is, and where.

The parent (:mod:`motionid.core.multistart`) creates one :class:`Heartbeat` per start before it
forks the start's process; the start's iteration callback
(:class:`~motionid.core.iteration_report.IterationReporter`) writes the iteration
count, the time and the current iterate into shared memory. From it the parent can tell a
start that is stuck inside one iteration (a MUMPS factorization that delays pivots and
reallocates for minutes) from one that is merely slow, and resume the stuck one from its last
iterate instead of losing it.
"""

from __future__ import annotations

import multiprocessing as mp
import time

import numpy as np


class Heartbeat:
    """Shared iteration count, clock and iterate of one start.

    Parameters
    ----------
    n : int
        Length of the iterate (the NLP's unknowns).
    ctx : multiprocessing context, optional
        The context whose shared memory the forked child inherits (default ``fork``).
    """

    def __init__(self, n: int, ctx=None) -> None:
        ctx = ctx or mp.get_context("fork")
        self._iteration = ctx.Value("q", 0, lock=False)
        self._started = ctx.Value("d", time.monotonic(), lock=False)
        self._last = ctx.Value("d", self._started.value, lock=False)
        self._x = ctx.Array("d", int(n), lock=False)

    def start(self) -> None:
        """Mark the beginning of the solve [monotonic clock]."""
        self._iteration.value = 0
        self._started.value = self._last.value = time.monotonic()

    def beat(self, iteration: int, x: np.ndarray) -> None:
        """Record that ``iteration`` ended at iterate ``x`` (called by the start)."""
        np.frombuffer(self._x, dtype=float)[:] = np.asarray(x, dtype=float).ravel()
        self._last.value = time.monotonic()
        self._iteration.value = int(iteration)

    @property
    def iterations(self) -> int:
        """Iterations finished so far."""
        return int(self._iteration.value)

    def seconds(self) -> tuple[float, float]:
        """Seconds since the start, and since the last finished iteration."""
        now = time.monotonic()
        return now - self._started.value, now - self._last.value

    def iterate(self) -> np.ndarray:
        """A copy of the last recorded iterate."""
        return np.frombuffer(self._x, dtype=float).copy()
