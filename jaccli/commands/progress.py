"""One progress display for every long run: ``--batch``, ``--search``, ``--symbolic``.

:class:`Progress` draws a rich progress line on stderr, but only when stderr is a
terminal (never in a pipe, a log file or the tests) and only once the run has taken
``delay`` seconds, so quick runs print nothing at all. rich is imported only then.

    with Progress("configurations", unit="lines", total=None) as bar:
        for ...:
            bar.update(done=lines_so_far, fraction=bytes_read / size)

``update`` is cheap (a clock read) until the line is shown. A known ``total`` (or a
``fraction``) gives a bar and a percentage; without it the line shows the count, the
rate and the elapsed time (``count=False`` leaves the count and rate out).
"""

from __future__ import annotations

import sys
import time
from typing import Any

DELAY = 2.0  # seconds before a progress line appears


class Progress:
    """A lazily shown progress line on stderr (see the module docstring)."""

    def __init__(self, what: str, unit: str = "", total: float | None = None, delay: float = DELAY,
                 stream=None, enabled: bool | None = None, count: bool = True):
        self.what, self.unit, self.total, self.delay, self.count = what, unit, total, delay, count
        self.stream = stream or sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.start = time.monotonic()
        self.done = 0.0
        self._bar: Any = None  # a rich Progress once shown (rich is imported only then)
        self._task: Any = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def update(self, done: float | None = None, advance: float = 0.0, fraction: float | None = None,
               what: str | None = None) -> None:
        """Record progress: ``done`` so far (or ``advance`` by), optionally the ``fraction``
        of the whole run done (for a bar when the count's total is unknown)."""
        self.done = self.done + advance if done is None else done
        if what is not None:
            self.what = what
        if not self.enabled:
            return
        if self._bar is None:
            if time.monotonic() - self.start < self.delay:
                return
            self._show()
        if fraction is None and self.total:
            fraction = self.done / self.total
        elapsed = time.monotonic() - self.start
        fields = {"count": self.done, "description": self.what, "elapsed": f"{int(elapsed // 60)}:{elapsed % 60:04.1f}",
                  "rate": f"{self.done / elapsed:,.0f}{self._unit}/s" if elapsed > 0 else ""}
        if fraction is not None:
            fields.update(total=1.0, completed=min(max(fraction, 0.0), 1.0))
        self._bar.update(self._task, **fields)

    def _show(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, TaskProgressColumn, TextColumn
        from rich.progress import Progress as RichProgress

        self._unit = f" {self.unit}" if self.unit else ""
        counts = [TextColumn("{task.fields[count]:,.0f}" + self._unit), TextColumn("{task.fields[rate]}")]
        self._bar = RichProgress(TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(),
                                 *(counts if self.count else []), TextColumn("{task.fields[elapsed]}"),
                                 console=Console(file=self.stream), transient=True)
        self._bar.start()
        self._task = self._bar.add_task(self.what, total=None, count=0, rate="", elapsed="")

    def close(self) -> None:
        """Remove the line (it is transient); nothing to do when it never appeared."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
