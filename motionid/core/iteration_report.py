"""Progress lines from inside one IPOPT solve, for starts that run for minutes or hours.

IPOPT calls the reporter after every iteration (CasADi's ``iteration_callback``); it prints a
line to stderr at most every ``every`` seconds: the iteration, the objective, the largest
constraint violation of the scaled NLP and the elapsed time. A network law on 100 s of data
runs for an hour; without this the user sees nothing until the start ends. With a
:class:`~motionid.core.checkpoint.Checkpoint` it also writes the iterate to a file at
most every ``checkpoint.every`` seconds, so a killed solve can be resumed.
"""

from __future__ import annotations

import re
import sys
import time
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    from motionid.core.checkpoint import Checkpoint
    from motionid.core.heartbeat import Heartbeat


def casadi_name(label: str) -> str:
    """``label`` as a CasADi function name (letters, digits, single underscores)."""
    name = re.sub(r"[^A-Za-z0-9]+", "_", label).strip("_")
    return name if name[:1].isalpha() else f"nlp_{name}"


class IterationReporter(ca.Callback):
    """CasADi iteration callback that prints a throttled progress line to stderr.

    Parameters
    ----------
    label : str
        What the line names, e.g. the controller (``"nntd"``).
    n_x, n_g : int
        Unknowns and constraints of the NLP.
    every : float or None
        Least time between two lines [s]; ``None``: no lines (only checkpoints).
    objective_unit : str
        Unit printed after the objective.
    checkpoint : Checkpoint, optional
        Writes the iterate at most every ``checkpoint.every`` seconds.

    Attributes
    ----------
    heartbeat : Heartbeat or None
        Set by the process that solves (:mod:`motionid.core.multistart`): receives the iteration
        count and the iterate after every iteration, for the parent's stall watchdog.
    first_iteration : int
        Number of the first iteration (a start resumed after a stall counts on).
    """

    def __init__(self, label: str, n_x: int, n_g: int, every: float | None,
                 objective_unit: str = "", checkpoint: Checkpoint | None = None) -> None:
        ca.Callback.__init__(self)
        self.label, self.n_x, self.n_g = label, int(n_x), int(n_g)
        self.every = None if every is None else float(every)
        self.checkpoint = checkpoint
        self.heartbeat: Heartbeat | None = None
        self.first_iteration = 0
        self.unit = f" {objective_unit}" if objective_unit else ""
        names = [ca.nlpsol_out(i) for i in range(ca.nlpsol_n_out())]
        self._x, self._f, self._g = names.index("x"), names.index("f"), names.index("g")
        self.begin(0)
        self.construct(f"{casadi_name(label)}_iteration_report", {})

    def begin(self, seed: int) -> None:
        """Reset the counter and clocks at the start of a solve from start ``seed``."""
        self.seed, self.iteration = int(seed), self.first_iteration
        if self.heartbeat is not None:
            self.heartbeat.start()
        self.t_start = self.t_last = self.t_saved = time.perf_counter()

    # ---- the CasADi Callback protocol ---------------------------------------------------------
    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.n_x)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.n_g)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        now = time.perf_counter()
        if self.every is not None and now - self.t_last >= self.every:
            self.t_last = now
            f = float(arg[self._f])
            g = np.asarray(arg[self._g]).ravel()
            viol = float(np.max(np.abs(g))) if g.size else 0.0
            print(f"  [{self.label}] seed {self.seed}: iteration {self.iteration}, objective "
                  f"{f:.6g}{self.unit}, constraint violation {viol:.2e}, {now - self.t_start:.0f} s",
                  file=sys.stderr, flush=True)
        if self.checkpoint is not None and now - self.t_saved >= self.checkpoint.every:
            self.t_saved = now
            self.checkpoint.write(np.asarray(arg[self._x]).ravel(), np.asarray(arg[self._g]),
                                  self.iteration, self.seed, now - self.t_start)
        self.iteration += 1
        if self.heartbeat is not None:
            # IPOPT reports its start as iteration 0: calls - 1 iterations are done
            self.heartbeat.beat(max(self.iteration - self.first_iteration - 1, 0),
                                np.asarray(arg[self._x]).ravel())
        return [0]
