"""Executors: who solves the starts of a study.

* :class:`LocalExecutor` - worker processes on this machine (``--workers N``; with N > 1 each
  worker's BLAS gets one thread, see :mod:`motionid.core.blas_threads`). Each worker keeps
  the NLPs it built; the executor hands a worker the starts of problems it already holds, so a
  problem is built about once. A worker that dies (or overruns the backstop timeout) is
  replaced and its start recorded as ``WorkerDied`` (``Timeout``); the others go on. Workers
  end with the study process, even when it is killed.
* :class:`DaskExecutor` - a Dask ``distributed`` cluster: a scheduler address, a
  ``LocalCluster`` (``scheduler = "local"``) or a ``dask_jobqueue`` SLURM/PBS cluster described
  in the study file. A start whose Dask worker dies becomes a ``WorkerDied`` record.

Both call :func:`motionid.study.worker.execute` on seeded tasks, so they give the same records.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import time
from collections import deque
from collections.abc import Callable
from multiprocessing import connection as mp_connection
from typing import Any

from motionid.core.blas_threads import limit_blas_threads
from motionid.core.multistart import die_with_parent
from motionid.errors import MotionIdError
from motionid.study.plan import StartTask
from motionid.study.spec import ExecutorSpec
from motionid.study.worker import execute, failed_record

Finish = Callable[[StartTask, dict], None]
Tick = Callable[[list[StartTask]], None]


def _worker_main(conn, parent: int, alongside: bool) -> None:
    die_with_parent(parent, poll=True)
    if alongside:  # other workers run beside this one: one BLAS thread each (blas_threads)
        limit_blas_threads(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the study process handles Ctrl-C
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        conn.send(execute(task))


class _Slot:
    """One worker process and the start it is running."""

    def __init__(self, ctx, alongside: bool) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, os.getpid(), alongside),
                                daemon=True)
        self.proc.start()
        child.close()
        self.task: StartTask | None = None
        self.since = 0.0
        self.problems: set[str] = set()

    def send(self, task: StartTask) -> None:
        self.task, self.since = task, time.monotonic()
        self.problems.add(task.problem_key)
        self.conn.send(task)

    def close(self, kill: bool = False) -> None:
        if kill and self.proc.is_alive():
            self.proc.kill()
        else:
            with contextlib.suppress(OSError, BrokenPipeError):
                self.conn.send(None)
        self.proc.join(timeout=5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


class LocalExecutor:
    """Worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes (default: one per CPU core).
    backstop : float
        Seconds beyond a task's own timeout after which its worker is killed [s] (a hang
        outside the solve, e.g. while building the NLP).
    """

    name = "local"

    def __init__(self, workers: int | None = None, backstop: float = 300.0) -> None:
        if workers is not None and (not isinstance(workers, int) or workers < 1):
            raise MotionIdError(f"workers must be a positive integer, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self.backstop = backstop

    def describe(self) -> str:
        """One line for progress and state files."""
        return f"local, {self.workers} worker process(es)"

    @staticmethod
    def _pick(slot: _Slot, pending: deque, slots: list[_Slot]) -> StartTask:
        """Prefer a start of a problem this worker holds, then of a problem no worker holds."""
        held = set().union(*(s.problems for s in slots if s is not slot))
        choice = None
        for t in pending:
            if t.problem_key in slot.problems:
                choice = t
                break
            if choice is None and t.problem_key not in held:
                choice = t
        choice = choice or pending[0]
        pending.remove(choice)
        return choice

    def run(self, tasks: list[StartTask], finish: Finish, tick: Tick | None = None) -> None:
        """Solve ``tasks``; ``finish(task, record)`` in this process as each ends;
        ``tick(running tasks)`` about twice a second."""
        if not tasks:
            return
        methods = mp.get_all_start_methods()
        ctx = mp.get_context("fork" if "fork" in methods else "spawn")
        pending = deque(tasks)
        n_slots = min(self.workers, len(tasks))
        slots = [_Slot(ctx, n_slots > 1) for _ in range(n_slots)]
        try:
            while pending or any(s.task for s in slots):
                for s in slots:
                    if s.task is None and pending:
                        s.send(self._pick(s, pending, slots))
                busy = [s for s in slots if s.task is not None]
                mp_connection.wait([s.conn for s in busy] + [s.proc.sentinel for s in busy],
                                   timeout=0.5)
                for i, s in enumerate(slots):
                    if s.task is None:
                        continue
                    task, rec, replace, lost = s.task, None, False, False
                    if s.conn.poll():
                        try:
                            rec = s.conn.recv()
                        except (EOFError, OSError):
                            lost = True
                    if rec is None and (lost or not s.proc.is_alive()):
                        s.proc.join(timeout=5)
                        rec = failed_record(task, "WorkerDied", "worker process ended with exit "
                                            f"code {s.proc.exitcode} while building or solving")
                        replace = True
                    elif rec is None and time.monotonic() - s.since > task.timeout + self.backstop:
                        rec = failed_record(task, "Timeout", "worker killed after "
                                            f"{task.timeout + self.backstop:.0f} s")
                        replace = True
                    if rec is None:
                        continue
                    s.task = None
                    if replace:
                        s.close(kill=True)
                        slots[i] = _Slot(ctx, n_slots > 1)
                    finish(task, rec)
                if tick is not None:
                    tick([s.task for s in slots if s.task is not None])
        finally:
            for s in slots:
                s.close(kill=s.task is not None)


def _identity(x: Any) -> Any:
    return x


class DaskExecutor:
    """Starts as Dask tasks on a ``distributed`` cluster.

    Parameters
    ----------
    client : distributed.Client
        A connected client; :func:`make_executor` builds one from an address or a cluster.
    owned : list, optional
        Objects (client, cluster) to close with :meth:`close`.
    """

    name = "dask"

    def __init__(self, client: Any, owned: list | None = None) -> None:
        self.client = client
        self.owned = owned or []

    def describe(self) -> str:
        """One line for progress and state files."""
        n = sum(self.client.nthreads().values())
        return f"dask at {self.client.scheduler.address}, {n} worker thread(s)"

    def run(self, tasks: list[StartTask], finish: Finish, tick: Tick | None = None) -> None:
        """Submit all ``tasks``; ``finish(task, record)`` as each ends (see :class:`LocalExecutor`)."""
        from dataclasses import replace

        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        if not tasks:
            return
        shipped: dict[str, Any] = {}
        futures = {}
        for i, t in enumerate(tasks):
            if t.problem_key not in shipped:  # once per problem; recomputable if a worker is lost
                shipped[t.problem_key] = self.client.submit(
                    _identity, t.problem, pure=False, priority=len(tasks) - i + 1,
                    key=f"motionid-problem-{t.problem_id}-{os.getpid()}-{i}")
            light = replace(t, problem=None)
            fut = self.client.submit(execute, light, shipped[t.problem_key], pure=False,
                                     priority=len(tasks) - i,
                                     key=f"motionid-{t.problem_id}-{t.start}-{os.getpid()}-{i}")
            futures[fut] = t
        remaining = set(futures)
        threads, polled = 1, 0.0
        ac = as_completed(list(futures))
        while remaining:
            batch = ac.next_batch(block=False)
            if not batch:
                if tick is not None:
                    if time.monotonic() - polled > 5:
                        threads, polled = max(1, sum(self.client.nthreads().values())), time.monotonic()
                    running = [t for f, t in futures.items() if f in remaining]
                    tick(running[:threads])
                time.sleep(0.2)
                continue
            for fut in batch:
                task = futures[fut]
                try:
                    rec = fut.result()
                except KilledWorker as exc:
                    rec = failed_record(task, "WorkerDied", f"Dask worker died: {exc}")
                except Exception as exc:  # noqa: BLE001 - the study goes on
                    rec = failed_record(task, "Exception", f"{type(exc).__name__}: {exc}")
                remaining.discard(fut)
                fut.release()
                finish(task, rec)
        for f in shipped.values():
            f.release()

    def close(self) -> None:
        """Close the client and any cluster this executor started."""
        for obj in reversed(self.owned):
            with contextlib.suppress(Exception):
                obj.close()


def make_executor(spec: ExecutorSpec, workers: int | None = None, scheduler: str | None = None
                  ) -> LocalExecutor | DaskExecutor:
    """The executor of a study file's ``[executor]`` table, overridden by command-line options.

    Parameters
    ----------
    spec : ExecutorSpec
        The study file's executor.
    workers : int, optional
        ``--workers``: local worker processes (or LocalCluster size).
    scheduler : str, optional
        ``--scheduler``: a Dask scheduler address, or ``"local"`` for a ``LocalCluster``.
    """
    workers = workers or spec.workers
    scheduler = scheduler or spec.scheduler
    kind = "dask" if scheduler and spec.kind == "local" else spec.kind
    if kind == "local":
        return LocalExecutor(workers)
    try:
        import dask
        from distributed import Client
    except ImportError:
        raise MotionIdError(f"executor {kind!r} needs Dask: pip install 'motionid[dask]'") from None
    if kind == "dask":
        if scheduler == "local":
            from distributed import LocalCluster

            # Workers may fork: builds and solves run in children, killed on a hard timeout.
            with dask.config.set({"distributed.worker.daemon": False}):
                cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                       threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
                client = Client(cluster)
            return DaskExecutor(client, owned=[cluster, client])
        try:
            client = Client(scheduler, timeout=30)
        except OSError as exc:
            raise MotionIdError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
        return DaskExecutor(client, owned=[client])
    cluster = jobqueue_cluster(spec)
    cluster.scale(jobs=spec.jobs)
    client = Client(cluster)
    return DaskExecutor(client, owned=[cluster, client])


def jobqueue_cluster(spec: ExecutorSpec) -> Any:
    """A ``dask_jobqueue`` SLURMCluster or PBSCluster from ``spec.cluster`` (not yet scaled)."""
    try:
        import dask_jobqueue
    except ImportError:
        raise MotionIdError(f"executor {spec.kind!r} needs dask-jobqueue: "
                            "pip install 'motionid[dask]'") from None
    cls = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}[spec.kind]
    # Non-daemonic workers may fork: builds and solves then run in children (crash isolation).
    options = {"cores": 1, "processes": 1, "memory": "4GB",
               "job_script_prologue": ["export DASK_DISTRIBUTED__WORKER__DAEMON=False"],
               "scheduler_options": {"dashboard_address": ":0"}, **spec.cluster}
    try:
        return cls(**options)
    except (TypeError, ValueError) as exc:
        raise MotionIdError(f"executor.cluster for {spec.kind}: {exc}") from None
