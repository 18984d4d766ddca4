"""The one-call entry point: identify a controller from a recording."""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from motionid.controllers import Controller, make_controller
from motionid.errors import MotionIdError, MotionIdWarning, check_unknown_keywords
from motionid.multistart import run_starts, start_parameters
from motionid.nesting import nested_start_name, start_from
from motionid.plants import Plant, SegmentParameters, StandingPlant
from motionid.problem import IdentificationProblem
from motionid.recording import Recording
from motionid.solution import Solution
from motionid.solver import SolverOptions
from motionid.transcription.checkpoint import check_checkpoint_target

#: Starts whose objective is within this fraction of the best count as reaching it [D.3].
AGREEMENT = 0.05


@dataclass(frozen=True)
class Identification:
    """All starts of one identification problem and what they agree on.

    Attributes
    ----------
    problem : IdentificationProblem
    starts : list of Solution
        One per start, in start order; failed starts included.
    best : Solution or None
        The successful start with the lowest objective (None if all failed).
    agreeing_starts : int
        Successful starts whose objective is within 5 % of the best.
    spread : dict
        Per parameter ``{"mean", "std", "percent"}`` over the agreeing starts
        (``percent = 100 std / |mean|``).
    """

    problem: IdentificationProblem
    starts: list[Solution]
    best: Solution | None
    agreeing_starts: int
    spread: dict[str, dict[str, float]]

    @cached_property
    def upright_eigenvalues(self) -> list[list[float]] | None:
        """[[real, imag], ...] [1/s] of the best start's closed loop at its equilibrium near
        upright (computed once: with delays the discretization is refined until it settles)."""
        return None if self.best is None else _eigenvalues(self.problem, self.best)

    @property
    def controller(self) -> Controller:
        """The identified controller's law."""
        return self.problem.controller

    @property
    def agreeing_random_starts(self) -> int:
        """How many of the random starts (seed >= 0; given initial guesses have negative
        seeds) reached within 5 % of the best objective."""
        if self.best is None:
            return 0
        return sum(1 for s in self.starts if s.seed >= 0 and _agrees(s, self.best, AGREEMENT))

    @property
    def parameters(self) -> dict[str, float]:
        """Best parameters by name (SI units)."""
        if self.best is None:
            raise MotionIdError("no start succeeded; see .starts for the IPOPT status of each")
        return self.best.parameters

    def to_dict(self, trajectories: bool = True) -> dict[str, Any]:
        """JSON-ready result (layout of ``motionid identify --output``)."""
        pb = self.problem
        best = self.best
        out: dict[str, Any] = {
            "controller": pb.controller.name,
            "controller_config": pb.controller.to_dict(),
            "plant": pb.plant.to_dict(),
            "status": best.status if best else "AllStartsFailed",
            "parameters": best.parameters if best else None,
            "parameter_units": dict(zip(pb.controller.parameter_names,
                                        pb.controller.parameter_units, strict=True)),
            "objective": best.objective if best else None,
            "rms": best.rms if best else None,
            "rms_deg": {k: float(np.degrees(v)) for k, v in best.rms.items()} if best else None,
            "rms_total_deg": float(np.degrees(best.rms_total)) if best else None,
            "agreeing_starts": self.agreeing_starts,
            "agreeing_random_starts": self.agreeing_random_starts,
            "random_starts": sum(1 for s in self.starts if s.seed >= 0),
            "spread": self.spread,
            "starts": [s.summary() for s in self.starts],
            "problem": {
                "window": [float(pb.time[0]), float(pb.time[-1])],
                "nodes": pb.n_nodes, "scheme": pb.scheme.name, "episodes": pb.episodes,
                "tracked": list(pb.tracked),
                "lower": dict(zip(pb.controller.parameter_names, pb.lower.tolist(), strict=True)),
                "upper": dict(zip(pb.controller.parameter_names, pb.upper.tolist(), strict=True)),
                **{k: v for k, v in pb.meta.items() if k != "recording"},
            },
            "recording": _jsonable(pb.meta.get("recording", {})),
        }
        if best is not None:
            out["upright_eigenvalues"] = self.upright_eigenvalues
        if trajectories and best is not None:
            out["trajectory"] = pb.trajectory_record(best.states)
        return out

    def save(self, path: str | Path) -> Path:
        """Write :meth:`to_dict` as JSON."""
        return write_json(self.to_dict(), path)


def write_json(data: dict[str, Any], path: str | Path) -> Path:
    """Write a result dictionary as indented JSON, creating the folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1))
    return path


def _eigenvalues(pb: IdentificationProblem, best: Solution) -> list[list[float]] | None:
    """[[real, imag], ...] of the closed loop at its equilibrium near upright [1/s]."""
    from motionid.stability import upright_eigenvalues

    try:
        ev = upright_eigenvalues(pb.plant, pb.controller, best.parameters)
    except (MotionIdError, np.linalg.LinAlgError):
        return None
    return [[float(z.real), float(z.imag)] for z in ev]


def _jsonable(obj: Any) -> Any:
    return json.loads(json.dumps(obj, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def _agrees(sol: Solution, best: Solution, tolerance: float) -> bool:
    """A successful start whose objective is within ``tolerance`` of the best one's."""
    return sol.success and sol.objective <= best.objective * (1 + tolerance) + 1e-300


def agreement(solutions: list[Solution], names: tuple[str, ...], tolerance: float = AGREEMENT
              ) -> tuple[Solution | None, int, dict[str, dict[str, float]]]:
    """Best successful solution, number within ``tolerance`` of its objective, and spread."""
    ok = [s for s in solutions if s.success and np.isfinite(s.objective)]
    if not ok:
        return None, 0, {}
    best = min(ok, key=lambda s: s.objective)
    near = [s for s in ok if _agrees(s, best, tolerance)]
    spread = {}
    for n in names:
        vals = np.array([s.parameters[n] for s in near])
        mean = float(vals.mean())
        std = float(vals.std(ddof=1)) if vals.size > 1 else 0.0
        spread[n] = {"mean": mean, "std": std,
                     "percent": float(100 * std / abs(mean)) if mean != 0 else float("nan")}
    return best, len(near), spread


_OPTIONS = {"plant", "starts", "seed", "workers", "nodes_per_second", "scheme", "episodes",
            "process_noise", "noise_seed", "bounds", "solver_options", "initial", "progress",
            "initial_states", "start_from"}


def identify(recording: Recording, controller: str | Controller = "pd", **options: Any
             ) -> Identification:
    """Identify a feedback controller from a recording by multi-start direct collocation.

    Parameters
    ----------
    recording : Recording
        Measured angles and platform motion (windowed and filtered as wanted).
    controller : str or Controller
        ``"pd"``, ``"fpd"`` or a :class:`Controller` instance.
    plant : Plant, optional
        Body model; default a :class:`StandingPlant` from ``recording.meta["segments"]``.
    starts : int
        Number of random starts (default 10, or 0 with ``start_from``) within the bounds:
        uniform, except for laws that draw their own (the lookup table draws smooth maps; see
        ``Controller.random_parameters``).
    seed : int
        Seed of the starts (default 0); start ``i`` uses ``numpy.random.default_rng([seed, i])``.
    workers : int, optional
        Starts solved at a time (default: one per core), each in its own forked process where
        this process may fork (killed if it overruns the wall-time limit, see
        :func:`~motionid.multistart.hard_timeout`), else in this process.
    nodes_per_second : float
        Collocation node rate (default 50 /s).
    scheme : str
        ``"midpoint"`` (default) or ``"backward-euler"``.
    episodes : int
        Episodes of stochastic identification (default 1, deterministic).
    process_noise : float
        Torque noise standard deviation [N m] per episode (default 0.25).
    noise_seed : int
        Seed of the process noise (default 0).
    bounds : dict, optional
        ``{parameter: (lower, upper)}`` overriding the controller's default bounds.
    solver_options : SolverOptions or dict, optional
        IPOPT settings.
    initial : list of array or dict, optional
        Extra parameter guesses tried before the random starts (recorded with seeds -1, -2 ...).
    initial_states : ndarray, optional
        States every start begins from, shape ``(N, 4)`` or ``(episodes, N, 4)`` on this
        window's nodes [rad, rad/s] (default: the measured angles and rates). With ``initial``
        set to a nested law's optimum (e.g. ``NN().embed_fpd``), the optimum's states make the
        start feasible: measured on 100 s, an NN start from the FPD optimum's states converged in
        248 iterations, from the measured states it ran 30 min at 4 GB without converging.
    start_from : path, dict or Identification, optional
        The identified optimum of a simpler law this one contains (PD for FPD and the table,
        FPD for FPDTD, LSCTD and the networks; :mod:`motionid.nesting`): its parameters,
        embedded in this law, are the first guess, and its state trajectory (interpolated onto
        this window's nodes) the states every start begins from, unless ``initial_states`` is
        given (why the states matter: see ``initial_states``; LSCTD begins from the measured
        states, which converged where the FPD optimum's did not, rule 14 of
        :mod:`motionid.controllers.base`). It may also be this law's own
        result with fewer episodes (same noise seed): a stochastic PD whose deterministic
        optimum is unstable converges this way one episode at a time (4 episodes on 100 s of the
        bundled recording from the 3-episode optimum: 43 iterations; from the deterministic
        optimum it did not converge in 600 s).
    progress : callable, optional
        ``progress(done, total, solution)`` after each start.

    Returns
    -------
    Identification
    """
    check_unknown_keywords("identify", options, _OPTIONS)
    ctrl = make_controller(controller) if isinstance(controller, str) else controller
    plant: Plant | None = options.get("plant")
    if plant is None:
        seg = recording.meta.get("segments")
        if seg is None:
            raise MotionIdError(
                "no body model: pass plant=StandingPlant(...) or give segment parameters "
                "(--segments FILE or --mass KG --height M on the command line)"
            )
        plant = StandingPlant(SegmentParameters(**seg))
    source = options.get("start_from")
    starts = options.get("starts", 10 if source is None else 0)
    if not isinstance(starts, int | np.integer) or starts < 0:
        raise MotionIdError(f"starts must be a non-negative integer, got {starts!r}")
    if starts and source is None and not ctrl.random_starts_converge:
        simpler = nested_start_name(ctrl)
        warnings.warn(MotionIdWarning(
            f"{ctrl.name}: its random starts have not converged where measured (BENCHMARKS.md), "
            f"so these {starts} may all fail; start from the {simpler} optimum instead "
            f"(identify(..., start_from=...), motionid identify --start-from {simpler}.json)"),
            stacklevel=2)
    seed = int(options.get("seed", 0))
    solver = options.get("solver_options")
    if not isinstance(solver, SolverOptions):
        solver = SolverOptions.from_mapping(solver)
    problem = IdentificationProblem.from_recording(
        recording, plant, ctrl,
        nodes_per_second=options.get("nodes_per_second", 50.0),
        scheme=options.get("scheme", "midpoint"),
        episodes=options.get("episodes", 1),
        process_noise=options.get("process_noise", 0.25),
        noise_seed=options.get("noise_seed", 0),
        bounds=options.get("bounds"),
    )
    start_states = options.get("initial_states")
    if start_states is not None:
        arr = np.asarray(start_states, dtype=float)
        want = problem.initial_states.shape
        if arr.shape not in (want, (problem.episodes, *want)) or not np.all(np.isfinite(arr)):
            raise MotionIdError(
                f"initial_states must be finite with shape {want} or {(problem.episodes, *want)} "
                f"(nodes x states of this window), got shape {arr.shape}")
        problem = replace(problem, start_states=arr)
    initial = list(options.get("initial") or [])
    if source is not None:
        nested, nested_states = start_from(source, ctrl, problem.time, plant.state_names,
                                           episodes=problem.episodes)
        initial.insert(0, nested)
        if start_states is None and nested_states is not None:
            problem = replace(problem, start_states=nested_states)
    guesses = [(-(i + 1), ctrl.check_parameters(p)) for i, p in enumerate(initial)]
    guesses += [(i, start_parameters(problem, seed, i)) for i in range(starts)]
    if not guesses:
        raise MotionIdError("nothing to do: starts=0 and no initial guesses")
    if solver.checkpoint is not None:
        check_checkpoint_target(solver.checkpoint, len(guesses))
    solutions = run_starts(problem, guesses, solver, workers=options.get("workers"),
                           progress=options.get("progress"))
    best, n_agree, spread = agreement(solutions, ctrl.parameter_names)
    return Identification(problem, solutions, best, n_agree, spread)
