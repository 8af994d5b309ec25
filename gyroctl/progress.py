"""Progress of long work, on standard error: the project's one progress helper.

A :class:`Progress` counts steps of a job and writes a line such as
``rate: noise record 3/12 (25 %, 4.1 s, about 12 s left)`` to standard error, at most
every ``interval`` seconds and at the end. Library functions take an optional
``progress`` (``None``: silent); the command line passes one.
"""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """Count a job's steps and report them on a stream.

    Parameters
    ----------
    label : str
        What is running (``"rate"``).
    total : int
        The number of steps the job has.
    stream : file-like, optional
        Where lines go; default standard error.
    interval : float, optional
        Least time between two lines [s] (the last line always shows).
    """

    def __init__(self, label: str, total: int, *, stream=None, interval: float = 1.0):
        self.label = label
        self.total = max(int(total), 1)
        self.done = 0
        self.stream = stream
        self.interval = interval
        self._start = time.perf_counter()
        self._last = -float("inf")

    def start(self, total: float) -> None:
        """Restart the count for a job of ``total`` steps (a study that knows its work).

        Parameters
        ----------
        total : float
            The job's size, in any unit the steps share (time units simulated, say).
        """
        self.total = max(float(total), 1e-300)
        self.done = 0
        self._start = time.perf_counter()
        self._last = -float("inf")

    def step(self, what: str = "", n: float = 1) -> None:
        """Count ``n`` steps done, and report when due.

        Parameters
        ----------
        what : str, optional
            The stage that finished (``"noise record"``).
        n : float, optional
            How many steps it was.
        """
        self.done = min(self.done + n, self.total)
        now = time.perf_counter()
        if now - self._last < self.interval and self.done < self.total:
            return
        self._last = now
        elapsed = now - self._start
        left = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        tail = f", about {left:.0f} s left" if self.done < self.total else ""
        stage = f" {what}" if what else ""
        stream = self.stream or sys.stderr
        count = (f"{self.done:g}/{self.total:g}" if float(self.total).is_integer()
                 and float(self.done).is_integer() else "")
        print(f"{self.label}:{stage} {count + ' ' if count else ''}"
              f"({100 * self.done / self.total:.0f} %, {elapsed:.1f} s{tail})",
              file=stream, flush=True)
