"""Property-based: the command line driven with generated bad recordings and bad arguments
always ends the same way: exit status 2, one line on stderr, no traceback, no input file changed
and nothing half-written where the output was to go.

Each example runs ``motionid.cli.main`` in this process on a recording of at most 60 rows, so
every example is refused within milliseconds, before any solve.
"""

import contextlib
import hashlib
import io
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from motionid.cli import main

COLUMNS = ("time", "ankle_angle", "hip_angle", "platform_acceleration")
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


def _rows(n: int) -> list[list[str]]:
    t = np.arange(n) / 100.0
    return [[f"{x:.3f}", f"{0.01 * np.sin(x):.6f}", f"{0.02 * np.cos(3 * x):.6f}",
             f"{0.1 * np.cos(x):.5f}"] for x in t]


def _text(header: list[str], rows: list[list[str]]) -> str:
    return ",".join(header) + "\n" + "\n".join(",".join(r) for r in rows) + "\n"


KINDS = ("cell", "drop", "time", "few", "bytes", "header", "empty")


@st.composite
def bad_recordings(draw, kinds: tuple[str, ...] = KINDS) -> bytes:
    """The bytes of a recording CSV that no recording reader may accept (``drop``: a required
    column missing, which ``inspect``, describing any well-formed table, may list)."""
    n = draw(st.integers(10, 60))
    header, rows = list(COLUMNS), _rows(n)
    kind = draw(st.sampled_from(kinds))
    if kind == "cell":
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, 3))
        rows[i][j] = draw(st.sampled_from(["abc", "", "?", "1..2", "--3", "0x1G", "nan"]))
    elif kind == "drop":
        j = draw(st.integers(0, 3))
        header.pop(j)
        for r in rows:
            r.pop(j)
    elif kind == "time":
        i = draw(st.integers(1, n - 1))
        rows[i][0] = rows[i - 1][0] if draw(st.booleans()) else "-1.0"
    elif kind == "few":
        rows = rows[:draw(st.integers(0, 1))]
    elif kind == "bytes":
        return b"\x00\x01" + draw(st.binary(min_size=1, max_size=200))
    elif kind == "header":
        rows = []
    else:
        return b""
    return _text(header, rows).encode()


#: Arguments the parser accepts but motionid must refuse, each before any solve.
BAD_ARGUMENTS = [
    ["--starts", "-1"], ["--window", "0.3", "0.1"], ["--window", "50", "60"],
    ["--nodes-per-second", "0"], ["--nodes-per-second", "-5"], ["--nodes-per-second", "1e9"],
    ["--filter-hz", "80"], ["--filter-hz", "1e-9"], ["--controller-option", "bogus=1"],
    ["--mass", "-70"], ["--episodes", "0"], ["--max-iter", "0"], ["--max-wall-time", "-1"],
    ["--workers", "0"], ["--process-noise", "-1"], ["--height", "0"],
    ["--solver-option", "no_such_ipopt_option=3"], ["--output", "{input}"],
    ["--output", "{dir}"], ["--output", "{dir}/r.txt"], ["--plot", "{dir}/f.json"],
    ["--output", "{dir}/" + "n" * 300 + ".json"], ["--start-from", "{input}"],
]


def _digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.iterdir()) if p.is_file()}


def _run(args: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(args)
    return code, err.getvalue()


def _check(folder: Path, args: list[str]) -> None:
    before = _digest(folder)
    code, err = _run(args)
    assert code == 2, (args, err)
    assert err.count("\n") == 1 and err.startswith("motionid: error: "), (args, err)
    assert "Traceback" not in err
    assert _digest(folder) == before, args  # no input changed, nothing (half-)written


def _good(folder: Path) -> Path:
    path = folder / "rec.csv"
    path.write_text(_text(list(COLUMNS), _rows(60)))
    return path


@SETTINGS
@given(command=st.sampled_from(["identify", "inspect"]), data=st.data())
def test_a_bad_recording_is_refused_in_one_line(command, data):
    kinds = KINDS if command == "identify" else tuple(k for k in KINDS if k != "drop")
    content = data.draw(bad_recordings(kinds))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rec = folder / "rec.csv"
        rec.write_bytes(content)
        args = [command, str(rec)]
        if command == "identify":
            args += ["--mass", "70", "--height", "1.8", "--output", str(folder / "out.json")]
        _check(folder, args)


@SETTINGS
@given(bad=st.lists(st.sampled_from(BAD_ARGUMENTS), min_size=1, max_size=3))
def test_bad_arguments_are_refused_in_one_line_before_any_solve(bad):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rec = _good(folder)
        extra = [a.format(input=rec, dir=folder) for arg in bad for a in arg]
        args = ["identify", str(rec), "--mass", "70", "--height", "1.8", "--starts", "1",
                "--output", str(folder / "out.json"), *extra]
        _check(folder, args)


#: Output paths no command may write ({input}: the command's own input).
BAD_OUTPUTS = ["{input}", "{dir}", "{dir}/x.unknown", "{dir}/" + "n" * 300 + ".json",
               "/proc/motionid-test.json", "{input}/x.json"]
RESULT = Path(__file__).parent / "data" / "result_v1_standing_pd.json"


@SETTINGS
@given(command=st.sampled_from(["simulate", "stability", "convert", "inspect", "identify"]),
       bad=st.sampled_from(BAD_OUTPUTS))
def test_every_command_refuses_a_bad_output_before_working(command, bad):
    # simulate reads no file: writing over rec.csv is what it was asked to do
    assume(not (command == "simulate" and bad == "{input}"))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rec = _good(folder)
        result = folder / "R.json"
        result.write_bytes(RESULT.read_bytes())
        source = result if command == "stability" else rec
        out = bad.format(input=source, dir=folder)
        args = {"simulate": ["simulate", "--duration", "2", "--output", out],
                "stability": ["stability", str(result), "--output", out],
                "convert": ["convert", str(rec), "--to", out],
                "inspect": ["inspect", str(rec), "--plot", out],
                "identify": ["identify", str(rec), "--mass", "70", "--height", "1.8",
                             "--output", out]}[command]
        _check(folder, args)
