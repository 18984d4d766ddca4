"""Stance/swing state machine of one leg from its vertical ground reaction force.

A Schmitt trigger with minimum phase durations, the real-time counterpart of
:func:`motionid.lab.gait_events.detect_events`: stance starts once the force reaches
``threshold + hysteresis`` after at least ``min_swing`` of swing, and ends once it falls below
``threshold`` after at least ``min_stance`` of stance. The switch happens at the tick that sees
the crossing (no look-ahead, at most one period late).
"""

from __future__ import annotations

STANCE, SWING = 1, 0
NO_EVENT, HEEL_STRIKE, TOE_OFF = 0, 1, 2


class PhaseDetector:
    """Per-leg phase from the vertical force; no allocation in :meth:`update`.

    Parameters
    ----------
    threshold, hysteresis : float
        [N].
    min_stance, min_swing : float
        [s].
    """

    __slots__ = ("threshold", "on_level", "min_stance", "min_swing", "phase", "since", "started")

    def __init__(self, threshold: float, hysteresis: float, min_stance: float, min_swing: float
                 ) -> None:
        self.threshold = threshold
        self.on_level = threshold + hysteresis
        self.min_stance = min_stance
        self.min_swing = min_swing
        self.reset()

    def reset(self) -> None:
        """Forget the phase; the next :meth:`update` starts from its force."""
        self.phase = STANCE
        self.since = 0.0
        self.started = False

    def update(self, t: float, grf: float) -> int:
        """Advance to time ``t`` [s] with force ``grf`` [N]; returns the event of this tick."""
        if not self.started:
            self.started = True
            self.phase = STANCE if grf >= self.threshold else SWING
            self.since = t
            return NO_EVENT
        if self.phase == STANCE:
            if grf < self.threshold and t - self.since >= self.min_stance:
                self.phase = SWING
                self.since = t
                return TOE_OFF
        elif grf >= self.on_level and t - self.since >= self.min_swing:
            self.phase = STANCE
            self.since = t
            return HEEL_STRIKE
        return NO_EVENT
