"""Reading whitespace- or comma-separated numeric tables with errors that name file and line."""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError


def read_numeric_table(path: str | Path, n_columns: int | None = None,
                       delimiter: str | None = None) -> np.ndarray:
    """Read a header-less numeric table.

    Parameters
    ----------
    path : str or Path
        The file.
    n_columns : int, optional
        Expected number of columns; every row must have it.
    delimiter : str, optional
        Column separator; ``None`` means any whitespace.

    Returns
    -------
    ndarray, shape (rows, columns)
    """
    from motionid.io.text_decode import read_text_file

    path = Path(path)
    text = read_text_file(path, "numeric text")
    table = _parse_plain(text, n_columns, delimiter)
    return table if table is not None else parse_rows(text, path, n_columns, delimiter)


def _parse_plain(text: str, n_columns: int | None, delimiter: str | None) -> np.ndarray | None:
    """The table by NumPy's parser (a few times faster than :func:`parse_rows`) where the text
    has no comment and every row parses with the same width; else None (then
    :func:`parse_rows` reads it, or names the line that is wrong)."""
    if "#" in text:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # NumPy warns about a file without data
            table = np.loadtxt(io.StringIO(text), delimiter=delimiter, comments=None, ndmin=2,
                               dtype=float)
    except (ValueError, UserWarning):
        return None
    if table.size == 0 or (n_columns is not None and table.shape[1] != n_columns):
        return None
    return table


def parse_rows(text: str, path: str | Path, n_columns: int | None = None,
               delimiter: str | None = None) -> np.ndarray:
    """The rows of ``text`` (the file ``path``), one line at a time: blank lines and lines
    starting with ``#`` skipped, every other line ``n_columns`` numbers (or as many as the
    first). Raises :class:`MotionIdError` naming the file and line of a value or width that is
    wrong."""
    rows: list[list[float]] = []
    width = n_columns
    for lineno, line in enumerate(text.split("\n"), start=1):
        line = line.rstrip("\r")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        tokens = line.split(delimiter) if delimiter else line.split()
        tokens = [t.strip() for t in tokens if t.strip() != ""]
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            bad = next(t for t in tokens if not is_number(t))
            raise MotionIdError(f"{path}, line {lineno}: {bad!r} is not a number") from None
        if width is None:
            width = len(values)
        if len(values) != width:
            raise MotionIdError(
                f"{path}, line {lineno}: expected {width} columns, found {len(values)}"
            )
        rows.append(values)
    if not rows:
        raise MotionIdError(f"{path}: file holds no data rows")
    return np.asarray(rows, dtype=float)


def is_number(token: str) -> bool:
    """True when ``token`` parses as a float."""
    try:
        float(token)
    except ValueError:
        return False
    return True
