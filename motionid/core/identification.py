"""The result of one identification problem, of any family: all its starts and what they
agree on, and the result file it writes.

A family's problem supplies the parts of the result file that are its own
(:meth:`family_record`: the problem's description, the recording, the trajectory of the best
start and family figures such as upright eigenvalues or R^2); the rest is common.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from motionid.core.diagnostics import diagnose
from motionid.core.result_file import RESULT_FORMAT, RESULT_VERSION
from motionid.core.solution import Solution
from motionid.core.status import Status
from motionid.core.uncertainty import Uncertainty
from motionid.errors import MotionIdError

#: Starts whose objective is within this fraction of the best count as reaching it [D.3].
AGREEMENT = 0.05


@dataclass(frozen=True, repr=False)
class Identification:
    """All starts of one identification problem and what they agree on.

    Attributes
    ----------
    problem
        The family's problem description (e.g.
        :class:`~motionid.standing.problem.IdentificationProblem`,
        :class:`~motionid.walking.transcription.WalkingProblem`).
    starts : list of Solution
        One per start, in start order; failed starts included.
    best : Solution or None
        The successful start with the lowest objective (None if all failed).
    agreeing_starts : int
        Successful starts whose objective is within 5 % of the best.
    spread : dict
        Per parameter ``{"mean", "std", "percent"}`` over the agreeing starts
        (``percent = 100 std / |mean|``).
    extras : dict
        Family results beside the starts, by name (walking: ``"open_loop_initialization"``,
        the :class:`Solution` of the solve that initialized the states; ``"uncertainty"``,
        see :meth:`with_uncertainty`).
    """

    problem: Any
    starts: list[Solution]
    best: Solution | None
    agreeing_starts: int
    spread: dict[str, dict[str, float]]
    extras: dict[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        best = self.best
        fit = (f"{best.status}, RMS {np.degrees(best.rms_total):.3f} deg" if best is not None
               else Status.ALL_STARTS_FAILED.value)
        return (f"<Identification {self.problem.family} {self.controller.name}: {fit}, "
                f"{self.agreeing_starts}/{len(self.starts)} starts agree; "
                "motionid.load_result(it) for tables and figures>")

    @classmethod
    def from_starts(cls, problem: Any, starts: list[Solution], **extras: Any) -> Identification:
        """The result of ``starts`` of ``problem``: the best start and the agreement."""
        best, n_agree, spread = agreement(starts, problem.controller.parameter_names)
        return cls(problem, starts, best, n_agree, spread, dict(extras))

    def with_uncertainty(self, transcribed: Any) -> Identification:
        """A copy with the best start's parameter uncertainty in ``extras["uncertainty"]``
        (:meth:`TranscribedNLP.uncertainty <motionid.core.transcribed.TranscribedNLP.
        uncertainty>` of the NLP the starts were solved with): an
        :class:`~motionid.core.uncertainty.Uncertainty`, or ``{"error": why}`` where it cannot
        be computed (a singular KKT block, a family without it). Unchanged when every start
        failed."""
        if self.best is None:
            return self
        try:
            value: Any = transcribed.uncertainty(self.best)
        except MotionIdError as exc:
            value = {"error": str(exc)}
        return replace(self, extras={**self.extras, "uncertainty": value})

    @property
    def uncertainty(self) -> Uncertainty | None:
        """The best start's standard errors, correlation and flat directions, where computed
        (:meth:`with_uncertainty`)."""
        value = self.extras.get("uncertainty")
        return value if isinstance(value, Uncertainty) else None

    @cached_property
    def family_fields(self) -> dict[str, Any]:
        """The family's figures of the best start (computed once; standing:
        ``upright_eigenvalues``, absent when every start failed; walking: ``r2`` and
        ``r2_per_angle``, None when every start failed)."""
        return self.problem.result_fields(self.best)

    @property
    def upright_eigenvalues(self) -> list[list[float]] | None:
        """[[real, imag], ...] [1/s] of the best start's closed loop at its equilibrium near
        upright (standing; None elsewhere or when it cannot be computed)."""
        return self.family_fields.get("upright_eigenvalues")

    @property
    def r2(self) -> tuple[float, dict[str, float]]:
        """R^2 of the best start's tracked angles, overall and per angle (NaN when every start
        failed)."""
        if self.family_fields.get("r2") is None:
            return float("nan"), {a: float("nan") for a in self.problem.tracked}
        return self.family_fields["r2"], self.family_fields["r2_per_angle"]

    @property
    def controller(self) -> Any:
        """The identified law."""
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
        """JSON-ready result (layout of ``motionid identify --output``, :data:`RESULT_FORMAT`
        version :data:`RESULT_VERSION`)."""
        pb, best = self.problem, self.best
        ctrl = pb.controller
        names = ctrl.parameter_names
        out: dict[str, Any] = {
            "format": RESULT_FORMAT, "version": RESULT_VERSION, "family": pb.family,
            "controller": ctrl.name,
            "controller_config": ctrl.to_dict(),
            "plant": pb.plant.to_dict(),
            "status": best.status if best else Status.ALL_STARTS_FAILED.value,
            "parameters": best.parameters if best else None,
            "parameter_units": dict(zip(names, ctrl.parameter_units, strict=True)),
            "objective": best.objective if best else None,
            "rms": best.rms if best else None,
            "rms_deg": {k: float(np.degrees(v)) for k, v in best.rms.items()} if best else None,
            "rms_total_deg": float(np.degrees(best.rms_total)) if best else None,
            "agreeing_starts": self.agreeing_starts,
            "agreeing_random_starts": self.agreeing_random_starts,
            "random_starts": sum(1 for s in self.starts if s.seed >= 0),
            "spread": self.spread,
            "starts": [s.summary() for s in self.starts],
        }
        out.update(pb.result_record(best, trajectories))
        out.update(self.family_fields)
        out["diagnostics"] = diagnose(self)
        for name, value in self.extras.items():
            if isinstance(value, Uncertainty):
                out.update(value.record())  # standard_errors, correlation, uncertainty
            else:
                out[name] = value.summary() if isinstance(value, Solution) else value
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
