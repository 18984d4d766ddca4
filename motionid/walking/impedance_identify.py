"""Multi-start identification of joint impedance from a walking recording, on the engine's
multistart runner (source chapter VIII).

One open-loop tracking solve shared by the starts makes the data's states dynamically
consistent and gives the baseline-torque estimate
(:meth:`~motionid.walking.impedance_nlp.TranscribedImpedance.prepare`); ``starts`` seeded
starts: the first the law fitted to the initialization's torques
(:mod:`~motionid.walking.impedance_start`), the others random, the gains uniform within their
bounds as in the source; they run in forked workers
with a hard timeout, the stall watchdog and progress lines; a start that fails is kept with
its status.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from motionid.controllers.impedance import ImpedanceController
from motionid.core.identification import Identification
from motionid.core.monitors import Monitors
from motionid.core.multistart import ProgressCallback, hard_timeout, run_starts, start_count, start_guesses
from motionid.core.provenance import provenance
from motionid.core.solver import SolverOptions
from motionid.errors import MotionIdError
from motionid.plants.gait import GaitPlant
from motionid.walking.gait_cycle import ReferenceCycle
from motionid.walking.identify import walking_solver_options
from motionid.walking.impedance_nlp import transcribe_impedance
from motionid.walking.impedance_problem import ImpedanceProblem, impedance_problem
from motionid.walking_recording import WalkingRecording


def identify_impedance(
    recording: WalkingRecording,
    controller: str | ImpedanceController = "impedance",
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
    reference: ReferenceCycle | None = None,
    weights: dict[str, float] | str | None = None,
    problem: ImpedanceProblem | None = None,
    start_nodes: np.ndarray | Identification | None = None,
    fitted_start: bool = True,
    data_angles: bool = False,
) -> Identification:
    """Identify a joint-impedance law by multi-start direct collocation.

    ``plant``, ``starts`` (default 10), ``seed``, ``workers``, ``window``, ``bounds``,
    ``monitors``, ``initial`` and ``progress`` are those of :func:`motionid.identify`; without
    ``initial`` the first of the ``starts`` is the law fitted to the open-loop
    initialization's torques (seed -1), the others random;
    ``solver_options`` go over the walking family's
    :data:`~motionid.walking.identify.DEFAULT_SOLVER`.

    Parameters
    ----------
    controller : "impedance" or ImpedanceController
        Default: four-phase knee and ankle impedance of the left leg.
    reference : ReferenceCycle, optional
        The law's reference motion (:func:`~motionid.walking.impedance_problem.impedance_problem`).
    weights : dict or str, optional
        Objective weights over tracking alone
        (:data:`~motionid.walking.impedance_problem.DEFAULT_WEIGHTS`), or a preset's name
        (``"tracking"``, ``"source"`` for Table VIII, ``"generation"``).
    problem : ImpedanceProblem, optional
        A ready problem (the synthetic generator's, with its pelvis target); the recording's
        options are then not used.
    fitted_start : bool
        Whether the first start is the law fitted to the initialization's torques, after the
        initialization's second, nearly unregularized solve (default); the synthetic
        generation, whose "data" are a reference motion no law made, starts from random gains
        after the first solve only.
    data_angles : bool
        The starts begin at the data's angles (and their rates), the initialization's pelvis
        and torques kept
        (:meth:`~motionid.walking.impedance_nlp.TranscribedImpedance.with_data_angles`): for
        exact data only, and measured on one generated walk only (BENCHMARKS.md,
        "Condition 1"). Default False.
    start_nodes : ndarray or Identification, optional
        States and open-loop torques (N x 24, [N m]) the starts begin from instead of a new
        open-loop initialization, or an identification of the same data and window whose
        initialization is reused (e.g. another phase count's).

    Returns
    -------
    Identification
        With ``extras["open_loop_initialization"]``, the initialization's solve.
    """
    if isinstance(controller, str):
        if controller != "impedance":
            raise MotionIdError(f"impedance identification takes the 'impedance' law, got "
                                f"{controller!r}")
        controller = ImpedanceController()
    elif not isinstance(controller, ImpedanceController):
        raise MotionIdError(f"impedance identification takes an ImpedanceController, got "
                            f"{type(controller).__name__}")
    solver, watch = walking_solver_options(solver_options, monitors)
    pb = problem or impedance_problem(recording, plant, controller, reference=reference,
                                      window=window, bounds=bounds, weights=weights)
    if start_nodes is not None:
        pb = replace(pb, start_nodes=_nodes_of(start_nodes, pb))
    count = start_count(starts, False)
    tasks = start_guesses(pb, list(initial or []), count, seed, watch.checkpoint)  # checks
    tw = transcribe_impedance(pb, solver).prepare(hard_timeout(solver.max_wall_time), watch,
                                                  refine=fitted_start, data_angles=data_angles)
    if fitted_start and not initial and tw.law_start is not None and count > 0:
        tasks = start_guesses(pb, [tw.law_start], count - 1, seed, watch.checkpoint)
    solutions = run_starts(pb, tasks, solver, workers=workers, progress=progress,
                           transcribed=tw, monitors=watch)
    extras: dict[str, Any] = {}
    if tw.open_loop is not None:
        extras["open_loop_initialization"] = tw.open_loop
    return Identification.from_starts(pb, solutions, provenance=provenance(seed, solver, watch),
                                      **extras).with_uncertainty(tw)


def _nodes_of(source: np.ndarray | Identification, problem: ImpedanceProblem) -> np.ndarray:
    """Per-node states and torques (N x 24) from an array or an earlier identification's
    open-loop initialization."""
    if isinstance(source, Identification):
        init = source.extras.get("open_loop_initialization")
        if init is None or not init.success or init.states.shape[1] != problem.n_nodes:
            raise MotionIdError("start_nodes: that identification has no converged "
                                f"initialization on these {problem.n_nodes} nodes")
        source = np.column_stack([init.states[0], init.extras["torques"]])
    nodes = np.asarray(source, dtype=float)
    if nodes.shape != (problem.n_nodes, 24):
        raise MotionIdError(f"start_nodes must have shape ({problem.n_nodes}, 24), got "
                            f"{nodes.shape}")
    return nodes
