"""Readers and writers, one module per format."""

from pathlib import Path

from motionid.errors import MotionIdError
from motionid.io.csv import read_csv, write_csv
from motionid.io.excerpt import is_excerpt_folder, read_excerpt
from motionid.recording import Recording

__all__ = ["read_csv", "read_excerpt", "read_recording", "write_csv"]


def read_recording(path: str | Path) -> Recording:
    """Read a recording from a CSV file or a processed excerpt folder."""
    p = Path(path)
    if is_excerpt_folder(p):
        return read_excerpt(p)
    if p.is_dir():
        raise MotionIdError(f"{p}: folder has no JointsGF*.txt file (excerpt layout)")
    if p.suffix.lower() in {".csv", ".txt"} or p.is_file():
        return read_csv(p)
    raise MotionIdError(f"{p}: no such file or folder")
