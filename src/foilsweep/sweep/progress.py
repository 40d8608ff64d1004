"""A dependency-free progress line for sweeps: points done and failed, rate and ETA, on stderr."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["EVERY", "Progress", "format_duration"]

#: seconds between progress lines where the stream is not a terminal (``foilsweep sweep --progress-every``)
EVERY = 10.0


def format_duration(seconds: float) -> str:
    """``h:mm:ss`` (or ``?`` when unknown)."""
    if seconds != seconds or seconds == float("inf") or seconds < 0:
        return "?"
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


class Progress:
    """Counts finished points and redraws one line: ``[####....] 12/36 done, 1 failed, 0.8 pt/s, ETA``.

    On a terminal the line is redrawn in place; elsewhere (logs, CI) a line is printed at most every
    ``every`` seconds and at the end. ``skipped`` points (finished by an earlier run) count as done but
    not towards the rate.
    """

    def __init__(
        self,
        total: int,
        skipped: int = 0,
        failed: int = 0,
        enabled: bool = True,
        stream: TextIO | None = None,
        every: float = EVERY,
        width: int = 24,
    ):
        self.total, self.done, self.failed = total, skipped, failed
        self.skipped = skipped
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every, self.width = every, width
        self.start = time.perf_counter()
        self._last = -float("inf")
        self.draw(force=True)

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += int(failed)
        self.draw(force=self.done == self.total)

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        new = self.done - self.skipped
        rate = new / elapsed if elapsed > 0 and new else float("nan")
        eta = (self.total - self.done) / rate if rate == rate and rate > 0 else float("nan")
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(round(frac * self.width))
        rate_text = f"{rate:.2f} pt/s" if rate == rate else "- pt/s"
        return (
            f"[{bar:<{self.width}}] {self.done}/{self.total} done, {self.failed} failed, {rate_text}, "
            f"elapsed {format_duration(elapsed)}, ETA {format_duration(eta)}"
        )

    def draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            self.stream.write("\r" + self.line())
            if self.done == self.total:
                self.stream.write("\n")
        elif force or now - self._last >= self.every:
            self.stream.write(self.line() + "\n")
            self._last = now
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty and self.done != self.total:
            self.stream.write("\n")
            self.stream.flush()
