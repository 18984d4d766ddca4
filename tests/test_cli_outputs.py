"""Outputs are checked before any work: an input is never overwritten, a bad path is a one-line
error before the solve, and a result that cannot be written is kept and its place named."""

import errno
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from motionid.bundled import bundled_recording
from motionid.cli import main

DATA = Path(__file__).parent / "data"
LONG = "a" * 300


def run(args, capsys):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def csv(tmp_path):
    """A small standing recording CSV (2 s at 100 Hz)."""
    path = tmp_path / "in.csv"
    t = np.arange(200) / 100
    path.write_text("time,ankle_angle,hip_angle,platform_acceleration\n"
                    + "\n".join(f"{x},{0.01 * np.sin(x)},{0.02 * np.cos(3 * x)},{0.1 * np.cos(x)}"
                                for x in t))
    return path


@pytest.fixture
def result(tmp_path):
    path = tmp_path / "R.json"
    path.write_bytes((DATA / "result_v1_standing_pd.json").read_bytes())
    return path


def same_file_cases():
    return [
        (lambda c, r, tmp: ["identify", c, "--output", c], "is the input"),
        (lambda c, r, tmp: ["identify", c, "--output", "x.json", "--plot", c], "is the input"),
        (lambda c, r, tmp: ["stability", r, "--output", r], "is the input"),
        (lambda c, r, tmp: ["convert", c, "--to", c, "--window", "0.5", "1"], "is the input"),
        (lambda c, r, tmp: ["stability", r, "--output", tmp / "link.json"], "is the input"),
    ]


@pytest.mark.parametrize("make, needle", same_file_cases())
def test_an_output_equal_to_an_input_is_refused_and_the_input_kept(tmp_path, capsys, csv, result,
                                                                    make, needle):
    """These overwrote the input with exit 0; the last case is the same file by inode (a hard
    link), not by name."""
    (tmp_path / "link.json").hardlink_to(result)
    before = {p: digest(p) for p in (csv, result)}
    code, _, err = run(make(csv, result, tmp_path), capsys)
    assert code == 2 and needle in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert {p: digest(p) for p in (csv, result)} == before


@pytest.mark.parametrize("args, needle", [
    (["identify", "{csv}", "--output", "{tmp}"], "is a folder"),
    (["identify", "{csv}", "--output", "/proc/motionid-test.json"], "nothing can be written"),
    (["identify", "{csv}", "--output", "{tmp}/r.txt"], "must end in .json"),
    (["identify", "{csv}", "--output", "{tmp}/" + LONG + ".json"], "at most"),
    (["identify", "{csv}", "--output", "{csv}/r.json"], "is a file, not a folder"),
    (["identify", "{csv}", "--output", "{tmp}/r.json", "--plot", "{tmp}/r.json"], "must end in"),
    (["identify", "{csv}", "--output", "{tmp}/r.json", "--export", "{csv}"], "is the input"),
    (["identify", "{csv}", "--output", "{tmp}/r.json", "--export", "{tmp}"], "unknown"),
    (["simulate", "--output", "{tmp}"], "a recording is written as"),
    (["simulate", "--output", "{tmp}/sim.txt"], "a recording is written as"),
    (["convert", "{csv}", "--to", "{tmp}/" + LONG + ".csv"], "at most"),
    (["convert", "{csv}", "--to", "/proc/x.csv"], "nothing can be written"),
    (["inspect", "{csv}", "--plot", "{tmp}/look.txt"], "must end in .png"),
    (["demo", "--output", "{csv}"], "is a file; give a folder"),
    (["validate", "standing", "--output", "{csv}"], "is a file; give a folder"),
    (["validate", "walking", "--output", "{tmp}"], "is a folder"),
    (["validate", "impedance", "--output", "{tmp}/v.txt"], "must end in .json"),
    (["validate", "walking", "--output", "{tmp}/w.json", "--result", "{tmp}/w.json"],
     "name the same file"),
    (["stability", "{result}", "--plot", "{tmp}/s.json"], "must end in .png"),
    (["study", "status", "{csv}"], "is a file"),
    (["study", "report", "{csv}"], "is a file"),
    (["study", "report", "{tmp}", "--to", "{csv}"], "is a file; give a folder"),
])
def test_bad_outputs_are_refused_before_any_work(tmp_path, capsys, monkeypatch, csv, result,
                                                 args, needle):
    """Each of these was found only after the solve (or not at all) and ended in a traceback;
    now nothing is read or solved: the solvers are replaced by a failure."""
    import importlib

    def no_solve(*a, **k):
        raise AssertionError("solved before the outputs were checked")

    monkeypatch.setattr(importlib.import_module("motionid.identify"), "identify", no_solve)
    args = [a.format(csv=csv, tmp=tmp_path, result=result) for a in args]
    code, _, err = run(args, capsys)
    assert code == 2, err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_result_that_cannot_be_written_after_the_solve_is_kept_and_its_place_named(
        tmp_path, capsys, monkeypatch):
    """A full disk after an hour's solve used to lose the result with a traceback."""
    import motionid.core.identification

    def full_disk(data, path):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(motionid.core.identification, "write_json", full_disk)
    folder = str(bundled_recording().meta["source"])
    code, _, err = run(["identify", folder, "--window", "170", "172", "--starts", "1",
                        "--workers", "1", "--progress-every", "0",
                        "--output", tmp_path / "r.json"], capsys)
    assert code == 2 and "No space left on device" in err and "Traceback" not in err
    kept = Path(err.rsplit("kept in ", 1)[1].strip())
    try:
        assert json.loads(kept.read_text())["parameters"]["kp_ankle"] > 0
    finally:
        kept.unlink()


def test_the_figure_of_a_run_whose_starts_all_failed_is_skipped_not_a_crash(tmp_path, capsys):
    folder = str(bundled_recording().meta["source"])
    out, fig = tmp_path / "r.json", tmp_path / "fit.png"
    code, _, err = run(["identify", folder, "--window", "170", "172", "--starts", "1",
                        "--workers", "1", "--max-iter", "1", "--progress-every", "0",
                        "--output", out, "--plot", fig], capsys)
    assert code == 1 and "Traceback" not in err
    assert "every start failed" in err and not fig.exists()
    assert json.loads(out.read_text())["parameters"] is None


@pytest.mark.parametrize(("flags", "every"), [([], 30.0), (["--progress-every", "5"], 5.0),
                                             (["--progress-every", "0"], None),
                                             (["-q"], None)])
def test_validate_walking_prints_progress_every_30_s_by_default(tmp_path, capsys, monkeypatch,
                                                                 flags, every):
    """Generation, initialization and every start get the progress interval; a line says what
    runs before the generation begins (none with -q)."""
    import motionid.walking.validation as wv

    seen = {}

    def fake_validation(*args, progress_every=None):
        seen["every"] = progress_every
        return {"true": {"p1": 1.0}, "identified": {"p1": 1.1}, "r2": 0.9}, {"full": 1}, None

    monkeypatch.setattr(wv, "run_validation", fake_validation)
    code, out, _ = run(["validate", "walking", "--starts", "1", "--duration", "4", *flags,
                        "--output", tmp_path / "w.json"], capsys)
    assert code == 0 and seen["every"] == every
    assert ("walking: generating 4 s at 1.2 m/s" in out) == ("-q" not in flags)


def test_validate_walking_keeps_its_results_when_the_output_place_vanished(tmp_path, capsys,
                                                                           monkeypatch):
    import motionid.walking.validation as wv

    sub = tmp_path / "sub"
    sub.mkdir()

    def fake_validation(*args, **kwargs):
        sub.rmdir()
        sub.write_text("a file now stands where the folder was")
        return {"true": {"p1": 1.0}, "identified": {"p1": 1.1}, "r2": 0.9}, {"full": 1}, None

    monkeypatch.setattr(wv, "run_validation", fake_validation)
    code, _, err = run(["validate", "walking", "--starts", "1", "-q", "--output",
                        sub / "w.json", "--result", tmp_path / "full.json"], capsys)
    assert code == 2 and "the validation record is kept in" in err and "Traceback" not in err
    kept = Path(err.rsplit("kept in ", 1)[1].strip())
    try:
        assert json.loads(kept.read_text())["r2"] == 0.9
    finally:
        kept.unlink()
    assert json.loads((tmp_path / "full.json").read_text()) == {"full": 1}
