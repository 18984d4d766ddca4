"""Study tables and report on a hand-made store whose answers are known."""

import math
import re
import shutil
import subprocess

import numpy as np
import pandas as pd
import pytest

from motionid.study import write_report
from motionid.study.store import ResultStore
from motionid.study.summary import controller_table, gains_table, load, normalize, problem_table

PD_NAMES = ["kp_ankle", "kd_ankle", "kp_hip", "kd_hip", "ref_ankle", "ref_hip"]
PD_UNITS = ["N m/rad", "N m s/rad", "N m/rad", "N m s/rad", "rad", "rad"]


def test_normalization_to_70_kg_and_1_75_m():
    assert normalize(900.0, "N m/rad", 70.0, 1.75) == pytest.approx(900.0)
    # twice the mass x height: half the stiffness; damping also scales with sqrt(h_ref / h)
    assert normalize(900.0, "N m/rad", 140.0, 1.75) == pytest.approx(450.0)
    assert normalize(900.0, "N m/rad", 50.0, 2.45) == pytest.approx(900.0 * 70 * 1.75 / (50 * 2.45))
    assert normalize(30.0, "N m s/rad", 70.0, 1.96) == pytest.approx(
        30.0 * (1.75 / 1.96) * math.sqrt(1.75 / 1.96))
    assert normalize(0.01, "rad", 90.0, 1.9) == 0.01
    assert math.isnan(normalize(900.0, "N m/rad", None, 1.8))


def record(pid, start, objective, kp, status="Solve_Succeeded"):
    ok = status == "Solve_Succeeded"
    p = dict(zip(PD_NAMES, [kp, 20.0, 200.0, 10.0, 0.0, 0.0], strict=True))
    rms = math.sqrt(objective / 2) if ok else None
    return {"problem_id": pid, "problem_key": f"key-{pid}", "start": start, "seed": 0,
            "status": status, "success": ok, "message": "", "objective": objective if ok else None,
            "iterations": 10, "seconds": 1.5, "parameters": p, "initial_parameters": p,
            "rms": {"ankle": rms, "hip": rms}, "rms_total_deg": None}


@pytest.fixture
def store(tmp_path):
    """Participant 5 (70.56 kg, 1.79 m) and 7 (68.75 kg, 1.75 m), PD, 4 starts each."""
    st = ResultStore(tmp_path)
    problems = []
    for pid, part, mass, height in (("a", "5", 70.56, 1.79), ("b", "7", 68.75, 1.75)):
        description = {"nodes_per_second": 50.0, "scheme": "midpoint", "episodes": 1,
                       "recording": {"filter_hz": 6.0},
                       "solver": {"tol": 1e-8, "acceptable_tol": 1e-6, "max_iter": 1000,
                                  "max_wall_time": 3600.0, "linear_solver": "mumps"}}
        problems.append({"id": pid, "key": f"key-{pid}", "starts": 4, "description": description,
                         "labels": {"recording": pid, "participant": part, "trial": "1",
                                    "window": [0, 10], "controller": "PD", "episodes": 1,
                                    "noise_seed": 0, "mass": mass, "height": height,
                                    "motion_rms": {"ankle": 0.02, "hip": 0.04},
                                    "parameter_names": PD_NAMES, "parameter_units": PD_UNITS}})
    st.write_json("study.json", {"format": "motionid-study/1", "name": "known", "seed": 0,
                                 "problems": problems})
    # a: best 1e-4 (kp 900), 1.04e-4 agrees (kp 910), 2e-4 does not, one crashed
    for i, (obj, kp) in enumerate([(1.04e-4, 910.0), (1e-4, 900.0), (2e-4, 500.0)]):
        st.write(record("a", i, obj, kp))
    st.write(record("a", 3, None, 0.0, status="WorkerDied"))
    for i in range(4):
        st.write(record("b", i, 4e-4, 800.0))
    return tmp_path


def test_problem_table_best_start_agreement_spread_and_unexplained_motion(store):
    plan, recs = load(store)
    t = problem_table(plan, recs).set_index("problem")
    a = t.loc["a"]
    assert (a["best_start"], a["agreeing_starts"], a["succeeded"], a["failed"]) == (1, 2, 3, 1)
    assert a["best.kp_ankle"] == 900.0
    assert a["max_spread_percent"] == pytest.approx(100 * np.std([900, 910], ddof=1) / 905)
    assert a["rms_ankle_deg"] == pytest.approx(math.degrees(math.sqrt(0.5e-4)))
    assert a["unexplained_ankle_percent"] == pytest.approx(100 * math.sqrt(0.5e-4) / 0.02)
    # the root of the mean squared per-joint RMS (the objective of a walking start also holds
    # its regularization, so the total fit is not read from it)
    assert a["rms_total_deg"] == pytest.approx(math.degrees(math.sqrt(0.5e-4)))
    assert t.loc["b", "agreeing_starts"] == 4 and t.loc["b", "max_spread_percent"] == 0.0
    c = controller_table(problem_table(plan, recs)).iloc[0]
    assert (c["controller"], c["problems"], c["failed_starts"]) == ("PD", 2, 1)
    assert c["rms_total_deg_mean"] == pytest.approx(
        math.degrees((math.sqrt(0.5e-4) + math.sqrt(2e-4)) / 2))


def test_gains_table_normalizes_each_participant(store):
    plan, recs = load(store)
    g = gains_table(plan, recs).set_index(["problem", "parameter"])
    assert g.loc[("a", "kp_ankle"), "normalized"] == pytest.approx(900 * 70 * 1.75 / (70.56 * 1.79))
    assert g.loc[("b", "kd_hip"), "normalized"] == pytest.approx(10.0 * 70 / 68.75)
    assert g.loc[("a", "ref_hip"), "normalized"] == 0.0
    assert g.loc[("a", "kp_ankle"), "std"] == pytest.approx(np.std([900, 910], ddof=1))


def test_report_writes_tables_figures_and_one_self_contained_page(store):
    files = write_report(store)
    assert {"problems.csv", "controllers.csv", "gains.csv", "fit_rms.png", "gains_PD.png",
            "report.html"} <= set(files)
    page = files["report.html"].read_text()
    assert page.count("data:image/png;base64,") == 2
    assert not re.search(r'(src|href)="(?!data:)', page)  # nothing outside the page
    assert "WorkerDied" in page and "70 kg, 1.75 m" in page


def with_fits(store):
    """The fixture's records, the best of each problem with a fit (a sine and its model)."""
    st = ResultStore(store)
    t = np.linspace(0.0, 10.0, 201)
    for pid, start, offset in (("a", 1, 0.001), ("b", 0, 0.004)):
        rec, _ = st.read(pid, start)
        rec["fit"] = {"time": t.tolist(),
                      "measured": {j: (0.02 * np.sin(t)).tolist() for j in ("ankle", "hip")},
                      "model": {j: (0.02 * np.sin(t) + offset).tolist() for j in ("ankle", "hip")}}
        st.write(rec)
    return store


def test_report_has_methods_words_for_headers_and_normalized_gains(store):
    page = write_report(store)["report.html"].read_text()
    for text in ("Methods", "Collocation scheme", "<td>50 nodes/s</td>", "<td>6 Hz</td>",
                 "<td>1e-08 (1e-06)</td>", "Software (of this report", "Fit RMS, all joints [deg]",
                 "ankle unexplained motion [%]", "Agreeing starts", "kp_\u200bankle [N m/rad, normalized]",
                 "ref_\u200bhip [rad]", "Gains, normalized"):
        assert text in page, text
    assert "<th>rms_total_deg</th>" not in page and "<th>controller</th>" not in page
    assert "No traces" in page  # the hand-made records hold no fit


def test_report_draws_each_problems_best_fit_and_writes_a_tidy_table(store):
    files = write_report(with_fits(store))
    assert "fits_PD_1.png" in files
    assert files["report.html"].read_text().count("data:image/png;base64,") == 3
    tidy = pd.read_csv(files["tidy.csv"])
    assert len(tidy) == 2 * len(PD_NAMES)  # one row per problem x parameter
    row = tidy.set_index(["problem", "parameter"]).loc[("a", "kp_ankle")]
    assert (row["value"], row["unit"], row["window"]) == (900.0, "N m/rad", "0-10")
    assert row["normalized"] == pytest.approx(900 * 70 * 1.75 / (70.56 * 1.79))
    assert row["normalized_unit"] == "N m/rad (for 70 kg, 1.75 m)"
    assert row["rms_total_deg"] == pytest.approx(math.degrees(math.sqrt(0.5e-4)))


def _chromium():
    return next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)


def _page_width(browser, page, width):
    """The page's scroll width and the window's inner width in a headless browser [px]."""
    probe = page.with_name("probe.html")
    probe.write_text(page.read_text() + "<script>document.title = 'W' + "
                     "document.documentElement.scrollWidth + 'x' + window.innerWidth;</script>")
    run = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                          f"--window-size={width},900", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=120)
    found = re.search(r"<title>W(\d+)x(\d+)</title>", run.stdout)
    assert found, run.stderr[-2000:]
    return int(found[1]), int(found[2])


@pytest.mark.skipif(_chromium() is None, reason="no Chromium here (Debian: apt-get install chromium)")
def test_report_needs_no_horizontal_scrolling_at_1400_px_in_chromium(store, tmp_path):
    page = write_report(with_fits(store))["report.html"]
    browser = _chromium()
    scroll, inner = _page_width(browser, page, 1400)
    assert inner == 1400 and scroll <= inner
    narrow, inner = _page_width(browser, page, 700)
    assert narrow > inner  # the measurement sees a page that is too wide
    shot = tmp_path / "report.png"
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    "--window-size=1400,2400", f"--screenshot={shot}", page.as_uri()],
                   capture_output=True, timeout=120)
    assert shot.stat().st_size > 50_000
