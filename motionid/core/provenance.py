"""What produced a result: software versions, the seed, the solver settings, the command line.

Every result file carries a ``provenance`` entry (:func:`provenance`) so that a number can be
traced to the code and settings that made it and reproduced.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import glob
import importlib.metadata
import os
import platform
from typing import Any


@functools.cache
def ipopt_version() -> str | None:
    """The version of the IPOPT library CasADi loads (``GetIpoptVersion`` of its C interface,
    IPOPT >= 3.14), or None where it cannot be asked."""
    import casadi

    for lib in sorted(glob.glob(os.path.join(os.path.dirname(casadi.__file__), "libipopt*"))):
        try:
            c = ctypes.CDLL(lib)
            parts = [ctypes.c_int() for _ in range(3)]
            c.GetIpoptVersion(*(ctypes.byref(p) for p in parts))
        except (OSError, AttributeError):
            continue
        return ".".join(str(p.value) for p in parts)
    return None


def _version(package: str) -> str | None:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return None


@functools.cache
def software_versions() -> dict[str, str | None]:
    """Versions of motionid, CasADi, IPOPT, NumPy, SciPy and Python, and the platform."""
    import casadi
    import numpy
    import scipy

    return {"motionid": _version("motionid"), "casadi": casadi.__version__,
            "ipopt": ipopt_version(), "numpy": numpy.__version__, "scipy": scipy.__version__,
            "python": platform.python_version(), "platform": platform.platform()}


def _plain(value: Any) -> Any:
    """A JSON-ready copy of settings (dataclasses as dicts, paths and others as text)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)


def provenance(seed: int | None = None, solver: Any = None, monitors: Any = None,
               **settings: Any) -> dict[str, Any]:
    """The ``provenance`` entry of a result file.

    Parameters
    ----------
    seed : int, optional
        Seed of the starts.
    solver : SolverOptions, optional
        The solver settings (recorded field by field).
    monitors : Monitors, optional
        The run monitors (wall-time, stall, checkpoint settings).
    **settings
        Further settings worth recording (``command``: the command line, added by the CLI).

    Returns
    -------
    dict
        ``software`` (:func:`software_versions`), ``seed``, ``solver_options``, ``monitors``
        and the ``settings`` given.
    """
    return {"software": software_versions(), "seed": seed, "solver_options": _plain(solver),
            "monitors": _plain(monitors), **_plain(settings)}
