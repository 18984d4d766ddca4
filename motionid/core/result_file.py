"""Reading result files of any family and any format version.

A result file (``motionid identify --output``, :meth:`Identification.save
<motionid.core.identification.Identification.save>`, a checkpoint) carries ``"format":
"motionid-identification"``, its ``version`` and its ``family``. Version 1 is the layout before
these keys existed (standing and walking results alike); :func:`read_result` reads it and fills
them in, so results written before the change still load.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from motionid.errors import MotionIdError

RESULT_FORMAT = "motionid-identification"
#: 2: ``format``, ``version`` and ``family`` added; walking results in the common layout.
RESULT_VERSION = 2


def family_of(result: Mapping[str, Any]) -> str:
    """The family a result belongs to: its ``family``, else by its law (version 1)."""
    if "family" in result:
        return str(result["family"])
    return "walking" if result.get("controller") == "foot-placement" else "standing"


def upgrade(result: Mapping[str, Any], label: str) -> dict[str, Any]:
    """``result`` in the current layout.

    Raises
    ------
    MotionIdError
        For a file of another format, or of a version newer than this motionid reads.
    """
    out = dict(result)
    fmt = out.get("format", RESULT_FORMAT)
    if fmt != RESULT_FORMAT:
        raise MotionIdError(f"{label}: format {fmt!r} is not a motionid result "
                            f"({RESULT_FORMAT!r})")
    version = out.get("version", 1)
    if not isinstance(version, int) or isinstance(version, bool) or not 1 <= version <= RESULT_VERSION:
        raise MotionIdError(f"{label}: result version {version!r}; this motionid reads versions "
                            f"1 to {RESULT_VERSION}")
    out.update(format=RESULT_FORMAT, version=RESULT_VERSION, family=family_of(out))
    return out


def read_result(source: str | Path | Mapping[str, Any] | Any) -> tuple[dict[str, Any], str]:
    """A result dictionary in the current layout and a label for messages (the file's path).

    Parameters
    ----------
    source : path, dict or Identification
        A result file, its dictionary, or an object with ``to_dict()``.
    """
    data, label, _ = result_dict(source)
    return upgrade(data, label), label


def result_dict(source: Any) -> tuple[dict, str, Path | None]:
    """The dictionary of a result as stored (not upgraded), what messages call it, and its
    path (None for a dictionary or an object with ``to_dict()``).

    Raises
    ------
    MotionIdError
        Naming the file, for a missing file, one that is not JSON, or JSON that is not an
        object.
    """
    if isinstance(source, Mapping):
        return dict(source), "the given result", None
    if hasattr(source, "to_dict"):
        return source.to_dict(), "the given result", None
    path = Path(source)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise MotionIdError(f"{path}: no such result file") from None
    except (OSError, ValueError) as exc:
        raise MotionIdError(f"{path}: not a JSON result ({exc})") from None
    if not isinstance(data, dict):
        raise MotionIdError(f"{path}: not a result (a JSON {type(data).__name__}, not an object)")
    return data, str(path), path


def trajectory_on(result: Mapping[str, Any], label: str, time: np.ndarray,
                  state_names: tuple[str, ...], episodes: int = 1, advice: str = "") -> np.ndarray:
    """The result's trajectory columns ``state_names`` interpolated onto ``time`` [s].

    Returns shape ``(N, n_states)`` for ``episodes == 1``, else ``(episodes, N, n_states)``:
    the result's episodes in order, its last one repeated where it has fewer.

    Raises
    ------
    MotionIdError
        If the result has no trajectory, lacks a state, or ``time`` reaches outside it.
    """
    traj = result.get("trajectory")
    if not traj:
        raise MotionIdError(f"{label} has no state trajectory (saved without trajectories); "
                            "save it with motionid identify --output or Identification.save")
    t = np.asarray(traj.get("time", []), dtype=float)
    missing = [s for s in state_names if s not in traj]
    if t.size < 2 or missing:
        raise MotionIdError(f"{label}: trajectory lacks "
                            f"{', '.join(missing) if missing else 'time'}")
    tol = 1e-6 * max(1.0, float(t[-1] - t[0]))
    if time[0] < t[0] - tol or time[-1] > t[-1] + tol:
        raise MotionIdError(
            f"{label} covers {t[0]:g}...{t[-1]:g} s, the window to identify is "
            f"{time[0]:g}...{time[-1]:g} s" + (f"; {advice}" if advice else ""))
    runs = [traj, *traj.get("other_episodes", [])]
    on = [np.column_stack([np.interp(time, t, np.asarray(run[s], dtype=float))
                           for s in state_names]) for run in runs[:episodes]]
    if episodes == 1:
        return on[0]
    return np.stack(on + [on[-1]] * (episodes - len(on)))
