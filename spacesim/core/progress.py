"""Progress of a long job on stderr: a bar in a terminal (tqdm), lines when the stream is piped or a file.

A bar of carriage returns is noise in a log, and silence for minutes looks like a hang: so where the
stream is not a terminal, :class:`LineProgress` writes one plain line at the start, then one every
``every_s`` seconds, and one at the end — done, total, percentage and the time left at the rate so far::

    replay: 0/900 frames
    replay: 212/900 frames (24%), 22 s left
    replay: 900/900 frames (100%), done in 29 s

>>> import io
>>> t = [0.0]
>>> out = io.StringIO()
>>> with LineProgress(10, "replay", out, every_s=5.0, clock=lambda: t[0]) as p:
...     for _ in range(10):
...         t[0] += 1.0
...         p.update()
>>> print(out.getvalue(), end="")
replay: 0/10 frames
replay: 5/10 frames (50%), 5 s left
replay: 10/10 frames (100%), done in 10 s
"""
from __future__ import annotations

import sys
import time
from collections.abc import Callable
from types import TracebackType
from typing import IO, Any

__all__ = ["LineProgress", "format_seconds", "progress"]


def format_seconds(seconds: float) -> str:
    """``"42 s"``, ``"3 min 05 s"``, ``"2 h 14 min"``.

    >>> format_seconds(41.6), format_seconds(185.0), format_seconds(8040.0)
    ('42 s', '3 min 05 s', '2 h 14 min')
    """
    t = max(0, round(seconds))
    if t < 60:
        return f"{t} s"
    if t < 3600:
        return f"{t // 60} min {t % 60:02d} s"
    return f"{t // 3600} h {(t % 3600) // 60} min"


class LineProgress:
    """Progress as whole lines (module docstring); ``update``/``close`` like a tqdm bar."""

    def __init__(self, total: int, desc: str, stream: IO[str], unit: str = "frames", every_s: float = 5.0,
                 clock: Callable[[], float] | None = None) -> None:
        self.total, self.desc, self.stream, self.unit = int(total), desc, stream, unit
        self.every_s = every_s
        self.clock: Callable[[], float] = clock if clock is not None else time.monotonic
        self.n = 0
        self._start = self.clock()
        self._last = self._start
        self._closed = False
        self._say(f"{self.desc}: 0/{self.total} {self.unit}")

    def _say(self, line: str) -> None:
        self.stream.write(line + "\n")
        self.stream.flush()

    def update(self, n: int = 1) -> None:
        self.n += n
        now = self.clock()
        if self.n >= self.total:
            self.close()
        elif now - self._last >= self.every_s:
            self._last = now
            rate = self.n / max(now - self._start, 1e-9)
            left = (self.total - self.n) / rate
            pct = 100.0 * self.n / max(self.total, 1)
            self._say(f"{self.desc}: {self.n}/{self.total} {self.unit} ({pct:.0f}%), {format_seconds(left)} left")

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self.n >= self.total:
            took = format_seconds(self.clock() - self._start)
            self._say(f"{self.desc}: {self.n}/{self.total} {self.unit} (100%), done in {took}")
        else:
            self._say(f"{self.desc}: stopped at {self.n}/{self.total} {self.unit}")

    def __enter__(self) -> LineProgress:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def progress(total: int, desc: str, stream: IO[str] | None = None, unit: str = "frame") -> Any:
    """A tqdm bar on a terminal, else :class:`LineProgress` (``stream`` defaults to stderr)."""
    out = sys.stderr if stream is None else stream
    isatty = getattr(out, "isatty", None)
    if callable(isatty) and isatty():
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, unit=unit, file=out, leave=False, dynamic_ncols=True)
    return LineProgress(total, desc, out, unit=f"{unit}s")
