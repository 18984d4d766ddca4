"""Marker processing: gaps (find, report, fill by PCHIP) and sagittal joint angles.

Gaps (SPEC section 7; Wang 2020, section 3.3.2): D-Flow writes a marker that the cameras lost as
exact zeros; other formats write NaN or leave the cell empty. A sample is missing when *all* its
coordinates are exactly zero, or when any of them is NaN. Gaps are filled by piecewise cubic
Hermite interpolation (PCHIP) through the valid samples. A gap longer than ``max_gap_frames``,
and a gap at the start or end of the recording (nothing to interpolate from on one side), is
reported and left missing (NaN), never silently bridged.

Joint angles use the plants' 2-D convention: x forwards, y up, angles positive counter-clockwise
seen from the person's right side, walking to the right of the picture (a positive segment
angle tilts the segment's top backwards).

* ``ankle`` — leg (lateral malleolus to greater trochanter) angle from vertical, the standing
  plant's ankle angle;
* ``hip`` — trunk (greater trochanter to shoulder) angle relative to the leg, the standing
  plant's hip angle (hip flexion, trunk forwards, is negative);
* ``knee`` — thigh (trochanter to knee) angle relative to the shank (knee to malleolus),
  counting up the chain from the ground (knee flexion in stance is positive);
* ``trunk`` — trunk angle from vertical.

Which of a file's labels play these points is a marker map (:mod:`motionid.lab.marker_maps`);
the sagittal plane is the table's frame (:mod:`motionid.frames`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from motionid.errors import MotionIdError
from motionid.lab.marker_maps import (
    BUILTIN,
    ROLES,
    MarkerMap,
    guess_marker_map,
    load_marker_map,
)
from motionid.signal_table import SignalTable


@dataclass(frozen=True)
class MarkerGaps:
    """Gap report of one marker (one row of the source's Table IV).

    Attributes
    ----------
    marker : str
    missing_frames : int
        Missing samples in the whole recording.
    missing_percent : float
        The same as a percentage of all samples [%].
    longest_gap_frames : int
        Longest run of consecutive missing samples.
    gaps : list of (int, int)
        Each gap as (first missing sample, number of samples).
    unfilled : list of (int, int)
        Gaps left missing: longer than the limit, or touching the start or end.
    """

    marker: str
    missing_frames: int
    missing_percent: float
    longest_gap_frames: int
    gaps: list[tuple[int, int]]
    unfilled: list[tuple[int, int]]

    def to_dict(self) -> dict:
        """Plain dictionary (JSON-ready)."""
        return {"marker": self.marker, "missing_frames": self.missing_frames,
                "missing_percent": self.missing_percent,
                "longest_gap_frames": self.longest_gap_frames,
                "gaps": [list(g) for g in self.gaps], "unfilled": [list(g) for g in self.unfilled]}


def missing_mask(xyz: np.ndarray) -> np.ndarray:
    """Missing samples of one marker, shape (n,): all coordinates exactly 0, or any NaN."""
    xyz = np.asarray(xyz, dtype=float)
    return np.isnan(xyz).any(axis=1) | (xyz == 0.0).all(axis=1)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs of True in ``mask`` as (start, length)."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    d = np.diff(m.astype(int))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return [(int(a), int(b - a)) for a, b in zip(starts, ends, strict=True)]


def gap_report(table: SignalTable, max_gap_frames: int | None = None) -> list[MarkerGaps]:
    """Gap report of every marker of ``table`` (missing %, longest gap, unfillable gaps)."""
    n = table.time.size
    out = []
    for name in table.markers:
        mask = missing_mask(table.marker(name))
        gaps = runs(mask)
        unfilled = [g for g in gaps if _unfillable(g, n, max_gap_frames)]
        out.append(MarkerGaps(
            marker=name, missing_frames=int(mask.sum()),
            missing_percent=float(100.0 * mask.sum() / n),
            longest_gap_frames=max((g[1] for g in gaps), default=0), gaps=gaps,
            unfilled=unfilled))
    return out


def _unfillable(gap: tuple[int, int], n: int, limit: int | None) -> bool:
    start, length = gap
    return start == 0 or start + length == n or (limit is not None and length > limit)


def fill_gaps(table: SignalTable, max_gap_frames: int | None = 200
              ) -> tuple[SignalTable, list[MarkerGaps]]:
    """Fill marker gaps by PCHIP interpolation.

    Parameters
    ----------
    table : SignalTable
        Markers with missing samples written as zeros or NaN.
    max_gap_frames : int or None
        Longest gap [samples] to bridge; longer gaps stay NaN and are listed in the report's
        ``unfilled``. ``None``: no limit. Default 200 (2 s at 100 Hz, the source's worst
        accepted gap).

    Returns
    -------
    filled : SignalTable
        The table with gaps filled (NaN where not fillable).
    report : list of MarkerGaps
    """
    if max_gap_frames is not None and (not isinstance(max_gap_frames, int | np.integer)
                                       or max_gap_frames < 1):
        raise MotionIdError(f"max_gap_frames must be a positive whole number, got "
                            f"{max_gap_frames!r}")
    report = gap_report(table, max_gap_frames)
    n = table.time.size
    new: dict[str, np.ndarray] = {}
    for rep in report:
        cols = table.marker_columns(rep.marker)
        xyz = table.marker(rep.marker)
        mask = missing_mask(xyz)
        valid = ~mask
        if valid.sum() < 2:
            for c in cols:
                new[c] = np.full(n, np.nan)
            continue
        out = xyz.copy()
        out[mask] = np.nan
        if mask.any():
            interp = PchipInterpolator(table.time[valid], xyz[valid], axis=0, extrapolate=False)
            fill = np.zeros(n, dtype=bool)
            for g in rep.gaps:
                if g not in rep.unfilled:
                    fill[g[0]:g[0] + g[1]] = True
            out[fill] = interp(table.time[fill])
        for k, c in enumerate(cols):
            new[c] = out[:, k]
    return table.with_columns(new, {c: "m" for c in new}), report


def format_gap_report(report: list[MarkerGaps], limit: int | None = None) -> str:
    """The report as a text table: marker, missing %, longest gap [frames], unfilled gaps."""
    lines = [f"{'marker':<12}{'missing %':>10}{'longest gap':>13}{'gaps':>6}  unfilled"]
    for r in report:
        uf = ", ".join(f"{s}+{n}" for s, n in r.unfilled) or "-"
        lines.append(f"{r.marker:<12}{r.missing_percent:>10.2f}{r.longest_gap_frames:>13d}"
                     f"{len(r.gaps):>6d}  {uf}")
    if limit is not None:
        lines.append(f"(gaps longer than {limit} frames, or at the start or end, are not filled)")
    return "\n".join(lines)


# ---- joint angles ---------------------------------------------------------------------------
def segment_angle(proximal: np.ndarray, distal: np.ndarray) -> np.ndarray:
    """Angle [rad] from vertical of the line distal -> proximal, counter-clockwise positive.

    ``proximal``, ``distal`` : sagittal positions (forward, up) [m], shape (n, 2). Zero when the
    proximal point is straight above the distal one; positive when it is behind (-x).
    """
    d = np.asarray(proximal, dtype=float) - np.asarray(distal, dtype=float)
    return np.unwrap(np.arctan2(-d[:, 0], d[:, 1]))


def as_marker_map(table: SignalTable, side: str,
                  markers: str | dict | MarkerMap | None = None) -> MarkerMap:
    """The :class:`~motionid.lab.marker_maps.MarkerMap` that ``markers`` stands for: None
    guesses a built-in map from the table's labels; a name or ``.yml`` path is loaded; a dict
    of role -> label pattern overrides roles of the ``hbm`` map (``{s}`` = side letter)."""
    if isinstance(markers, MarkerMap):
        return markers
    if markers is None:
        first = "R" if side == "both" else side
        return guess_marker_map(table.markers, first, table.source)
    if isinstance(markers, dict):
        unknown = set(markers) - set(ROLES)
        if unknown:
            raise MotionIdError(f"unknown marker role(s) {sorted(unknown)}; roles: "
                                f"{sorted(ROLES)}")
        roles = dict(BUILTIN["hbm"])
        roles |= {k: (v,) if isinstance(v, str) else tuple(v) for k, v in markers.items()}
        return MarkerMap("hbm (with " + ", ".join(sorted(markers)) + " given)", roles)
    return load_marker_map(markers)


def sagittal_angles(table: SignalTable, side: str = "R",
                    markers: str | dict | MarkerMap | None = None,
                    zero_window: tuple[float, float] | None = None) -> dict[str, np.ndarray]:
    """Sagittal joint angles [rad] from markers, in the plants' convention (module docstring).

    Parameters
    ----------
    table : SignalTable
        Markers without gaps (see :func:`fill_gaps`), in a known frame.
    side : {"R", "L", "both"}
        Which leg's markers; ``"both"`` averages the left and right angles.
    markers : str, dict or MarkerMap, optional
        The marker map (:mod:`motionid.lab.marker_maps`): a built-in name (``"hbm"``,
        ``"plug-in-gait"``), a YAML file, roles -> labels (``{s}`` for the side letter; roles
        not given keep the ``hbm`` labels), or None to pick the built-in map the labels fit.
        A missing knee drops ``knee``; a missing shoulder, hip or ankle is an error naming the
        labels the file has.
    zero_window : (float, float), optional
        Quiet-stance window [s]; the mean over it is subtracted from every angle.

    Returns
    -------
    dict
        ``ankle``, ``hip``, ``trunk`` and (with a knee marker) ``knee``, each shape (n,).
    """
    if side not in ("R", "L", "both"):
        raise MotionIdError(f"side must be 'R', 'L' or 'both', got {side!r}")
    marker_map = as_marker_map(table, side, markers)
    sides = ("L", "R") if side == "both" else (side,)
    per_side = [_one_side(table, marker_map.resolve(table.markers, s, table.source))
                for s in sides]
    keys = set.intersection(*(set(p) for p in per_side))
    out = {k: np.mean([p[k] for p in per_side], axis=0) for k in sorted(keys)}
    if zero_window is not None:
        t0, t1 = zero_window
        keep = (table.time >= t0) & (table.time <= t1)
        if not keep.any():
            raise MotionIdError(
                f"zero window {t0:g}-{t1:g} s holds no samples; the table spans "
                f"{table.time[0]:g}-{table.time[-1]:g} s"
            )
        out = {k: v - v[keep].mean() for k, v in out.items()}
    return out


def _one_side(table: SignalTable, names: dict[str, list[str]]) -> dict[str, np.ndarray]:
    pos = {}
    for role, labels in names.items():
        if role not in ("shoulder", "hip", "knee", "ankle"):
            continue
        points = []
        for name in labels:
            p = table.sagittal(name)
            bad = np.flatnonzero(np.isnan(p).any(axis=1))
            if bad.size:
                raise MotionIdError(
                    f"{table.source}: marker {name!r} is missing at t = "
                    f"{table.time[bad[0]]:g} s ({bad.size} samples); fill the gaps first (or "
                    f"give a larger gap limit)"
                )
            points.append(p)
        pos[role] = np.mean(points, axis=0)
    leg = segment_angle(pos["hip"], pos["ankle"])
    trunk = segment_angle(pos["shoulder"], pos["hip"])
    out = {"ankle": leg, "hip": trunk - leg, "trunk": trunk}
    if "knee" in pos:
        out["knee"] = segment_angle(pos["hip"], pos["knee"]) - segment_angle(pos["knee"],
                                                                            pos["ankle"])
    return out


def platform_motion(table: SignalTable, names: tuple[str, ...] | list[str],
                    cutoff_hz: float = 6.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Forward position [m], velocity [m/s] and acceleration [m/s^2] of a moving platform.

    The forward coordinates of the platform markers ``names`` that the table has are averaged
    (as in the source: five treadmill markers), resampled to a uniform time grid (D-Flow time
    stamps jitter by about 1 ms, which second differences would amplify), low-passed (zero-lag
    2nd-order Butterworth, ``cutoff_hz``) and differentiated, then sampled back at the table's
    times. Raises when none of the markers is present.

    Returns
    -------
    position, velocity, acceleration : ndarray, shape (n,)
    used : list of str
        The markers averaged.
    """
    from motionid.filters import lowpass

    used = [m for m in names if m in table.markers]
    if not used:
        raise MotionIdError(
            f"{table.source}: none of the platform markers {list(names)} is in the file "
            f"(markers: {table.markers[:12]})"
        )
    x = np.nanmean(np.column_stack([table.sagittal(m)[:, 0] for m in used]), axis=1)
    if np.isnan(x).any():
        i = int(np.flatnonzero(np.isnan(x))[0])
        raise MotionIdError(f"{table.source}: all platform markers missing at t = "
                            f"{table.time[i]:g} s")
    t = table.time
    tu = np.linspace(t[0], t[-1], t.size)
    xu = lowpass(np.interp(tu, t, x), 1.0 / (tu[1] - tu[0]), cutoff_hz)
    vu = np.gradient(xu, tu)
    au = np.gradient(vu, tu)
    return np.interp(t, tu, xu), np.interp(t, tu, vu), np.interp(t, tu, au), used
