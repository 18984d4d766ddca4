"""A disk cache of CasADi functions that are derived once (the plants' equations of motion).

Deriving the standing plant's equations by Kane's method in sympy takes about a second and
importing sympy another half; the result is a handful of CasADi functions that depend on
nothing but the code. :func:`cached_functions` keeps them, serialized, in one file per set
under :func:`cache_dir`, keyed by a hash of the source files that derive them and of CasADi's
version (whose serialization the file holds); a change to either reads as a miss.

A file is trusted only when its SHA-256 checksum matches (CasADi's deserializer may crash on a
damaged string): a damaged or unreadable file is rebuilt and rewritten. Files are written to
a temporary name and renamed, so processes that build at once never read a partial file. When
the folder cannot be made or written, the functions are built in each process, as without a
cache. ``MOTIONID_CACHE_DIR`` names another folder; ``MOTIONID_CACHE_DIR=off`` turns the disk
cache off.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

import casadi as ca

#: Format of a cache file: this header line, then the JSON body.
_HEADER = "motionid-casadi-cache 1 sha256="

#: What in the environment turns the disk cache off.
OFF = ("off", "0", "none", "")


def cache_dir() -> Path | None:
    """The folder of motionid's disk cache: ``MOTIONID_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/motionid``, else ``~/.cache/motionid``; None when turned off."""
    chosen = os.environ.get("MOTIONID_CACHE_DIR")
    if chosen is not None:
        return None if chosen.strip().lower() in OFF else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "motionid"


def cache_key(sources: Iterable[str | Path]) -> str:
    """Hash of the source files' text and of CasADi's version."""
    h = hashlib.sha256(f"casadi={ca.__version__};".encode())
    for path in sources:
        h.update(Path(path).read_bytes())
    return h.hexdigest()[:20]


def _read(path: Path) -> dict[str, ca.Function] | None:
    """The functions in ``path``, or None where it is missing, unreadable or damaged."""
    try:
        header, body = path.read_text().split("\n", 1)
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if header != _HEADER + hashlib.sha256(body.encode()).hexdigest():
        return None
    try:
        return {k: ca.Function.deserialize(v) for k, v in json.loads(body).items()}
    except (ValueError, RuntimeError, TypeError, AttributeError):
        return None


def _write(path: Path, functions: dict[str, ca.Function]) -> None:
    """Write ``functions`` to ``path`` (atomically); leave it where the folder is not writable."""
    body = json.dumps({k: f.serialize() for k, f in functions.items()})
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(_HEADER + hashlib.sha256(body.encode()).hexdigest() + "\n" + body)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass


def cached_functions(name: str, build: Callable[[], dict[str, ca.Function]],
                     sources: Iterable[str | Path]) -> dict[str, ca.Function]:
    """The functions ``build()`` returns, read from the disk cache where a file for ``name``
    and the current ``sources`` exists and is intact, else built and written there.

    Parameters
    ----------
    name : str
        Name of the set (the file's name starts with it).
    build : callable
        Builds the functions, by name.
    sources : iterable of path
        The source files that define what ``build`` returns (their text is in the key).
    """
    folder = cache_dir()
    if folder is None:
        return build()
    path = folder / f"{name}-{cache_key(sources)}.casadi"
    found = _read(path)
    if found is not None:
        return found
    functions = build()
    _write(path, functions)
    return functions
