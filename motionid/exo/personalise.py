r"""Personalisation of the controller from a recording of the wearer walking (source appendix E).

From the recorded stance/swing timing (the file's gait events) and the hip and knee angles:

- **Swing paths**: per swing, the swing ankle relative to the stance ankle (forward kinematics of
  both legs) from toe off to heel strike; one normalized polynomial per axis fitted to all
  swings by :func:`motionid.swing_path.fit_swing_path` (orders 3 and 5 as in the source's
  eqs. 7-10, or chosen by cross-validation).
- **Steady swings only** (:func:`regular_swings`): steps while the belt starts or stops, or
  around a missed event, would dominate the least squares below.
- **Vertical path** (with ``lift_order``, the default): per leg, the lift in metres over the line
  from toe off to the landing height (:mod:`motionid.exo.lift_path`) and the leg's own median
  landing height; the recording's two legs differ by centimetres in the kinematic frame (the
  pelvis taken upright), which the source's span-scaled vertical path turns into a lift of the
  wrong sign.
- **Feedforward** (with ``body``): the swing leg's masses and inertias, the wearer's from the
  body model plus the device's parts (:class:`motionid.exo.leg_inertia.DeviceInertia`).
- **Swing duration** ``T``: the shortest steady swing, so that the planned path has ended
  (the foot is at its target) before the heel strikes in every stride (with the median, half
  the strides land before the path ends, short of the target); **landing height**: the median height
  of the swing ankle above the stance ankle at heel strike.
- **P1, P2**: the source tuned them by hand until the planned paths "reach the actual landing
  location" (E.2). Here they are the least-squares solution of the same requirement: at every
  swing sample the controller's projected target should be the recorded landing,

  .. math:: x_\mathrm{land} = (P_1 x_p + P_2 \dot x_p/\omega_0)\, e^{\omega_0 \max(T - t, 0)},

  linear in ``P1, P2`` (one equation per swing sample). By default only the heel-strike
  sample of each swing enters (the target the foot reaches); earlier samples ask the target
  to stay constant through the swing, which walking pelvis motion does not do (on the bundled
  real walk the whole-swing fit misses the landings by 27 cm RMS, the heel-strike fit by 3 cm).
  The velocity ``x_p'`` is the one the controller uses: low-passed from toe off with the
  ``velocity_filter`` time constant (:func:`filtered_velocity`).
- **Peer regression** (for comparison): foot placement on the state at mid-swing with an
  intercept, ``x_land = b0 + b1 x + b2 x'`` per swing (Wang & Srinivasan 2014), with the
  centre of mass from markers when the file has ``com_x`` and ``*_foot_x`` columns, else the
  pelvis from kinematics; converted to the law's gains as ``P1 = b1 e^{-omega0 T/2}``,
  ``P2 = b2 omega0 e^{-omega0 T/2}``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.exo.config import ExoConfig
from motionid.exo.leg_inertia import DeviceInertia, LegInertia
from motionid.exo.lift_path import fit_lift_path
from motionid.exo.sensors import sensor_matrix
from motionid.exo.strides import SwingSegment, ankles, swing_segments
from motionid.plants.gait_parameters import GaitParameters
from motionid.swing_path import fit_swing_path
from motionid.walking_recording import LEGS, WalkingRecording

#: Marker columns of the peer regression (:func:`motionid.io.walking_csv.read_extra_columns`).
MARKER_COLUMNS = ("com_x", "right_foot_x", "left_foot_x")


@dataclass(frozen=True)
class SwingData:
    """Per swing: time since toe off [s], swing ankle relative to the stance ankle (x, y) [m],
    pelvis relative to the stance ankle x_p [m] and its rate [m/s]."""

    segment: SwingSegment
    tau: np.ndarray
    x: np.ndarray
    y: np.ndarray
    x_p: np.ndarray
    xd_p: np.ndarray


def swing_data(recording: WalkingRecording, thigh: float, shank: float,
               lowpass_hz: float | None = 10.0) -> tuple[np.ndarray, list[SwingData]]:
    """Sensors at the recording's own samples and the geometry of every complete swing."""
    sens = sensor_matrix(recording, rate_hz=recording.rate_hz, lowpass_hz=lowpass_hz)
    n = min(sens.shape[0], recording.time.size)
    sens = sens[:n]
    stance = np.column_stack([recording.stance[leg][:n] for leg in LEGS])
    geo = [ankles(sens, leg, thigh, shank) for leg in (0, 1)]
    out = []
    for seg in swing_segments(stance):
        sl = slice(seg.start, seg.end + 1)
        sw, st = geo[seg.leg], geo[1 - seg.leg]
        tau = sens[sl, 0] - sens[seg.start, 0]
        out.append(SwingData(seg, tau, sw[0][sl] - st[0][sl], sw[1][sl] - st[1][sl],
                             -st[0][sl], -st[2][sl]))
    if len(out) < 3:
        raise MotionIdError(f"{recording.label()}: {len(out)} complete swing(s) found, "
                            f"personalisation needs at least 3")
    return sens, out


def regular_swings(swings: list[SwingData], duration_band: tuple[float, float] = (0.75, 1.33),
                   mads: float = 5.0) -> list[SwingData]:
    """The swings of steady walking: duration within ``duration_band`` times the median, and
    landing, pelvis position and pelvis velocity at heel strike each within ``mads`` scaled
    median absolute deviations of their medians (steps while the belt starts or stops, around
    a missed event or a motion-capture gap are left out: one of them dominates a least-squares
    fit)."""
    dur = np.array([s.tau[-1] for s in swings])
    md = np.median(dur)
    ok = (dur >= duration_band[0] * md) & (dur <= duration_band[1] * md)
    for v in (np.array([s.x[-1] for s in swings]), np.array([s.x_p[-1] for s in swings]),
              np.array([s.xd_p[-1] for s in swings])):
        med = np.median(v)
        mad = 1.4826 * np.median(np.abs(v - med))
        ok &= np.abs(v - med) <= mads * max(mad, 1e-3)
    return [s for s, k in zip(swings, ok, strict=True) if k]


def filtered_velocity(tau: np.ndarray, velocity: np.ndarray, time_constant: float) -> np.ndarray:
    """``velocity`` [m/s] through the controller's first-order low-pass of time constant
    ``time_constant`` [s] started at the first sample (0: unchanged); ``tau`` the samples' times
    [s]."""
    v = np.asarray(velocity, dtype=float)
    if time_constant <= 0 or v.size == 0:
        return v.copy()
    out = np.empty_like(v)
    out[0] = v[0]
    for k in range(1, v.size):
        out[k] = out[k - 1] + (1.0 - np.exp(-(tau[k] - tau[k - 1]) / time_constant)) * (
            v[k] - out[k - 1])
    return out


def fit_gains(swings: list[SwingData], omega0: float, duration: float, window: float = 0.0,
              tied: bool = False) -> tuple[float, float, float]:
    """Least-squares ``P1, P2`` of the controller's projected target against the landing.

    Parameters
    ----------
    swings : list of SwingData
    omega0 : float
        [1/s].
    duration : float
        The controller's planned swing duration ``T`` [s].
    window : float
        Use the samples of the last ``window`` fraction of each swing (0: the heel-strike sample
        alone, the default; 1: the whole swing).
    tied : bool
        One gain ``P1 = P2`` (on the capture point ``x_p + x_p'/omega0``), as the source set
        its wearers' gains (default False: both free).

    Returns
    -------
    p1, p2 : float
    rms : float
        Root-mean-square of target minus landing over the samples used [m].
    """
    if not 0.0 <= window <= 1.0:
        raise MotionIdError(f"gain-fit window must be a fraction from 0 to 1, got {window!r}")
    rows, rhs = [], []
    for s in swings:
        m = s.tau >= (1.0 - window) * s.tau[-1] - 1e-9
        grow = np.exp(omega0 * np.maximum(duration - s.tau[m], 0.0))
        rows.append(np.column_stack([s.x_p[m] * grow, s.xd_p[m] / omega0 * grow]))
        rhs.append(np.full(int(m.sum()), s.x[-1]))
    a, b = np.vstack(rows), np.concatenate(rhs)
    if tied:
        cp = a.sum(axis=1)
        g = float(cp @ b / (cp @ cp))
        p = np.array([g, g])
    else:
        p, *_ = np.linalg.lstsq(a, b, rcond=None)
    res = b - a @ p
    return float(p[0]), float(p[1]), float(np.sqrt(np.mean(res**2)))


def peer_regression(swings: list[SwingData], omega0: float, duration: float,
                    markers: dict[str, np.ndarray] | None = None,
                    time: np.ndarray | None = None) -> dict[str, Any]:
    """Foot placement on the mid-swing state with an intercept (see the module docstring)."""
    xs, vs, land = [], [], []
    com_v = None
    if markers is not None:
        if any(np.asarray(v).shape != np.asarray(time).shape for v in markers.values()):
            raise MotionIdError(f"peer regression: marker columns must have one value per sample "
                                f"({np.asarray(time).size}), got "
                                f"{ {k: np.asarray(v).size for k, v in markers.items()} }")
        com_v = np.gradient(markers["com_x"], time)
    for s in swings:
        g = s.segment
        mid = int(np.argmin(np.abs(s.tau - s.tau[-1] / 2)))
        if markers is None:
            xs.append(s.x_p[mid])
            vs.append(s.xd_p[mid])
            land.append(s.x[-1])
        else:
            st_foot = markers[f"{LEGS[1 - g.leg]}_foot_x"]
            sw_foot = markers[f"{LEGS[g.leg]}_foot_x"]
            xs.append(markers["com_x"][g.start + mid] - st_foot[g.start + mid])
            vs.append(com_v[g.start + mid])
            land.append(sw_foot[g.end] - st_foot[g.end])
    a = np.column_stack([np.ones(len(xs)), xs, vs])
    y = np.asarray(land)
    b, *_ = np.linalg.lstsq(a, y, rcond=None)
    res = y - a @ b
    r2 = 1.0 - float(res @ res) / float(((y - y.mean()) ** 2).sum())
    scale = np.exp(-omega0 * duration / 2)
    return {"state": "centre of mass (markers)" if markers is not None else "pelvis (kinematics)",
            "intercept_m": float(b[0]), "b_position": float(b[1]), "b_velocity_s": float(b[2]),
            "r2": r2, "p1_equivalent": float(b[1] * scale),
            "p2_equivalent": float(b[2] * omega0 * scale), "swings": len(xs)}


def personalise(recording: WalkingRecording, thigh: float, shank: float, leg_length: float,
                base: ExoConfig | None = None, orders: tuple[int | None, int | None] = (3, 5),
                markers: dict[str, np.ndarray] | None = None,
                lowpass_hz: float | None = 10.0, window: float = 0.0,
                tied: bool = False, lift_order: int | None = 4,
                velocity_filter: float = 0.1,
                body: GaitParameters | None = None,
                device: DeviceInertia | None = None) -> ExoConfig:
    """Fit P1, P2, the swing paths, the swing duration and the landing heights to a walk.

    Parameters
    ----------
    recording : WalkingRecording
        The wearer's walking, with stance timing (gait events) and vertical forces.
    thigh, shank, leg_length : float
        The wearer's segment lengths and pendulum length [m].
    base : ExoConfig, optional
        Gains and limits kept from here (default :class:`ExoConfig` defaults).
    orders : (int or None, int or None)
        Polynomial orders of the x and y paths (default 3 and 5, the source's); None picks the
        order by cross-validation. The y order is the span-scaled path's, kept in ``path_y``
        and used when ``lift_order`` is None.
    lift_order : int or None
        Order of each leg's vertical lift (default 4, BENCHMARKS.md "Exoskeleton foot-placement
        controller on real walking"); None: the source's span-scaled vertical path and one
        landing height.
    velocity_filter : float
        Time constant [s] of the controller's low-pass of the pelvis velocity
        (:attr:`~motionid.exo.config.ExoConfig.velocity_filter`, started at each toe off); the
        gains are fitted to the velocity filtered the same way (default 0.1; 0: none, the
        source's law; BENCHMARKS.md "Exoskeleton foot-placement controller on real walking").
    body : GaitParameters, optional
        The wearer's segment masses and inertias: the controller then adds the swing leg's
        inverse dynamics to its PD (``swing_leg_model``).
    device : DeviceInertia, optional
        The exoskeleton's swing-leg parts and motors added to ``body`` (default
        :class:`~motionid.exo.leg_inertia.DeviceInertia`).
    markers : dict, optional
        ``com_x``, ``right_foot_x``, ``left_foot_x`` [m] per sample for the peer regression.
    lowpass_hz : float or None
        Low-pass of the angles before differentiating [Hz] (default 10).
    window : float
        Fraction of each swing, counted back from heel strike, whose samples enter the gain fit
        (:func:`fit_gains`; default 0, the heel-strike state alone).
    tied : bool
        Fit one gain ``P1 = P2`` (default False).

    Returns
    -------
    ExoConfig
        With ``meta["personalisation"]``: the fit's R^2, swings used, path RMS, the peer
        regression and the placement R^2 of the fitted law at heel strike.
    """
    if not (np.isfinite(velocity_filter) and velocity_filter >= 0):
        raise MotionIdError(f"velocity_filter must be a time constant of 0 s or more, got "
                            f"{velocity_filter!r}")
    base = base or ExoConfig()
    cfg = base.replace(thigh=thigh, shank=shank, leg_length=leg_length)
    sens, found = swing_data(recording, thigh, shank, lowpass_hz)
    swings = regular_swings(found)
    if len(swings) < 3:
        raise MotionIdError(f"{recording.label()}: {len(swings)} of {len(found)} swings are steady "
                            f"walking (duration and landing near the median); need at least 3")
    w0 = cfg.omega0
    duration = float(np.min([s.tau[-1] for s in swings]))
    fits = [_axis_path([(s.tau, getattr(s, axis)) for s in swings], order)
            for axis, order in (("x", orders[0]), ("y", orders[1]))]
    vertical, lift_rms = _vertical_path(swings, lift_order, recording.label())
    # the gains are fitted to the pelvis velocity as the controller filters it
    seen = [replace(s, xd_p=filtered_velocity(s.tau, s.xd_p, velocity_filter)) for s in swings]
    p1, p2, rms_fit = fit_gains(seen, w0, duration, window, tied)
    if markers is not None:
        markers = {k: np.asarray(v)[:sens.shape[0]] for k, v in markers.items()}
    peer = peer_regression(swings, w0, duration, markers, recording.time[:sens.shape[0]]
                           if markers is not None else None)
    meta = {"personalisation": {
        "source": recording.label(), "swings": len(swings), "swings_left_out": len(found) - len(swings),
        "gain_fit_rms_m": rms_fit, "gain_window": window, "gains_tied": tied,
        "placement_r2_heel_strike": _heel_strike_r2(seen, p1, p2, w0, duration),
        "path_orders": [fits[0].order, fits[1].order],
        "path_rms_m": [fits[0].rms[fits[0].order], fits[1].rms[fits[1].order]],
        "lift_order": lift_order, "lift_rms_m": lift_rms,
        "swing_durations_s": [float(s.tau[-1]) for s in swings], "peer_regression": peer}}
    model = (list(LegInertia.from_parameters(body, thigh, shank, device).model())
             if body is not None else [])
    return cfg.replace(p1=p1, p2=p2, path_x=list(fits[0].path.coefficients),
                       path_y=list(fits[1].path.coefficients), swing_duration=duration,
                       velocity_filter=float(velocity_filter), swing_leg_model=model, meta=meta,
                       **vertical)


def _axis_path(paths: list[tuple[np.ndarray, np.ndarray]], order: int | None):
    """One axis's normalized swing path: the given order, or chosen by cross-validation."""
    if order is not None:
        return fit_swing_path(paths, order=order)
    return fit_swing_path(paths, folds=min(5, len(paths)))


def _vertical_path(swings: list[SwingData], lift_order: int | None, label: str
                   ) -> tuple[dict[str, Any], list[float] | None]:
    """The vertical-path settings and the lifts' fit RMS [m]: with ``lift_order``, per leg a
    lift and the leg's median landing height; without, one landing height for both legs (the
    span-scaled path of ``path_y``)."""
    if lift_order is None:
        return {"landing_height": float(np.median([s.y[-1] for s in swings]))}, None
    legs = [[s for s in swings if s.segment.leg == leg] for leg in (0, 1)]
    if any(len(g) < 2 for g in legs):
        raise MotionIdError(f"{label}: per-leg vertical paths need at least 2 steady swings of "
                            f"each leg, got {[len(g) for g in legs]}")
    lifts = [fit_lift_path([(s.tau, s.y) for s in g], lift_order) for g in legs]
    return ({"vertical_path": "lift", "lift_right": list(lifts[0][0]),
             "lift_left": list(lifts[1][0]),
             "landing_height": [float(np.median([s.y[-1] for s in g])) for g in legs]},
            [lifts[0][1], lifts[1][1]])


def _heel_strike_r2(swings: list[SwingData], p1: float, p2: float, omega0: float,
                    duration: float) -> float:
    """R^2 of the law's projected target at each heel strike against the landing."""
    pred = np.array([(p1 * s.x_p[-1] + p2 * s.xd_p[-1] / omega0)
                     * np.exp(omega0 * max(duration - s.tau[-1], 0.0)) for s in swings])
    meas = np.array([s.x[-1] for s in swings])
    return 1.0 - float(((meas - pred) ** 2).sum()) / float(((meas - meas.mean()) ** 2).sum())
