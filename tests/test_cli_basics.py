"""The command itself: ``--version``, ``python -m motionid``, and settings that crashed."""

import subprocess
import sys

import numpy as np

import motionid
from motionid.cli import main


def test_version_and_python_dash_m_motionid():
    done = subprocess.run([sys.executable, "-m", "motionid", "--version"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == f"motionid {motionid.__version__}"


def test_a_cutoff_below_one_cycle_per_record_is_refused_not_a_traceback(tmp_path, capsys):
    """``--filter-hz 1e-9`` ended in NumPy's "Singular matrix" traceback."""
    csv = tmp_path / "rec.csv"
    t = np.arange(200) / 100
    csv.write_text("time,ankle_angle,hip_angle,platform_acceleration\n"
                   + "\n".join(f"{x},{0.01 * np.sin(x)},0.02,0.0" for x in t))
    code = main(["identify", str(csv), "--filter-hz", "1e-9", "--output",
                 str(tmp_path / "r.json")])
    err = capsys.readouterr().err
    assert code == 2 and "cut-off 1e-09 Hz is below one cycle per record" in err
    assert err.count("\n") == 1
