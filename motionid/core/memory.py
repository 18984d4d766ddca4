"""Memory a computation will need, checked against what the machine has before building it.

A setting off by orders of magnitude (``--nodes-per-second 1e6``, ``--points 200``) used to
grow until the kernel killed the process, tens of gigabytes later. Each family estimates the
memory of what it is about to build (a lower bound, calibrated on measured runs) and calls
:func:`check_memory`, which refuses with the setting, the estimate and the memory available.
"""

from __future__ import annotations

import os

from motionid.errors import MotionIdError

GIB = 2.0 ** 30


def available_bytes() -> int | None:
    """Memory available to a new computation [bytes]: ``MemAvailable`` of ``/proc/meminfo``
    (Linux), else the free physical pages; None where neither can be read."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(estimate: float, setting: str, what: str) -> None:
    """Refuse a computation whose memory ``estimate`` [bytes] exceeds what is available.

    Parameters
    ----------
    estimate : float
        Bytes the computation needs at least.
    setting : str
        The setting and value that decide its size, for the message
        (``"nodes per second 1e+06"``).
    what : str
        What would be built (``"2e+07 collocation nodes"``).

    Raises
    ------
    MotionIdError
        Naming the setting, the estimate and the available memory [GiB].
    """
    avail = available_bytes()
    if avail is not None and estimate > avail:
        raise MotionIdError(
            f"{setting}: {what} need at least {estimate / GIB:.3g} GiB of memory, "
            f"{avail / GIB:.3g} GiB are available; lower the setting")
