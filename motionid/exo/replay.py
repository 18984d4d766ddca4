"""Replay of a recorded walk through the controller, its sensors taken from the data.

What a bench test on recorded data can check before a wearer does: the stance/swing timing
against the file's gait events, the predicted foot placement against the measured landing, the
commands stay inside their limits, and the time per step.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.exo import layout as L
from motionid.exo.config import ExoConfig
from motionid.exo.controller import ExoController
from motionid.exo.sensors import sensor_matrix
from motionid.exo.strides import ankles
from motionid.lab.gait_events import GaitEvents
from motionid.walking_recording import LEGS, WalkingRecording


@dataclass(frozen=True)
class Replay:
    """Result of :func:`replay`.

    Attributes
    ----------
    sensors, commands : ndarray
        Every tick's sensor and command vectors.
    events : dict
        ``{"right": {"heel_strike": [...], "toe_off": [...]}, "left": ...}`` detected [s].
    timing_errors : ndarray
        Detected minus reference event time [s], every reference event matched.
    placement : dict
        ``predicted``, ``measured`` [m] (swing ankle relative to the stance ankle at each heel
        strike after a driven swing), ``r2``, ``bias_m``, ``rms_m``; ``r2_per_leg`` (R^2 within
        each leg's strides, without the difference between the legs' mean steps).
    step_seconds : ndarray
        Wall time of every ``step`` call [s].
    log : list
        The controller's fault log.
    """

    sensors: np.ndarray
    commands: np.ndarray
    events: dict[str, dict[str, list[float]]]
    timing_errors: np.ndarray
    placement: dict[str, Any]
    step_seconds: np.ndarray
    log: list = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        """JSON-ready figures (the ``R.json`` of ``motionid exo replay``)."""
        te = np.abs(self.timing_errors)
        return {"stance_timing_median_error_s": float(np.median(te)) if te.size else None,
                "stance_timing_max_error_s": float(te.max()) if te.size else None,
                "matched_events": int(te.size),
                "placement_r2": self.placement["r2"],
                "placement_r2_per_leg": self.placement["r2_per_leg"],
                "placement_bias_m": self.placement["bias_m"],
                "placement_rms_m": self.placement["rms_m"],
                "placement_strides": len(self.placement["measured"]),
                "step_seconds_python": float(np.median(self.step_seconds)),
                "step_seconds_python_p99": float(np.quantile(self.step_seconds, 0.99)),
                "ticks": int(self.sensors.shape[0]), "faults": [list(f) for f in self.log]}


def events_from_stance(time: np.ndarray, stance: dict[str, np.ndarray]) -> dict[str, GaitEvents]:
    """Heel strikes and toe offs at the first sample of each new phase of stance timelines."""
    out = {}
    for leg in LEGS:
        d = np.diff(np.asarray(stance[leg]).astype(int))
        out[leg] = GaitEvents(time[1:][d == 1], time[1:][d == -1], 0.0, 0.0)
    return out


def _match(detected: np.ndarray, reference: np.ndarray, span: tuple[float, float],
           tolerance: float) -> list[float]:
    errs = []
    for r in reference:
        if not span[0] <= r <= span[1] or detected.size == 0:
            continue
        j = int(np.argmin(np.abs(detected - r)))
        if abs(detected[j] - r) <= tolerance:
            errs.append(float(detected[j] - r))
    return errs


def run_controller(controller: ExoController, sensors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every tick through ``controller.step``; commands (ticks, 20) and wall time per call [s]."""
    rows = sensors.tolist()
    out = np.empty((len(rows), L.N_COMMANDS))
    secs = np.empty(len(rows))
    clock = _time.perf_counter
    step = controller.step
    for k, row in enumerate(rows):
        t0 = clock()
        c = step(row)
        secs[k] = clock() - t0
        out[k] = c
    return out, secs


def replay(recording: WalkingRecording, config: ExoConfig,
           reference_events: dict[str, GaitEvents] | None = None, rate_hz: float | None = None,
           lowpass_hz: float | None = 10.0, match_tolerance: float = 0.15) -> Replay:
    """Run ``recording`` through a fresh controller and compare it with the recording.

    Parameters
    ----------
    recording : WalkingRecording
        With vertical forces (the controller's phase sensors) and stance timing.
    config : ExoConfig
    reference_events : dict of str to GaitEvents, optional
        The file's gait events per leg (default: the transitions of the recording's stance).
    rate_hz : float, optional
        Tick rate [Hz] (default ``config.rate_hz``).
    lowpass_hz : float or None
        Low-pass of the recorded angles before differentiating [Hz] (default 10).
        Ticks inside a hole of the recording longer than ``config.stale_after`` carry NaN
        sensors (:func:`~motionid.exo.sensors.sensor_matrix`): the lost data reach the
        controller's checks as they would on a device.
    match_tolerance : float
        A reference event with no detected one within this [s] counts as missed (0.15).

    Returns
    -------
    Replay
    """
    sens = sensor_matrix(recording, rate_hz or config.rate_hz, lowpass_hz, config.stale_after)
    ctl = ExoController(config)
    cmd, secs = run_controller(ctl, sens)
    t = sens[:, 0]
    events: dict[str, dict[str, list[float]]] = {}
    ref = reference_events or events_from_stance(recording.time, recording.stance)
    errors: list[float] = []
    span = (t[0] + config.min_stance, t[-1])
    for i, leg in enumerate(LEGS):
        ph = cmd[:, L.C_LEG[i] + L.C_PHASE]
        d = np.diff(ph)
        hs, to = t[1:][d > 0], t[1:][d < 0]
        events[leg] = {"heel_strike": hs.tolist(), "toe_off": to.tolist()}
        errors += _match(hs, ref[leg].heel_strikes, span, match_tolerance)
        errors += _match(to, ref[leg].toe_offs, span, match_tolerance)
    placement = placement_at_heel_strikes(sens, cmd, config)
    return Replay(sens, cmd, events, np.asarray(errors), placement, secs, list(ctl.log))


def _r2(measured: np.ndarray, predicted: np.ndarray) -> float:
    return 1.0 - float(((measured - predicted) ** 2).sum()) / float(
        ((measured - measured.mean()) ** 2).sum())


def placement_at_heel_strikes(sensors: np.ndarray, commands: np.ndarray, config: ExoConfig
                              ) -> dict[str, Any]:
    """Target of the last driven tick of each swing against the swing ankle (relative to the
    stance ankle, forward kinematics of the sensors) at the heel-strike tick."""
    geo = [ankles(sensors, leg, config.thigh, config.shank) for leg in (0, 1)]
    pred, meas, when, legs = [], [], [], []
    for i in (0, 1):
        o = L.C_LEG[i]
        ph, act = commands[:, o + L.C_PHASE], commands[:, o + L.C_ACTIVE]
        for k in np.flatnonzero(np.diff(ph) > 0) + 1:
            if act[k - 1] != 1.0:
                continue
            pred.append(commands[k - 1, o + L.C_TARGET_X])
            meas.append(geo[i][0][k] - geo[1 - i][0][k])
            when.append(float(sensors[k, 0]))
            legs.append(i)
    p, m = np.asarray(pred), np.asarray(meas)
    if p.size < 2:
        raise MotionIdError(f"replay: {p.size} driven swing(s) ended in a heel strike; the placement "
                            f"needs at least 2 (check the controller's faults)")
    r2 = _r2(m, p)
    lg = np.asarray(legs)
    per_leg = {LEGS[i]: _r2(m[lg == i], p[lg == i]) if np.sum(lg == i) > 2 else None for i in (0, 1)}
    return {"predicted": p.tolist(), "measured": m.tolist(), "time": when, "r2": r2,
            "leg": [LEGS[i] for i in legs], "r2_per_leg": per_leg,
            "bias_m": float(np.mean(p - m)), "rms_m": float(np.sqrt(np.mean((p - m) ** 2)))}
