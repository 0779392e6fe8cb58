"""Progress reports: a live line on a terminal, one line every few seconds in a log."""
from __future__ import annotations

import sys
import time


class Progress:
    """Print ``update`` texts to ``stream``: on a terminal redraw one line at most every
    0.5 s; otherwise write a new line at most every ``log_interval`` seconds; quiet: nothing."""

    def __init__(self, stream=None, quiet=False, log_interval=10.0):
        self.stream = stream or sys.stderr
        self.quiet = quiet
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.interval = 0.5 if self.tty else log_interval
        self.last = -1e30

    def update(self, text: str, force=False) -> None:
        if self.quiet:
            return
        now = time.monotonic()
        if not force and now - self.last < self.interval:
            return
        self.last = now
        if self.tty:
            self.stream.write("\r\033[K" + text)
        else:
            self.stream.write(time.strftime("%H:%M:%S ") + text + "\n")
        self.stream.flush()

    def warn(self, text: str) -> None:
        """Print ``text`` on its own line, even when quiet."""
        if self.tty and not self.quiet:
            self.stream.write("\r\033[K")
        self.stream.write(text + "\n")
        self.stream.flush()

    def done(self, text: str) -> None:
        if self.quiet:
            return
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(text + "\n")
        self.stream.flush()
