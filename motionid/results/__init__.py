"""Results for people: :func:`load_result` reads any result file into a :class:`Result` with a
short ``repr``, tables (:meth:`Result.to_dataframe`), figures that are
:class:`matplotlib.figure.Figure` objects (:meth:`Result.plot_fit`, :meth:`Result.plot_gains`)
and exports other tools read (:func:`~motionid.results.export.export_fit`: CSV, OpenSim
``.sto``, MATLAB ``.mat``)."""

from motionid.results.load import load_result
from motionid.results.result import Result

__all__ = ["Result", "load_result"]
