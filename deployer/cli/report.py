"""How problems reach the user: ``file:line: message`` lines, and one line for a bug.

Input problems (:class:`~deployer.errors.ConfigError`) print their first line, plus the hint, on
stderr and exit 1.  Any other exception is our bug: the user gets one line saying so and where the
traceback went (the log file, or a crash file when no log file is open), never a traceback on the
terminal.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Iterable

import click

from deployer.core.logger import ROOT, OrocosFormatter
from deployer.errors import ConfigError

EXIT_OK = 0
EXIT_DEPLOYMENT_ERROR = 1
EXIT_USAGE = 2


def print_errors(errors: Iterable[ConfigError]) -> None:
    for error in errors:
        click.echo(error.render(), err=True)


def _log_file_handler() -> logging.FileHandler | None:
    for handler in logging.getLogger(ROOT).handlers:
        if isinstance(handler, logging.FileHandler):
            return handler
    return None


def record_bug(exc: BaseException) -> str:
    """Write the traceback where the user can find it; return that place."""
    handler = _log_file_handler()
    if handler is not None:
        record = logging.LogRecord(
            f"{ROOT}.deployer",
            logging.CRITICAL,
            __file__,
            0,
            "internal error (a bug): %s",
            (exc,),
            (type(exc), exc, exc.__traceback__),
        )
        try:
            handler.handle(record)
            handler.flush()
            return os.path.abspath(handler.baseFilename)
        except Exception:
            pass
    import tempfile  # only for a bug, when no log file is open
    import traceback

    text = "".join(traceback.format_exception(exc))
    fd, path = tempfile.mkstemp(prefix="deployer-crash-", suffix=".log")
    with os.fdopen(fd, "w", encoding="utf-8") as out:
        out.write(OrocosFormatter().formatTime(logging.makeLogRecord({})) + "\n" + text)
    return path


def report_bug(exc: BaseException) -> None:
    where = record_bug(exc)
    lines = str(exc).strip().splitlines()
    click.echo(
        f"deployer: internal error (this is a bug): {type(exc).__name__}: {lines[0] if lines else ''}; "
        f"the traceback was written to {where}",
        err=True,
    )
    sys.stderr.flush()
