"""Problem sizes that cannot fit in memory are refused before anything is built, naming the
setting, the estimate and the memory available."""

from pathlib import Path

import numpy as np
import pytest

import motionid.core.memory as memory
from motionid.cli import main
from motionid.controllers import make_controller
from motionid.core.bounds import resolve_bounds
from motionid.errors import MotionIdError
from motionid.standing.memory_estimate import check_grid, check_identification

DATA = Path(__file__).parent / "data"


@pytest.fixture
def csv(tmp_path):
    path = tmp_path / "in.csv"
    t = np.arange(200) / 100
    path.write_text("time,ankle_angle,hip_angle,platform_acceleration\n"
                    + "\n".join(f"{x},{0.01 * np.sin(x)},{0.02 * np.cos(3 * x)},{0.1 * np.cos(x)}"
                                for x in t))
    return path


def test_identify_refuses_a_node_rate_that_cannot_fit(tmp_path, capsys, csv):
    """--nodes-per-second 1e6 grew to 23 GB before the kernel killed it."""
    code = main(["identify", str(csv), "--nodes-per-second", "1e8", "--mass", "70", "--height",
                 "1.8", "--output", str(tmp_path / "r.json")])
    err = capsys.readouterr().err
    assert code == 2 and "nodes per second 1e+08" in err and "GiB are available" in err
    assert err.count("\n") == 1 and not (tmp_path / "r.json").exists()


def test_stability_refuses_a_grid_that_cannot_fit(tmp_path, capsys):
    """--points 200 tried to allocate 12 GiB."""
    result = tmp_path / "R.json"
    result.write_bytes((DATA / "result_v1_standing_pd.json").read_bytes())
    code = main(["stability", str(result), "--points", "200"])
    err = capsys.readouterr().err
    assert code == 2 and "points 200: 200^4" in err and "GiB of memory" in err


def test_the_estimate_scales_with_nodes_delays_and_parallel_starts(monkeypatch):
    monkeypatch.setattr(memory, "available_bytes", lambda: 2 * memory.GIB)
    pd = make_controller("pd")
    fpdtd = make_controller("fpdtd")
    up_pd, up_fpdtd = resolve_bounds(pd, None)[1], resolve_bounds(fpdtd, None)[1]
    # the defaults on the bundled 310 s record fit in 2 GiB, one start at a time
    check_identification(310.0, 50.0, 1, pd, up_pd, starts=10, workers=1)
    with pytest.raises(MotionIdError, match="nodes per second 800"):
        check_identification(10.0, 800.0, 1, fpdtd, up_fpdtd, starts=1, workers=1)  # 3.5 GB measured
    with pytest.raises(MotionIdError, match="in 10 start"):
        check_identification(310.0, 200.0, 1, pd, up_pd, starts=10, workers=10)
    check_grid(11, 4)
    with pytest.raises(MotionIdError, match="points 60"):
        check_grid(60, 4)
