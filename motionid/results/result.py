"""A result as a notebook works with it: a short ``repr``, tables and figures.

:class:`Result` wraps a result dictionary in the current layout
(:func:`~motionid.core.result_file.upgrade`); :func:`~motionid.results.load.load_result` makes
one from a file, a dictionary or an ``Identification``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from motionid.errors import MotionIdError


class Result:
    """One identification result, read-only.

    Parameters
    ----------
    data : dict
        The result dictionary (current layout).
    source : str
        Where it came from (a path, or ``"the given result"``), named in messages.
    kind : str
        ``"identification"`` or ``"study start"`` (one start's record: no trajectory).
    """

    def __init__(self, data: Mapping[str, Any], source: str = "the given result",
                 kind: str = "identification") -> None:
        self._data = dict(data)
        self.source = source
        self.kind = kind

    # ---- what it holds ---------------------------------------------------------------------
    @property
    def family(self) -> str:
        """``"standing"`` or ``"walking"``."""
        return str(self._data.get("family", "?"))

    @property
    def controller(self) -> str:
        """The identified law's name (``"pd"``, ``"fpd"``, ``"foot-placement"`` ...)."""
        return str(self._data.get("controller", "?"))

    @property
    def status(self) -> str:
        """The best start's solver status (``"AllStartsFailed"`` when none succeeded)."""
        return str(self._data.get("status", "?"))

    @property
    def parameters(self) -> dict[str, float]:
        """Best parameters by name (SI units); empty when no start succeeded."""
        return dict(self._data.get("parameters") or {})

    @property
    def units(self) -> dict[str, str]:
        """Unit of each parameter by name."""
        return dict(self._data.get("parameter_units") or {})

    @property
    def standard_errors(self) -> dict[str, float]:
        """Standard error of each parameter (SI units) where the result has them, else empty."""
        return dict(self._data.get("standard_errors") or {})

    @property
    def correlation(self) -> pd.DataFrame:
        """Correlation matrix of the parameters (names on both axes) where the result has it,
        else an empty table."""
        corr = self._data.get("correlation") or {}
        names = list(corr.get("names") or [])
        matrix = [[float("nan") if v is None else v for v in row]
                  for row in corr.get("matrix") or []]
        return pd.DataFrame(matrix, index=names, columns=names, dtype=float)

    @property
    def rms_deg(self) -> dict[str, float]:
        """RMS tracking error per tracked joint [deg]."""
        return dict(self._data.get("rms_deg") or {})

    def to_dict(self) -> dict[str, Any]:
        """The result dictionary (a copy of the top level)."""
        return dict(self._data)

    def __getitem__(self, key: str) -> Any:
        """An entry of the result dictionary, e.g. ``result["upright_eigenvalues"]``."""
        return self._data[key]

    def __repr__(self) -> str:
        d = self._data
        rms = d.get("rms_total_deg")
        joints = ", ".join(f"{j} {v:.3f}" for j, v in self.rms_deg.items())
        fit = f"RMS {rms:.3f} deg ({joints})" if rms is not None else "no fit"
        starts = d.get("starts") or []
        agree = (f", {d['agreeing_starts']}/{len(starts)} starts agree"
                 if "agreeing_starts" in d else "")
        what = "study start" if self.kind == "study start" else self.family
        return (f"<Result {what} {self.controller}: {self.status}, {fit}{agree}, "
                f"{len(self.parameters)} parameters; {self.source}>")

    # ---- tables ----------------------------------------------------------------------------
    def to_dataframe(self, what: str = "parameters") -> pd.DataFrame:
        """A table of the result.

        Parameters
        ----------
        what : {"parameters", "trajectory"}
            ``"parameters"`` (default): one row per parameter with value, unit, standard error
            (where the result has them), spread over agreeing starts and bounds
            (:func:`~motionid.results.tables.parameter_table`). ``"trajectory"``: one row per
            node with time, measured and model angles, rates, the law's torques and the input,
            units in ``attrs["units"]`` (:func:`~motionid.results.tables.trajectory_table`).

        Raises
        ------
        MotionIdError
            For another ``what``, or a trajectory the result does not have.
        """
        from motionid.results.tables import parameter_table, trajectory_table

        if what == "parameters":
            return parameter_table(self._data)
        if what == "trajectory":
            return trajectory_table(self._data, self.source)
        raise MotionIdError(f"to_dataframe: what={what!r}; use 'parameters' or 'trajectory'")

    # ---- figures ---------------------------------------------------------------------------
    def plot_fit(self, window: tuple[float, float] | None = None, detail: float | None = 10.0,
                 title: str | None = None):
        """Measured vs model angles over the fit, with RMS and variance explained per joint.

        Returns a :class:`matplotlib.figure.Figure` (the backend is left alone; a notebook
        shows it; ``fig.savefig("fit.png")`` writes it). Arguments as
        :func:`motionid.report.fit_figure.fit_figure`.
        """
        from motionid.report.fit_figure import fit_figure

        self._need_trajectory()
        return fit_figure(self._data, window=window, detail=detail, title=title)

    def plot_gains(self, truth: Mapping[str, float] | None = None,
                   source: Mapping[str, float] | None = None, title: str | None = None):
        """Identified stiffness and damping gains on separate panels, error bars from the
        standard errors where the result has them (else the spread over agreeing starts);
        ``truth`` and ``source`` (``{parameter: value}``) are drawn as markers.

        Returns a :class:`matplotlib.figure.Figure`.
        """
        from motionid.report.gains_figure import gains_figure

        if not self.parameters:
            raise MotionIdError(f"{self.source}: no parameters to plot (status {self.status})")
        label = f"{self.family} {self.controller}"
        return gains_figure({label: self._data}, truth={label: truth} if truth else None,
                            source={label: source} if source else None, title=title)

    # ---- files -----------------------------------------------------------------------------
    def export(self, path: str | Path) -> Path:
        """Write the fit as ``.csv``, OpenSim ``.sto`` or MATLAB ``.mat``
        (:func:`~motionid.results.export.export_fit`)."""
        from motionid.results.export import export_fit

        return export_fit(self._data, path, self.source)

    def _need_trajectory(self) -> None:
        if not self._data.get("trajectory"):
            raise MotionIdError(f"{self.source} has no trajectory ("
                                + ("a study start record" if self.kind == "study start"
                                   else "saved without trajectories") + "); nothing to plot")
