"""What a worker process does with one start, whichever executor sent it.

The worker keeps the NLPs it has built (a problem's transcription costs up to seconds), tries
each new build once in a forked child (a law that kills its process while being built kills
only that child), solves the start in a forked child through :mod:`motionid.core.multistart` (so a
start that crashes or hangs kills only that child and is recorded as ``WorkerDied`` or
``Timeout``), and returns a JSON-ready record. Where the process may not fork (a daemonic Dask
worker) everything runs in the worker itself and the executor records a worker's death.
Nothing here raises for a failing start: failure is data.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import socket
import time
from collections import OrderedDict
from multiprocessing import connection as mp_connection
from typing import Any

import numpy as np

from motionid.core.families import transcribe_any
from motionid.core.multistart import can_fork, failed_solution, solve_start
from motionid.core.solution import Solution
from motionid.core.transcribed import TranscribedNLP
from motionid.errors import MotionIdError
from motionid.study.fit_excerpt import fit_excerpt
from motionid.study.plan import StartTask

#: Built NLPs kept per worker process (least recently used dropped first).
CACHE_SIZE = 8
_CACHE: OrderedDict[str, TranscribedNLP] = OrderedDict()


def _build_in_child(problem: Any, task: StartTask, conn) -> None:
    try:
        transcribe_any(problem, task.solver)
        conn.send(None)
    except Exception as exc:  # noqa: BLE001 - reported to the parent
        conn.send(f"{type(exc).__name__}: {exc}")
    conn.close()


def probe_build(problem: Any, task: StartTask) -> tuple[str, str] | None:
    """Build the NLP once in a forked child first, so that a controller or plant that kills
    its process while being built kills only that child: ``(status, message)`` of the failure,
    or None when the build works (then it is repeated here, deterministically, and cached)."""
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_build_in_child, args=(problem, task, send), daemon=True)
    proc.start()
    send.close()
    if not mp_connection.wait([recv], timeout=task.timeout):
        proc.kill()
        proc.join()
        return "Timeout", f"building the NLP took more than {task.timeout:.0f} s"
    try:
        error = recv.recv()
    except (EOFError, OSError):
        proc.join()
        return "WorkerDied", (f"worker process ended with exit code {proc.exitcode} while "
                              "building the NLP")
    proc.join()
    return None if error is None else ("Exception", f"building the NLP: {error}")


def transcribed(key: str, problem: Any, task: StartTask) -> TranscribedNLP:
    """The NLP of ``problem``, built and prepared once per process and key (a walking
    problem's open-loop initialization runs here, once per worker, in a forked child killed
    after the task's timeout)."""
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    tp = transcribe_any(problem, task.solver).prepare(task.timeout, task.monitors)
    _CACHE[key] = tp
    while len(_CACHE) > CACHE_SIZE:
        _CACHE.popitem(last=False)
    return tp


def record(task: StartTask, sol: Solution, build_seconds: float = 0.0) -> dict[str, Any]:
    """The store record of a start (see :mod:`motionid.study.store`); a successful start's
    holds its thinned fit (:func:`~motionid.study.fit_excerpt.fit_excerpt`)."""
    s = sol.summary()
    rms_total = float(np.degrees(sol.rms_total)) if sol.success else None
    fit = {"fit": fit_excerpt(task.problem, sol)} if (
        sol.success and task.problem is not None and sol.states.size) else {}
    return {
        "problem_id": task.problem_id, "problem_key": task.problem_key, "start": task.start,
        "seed": task.seed, "status": s["status"], "success": s["success"],
        "message": s["message"], "objective": s["objective"], "iterations": s["iterations"],
        "seconds": s["seconds"], "build_seconds": round(build_seconds, 4),
        "parameters": s["parameters"], "initial_parameters": s["initial_parameters"],
        "rms": s["rms"], "rms_total_deg": rms_total,
        "worker": f"{socket.gethostname()}:{os.getpid()}", "finished_at": time.time(), **fit,
    }


def failed_record(task: StartTask, status: str, message: str) -> dict[str, Any]:
    """Record of a start that produced nothing (its worker died, the task raised ...)."""
    problem = task.problem
    if problem is None:  # only the executor's side knows this start; keep what is known
        rec = {"problem_id": task.problem_id, "problem_key": task.problem_key,
               "start": task.start, "seed": task.seed, "status": status, "success": False,
               "message": message, "objective": None, "iterations": 0, "seconds": 0.0,
               "build_seconds": 0.0, "parameters": {}, "initial_parameters": {}, "rms": {},
               "rms_total_deg": None, "worker": None, "finished_at": time.time()}
        return rec
    return record(task, failed_solution(problem, task.initial, task.start, status, message))


def execute(task: StartTask, problem: Any = None) -> dict[str, Any]:
    """Solve one start; always returns a record (never raises for a failing start).

    Parameters
    ----------
    task : StartTask
        The start.
    problem : IdentificationProblem or WalkingProblem, optional
        The problem when it is not in ``task`` (a Dask executor ships it once per worker).
    """
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    problem = problem if problem is not None else task.problem
    if task.problem is None:
        from dataclasses import replace

        task = replace(task, problem=problem)
    t0 = time.perf_counter()
    if task.problem_key not in _CACHE and can_fork():
        failure = probe_build(problem, task)
        if failure is not None:
            return failed_record(task, *failure)
    try:
        tp = transcribed(task.problem_key, problem, task)
    except Exception as exc:  # noqa: BLE001 - a problem that cannot be built fails its starts
        return failed_record(task, "Exception", f"building the NLP: {type(exc).__name__}: {exc}")
    build = time.perf_counter() - t0
    sol = solve_start(tp, task.initial, task.start, task.timeout, task.monitors, task.solver)
    return {**record(task, sol, build), **uncertainty_record(tp, sol)}


def uncertainty_record(tp: TranscribedNLP, sol: Solution) -> dict[str, Any]:
    """A successful start's ``standard_errors``, ``correlation`` and ``uncertainty``
    (:meth:`TranscribedNLP.uncertainty`); ``{"uncertainty": {"error": why}}`` where they cannot
    be computed (a family without them), nothing for a failed start."""
    if not sol.success:
        return {}
    try:
        return tp.uncertainty(sol).record()
    except MotionIdError as exc:
        return {"uncertainty": {"error": str(exc)}}
