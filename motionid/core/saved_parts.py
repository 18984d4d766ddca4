"""Finished parts of a long run saved one file each, so that a run killed or failing part-way
is resumed without redoing (or losing) what it finished.

A part's file name carries :func:`settings_key` of everything its numbers depend on, and the
file holds that key: a run with other settings never reuses another run's numbers, and a file
left truncated by a killed run is moved aside and redone (:func:`cached_part`). Files are
written atomically (:func:`save_part`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any


def settings_key(settings: dict[str, Any]) -> str:
    """A short hash (12 hex digits) of ``settings`` (JSON with sorted keys)."""
    text = json.dumps(settings, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def cached_part(path: Path, key: str, log: Callable[[str], None] = print,
                required: str = "parameters") -> dict[str, Any] | None:
    """The finished part saved at ``path`` for settings ``key``, or None when it is to be
    (re)done: absent, made with other settings, lacking ``required``, or unreadable (a run
    killed mid-write), which is moved aside to ``*.corrupt`` and reported through ``log``."""
    try:
        d = json.loads(Path(path).read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        path.replace(path.with_name(path.name + ".corrupt"))
        log(f"{path}: unreadable ({exc}); moved aside and redone")
        return None
    if not isinstance(d, dict) or d.get("settings_key") != key or required not in d:
        return None
    return d


def save_part(path: Path, record: dict[str, Any], key: str) -> None:
    """Write ``record`` with its ``settings_key`` to ``path`` atomically (a temporary file
    renamed over it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps({**record, "settings_key": key}, indent=1, default=float))
    tmp.replace(path)
