"""Figures and tables. Nothing else in motionid imports matplotlib."""

from motionid.report.plots import plot_fit, plot_standing_gains

__all__ = ["plot_fit", "plot_standing_gains"]
