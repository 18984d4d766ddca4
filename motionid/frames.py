"""Laboratory frames: where a lab's X, Y and Z axes point relative to the person.

A frame is two unit vectors in the lab's coordinates: *forward* (the direction the person
faces, the plants' +x) and *up* (against gravity, the plants' +y). The sagittal position of a
marker is then ``(p . forward, p . up)``, and a platform's forward motion is its displacement
along *forward*: the frame settles the sign of the platform acceleration.

Named frames (:data:`NAMED_FRAMES`):

* ``dflow`` — D-Flow / Cortex treadmill: X right, Y up, Z backwards (forward = -Z);
* ``opensim`` — OpenSim / ISB: X forwards, Y up, Z right;
* ``sagittal`` — two-dimensional files: X forwards, Y up;
* ``zup`` (also ``vicon``, ``qualisys``) — Z up, X forwards (the usual Vicon Nexus and
  Qualisys lab setting; if your participants face the lab's Y axis, say ``y forward, z up``).

Any other frame is written as text, ``"x forward, z up"``, ``"-x forward, y up"`` (an axis, a
sign, ``forward``/``backward``/``up``/``down``, two clauses), or as a 3x3 matrix whose rows are
the forward, up and right directions in lab coordinates: ``"1,0,0; 0,0,1; 0,-1,0"``.
``unknown`` means not yet known; asking an unknown frame for the sagittal plane is an error.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from motionid.errors import MotionIdError

_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]),
         "z": np.array([0.0, 0.0, 1.0])}
#: name -> (forward, up) in lab coordinates.
NAMED_FRAMES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "dflow": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "opensim": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "sagittal": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "zup": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
}
ALIASES = {"vicon": "zup", "qualisys": "zup", "nexus": "zup", "isb": "opensim",
           "d-flow": "dflow", "cortex": "dflow", "y-up": "opensim", "z-up": "zup"}
UNKNOWN = "unknown"
_CLAUSE = re.compile(r"^\s*([+-]?)\s*([xyz])\s+(forwards?|backwards?|up|down)\s*$")


@dataclass(frozen=True)
class Frame:
    """A lab frame (module docstring).

    Attributes
    ----------
    name : str
        The canonical name (``"dflow"`` ...) or the text it was given as.
    forward, up : ndarray, shape (3,)
        Unit vectors in lab coordinates, perpendicular.
    """

    name: str
    forward: np.ndarray
    up: np.ndarray

    def axis_text(self, vector: np.ndarray) -> str:
        """``vector`` as a signed lab axis (``"-Z"``), or its components when oblique."""
        k = int(np.argmax(np.abs(vector)))
        if np.isclose(abs(vector[k]), 1.0):
            return f"{'-' if vector[k] < 0 else '+'}{'XYZ'[k]}"
        return "(" + ", ".join(f"{c:.3g}" for c in vector) + ")"

    def describe(self) -> str:
        """One line: ``"frame dflow: forward = lab -Z, up = lab +Y"``."""
        return (f"frame {self.name}: forward = lab {self.axis_text(self.forward)}, up = lab "
                f"{self.axis_text(self.up)}")

    def sagittal(self, xyz: np.ndarray) -> np.ndarray:
        """Lab positions, shape (n, 2 or 3) [m], as (forward, up), shape (n, 2)."""
        p = np.asarray(xyz, dtype=float)
        if p.shape[1] == 2:
            p = np.column_stack([p, np.zeros(p.shape[0])])
        return np.column_stack([p @ self.forward, p @ self.up])


def _unit(where: str, v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if not n > 0:
        raise MotionIdError(f"frame {where!r}: a direction of zero length")
    return v / n


def _from_clauses(text: str) -> tuple[np.ndarray, np.ndarray]:
    got: dict[str, np.ndarray] = {}
    for clause in text.split(","):
        m = _CLAUSE.match(clause.lower())
        if not m:
            raise MotionIdError(
                f"frame {text!r}: {clause.strip()!r} is not like 'x forward' or '-z up' (or give "
                f"a named frame: {', '.join([*NAMED_FRAMES, *ALIASES])})"
            )
        sign = -1.0 if m.group(1) == "-" else 1.0
        word = m.group(3)
        if word.startswith("backward") or word == "down":
            sign = -sign
        role = "forward" if word.startswith(("forward", "backward")) else "up"
        if role in got:
            raise MotionIdError(f"frame {text!r}: {role} is given twice")
        got[role] = sign * _AXES[m.group(2)]
    if set(got) != {"forward", "up"}:
        raise MotionIdError(f"frame {text!r}: give both the forward and the up axis, e.g. "
                            f"'x forward, z up'")
    return got["forward"], got["up"]


def _from_matrix(text: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        rows = [[float(c) for c in r.replace(",", " ").split()] for r in text.split(";")]
    except ValueError:
        raise MotionIdError(f"frame {text!r}: a matrix needs numbers, rows separated by "
                            f"';'") from None
    if len(rows) != 3 or any(len(r) != 3 for r in rows):
        raise MotionIdError(f"frame {text!r}: a matrix has 3 rows of 3 numbers (forward; up; "
                            f"right in lab coordinates)")
    m = np.array(rows)
    if not np.allclose(m @ m.T, np.eye(3), atol=1e-3):
        raise MotionIdError(f"frame {text!r}: the rows (forward; up; right) must be "
                            f"perpendicular unit vectors")
    return m[0], m[1]


def parse_frame(text: str) -> Frame:
    """The :class:`Frame` a name or text stands for (module docstring).

    Raises
    ------
    MotionIdError
        For ``"unknown"``, an unknown name, or a description that does not give two
        perpendicular directions.
    """
    if not isinstance(text, str) or not text.strip():
        raise MotionIdError(f"frame must be a name or a description, got {text!r}")
    key = text.strip().lower()
    key = ALIASES.get(key, key)
    if key == UNKNOWN:
        raise MotionIdError("axis convention unknown (frame 'unknown'); give the lab frame, "
                            "e.g. --frame zup, --frame dflow, --frame 'x forward, z up'")
    if key in NAMED_FRAMES:
        fwd, up = (np.array(v) for v in NAMED_FRAMES[key])
        return Frame(key, fwd, up)
    if ";" in key:
        fwd, up = _from_matrix(key)
    elif "forward" in key or "backward" in key or " up" in key or " down" in key:
        fwd, up = _from_clauses(key)
    else:
        raise MotionIdError(
            f"unknown frame {text!r}; named frames: {', '.join([*NAMED_FRAMES, *ALIASES])}, or "
            f"a description like 'x forward, z up'"
        )
    fwd, up = _unit(text, fwd), _unit(text, up)
    if abs(float(fwd @ up)) > 1e-3:
        raise MotionIdError(f"frame {text!r}: forward and up must be perpendicular")
    return Frame(text.strip(), fwd, up)


def check_frame(text: str) -> str:
    """``text`` when it is ``"unknown"`` or a frame :func:`parse_frame` accepts (the canonical
    name for a named frame or alias); else a :class:`MotionIdError`."""
    if isinstance(text, str) and text.strip().lower() == UNKNOWN:
        return UNKNOWN
    return parse_frame(text).name
