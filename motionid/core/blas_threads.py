"""The thread count of the BLAS that IPOPT's linear solver (MUMPS) calls.

CasADi's wheels bundle their own OpenBLAS (``libcasadi-tp-openblas``), which starts one thread
per core. With one start at a time that helps a little; with one start per core it hurts: each
start's second thread spins on a core that another start needs. Measured on the bundled
recording, NNTD on 100 s, 20 IPOPT iterations, 2-core machine (2026-12-14,
``benchmarks/blas_threads.py``): alone, 52.3 s with the default threads and 53.9 s with one;
two starts side by side (``identify(..., workers=2)``), 70.6 s each with the default threads
and 53.9 s with one (medians of 6), and the default's second thread spent 24 s of a 45 s
search-direction time in the kernel.

:func:`limit_blas_threads` sets the count at run time in the library that is loaded, so it
works in a forked child, whose library was loaded (and its thread count read from
``OPENBLAS_NUM_THREADS``) by the parent; it also sets ``OPENBLAS_NUM_THREADS`` for a library
loaded later and for this process's children. Starts side by side in one ``identify``
(``workers > 1``) and the workers of a local study (``--workers N``, N > 1) use it; the Dask
clusters that a study builds (``--scheduler local`` with several workers, SLURM and PBS jobs)
set ``OPENBLAS_NUM_THREADS=1`` in their workers' environment. On a Dask cluster of your own,
set it in the workers' environment when a node runs one worker per core.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

from motionid.errors import MotionIdError

#: The bundled OpenBLAS's file name contains this.
OPENBLAS_MARK = "openblas"


def loaded_openblas() -> list[Path]:
    """Files of the OpenBLAS libraries mapped into this process (Linux; elsewhere empty)."""
    maps = Path("/proc/self/maps")
    try:
        lines = maps.read_text().splitlines()
    except OSError:
        return []
    found: dict[str, None] = {}
    for line in lines:
        parts = line.split(maxsplit=5)
        if len(parts) == 6 and OPENBLAS_MARK in Path(parts[5]).name and ".so" in parts[5]:
            found.setdefault(parts[5].strip(), None)
    return [Path(p) for p in found]


def limit_blas_threads(threads: int) -> list[int]:
    """Set every loaded OpenBLAS, and any loaded later (``OPENBLAS_NUM_THREADS``), to
    ``threads`` threads.

    Parameters
    ----------
    threads : int
        Threads per BLAS call (>= 1).

    Returns
    -------
    list of int
        The thread count each loaded OpenBLAS reports afterwards (empty if none is loaded or
        this is not Linux).

    Raises
    ------
    MotionIdError
        If ``threads`` is not a positive integer.
    """
    if not isinstance(threads, int) or isinstance(threads, bool) or threads < 1:
        raise MotionIdError(f"BLAS threads must be a positive integer, got {threads!r}")
    os.environ["OPENBLAS_NUM_THREADS"] = str(threads)
    counts = []
    for path in loaded_openblas():
        try:
            lib = ctypes.CDLL(str(path))  # already loaded: the same handle, not a second copy
            lib.openblas_set_num_threads(ctypes.c_int(threads))
            counts.append(int(lib.openblas_get_num_threads()))
        except (OSError, AttributeError):
            continue
    return counts
