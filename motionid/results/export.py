"""The fit of a result as a file other tools read: CSV, OpenSim ``.sto``, MATLAB ``.mat``.

The columns are those of :func:`~motionid.core.fit_table.fit_columns` (time, measured and
model angles, model rates, the identified law's torques, the input), one row per node:

* ``.csv``: a header of ``name [unit]`` cells, SI units (radians), comma separated;
* ``.sto``: OpenSim storage, version 1 (``inDegrees=yes``): angles in degrees, rates
  (``<joint>_model_speed``) in deg/s, torques as ``<joint>_moment`` [N m], the platform
  acceleration [m/s^2] and the belt speed (``belt_linear_velocity``) [m/s] unchanged; read by
  ``opensim.TimeSeriesTable`` and by :func:`motionid.io.read_mot`;
* ``.mat``: MATLAB 5 file (``scipy.io.savemat``): one column vector per column (SI units), a
  ``units`` struct, the ``parameters`` and ``parameter_units`` structs and a ``description``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from motionid.core.fit_table import fit_columns
from motionid.errors import MotionIdError

FORMATS = (".csv", ".sto", ".mat")
#: Column name endings renamed in ``.sto`` files so that their kind reads back (see
#: :mod:`motionid.io.opensim`).
STO_NAMES = (("_model_rate", "_model_speed"), ("_torque", "_moment"),
             ("belt_velocity", "belt_linear_velocity"))


def export_fit(result: Mapping[str, Any], path: str | Path, label: str = "the result") -> Path:
    """Write the fit of ``result`` to ``path``; the suffix chooses the format.

    Parameters
    ----------
    result : dict
        A result dictionary with a trajectory.
    path : str or Path
        ``.csv``, ``.sto`` or ``.mat`` file to write (the folder is created).
    label : str
        How messages name the result.

    Raises
    ------
    MotionIdError
        For another suffix, or a result without a trajectory.
    """
    path = Path(path)
    suffix = export_format(path)
    cols = fit_columns(result, label)
    path.parent.mkdir(parents=True, exist_ok=True)
    {".csv": _csv, ".sto": _sto, ".mat": _mat}[suffix](result, cols, path)
    return path


def export_format(path: str | Path) -> str:
    """The format of an export file by its suffix (``".csv"``, ``".sto"``, ``".mat"``).

    Raises
    ------
    MotionIdError
        For another suffix (checked before a long identification starts).
    """
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise MotionIdError(f"--export {path}: format {suffix or '(no suffix)'!r} unknown; use "
                            f"one of {', '.join(FORMATS)}")
    return suffix


def _describe(result: Mapping[str, Any]) -> str:
    window = (result.get("problem") or {}).get("window")
    span = f", {window[0]:g}-{window[1]:g} s" if window else ""
    return (f"motionid {result.get('family', '')} identification, law "
            f"{result.get('controller', '?')}{span}: measured vs model")


def _csv(result: Mapping[str, Any], cols: dict[str, tuple[np.ndarray, str]], path: Path) -> None:
    header = ",".join(f"{name} [{unit}]" for name, (_v, unit) in cols.items())
    data = np.column_stack([v for v, _unit in cols.values()])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.10g")


def _sto_name(name: str) -> str:
    for old, new in STO_NAMES:
        if name.endswith(old):
            return name[: -len(old)] + new
    return name


def _sto(result: Mapping[str, Any], cols: dict[str, tuple[np.ndarray, str]], path: Path) -> None:
    from motionid.io.opensim import write_mot

    columns = {_sto_name(name): values for name, (values, _unit) in cols.items()}
    write_mot(columns, path, name=path.stem,
              comment=_describe(result) + "; angles deg, rates deg/s, moments N m")


def _mat(result: Mapping[str, Any], cols: dict[str, tuple[np.ndarray, str]], path: Path) -> None:
    from scipy.io import savemat

    data: dict[str, Any] = {name: values[:, None] for name, (values, _unit) in cols.items()}
    data["units"] = {name: unit for name, (_values, unit) in cols.items()}
    data["parameters"] = {k: float(v) for k, v in (result.get("parameters") or {}).items()}
    data["parameter_units"] = dict(result.get("parameter_units") or {})
    data["description"] = _describe(result) + " (SI units)"
    savemat(path, data, oned_as="column")
