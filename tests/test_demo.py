"""The demo runs end to end (quick variant) and writes what it promises."""

import json

from motionid.demo import run_demo


def test_quick_demo_writes_results_and_figures(tmp_path, capsys):
    results = run_demo(tmp_path, starts=2, workers=2, quick=True)
    assert set(results) == {"real_pd", "real_fpd", "synthetic_pd", "synthetic_fpd"}
    on_disk = json.loads((tmp_path / "results.json").read_text())
    assert on_disk["real_pd"]["status"] == "Solve_Succeeded"
    assert on_disk["synthetic_pd"]["error_percent"]["kp_ankle"] < 2.5
    for name in ("fit_real_pd.png", "fit_real_fpd.png", "gains.png", "fit_synthetic_pd.png"):
        assert (tmp_path / name).stat().st_size > 20_000
    out = capsys.readouterr().out
    assert "real_pd" in out and "eigenvalues at upright" in out
