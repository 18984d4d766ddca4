"""Readers and writers, one module per format.

The names are imported from their modules on first use, so reading a recording does not load
every lab format (nor pandas, which only the CSV and table readers need).
"""

from __future__ import annotations

import importlib

#: Each public name and the module of this package that defines it.
_NAMES = {
    "read_csv": "csv", "write_csv": "csv",
    "is_excerpt_folder": "excerpt", "read_excerpt": "excerpt",
    "read_recording": "recording_file", "write_recording": "recording_file",
    # lab formats (issue 4): tables of signals with units
    "read_c3d": "c3d", "write_c3d": "c3d",
    "read_dflow_meta": "dflow", "read_dflow_mocap": "dflow", "read_dflow_record": "dflow",
    "read_dflow_trial": "dflow", "read_motion": "dflow",
    "detect_format": "formats", "read_table": "formats",
    "read_mot": "opensim", "read_trc": "opensim", "write_mot": "opensim", "write_trc": "opensim",
    "read_table_csv": "plain", "write_signal_table": "plain", "write_table_csv": "plain",
    "read_walking_csv": "walking_csv",
}


def __getattr__(name: str):
    """A public name, imported from its module on first use and kept."""
    if name == "SignalTable":
        from motionid.signal_table import SignalTable

        value = SignalTable
    elif name in _NAMES:
        value = getattr(importlib.import_module(f"motionid.io.{_NAMES[name]}"), name)
    else:
        raise AttributeError(f"module 'motionid.io' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


__all__ = sorted([*_NAMES, "SignalTable"])
