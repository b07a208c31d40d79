"""Console log lines without tracebacks: one line per problem, the traceback in the log file.

A hook that raises, or a module that fails to import, is logged with its traceback.  On a terminal
that buries the one line that matters (what went wrong, and where in *your* code) under twenty
lines of frames.  The console therefore shows the exception as one line, ``RuntimeError: no device
(my_robot/driver.py:70 in configure_hook)``, and says where the full traceback is; the log file
keeps it whole.  At ``--log-level debug`` (or more) the console shows tracebacks again.
"""

from __future__ import annotations

import logging
import os

from deployer.core.logger import ROOT, OrocosFormatter


class ConsoleFormatter(OrocosFormatter):
    """The Orocos line, with a traceback replaced by one line saying what and where."""

    def __init__(self, traceback_at: str | None) -> None:
        super().__init__()
        #: where the full traceback went (shown to the user), None when it went nowhere
        self.traceback_at = traceback_at

    def format(self, record: logging.LogRecord) -> str:
        exc_info = record.exc_info
        if not exc_info or exc_info[1] is None:
            return super().format(record)
        saved = (record.exc_info, record.exc_text)
        record.exc_info, record.exc_text = None, None  # the record is shared with the file handler
        try:
            line = super().format(record)
        finally:
            record.exc_info, record.exc_text = saved
        from deployer.deployment.failures import exception_line  # only when there is an exception

        where = (
            f"traceback in {self.traceback_at}"
            if self.traceback_at
            else "run with --log-level debug for the traceback"
        )
        return f"{line}: {exception_line(exc_info[1])}; {where}"


def quiet_tracebacks() -> None:
    """Give the console handler(s) of the ``rtt`` logger the one-line formatter.

    A console at Debug or more verbose keeps its tracebacks: then the user asked for detail.
    """
    handlers = logging.getLogger(ROOT).handlers
    log_file = next(
        (os.path.abspath(h.baseFilename) for h in handlers if isinstance(h, logging.FileHandler)), None
    )
    for handler in handlers:
        console = isinstance(handler, logging.StreamHandler) and not isinstance(handler, logging.FileHandler)
        if console and handler.level > logging.DEBUG:
            handler.setFormatter(ConsoleFormatter(log_file))
