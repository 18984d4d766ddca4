"""Running many starts of one problem: in this process or in worker processes.

Failure is data: a start whose solve raises, or whose worker process dies, is recorded as a
:class:`~motionid.solution.Solution` with ``success=False`` and the reason; the other starts go on.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

import numpy as np

from motionid.problem import IdentificationProblem
from motionid.solution import Solution
from motionid.solver import SolverOptions
from motionid.transcription.nlp import TranscribedProblem, transcribe

ProgressCallback = Callable[[int, int, Solution], None]

_WORKER: dict = {}


def start_parameters(problem: IdentificationProblem, seed: int, start: int) -> np.ndarray:
    """Parameter guess of start ``start``: uniform within the bounds, seeded by (seed, start)."""
    rng = np.random.default_rng([int(seed), int(start)])
    return rng.uniform(problem.lower, problem.upper)


def failed_solution(problem: IdentificationProblem, p0: np.ndarray, seed: int,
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


def _init_worker(problem: IdentificationProblem, options: SolverOptions) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    _WORKER["transcribed"] = transcribe(problem, options)


def _solve_in_worker(p0: np.ndarray, seed: int) -> Solution:
    tp: TranscribedProblem = _WORKER["transcribed"]
    return tp.solve(p0, seed=seed)


def run_starts(problem: IdentificationProblem, guesses: Iterable[tuple[int, np.ndarray]],
               options: SolverOptions | None = None, workers: int | None = None,
               progress: ProgressCallback | None = None,
               transcribed: TranscribedProblem | None = None) -> list[Solution]:
    """Solve ``problem`` from each ``(seed, parameter guess)``; results in input order.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes; 1 solves in this process; ``None`` uses one per CPU core
        (at most one per start).
    progress : callable, optional
        Called as ``progress(done, total, solution)`` when a start finishes.
    transcribed : TranscribedProblem, optional
        A ready NLP for in-process solving (skips construction).
    """
    options = options or SolverOptions()
    guesses = list(guesses)
    total = len(guesses)
    if workers is None:
        workers = min(total, os.cpu_count() or 1)
    results: list[Solution | None] = [None] * total
    done = 0

    def finish(i: int, sol: Solution) -> None:
        nonlocal done
        results[i] = sol
        done += 1
        if progress is not None:
            progress(done, total, sol)

    if workers <= 1 or total <= 1:
        tp = transcribed or transcribe(problem, options)
        for i, (seed, p0) in enumerate(guesses):
            try:
                sol = tp.solve(p0, seed=seed)
            except Exception as exc:  # noqa: BLE001 - record and go on
                sol = failed_solution(problem, p0, seed, "Exception", f"{type(exc).__name__}: {exc}")
            finish(i, sol)
        return results  # type: ignore[return-value]

    # fork (POSIX) needs no import guard in the user's script and reuses the parent's imports;
    # the parent holds no CasADi solver at this point.
    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    ctx = mp.get_context(method)
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                             initargs=(problem, options)) as pool:
        futures = {pool.submit(_solve_in_worker, p0, seed): i
                   for i, (seed, p0) in enumerate(guesses)}
        for fut in as_completed(futures):
            i = futures[fut]
            seed, p0 = guesses[i]
            try:
                sol = fut.result()
            except BrokenProcessPool as exc:
                sol = failed_solution(problem, p0, seed, "WorkerDied",
                                      f"worker process died: {exc}")
            except Exception as exc:  # noqa: BLE001 - record and go on
                sol = failed_solution(problem, p0, seed, "Exception",
                                      f"{type(exc).__name__}: {exc}")
            finish(i, sol)
    return results  # type: ignore[return-value]
