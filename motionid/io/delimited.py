"""Parsing headed, delimited numeric text (tab, comma or whitespace) with exact error locations.

Every lab text format in :mod:`motionid.io` (D-Flow mocap/record exports, GaitAnalysisToolKit
``rawdata.txt``, OpenSim ``.mot``/``.sto``, plain CSV) is a header row of column names followed
by rows of numbers. :func:`parse_delimited` reads that shape and refuses, with the file, line,
column and value in the message, everything that is not it: binary data, empty files, unknown
delimiters, duplicated or empty column names, rows with a different number of fields (truncated
files), and cells that are not numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.io.text_decode import read_text_file
from motionid.io.text_table import is_number

#: Tokens read as a missing value (NaN) when ``allow_missing`` is set.
MISSING_TOKENS = frozenset({"", "nan", "NaN", "NAN", "NA", "N/A"})


@dataclass(frozen=True)
class ParsedTable:
    """The result of :func:`parse_delimited`.

    Attributes
    ----------
    path : Path
        The file read.
    header : list of str
        Column names (surrounding whitespace removed).
    values : ndarray, shape (rows, columns)
        The numbers; NaN only where a missing token was allowed.
    lines : ndarray of int, shape (rows,)
        1-based line number of each data row in the file.
    comments : list of (int, str)
        Comment lines: the number of data rows read before the comment, and its text without
        the comment character.
    delimiter : str or None
        The column separator used (None: any whitespace).
    header_line : int
        1-based line number of the header.
    """

    path: Path
    header: list[str]
    values: np.ndarray
    lines: np.ndarray
    comments: list[tuple[int, str]] = field(default_factory=list)
    delimiter: str | None = "\t"
    header_line: int = 1

    def column(self, name: str) -> np.ndarray:
        """Values of column ``name``."""
        try:
            return self.values[:, self.header.index(name)]
        except ValueError:
            raise MotionIdError(
                f"{self.path}: no column {name!r}; columns are {self.header[:12]}"
                f"{' ...' if len(self.header) > 12 else ''}"
            ) from None


def read_text(path: str | Path, what: str = "text") -> str:
    """Read a text file (UTF-8, UTF-16, Latin-1; :mod:`motionid.io.text_decode`); a folder, a
    missing, empty or binary file is a :class:`MotionIdError`."""
    return read_text_file(path, what)


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    return [t.strip() for t in line.split(delimiter)]


#: How messages name a delimiter.
DELIMITER_NAMES = {"\t": "tabs", ",": "commas", ";": "semicolons", None: "whitespace"}


def _detect_delimiter(path: Path, header: str, lineno: int) -> str | None:
    if "\t" in header:
        return "\t"
    if ";" in header:
        return ";"  # European spreadsheet export: ';' between cells, ',' as decimal mark
    if "," in header:
        return ","
    for odd in ("|",):
        if odd in header:
            raise MotionIdError(
                f"{path}, line {lineno}: the header is separated by {odd!r}; expected tabs, "
                f"commas, semicolons or spaces (header: {header.strip()[:80]!r})"
            )
    return None


def _looks_like_data(line: str, sep: str | None, width: int) -> bool:
    """Whether a comment-marked line between data rows has a data row's shape: the header's
    number of fields, all after the first numeric or empty."""
    fields = _split(line, sep)
    if len(fields) != width or width < 2:
        return False
    for f in fields[1:]:
        if f.strip() == "":
            continue
        try:
            float(f)
        except ValueError:
            return False
    return True


def parse_delimited(path: str | Path, *, delimiter: str | None = "auto", comment: str = "#",
                    header_prefix: str = "%", skip_lines: int = 0,
                    allow_missing: bool = False) -> ParsedTable:
    """Read a header row and numeric rows.

    Parameters
    ----------
    path : str or Path
        The file.
    delimiter : str, None or "auto"
        Column separator; ``None`` means any run of whitespace; ``"auto"`` picks tab, semicolon,
        comma or whitespace from the header line. With semicolons (a European spreadsheet
        export) a comma in a cell is the decimal mark.
    comment : str
        Lines starting with this are comments (kept in :attr:`ParsedTable.comments`).
    header_prefix : str
        A header line may start with this character, which is dropped (``rawdata.txt`` starts
        with ``%``).
    skip_lines : int
        Lines before the header that are not part of the table (e.g. the ``.mot`` header).
    allow_missing : bool
        Empty cells and ``nan``/``NA`` become NaN instead of an error.

    Returns
    -------
    ParsedTable
    """
    path = Path(path)
    text = read_text(path, "delimited numeric text")
    all_lines = text.splitlines()
    header: list[str] | None = None
    header_line = 0
    rows: list[list[str]] = []
    linenos: list[int] = []
    comments: list[tuple[int, str]] = []
    sep = delimiter
    for lineno, line in enumerate(all_lines[skip_lines:], start=skip_lines + 1):
        stripped = line.strip()
        if not stripped:
            continue
        if header is None:
            if comment and stripped.startswith(comment) and not (
                    header_prefix and stripped.startswith(header_prefix)):
                comments.append((0, stripped[len(comment):].strip()))
                continue
            if header_prefix and stripped.startswith(header_prefix):
                stripped = stripped[len(header_prefix):].strip()
            if sep == "auto":
                sep = _detect_delimiter(path, stripped, lineno)
            header = _split(stripped, sep)
            header_line = lineno
            continue
        if comment and stripped.startswith(comment):
            if _looks_like_data(stripped, sep, len(header)):
                raise MotionIdError(
                    f"{path}, line {lineno}: starts with {comment!r} like a comment but has the "
                    f"{len(header)} fields of a data row ({stripped[:40]!r}); a data row with "
                    f"{comment!r} in its first cell would be dropped, so fix or remove the line"
                )
            comments.append((len(rows), stripped[len(comment):].strip()))
            continue
        rows.append(_split(line.rstrip("\r\n") if sep is not None else stripped, sep))
        linenos.append(lineno)
    if header is None:
        raise MotionIdError(f"{path}: file holds no header line")
    _check_header(path, header, header_line)
    if not rows:
        raise MotionIdError(f"{path}: no data rows after the header (line {header_line})")
    width = len(header)
    for fields, lineno in zip(rows, linenos, strict=True):
        while len(fields) > width and fields[-1] == "":
            fields.pop()  # trailing delimiters
        if len(fields) != width:
            last = lineno == linenos[-1]
            raise MotionIdError(
                f"{path}, line {lineno}: {len(fields)} fields, the header (line {header_line}) "
                f"has {width}{' (truncated file?)' if last and len(fields) < width else ''} "
                f"(cells separated by {DELIMITER_NAMES.get(sep, repr(sep))})"
            )
    if sep == ";":
        rows = [[t.replace(",", ".") for t in r] for r in rows]  # decimal commas
    values = _to_float(path, header, rows, linenos, allow_missing, sep)
    return ParsedTable(path=path, header=header, values=values,
                       lines=np.asarray(linenos, dtype=int), comments=comments,
                       delimiter=sep, header_line=header_line)


def _check_header(path: Path, header: list[str], lineno: int) -> None:
    empty = [i + 1 for i, h in enumerate(header) if h == ""]
    if empty:
        raise MotionIdError(f"{path}, line {lineno}: column {empty[0]} of the header has no name")
    seen: dict[str, int] = {}
    for i, h in enumerate(header):
        if h in seen:
            raise MotionIdError(
                f"{path}, line {lineno}: column {h!r} appears twice (columns {seen[h] + 1} "
                f"and {i + 1})"
            )
        seen[h] = i
    numeric = [h for h in header if is_number(h)]
    if len(numeric) == len(header):
        raise MotionIdError(
            f"{path}, line {lineno}: expected a header of column names, found numbers "
            f"({', '.join(header[:4])} ...)"
        )


def _to_float(path: Path, header: list[str], rows: list[list[str]], linenos: list[int],
              allow_missing: bool, sep: str | None = "\t") -> np.ndarray:
    if allow_missing:
        rows = [["nan" if t in MISSING_TOKENS else t for t in r] for r in rows]
    try:
        values = np.array(rows, dtype=float)
    except ValueError:
        for r, lineno in zip(rows, linenos, strict=True):
            for j, token in enumerate(r):
                if not is_number(token):
                    shown = "an empty cell" if token == "" else repr(token[:40])
                    raise MotionIdError(
                        f"{path}, line {lineno}, column {header[j]!r}: {shown} is not a number "
                        f"(cells separated by {DELIMITER_NAMES.get(sep, repr(sep))})"
                    ) from None
        raise  # pragma: no cover - every cell parsed one by one
    if not allow_missing:
        bad = np.argwhere(np.isnan(values))
        if bad.size:
            i, j = bad[0]
            raise MotionIdError(
                f"{path}, line {linenos[i]}, column {header[j]!r}: {rows[i][j]!r} is not a number "
                f"(a missing value; this file may have none)"
            )
    bad = np.argwhere(np.isinf(values))
    if bad.size:
        i, j = bad[0]
        raise MotionIdError(
            f"{path}, line {linenos[i]}, column {header[j]!r}: {rows[i][j]!r} is not finite"
        )
    return values
