"""The Dask executor on a LocalCluster: same records as local processes; crashes become records."""

import json
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from motionid.study import load_study, run_study  # noqa: E402
from motionid.study.executors import DaskExecutor, jobqueue_cluster, make_executor  # noqa: E402
from motionid.study.runner import expected_starts  # noqa: E402
from motionid.study.spec import ExecutorSpec  # noqa: E402
from motionid.study.store import ResultStore  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "motionid" / "data" / "wang2020_p5_t3"


def write_study(folder: Path, controllers=('name = "pd"',), starts=2, output="out"):
    ctrl = "\n".join(f"[[controllers]]\n{c}\n" for c in controllers)
    path = folder / f"{output}.toml"
    path.write_text(
        f'output = "{output}"\nstarts = {starts}\nseed = 5\n[solver]\nmax_iter = 200\n'
        f'[[recordings]]\nid = "p5"\npath = "{DATA}"\nmass = 70.56\nheight = 1.79\n'
        f'windows = [[170, 180], [180, 190]]\n{ctrl}')
    return path


def records(out: Path) -> dict:
    plan = json.loads((out / "study.json").read_text())
    return ResultStore(out).scan(expected_starts(plan)).records


@pytest.fixture(scope="module")
def scheduler():
    """A 2-process LocalCluster configured as ``--scheduler local`` configures its own."""
    import dask

    with dask.config.set({"distributed.worker.daemon": False}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=":0")
    yield cluster.scheduler_address
    cluster.close()


def test_dask_gives_the_same_records_as_local_processes(tmp_path, scheduler):
    local = load_study(write_study(tmp_path, output="local"))
    dask_ = load_study(write_study(tmp_path, output="dask"))
    run_study(local, workers=2, progress=False)
    run = run_study(dask_, scheduler=scheduler, progress=False)
    assert (run.total, run.ran, run.done) == (4, 4, 4)
    a, b = records(local.output), records(dask_.output)
    assert a.keys() == b.keys()
    for k in a:
        assert a[k]["initial_parameters"] == b[k]["initial_parameters"]
        np.testing.assert_allclose([b[k]["parameters"][n] for n in a[k]["parameters"]],
                                   list(a[k]["parameters"].values()), rtol=1e-9)
        assert a[k]["iterations"] == b[k]["iterations"]
    # resuming through Dask skips what is there
    assert run_study(dask_, scheduler=scheduler, progress=False).ran == 0


def test_a_start_that_kills_its_dask_worker_is_recorded_and_the_study_goes_on(tmp_path, scheduler):
    spec = load_study(write_study(tmp_path, controllers=(
        'name = "pd"',
        'class = "motionid.study.faults:FaultyPD"\nlabel = "dies"\noptions = {fault = "exit"}',
        'class = "motionid.study.faults:FaultyPD"\nlabel = "raises"\noptions = {fault = "raise"}'),
        starts=1))
    run = run_study(spec, scheduler=scheduler, progress=False)
    assert (run.total, run.done, run.failed) == (6, 2, 4)
    status = {pid.split("__")[2]: r["status"] for (pid, _), r in records(spec.output).items()}
    assert status == {"pd": "Solve_Succeeded", "dies": "WorkerDied", "raises": "Exception"}


def test_scheduler_local_starts_and_closes_its_own_cluster(tmp_path):
    ex = make_executor(ExecutorSpec(), workers=1, scheduler="local")
    try:
        assert isinstance(ex, DaskExecutor) and "1 worker thread" in ex.describe()
    finally:
        ex.close()
    assert ex.client.status == "closed"


def test_jobqueue_cluster_from_the_study_file():
    pytest.importorskip("dask_jobqueue")
    spec = ExecutorSpec(kind="slurm", cluster={"cores": 2, "memory": "3GB", "queue": "short",
                                               "walltime": "01:00:00"}, jobs=3)
    cluster = jobqueue_cluster(spec)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#SBATCH -p short" in script and "#SBATCH -t 01:00:00" in script
    assert "--nthreads 2" in script or "--nworkers 1" in script


def test_a_local_cluster_of_several_workers_gives_each_one_blas_thread():
    """Dask's nanny starts workers with OPENBLAS_NUM_THREADS=1 (its pre-spawn-environ), which
    motionid relies on instead of setting it itself (motionid.core.blas_threads)."""
    ex = make_executor(ExecutorSpec(), workers=2, scheduler="local")
    try:
        env = ex.client.run(lambda: __import__("os").environ.get("OPENBLAS_NUM_THREADS"))
    finally:
        ex.close()
    assert sorted(env.values()) == ["1", "1"]


def test_a_daemonic_dask_worker_that_dies_becomes_a_workerdied_record(tmp_path):
    """Workers that may not fork build and solve in-process; when one dies, Dask gives up on
    the task (here at once: allowed-failures = 0) and the executor records it; the study ends
    normally. (Tasks queued on the same worker share its fate: Dask's allowed-failures decides
    how often they are retried, which is why motionid's own clusters use forking workers.)"""
    import dask

    spec = load_study(write_study(tmp_path, controllers=(
        'class = "motionid.study.faults:FaultyPD"\nlabel = "dies"\noptions = {fault = "exit"}',),
        starts=1))
    with dask.config.set({"distributed.worker.daemon": True,
                          "distributed.scheduler.allowed-failures": 0}):
        cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                           dashboard_address=":0")
    try:
        run = run_study(spec, scheduler=cluster.scheduler_address, progress=False)
    finally:
        cluster.close()
    recs = records(spec.output)
    assert (run.total, run.ran, run.done, run.failed) == (2, 2, 0, 2)
    assert [r["status"] for r in recs.values()] == ["WorkerDied", "WorkerDied"]
    assert all("Dask worker died" in r["message"] for r in recs.values())
