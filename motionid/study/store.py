"""The results store of a study: one JSON file per start, written atomically.

Layout of the output folder::

    OUT/study.json                           the planned problems (written by `study run`)
    OUT/state.json                           the running study's heartbeat and counts
    OUT/starts/<problem id>/start-0003.json  one record per finished start
    OUT/.lock                                held (flock) by the running study

A record is written to a temporary file in the same folder, flushed to disk and renamed over its
final name (``os.replace``), so a reader sees either the old file or the whole new one, and a
study killed at any moment leaves at most a stray temporary file. Each record carries a SHA-256
checksum of its content; a file that does not parse, lacks fields, belongs to another file name
or fails its checksum is *corrupt*: it is moved aside (``*.corrupt``) and the start is redone.
A record of another version of the problem (different key or seed) is *stale* and redone too.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import socket
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from motionid.errors import MotionIdError

FORMAT = "motionid-study-start/1"
#: Statuses of starts that produced no answer because something broke; redone on re-runs.
CRASHED = frozenset({"Exception", "WorkerDied", "Timeout"})
REQUIRED = ("format", "problem_id", "problem_key", "start", "seed", "status", "success",
            "message", "objective", "iterations", "seconds", "parameters", "checksum")


def _canonical(record: dict[str, Any]) -> bytes:
    body = {k: v for k, v in record.items() if k != "checksum"}
    return json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=True).encode()


def checksum(record: dict[str, Any]) -> str:
    """SHA-256 (hex) of a record without its ``checksum`` field."""
    return hashlib.sha256(_canonical(record)).hexdigest()


def atomic_write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace``."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


@dataclass
class Scan:
    """What the store holds for the expected starts.

    Attributes
    ----------
    records : dict
        ``{(problem_id, start): record}`` of valid records (finished or failed).
    missing, crashed, corrupt, stale : list
        ``(problem_id, start)`` with no record, with a crashed record (see :data:`CRASHED`),
        with a corrupt file (moved aside), or with a record of another problem version.
    reasons : dict
        ``{(problem_id, start): why the file was corrupt}``.
    """

    records: dict[tuple[str, int], dict] = field(default_factory=dict)
    missing: list[tuple[str, int]] = field(default_factory=list)
    crashed: list[tuple[str, int]] = field(default_factory=list)
    corrupt: list[tuple[str, int]] = field(default_factory=list)
    stale: list[tuple[str, int]] = field(default_factory=list)
    reasons: dict[tuple[str, int], str] = field(default_factory=dict)

    def todo(self, retry_crashed: bool = True) -> list[tuple[str, int]]:
        """Starts to (re)do, in study order."""
        out = self.missing + self.corrupt + self.stale + (self.crashed if retry_crashed else [])
        return sorted(set(out), key=out.index)


class ResultStore:
    """One study's output folder (see the module docstring).

    Parameters
    ----------
    root : str or Path
        The output folder (created on the first write).
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    # ---- records ---------------------------------------------------------------------------
    def path(self, problem_id: str, start: int) -> Path:
        """File of one start's record."""
        return self.root / "starts" / problem_id / f"start-{start:04d}.json"

    def write(self, record: dict[str, Any]) -> Path:
        """Store a record atomically (adds ``format`` and ``checksum``)."""
        rec = {**record, "format": FORMAT}
        rec.pop("checksum", None)
        rec["checksum"] = checksum(rec)
        path = self.path(rec["problem_id"], int(rec["start"]))
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, json.dumps(rec, indent=1, allow_nan=True))
        return path

    def read(self, problem_id: str, start: int) -> tuple[dict | None, str | None]:
        """``(record, None)``, ``(None, None)`` when absent, ``(None, reason)`` when corrupt."""
        path = self.path(problem_id, start)
        try:
            text = path.read_text()
        except FileNotFoundError:
            return None, None
        except (OSError, UnicodeDecodeError) as exc:
            return None, f"unreadable: {exc}"
        try:
            rec = json.loads(text)
        except json.JSONDecodeError as exc:
            return None, f"not valid JSON ({exc.msg} at character {exc.pos}; partial write?)"
        if not isinstance(rec, dict):
            return None, "not a JSON object"
        missing = [k for k in REQUIRED if k not in rec]
        if missing:
            return None, f"missing field(s) {missing}"
        if rec["format"] != FORMAT:
            return None, f"unknown format {rec['format']!r}"
        if rec["problem_id"] != problem_id or rec["start"] != start:
            return None, f"belongs to {rec['problem_id']!r} start {rec['start']!r}, not this file"
        if rec["checksum"] != checksum(rec):
            return None, "checksum mismatch (content changed after writing)"
        return rec, None

    def quarantine(self, problem_id: str, start: int) -> Path | None:
        """Move a corrupt record aside (``start-0003.json.corrupt``); returns the new path."""
        path = self.path(problem_id, start)
        if not path.exists():
            return None
        dest = path.with_name(path.name + ".corrupt")
        os.replace(path, dest)
        return dest

    def scan(self, expected: dict[tuple[str, int], tuple[str, int]], fix: bool = False) -> Scan:
        """Classify the records of the ``expected`` starts ``{(problem_id, start): (key, seed)}``.

        With ``fix``, corrupt files are moved aside (see :meth:`quarantine`).
        """
        scan = Scan()
        for (pid, start), (key, seed) in expected.items():
            rec, reason = self.read(pid, start)
            if reason is not None:
                scan.corrupt.append((pid, start))
                scan.reasons[(pid, start)] = reason
                if fix:
                    self.quarantine(pid, start)
            elif rec is None:
                scan.missing.append((pid, start))
            elif rec["problem_key"] != key or rec["seed"] != seed:
                scan.stale.append((pid, start))
            else:
                scan.records[(pid, start)] = rec
                if rec["status"] in CRASHED:
                    scan.crashed.append((pid, start))
        return scan

    def clean_temporary(self) -> int:
        """Remove temporary files left by a killed writer; returns how many."""
        n = 0
        for p in self.root.glob("**/.*.tmp"):
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
                n += 1
        return n

    # ---- plan and heartbeat -----------------------------------------------------------------
    def write_json(self, name: str, data: dict[str, Any]) -> Path:
        """Write ``OUT/<name>`` atomically."""
        self.root.mkdir(parents=True, exist_ok=True)
        path = self.root / name
        atomic_write(path, json.dumps(data, indent=1, allow_nan=True, default=str))
        return path

    def read_json(self, name: str) -> dict[str, Any] | None:
        """``OUT/<name>`` or None if absent or unreadable."""
        try:
            return json.loads((self.root / name).read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            return None

    def plan(self) -> dict[str, Any]:
        """The ``study.json`` written by ``study run``; :class:`MotionIdError` if there is none."""
        plan = self.read_json("study.json")
        if plan is None:
            raise MotionIdError(f"{self.root}: no study here (study.json is missing); run "
                                "`motionid study run STUDY.toml` first")
        return plan

    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        """Hold the folder's lock (one running study per folder); released even on SIGKILL."""
        import fcntl

        self.root.mkdir(parents=True, exist_ok=True)
        fh = open(self.root / ".lock", "a+")
        try:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                if exc.errno not in (errno.EAGAIN, errno.EACCES):
                    raise
                state = self.read_json("state.json") or {}
                raise MotionIdError(f"{self.root}: a study is already running here (pid "
                                    f"{state.get('pid', '?')} on {state.get('host', '?')})") from None
            fh.seek(0)
            fh.truncate()
            fh.write(f"{os.getpid()}@{socket.gethostname()}\n")
            fh.flush()
            yield
        finally:
            fh.close()


def runner_alive(state: dict[str, Any] | None) -> bool:
    """Whether the study process of a ``state.json`` is still running (same host only)."""
    if not state or state.get("finished_at") is not None:
        return False
    if state.get("host") != socket.gethostname():
        return time.time() - float(state.get("updated_at", 0)) < 30.0
    try:
        os.kill(int(state["pid"]), 0)
    except (ProcessLookupError, KeyError, ValueError):
        return False
    except PermissionError:
        return True
    return True
