"""Tests of the readers: plain CSV recordings, the excerpt folder layout and numeric tables."""

from __future__ import annotations

import math
import shutil
import tempfile
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motionid.errors import MotionIdError
from motionid.io import read_csv, read_excerpt, read_recording, write_csv
from motionid.io.excerpt import is_excerpt_folder
from motionid.io.text_table import read_numeric_table
from motionid.plants.anthropometry import SegmentParameters
from motionid.recording import Recording

HEADER = "time,ankle_angle,hip_angle,platform_acceleration"
GOOD_ROWS = ["0.00,0.01,-0.02,0.10", "0.01,0.02,-0.01,0.20", "0.02,0.03,0.00,0.30",
             "0.03,0.04,0.01,0.40"]
DEG = math.pi / 180.0
BUNDLED = Path(str(resources.files("motionid").joinpath("data/wang2020_p5_t3")))


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def csv_text(header: str = HEADER, rows: list[str] | None = None) -> str:
    rows = GOOD_ROWS if rows is None else rows
    return "\n".join([header, *rows]) + "\n"


def error_of(fn, *args, **kwargs) -> str:
    with pytest.raises(MotionIdError) as info:
        fn(*args, **kwargs)
    return str(info.value)


# ==== CSV: valid files =========================================================================
def _random_recording(n: int = 57, with_optional: bool = True) -> Recording:
    rng = np.random.default_rng(1234)
    t = 3.0 + 0.01 * np.arange(n) + rng.uniform(0, 1e-3, n)  # increasing, not uniform
    return Recording(
        time=t,
        angles={"ankle": rng.uniform(-0.3, 0.3, n), "hip": rng.uniform(-1.0, 1.0, n)},
        platform_acceleration=rng.normal(0.0, 2.0, n),
        platform_velocity=rng.normal(0.0, 0.2, n) if with_optional else None,
        rates=({"ankle": rng.normal(0, 1, n), "hip": rng.normal(0, 3, n)}
               if with_optional else None),
    )


@pytest.mark.parametrize("with_optional", [True, False])
def test_csv_round_trip(tmp_path, with_optional):
    rec = _random_recording(with_optional=with_optional)
    path = write_csv(rec, tmp_path / "rec.csv", comment="first line\nsecond line")
    text = path.read_text()
    assert "# first line\n# second line\n" in text
    back = read_csv(path)
    assert back.time.shape == rec.time.shape
    np.testing.assert_allclose(back.time, rec.time, rtol=1e-9, atol=0)
    for j in ("ankle", "hip"):
        np.testing.assert_allclose(back.angles[j], rec.angles[j], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(back.platform_acceleration, rec.platform_acceleration,
                               rtol=1e-9, atol=1e-12)
    if with_optional:
        np.testing.assert_allclose(back.platform_velocity, rec.platform_velocity,
                                   rtol=1e-9, atol=1e-12)
        for j in ("ankle", "hip"):
            np.testing.assert_allclose(back.rates[j], rec.rates[j], rtol=1e-9, atol=1e-12)
    else:
        assert back.platform_velocity is None
        assert back.rates is None
    assert back.meta["source"] == str(path)
    assert back.joints == ("ankle", "hip")


def test_csv_simple_values_exact(tmp_path):
    rec = read_csv(write(tmp_path / "a.csv", "# comment\n" + csv_text()))
    np.testing.assert_array_equal(rec.time, [0.0, 0.01, 0.02, 0.03])
    np.testing.assert_array_equal(rec.angles["ankle"], [0.01, 0.02, 0.03, 0.04])
    np.testing.assert_array_equal(rec.angles["hip"], [-0.02, -0.01, 0.0, 0.01])
    np.testing.assert_array_equal(rec.platform_acceleration, [0.1, 0.2, 0.3, 0.4])
    assert rec.platform_velocity is None and rec.rates is None


def test_csv_spaces_after_commas_and_column_order(tmp_path):
    text = ("platform_acceleration, hip_angle, time, ankle_angle\n"
            "1.0, 0.5, 0.0, 0.25\n2.0, 0.6, 0.1, 0.35\n3.0, 0.7, 0.2, 0.45\n")
    rec = read_csv(write(tmp_path / "b.csv", text))
    np.testing.assert_allclose(rec.time, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(rec.angles["ankle"], [0.25, 0.35, 0.45])
    np.testing.assert_allclose(rec.angles["hip"], [0.5, 0.6, 0.7])
    np.testing.assert_allclose(rec.platform_acceleration, [1.0, 2.0, 3.0])


def test_csv_degree_columns_are_converted_to_radians(tmp_path):
    text = ("time,ankle_angle_deg,hip_angle_deg,platform_acceleration,ankle_rate_deg,hip_rate_deg\n"
            "0,10,-30,0,90,-180\n0.1,20,45,0,45,360\n0.2,-5,60,0,0,1\n")
    rec = read_csv(write(tmp_path / "deg.csv", text))
    np.testing.assert_allclose(rec.angles["ankle"], np.array([10, 20, -5]) * DEG, rtol=1e-15)
    np.testing.assert_allclose(rec.angles["hip"], np.array([-30, 45, 60]) * DEG, rtol=1e-15)
    np.testing.assert_allclose(rec.rates["ankle"], np.array([90, 45, 0]) * DEG, rtol=1e-15)
    np.testing.assert_allclose(rec.rates["hip"], np.array([-180, 360, 1]) * DEG, rtol=1e-15)
    assert rec.angles["hip"][1] == pytest.approx(math.pi / 4, rel=1e-15)


def test_csv_degrees_and_radians_of_same_angle_is_error(tmp_path):
    path = write(tmp_path / "both.csv", csv_text(HEADER + ",ankle_angle_deg",
                                                 [r + ",1" for r in GOOD_ROWS]))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "'ankle_angle'" in msg and "'ankle_angle_deg'" in msg


# ==== CSV: errors ==============================================================================
def test_csv_missing_column(tmp_path):
    path = write(tmp_path / "m.csv", csv_text("time,ankle_angle,platform_acceleration",
                                              ["0,0,0", "1,0,0", "2,0,0"]))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "missing column(s) ['hip_angle']" in msg


def test_csv_duplicated_column(tmp_path):
    path = write(tmp_path / "d.csv", csv_text(HEADER + ",hip_angle",
                                              [r + ",0.5" for r in GOOD_ROWS]))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "duplicated" in msg and "hip_angle" in msg


def test_csv_non_numeric_cell_names_row_column_and_value(tmp_path):
    rows = list(GOOD_ROWS)
    rows[2] = "0.02,abc,0.00,0.30"
    path = write(tmp_path / "n.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "data row 3" in msg
    assert "'ankle_angle'" in msg
    assert "'abc'" in msg


def test_csv_non_numeric_time_cell(tmp_path):
    rows = list(GOOD_ROWS)
    rows[1] = "0.01s,0.02,-0.01,0.20"
    path = write(tmp_path / "t.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert "data row 2" in msg and "'time'" in msg and "'0.01s'" in msg


@pytest.mark.parametrize("cell", ["nan", "NaN", ""])
def test_csv_nan_or_empty_cell(tmp_path, cell):
    rows = list(GOOD_ROWS)
    rows[1] = f"0.01,0.02,{cell},0.20"
    path = write(tmp_path / "nan.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "data row 2" in msg and "'hip_angle'" in msg
    assert "not a number" in msg


def test_csv_infinite_cell(tmp_path):
    rows = list(GOOD_ROWS)
    rows[3] = "0.03,0.04,0.01,inf"
    path = write(tmp_path / "inf.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "'platform_acceleration'" in msg and "non-finite" in msg and "sample 3" in msg


def test_csv_empty_file(tmp_path):
    path = write(tmp_path / "empty.csv", "")
    msg = error_of(read_csv, path)
    assert str(path) in msg and "empty" in msg


def test_csv_comment_only_file(tmp_path):
    path = write(tmp_path / "comments.csv", "# nothing\n# here\n")
    msg = error_of(read_csv, path)
    assert str(path) in msg and "empty" in msg


def test_csv_header_only(tmp_path):
    path = write(tmp_path / "header.csv", HEADER + "\n")
    msg = error_of(read_csv, path)
    assert str(path) in msg and "no data rows" in msg


def test_csv_binary_garbage(tmp_path):
    path = tmp_path / "garbage.csv"
    path.write_bytes(bytes(range(256)) * 4)
    msg = error_of(read_csv, path)
    assert str(path) in msg and "binary" in msg


def test_csv_undecodable_bytes(tmp_path):
    path = tmp_path / "latin.csv"
    path.write_bytes(b"\xff\xfe\x80time\n\x81\x82\n")  # a UTF-16 mark, then not UTF-16
    msg = error_of(read_csv, path)
    assert str(path) in msg and "looks like UTF-16-LE text but byte 10 is not valid" in msg


def test_csv_unterminated_quote(tmp_path):
    path = write(tmp_path / "quote.csv", HEADER + '\n"0,1,2,3\n')
    msg = error_of(read_csv, path)
    assert str(path) in msg and "cannot parse" in msg


def test_csv_non_increasing_time(tmp_path):
    rows = ["0.0,0,0,0", "0.2,0,0,0", "0.1,0,0,0", "0.3,0,0,0"]
    path = write(tmp_path / "back.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "strictly increasing" in msg
    assert "sample 2 has t = 0.1 s after t = 0.2 s" in msg


def test_csv_repeated_time_stamp(tmp_path):
    rows = ["0.0,0,0,0", "0.1,0,0,0", "0.1,0,0,0", "0.2,0,0,0"]
    path = write(tmp_path / "rep.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert "sample 2 has t = 0.1 s after t = 0.1 s" in msg


@pytest.mark.parametrize("column, index", [("ankle_angle", 1), ("hip_angle", 2)])
def test_csv_degrees_in_radian_column(tmp_path, column, index):
    rows = []
    for k, a in enumerate([5.0, 30.0, -12.0]):
        cells = [f"{0.1 * k}", "0.01", "0.02", "0"]
        cells[index] = str(a)
        rows.append(",".join(cells))
    path = write(tmp_path / "deg_in_rad.csv", csv_text(rows=rows))
    msg = error_of(read_csv, path)
    assert str(path) in msg
    assert f"'{column}'" in msg and "radians" in msg and "30" in msg


def test_csv_too_few_samples(tmp_path):
    path = write(tmp_path / "two.csv", csv_text(rows=GOOD_ROWS[:2]))
    msg = error_of(read_csv, path)
    assert str(path) in msg and "2 samples" in msg


def test_csv_missing_file(tmp_path):
    path = tmp_path / "nope.csv"
    msg = error_of(read_csv, path)
    assert str(path) in msg and "does not exist" in msg


def test_read_recording_missing_path(tmp_path):
    msg = error_of(read_recording, tmp_path / "nope.csv")
    assert str(tmp_path / "nope.csv") in msg
    msg = error_of(read_recording, tmp_path / "nothing_here")
    assert str(tmp_path / "nothing_here") in msg and "no such file or folder" in msg


def test_read_recording_dispatches_csv(tmp_path):
    path = write(tmp_path / "r.csv", csv_text())
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.time, [0.0, 0.01, 0.02, 0.03])


def test_csv_non_numeric_cell_in_degree_column(tmp_path):
    text = ("time,ankle_angle_deg,hip_angle,platform_acceleration\n"
            "0,1,0,0\n0.1,abc,0,0\n0.2,1,0,0\n")
    path = write(tmp_path / "degbad.csv", text)
    msg = error_of(read_csv, path)
    assert "data row 2" in msg and "ankle_angle" in msg and "'abc'" in msg


def test_csv_row_longer_than_header_is_error(tmp_path):
    rows = [f"{k},{0.5 * k},0.1,0.2,0.3" for k in range(4)]  # 5 fields, 4 header names
    path = write(tmp_path / "long.csv", csv_text(rows=rows))
    error_of(read_csv, path)


# ==== excerpt folder ===========================================================================
@pytest.fixture(scope="module")
def bundled_tables():
    joints = np.loadtxt(BUNDLED / "JointsGFL0003.txt")
    sway = np.loadtxt(BUNDLED / "SwayL0003.txt")
    para = np.loadtxt(BUNDLED / "Para_Winter_Subj05.txt")
    return joints, sway, para


@pytest.fixture(scope="module")
def bundled_recording():
    return read_excerpt(BUNDLED)


def test_bundled_excerpt_basic_facts(bundled_recording):
    rec = bundled_recording
    assert rec.duration == pytest.approx(310.0, abs=1e-9)
    assert rec.rate_hz == pytest.approx(50.0, rel=1e-9)
    assert rec.time.size == 15501
    assert rec.time[0] == 0.0
    assert rec.joints == ("ankle", "hip")
    assert rec.meta["joints_file"] == "JointsGFL0003.txt"
    assert rec.meta["sway_file"] == "SwayL0003.txt"


def test_bundled_excerpt_columns(bundled_recording, bundled_tables):
    rec = bundled_recording
    joints, sway, _ = bundled_tables
    np.testing.assert_array_equal(rec.time, joints[:, 0])
    np.testing.assert_array_equal(rec.platform_acceleration, -sway[:, 3])
    np.testing.assert_array_equal(rec.platform_velocity, -sway[:, 2])
    np.testing.assert_allclose(rec.angles["ankle"], joints[:, 1] * DEG, rtol=1e-14, atol=0)
    np.testing.assert_allclose(rec.angles["hip"], joints[:, 2] * DEG, rtol=1e-14, atol=0)
    np.testing.assert_allclose(rec.rates["ankle"], joints[:, 3] * DEG, rtol=1e-14, atol=0)
    np.testing.assert_allclose(rec.rates["hip"], joints[:, 4] * DEG, rtol=1e-14, atol=0)
    # a spot value from the file's second row: ankle -0.220815871554 deg
    assert rec.angles["ankle"][1] == pytest.approx(-0.220815871554 * math.pi / 180, rel=1e-12)
    assert rec.platform_acceleration[1] == pytest.approx(-0.0135616685819, rel=1e-12)


def test_bundled_excerpt_segments(bundled_recording, bundled_tables):
    _, _, para = bundled_tables
    seg = bundled_recording.meta["segments"]
    assert list(seg) == list(SegmentParameters.names())
    np.testing.assert_allclose([seg[n] for n in SegmentParameters.names()], para, rtol=1e-15)
    assert seg["l_leg"] == pytest.approx(0.8435298, rel=1e-12)
    assert seg["i_trunk"] == pytest.approx(3.291940, rel=1e-12)


def test_read_recording_on_bundled_folder(bundled_recording):
    assert is_excerpt_folder(BUNDLED)
    rec = read_recording(BUNDLED)
    np.testing.assert_array_equal(rec.time, bundled_recording.time)
    np.testing.assert_array_equal(rec.platform_acceleration,
                                  bundled_recording.platform_acceleration)
    assert rec.meta["segments"] == bundled_recording.meta["segments"]


def _lines(name: str, n: int) -> list[str]:
    with open(BUNDLED / name) as fh:
        return [next(fh).rstrip("\n") for _ in range(n)]


@pytest.fixture
def small_excerpt(tmp_path):
    """A 100-row copy of the bundled excerpt (fast to read, easy to damage)."""
    folder = tmp_path / "excerpt"
    folder.mkdir()
    (folder / "JointsGFL0003.txt").write_text("\n".join(_lines("JointsGFL0003.txt", 100)) + "\n")
    (folder / "SwayL0003.txt").write_text("\n".join(_lines("SwayL0003.txt", 100)) + "\n")
    shutil.copy(BUNDLED / "Para_Winter_Subj05.txt", folder)
    return folder


def test_small_excerpt_reads(small_excerpt):
    rec = read_excerpt(small_excerpt)
    assert rec.time.size == 100
    assert rec.duration == pytest.approx(1.98, abs=1e-12)


def test_excerpt_without_para_file_has_no_segments(small_excerpt):
    (small_excerpt / "Para_Winter_Subj05.txt").unlink()
    rec = read_excerpt(small_excerpt)
    assert "segments" not in rec.meta


def test_excerpt_missing_sway_file(tmp_path):
    folder = tmp_path / "nosway"
    shutil.copytree(BUNDLED, folder)
    (folder / "SwayL0003.txt").unlink()
    for fn in (read_excerpt, read_recording):
        msg = error_of(fn, folder)
        assert str(folder) in msg
        assert "Sway" in msg and "JointsGFL0003.txt" in msg


def test_folder_without_joints_file(tmp_path):
    folder = tmp_path / "empty_folder"
    folder.mkdir()
    (folder / "SwayL0003.txt").write_text("0 0 0 0\n")
    assert not is_excerpt_folder(folder)
    msg = error_of(read_recording, folder)
    assert str(folder) in msg and "JointsGF" in msg
    msg = error_of(read_excerpt, folder)
    assert str(folder) in msg


def test_excerpt_not_a_folder(tmp_path):
    msg = error_of(read_excerpt, tmp_path / "missing")
    assert str(tmp_path / "missing") in msg and "not a folder" in msg


def test_excerpt_bad_rate_option(small_excerpt):
    msg = error_of(read_excerpt, small_excerpt, rate="25")
    assert "'25'" in msg


def test_excerpt_rate_100_requested_but_absent(small_excerpt):
    msg = error_of(read_excerpt, small_excerpt, rate="100")
    assert str(small_excerpt) in msg


def test_excerpt_two_matching_files(small_excerpt):
    shutil.copy(small_excerpt / "SwayL0003.txt", small_excerpt / "SwayL0004.txt")
    msg = error_of(read_excerpt, small_excerpt)
    assert "SwayL0003.txt" in msg and "SwayL0004.txt" in msg and "several" in msg


def _replace_line(path: Path, lineno: int, new: str) -> None:
    lines = path.read_text().splitlines()
    lines[lineno - 1] = new
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("lineno", [37, 100])
def test_excerpt_truncated_joints_row(small_excerpt, lineno):
    path = small_excerpt / "JointsGFL0003.txt"
    first = path.read_text().splitlines()[lineno - 1].split()
    _replace_line(path, lineno, " ".join(first[:3]))
    msg = error_of(read_excerpt, small_excerpt)
    assert str(path) in msg
    assert f"line {lineno}:" in msg
    assert "expected 5 columns, found 3" in msg


def test_excerpt_line_numbers_count_comments_and_blanks(small_excerpt):
    path = small_excerpt / "JointsGFL0003.txt"
    lines = path.read_text().splitlines()
    lines[5] = "0.1 0.2 0.3"  # file line 6
    path.write_text("# header comment\n\n" + "\n".join(lines) + "\n")  # now file line 8
    msg = error_of(read_excerpt, small_excerpt)
    assert "line 8:" in msg


def test_excerpt_mismatched_row_counts(small_excerpt):
    sway = small_excerpt / "SwayL0003.txt"
    sway.write_text("\n".join(sway.read_text().splitlines()[:99]) + "\n")
    msg = error_of(read_excerpt, small_excerpt)
    assert "JointsGFL0003.txt (100 rows)" in msg
    assert "SwayL0003.txt (99 rows)" in msg


def test_excerpt_mismatched_time_stamps(small_excerpt):
    sway = small_excerpt / "SwayL0003.txt"
    rows = [line.split() for line in sway.read_text().splitlines()]
    for r in rows:
        r[0] = repr(float(r[0]) + 0.01)
    sway.write_text("\n".join(" ".join(r) for r in rows) + "\n")
    msg = error_of(read_excerpt, small_excerpt)
    assert "do not share the same time stamps" in msg


def test_excerpt_non_numeric_token(small_excerpt):
    path = small_excerpt / "SwayL0003.txt"
    cells = path.read_text().splitlines()[11].split()
    cells[2] = "x1.3"
    _replace_line(path, 12, " ".join(cells))
    msg = error_of(read_excerpt, small_excerpt)
    assert str(path) in msg
    assert "line 12:" in msg and "'x1.3'" in msg


def test_excerpt_bad_para_file(small_excerpt):
    para = small_excerpt / "Para_Winter_Subj05.txt"
    para.write_text("0.84 0.47 0.33 22.7 48.4 1.7\n")
    msg = error_of(read_excerpt, small_excerpt)
    assert str(para) in msg and "found 6 values" in msg


@pytest.mark.parametrize("line", ["0.04 nan 0.70 0.49 -0.56", "0.02 -0.2 0.70 0.49 -0.56"])
def test_excerpt_validation_errors_name_the_file(small_excerpt, line):
    path = small_excerpt / "JointsGFL0003.txt"
    _replace_line(path, 3, line)
    if line.startswith("0.02"):
        _replace_line(small_excerpt / "SwayL0003.txt", 3, "0.02 0 0 0")
    msg = error_of(read_excerpt, small_excerpt)
    assert "JointsGFL0003.txt" in msg


# ==== read_numeric_table =======================================================================
def test_numeric_table_whitespace_and_comma(tmp_path):
    arr = read_numeric_table(write(tmp_path / "t.txt", "# c\n1 2.5  3\n\n\t4 5 -6e-1\n"))
    np.testing.assert_array_equal(arr, [[1, 2.5, 3], [4, 5, -0.6]])
    arr = read_numeric_table(write(tmp_path / "c.txt", "1, 2\n3 ,4\n"), delimiter=",")
    np.testing.assert_array_equal(arr, [[1, 2], [3, 4]])


def test_numeric_table_errors(tmp_path):
    path = write(tmp_path / "w.txt", "1 2 3\n4 5\n")
    msg = error_of(read_numeric_table, path)
    assert str(path) in msg and "line 2:" in msg and "expected 3 columns, found 2" in msg
    msg = error_of(read_numeric_table, write(tmp_path / "n.txt", "1 2\n"), n_columns=3)
    assert "line 1:" in msg and "expected 3 columns, found 2" in msg
    msg = error_of(read_numeric_table, write(tmp_path / "e.txt", "# only comments\n\n"))
    assert "no data rows" in msg
    msg = error_of(read_numeric_table, tmp_path / "absent.txt")
    assert "does not exist" in msg
    p = tmp_path / "b.txt"
    p.write_bytes(b"1 2\x00 3\n")
    msg = error_of(read_numeric_table, p)
    assert "binary" in msg


def test_numeric_table_line_number_with_form_feed(tmp_path):
    path = write(tmp_path / "ff.txt", "1 2\n\x0c3 4\nx 5\n")  # 'x' is on file line 3
    msg = error_of(read_numeric_table, path)
    assert "line 3:" in msg


# ==== property-based ===========================================================================
FUZZ = settings(max_examples=200, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

COLUMN_NAMES = ["time", "ankle_angle", "hip_angle", "platform_acceleration",
                "platform_velocity", "ankle_rate", "hip_rate", "x", "", "time "]
TOKENS = ["0", "1", "-1", "0.5", "1e3", "30", "nan", "inf", "-inf", "abc", "", " 2", '"',
          "#", "0.1", "0.2", "1e-300", "1e400"]


@st.composite
def csv_like(draw) -> bytes:
    cols = draw(st.lists(st.sampled_from(COLUMN_NAMES), min_size=1, max_size=7))
    rows = draw(st.lists(st.lists(st.sampled_from(TOKENS), max_size=8), max_size=6))
    sep = draw(st.sampled_from([",", ", ", ";", "\t", " "]))
    return (sep.join(cols) + "\n" + "".join(sep.join(r) + "\n" for r in rows)).encode()


ANY_BYTES = st.one_of(
    st.binary(max_size=400),
    st.text(max_size=400).map(lambda s: s.encode("utf-8")),
)


def _parse_or_motionid_error(data: bytes, reader, suffix: str):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"fuzz{suffix}"
        path.write_bytes(data)
        try:
            return reader(path)
        except MotionIdError as exc:
            assert str(path) in str(exc)
            return None


@FUZZ
@given(ANY_BYTES)
def test_csv_random_bytes_parse_or_motionid_error(data):
    rec = _parse_or_motionid_error(data, read_csv, ".csv")
    if rec is not None:
        assert isinstance(rec, Recording)
        assert rec.time.size >= 3 and np.all(np.diff(rec.time) > 0)


@FUZZ
@given(csv_like())
def test_csv_like_text_parse_or_motionid_error(data):
    rec = _parse_or_motionid_error(data, read_csv, ".csv")
    if rec is not None:
        assert isinstance(rec, Recording)
        assert np.all(np.isfinite(rec.platform_acceleration))
        assert all(np.max(np.abs(v)) <= 2 * np.pi for v in rec.angles.values())


@FUZZ
@given(ANY_BYTES)
def test_numeric_table_random_bytes_parse_or_motionid_error(data):
    arr = _parse_or_motionid_error(data, read_numeric_table, ".txt")
    if arr is not None:
        assert arr.ndim == 2 and arr.shape[0] >= 1 and arr.dtype == float


@FUZZ
@given(st.lists(st.lists(st.sampled_from(TOKENS + ["#x", "\t", "1,2"]), max_size=6),
                max_size=8),
       st.sampled_from([None, 2, 5]))
def test_numeric_table_token_rows_parse_or_motionid_error(rows, n_columns):
    data = "".join(" ".join(r) + "\n" for r in rows).encode()
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "t.txt"
        path.write_bytes(data)
        try:
            arr = read_numeric_table(path, n_columns=n_columns)
        except MotionIdError:
            return
    assert arr.ndim == 2 and arr.shape[0] >= 1
    if n_columns is not None:
        assert arr.shape[1] == n_columns
