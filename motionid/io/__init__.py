"""Readers and writers, one module per format."""

from motionid.io.csv import read_csv, write_csv
from motionid.io.excerpt import is_excerpt_folder, read_excerpt
from motionid.io.recording_file import read_recording, write_recording

__all__ = ["is_excerpt_folder", "read_csv", "read_excerpt", "read_recording", "write_csv",
           "write_recording"]


# Lab formats (issue 4): tables of signals with units, one module per format.
from motionid.io.c3d import read_c3d, write_c3d  # noqa: E402
from motionid.io.dflow import (  # noqa: E402
    read_dflow_meta,
    read_dflow_mocap,
    read_dflow_record,
    read_dflow_trial,
    read_motion,
)
from motionid.io.formats import detect_format, read_table  # noqa: E402
from motionid.io.opensim import read_mot, read_trc, write_mot, write_trc  # noqa: E402
from motionid.io.plain import read_table_csv, write_signal_table, write_table_csv  # noqa: E402
from motionid.io.walking_csv import read_walking_csv  # noqa: E402
from motionid.signal_table import SignalTable  # noqa: E402

__all__ += [
    "SignalTable", "read_walking_csv", "detect_format", "read_c3d", "read_dflow_meta", "read_dflow_mocap",
    "read_dflow_record", "read_dflow_trial", "read_mot", "read_motion", "read_table",
    "read_table_csv", "read_trc", "write_c3d", "write_mot", "write_signal_table",
    "write_table_csv", "write_trc",
]
