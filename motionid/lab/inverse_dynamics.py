"""Planar (sagittal) inverse dynamics of one leg from markers and a force plate.

Method: D. A. Winter, *Biomechanics and Motor Control of Human Movement* (segment parameters from
his Table 4.1, ``motionid/data/BSP_DempsterWinter.txt``); the same model as the lab's
``leg2d.m`` (GitHub csu-hmc/GaitAnalysisToolKit), written anew here. Six markers (shoulder,
greater trochanter, lateral knee epicondyle, lateral malleolus, heel, 5th metatarsal head), x
forwards, y up, [m]; the ground reaction load on the foot (Fx, Fy [N], free moment Mz [N*m] about
the global origin). Markers and loads are low-passed with the same zero-lag Butterworth filter
(default 6 Hz, 2nd order, forward-backward as :func:`motionid.filters.lowpass`), then
differentiated; Newton-Euler equations run from the foot up.

Segments: thigh (trochanter to knee), shank (knee to malleolus), foot (heel to 5th metatarsal,
its axis; joint at the malleolus); the trunk line (shoulder to trochanter) only defines the hip
angle. Their mass, centre of mass and radius of gyration are Winter's unless ``segments`` says
otherwise.

Comparing with ``leg2d.m``: its ``options.freq`` is the -3 dB frequency of the combined
forward-backward filter (each pass at ``freq / 0.802``), ours is the design cut-off of each pass;
:func:`motionid.filters.dual_pass_cutoff` converts. Its reference output ``refresults.mat``
(``tests/data``) was made with ``freq`` = 4 Hz by a 2013 version that gave every segment the
foot's mass fraction and radius of gyration (fixed in the toolkit in 2014, the file never
remade): at Winter's values the thigh is seven times heavier, which is why the hip, and only
the hip, disagrees with that file (``tests/test_inverse_dynamics.py``,
``benchmarks/inverse_dynamics_reference.py``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from motionid.errors import MotionIdError
from motionid.filters import lowpass
from motionid.plants.anthropometry import winter_segment_table

#: Written into output headers and docs.
SIGN_CONVENTION = (
    "hip flexion, knee flexion and ankle plantarflexion are positive, for angles, angular "
    "velocities and moments alike; hip angle = thigh relative to the trunk line (shoulder to "
    "trochanter), knee angle = shank relative to thigh, ankle angle = foot (heel to 5th "
    "metatarsal line) relative to the shank, zero when the foot line is perpendicular to the "
    "shank; moments are the net joint moments acting on the distal segment, per kg body mass"
)
JOINTS = ("hip", "knee", "ankle")
#: Segments whose parameters ``segments`` may give, and the parameters each needs.
SEGMENTS = ("thigh", "shank", "foot")
SEGMENT_KEYS = ("mass", "cm_prox", "rg_cm")
ROLES = ("shoulder", "hip", "knee", "ankle", "heel", "toe")
G = 9.81


@dataclass(frozen=True)
class InverseDynamics:
    """Result of :func:`inverse_dynamics_2d` (convention: :data:`SIGN_CONVENTION`).

    Attributes
    ----------
    time : ndarray, shape (n,)
        [s]
    angles, velocities, moments : dict of str to ndarray
        By joint (hip, knee, ankle): [rad], [rad/s], [N*m/kg].
    forces : dict of str to ndarray
        Joint reaction force on the distal segment by joint, shape (n, 2): (x, y) [N/kg].
    cutoff_hz : float
        Low-pass cut-off used [Hz].
    """

    time: np.ndarray
    angles: dict[str, np.ndarray]
    velocities: dict[str, np.ndarray]
    moments: dict[str, np.ndarray]
    forces: dict[str, np.ndarray]
    cutoff_hz: float

    def columns(self) -> dict[str, np.ndarray]:
        """``time`` and ``<joint>_angle``, ``_velocity``, ``_moment`` columns."""
        out = {"time": self.time}
        for j in JOINTS:
            out[f"{j}_angle"] = self.angles[j]
            out[f"{j}_velocity"] = self.velocities[j]
            out[f"{j}_moment"] = self.moments[j]
        return out


def segment_parameters(segments: Mapping[str, Mapping[str, float]] | None = None
                       ) -> dict[str, dict[str, float]]:
    """Inertial parameters of thigh, shank and foot: Winter's, with ``segments`` replacing some.

    Parameters
    ----------
    segments : mapping, optional
        By segment (:data:`SEGMENTS`), all three of ``mass`` (fraction of body mass, 0-1),
        ``cm_prox`` (centre of mass from the proximal marker, fraction of the marker distance,
        0-1) and ``rg_cm`` (radius of gyration about the centre of mass, fraction of the length,
        0-1). Segments not named keep Winter's values (his Table 4.1). Default: none replaced.

    Returns
    -------
    dict
        ``{segment: {"mass", "cm_prox", "rg_cm"}}`` for every segment of :data:`SEGMENTS`.
    """
    t = winter_segment_table()
    out = {"thigh": t["Thigh"], "shank": t["Leg"], "foot": t["Foot"]}
    for seg, given in (segments or {}).items():
        if seg not in SEGMENTS:
            raise MotionIdError(f"segments: unknown segment {seg!r}; segments: {list(SEGMENTS)}")
        if not isinstance(given, Mapping) or set(given) != set(SEGMENT_KEYS):
            keys = sorted(given) if isinstance(given, Mapping) else given
            raise MotionIdError(f"segments[{seg!r}] must give exactly {list(SEGMENT_KEYS)}, "
                                f"got {keys!r}")
        for key in SEGMENT_KEYS:
            v = given[key]
            number = isinstance(v, int | float | np.floating) and not isinstance(v, bool)
            if not (number and np.isfinite(v) and (v > 0.0 or (key == "cm_prox" and v == 0.0))
                    and v <= 1.0):
                raise MotionIdError(f"segments[{seg!r}][{key!r}] must be a fraction in "
                                    f"{'[0' if key == 'cm_prox' else '(0'}, 1], got {v!r}")
        out[seg] = {k: float(given[k]) for k in SEGMENT_KEYS}
    return out


def _uniform(time: np.ndarray) -> bool:
    dt = np.diff(time)
    return bool(np.max(np.abs(dt - np.median(dt))) <= 0.01 * np.median(dt))


def inverse_dynamics_2d(time: np.ndarray, markers: dict[str, np.ndarray], grf: np.ndarray,
                        mass: float, cutoff_hz: float = 6.0, order: int = 2,
                        segments: Mapping[str, Mapping[str, float]] | None = None
                        ) -> InverseDynamics:
    """Hip, knee and ankle angles, velocities, moments and forces of one leg.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], increasing (resampled to a uniform grid inside when uneven).
    markers : dict of str to ndarray
        Sagittal positions (forward, up) [m], shape (n, 2), for the roles :data:`ROLES`; no NaN
        (fill gaps first, :func:`motionid.lab.markers.fill_gaps`).
    grf : ndarray, shape (n, 3)
        Load on the foot: Fx, Fy [N] and moment Mz [N*m] about the global origin.
    mass : float
        Body mass [kg].
    cutoff_hz : float
        Low-pass cut-off [Hz] for markers and loads (default 6), the design cut-off of each of
        the two passes (a lab's cut-off of the combined filter: see
        :func:`motionid.filters.dual_pass_cutoff`).
    order : int
        Butterworth order (default 2; applied forward and backward).
    segments : mapping, optional
        Segment parameters replacing Winter's (:func:`segment_parameters`).

    Returns
    -------
    InverseDynamics
    """
    t = np.asarray(time, dtype=float)
    if not (isinstance(mass, int | float | np.floating) and 20.0 <= mass <= 300.0):
        raise MotionIdError(f"body mass must be in kilograms (20-300), got {mass!r}")
    missing = [r for r in ROLES if r not in markers]
    if missing:
        raise MotionIdError(f"inverse dynamics needs markers for {missing}")
    grf = np.asarray(grf, dtype=float)
    if grf.shape != (t.size, 3):
        raise MotionIdError(f"force plate data must have shape ({t.size}, 3), got {grf.shape}")
    pos = {}
    for r in ROLES:
        p = np.asarray(markers[r], dtype=float)
        if p.shape != (t.size, 2):
            raise MotionIdError(f"marker {r!r} must have shape ({t.size}, 2), got {p.shape}")
        bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
        if bad.size:
            raise MotionIdError(f"marker {r!r} is missing at t = {t[bad[0]]:g} s; fill gaps first")
        pos[r] = p
    if not np.isfinite(grf).all():
        raise MotionIdError("force plate data holds non-finite values")
    if t.size < 10:
        raise MotionIdError(f"inverse dynamics needs at least 10 samples, got {t.size}")
    params = segment_parameters(segments)
    if _uniform(t):
        return _solve(t, pos, grf / mass, cutoff_hz, order, params)
    tu = np.linspace(t[0], t[-1], t.size)
    res = _solve(tu, {r: _interp(tu, t, p) for r, p in pos.items()}, _interp(tu, t, grf) / mass,
                 cutoff_hz, order, params)

    def back(d):
        return {k: _interp(t, tu, v) for k, v in d.items()}

    return InverseDynamics(t, back(res.angles), back(res.velocities), back(res.moments),
                           back(res.forces), cutoff_hz)


def _interp(tn: np.ndarray, t: np.ndarray, v: np.ndarray) -> np.ndarray:
    if v.ndim == 1:
        return np.interp(tn, t, v)
    return np.column_stack([np.interp(tn, t, v[:, k]) for k in range(v.shape[1])])


def _solve(t, pos, load, cutoff_hz, order, params) -> InverseDynamics:
    rate = 1.0 / np.median(np.diff(t))
    p, v, a = {}, {}, {}
    for r, x in pos.items():
        p[r] = lowpass(x, rate, cutoff_hz, order)
        v[r] = np.gradient(p[r], t, axis=0)
        a[r] = np.gradient(v[r], t, axis=0)
    load = lowpass(load, rate, cutoff_hz, order)
    ends = {"hat": ("shoulder", "hip"), "thigh": ("hip", "knee"), "shank": ("knee", "ankle"),
            "foot": ("heel", "toe")}
    joint_of = {"thigh": "hip", "shank": "knee", "foot": "ankle"}
    kin = {}
    for seg, (prox, dist) in ends.items():
        r, rd, rdd = p[dist] - p[prox], v[dist] - v[prox], a[dist] - a[prox]
        n2 = r[:, 0] ** 2 + r[:, 1] ** 2
        cross_d = r[:, 0] * rd[:, 1] - r[:, 1] * rd[:, 0]
        omega = cross_d / n2
        alpha = (r[:, 0] * rdd[:, 1] - r[:, 1] * rdd[:, 0]) / n2 \
            - 2.0 * cross_d * (r[:, 0] * rd[:, 0] + r[:, 1] * rd[:, 1]) / n2 ** 2
        kin[seg] = {"angle": np.unwrap(np.arctan2(r[:, 1], r[:, 0])), "omega": omega,
                    "alpha": alpha, "length": float(np.mean(np.sqrt(n2))), "r": r, "rdd": rdd}
    # Newton-Euler per kg body mass, foot first. Distal load of the foot: the plate's.
    f_dist, m_dist = load[:, :2], load[:, 2]
    d_point = np.zeros_like(p["heel"])  # plate load acts at the global origin
    moments, forces = {}, {}
    for seg in ("foot", "shank", "thigh"):
        sp, k = params[seg], kin[seg]
        prox = ends[seg][0]
        com = p[prox] + sp["cm_prox"] * k["r"]
        com_acc = a[prox] + sp["cm_prox"] * k["rdd"]
        inertia = sp["mass"] * (sp["rg_cm"] * k["length"]) ** 2
        joint = p[joint_of[seg]]
        f_prox = sp["mass"] * com_acc - f_dist
        f_prox[:, 1] += sp["mass"] * G
        dd, pp = d_point - com, joint - com
        m_prox = inertia * k["alpha"] - m_dist - _cross(dd, f_dist) - _cross(pp, f_prox)
        moments[joint_of[seg]], forces[joint_of[seg]] = m_prox, f_prox
        f_dist, m_dist, d_point = -f_prox, -m_prox, joint
    parent = {"thigh": "hat", "shank": "thigh", "foot": "shank"}
    sign = {"hip": 1.0, "knee": -1.0, "ankle": -1.0}
    angles, vels = {}, {}
    for seg, j in joint_of.items():
        angles[j] = sign[j] * (kin[seg]["angle"] - kin[parent[seg]]["angle"])
        vels[j] = sign[j] * (kin[seg]["omega"] - kin[parent[seg]]["omega"])
        moments[j] = sign[j] * moments[j]
    angles["ankle"] = angles["ankle"] + np.pi / 2  # foot line perpendicular to shank -> 0
    return InverseDynamics(time=t, angles={j: angles[j] for j in JOINTS},
                           velocities={j: vels[j] for j in JOINTS},
                           moments={j: moments[j] for j in JOINTS},
                           forces={j: forces[j] for j in JOINTS}, cutoff_hz=cutoff_hz)


def _cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    return r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]


def inverse_dynamics_from_table(table, mass: float, side: str = "R", plate: str | None = None,
                                markers: dict[str, str] | None = None, cutoff_hz: float = 6.0,
                                max_gap_frames: int | None = 200,
                                segments: Mapping[str, Mapping[str, float]] | None = None
                                ) -> InverseDynamics:
    """Inverse dynamics of one leg from a marker + force-plate :class:`SignalTable`.

    Parameters
    ----------
    table : SignalTable
        Markers ``{s}SHO`` (or ``{s}ACR``), ``{s}GTRO``, ``{s}LEK``, ``{s}LM``, ``{s}HEE``,
        ``{s}MT5`` and plate columns ``<plate>.ForX``, ``.ForY``, ``.MomZ`` (sagittal frame) or
        ``.ForZ``, ``.ForY``, ``.MomX`` (D-Flow frame: forward = -Z, so Fx = -ForZ, Mz = MomX);
        moments about the global (mocap) origin.
    mass : float
        Body mass [kg].
    side : {"R", "L"}
        Leg; the default plate is FP2 for the right leg, FP1 for the left (D-Flow convention).
    plate : str, optional
        Force plate prefix.
    markers : dict, optional
        Marker names by role (:data:`ROLES`), ``{s}`` for the side letter.
    cutoff_hz : float
        Low-pass cut-off [Hz] of each pass (see :func:`inverse_dynamics_2d`).
    max_gap_frames : int or None
        Longest marker gap bridged by PCHIP before filtering.
    segments : mapping, optional
        Segment parameters replacing Winter's (:func:`segment_parameters`).
    """
    from motionid.lab.markers import fill_gaps

    if side not in ("R", "L"):
        raise MotionIdError(f"side must be 'R' or 'L', got {side!r}")
    plate = plate or ("FP2" if side == "R" else "FP1")
    default = {"shoulder": "{s}SHO", "hip": "{s}GTRO", "knee": "{s}LEK", "ankle": "{s}LM",
               "heel": "{s}HEE", "toe": "{s}MT5"}
    names = {r: n.format(s=side) for r, n in {**default, **(markers or {})}.items()}
    if names["shoulder"] not in table.markers and f"{side}ACR" in table.markers:
        names["shoulder"] = f"{side}ACR"
    filled, report = fill_gaps(table, max_gap_frames)
    for rep in report:
        if rep.marker in names.values() and rep.unfilled:
            s, n = rep.unfilled[0]
            raise MotionIdError(
                f"{table.source}: marker {rep.marker!r} has a gap of {n} frames at t = "
                f"{table.time[s]:g} s that is not filled (limit {max_gap_frames} frames, or at "
                f"the start/end)"
            )
    pos = {r: filled.sagittal(n) for r, n in names.items()}
    if table.frame == "dflow":
        grf = np.column_stack([-filled.channel(f"{plate}.ForZ"), filled.channel(f"{plate}.ForY"),
                               filled.channel(f"{plate}.MomX")])
    else:
        grf = np.column_stack([filled.channel(f"{plate}.ForX"), filled.channel(f"{plate}.ForY"),
                               filled.channel(f"{plate}.MomZ")])
    return inverse_dynamics_2d(table.time, pos, grf, mass, cutoff_hz=cutoff_hz, segments=segments)
