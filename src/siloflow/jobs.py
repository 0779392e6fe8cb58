"""What every workflow job's script shares: its log file, which receives its errors."""
from __future__ import annotations

import contextlib
import sys
import traceback

from silodem.cli import describe


@contextlib.contextmanager
def logged(path):
    """Context for a workflow job: yields its log file (new), with stderr sent there
    too; an error lands in it as the CLI's one line (a traceback if unexpected) and is raised
    again, so the job fails with its cause in its log."""
    with open(path, "w") as log:
        old, sys.stderr = sys.stderr, log
        try:
            yield log
        except BaseException as exc:
            text, _ = describe(exc)
            if isinstance(exc, SystemExit):
                text = str(exc.code)
            log.write((text or traceback.format_exc()).rstrip("\n") + "\n")
            raise
        finally:
            sys.stderr = old
