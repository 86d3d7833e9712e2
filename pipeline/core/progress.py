"""Progress display for long solves: a live line on a terminal, quiet otherwise.

When standard error is not a terminal (Make logs, CI) only the start and the end
of each task are printed, with the elapsed wall time.
"""

from __future__ import annotations

import sys
import threading
import time

import psutil


class Progress:
    """Report progress of ``total`` steps of a task called ``label``.

    Use as a context manager and call :meth:`update` after each step.
    """

    def __init__(
        self, label: str, total: int | None = None, stream=None, min_interval_s: float = 0.2
    ):
        self.label = label
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.done = 0
        self.min_interval_s = min_interval_s
        self._last = 0.0

    def __enter__(self) -> Progress:
        self.t0 = time.perf_counter()
        if not self.tty:
            print(f"[{self.label}] started", file=self.stream, flush=True)
        return self

    def update(self, n: int = 1, note: str = "") -> None:
        """Advance by ``n`` steps; redraw at most every ``min_interval_s``."""
        self.done += n
        if not self.tty:
            return
        now = time.perf_counter()
        if now - self._last < self.min_interval_s and (
            self.total is None or self.done < self.total
        ):
            return
        self._last = now
        frac = f"{self.done}/{self.total}" if self.total else f"{self.done}"
        print(
            f"\r[{self.label}] {frac} {note} ({now - self.t0:.1f} s)\033[K",
            end="",
            file=self.stream,
            flush=True,
        )

    def __exit__(self, exc_type, exc, tb) -> None:
        dt = time.perf_counter() - self.t0
        status = "failed" if exc_type else "done"
        lead = "\n" if self.tty else ""
        print(f"{lead}[{self.label}] {status} in {dt:.1f} s", file=self.stream, flush=True)


class PeakMemory:
    """Peak resident memory (GB) of this process and its children while the block runs.

    A background thread samples the summed RSS of the process tree every
    ``interval_s`` (psutil), so forked workers (pipeline.piezo.cyclic.fork_map)
    are counted, which ``getrusage(RUSAGE_SELF)`` misses. Use as a context
    manager; read :attr:`peak_gb` afterwards.
    """

    def __init__(self, interval_s: float = 0.1):
        self.interval_s = interval_s
        self.peak_gb = 0.0

    def _sample(self) -> None:
        me = psutil.Process()
        while not self._stop.is_set():
            total = 0
            for p in [me, *me.children(recursive=True)]:
                try:
                    total += p.memory_info().rss
                except psutil.Error:
                    pass
            self.peak_gb = max(self.peak_gb, total / 1e9)
            self._stop.wait(self.interval_s)

    def __enter__(self) -> PeakMemory:
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self._stop.set()
        self._thread.join()
