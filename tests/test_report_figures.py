"""What the figures say: the stability figure's colour bars and 3-SD criterion, the fit
figure's window, read from the Figure objects (no pyplot)."""

import numpy as np
import pytest

from motionid.controllers import make_controller
from motionid.plants import SegmentParameters, StandingPlant
from motionid.report.stability_plots import plot_stability, stability_figure
from motionid.standing.practical_stability import (
    STD_FACTOR,
    data_ranges,
    evaluate_stability,
    held_out_window,
)
from motionid.standing.simulate import synthetic_recording
from motionid.standing.validation import TRUE_FPDTD


@pytest.fixture(scope="module")
def reports():
    plant = StandingPlant(SegmentParameters.from_winter(height=1.79, mass=70.56))
    ctrl = make_controller("fpdtd")
    rec = synthetic_recording(plant, ctrl, TRUE_FPDTD, duration=30.0, seed=5,
                              process_noise=0.05, sensor_noise=0.0)
    held = held_out_window(rec, (0.0, 15.0), 15.0)
    ranges = data_ranges(rec.window(0, 15), plant.coordinate_names)
    weak = {**TRUE_FPDTD, "kpass_ankle": 0.0, "kp_ankle_ankle": 100.0}
    return [evaluate_stability(plant, ctrl, p, ranges=ranges, held_out=held, points=3,
                               duration=15.0) for p in (TRUE_FPDTD, weak)]


def test_stability_figure_explains_its_colour_bars_and_draws_the_criterion(reports, tmp_path):
    good, weak = reports
    fig = stability_figure(good)
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 2
    assert all("% of the 9 start rates" in ax.get_ylabel() for ax in bars)  # 3 x 3 rates
    crit = next(ax for ax in fig.axes if "RMS error" in ax.get_xlabel())
    box = next(line for line in crit.get_lines() if "SD of the held-out data" in line.get_label())
    lim = np.degrees(good.threshold)
    assert box.get_xdata()[1] == pytest.approx(lim[0]) and box.get_ydata()[0] == pytest.approx(lim[1])
    assert np.degrees(good.threshold) == pytest.approx(
        STD_FACTOR * np.degrees(good.examples["reference"].std(axis=0)))
    assert "fell" not in crit.get_title()
    # a weak law: its fallen simulations are said to be drawn at the edge
    assert "fell" in [ax for ax in stability_figure(weak).axes
                      if "RMS error" in ax.get_xlabel()][0].get_title()
    assert plot_stability(weak, tmp_path / "s.png").stat().st_size > 20_000
