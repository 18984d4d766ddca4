"""The immutable description of one identification problem."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from motionid.controllers.base import Controller
from motionid.core.bounds import resolve_bounds
from motionid.core.diagnostics import eigenvalue_verdict
from motionid.core.families import register_family
from motionid.core.schemes import Scheme, get_scheme
from motionid.errors import MotionIdError
from motionid.plants.base import Plant
from motionid.recording import Recording
from motionid.standing.law_torques import law_torques
from motionid.standing.stability import fitted_modes, upright_eigenvalues

#: Default state bounds: angles within +-1 rad, rates within +-5 rad/s.
ANGLE_BOUND = 1.0
RATE_BOUND = 5.0


@dataclass(frozen=True)
class IdentificationProblem:
    """What is to be identified, on which data, with which discretization.

    Build it with :meth:`from_recording`; it holds only arrays and plain objects, so it can be
    sent to worker processes. Transcribe it with :func:`motionid.standing.nlp.transcribe`.

    Attributes
    ----------
    plant, controller
        Body dynamics and the control law whose parameters are unknown.
    time : ndarray, shape (N,)
        Collocation node times [s].
    tracked : tuple of str
        Coordinates whose measured angles are tracked.
    measured : ndarray, shape (N, len(tracked))
        Measured angles at the nodes [rad].
    inputs : ndarray, shape (N - 1, n_u)
        Exogenous input averaged over each interval (platform acceleration [m/s^2]).
    initial_states : ndarray, shape (N, n_x)
        Initial guess of the state trajectory (measured angles and rates).
    scheme : Scheme
        Collocation scheme.
    process_noise : ndarray, shape (episodes, N - 1, n_tau)
        Fixed torque noise [N m] per episode and interval (zeros for a deterministic problem).
    lower, upper : ndarray, shape (n_p,)
        Parameter bounds (SI units).
    state_lower, state_upper : ndarray, shape (n_x,)
        State bounds.
    start_states : ndarray, shape (N, n_x) or (episodes, N, n_x), optional
        State trajectory every start begins from instead of ``initial_states`` (e.g. the
        optimum of a simpler, nested controller); ``initial_states`` still sets the scaling.
    """

    plant: Plant
    controller: Controller
    time: np.ndarray
    tracked: tuple[str, ...]
    measured: np.ndarray
    inputs: np.ndarray
    initial_states: np.ndarray
    scheme: Scheme
    process_noise: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    state_lower: np.ndarray
    state_upper: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    start_states: np.ndarray | None = None
    #: the family whose result files this problem writes
    family: ClassVar[str] = "standing"

    @property
    def n_nodes(self) -> int:
        """Number of collocation nodes."""
        return self.time.size

    @property
    def episodes(self) -> int:
        """Number of episodes (1 = deterministic)."""
        return self.process_noise.shape[0]

    @property
    def step(self) -> float:
        """Node spacing h [s]."""
        return float(self.time[1] - self.time[0])

    def tracking_errors(self, states: np.ndarray) -> np.ndarray:
        """Model minus measured angles, shape ``(episodes, N, n_tracked)`` [rad], of a state
        trajectory ``states`` of shape ``(episodes, N, n_x)``."""
        idx = [self.plant.coordinate_names.index(j) for j in self.tracked]
        return states[:, :, idx] - self.measured[None, :, :]

    def trajectory_record(self, states: np.ndarray, parameters: Any = None) -> dict[str, Any]:
        """The ``trajectory`` entry of a result file: node times [s], the states of the first
        episode by name [rad, rad/s], the measured angles, the interval-mean platform
        acceleration [m/s^2], with ``parameters`` the law's torques ``torque_<joint>`` [N m]
        along the first episode (:func:`~motionid.standing.law_torques.law_torques`) and,
        with several episodes, ``other_episodes``.

        Parameters
        ----------
        states : ndarray, shape (episodes, N, n_x)
            State trajectory of every episode (SI units).
        parameters : dict, optional
            The law's parameters (SI units); without them no torques are recorded.
        """
        names = self.plant.state_names
        traj: dict[str, Any] = {"time": self.time.tolist()}
        for i, name in enumerate(names):
            traj[name] = states[0, :, i].tolist()
        for i, j in enumerate(self.tracked):
            traj[f"measured_{j}"] = self.measured[:, i].tolist()
        traj["platform_acceleration_interval_mean"] = self.inputs[:, 0].tolist()
        if parameters is not None:
            tau = law_torques(self.controller, states[0], self.step, parameters)
            for i, j in enumerate(self.plant.torque_names):
                traj[f"torque_{j}"] = tau[:, i].tolist()
        if self.episodes > 1:  # the states of episodes 2 ... M (episode 1 is above)
            traj["other_episodes"] = [{name: states[e, :, i].tolist()
                                       for i, name in enumerate(names)}
                                      for e in range(1, self.episodes)]
        return traj

    def result_record(self, best: Any, trajectories: bool = True) -> dict[str, Any]:
        """The family's entries of a result file: ``problem`` (window [s], nodes, scheme,
        episodes, tracked joints, bounds, node rate, noise), ``recording`` (its metadata) and,
        with ``trajectories``, the ``trajectory`` of the best start (a Solution or None)."""
        names = self.controller.parameter_names
        out: dict[str, Any] = {
            "problem": {
                "window": [float(self.time[0]), float(self.time[-1])],
                "nodes": self.n_nodes, "scheme": self.scheme.name, "episodes": self.episodes,
                "tracked": list(self.tracked),
                "lower": dict(zip(names, self.lower.tolist(), strict=True)),
                "upper": dict(zip(names, self.upper.tolist(), strict=True)),
                **{k: v for k, v in self.meta.items() if k != "recording"},
            },
            "recording": _jsonable(self.meta.get("recording", {})),
        }
        if trajectories and best is not None:
            out["trajectory"] = self.trajectory_record(best.states, best.parameters)
        return out

    def result_fields(self, best: Any) -> dict[str, Any]:
        """``upright_eigenvalues``: [[real, imag], ...] [1/s] of the best start's closed loop
        at its equilibrium near upright, and ``upright_verdict`` (``"stable"`` or
        ``"unstable"``, :func:`~motionid.core.diagnostics.eigenvalue_verdict`); None where they
        cannot be computed; ``fitted_modes``, the closed loop along the fitted states
        (:func:`~motionid.standing.stability.fitted_modes`); nothing without a best start."""
        if best is None:
            return {}
        try:
            ev = upright_eigenvalues(self.plant, self.controller, best.parameters)
            listed = [[float(z.real), float(z.imag)] for z in ev]
            out = {"upright_eigenvalues": listed, "upright_verdict": eigenvalue_verdict(listed)}
        except (MotionIdError, np.linalg.LinAlgError):
            out = {"upright_eigenvalues": None, "upright_verdict": None}
        out["fitted_modes"] = fitted_modes(self.plant, self.controller, best.parameters,
                                           best.states[0], float(np.mean(np.diff(self.time))))
        return out

    @classmethod
    def from_recording(
        cls,
        recording: Recording,
        plant: Plant,
        controller: Controller,
        *,
        nodes_per_second: float = 50.0,
        scheme: str | Scheme = "midpoint",
        episodes: int = 1,
        process_noise: float = 0.25,
        noise_seed: int = 0,
        bounds: dict[str, tuple[float, float]] | None = None,
        platform_input: str = "interval",
    ) -> IdentificationProblem:
        """Discretize a recording for identification.

        Parameters
        ----------
        recording : Recording
            Measured data (already windowed and filtered as wanted).
        plant, controller
            The closed loop.
        nodes_per_second : float
            Collocation node rate [1/s] (50 in the source's standing work).
        scheme : str or Scheme
            ``"midpoint"`` (default) or ``"backward-euler"``.
        episodes : int
            Number of episodes; above 1 each gets its own fixed process-noise realization.
        process_noise : float
            Standard deviation [N m] of the Gaussian torque noise of each episode when
            ``episodes > 1``.
        noise_seed : int
            Seed of the process noise.
        bounds : dict, optional
            ``{parameter name: (lower, upper)}`` overriding the controller's defaults.
        platform_input : {"interval", "nodes"}
            The platform acceleration of each interval: ``"interval"`` (default) the change of
            platform velocity over it divided by its length
            (:meth:`~motionid.recording.Recording.interval_acceleration`); ``"nodes"`` the mean
            of the recorded acceleration at its two nodes, as the source's code had it
            (:meth:`~motionid.recording.Recording.node_mean_acceleration`).
        """
        inputs_of = {"interval": recording.interval_acceleration,
                     "nodes": recording.node_mean_acceleration}
        if platform_input not in inputs_of:
            raise MotionIdError(f"platform_input must be 'interval' or 'nodes', got "
                                f"{platform_input!r}")
        _check_loop(plant, controller, episodes, process_noise)
        tracked = tuple(j for j in plant.coordinate_names if j in recording.angles)
        if not tracked:
            raise MotionIdError(
                f"recording has none of the plant's coordinates {plant.coordinate_names}"
            )
        t = recording.node_times(nodes_per_second)
        measured = recording.angles_at(t, tracked)
        q0 = recording.angles_at(t, plant.coordinate_names)
        v0 = recording.rates_at(t, plant.coordinate_names)
        inputs = inputs_of[platform_input](t)[:, None]
        rng = np.random.default_rng(noise_seed)
        noise = np.zeros((episodes, t.size - 1, plant.n_tau))
        if episodes > 1:
            noise = rng.normal(0.0, process_noise, size=noise.shape)
        lower, upper = _checked_bounds(controller, bounds, t[-1] - t[0])
        nq = plant.n_q
        state_lower = np.r_[np.full(nq, -ANGLE_BOUND), np.full(nq, -RATE_BOUND)]
        return cls(
            plant=plant, controller=controller, time=t, tracked=tracked, measured=measured,
            inputs=inputs, initial_states=np.column_stack([q0, v0]),
            scheme=get_scheme(scheme), process_noise=noise, lower=lower, upper=upper,
            state_lower=state_lower, state_upper=-state_lower,
            meta={"nodes_per_second": float(nodes_per_second), "platform_input": platform_input,
                  "process_noise_std": float(process_noise) if episodes > 1 else 0.0,
                  "noise_seed": int(noise_seed), "recording": dict(recording.meta)},
        )


register_family(IdentificationProblem, "motionid.standing.nlp:transcribe")


def _jsonable(obj: Any) -> Any:
    return json.loads(json.dumps(obj, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def _check_loop(plant: Plant, controller: Controller, episodes: int,
                process_noise: float) -> None:
    """Refuse a law that does not fit the plant, and bad episode or noise settings."""
    if controller.n_x != plant.n_x or controller.n_tau != plant.n_tau:
        raise MotionIdError(
            f"controller {controller.name!r} (n_x={controller.n_x}, n_tau="
            f"{controller.n_tau}) does not fit plant {plant.name!r} "
            f"(n_x={plant.n_x}, n_tau={plant.n_tau})"
        )
    if not isinstance(episodes, int | np.integer) or episodes < 1:
        raise MotionIdError(f"episodes must be an integer >= 1, got {episodes!r}")
    if not (np.isfinite(process_noise) and process_noise >= 0):
        raise MotionIdError(f"process noise must be >= 0 N m, got {process_noise!r}")


def _checked_bounds(controller: Controller, bounds: dict | None, span: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The law's bounds with ``bounds`` applied, refusing delays that are negative or not
    shorter than the ``span`` [s] of the window."""
    lower, upper = resolve_bounds(controller, bounds)
    longest = controller.max_delay(upper)
    if longest >= span:
        raise MotionIdError(
            f"controller {controller.name!r}: delay of up to {longest:.3f} s is not shorter "
            f"than the {span:.3f} s window"
        )
    for name, lo in zip(controller.parameter_names, lower, strict=True):
        if name.startswith("delay") and lo < 0:
            raise MotionIdError(f"bounds for {name!r}: a delay cannot be negative, got {lo} s")
    return lower, upper
