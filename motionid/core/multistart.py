"""Running many starts of one problem: in this process or in worker processes.

Failure is data: a start whose solve raises, or whose worker process dies, is recorded as a
:class:`~motionid.core.solution.Solution` with ``success=False`` and the reason; the other starts go on.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from multiprocessing import connection as mp_connection
from typing import Any

import numpy as np

from motionid.core.blas_threads import limit_blas_threads
from motionid.core.checkpoint import check_checkpoint_target
from motionid.core.families import transcribe_any
from motionid.core.heartbeat import Heartbeat
from motionid.core.hints import hints_for
from motionid.core.monitors import Monitors
from motionid.core.solution import Solution
from motionid.core.solver import SolverOptions, stall_scaling
from motionid.core.status import Status
from motionid.core.transcribed import TranscribedNLP
from motionid.errors import MotionIdError

ProgressCallback = Callable[[int, int, Solution], None]

_WORKER: dict = {}


def start_parameters(problem: Any, seed: int, start: int,
                     around: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Parameter guess of start ``start``, seeded by (seed, start): the controller's
    :meth:`~motionid.controllers.base.Controller.random_parameters` within the bounds (uniform
    for most laws), or with ``around = (center, spread)`` uniform within ``center +- spread``
    (clipped to the bounds; e.g. around a pre-trained law, :mod:`motionid.standing.pretrain`)."""
    rng = np.random.default_rng([int(seed), int(start)])
    if around is not None:
        center, spread = around
        return np.clip(center + rng.uniform(-1.0, 1.0, center.size) * spread,
                       problem.lower, problem.upper)
    return problem.controller.random_parameters(rng, problem.lower, problem.upper)


def start_count(starts: Any, nested: bool) -> int:
    """The number of random starts: ``starts``, by default 10, or 0 with a nested start.

    Raises
    ------
    MotionIdError
        For anything but a non-negative integer.
    """
    starts = (0 if nested else 10) if starts is None else starts
    if isinstance(starts, bool) or not isinstance(starts, int | np.integer) or starts < 0:
        raise MotionIdError(f"starts must be a non-negative integer, got {starts!r}")
    return int(starts)


def start_guesses(problem: Any, guesses: list, starts: int, seed: int,
                  checkpoint: Any = None, around: tuple[np.ndarray, np.ndarray] | None = None
                  ) -> list[tuple[int, np.ndarray]]:
    """The ``(seed, parameters)`` of every start: the given guesses first (seeds -1, -2, ...),
    then ``starts`` random ones (:func:`start_parameters`, with ``around``).

    Raises
    ------
    MotionIdError
        For no start at all, a guess the law refuses, or a ``checkpoint`` file name that
        several starts would overwrite.
    """
    ctrl = problem.controller
    tasks = [(-(i + 1), ctrl.check_parameters(p)) for i, p in enumerate(guesses)]
    tasks += [(i, start_parameters(problem, seed, i, around)) for i in range(starts)]
    if not tasks:
        raise MotionIdError("nothing to do: starts=0 and no initial guesses")
    if checkpoint is not None:
        check_checkpoint_target(checkpoint, len(tasks))
    return tasks


def failed_solution(problem: Any, p0: np.ndarray, seed: int,
                    status: str, message: str) -> Solution:
    """A record of a start that produced no result."""
    ctrl = problem.controller
    nan_states = np.full((problem.episodes, problem.n_nodes, problem.plant.n_x), np.nan)
    return Solution(
        status=status, success=False, message=message, iterations=0, seconds=0.0,
        objective=float("inf"), parameters=ctrl.as_dict(p0), initial_parameters=ctrl.as_dict(p0),
        time=problem.time.copy(), states=nan_states, state_names=problem.plant.state_names,
        rms={j: float("nan") for j in problem.tracked}, seed=int(seed),
    )


def _init_worker(problem: Any, options: SolverOptions, monitors: Monitors) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    _WORKER["transcribed"] = transcribe_any(problem, options).prepare(
        monitors=monitors).monitored(monitors)


def _solve_in_worker(p0: np.ndarray, seed: int) -> Solution:
    tp: TranscribedNLP = _WORKER["transcribed"]
    return tp.solve(p0, seed=seed)


def die_with_parent(parent: int, poll: bool = False) -> None:
    """Make this forked child end when ``parent`` does (Linux ``PR_SET_PDEATHSIG``, at once;
    with ``poll``, also a thread that checks twice a second, for other systems). Without it,
    killing ``motionid identify`` with SIGKILL (a scheduler's limit, a watchdog) left its start
    solving on: an NNTD start ran on for 16 minutes, writing its checkpoint, after its parent
    was killed. Study workers (:mod:`motionid.study.executors`) poll as well."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if poll:
        def watch() -> None:
            while True:
                if os.getppid() != parent:
                    os._exit(1)
                time.sleep(0.5)

        threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent:  # the parent died before the lines above took effect
        os._exit(1)


def _solve_in_child(tp: TranscribedNLP, p0: np.ndarray, seed: int, conn,
                    parent: int, alongside: bool, heartbeat: Heartbeat | None = None,
                    states: np.ndarray | None = None, first_iteration: int = 0) -> None:
    die_with_parent(parent)
    if alongside:  # other starts run beside this one: one BLAS thread each (blas_threads)
        limit_blas_threads(1)
    if tp.reporter is not None:
        tp.reporter.heartbeat, tp.reporter.first_iteration = heartbeat, first_iteration
    try:
        sol = tp.solve(p0, seed=seed, states=states)
    except Exception as exc:  # noqa: BLE001 - reported to the parent
        sol = failed_solution(tp.problem, p0, seed, Status.EXCEPTION, f"{type(exc).__name__}: {exc}")
    conn.send(sol)
    conn.close()


def hard_timeout(max_wall_time: float) -> float:
    """Seconds after which a start's process is killed, given IPOPT's wall-time limit
    ``max_wall_time`` [s]: IPOPT checks that limit only between iterations, and one
    pathological iteration (a factorization with heavy pivoting) can last minutes."""
    return 1.25 * float(max_wall_time) + 10.0


@dataclass
class _Running:
    """One forked start: its process, pipe, clock, heartbeat and what it resumes."""

    proc: Any
    recv: Any
    t0: float
    seed: int
    tp: TranscribedNLP
    timeout: float
    heartbeat: Heartbeat | None
    #: (iterations, seconds, notes, resumes so far) of the stalled runs this one resumes,
    #: else None
    resumes: tuple[int, float, str, int] | None = None


def _resume_stalled(run: _Running, since: float, allowed: int
                    ) -> tuple[TranscribedNLP, np.ndarray, np.ndarray, float, str,
                               tuple[int, float, str, int]] | str:
    """The problem, parameters and states to resume a stalled start with, its remaining wall
    time [s], a note for its message and what the resumed run carries (its
    :attr:`_Running.resumes`); or why it cannot be resumed (``allowed``: resumes per start,
    ``Monitors.stall_resumes``)."""
    tp, hb = run.tp, run.heartbeat
    k = hb.iterations
    elapsed = time.monotonic() - run.t0
    z = hb.iterate()[: tp.layout.size]
    first, before, notes, count = run.resumes or (0, 0.0, "", 0)
    where = f"iteration {first + k + 1} ran {since:.0f} s (mean of the {k} before: " \
            f"{(elapsed - since) / max(k, 1):.2g} s), a MUMPS stall"
    if tp.reporter is not None and tp.reporter.checkpoint is not None:  # keep the iterate
        g = np.asarray(tp.functions["constraints"](z)).ravel()
        tp.reporter.checkpoint.write(z, g, first + k, run.seed, before + elapsed,
                                     status=Status.STALLED)
    if count >= allowed:
        return (f"{where}, again after resuming ({notes})" if count else
                f"{where}, not resumed (stall_resumes 0)")
    ipopt = tp.ipopt_of(run.seed)
    left = float(ipopt.get("max_wall_time", 3600.0)) - elapsed
    if left < 1.0:
        return f"{where}, with no wall time left to resume"
    scaling = stall_scaling(int(ipopt.get("mumps_scaling", 0)))
    states, p = tp.layout.unpack(z)
    note = f"resumed at iteration {first + k} with mumps_scaling {scaling} after {where}"
    carried = (first + k, before + elapsed, f"{notes}; {note}" if notes else note, count + 1)
    return tp.with_ipopt(run.seed, mumps_scaling=scaling, max_wall_time=left), p, states, \
        left, note, carried


def _run_forked(tp: TranscribedNLP, guesses: list[tuple[int, np.ndarray]], workers: int,
                timeout: float, finish: Callable[[int, Solution], None],
                monitors: Monitors) -> None:
    """One forked child per start (inherits the built NLP), at most ``workers`` at a time
    (with more than one, each child's BLAS gets one thread, see :mod:`motionid.core.blas_threads`);
    a child that overruns ``timeout`` is killed and a child that dies is recorded. With
    ``monitors.stall_seconds``, a child stuck in one iteration is stopped and its start
    resumed from its last iterate with another MUMPS scaling (:meth:`Monitors.is_stalled`), up
    to ``monitors.stall_resumes`` times."""
    ctx = mp.get_context("fork")
    watch = monitors.stall_seconds is not None and tp.reporter is not None
    pending = list(enumerate(guesses))
    running: dict[int, _Running] = {}

    def launch(i: int, run_tp: TranscribedNLP, seed: int, p0: np.ndarray,
               run_timeout: float, states: np.ndarray | None = None,
               resumes: tuple[int, float, str, int] | None = None) -> None:
        hb = Heartbeat(run_tp.reporter.n_x, ctx) if watch else None
        recv, send = ctx.Pipe(duplex=False)
        first = 0 if resumes is None else resumes[0]
        proc = ctx.Process(target=_solve_in_child,
                           args=(run_tp, p0, seed, send, os.getpid(), workers > 1, hb, states,
                                 first), daemon=True)
        proc.start()
        send.close()
        running[i] = _Running(proc, recv, time.monotonic(), seed, run_tp, run_timeout, hb,
                              resumes)

    originals = {i: p0 for i, (_, p0) in enumerate(guesses)}
    while pending or running:
        while pending and len(running) < workers:
            i, (seed, p0) = pending.pop(0)
            launch(i, tp, seed, p0, timeout)
        waitables = [r.recv for r in running.values()] + [r.proc.sentinel for r in running.values()]
        mp_connection.wait(waitables, timeout=0.5)
        for i, run in list(running.items()):
            sol, seed, p0 = None, run.seed, originals[i]
            if run.recv.poll():
                try:
                    sol = run.recv.recv()
                except (EOFError, OSError) as exc:
                    sol = failed_solution(tp.problem, p0, seed, Status.WORKER_DIED,
                                          f"lost result: {exc}")
            elif not run.proc.is_alive():
                sol = failed_solution(tp.problem, p0, seed, Status.WORKER_DIED,
                                      f"worker process ended with exit code {run.proc.exitcode}")
            elif time.monotonic() - run.t0 > run.timeout:
                run.proc.kill()
                sol = failed_solution(tp.problem, p0, seed, Status.TIMEOUT,
                                      f"killed after {run.timeout:.0f} s (one IPOPT iteration "
                                      "overran the wall-time limit)")
            elif watch and monitors.is_stalled(run.heartbeat.iterations,
                                              *(clock := run.heartbeat.seconds())):
                since = clock[1]
                run.proc.kill()
                plan = _resume_stalled(run, since, monitors.stall_resumes)
                run.proc.join()
                run.recv.close()
                del running[i]
                if isinstance(plan, str):
                    finish(i, failed_solution(tp.problem, p0, seed, Status.STALLED, plan))
                    continue
                new_tp, p, states, left, note, carried = plan
                label = tp.label
                print(f"  [{label}] seed {seed}: {note}", file=sys.stderr, flush=True)
                launch(i, new_tp, seed, p, hard_timeout(left), states, carried)
                continue
            if sol is not None:
                run.proc.join()
                run.recv.close()
                del running[i]
                if run.resumes is not None:
                    k, secs, note, _ = run.resumes
                    sol = replace(sol, iterations=sol.iterations + k, seconds=sol.seconds + secs,
                                  initial_parameters=tp.problem.controller.as_dict(p0),
                                  message=f"{sol.message}; {note}")
                finish(i, sol)


def run_starts(problem: Any, guesses: Iterable[tuple[int, np.ndarray]],
               options: SolverOptions | None = None, workers: int | None = None,
               progress: ProgressCallback | None = None,
               transcribed: TranscribedNLP | None = None,
               timeout: float | None = None, monitors: Monitors | None = None
               ) -> list[Solution]:
    """Solve ``problem`` from each ``(seed, parameter guess)``; results in input order.

    Parameters
    ----------
    workers : int, optional
        Number of starts solved at a time, each in a forked child process where this process
        may fork (else 1 solves in this process); ``None`` uses one per CPU core (at most one
        per start).
    progress : callable, optional
        Called as ``progress(done, total, solution)`` when a start finishes.
    transcribed : TranscribedNLP, optional
        A ready NLP (skips construction).
    monitors : Monitors, optional
        Progress lines, checkpoint and stall watchdog of the starts (default ``Monitors()``:
        the watchdog only).
    timeout : float, optional
        Seconds after which a start's worker process is killed and the start recorded as
        ``"Timeout"`` (default :func:`hard_timeout` of ``options.max_wall_time``; where this
        process may fork, with any number of workers).
    """
    options = options or SolverOptions()
    monitors = monitors or Monitors()
    guesses = list(guesses)
    total = len(guesses)
    if workers is None:
        workers = min(total, os.cpu_count() or 1)
    elif isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise MotionIdError(f"workers must be a positive integer or None, got {workers!r}")
    results: list[Solution | None] = [None] * total
    done = 0

    def finish(i: int, sol: Solution) -> None:
        nonlocal done
        results[i] = sol
        done += 1
        if progress is not None:
            progress(done, total, sol)

    timeout = timeout or hard_timeout(options.max_wall_time)
    fork = can_fork() and own_process(problem, total, monitors)
    if (workers <= 1 or total <= 1) and not fork:
        tp = (transcribed or transcribe_any(problem, options)).prepare(timeout, monitors)
        tp.monitored(monitors)
        for i, (seed, p0) in enumerate(guesses):
            try:
                sol = tp.solve(p0, seed=seed)
            except Exception as exc:  # noqa: BLE001 - record and go on
                sol = failed_solution(problem, p0, seed, Status.EXCEPTION,
                                      f"{type(exc).__name__}: {exc}")
            finish(i, sol)
        return results  # type: ignore[return-value]

    if fork:
        # fork: the children inherit the NLP built here (no import guard needed in the user's
        # script, no rebuild), and each start can be killed on its own. Also with one worker:
        # IPOPT checks its wall-time limit only between iterations, and a start stuck in one
        # factorization (PD with 4 episodes from an unstable 3-episode optimum on the bundled
        # recording: over 30 min, 2.3 GB, with max_wall_time 1500 s) would hold the batch.
        tp = (transcribed or transcribe_any(problem, options)).prepare(timeout, monitors)
        _run_forked(tp.monitored(monitors), guesses, min(workers, total), timeout, finish,
                    monitors)
        return results  # type: ignore[return-value]

    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                             initargs=(problem, options, monitors)) as pool:
        futures = {pool.submit(_solve_in_worker, p0, seed): i
                   for i, (seed, p0) in enumerate(guesses)}
        for fut in as_completed(futures):
            i = futures[fut]
            seed, p0 = guesses[i]
            try:
                sol = fut.result()
            except BrokenProcessPool as exc:
                sol = failed_solution(problem, p0, seed, Status.WORKER_DIED,
                                      f"worker process died: {exc}")
            except Exception as exc:  # noqa: BLE001 - record and go on
                sol = failed_solution(problem, p0, seed, Status.EXCEPTION,
                                      f"{type(exc).__name__}: {exc}")
            finish(i, sol)
    return results  # type: ignore[return-value]


def own_process(problem: Any, starts: int, monitors: Monitors) -> bool:
    """Whether each of ``starts`` starts of ``problem`` is solved in a forked process of its
    own (:attr:`Monitors.own_process`; by default with more than one start, and for one start
    unless the law's hints keep it in this process and the problem has one episode: a PD start
    with 4 episodes once sat 30 min in one factorization)."""
    if monitors.own_process is not None:
        return monitors.own_process
    return (starts > 1 or getattr(problem, "episodes", 1) != 1
            or not hints_for(problem.controller).single_start_in_process)


def can_fork() -> bool:
    """True where this process may fork children (POSIX and not a daemonic worker)."""
    return "fork" in mp.get_all_start_methods() and not mp.current_process().daemon


def solve_start(tp: TranscribedNLP, p0: np.ndarray, seed: int, timeout: float,
                monitors: Monitors | None = None, options: SolverOptions | None = None
                ) -> Solution:
    """Solve one start of a built NLP; failure is returned as data.

    Runs in a forked child killed after ``timeout`` [s] where this process may fork (whatever
    the law, unless ``monitors.own_process`` is False), else here, watched by ``monitors``
    (progress lines, checkpoint, stall watchdog); ``options`` are those ``tp`` was built with
    (used where this process may not fork and a worker rebuilds it).
    """
    monitors = monitors or Monitors()
    if monitors.own_process is None:
        monitors = replace(monitors, own_process=True)
    return run_starts(tp.problem, [(seed, p0)], options, workers=1, transcribed=tp,
                      monitors=monitors, timeout=timeout)[0]
