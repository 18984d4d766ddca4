"""Start-up, one PD start and the demo's memory (issue 28, targets 1 and 5).

Prints, as medians of ``--repeats`` runs, each in a fresh interpreter:

* ``motionid --help``: wall time of ``python -m motionid --help``;
* one PD start on the bundled recording, 160-260 s (``motionid identify ... --controller pd
  --starts 1 --workers 1``): the whole process's wall time and peak RSS, and the same command
  run by a driver that splits it into import (the modules the command needs), build (the
  NLP's transcription), solve (IPOPT), uncertainty (the parameters' standard errors, where
  the checkout computes them) and other (interpreter start-up, reading and filtering, the
  stability check, writing the result); once with an empty cache of derived functions
  (the equations of motion derived by sympy) and ``--repeats`` times with it warm;
* with ``--demo``: ``motionid demo`` once, its wall time, the largest RSS of one of its
  processes and the largest sum over the parent and its workers (sampled every 0.2 s).

Run from the repository root: ``python benchmarks/startup.py [--repeats 5] [--demo]
[--against OTHER_CHECKOUT]``: this repository's package, and another checkout's in the same
runs, taken in turn. Bytecode is kept (``PYTHONDONTWRITEBYTECODE`` is dropped for the runs), as
an installed package has it; each checkout gets a fresh cache of derived functions.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORDING = ROOT / "motionid" / "data" / "wang2020_p5_t3"
IDENTIFY = ["identify", str(RECORDING), "--controller", "pd", "--window", "160", "260",
            "--starts", "1", "--workers", "1", "--quiet"]

#: The driver: imports what the command needs, times the transcription, runs the command.
DRIVER = r"""
import json, sys, time
t0 = time.perf_counter()
import motionid.cli, motionid.cli.lab_input, motionid.identify, motionid.standing.identify
import motionid.standing.nlp, motionid.io.recording_file, motionid.standing.stability
t1 = time.perf_counter()
import motionid.core.identification as ci
import motionid.standing.nlp as nlp
spent = {"build": 0.0, "uncertainty": 0.0}
def timed(key, real):
    def run(*a, **k):
        s = time.perf_counter()
        out = real(*a, **k)
        spent[key] += time.perf_counter() - s
        return out
    return run
nlp.transcribe = timed("build", nlp.transcribe)
if hasattr(ci.Identification, "with_uncertainty"):  # the parameters' standard errors
    ci.Identification.with_uncertainty = timed("uncertainty", ci.Identification.with_uncertainty)
from motionid.cli import main
code = main(sys.argv[1:])
out = sys.argv[sys.argv.index("--output") + 1]
solve = json.load(open(out))["starts"][0]["seconds"]
print(json.dumps({"import": t1 - t0, **spent, "solve": solve, "code": code}))
"""


def _run(cmd: list[str], env: dict | None = None) -> tuple[float, int, str]:
    """Wall time [s], peak RSS [MB] (of the process or of any of its children) and stdout of
    ``cmd``, run in the folder ``env["PYTHONPATH"]`` (``python -m`` and ``-c`` put the working
    folder first on the path)."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=env,
                                cwd=(env or {}).get("PYTHONPATH"))
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if proc.returncode != 0:
            raise RuntimeError(f"{cmd[:4]} exited {proc.returncode}: {err.read()[-2000:]}")
        return wall, usage.ru_maxrss // 1024, out.read()


def _identify_split(output: Path, env: dict) -> dict:
    wall, _, out = _run([sys.executable, "-c", DRIVER, *IDENTIFY, "--output", str(output)], env)
    d = json.loads(out.strip().splitlines()[-1])
    d["wall"] = wall
    d["other"] = wall - d["import"] - d["build"] - d["solve"] - d["uncertainty"]
    return d


def _median(rows: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in rows)


def _env(root: Path, cache: Path) -> dict:
    """The environment of a measured command: ``root``'s package first on the path, one BLAS
    thread, compiled bytecode kept (as an installed package has it) and ``cache`` as the
    cache of derived functions."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, "PYTHONPATH": str(root), "MOTIONID_CACHE_DIR": str(cache),
            "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}


def measure(roots: list[Path], repeats: int) -> None:
    """Print the ``--help`` and the PD start's figures of each checkout in ``roots``, their
    runs taken in turn (so that they share the machine's load)."""
    rows: dict[Path, dict] = {r: {"help": [], "bare": [], "warm": [], "whole": []} for r in roots}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "pd.json"
        envs = {r: _env(r, Path(tmp) / f"cache{i}") for i, r in enumerate(roots)}
        for r in roots:
            _run([sys.executable, "-m", "motionid", "--help"], envs[r])  # bytecode written
            rows[r]["first"] = _identify_split(out, envs[r])  # empty cache: derived, written
        for _ in range(repeats):
            for r in roots:
                env, row = envs[r], rows[r]
                row["bare"].append(_run([sys.executable, "-c", "pass"], env)[0])
                row["help"].append(_run([sys.executable, "-m", "motionid", "--help"], env)[0])
                row["warm"].append(_identify_split(out, env))
                row["whole"].append(_run([sys.executable, "-m", "motionid", *IDENTIFY,
                                          "--output", str(out)], env)[:2])
                row["iterations"] = json.loads(out.read_text())["starts"][0]["iterations"]
    keys = ("import", "build", "solve", "uncertainty", "other", "wall")
    for r in roots:
        row = rows[r]
        print(f"\n{r}: medians of {repeats}")
        print(f"  python -c pass {statistics.median(row['bare']):.3f} s; motionid --help "
              f"{statistics.median(row['help']):.3f} s ({min(row['help']):.3f}-"
              f"{max(row['help']):.3f})")
        whole = row["whole"]
        print(f"  one PD start ({row['iterations']} iterations), whole process: "
              f"{statistics.median(w for w, _ in whole):.2f} s, peak RSS "
              f"{max(m for _, m in whole)} MB")
        print(f"  {'split [s]':<24}" + "".join(f"{k:>12}" for k in keys))
        print(f"  {'empty cache (1 run)':<24}" + "".join(f"{row['first'][k]:>12.2f}" for k in keys))
        print(f"  {'warm cache':<24}" + "".join(f"{_median(row['warm'], k):>12.2f}" for k in keys))


def demo_memory(root: Path) -> None:
    """Run ``motionid demo`` of ``root`` once and print its wall time and peak memory."""
    import psutil

    with tempfile.TemporaryDirectory() as tmp, tempfile.TemporaryFile("w+") as table:
        env = _env(root, Path(tmp) / "cache")
        t = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "motionid", "demo", "--output", tmp],
                                stdout=table, stderr=subprocess.DEVNULL, env=env, cwd=root)
        parent = psutil.Process(proc.pid)
        one = tree = 0
        while proc.poll() is None:
            try:
                rss = [parent.memory_info().rss] + [c.memory_info().rss
                                                    for c in parent.children(recursive=True)]
            except psutil.Error:
                continue
            one, tree = max(one, *rss), max(tree, sum(rss))
            time.sleep(0.2)
        wall = time.perf_counter() - t
        table.seek(0)
        print(table.read().rstrip())  # the demo's summary: its results, to compare
    print(f"\nmotionid demo of {root} (1 run): {wall:.0f} s, exit {proc.returncode}; peak RSS of one "
          f"process {one >> 20} MB, of the parent and its workers together {tree >> 20} MB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--demo", action="store_true", help="also run the demo once (minutes)")
    ap.add_argument("--demo-only", action="store_true", help="only the demo")
    ap.add_argument("--against", type=Path, action="append", default=[],
                    help="another checkout's root, measured in the same runs (in turn)")
    args = ap.parse_args()
    if not args.demo_only:
        measure([ROOT, *(p.resolve() for p in args.against)], args.repeats)
    if args.demo or args.demo_only:
        demo_memory(ROOT)


if __name__ == "__main__":
    main()
