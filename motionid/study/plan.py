"""From a study file to its list of problems and starts.

A *problem* is (recording, window, body, controller + options + bounds, episodes, process-noise
seed, discretization, solver options); its ``key`` is a hash of all of that plus the recording
files' contents, so a record in the store belongs to a problem only if nothing that changes the
answer has changed. A *start* is (problem, start index, study seed); its initial parameters are
:func:`motionid.core.multistart.start_parameters` of those, whichever process or machine solves it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from motionid.core.monitors import Monitors, split_settings
from motionid.core.multistart import hard_timeout, start_parameters
from motionid.core.solver import SolverOptions
from motionid.errors import MotionIdError
from motionid.io.walking_csv import read_walking_csv
from motionid.plants import SegmentParameters, StandingPlant
from motionid.recording import Recording
from motionid.standing.problem import IdentificationProblem
from motionid.study.spec import ControllerSpec, RecordingSpec, StudySpec, make_study_controller
from motionid.walking.identify import walking_solver_options
from motionid.walking.impedance_problem import impedance_problem
from motionid.walking.problem import walking_problem
from motionid.walking_recording import WalkingRecording


@dataclass(frozen=True)
class PlannedProblem:
    """One identification problem of a study.

    Attributes
    ----------
    id : str
        Readable unique name, also the folder of its records.
    key : str
        SHA-256 of :attr:`description` (hex).
    description : dict
        Everything that determines the answer (JSON-ready).
    labels : dict
        recording, participant, trial, window, controller, episodes, noise_seed, mass [kg],
        height [m], motion_rms [rad] per tracked joint (the data's RMS about its mean).
    starts : int
        Number of random starts.
    problem : IdentificationProblem or WalkingProblem
        The built description (cheap; the NLP is built in the workers).
    solver : SolverOptions
        The options its starts are solved with (a family's defaults under the study's).
    monitors : Monitors
        What watches its starts (the study's progress, checkpoint and watchdog settings).
    """

    id: str
    key: str
    description: dict[str, Any]
    labels: dict[str, Any]
    starts: int
    problem: Any
    solver: SolverOptions
    monitors: Monitors


@dataclass(frozen=True)
class StartTask:
    """One start to solve; everything a worker needs, picklable.

    Attributes
    ----------
    problem_id, problem_key : str
        The problem it belongs to.
    start : int
        Start index within the problem.
    seed : int
        Study seed; the guess is ``start_parameters(problem, seed, start)``.
    initial : ndarray
        That parameter guess (SI units).
    solver : SolverOptions
        IPOPT options.
    monitors : Monitors
        Progress lines, checkpoint and stall watchdog.
    timeout : float
        Seconds after which the start's process is killed [s].
    problem : IdentificationProblem, WalkingProblem or None
        The problem (None when the executor ships it separately).
    """

    problem_id: str
    problem_key: str
    start: int
    seed: int
    initial: np.ndarray
    solver: SolverOptions
    monitors: Monitors
    timeout: float
    problem: Any


def fingerprint(path: Path) -> str:
    """SHA-256 of a recording file, or of a folder's files (names and contents)."""
    h = hashlib.sha256()
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    for f in files:
        h.update(f.relative_to(path.parent if path.is_file() else path).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def _read(rec: RecordingSpec, cache: dict) -> Recording | WalkingRecording:
    from motionid.io import read_recording

    reader = read_walking_csv if rec.family == "walking" else read_recording
    if rec.path not in cache:
        try:
            cache[rec.path] = reader(rec.path)
        except MotionIdError as exc:
            raise MotionIdError(f"recording {rec.id!r}: {exc}") from None
    return cache[rec.path]


def _segments(rec: RecordingSpec, data: Recording) -> dict[str, float]:
    if rec.segments is not None:
        return rec.segments
    if "segments" in data.meta:
        return dict(data.meta["segments"])
    raise MotionIdError(f"recording {rec.id!r} ({rec.path}): no body model; give `mass` and "
                        "`height`, or `segments`, in the study file")


def plan_study(spec: StudySpec) -> list[PlannedProblem]:
    """All problems of a study, in a fixed order (recordings, windows, controllers, episodes,
    noise seeds); raises :class:`MotionIdError` for data that cannot make a problem."""
    cache: dict = {}
    prints: dict = {}
    solver, monitors = split_settings(spec.solver)
    problems: list[PlannedProblem] = []
    for rec in spec.recordings:
        data = _read(rec, cache)
        if rec.path not in prints:
            prints[rec.path] = fingerprint(rec.path)
        laws = [c for c in spec.controllers if c.family == rec.family]
        if not laws:
            raise MotionIdError(f"recording {rec.id!r} is {rec.family} and the study has no "
                                f"{rec.family} law (controllers: "
                                f"{', '.join(c.label for c in spec.controllers)})")
        if rec.family == "walking":
            problems += [_walking_problem(spec, rec, data, win, law, prints[rec.path])
                         for win in rec.windows for law in laws]
            continue
        seg = _segments(rec, data)
        plant = StandingPlant(SegmentParameters(**seg))
        for win in rec.windows:
            try:
                part = data if win is None else data.window(*win)
                if rec.filter_hz:
                    part = part.filtered(rec.filter_hz)
            except MotionIdError as exc:
                raise MotionIdError(f"recording {rec.id!r}: {exc}") from None
            for ctrl_spec in laws:
                for episodes in ctrl_spec.episodes:
                    seeds = spec.noise_seeds if episodes > 1 else spec.noise_seeds[:1]
                    for noise_seed in seeds:
                        problems.append(_problem(spec, rec, part, plant, seg, win, ctrl_spec,
                                                 episodes, noise_seed, prints[rec.path],
                                                 solver, monitors, len(seeds) > 1))
    ids = [p.id for p in problems]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise MotionIdError(f"study has repeated problems {dup}: give recordings distinct ids "
                            "or windows")
    return problems


def _solver_description(solver: SolverOptions, monitors: Monitors) -> dict[str, Any]:
    """The solver settings in a problem's key: the IPOPT options and, as in stores written
    before the monitors had their own object (so that those still resume), the progress and
    checkpoint settings. The stall watchdog changes how a start is run, not its problem."""
    out = {k: getattr(solver, k) for k in SolverOptions.__dataclass_fields__}
    out.update(progress_every=monitors.progress_every, checkpoint=monitors.checkpoint,
               checkpoint_every=monitors.checkpoint_every)
    return out


def _key(description: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(description, sort_keys=True, default=str).encode()).hexdigest()


def _problem(spec: StudySpec, rec: RecordingSpec, part: Recording, plant: StandingPlant,
             seg: dict, win, ctrl_spec: ControllerSpec, episodes: int, noise_seed: int,
             data_print: str, solver: SolverOptions, monitors: Monitors, several_seeds: bool
             ) -> PlannedProblem:
    ctrl = make_study_controller(ctrl_spec)
    try:
        pb = IdentificationProblem.from_recording(
            part, plant, ctrl, nodes_per_second=spec.nodes_per_second, scheme=spec.scheme,
            episodes=episodes, process_noise=spec.process_noise, noise_seed=noise_seed,
            bounds=ctrl_spec.bounds or None)
    except MotionIdError as exc:
        raise MotionIdError(f"recording {rec.id!r}, controller {ctrl_spec.label!r}: {exc}") from None
    window = None if win is None else [float(win[0]), float(win[1])]
    description = {
        "recording": {"path": str(rec.path), "sha256": data_print, "window": window,
                      "filter_hz": rec.filter_hz},
        "segments": seg,
        "controller": {"name": ctrl_spec.name, "class": ctrl_spec.cls,
                       "options": ctrl_spec.options,
                       "bounds": {k: list(v) for k, v in ctrl_spec.bounds.items()}},
        "episodes": episodes, "noise_seed": noise_seed if episodes > 1 else None,
        "process_noise": spec.process_noise if episodes > 1 else None,
        "nodes_per_second": spec.nodes_per_second, "scheme": spec.scheme,
        "solver": _solver_description(solver, monitors),
    }
    return _planned(rec, win, ctrl_spec, pb, episodes, noise_seed, several_seeds,
                    description, solver, monitors)


def _planned(rec: RecordingSpec, win, law: ControllerSpec, pb: Any, episodes: int,
             noise_seed: int, several_seeds: bool, description: dict[str, Any],
             solver: SolverOptions, monitors: Monitors) -> PlannedProblem:
    """The planned problem of either family: its readable id, its key and its labels."""
    window = None if win is None else [float(win[0]), float(win[1])]
    parts = [rec.id]
    if win is not None and len(rec.windows) > 1:
        parts.append(f"w{win[0]:g}-{win[1]:g}")
    parts += [law.label, f"e{episodes}"]
    if several_seeds:
        parts.append(f"n{noise_seed}")
    ctrl = pb.controller
    labels = {"recording": rec.id, "participant": rec.participant, "trial": rec.trial,
              "window": window, "controller": law.label, "episodes": episodes,
              "noise_seed": noise_seed, "mass": rec.mass, "height": rec.height,
              "motion_rms": {j: float(np.std(pb.measured[:, i])) for i, j in enumerate(pb.tracked)},
              "parameter_names": list(ctrl.parameter_names),
              "parameter_units": list(ctrl.parameter_units)}
    return PlannedProblem(id="__".join(parts).replace("/", "_"), key=_key(description),
                          description=description, labels=labels, starts=law.starts,
                          problem=pb, solver=solver, monitors=monitors)


def _walking_problem(spec: StudySpec, rec: RecordingSpec, data: WalkingRecording, win,
                     law: ControllerSpec, data_print: str) -> PlannedProblem:
    """One walking problem: the foot-placement or impedance law on a window of a walking
    recording, with the walking solver defaults under the study's solver options."""
    solver, monitors = walking_solver_options(spec.solver)
    try:
        if law.name == "impedance":
            pb = impedance_problem(data, controller=make_study_controller(law), window=win,
                                   bounds=law.bounds or None, weights=law.options.get("weights"))
        else:
            pb = walking_problem(data, window=win, bounds=law.bounds or None, **law.options)
    except MotionIdError as exc:
        raise MotionIdError(f"recording {rec.id!r}, controller {law.label!r}: {exc}") from None
    window = None if win is None else [float(win[0]), float(win[1])]
    description = {
        "family": "walking",
        "recording": {"path": str(rec.path), "sha256": data_print, "window": window},
        "controller": {"name": law.name, "options": law.options,
                       "bounds": {k: list(v) for k, v in law.bounds.items()}},
        "plant": pb.plant.to_dict(), "solver": _solver_description(solver, monitors),
    }
    return _planned(rec, win, law, pb, 1, 0, False, description, solver, monitors)


def start_tasks(spec: StudySpec, problem: PlannedProblem, starts: list[int] | None = None
                ) -> list[StartTask]:
    """The :class:`StartTask` of each wanted start of ``problem`` (default: all)."""
    solver = problem.solver
    timeout = spec.timeout or hard_timeout(solver.max_wall_time)
    wanted = range(problem.starts) if starts is None else starts
    return [StartTask(problem.id, problem.key, i, spec.seed,
                      start_parameters(problem.problem, spec.seed, i), solver,
                      problem.monitors, timeout,
                      problem.problem) for i in wanted]
