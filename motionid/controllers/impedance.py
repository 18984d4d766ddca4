r"""The phase-dependent joint impedance law of walking (source chapter VIII, §8.2.1).

At node ``i`` of the gait cycle, in phase ``j`` of the controlled leg, each controlled joint
gets

.. math::

    \tau_i = \tau^b(c_i) + K_p^j\,(\theta^m(c_i) - \theta_i)
             + K_d^j\,(\dot\theta^m(c_i) - \dot\theta_i)

with ``c_i`` the node's fraction of its gait cycle (heel strike to heel strike of the controlled
leg), ``tau_b`` the periodic baseline torque, sampled at ``knots + 1`` equally spaced cycle
fractions ``0, 1/knots, ..., 1`` and interpolated linearly (its first and last samples are
pulled together by the objective's periodicity term, as in the source), and ``theta_m`` the
reference motion: the person's average unperturbed cycle, time-scaled to each cycle
(:class:`~motionid.walking.gait_cycle.ReferenceCycle`), or zero (the source's real-data
variant, §8.3.1).

Phases (``phases=4``): 1 early stance (heel strike to ``stance_split`` of stance), 2 late
stance (to toe off), 3 early swing (toe off to ``swing_split`` of swing), 4 late swing (to the
next heel strike). ``phases=2``: stance, swing; ``phases=1``: one pair of gains.

Parameters, in order: per joint and phase ``kp_<joint>_<phase>`` [N m/rad] and
``kd_<joint>_<phase>`` [N m s/rad], then per joint ``tb_<joint>_<k>`` [N m], ``k = 0 ..
knots``. Default gain bounds are the source's Table IX (zero to five times earlier estimates);
for fewer phases a phase takes the largest bound of the phases it merges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from motionid.controllers.base import Law
from motionid.errors import MotionIdError

JOINTS = ("knee", "ankle")
#: Upper gain bounds of the source's Table IX per four-phase phase: (Kp [N m/rad], Kd [N m s/rad]).
TABLE_IX = {"knee": ((450.0, 1.5), (600.0, 6.0), (30.0, 3.0), (30.0, 6.0)),
            "ankle": ((750.0, 3.6), (1500.0, 3.0), (150.0, 5.1), (150.0, 4.2))}
#: Which four-phase phases each phase of a 1-, 2- and 4-phase law merges.
MERGED = {1: ((0, 1, 2, 3),), 2: ((0, 1), (2, 3)), 4: ((0,), (1,), (2,), (3,))}
#: Bound of the baseline torque samples [N m].
BASELINE_BOUND = 400.0
#: Typical baseline torque [N m] (its scale in the NLP).
BASELINE_SCALE = 100.0


@dataclass(frozen=True)
class ImpedanceController(Law):
    """Phase-dependent impedance of the joints of one leg, with a periodic baseline torque.

    Parameters
    ----------
    joints : tuple of str
        Controlled joints of ``leg``: ``"knee"``, ``"ankle"`` or both (default both, the
        source's; its Table IX bounds exist for these two).
    phases : {1, 2, 4}
        Gait phases with their own gains (default 4).
    leg : {"left", "right"}
        The controlled leg (default left, the source's).
    knots : int
        Baseline-torque intervals over the gait cycle (default 50: 2 % each).
    stance_split, swing_split : float
        Fractions of stance and swing where the early phase ends (default 0.5).
    zero_reference : bool
        Track zero angles instead of the reference cycle (the source's real-data variant).
    """

    name: ClassVar[str] = "impedance"

    joints: tuple[str, ...] = ("knee", "ankle")
    phases: int = 4
    leg: str = "left"
    knots: int = 50
    stance_split: float = 0.5
    swing_split: float = 0.5
    zero_reference: bool = False

    def __post_init__(self) -> None:
        joints = tuple(self.joints) if not isinstance(self.joints, str) else (self.joints,)
        object.__setattr__(self, "joints", joints)
        bad = [j for j in joints if j not in JOINTS]
        if bad or not joints or len(set(joints)) != len(joints):
            raise MotionIdError(f"impedance joints must be distinct names from {JOINTS}, got "
                                f"{list(joints)}")
        if isinstance(self.phases, bool) or self.phases not in MERGED:
            raise MotionIdError(f"impedance phases must be 1, 2 or 4, got {self.phases!r}")
        if self.leg not in ("left", "right"):
            raise MotionIdError(f"impedance leg must be 'left' or 'right', got {self.leg!r}")
        if isinstance(self.knots, bool) or not isinstance(self.knots, int) or not 4 <= self.knots <= 200:
            raise MotionIdError(f"impedance knots must be an integer 4 to 200, got {self.knots!r}")
        for name in ("stance_split", "swing_split"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or not 0.05 <= v <= 0.95:
                raise MotionIdError(f"impedance {name} must be a fraction 0.05 to 0.95, got {v!r}")

    # ---- names, bounds, scales -------------------------------------------------------------
    @property
    def gain_names(self) -> tuple[str, ...]:
        """``kp_<joint>_<phase>``, ``kd_<joint>_<phase>`` per joint and phase."""
        return tuple(f"{g}_{j}_{ph + 1}" for j in self.joints for ph in range(self.phases)
                     for g in ("kp", "kd"))

    @property
    def baseline_names(self) -> tuple[str, ...]:
        """``tb_<joint>_<k>``, ``k = 0 .. knots``, per joint."""
        return tuple(f"tb_{j}_{k}" for j in self.joints for k in range(self.knots + 1))

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return self.gain_names + self.baseline_names

    @property
    def parameter_units(self) -> tuple[str, ...]:
        gains = ("N m/rad", "N m s/rad") * (len(self.joints) * self.phases)
        return gains + ("N m",) * len(self.baseline_names)

    @property
    def n_gains(self) -> int:
        """Number of gains (they come first in the parameter vector)."""
        return len(self.gain_names)

    def gain_index(self, joint: str, phase: int, kind: str) -> int:
        """Index of gain ``kind`` (``"kp"``/``"kd"``) of ``joint`` in ``phase`` (0-based)."""
        return (self.joints.index(joint) * self.phases + phase) * 2 + (kind == "kd")

    def baseline_slice(self, joint: str) -> slice:
        """Where ``joint``'s baseline samples lie in the parameter vector."""
        i = self.n_gains + self.joints.index(joint) * (self.knots + 1)
        return slice(i, i + self.knots + 1)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Gains in ``[0, Table IX]`` (merged phases take the largest bound); baseline samples
        within +-:data:`BASELINE_BOUND`."""
        hi = []
        for j in self.joints:
            for merged in MERGED[self.phases]:
                hi += [max(TABLE_IX[j][m][0] for m in merged), max(TABLE_IX[j][m][1] for m in merged)]
        nb = len(self.baseline_names)
        return (np.r_[np.zeros(len(hi)), np.full(nb, -BASELINE_BOUND)],
                np.r_[np.array(hi), np.full(nb, BASELINE_BOUND)])

    def scale(self) -> np.ndarray:
        """Gains: their upper bounds; baseline samples :data:`BASELINE_SCALE`."""
        _, hi = self.default_bounds()
        return np.r_[hi[: self.n_gains], np.full(len(self.baseline_names), BASELINE_SCALE)]

    def random_parameters(self, rng: np.random.Generator, lower: np.ndarray,
                          upper: np.ndarray) -> np.ndarray:
        """Gains uniform within the bounds (the source's starts); baseline samples zero, which
        the NLP replaces by its estimate from the data
        (:meth:`~motionid.walking.impedance_nlp.TranscribedImpedance.solve`)."""
        p = np.zeros(self.n_p)
        p[: self.n_gains] = rng.uniform(lower[: self.n_gains], upper[: self.n_gains])
        return p

    def to_dict(self) -> dict:
        """Configuration: joints, phases, leg, knots, splits, reference."""
        return {"controller": self.name, "joints": list(self.joints), "phases": self.phases,
                "leg": self.leg, "knots": self.knots, "stance_split": self.stance_split,
                "swing_split": self.swing_split, "zero_reference": self.zero_reference}

    def gains(self, p: np.ndarray) -> dict[str, float]:
        """The gains of a parameter vector by name (SI)."""
        return dict(zip(self.gain_names, map(float, np.asarray(p)[: self.n_gains]), strict=True))

    def baselines(self, p: np.ndarray) -> dict[str, np.ndarray]:
        """Baseline samples per joint [N m], shape ``(knots + 1,)`` each."""
        p = np.asarray(p, dtype=float)
        return {j: p[self.baseline_slice(j)] for j in self.joints}

    def summary(self, p: np.ndarray) -> dict[str, float]:
        """The gains by name (the baseline samples are in the result's parameters)."""
        return self.gains(self.check_parameters(p))
