"""Running a study to completion, resumably, and asking how far it has got.

:func:`run_study` plans the problems, writes ``study.json``, looks at what the store already
holds, and sends only the missing, corrupt, stale or crashed starts to the executor; each record
is stored the moment its start ends. Killing the study at any point loses at most the starts
that were running; running it again finishes the rest. :func:`study_status` reads the same
folder from any process, while the study runs or after.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from motionid.errors import MotionIdError
from motionid.study.executors import DaskExecutor, LocalExecutor, make_executor
from motionid.study.methods import software_versions
from motionid.study.plan import PlannedProblem, StartTask, plan_study, start_tasks
from motionid.study.progress import StudyBar, format_seconds
from motionid.study.spec import StudySpec
from motionid.study.store import CRASHED, ResultStore, runner_alive

PLAN_FORMAT = "motionid-study/1"


@dataclass(frozen=True)
class StudyRun:
    """What one :func:`run_study` call did.

    Attributes
    ----------
    output : Path
        The study folder.
    total : int
        Starts in the study.
    skipped : int
        Starts already in the store, not redone.
    ran : int
        Starts solved by this call.
    done, failed : int
        Starts in the store at the end with / without success.
    redone_corrupt : int
        Corrupt records found, moved aside and redone.
    seconds : float
        Wall time of the call [s].
    """

    output: Path
    total: int
    skipped: int
    ran: int
    done: int
    failed: int
    redone_corrupt: int
    seconds: float


def plan_document(spec: StudySpec, problems: list[PlannedProblem]) -> dict[str, Any]:
    """The content of ``study.json``."""
    return {
        "format": PLAN_FORMAT, "name": spec.name,
        "source": str(spec.source) if spec.source else None, "seed": spec.seed,
        "written_at": time.time(), "total_starts": sum(p.starts for p in problems),
        "software": software_versions(),
        "problems": [{"id": p.id, "key": p.key, "starts": p.starts, "labels": p.labels,
                      "description": p.description} for p in problems],
    }


def expected_starts(plan: dict[str, Any]) -> dict[tuple[str, int], tuple[str, int]]:
    """``{(problem_id, start): (problem_key, seed)}`` of a ``study.json``."""
    return {(p["id"], i): (p["key"], plan["seed"]) for p in plan["problems"]
            for i in range(p["starts"])}


def changed_problems(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """The problems of the ``study.json`` ``old`` that ``new`` solves differently (another key,
    i.e. other data, law, bounds or settings), or all of them when the seed changed; problems
    only one of them has are no change (a study may grow)."""
    if old.get("seed") != new.get("seed"):
        return [p["id"] for p in old.get("problems", [])]
    keys = {p["id"]: p["key"] for p in new["problems"]}
    return [p["id"] for p in old.get("problems", []) if keys.get(p["id"], p["key"]) != p["key"]]


def _write_plan(spec: StudySpec, problems: list, store: ResultStore, replace: bool) -> dict:
    """Write the study's plan to ``study.json``, refusing (unless ``replace``) an output that
    holds another version of the study; returns the plan."""
    plan = plan_document(spec, problems)
    old = store.read_json("study.json")
    changed = changed_problems(old, plan) if old is not None and not replace else []
    if changed:
        raise MotionIdError(
            f"{store.root} holds results of another version of this study ({len(changed)} "
            f"problem(s) changed, e.g. {changed[0]}); give another output folder, or "
            "--replace to redo them over the earlier records")
    store.write_json("study.json", plan)
    return plan


def _start_line(rec: dict) -> str:
    """One line on a finished start (problem, start, status, objective, seconds)."""
    obj = rec["objective"]
    return (f"{rec['problem_id']} start {rec['start']}: {rec['status']}, objective "
            f"{'none' if obj is None else format(obj, '.4g')}, {rec['seconds']:.1f} s")


def _initial_state(executor: LocalExecutor | DaskExecutor, total: int) -> dict:
    """The ``state.json`` of a run that is starting."""
    return {"pid": os.getpid(), "host": socket.gethostname(), "executor": executor.describe(),
            "started_at": time.time(), "finished_at": None, "total": total, "running": [],
            "eta_seconds": None}


def _mark_end(state: dict, complete: bool) -> None:
    """Record in ``state`` that the run ended, finished or interrupted."""
    state["finished_at"] = time.time() if complete else None
    state["interrupted"] = not complete


def run_study(spec: StudySpec, *, workers: int | None = None, scheduler: str | None = None,
              executor: LocalExecutor | DaskExecutor | None = None, progress: bool = True,
              retry_crashed: bool = True, stream: TextIO | None = None,
              replace: bool = False, log: Callable[[str], None] | None = None) -> StudyRun:
    """Run (or resume) a study until every start has a record.

    Parameters
    ----------
    spec : StudySpec
        The study (:func:`motionid.study.load_study`).
    workers : int, optional
        Local worker processes (overrides the study file).
    scheduler : str, optional
        Dask scheduler address, or ``"local"`` for a LocalCluster (overrides the study file).
    executor : LocalExecutor or DaskExecutor, optional
        A ready executor (not closed here); overrides ``workers`` and ``scheduler``.
    progress, stream
        Draw the progress bar on ``stream`` (default stderr).
    retry_crashed : bool
        Redo starts recorded as ``Exception``, ``WorkerDied``, ``Timeout`` (default True).
    replace : bool
        When the output holds an earlier version of the study whose problems are now solved
        differently (:func:`changed_problems`), redo those problems over the earlier records;
        by default (False) that is refused, so two specs' results never mix in one folder.
    log : callable, optional
        Called with :func:`_start_line` of each finished start.

    Returns
    -------
    StudyRun
    """
    t0 = time.perf_counter()
    problems = plan_study(spec)
    store = ResultStore(spec.output)
    with store.lock():
        store.clean_temporary()
        plan = _write_plan(spec, problems, store, replace)
        scan = store.scan(expected_starts(plan), fix=True)
        todo = set(scan.todo(retry_crashed))
        kept = {k: r for k, r in scan.records.items() if k not in todo}
        tasks = [t for p in problems
                 for t in start_tasks(spec, p, [i for i in range(p.starts) if (p.id, i) in todo])]
        counts = {"done": sum(r["success"] for r in kept.values()),
                  "failed": sum(not r["success"] for r in kept.values()), "ran": 0}
        total = len(expected_starts(plan))
        owned = executor is None
        executor = executor or make_executor(spec.executor, workers=workers, scheduler=scheduler)
        bar = StudyBar(total, counts["done"], counts["failed"], stream=stream) if progress else None
        state = _initial_state(executor, total)
        last = [0.0]

        def save_state(running: list[StartTask], force: bool = False) -> None:
            now = time.time()
            if not force and now - last[0] < 1.0:
                return
            last[0] = now
            state.update(updated_at=now, done=counts["done"], failed=counts["failed"],
                         running=[{"problem_id": t.problem_id, "start": t.start} for t in running],
                         eta_seconds=bar.eta() if bar else None)
            store.write_json("state.json", state)

        def tick(running: list[StartTask]) -> None:
            if bar is not None:
                bar.update(counts["done"], counts["failed"], len(running))
            save_state(running)

        def finish(task: StartTask, rec: dict) -> None:
            store.write(rec)
            if log is not None:
                log(_start_line(rec))
            counts["ran"] += 1
            counts["done" if rec["success"] else "failed"] += 1
            if bar is not None:
                bar.update(counts["done"], counts["failed"], bar.running)

        save_state([], force=True)
        try:
            executor.run(tasks, finish, tick)
        finally:
            if owned and isinstance(executor, DaskExecutor):
                executor.close()
            if bar is not None:
                bar.close()
            _mark_end(state, counts["done"] + counts["failed"] == total)
            save_state([], force=True)
    return StudyRun(output=spec.output, total=total, skipped=len(kept), ran=counts["ran"],
                    done=counts["done"], failed=counts["failed"],
                    redone_corrupt=len(scan.corrupt), seconds=time.perf_counter() - t0)


def study_status(output: str | Path) -> dict[str, Any]:
    """How far a study has got (safe while it runs in another process).

    Returns
    -------
    dict
        ``total, done, failed, crashed, missing, corrupt`` (counts of starts), ``running``
        (list of ``{problem_id, start}`` when the study process is alive), ``alive``,
        ``eta_seconds``, ``executor``, and ``problems``: per problem ``{id, starts, done,
        failed, missing}``.
    """
    store = ResultStore(output)
    plan = store.plan()
    scan = store.scan(expected_starts(plan))
    state = store.read_json("state.json")
    alive = runner_alive(state)
    rows = []
    for p in plan["problems"]:
        recs = [scan.records.get((p["id"], i)) for i in range(p["starts"])]
        rows.append({"id": p["id"], "starts": p["starts"],
                     "done": sum(1 for r in recs if r and r["success"]),
                     "failed": sum(1 for r in recs if r and not r["success"]),
                     "missing": sum(1 for r in recs if r is None)})
    recs = list(scan.records.values())
    return {
        "output": str(store.root), "name": plan.get("name"), "total": len(expected_starts(plan)),
        "done": sum(1 for r in recs if r["success"]),
        "failed": sum(1 for r in recs if not r["success"]),
        "crashed": sum(1 for r in recs if r["status"] in CRASHED),
        "missing": len(scan.missing) + len(scan.stale), "corrupt": len(scan.corrupt),
        "alive": alive, "running": (state or {}).get("running", []) if alive else [],
        "eta_seconds": (state or {}).get("eta_seconds") if alive else None,
        "executor": (state or {}).get("executor"), "pid": (state or {}).get("pid"),
        "updated_at": (state or {}).get("updated_at"), "problems": rows,
    }


def format_status(st: dict[str, Any]) -> str:
    """The text of ``motionid study status``."""
    n = st["done"] + st["failed"]
    if st["alive"]:
        head = (f"running (pid {st['pid']}, {st['executor']}); ETA "
                f"{format_seconds(st['eta_seconds'])}")
    elif n == st["total"]:
        head = "complete"
    else:
        head = "not running (incomplete: run `motionid study run` again to finish it)"
    lines = [f"study {st['name']!r} in {st['output']}: {head}",
             f"starts: {st['total']} total, {st['done']} done, {st['failed']} failed "
             f"({st['crashed']} crashed), {len(st['running'])} running, {st['missing']} missing"
             + (f", {st['corrupt']} corrupt" if st["corrupt"] else "")]
    width = max((len(r["id"]) for r in st["problems"]), default=7)
    lines.append(f"  {'problem':<{width}}  starts  done  failed  missing")
    for r in st["problems"]:
        lines.append(f"  {r['id']:<{width}}  {r['starts']:>6}  {r['done']:>4}  {r['failed']:>6}  "
                     f"{r['missing']:>7}")
    for r in st["running"]:
        lines.append(f"  running: {r['problem_id']} start {r['start']}")
    return "\n".join(lines)
