"""Reading any result into a :class:`~motionid.results.result.Result`.

Accepted: a result file of either family and any format version (``motionid identify
--output``, ``Identification.save``, a checkpoint), its dictionary, an in-memory
``Identification``, the demo's ``results.json`` (several results by name: pass ``name``), and a
study's start record (``OUT/starts/<problem>/start-0003.json``; its study's ``study.json``, two
folders up, supplies the law, units and labels where it is there).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from motionid.core.result_file import RESULT_FORMAT, result_dict, upgrade
from motionid.errors import MotionIdError
from motionid.results.result import Result
from motionid.study.store import FORMAT as START_FORMAT


def load_result(source: str | Path | Mapping[str, Any] | Any, name: str | None = None) -> Result:
    """The result of ``source`` (a path, a result dictionary or an ``Identification``).

    Parameters
    ----------
    source : str, Path, dict or Identification
        What to read (see the module docstring).
    name : str, optional
        Which result of a file holding several by name (the demo's ``results.json``).

    Raises
    ------
    MotionIdError
        For a file that is missing, not JSON or not a motionid result, or a ``name`` the
        file does not hold.
    """
    data, label, path = result_dict(source)
    if data.get("format") == START_FORMAT:
        return Result(_from_start_record(data, path), label, "study start")
    if _is_bundle(data):
        if name is None:
            raise MotionIdError(f"{label} holds {len(data)} results ({', '.join(data)}); "
                                "choose one with name=")
        if name not in data:
            raise MotionIdError(f"{label} has no result {name!r}; it holds {', '.join(data)}")
        return Result(upgrade(data[name], f"{label}[{name}]"), f"{label}[{name}]")
    if name is not None:
        raise MotionIdError(f"{label} holds one result; name={name!r} is not needed")
    return Result(upgrade(data, label), label)


def _is_bundle(data: Mapping[str, Any]) -> bool:
    """A mapping of names to results (no result keys of its own)."""
    return bool(data) and "parameters" not in data and all(
        isinstance(v, Mapping) and ("parameters" in v or v.get("format") == RESULT_FORMAT)
        for v in data.values())


def _from_start_record(record: Mapping[str, Any], path: Path | None) -> dict[str, Any]:
    """A start record in the layout of a result file (no trajectory, no spread)."""
    planned: dict[str, Any] = {}
    plan_file = path.parent.parent.parent / "study.json" if path is not None else None
    if plan_file is not None and plan_file.is_file():
        try:
            plan = json.loads(plan_file.read_text())
            planned = next((p for p in plan.get("problems", [])
                            if p.get("id") == record["problem_id"]), {})
        except (OSError, ValueError, AttributeError):
            planned = {}
    labels = planned.get("labels") or {}
    params = record.get("parameters") or {}
    units = dict(zip(labels.get("parameter_names", []), labels.get("parameter_units", []),
                     strict=False))
    rms = {k: v for k, v in (record.get("rms") or {}).items() if v is not None}
    return {
        "format": START_FORMAT,
        "family": (planned.get("description") or {}).get("family", "standing" if labels else "?"),
        "controller": labels.get("controller", "?"), "status": record.get("status"),
        "parameters": params or None, "parameter_units": units,
        "objective": record.get("objective"),
        "rms": rms, "rms_deg": {k: math.degrees(v) for k, v in rms.items()},
        "rms_total_deg": record.get("rms_total_deg"),
        "starts": [record], "study": {"problem": record["problem_id"],
                                      "start": record["start"], "labels": labels},
    }
