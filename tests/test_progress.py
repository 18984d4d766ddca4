"""The progress lines of multi-start runs (motionid.progress)."""

import numpy as np

from motionid.core.solution import Solution
from motionid.progress import start_printer


def solution(status, success, rms, objective):
    return Solution(status=status, success=success, message="wall-time limit reached",
                    iterations=645, seconds=2420.6, objective=objective, parameters={},
                    initial_parameters={}, time=np.zeros(2), states=np.zeros((1, 2, 4)),
                    rms=rms, seed=-1)


def test_an_unconverged_start_shows_its_last_iterates_fit_and_a_crashed_one_does_not(capsys):
    show = start_printer("nntd")
    a, h = np.radians(0.317), np.radians(0.526)
    show(1, 3, solution("Maximum_WallTime_Exceeded", False, {"ankle": a, "hip": h}, np.inf))
    show(2, 3, solution("Exception", False, {"ankle": np.nan, "hip": np.nan}, np.inf))
    show(3, 3, solution("Solve_Succeeded", True, {"ankle": a, "hip": h}, (a * a + h * h) / 2))
    lines = capsys.readouterr().err.splitlines()
    total = np.sqrt((0.317**2 + 0.526**2) / 2)
    assert f"wall-time limit reached (last iterate RMS {total:.3f} deg); ETA" in lines[0]
    assert "last iterate" not in lines[1] and "(ok 0, failed 2)" in lines[1]
    assert f"RMS {total:.3f} deg" in lines[2] and "(ok 1, failed 2)" in lines[2]
