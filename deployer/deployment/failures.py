"""Why a component refused: the error it logged, or the exception its hook raised, as one line.

The core guards every hook: an exception is logged (with its traceback) and the lifecycle call
returns False.  The deployer then knows *that* configure() failed but not *why*; a user reading
"returns false in configure()" has to go and find the log.  :func:`capture_failures` listens to
the component's own logger while the deployer calls it, so the report can say what the component
said: ``RuntimeError: no device (my_robot/driver.py:70 in configure_hook)``.
"""

from __future__ import annotations

import logging
import os
import traceback
from collections.abc import Iterator
from contextlib import contextmanager


def exception_line(exc: BaseException) -> str:
    """``Type: message (file:line in function)``, naming the innermost frame in a real file."""
    text = str(exc).strip().splitlines()
    line = f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
    if isinstance(exc, SyntaxError):
        return line  # its message names the file and line; the frames are the importer's
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if not f.filename.startswith("<")]
    if frames:
        frame = frames[-1]
        line += f" ({_short(frame.filename)}:{frame.lineno} in {frame.name})"
    return line


def _short(path: str) -> str:
    try:
        relative = os.path.relpath(path)
    except ValueError:  # another drive
        return path
    return path if relative.startswith(os.pardir + os.sep) else relative


class _LastError(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.ERROR)
        self.reason: str | None = None

    def emit(self, record: logging.LogRecord) -> None:
        try:
            reason = record.getMessage()
        except Exception:  # a broken log call must not break the deployer
            return
        exc = record.exc_info[1] if record.exc_info else None
        self.reason = f"raised {exception_line(exc)}" if exc is not None else reason


class Failures:
    """What a component logged at Error or above while it was being called (the last such line)."""

    def __init__(self, handler: _LastError) -> None:
        self._handler = handler

    @property
    def reason(self) -> str | None:
        return self._handler.reason


@contextmanager
def capture_failures(logger: logging.Logger) -> Iterator[Failures]:
    handler = _LastError()
    logger.addHandler(handler)
    try:
        yield Failures(handler)
    finally:
        logger.removeHandler(handler)
