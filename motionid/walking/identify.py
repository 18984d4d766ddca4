"""Multi-start identification of the foot-placement controller from a walking recording, on the
engine's multistart runner (:mod:`motionid.core.multistart`).

Backward Euler on 20 ms nodes (SPEC §8); tracked angles trunk, hips, knees, ankles; states
initialized from the data (angles and their finite differences; the pelvis, which is not
measured, at x = 0 and at the height that puts the lowest foot point 1.5 cm into the belt),
then made dynamically consistent by one open-loop tracking solve shared by all starts
(:meth:`~motionid.walking.transcription.TranscribedWalking.prepare`); ``starts`` seeded
random starts of the six controller parameters, drawn by the law
(:meth:`~motionid.controllers.footplacement.FootPlacementController.random_parameters`). Starts
run in forked workers with a hard timeout, the stall watchdog and checkpoints, like standing
ones; a start that fails is kept with its status and never aborts the run.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from motionid.controllers.footplacement import FootPlacementController
from motionid.core.identification import Identification
from motionid.core.monitors import Monitors, split_settings
from motionid.core.multistart import ProgressCallback, hard_timeout, run_starts, start_count, start_guesses
from motionid.core.provenance import provenance
from motionid.core.result_file import read_result, trajectory_on
from motionid.core.solver import SolverOptions
from motionid.errors import MotionIdError
from motionid.plants.gait import GaitPlant
from motionid.walking.problem import WalkingProblem, walking_problem
from motionid.walking.transcription import transcribe_walking
from motionid.walking_recording import WalkingRecording

#: :class:`~motionid.core.solver.SolverOptions` fields of the walking solves (looser than
#: standing's: the gait NLP is larger and its optimum flatter).
DEFAULT_SOLVER = {"tol": 1e-6, "acceptable_tol": 1e-4, "max_iter": 1500, "max_wall_time": 1800.0}


def walking_solver_options(solver_options: SolverOptions | dict | None = None,
                           monitors: Monitors | None = None) -> tuple[SolverOptions, Monitors]:
    """IPOPT settings (:data:`DEFAULT_SOLVER` under the given fields; a ``SolverOptions`` is
    taken as is) and run monitors (:func:`~motionid.core.monitors.split_settings`)."""
    return split_settings(solver_options, monitors, DEFAULT_SOLVER)


def walking_start_from(source: Any, problem: WalkingProblem
                       ) -> tuple[np.ndarray, np.ndarray | None]:
    """Parameters (SI) and per-node unknowns (N x 26, or None without a trajectory) of a
    foot-placement result or checkpoint, the latter interpolated onto ``problem``'s nodes.

    Raises
    ------
    MotionIdError
        For a result of another law, without parameters, or whose trajectory lacks a column
        or does not cover the window.
    """
    result, label = read_result(source)
    if result.get("controller") != problem.controller.name:
        raise MotionIdError(f"{label}: a {result.get('controller')!r} result; walking starts "
                            f"from a {problem.controller.name!r} result or checkpoint")
    if result.get("parameters") is None:
        raise MotionIdError(f"{label} has no parameters (status {result.get('status')!r})")
    p = problem.controller.check_parameters(result["parameters"])
    if not result.get("trajectory"):
        return p, None
    return p, trajectory_on(result, label, problem.time, problem.node_names)


def identify_walking(
    recording: WalkingRecording,
    controller: str | FootPlacementController = "foot-placement",
    *,
    plant: GaitPlant | None = None,
    starts: int | None = None,
    seed: int = 0,
    workers: int | None = None,
    window: tuple[float, float] | None = None,
    bounds: dict[str, tuple[float, float]] | None = None,
    solver_options: SolverOptions | dict | None = None,
    monitors: Monitors | None = None,
    initial: list | None = None,
    progress: ProgressCallback | None = None,
    start_from: str | Path | dict | Identification | None = None,
    effort: float = 1e-6,
    smoothness: float = 0.0,
    init: str = "open_loop",
    two_stage: bool | None = None,
) -> Identification:
    """Identify the foot-placement controller by multi-start direct collocation.

    ``controller``, ``plant``, ``starts``, ``seed``, ``workers``, ``bounds``, ``monitors``,
    ``initial``, ``progress`` and ``start_from`` are those of :func:`motionid.identify`;
    ``solver_options`` go over :data:`DEFAULT_SOLVER`. Walking's own:

    Parameters
    ----------
    window : (float, float), optional
        Time window [s].
    effort, smoothness : float
        Weights of the open-loop torques (default 1e-6) and of the squared accelerations
        (default 0, the source's objective; BENCHMARKS.md, "Walking").
    init : {"open_loop", "data"}
        ``"open_loop"`` (default): one shared tracking solve with every joint driven by
        open-loop torques makes the data-derived states dynamically consistent before the
        starts (:meth:`~motionid.walking.transcription.TranscribedWalking.prepare`);
        ``"data"``: every start begins from the data-derived states.
    two_stage : bool, optional
        Each start first solves for the states with its gains held, then frees them. Default:
        yes, except from a ``start_from`` trajectory (a resumed start goes on in one stage).

    Returns
    -------
    Identification
        With ``extras["open_loop_initialization"]``, the initialization's solve.
    """
    if controller != "foot-placement" and not isinstance(controller, FootPlacementController):
        raise MotionIdError(f"walking identification takes the 'foot-placement' law, got "
                            f"{controller!r}")
    law = controller if isinstance(controller, FootPlacementController) else None
    starts = start_count(starts, start_from is not None)
    solver, watch = walking_solver_options(solver_options, monitors)
    pb = walking_problem(recording, plant, law, window=window, bounds=bounds, effort=effort,
                         smoothness=smoothness, init=init, two_stage=two_stage is not False)
    guesses = list(initial or [])
    if start_from is not None:
        p, pb = _resumed(start_from, pb, two_stage)
        guesses.insert(0, p)
    tasks = start_guesses(pb, guesses, starts, seed, watch.checkpoint)
    tw = transcribe_walking(pb, solver).prepare(hard_timeout(solver.max_wall_time), watch)
    solutions = run_starts(pb, tasks, solver, workers=workers, progress=progress,
                           transcribed=tw, monitors=watch)
    extras = {} if tw.open_loop is None else {"open_loop_initialization": tw.open_loop}
    return Identification.from_starts(pb, solutions, provenance=provenance(seed, solver, watch),
                                      **extras).with_uncertainty(tw)


def _resumed(source: Any, problem: WalkingProblem, two_stage: bool | None
             ) -> tuple[np.ndarray, WalkingProblem]:
    """The first guess from a result or checkpoint, and the problem whose starts begin at its
    trajectory where it has one (then in one stage unless ``two_stage`` is True)."""
    p, nodes = walking_start_from(source, problem)
    if nodes is not None:
        problem = replace(problem, start_nodes=nodes, two_stage=bool(two_stage))
    return p, problem
