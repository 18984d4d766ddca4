"""Starts that run side by side get one BLAS thread each (motionid.core.blas_threads)."""

import ctypes
import dataclasses
import sys

import pytest

from motionid.core.blas_threads import limit_blas_threads, loaded_openblas
from motionid.core.multistart import run_starts, start_parameters
from motionid.errors import MotionIdError

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc/self/maps")


def casadi_openblas():
    """CasADi's bundled OpenBLAS as loaded by IPOPT's MUMPS, or None."""
    libs = [p for p in loaded_openblas() if "casadi" in p.name]
    return ctypes.CDLL(str(libs[0])) if libs else None


@pytest.mark.parametrize("threads", [0, -1, 1.5, True, "1"])
def test_a_thread_count_that_is_not_a_positive_integer_is_refused_by_value(threads):
    with pytest.raises(MotionIdError, match=f"BLAS threads must be a positive integer, got {threads!r}"):
        limit_blas_threads(threads)


@linux_only
def test_the_loaded_openblas_is_set_and_reports_the_count(small):
    pb, tp = small
    tp.solve(start_parameters(pb, 0, 0))  # loads IPOPT, MUMPS and its BLAS
    lib = casadi_openblas()
    if lib is None:
        pytest.skip("this CasADi build has no bundled OpenBLAS")
    before = int(lib.openblas_get_num_threads())
    try:
        assert 1 in limit_blas_threads(1)
        assert lib.openblas_get_num_threads() == 1  # the very library MUMPS calls
    finally:
        lib.openblas_set_num_threads(before)
    assert lib.openblas_get_num_threads() == before


@linux_only
@pytest.mark.parametrize("workers, expected", [(2, 1), (1, None)])
def test_starts_side_by_side_get_one_thread_and_a_lone_start_keeps_the_default(
        small, workers, expected):
    pb, tp = small
    tp.solve(start_parameters(pb, 0, 0))
    lib = casadi_openblas()
    if lib is None:
        pytest.skip("this CasADi build has no bundled OpenBLAS")
    default = int(lib.openblas_get_num_threads())
    real = tp.solve

    def solve(p0, seed=0, states=None):  # runs in the forked child: report its BLAS threads
        sol = real(p0, seed=seed, states=states)
        return dataclasses.replace(sol, message=str(int(casadi_openblas().openblas_get_num_threads())))

    tp.solve = solve
    try:
        sols = run_starts(pb, [(s, start_parameters(pb, 0, s)) for s in range(2)], workers=workers,
                          transcribed=tp)
    finally:
        tp.solve = real
    assert [s.message for s in sols] == [str(expected or default)] * 2
    assert all(s.success for s in sols)
    assert lib.openblas_get_num_threads() == default  # the parent's own count is untouched


@linux_only  # the patched execute reaches the workers only through fork
@pytest.mark.parametrize("workers, expected", [(2, "1"), (1, None)])
def test_local_study_workers_side_by_side_get_one_thread(monkeypatch, workers, expected):
    import os
    from types import SimpleNamespace

    from motionid.study import executors

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)

    def report(task):  # runs in the worker process
        lib = casadi_openblas()
        return {"env": os.environ.get("OPENBLAS_NUM_THREADS"),
                "threads": None if lib is None else int(lib.openblas_get_num_threads())}

    monkeypatch.setattr(executors, "execute", report)
    records = []
    tasks = [SimpleNamespace(problem_key=f"p{i}", timeout=60.0) for i in range(2)]
    executors.LocalExecutor(workers).run(tasks, lambda task, rec: records.append(rec))
    assert [r["env"] for r in records] == [expected] * 2
    if expected is not None:
        assert all(r["threads"] in (None, 1) for r in records)
    assert "OPENBLAS_NUM_THREADS" not in os.environ  # the study process itself is untouched
