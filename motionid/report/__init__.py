"""Figures and tables. Nothing else in motionid imports matplotlib, and nothing here uses
pyplot: figures are :class:`matplotlib.figure.Figure` objects (:mod:`motionid.report.figure`),
so the user's backend is left as it is."""

from motionid.report.fit_figure import fit_figure, plot_fit
from motionid.report.gains_figure import gains_figure, plot_standing_gains

__all__ = ["fit_figure", "gains_figure", "plot_fit", "plot_standing_gains"]
