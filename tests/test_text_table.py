"""Numeric tables: NumPy's parser where the text is plain, the line-by-line reader otherwise;
whenever the fast path gives a table, it is the line-by-line reader's table."""

from pathlib import Path

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.io.text_table import _parse_plain, parse_rows, read_numeric_table

TEXTS = ["1 2\n3 4\n", "1 2\r\n3 4\r\n", "1 2\n\n3 4\n", "  1   2  \n3\t4", "1 2\n3\n",
         "1_000 2\n3 4", "0x10 1\n2 3", "1d5 1\n2 3", "nan inf\n-inf +.5", "1e 2\n3 4", "",
         "\n\n", "1 2 3\n", "\u0661 2\n3 4", "1 2 # c\n3 4", "# h\n1 2", "1,2\n3,4", "1, 2\n 3 ,4",
         "1,,2\n3,4,5", "1,2\n\n3,4\n", "1,2\r\n3,4\r\n", "infinity NaN\n1 2",
         "1.5e-3 2E+4\n5 6", "1 2\n   \n3 4", "true 1\n2 3"]


@pytest.mark.parametrize("text", TEXTS)
@pytest.mark.parametrize("delimiter", [None, ","])
@pytest.mark.parametrize("n_columns", [None, 2])
def test_the_fast_path_gives_the_line_readers_table_or_leaves_it_the_text(text, delimiter,
                                                                         n_columns):
    fast = _parse_plain(text, n_columns, delimiter)
    if fast is None:
        return
    slow = parse_rows(text, Path("t.txt"), n_columns, delimiter)
    assert fast.shape == slow.shape
    np.testing.assert_array_equal(fast, slow)


def test_plain_files_take_the_fast_path_and_bad_ones_name_their_line(tmp_path):
    good = tmp_path / "good.txt"
    good.write_text("0.0 1.5\n0.02 -2.5e-3\n")
    assert _parse_plain(good.read_text(), 2, None) is not None
    np.testing.assert_array_equal(read_numeric_table(good, n_columns=2), [[0, 1.5], [0.02, -2.5e-3]])
    bad = tmp_path / "bad.txt"
    bad.write_text("0.0 1.5\n0.02 x\n")
    with pytest.raises(MotionIdError, match=r"bad.txt, line 2: 'x' is not a number"):
        read_numeric_table(bad, n_columns=2)
    short = tmp_path / "short.txt"
    short.write_text("0.0 1.5\n0.02\n")
    with pytest.raises(MotionIdError, match=r"short.txt, line 2: expected 2 columns, found 1"):
        read_numeric_table(short, n_columns=2)
