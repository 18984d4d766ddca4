"""The description of one joint-impedance identification problem (source chapter VIII).

The gait model walks on the perturbed belt; the controlled joints of one leg follow the
impedance law (:mod:`motionid.controllers.impedance`), every other joint an open-loop torque
per node. Nodes are 20 ms apart (backward Euler, as the walking family) and lie where the
controlled leg's gait events place them in their cycle. The objective is the source's five
terms (§8.2.1), each a mean over the nodes:

===============  ==========  ======================================================  ============
weight           Table VIII  term                                                    unit
===============  ==========  ======================================================  ============
``tracking``     100         summed squared error of the seven tracked angles        rad^2
``motion``       5e-3        summed squared node-to-node rates of those angles       (rad/s)^2
``torque``       1e-5        summed squared rates of the open-loop and baseline      (N m/s)^2
                             torques
``impedance``    1e-7        summed squared impedance (PD) torques                   (N m)^2
``periodicity``  0.1         squared difference of each joint's first and last       (N m)^2
                             baseline sample (not a mean)
``effort``       0           summed squared open-loop torques over 100 N m           -
``acceleration`` 0           summed squared node-to-node accelerations of the nine   (rad/s^2)^2
                             coordinates (effort and acceleration are not the
                             source's: the open-loop initialization's)
===============  ==========  ======================================================  ============

The terms are in SI units. Three weight sets are named (:data:`WEIGHT_PRESETS`): ``"source"``,
Table VIII; ``"tracking"``, the identification's default, tracking alone (``motion`` and
``impedance`` 0, ``torque`` 1e-10); ``"generation"``, the synthetic generation's (``torque``
1e-8, ``impedance`` 1e-4). BENCHMARKS.md, "Joint impedance", measures how the weights move the
optimum.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from motionid.controllers.impedance import ImpedanceController
from motionid.core.bounds import resolve_bounds
from motionid.core.families import register_family
from motionid.errors import MotionIdError
from motionid.plants.gait import GaitPlant
from motionid.walking.gait_cycle import (
    CycleNodes,
    ReferenceCycle,
    average_cycle,
    cycle_nodes,
    event_window,
    leg_events,
)
from motionid.walking.problem import NODE_SPACING, GaitGrid
from motionid.walking_recording import ANGLE_NAMES, LEGS, WalkingRecording

#: The source's Table VIII (here in SI units); ``effort`` and ``acceleration`` (not the
#: source's) are the open-loop initialization's.
SOURCE_WEIGHTS = {"tracking": 100.0, "motion": 5e-3, "torque": 1e-5, "impedance": 1e-7,
                  "periodicity": 1e-1, "effort": 0.0, "acceleration": 0.0}
#: The identification's default: tracking alone (torque smoothing 1e-10 only keeps the
#: baseline unique); the source's smoothing and impedance terms bias the stance stiffness by
#: 36-45 % (BENCHMARKS.md, "Condition 1").
DEFAULT_WEIGHTS = {**SOURCE_WEIGHTS, "motion": 0.0, "torque": 1e-10, "impedance": 0.0}
#: The synthetic generation's: Table VIII with the impedance torque priced, so that the
#: optimized gains lie inside Table IX's bounds (BENCHMARKS.md, "Condition 1").
GENERATION_WEIGHTS = {**SOURCE_WEIGHTS, "torque": 1e-8, "impedance": 1e-4}
#: Named weight sets (``--weights`` on the command line).
WEIGHT_PRESETS = {"tracking": DEFAULT_WEIGHTS, "source": SOURCE_WEIGHTS,
                  "generation": GENERATION_WEIGHTS}
#: Torque index of a joint of a leg in the gait model's six torques.
TORQUE_INDEX = {(leg, j): 3 * LEGS.index(leg) + i for leg in LEGS
                for i, j in enumerate(("hip", "knee", "ankle"))}


def check_weights(weights: dict[str, float] | str | None,
                  base: dict[str, float] | None = None) -> dict[str, float]:
    """The objective weights: ``base`` (default :data:`DEFAULT_WEIGHTS`) under ``weights``,
    a mapping or the name of one of :data:`WEIGHT_PRESETS`.

    Raises
    ------
    MotionIdError
        Naming an unknown weight, or one that is negative or not finite.
    """
    if isinstance(weights, str):
        if weights not in WEIGHT_PRESETS:
            raise MotionIdError(f"impedance weights {weights!r} are unknown; known: "
                                f"{', '.join(WEIGHT_PRESETS)}")
        weights = WEIGHT_PRESETS[weights]
    out = dict(DEFAULT_WEIGHTS if base is None else base)
    for k, v in (weights or {}).items():
        if k not in DEFAULT_WEIGHTS:
            raise MotionIdError(f"impedance weight {k!r} is unknown; known: "
                                f"{', '.join(DEFAULT_WEIGHTS)}")
        if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) or v < 0:
            raise MotionIdError(f"impedance weight {k} must be a non-negative number, got {v!r}")
        out[k] = float(v)
    if out["tracking"] <= 0:
        raise MotionIdError(f"impedance weight tracking must be positive, got {out['tracking']}")
    return out


@dataclass(frozen=True)
class ImpedanceProblem(GaitGrid):
    """Everything one impedance NLP needs.

    Attributes
    ----------
    plant : GaitPlant
    controller : ImpedanceController
    time : ndarray, shape (N,)
        Node times [s].
    belt_velocity : ndarray, shape (N,)
        Belt surface velocity at the nodes [m/s].
    measured : ndarray, shape (N, 7)
        Tracked angles [rad].
    stance : dict of str to ndarray
        Stance (1) / swing (0) of each leg at the nodes.
    cycles : CycleNodes
        Cycle fraction, duration and phase of the controlled leg at the nodes.
    reference : ReferenceCycle
        Reference motion of the controlled joints.
    lower, upper : ndarray
        Parameter bounds (SI).
    weights : dict
        Objective weights (module docstring).
    pelvis_target : ndarray, shape (N, 2), optional
        Pelvis ``x, y`` [m] tracked with ``pelvis_weight`` (the synthetic generator's).
    start_nodes : ndarray, shape (N, 24), optional
        States and open-loop torques [N m] every start begins from (else the open-loop
        initialization's).
    """

    plant: GaitPlant
    controller: ImpedanceController
    time: np.ndarray
    belt_velocity: np.ndarray
    measured: np.ndarray
    stance: dict[str, np.ndarray]
    cycles: CycleNodes
    reference: ReferenceCycle
    lower: np.ndarray
    upper: np.ndarray
    weights: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    pelvis_target: np.ndarray | None = None
    pelvis_weight: float = 0.0
    start_nodes: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = self.n_nodes
        if np.shape(self.measured) != (n, len(ANGLE_NAMES)):
            raise MotionIdError(f"measured angles must have shape ({n}, 7), got "
                                f"{np.shape(self.measured)}")
        phase = self.cycles.phase(self.controller.phases)
        empty = sorted(set(range(self.controller.phases)) - set(phase[1:].tolist()))
        if empty:
            raise MotionIdError(f"impedance phase(s) {[e + 1 for e in empty]} of the "
                                f"{self.controller.leg} leg have no node in "
                                f"{self.time[0]:.2f}-{self.time[-1]:.2f} s: their gains are "
                                f"not identifiable; use a longer window or fewer phases")

    def coordinate(self, joint: str) -> int:
        """Coordinate index of a controlled joint."""
        return 3 + TORQUE_INDEX[(self.controller.leg, joint)]

    def reference_at_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Reference angles [rad] and rates [rad/s] of the controlled joints, shape
        ``(N, joints)`` each (zero with ``zero_reference``)."""
        c, d = self.cycles.fraction, self.cycles.duration
        joints = self.controller.joints
        if self.controller.zero_reference:
            z = np.zeros((self.n_nodes, len(joints)))
            return z, z.copy()
        return (np.column_stack([self.reference.angle(j, c) for j in joints]),
                np.column_stack([self.reference.rate(j, c, d) for j in joints]))

    def knot_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Per node, the index of the baseline sample below its cycle fraction and the two
        linear-interpolation weights, shape ``(N,)`` and ``(N, 2)``."""
        k = self.controller.knots
        s = np.clip(self.cycles.fraction, 0.0, 1.0) * k
        i = np.minimum(np.floor(s).astype(int), k - 1)
        a = s - i
        return i, np.column_stack([1.0 - a, a])

    def baseline_matrix(self) -> np.ndarray:
        """``B`` (N x (knots + 1)): the baseline torque at the nodes is ``B @ samples``."""
        i, w = self.knot_weights()
        b = np.zeros((self.n_nodes, self.controller.knots + 1))
        rows = np.arange(self.n_nodes)
        b[rows, i] = w[:, 0]
        b[rows, i + 1] += w[:, 1]
        return b

    def result_record(self, best: Any, trajectories: bool = True) -> dict[str, Any]:
        """``problem`` (window, nodes, weights, phases, bounds of the gains), ``recording``
        (source and truth) and, with ``trajectories``, the best start's ``trajectory``."""
        ctrl = self.controller
        names = ctrl.gain_names
        out: dict[str, Any] = {
            "problem": {
                "window": [float(self.time[0]), float(self.time[-1])], "nodes": self.n_nodes,
                "scheme": self.scheme.name, "episodes": 1, "tracked": list(ANGLE_NAMES),
                "weights": dict(self.weights),
                "lower": dict(zip(names, self.lower[: ctrl.n_gains].tolist(), strict=True)),
                "upper": dict(zip(names, self.upper[: ctrl.n_gains].tolist(), strict=True)),
                "heel_strikes": self.cycles.heel_strikes.tolist(),
                "reference": self.reference.to_dict(),
            },
            "recording": {k: v for k, v in self.meta.items() if v is not None},
        }
        if trajectories and best is not None:
            traj: dict[str, Any] = {"time": self.time.tolist(),
                                    "belt_velocity": np.asarray(self.belt_velocity).tolist()}
            for i, name in enumerate(self.plant.state_names):
                traj[name] = best.states[0][:, i].tolist()
            for i, a in enumerate(ANGLE_NAMES):
                traj[f"measured_{a}"] = self.measured[:, i].tolist()
            for i, j in enumerate(self.plant.torque_names):
                traj[f"torque_{j}"] = best.extras["torques"][:, i].tolist()
            traj["cycle_fraction"] = self.cycles.fraction.tolist()
            traj["phase"] = (self.cycles.phase(ctrl.phases) + 1).tolist()
            out["trajectory"] = traj
        return out


register_family(ImpedanceProblem, "motionid.walking.impedance_nlp:transcribe_impedance")


def event_covered(recording: WalkingRecording, leg: str,
                  window: tuple[float, float] | None) -> tuple[float, float]:
    """The window trimmed to the times the leg's gait events place
    (:func:`~motionid.walking.gait_cycle.event_window`).

    Raises
    ------
    MotionIdError
        Naming the recording, when the window holds no complete cycle of ``leg``.
    """
    t0, t1 = window if window is not None else (recording.time[0], recording.time[-1])
    hs, to = leg_events(recording.time, recording.stance[leg])
    inside = hs[(hs >= t0 - 1e-9) & (hs <= t1 + 1e-9)]
    if inside.size < 2:
        raise MotionIdError(f"{recording.label()}: window {t0:.2f}-{t1:.2f} s holds "
                            f"{inside.size} heel strike(s) of the {leg} leg; the impedance law "
                            f"needs at least one whole gait cycle")
    lo, hi = event_window(hs, to, leg)
    return max(t0, lo), min(t1, hi)


def impedance_problem(recording: WalkingRecording, plant: GaitPlant | None = None,
                      controller: ImpedanceController | None = None, *,
                      reference: ReferenceCycle | None = None,
                      window: tuple[float, float] | None = None,
                      bounds: dict[str, tuple[float, float]] | None = None,
                      weights: dict[str, float] | str | None = None) -> ImpedanceProblem:
    """The impedance NLP's description from a recording (20 ms nodes on whole cycles).

    Parameters
    ----------
    recording : WalkingRecording
    plant : GaitPlant, optional
        Default ``GaitPlant()``.
    controller : ImpedanceController, optional
        Default four-phase knee and ankle impedance of the left leg.
    reference : ReferenceCycle, optional
        Reference motion; default the recording's ``meta["reference_cycle"]`` where present,
        else its own average cycle (unused with ``zero_reference``).
    window : (float, float), optional
        Time window [s], trimmed to the times the controlled leg's events place
        (:func:`event_covered`).
    bounds : dict, optional
        ``{name: (lower, upper)}`` over the law's default bounds.
    weights : dict or str, optional
        Objective weights over :data:`DEFAULT_WEIGHTS` (tracking alone), or a preset's name
        (:data:`WEIGHT_PRESETS`).
    """
    if not isinstance(recording, WalkingRecording):
        raise MotionIdError(f"impedance identification needs a WalkingRecording, got "
                            f"{type(recording).__name__}")
    ctrl = controller or ImpedanceController()
    plant = plant or GaitPlant()
    w = check_weights(weights)
    t0, t1 = event_covered(recording, ctrl.leg, window)
    n = int(np.floor((t1 - t0) / NODE_SPACING + 1e-6)) + 1
    t = t0 + NODE_SPACING * np.arange(n)
    ang, belt, stance = recording.at(t)
    hs, to = leg_events(recording.time, recording.stance[ctrl.leg])
    cyc = cycle_nodes(t, hs, to, ctrl.stance_split, ctrl.swing_split, ctrl.leg)
    if reference is None:
        saved = recording.meta.get("reference_cycle")
        if saved is not None:
            reference = ReferenceCycle.from_dict(saved)
        else:
            cols = {j: recording.angles[f"{ctrl.leg}_{j}"] for j in ctrl.joints}
            reference = average_cycle(recording.time, cols, recording.stance[ctrl.leg], ctrl.leg)
    missing = [j for j in ctrl.joints if j not in reference.coefficients]
    if missing:
        raise MotionIdError(f"reference cycle has no joint(s) {missing}")
    lower, upper = resolve_bounds(ctrl, bounds)
    meta = {"source": recording.meta.get("source", ""), "true": recording.meta.get("true")}
    return ImpedanceProblem(plant, ctrl, t, belt, ang, stance, cyc, reference, lower, upper,
                            weights=w, meta=meta)
