"""Reading whitespace- or comma-separated numeric tables with errors that name file and line."""

from __future__ import annotations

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
