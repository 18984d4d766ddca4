"""Property-based tests of the lab-format readers with malformed input (hypothesis).

Every reader, given any bytes, either returns a valid SignalTable or raises MotionIdError (never
another exception). Mutations of a valid D-Flow file either raise or give exactly what the
mutated text says (no silent wrong result).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from motionid.errors import MotionIdError
from motionid.io import (
    SignalTable,
    read_dflow_mocap,
    read_dflow_record,
    read_mot,
    read_table,
    read_table_csv,
    read_trc,
)
from motionid.lab.markers import fill_gaps, gap_report

READERS = (read_dflow_mocap, read_dflow_record, read_table_csv, read_mot, read_trc, read_table)
VALID = ("TimeStamp\tFrameNumber\tA.PosX\tA.PosY\tA.PosZ\tFP1.ForY\n"
         "1.000000\t1\t0.100000\t1.000000\t0.200000\t700.5\n"
         "1.010000\t2\t0.110000\t1.010000\t0.210000\t701.5\n"
         "1.020000\t3\t0.000000\t0.000000\t0.000000\t702.5\n"
         "1.030000\t4\t0.130000\t1.030000\t0.230000\t703.5\n")
SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def rows_of(text: str) -> list[list[str]]:
    return [line.split("\t") for line in text.splitlines()[1:] if line.strip()]


def outcome(reader, path: Path):
    try:
        result = reader(path)
    except MotionIdError as exc:
        assert str(exc)  # a message, naming something
        return None
    assert isinstance(result, SignalTable)
    assert np.all(np.diff(result.time) > 0)
    return result


@SETTINGS
@given(data=st.binary(max_size=600))
def test_any_bytes_give_a_table_or_a_motionid_error(tmp_path_factory, data):
    d = tmp_path_factory.mktemp("fuzz")
    for suffix in (".txt", ".csv", ".mot", ".trc"):
        p = d / f"f{suffix}"
        p.write_bytes(data)
        for reader in READERS:
            outcome(reader, p)


@SETTINGS
@given(text=st.text(alphabet=st.sampled_from(list("0123456789.-+eE\t,; \n#%naNA:xXTime")),
                    max_size=300))
def test_near_numeric_text_gives_a_table_or_a_motionid_error(tmp_path_factory, text):
    d = tmp_path_factory.mktemp("fuzz")
    for suffix in (".txt", ".csv"):
        p = d / f"f{suffix}"
        p.write_text("TimeStamp\tA.PosX\tA.PosY\n" + text if suffix == ".txt" else
                     "time,x,A.PosX\n" + text)
        for reader in READERS:
            outcome(reader, p)


@SETTINGS
@given(row=st.integers(0, 3), col=st.integers(0, 5),
       token=st.one_of(st.from_regex(r"-?[0-9]{0,3}(\.[0-9]{0,3})?(e-?[0-9])?", fullmatch=True),
                       st.sampled_from(["", "nan", "NaN", "inf", "-0", "1e400", "0x10", "1,5",
                                        "--1", "NA", " 7 "]),
                       st.text(max_size=5)))
def test_one_replaced_cell_is_read_as_written_or_refused(tmp_path_factory, row, col, token):
    assume("\n" not in token and "\r" not in token and "\t" not in token)
    rows = rows_of(VALID)
    rows[row][col] = token
    header = VALID.splitlines()[0]
    p = tmp_path_factory.mktemp("cell") / "mocap.txt"
    p.write_text(header + "\n" + "\n".join("\t".join(r) for r in rows) + "\n")
    table = outcome(read_dflow_mocap, p)
    if table is None:
        return
    name = header.split("\t")[col]
    got = table.time[row] if name == "TimeStamp" else table.data[name][row]
    want = float(token.strip()) if token.strip().lower() not in ("", "nan", "na") else np.nan
    assert (np.isnan(got) and np.isnan(want)) or got == want


@SETTINGS
@given(cut=st.integers(1, len(VALID) - 1))
def test_truncated_file_is_refused_or_a_prefix_of_the_rows(tmp_path_factory, cut):
    p = tmp_path_factory.mktemp("cut") / "mocap.txt"
    p.write_text(VALID[:cut])
    table = outcome(read_dflow_mocap, p)
    if table is None:
        return
    full = read_dflow_mocap_text(VALID, tmp_path_factory)
    k = table.time.size
    for name in table.columns:
        a, b = table.data[name], full.data[name][:k]
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        # every complete row is exact; only the last cell of the cut row may be shortened
        assert same[:-1].all() and (same[-1] or name == table.columns[-1])
    np.testing.assert_array_equal(table.time[:-1], full.time[:k - 1])


def read_dflow_mocap_text(text: str, factory) -> SignalTable:
    p = factory.mktemp("full") / "mocap.txt"
    p.write_text(text)
    return read_dflow_mocap(p)


@SETTINGS
@given(i=st.integers(1, 4), j=st.integers(1, 4))
def test_duplicated_or_swapped_lines_are_refused(tmp_path_factory, i, j):
    lines = VALID.splitlines()
    p = tmp_path_factory.mktemp("dup") / "mocap.txt"
    dup = lines[:i + 1] + [lines[i]] + lines[i + 1:]
    p.write_text("\n".join(dup) + "\n")
    assert outcome(read_dflow_mocap, p) is None  # repeated time stamp
    if i != j:
        sw = list(lines)
        sw[i], sw[j] = sw[j], sw[i]
        p.write_text("\n".join(sw) + "\n")
        assert outcome(read_dflow_mocap, p) is None  # time goes back


@SETTINGS
@given(mask=st.lists(st.booleans(), min_size=20, max_size=60), limit=st.integers(1, 10))
def test_gap_filling_never_bridges_more_than_the_limit(mask, limit):
    n = len(mask)
    t = np.arange(n) / 100.0
    x = 0.5 + 0.1 * np.sin(t * 7)
    m = np.asarray(mask)
    xs = np.where(m, np.nan, x)
    cols = {"M.PosX": xs, "M.PosY": x + 1.0}
    table = SignalTable(time=t, data=cols, units={c: "m" for c in cols}, frame="sagittal")
    filled, (rep,) = fill_gaps(table, max_gap_frames=limit)
    assert rep.missing_frames == int(m.sum())
    out = filled.data["M.PosX"]
    for start, length in rep.gaps:
        block = out[start:start + length]
        if (start, length) in rep.unfilled:
            assert np.isnan(block).all() and (length > limit or start == 0
                                              or start + length == n)
        else:
            assert np.isfinite(block).all() and length <= limit
    assert gap_report(table, limit)[0].gaps == rep.gaps


def test_a_data_row_starting_with_the_comment_mark_is_refused_not_dropped(tmp_path):
    """Found by the cell test above: a time cell replaced by ``#`` made its row a comment,
    silently dropped. A comment-marked line with a data row's shape is now refused by line;
    a real comment between the rows is still kept."""
    header, *lines = VALID.splitlines()
    rows = rows_of(VALID)
    rows[1][0] = "#"
    p = tmp_path / "mocap.txt"
    p.write_text(header + "\n" + "\n".join("\t".join(r) for r in rows) + "\n")
    with pytest.raises(MotionIdError, match=r"line 3: starts with '#' like a comment but has"):
        read_dflow_mocap(p)
    p.write_text(header + "\n" + lines[0] + "\n# EVENT A - COUNT 1\n" + "\n".join(lines[1:]) + "\n")
    assert read_dflow_mocap(p).time.size == len(lines)
