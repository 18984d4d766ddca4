"""A live progress bar of a study on stderr: done, failed and running starts, and an ETA.

On a terminal the bar redraws one line; otherwise (a log file, CI) it prints a line when the
counts change, at most every ``log_interval`` seconds.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


def format_seconds(s: float | None) -> str:
    """``"1h02m"``, ``"3m05s"``, ``"42s"``, or ``"?"`` [s]."""
    if s is None or s != s or s == float("inf"):
        return "?"
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class StudyBar:
    """Progress of a study's starts.

    Parameters
    ----------
    total : int
        Starts in the study.
    done, failed : int
        Starts already finished (successfully / not) when this run began.
    stream : file, optional
        Where to draw (default ``sys.stderr``).
    width : int
        Bar width in characters.
    log_interval : float
        Minimum seconds between lines when ``stream`` is not a terminal [s].
    """

    def __init__(self, total: int, done: int = 0, failed: int = 0, stream: TextIO | None = None,
                 width: int = 28, log_interval: float = 5.0) -> None:
        self.total, self.width, self.log_interval = total, width, log_interval
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start_done = done + failed
        self.done, self.failed, self.running = done, failed, 0
        self.t0 = time.monotonic()
        self._last_line, self._last_time = "", 0.0

    def eta(self) -> float | None:
        """Seconds left at this run's rate so far (None before the first finished start)."""
        finished = self.done + self.failed - self.start_done
        left = self.total - self.done - self.failed
        if left <= 0:
            return 0.0
        if finished <= 0:
            return None
        return (time.monotonic() - self.t0) / finished * left

    def line(self) -> str:
        """The current progress line."""
        n = self.done + self.failed
        frac = n / self.total if self.total else 1.0
        fill = int(round(frac * self.width))
        bar = "#" * fill + "-" * (self.width - fill)
        return (f"study [{bar}] {n}/{self.total} ({100 * frac:.0f} %): done {self.done}, "
                f"failed {self.failed}, running {self.running}, "
                f"elapsed {format_seconds(time.monotonic() - self.t0)}, ETA {format_seconds(self.eta())}")

    def update(self, done: int, failed: int, running: int, force: bool = False) -> None:
        """Redraw with new counts."""
        self.done, self.failed, self.running = done, failed, running
        text = self.line()
        now = time.monotonic()
        if self.tty:
            if force or now - self._last_time > 0.2:
                self.stream.write("\r" + text + "\033[K")
                self.stream.flush()
                self._last_time = now
            return
        counts = text.split(", elapsed")[0]
        if force or (counts != self._last_line and now - self._last_time >= self.log_interval):
            print(text, file=self.stream, flush=True)
            self._last_line, self._last_time = counts, now

    def close(self) -> None:
        """Draw the final state and end the line."""
        self.update(self.done, self.failed, 0, force=True)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
