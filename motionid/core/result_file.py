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
    if isinstance(source, Mapping):
        return upgrade(source, "the given result"), "the given result"
    if hasattr(source, "to_dict"):
        return upgrade(source.to_dict(), "the given result"), "the given result"
    path = Path(source)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise MotionIdError(f"{path}: no such result file") from None
    except (OSError, ValueError) as exc:
        raise MotionIdError(f"{path}: not a JSON result ({exc})") from None
    if not isinstance(data, dict):
        raise MotionIdError(f"{path}: not a result (a JSON {type(data).__name__}, not an object)")
    return upgrade(data, str(path)), str(path)
