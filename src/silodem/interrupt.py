"""Ctrl-C (SIGINT) and SIGTERM (a batch system's time limit) acted on between two chunks,
never inside a numba kernel: an interrupt there surfaces as a SystemError of the dispatcher,
with dozens of lines of traceback, and leaves the state half updated."""
from __future__ import annotations

import signal
import threading


class Interrupted(KeyboardInterrupt):
    """A fill or run stopped by a signal; the message says what is kept and how to go on;
    ``code`` is the exit status (128 + the signal number)."""

    def __init__(self, message: str, signum=signal.SIGINT):
        super().__init__(message)
        self.code = 128 + int(signum or signal.SIGINT)


class Deferred:
    """Context in which SIGINT and SIGTERM only set ``signum`` (a second one raises
    KeyboardInterrupt at once); the caller checks ``signum`` at safe points."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.signum = None
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = {s: signal.signal(s, self._note) for s in self.SIGNALS}
        return self

    def __exit__(self, *exc):
        for s, handler in self._old.items():
            signal.signal(s, handler)
        return False

    def _note(self, signum, frame):
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum


class Checked:
    """A Progress whose ``update`` (called between chunks) raises KeyboardInterrupt once
    ``deferred`` has noted a signal; everything else is the wrapped Progress's."""

    def __init__(self, progress, deferred: Deferred):
        self._progress = progress
        self._deferred = deferred

    def update(self, text: str, force=False) -> None:
        if self._deferred.signum is not None:
            raise KeyboardInterrupt
        self._progress.update(text, force)

    def __getattr__(self, name):
        return getattr(self._progress, name)
