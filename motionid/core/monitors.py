"""What watches a start while it runs: progress lines, checkpoints and the stall watchdog.

These are settings of a *run*, not of the NLP or of IPOPT (:class:`~motionid.core.solver.
SolverOptions`): the same transcribed problem is solved with whatever monitors each run of the
multistart runner is given (:func:`motionid.core.multistart.run_starts`). User-facing mappings
(``identify(..., solver_options={...})``, ``--solver-option``, a study's ``[solver]`` table)
may hold both kinds; :func:`split_settings` separates them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from typing import Any

from motionid.core.solver import SolverOptions, is_positive_number
from motionid.errors import MotionIdError


@dataclass(frozen=True)
class Monitors:
    """Monitors of the starts of one run.

    Parameters
    ----------
    progress_every : float, optional
        Print a progress line (iteration, objective, constraint violation, elapsed time) to
        stderr at most every this many seconds during one solve [s]; ``None`` (default):
        silent.
    checkpoint : str or path, optional
        Write the current iterate (parameters and trajectories) to this result file at most
        every ``checkpoint_every`` seconds during a solve, and the last iterate when the solve
        ends without converging; ``{seed}`` in the name is replaced by the start's seed
        (needed with several starts). Resume with ``identify(..., start_from=path)``
        (:mod:`motionid.core.checkpoint`). Every family.
    checkpoint_every : float
        Least time between two checkpoint writes [s] (default 60).
    stall_seconds : float, optional
        Watchdog on MUMPS stalls [s]; ``None`` turns it off. A forked start whose current
        iteration has lasted longer than ``stall_seconds`` and ``stall_factor`` times its
        mean iteration so far (after at least 3 iterations) is stopped and resumed from its
        last iterate with another MUMPS scaling (:func:`~motionid.core.solver.stall_scaling`),
        up to ``stall_resumes`` times (docs/notes/benchmarks-chronicle.md, "MUMPS stalls"). Default 120.
    stall_factor : float
        See ``stall_seconds`` (default 20).
    stall_resumes : int
        How many times one start is resumed after a stall (default 1), each time from its
        last iterate with the other of MUMPS's scalings 8 and 77; the next stall ends it with
        status ``Stalled`` (and its iterate in the checkpoint, where one is set). 0 records
        the first stall.
    own_process : bool, optional
        Solve each start in a forked process of its own, where this process may fork: killed
        when it overruns its wall-time limit, watched for stalls. ``None`` (default): so with
        more than one start, and for one start unless the law's solver hints say its single
        start runs in this process
        (:attr:`~motionid.core.hints.SolverHints.single_start_in_process`: PD with one
        episode); ``False``: in this process whenever the starts run one at a time (no hard
        limit, no watchdog).
    """

    progress_every: float | None = None
    checkpoint: str | os.PathLike | None = None
    checkpoint_every: float = 60.0
    stall_seconds: float | None = 120.0
    stall_factor: float = 20.0
    stall_resumes: int = 1
    own_process: bool | None = None

    def __post_init__(self) -> None:
        if self.progress_every is not None and not is_positive_number(self.progress_every):
            raise MotionIdError(
                f"solver option progress_every must be a positive number of seconds or None, "
                f"got {self.progress_every!r}"
            )
        if self.checkpoint is not None and not (isinstance(self.checkpoint, str | os.PathLike)
                                                and os.fspath(self.checkpoint)):
            raise MotionIdError(f"solver option checkpoint must be a file name or None, "
                                f"got {self.checkpoint!r}")
        if not is_positive_number(self.checkpoint_every):
            raise MotionIdError(f"solver option checkpoint_every must be a positive number of "
                                f"seconds, got {self.checkpoint_every!r}")
        if self.stall_seconds is not None and not is_positive_number(self.stall_seconds):
            raise MotionIdError(f"solver option stall_seconds must be a positive number of "
                                f"seconds or None, got {self.stall_seconds!r}")
        if not (is_positive_number(self.stall_factor) and self.stall_factor >= 1):
            raise MotionIdError(f"solver option stall_factor must be a number >= 1, "
                                f"got {self.stall_factor!r}")
        if not (isinstance(self.stall_resumes, int) and not isinstance(self.stall_resumes, bool)
                and self.stall_resumes >= 0):
            raise MotionIdError(f"solver option stall_resumes must be an integer >= 0, "
                                f"got {self.stall_resumes!r}")
        if self.own_process not in (None, True, False):
            raise MotionIdError(f"solver option own_process must be true, false or None, "
                                f"got {self.own_process!r}")

    def is_stalled(self, iterations: int, seconds: float, since_last: float) -> bool:
        """Whether a start that has made ``iterations`` iterations in ``seconds`` [s] and has
        spent ``since_last`` [s] in the current one is stalled (see ``stall_seconds``)."""
        if self.stall_seconds is None or iterations < 3:
            return False
        mean = (seconds - since_last) / iterations
        return since_last > max(self.stall_seconds, self.stall_factor * mean)

    @property
    def watches(self) -> bool:
        """Whether a start needs an iteration callback for these monitors."""
        return (self.progress_every is not None or self.checkpoint is not None
                or self.stall_seconds is not None)


MONITOR_FIELDS = frozenset(f.name for f in fields(Monitors))


def split_settings(data: Any = None, monitors: Monitors | None = None,
                   defaults: dict | None = None) -> tuple[SolverOptions, Monitors]:
    """IPOPT settings and run monitors from what a user gave.

    Parameters
    ----------
    data : SolverOptions, mapping or None
        :class:`SolverOptions` fields, :class:`Monitors` fields and raw IPOPT options by
        name, in one mapping (a ``SolverOptions`` is taken as is).
    monitors : Monitors, optional
        Monitors given apart; then ``data`` may not hold monitor fields.
    defaults : dict, optional
        Mapping under ``data`` (a family's solver defaults).

    Raises
    ------
    MotionIdError
        For a bad value (named), or monitor settings given twice.
    """
    if isinstance(data, SolverOptions):
        return data, monitors or Monitors()
    merged = {**(defaults or {}), **dict(data or {})}
    watch = {k: merged.pop(k) for k in list(merged) if k in MONITOR_FIELDS}
    if watch and monitors is not None:
        raise MotionIdError(f"monitor settings {sorted(watch)} given both in the solver "
                            "options and as monitors")
    try:
        return SolverOptions.from_mapping(merged), monitors or Monitors(**watch)
    except TypeError as exc:
        raise MotionIdError(f"solver options: {exc}") from None
