"""Multi-start identification of the foot-placement controller from a walking recording.

Backward Euler on 20 ms nodes (SPEC §8); tracked angles trunk, hips, knees, ankles; states
initialized from the data (angles and their finite differences; the pelvis, which is not
measured, at x = 0 and at the height that puts the lowest foot point 1.5 cm into the belt);
``starts`` seeded random starts of the six controller parameters. A start that fails is kept
with IPOPT's status and never aborts the run. The result's JSON layout follows the standing
case (:meth:`motionid.identify.Identification.to_dict`), plus ``r2`` and ``r2_per_angle``.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from motionid.errors import MotionIdError, check_unknown_keywords
from motionid.identify import agreement, write_json
from motionid.plants.gait import NQ, GaitPlant
from motionid.solver import SolverOptions
from motionid.walking.recording import WalkingRecording
from motionid.walking.reference import ANGLE_NAMES
from motionid.walking.schedule import schedule_nodes, swings_from_stance
from motionid.walking.synthetic import NODE_SPACING, initial_states, make_controller
from motionid.walking.transcription import TranscribedWalking, WalkingProblem, WalkingSolution

#: Effort weight of the open-loop initialization (the synthetic generator's; with the
#: identification's 1e-6 that solve did not converge in 500 iterations on 3 s of data).
OPEN_LOOP_EFFORT = 1e-3
#: Ranges of the random starts (SI units); the bounds of the NLP are wider (see ``BOUNDS``).
START_RANGES = {"p1_position": (0.5, 1.5), "p2_velocity": (0.5, 1.5), "kp_hip": (200.0, 2000.0),
                "kd_hip": (10.0, 150.0), "kp_knee": (200.0, 2000.0), "kd_knee": (10.0, 150.0)}
BOUNDS = {"p1_position": (0.0, 3.0), "p2_velocity": (0.0, 3.0), "kp_hip": (0.0, 5000.0),
          "kd_hip": (0.0, 500.0), "kp_knee": (0.0, 5000.0), "kd_knee": (0.0, 500.0)}
#: :class:`~motionid.solver.SolverOptions` fields of the walking solves (looser than standing's:
#: the gait NLP is larger and its optimum flatter).
DEFAULT_SOLVER = {"tol": 1e-6, "acceptable_tol": 1e-4, "max_iter": 1500, "max_wall_time": 1800.0}


def r_squared(model: np.ndarray, measured: np.ndarray) -> tuple[float, dict[str, float]]:
    """Coefficient of determination overall (all angles pooled about their own means) and per
    angle: ``1 - SSE / SST``."""
    err = model - measured
    dev = measured - measured.mean(axis=0)
    per = {a: float(1 - np.sum(err[:, i] ** 2) / np.sum(dev[:, i] ** 2))
           for i, a in enumerate(ANGLE_NAMES)}
    return float(1 - np.sum(err ** 2) / np.sum(dev ** 2)), per


def walking_problem(recording: WalkingRecording, plant: GaitPlant | None = None,
                    window: tuple[float, float] | None = None,
                    bounds: dict[str, tuple[float, float]] | None = None,
                    effort: float = 1e-6, smoothness: float = 0.0) -> WalkingProblem:
    """The identification NLP's description from a recording (20 ms nodes).

    Raises
    ------
    MotionIdError
        For a window with no complete swing, or bounds naming unknown parameters.
    """
    if not isinstance(recording, WalkingRecording):
        raise MotionIdError(f"walking identification needs a WalkingRecording, got "
                            f"{type(recording).__name__}")
    rec = recording.window(*window) if window is not None else recording
    plant = plant or GaitPlant()
    ctrl, y_target = make_controller(plant)
    n = int(np.floor((rec.time[-1] - rec.time[0]) / NODE_SPACING + 1e-6)) + 1
    t = rec.time[0] + NODE_SPACING * np.arange(n)
    ang, belt, stance = rec.at(t)
    sch = schedule_nodes(t, swings_from_stance(t, stance))
    b = dict(BOUNDS)
    for k, v in (bounds or {}).items():
        if k not in b:
            raise MotionIdError(f"bounds: unknown parameter {k!r}; known: {list(b)}")
        b[k] = (float(v[0]), float(v[1]))
    names = ctrl.parameter_names
    lower = np.array([b[k][0] for k in names])
    upper = np.array([b[k][1] for k in names])
    return WalkingProblem(plant, ctrl, y_target, sch, belt, ang, lower, upper, effort=effort,
                          smoothness=smoothness,
                          meta={"source": rec.meta.get("source", ""), "true": rec.meta.get("true")})


@dataclass(frozen=True)
class WalkingIdentification:
    """All starts of a walking identification and what they agree on."""

    problem: WalkingProblem
    starts: list[WalkingSolution]
    best: WalkingSolution | None
    agreeing_starts: int
    spread: dict[str, dict[str, float]]
    build_seconds: float
    open_loop: WalkingSolution | None = None

    @property
    def r2(self) -> tuple[float, dict[str, float]]:
        """R^2 of the best start, overall and per angle (NaN when every start failed)."""
        if self.best is None:
            return float("nan"), {a: float("nan") for a in ANGLE_NAMES}
        return r_squared(self.best.states[:, 2:NQ], self.problem.measured)

    def to_dict(self, trajectories: bool = True) -> dict[str, Any]:
        """JSON-ready result (layout of the standing ``motionid identify --output``)."""
        pb, best = self.problem, self.best
        ctrl = pb.controller
        r2, r2_per = self.r2
        rms = None
        if best is not None:
            e = best.states[:, 2:NQ] - pb.measured
            rms = {a: float(np.sqrt(np.mean(e[:, i] ** 2))) for i, a in enumerate(ANGLE_NAMES)}
        out: dict[str, Any] = {
            "controller": "foot-placement",
            "controller_config": {"path_x": ctrl.path_x.to_dict(), "path_y": ctrl.path_y.to_dict(),
                                  "thigh": ctrl.thigh, "shank": ctrl.shank,
                                  "leg_length": ctrl.leg_length, "gravity": ctrl.gravity,
                                  "y_target": pb.y_target},
            "plant": pb.plant.to_dict(),
            "status": best.status if best else "AllStartsFailed",
            "parameters": best.parameters if best else None,
            "parameter_units": dict(zip(ctrl.parameter_names, ctrl.parameter_units, strict=True)),
            "objective": best.objective if best else None,
            "rms": rms,
            "rms_deg": {k: float(np.degrees(v)) for k, v in rms.items()} if rms else None,
            "rms_total_deg": float(np.degrees(np.sqrt(best.tracking / len(ANGLE_NAMES)))) if best else None,
            "r2": r2 if best else None,
            "r2_per_angle": r2_per if best else None,
            "agreeing_starts": self.agreeing_starts,
            "agreeing_random_starts": self.agreeing_starts,
            "random_starts": len(self.starts),
            "spread": self.spread,
            "starts": [s.summary() for s in self.starts],
            "open_loop_initialization": self.open_loop.summary() if self.open_loop else None,
            "problem": {
                "window": [float(pb.time[0]), float(pb.time[-1])], "nodes": pb.n_nodes,
                "scheme": "backward-euler", "episodes": 1, "tracked": list(ANGLE_NAMES),
                "lower": dict(zip(ctrl.parameter_names, pb.lower.tolist(), strict=True)),
                "upper": dict(zip(ctrl.parameter_names, pb.upper.tolist(), strict=True)),
                "swings": [[s.leg, s.start, s.end] for s in pb.schedule.swings],
                "build_seconds": self.build_seconds,
            },
            "recording": {k: v for k, v in pb.meta.items() if v is not None},
        }
        if trajectories and best is not None:
            traj: dict[str, Any] = {"time": pb.time.tolist(),
                                    "belt_velocity": np.asarray(pb.belt_velocity).tolist()}
            names = [*pb.plant.coordinate_names, *[f"{c}_rate" for c in pb.plant.coordinate_names]]
            for i, name in enumerate(names):
                traj[name] = best.states[:, i].tolist()
            for i, a in enumerate(ANGLE_NAMES):
                traj[f"measured_{a}"] = pb.measured[:, i].tolist()
            for i, j in enumerate(pb.plant.torque_names):
                traj[f"torque_{j}"] = best.torques[:, i].tolist()
            traj["reference_thigh"] = best.references[:, 0].tolist()
            traj["reference_knee"] = best.references[:, 1].tolist()
            traj["swing_kind"] = pb.schedule.kind.tolist()
            out["trajectory"] = traj
        return out

    def save(self, path: str | Path) -> Path:
        """Write :meth:`to_dict` as JSON."""
        return write_json(self.to_dict(), path)


def start_parameters(seed: int, start: int) -> np.ndarray:
    """Random start ``start`` of seed ``seed``: uniform within :data:`START_RANGES`."""
    rng = np.random.default_rng([seed, start])
    return np.array([rng.uniform(*START_RANGES[k]) for k in START_RANGES])


_OPTIONS = {"plant", "starts", "seed", "window", "bounds", "solver_options", "initial",
            "progress", "effort", "two_stage", "init", "smoothness"}


def identify_walking(recording: WalkingRecording, **options: Any) -> WalkingIdentification:
    """Identify the foot-placement controller by multi-start direct collocation.

    Parameters
    ----------
    recording : WalkingRecording
    starts : int
        Random starts (default 10).
    seed : int
        Seed of the starts (default 0); start ``i`` uses ``default_rng([seed, i])``.
    window : (float, float), optional
        Time window [s].
    bounds : dict, optional
        ``{name: (lower, upper)}`` overriding :data:`BOUNDS`.
    solver_options : dict, optional
        :class:`~motionid.solver.SolverOptions` fields (``tol``, ``max_iter``, ...) or raw
        IPOPT options by name, over :data:`DEFAULT_SOLVER`; invalid values are rejected by name.
    initial : list of dict, optional
        Extra parameter guesses tried first (seeds -1, -2, ...).
    progress : callable, optional
        ``progress(done, total, solution)`` after each start.
    effort : float
        Weight of the open-loop torque regularization (default 1e-6).
    smoothness : float
        Weight of the squared accelerations (default 0: the source's objective; on 3 s of
        synthetic walking the generator's 1e-6 outweighed the tracking term tenfold and every
        start ended with the swing gains near zero).
    init : str
        ``"open_loop"`` (default): before the starts, one tracking solve with every joint driven
        by open-loop torques (no controller, effort weight :data:`OPEN_LOOP_EFFORT`) turns the
        data-derived states (pelvis guessed) into dynamically consistent ones; each start then
        begins from those states and torques, with the reference angles set to the closed-form
        IK of its swing targets. ``"data"``: each start begins from the data-derived states,
        zero torques and tied references.
    two_stage : bool
        Default True: each start first solves for the states with its gains held fixed (a
        tracking problem like the synthetic generator's), then frees the gains from there.
        Iterations and seconds of a start are those of both stages.
    plant : GaitPlant, optional

    Returns
    -------
    WalkingIdentification
    """
    check_unknown_keywords("identify_walking", options, _OPTIONS)
    starts = options.get("starts", 10)
    if not isinstance(starts, int | np.integer) or starts < 0:
        raise MotionIdError(f"starts must be a non-negative integer, got {starts!r}")
    seed = int(options.get("seed", 0))
    solver_options = SolverOptions.from_mapping({**DEFAULT_SOLVER,
                                                 **(options.get("solver_options") or {})})
    if solver_options.checkpoint is not None:
        raise MotionIdError(f"solver option checkpoint ({solver_options.checkpoint!r}) works with "
                            "the standing plant only")
    opts, every = solver_options.ipopt(), solver_options.progress_every
    pb = walking_problem(recording, options.get("plant"), options.get("window"),
                         options.get("bounds"), options.get("effort", 1e-6),
                         options.get("smoothness", 0.0))
    probe = solver_options.probe(pb.controller.indefinite_hessian)
    t0 = _time.perf_counter()
    tw = TranscribedWalking(pb)
    names = pb.controller.parameter_names
    guesses = [(-(i + 1), np.array([float(g[k]) for k in names]))
               for i, g in enumerate(options.get("initial") or [])]
    guesses += [(i, start_parameters(seed, i)) for i in range(starts)]
    if not guesses:
        raise MotionIdError("nothing to do: starts=0 and no initial guesses")
    x0 = initial_states(pb.plant, pb.time, pb.measured)
    progress: Callable | None = options.get("progress")
    init = options.get("init", "open_loop")
    if init not in ("open_loop", "data"):
        raise MotionIdError(f"init must be 'open_loop' or 'data', got {init!r}")
    tau0 = None
    open_loop = None
    if init == "open_loop":  # shared by all starts: every joint open loop, tracking the data
        sch0 = replace(pb.schedule, kind=np.zeros_like(pb.schedule.kind))
        tw0 = TranscribedWalking(replace(pb, schedule=sch0, effort=max(pb.effort, OPEN_LOOP_EFFORT)))
        mid = 0.5 * (pb.lower + pb.upper)
        open_loop = tw0.solve(tw0.pack(x0, None, None, mid), opts, fix_parameters=True,
                              progress_every=every, probe=probe)
        if open_loop.success:
            x0, tau0 = open_loop.states, open_loop.torques
    build = _time.perf_counter() - t0
    solutions = []
    two_stage = bool(options.get("two_stage", True))
    for i, (s, p0) in enumerate(guesses):
        p0 = np.clip(p0, pb.lower, pb.upper)
        refs0 = tw.ik_references(x0, p0) if tau0 is not None else None
        z0 = tw.pack(x0, tau0, refs0, p0)
        first = None
        if two_stage:  # first the states with the start's gains held, then everything
            first = tw.solve(z0, opts, seed=s, fix_parameters=True, progress_every=every,
                             probe=probe)
            if first.success:
                z0 = tw.pack(first.states, first.torques, first.references, p0)
        sol = tw.solve(z0, opts, seed=s, progress_every=every, probe=probe)
        if first is not None:
            sol = replace(sol, iterations=sol.iterations + first.iterations,
                          seconds=sol.seconds + first.seconds,
                          initial_parameters=first.initial_parameters)
        solutions.append(sol)
        if progress is not None:
            progress(i + 1, len(guesses), sol)
    best, n_agree, spread = agreement(solutions, names)
    return WalkingIdentification(pb, solutions, best, n_agree, spread, build, open_loop)
