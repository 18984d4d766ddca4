"""The current IPOPT iterate of a long solve, written to a result file every so often.

A network law on 100 s of data runs for hours. If the process is killed (a scheduler's time
limit, a reboot, Ctrl-C) the work is lost unless the iterate was saved. A checkpoint is a
result file in the layout of ``motionid identify --output`` with ``status`` ``"Checkpoint"``
(or IPOPT's status when the solve ended without converging): the controller, its parameters
and the state trajectory of the iterate. ``--start-from CHECKPOINT`` (or
``identify(..., start_from=path)``) resumes from it, because a law can start from its own
result (:mod:`motionid.standing.nesting`).

The iterate is not an optimum: it need not satisfy the dynamics (``constraint_violation``
says how far it is from that).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from motionid.core.result_file import RESULT_FORMAT, RESULT_VERSION
from motionid.core.solution import rms_by_name
from motionid.errors import MotionIdError

if TYPE_CHECKING:
    from motionid.core.layout import Layout


def checkpoint_path(template: str | os.PathLike, seed: int) -> Path:
    """The file of start ``seed``: ``template`` with ``{seed}`` replaced by the seed.

    Raises
    ------
    MotionIdError
        If the template has a field other than ``{seed}``.
    """
    text = os.fspath(template)
    try:
        return Path(text.format(seed=seed))
    except (KeyError, IndexError, ValueError) as exc:
        raise MotionIdError(f"checkpoint file name {text!r}: the only field it may hold is "
                            f"{{seed}} ({type(exc).__name__}: {exc})") from None


def check_checkpoint_target(template: str | os.PathLike, starts: int) -> None:
    """Refuse a checkpoint name that several starts would overwrite, or a folder that cannot
    be written, before any solve begins.

    Parameters
    ----------
    template : path
        Checkpoint file name, may hold ``{seed}``.
    starts : int
        Number of starts (guesses and random starts) that will be solved.
    """
    text = os.fspath(template)
    if starts > 1 and "{seed}" not in text:
        raise MotionIdError(f"checkpoint file {text!r} would be overwritten by each of the "
                            f"{starts} starts; put {{seed}} in its name, e.g. "
                            f"'nntd_{{seed}}.json'")
    path = checkpoint_path(text, 0)
    if path.exists() and path.is_dir():
        raise MotionIdError(f"checkpoint file {path} is a folder")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MotionIdError(f"checkpoint file {path}: cannot create its folder ({exc})") from None
    if not os.access(path.parent, os.W_OK):
        raise MotionIdError(f"checkpoint file {path}: its folder {path.parent} is not writable")


class Checkpoint:
    """Writes iterates of one transcribed problem to ``template`` (see :func:`checkpoint_path`).

    Parameters
    ----------
    template : path
        File name; ``{seed}`` in it is replaced by the start's seed.
    every : float
        Least time between two writes during a solve [s].
    problem
        The problem being solved (any family: it gives the tracking errors and the trajectory
        record of an iterate).
    layout : Layout
        Where the states and parameters sit in the decision vector.
    """

    def __init__(self, template: str | os.PathLike, every: float,
                 problem: Any, layout: Layout) -> None:
        self.template, self.every = os.fspath(template), float(every)
        self.problem, self.layout = problem, layout
        self._warned = False

    def record(self, z: np.ndarray, g: np.ndarray, iteration: int, seed: int, seconds: float,
               status: str = "Checkpoint") -> dict[str, Any]:
        """The result dictionary of iterate ``z`` (scaled decision vector) with constraint
        values ``g`` (scaled NLP)."""
        pb = self.problem
        # the solver's unknowns may end with a probe that is not part of the layout
        states, p = self.layout.unpack(np.asarray(z, dtype=float).ravel()[: self.layout.size])
        err = pb.tracking_errors(states)
        rms = rms_by_name(err, pb.tracked)
        g = np.asarray(g, dtype=float).ravel()
        return {
            "format": RESULT_FORMAT, "version": RESULT_VERSION, "family": pb.family,
            "controller": pb.controller.name,
            "controller_config": pb.controller.to_dict(),
            "status": status,
            "message": (f"IPOPT iterate {iteration} of start {seed}, not an optimum; resume "
                        "with --start-from this file"),
            "seed": int(seed),
            "iteration": int(iteration),
            "seconds": float(seconds),
            "constraint_violation": float(np.max(np.abs(g))) if g.size else 0.0,
            "parameters": pb.controller.as_dict(p),
            "rms_deg": {k: float(np.degrees(v)) for k, v in rms.items()},
            "rms_total_deg": float(np.degrees(np.sqrt(np.mean(err**2)))),
            "problem": {"window": [float(pb.time[0]), float(pb.time[-1])],
                        "nodes": pb.n_nodes, "scheme": pb.scheme.name,
                        "episodes": pb.episodes, "tracked": list(pb.tracked)},
            "trajectory": pb.trajectory_record(states),
        }

    def write(self, z: np.ndarray, g: np.ndarray, iteration: int, seed: int, seconds: float,
              status: str = "Checkpoint") -> Path | None:
        """Write the iterate atomically (a killed write leaves the previous file whole).

        A failed write (disk full, folder removed) is reported once on stderr and the solve
        goes on; it returns ``None`` then.
        """
        path = checkpoint_path(self.template, seed)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp.write_text(json.dumps(self.record(z, g, iteration, seed, seconds, status)))
            os.replace(tmp, path)
        except OSError as exc:
            if not self._warned:
                self._warned = True
                print(f"  checkpoint {path} not written ({exc}); the solve goes on",
                      file=sys.stderr, flush=True)
            tmp.unlink(missing_ok=True)
            return None
        return path

