"""The Orocos logger on top of Python's ``logging``.

Orocos levels map onto stdlib levels so that any stdlib handler (journald, syslog, a test's
caplog) plugs in unchanged.  Loggers live under the ``rtt`` namespace and the part after ``rtt.`` is
the *origin* printed between brackets, as in the seed's ``0.016 [ Info   ][Hello] message``.

Console level: ``ORO_LOGLEVEL`` 0-7 (default 4, Warning; negative switches logging off).  The log
file (``ORO_LOGFILE``, default ``orocos.log``) always receives Info and above, more if the console
is more verbose: Orocos "can not lower it below Info".
"""

from __future__ import annotations

import logging
import os
import re
import sys
import time
from collections.abc import Mapping
from enum import IntEnum
from typing import TextIO

ROOT = "rtt"
_INTEGER = re.compile(r"[+-]?[0-9]+")
#: Log time stamps count from process start (well, from the first import), as Orocos' do.
_START_WALL = time.time()


class LogLevel(IntEnum):
    """Orocos level numbers, as used by ``ORO_LOGLEVEL`` and ``--log-level``."""

    Never = 0
    Fatal = 1
    Critical = 2
    Error = 3
    Warning = 4
    Info = 5
    Debug = 6
    RealTime = 7


#: Orocos level -> stdlib level.  Fatal sits above CRITICAL so both are distinguishable.
STDLIB_LEVEL: dict[LogLevel, int] = {
    LogLevel.Never: logging.CRITICAL + 100,
    LogLevel.Fatal: logging.CRITICAL + 5,
    LogLevel.Critical: logging.CRITICAL,
    LogLevel.Error: logging.ERROR,
    LogLevel.Warning: logging.WARNING,
    LogLevel.Info: logging.INFO,
    LogLevel.Debug: logging.DEBUG,
    LogLevel.RealTime: 5,
}
FATAL = STDLIB_LEVEL[LogLevel.Fatal]
REALTIME = STDLIB_LEVEL[LogLevel.RealTime]
logging.addLevelName(FATAL, "Fatal")
logging.addLevelName(REALTIME, "RealTime")

#: The level column exactly as RTT 1.6's Logger prints it (always ten characters).
PREFIX: dict[LogLevel, str] = {
    LogLevel.Never: "[ Never  ]",
    LogLevel.Fatal: "[ FATAL  ]",
    LogLevel.Critical: "[CRITICAL]",
    LogLevel.Error: "[ ERROR  ]",
    LogLevel.Warning: "[ Warning]",
    LogLevel.Info: "[ Info   ]",
    LogLevel.Debug: "[ Debug  ]",
    LogLevel.RealTime: "[RealTime]",
}


def orocos_level_of(stdlib_level: int) -> LogLevel:
    """The Orocos level a stdlib level falls in (for journald priorities and the console)."""
    for level in LogLevel:  # Fatal first: stdlib numbers fall as Orocos numbers rise
        if level is not LogLevel.Never and stdlib_level >= STDLIB_LEVEL[level]:
            return level
    return LogLevel.RealTime


def parse_level(text: str | int) -> LogLevel:
    """Accept a number 0-7 or a name (case-insensitive); raise ValueError naming what is valid."""
    names = ", ".join(f"{int(level)} {level.name}" for level in LogLevel)
    if isinstance(text, bool) or not isinstance(text, (int, str)):
        raise ValueError(f"did not understand log level {text!r}: expected a number or a name ({names})")
    if isinstance(text, int):
        if 0 <= text <= 7:
            return LogLevel(text)
        raise ValueError(f"log level {text} is out of range: expected 0 (Never) to 7 (RealTime)")
    word = text.strip()
    if _INTEGER.fullmatch(word):
        return parse_level(int(word))
    for level in LogLevel:
        if level.name.lower() == word.lower():
            return level
    raise ValueError(f"did not understand log level {text!r}: expected a number or a name ({names})")


class OrocosFormatter(logging.Formatter):
    """``<seconds since start> [ <Level> ][<origin>] <message>``, tracebacks on following lines."""

    def format(self, record: logging.LogRecord) -> str:
        origin = record.name[len(ROOT) + 1 :] if record.name.startswith(ROOT + ".") else record.name
        prefix = PREFIX[orocos_level_of(record.levelno)]
        line = f"{record.created - _START_WALL:.3f} {prefix}[{origin}] {record.getMessage()}"
        if record.exc_info:
            line += "\n" + self.formatException(record.exc_info)
        if record.stack_info:
            line += "\n" + self.formatStack(record.stack_info)
        return line


def get_logger(origin: str) -> logging.Logger:
    """The logger whose lines show ``[origin]``."""
    return logging.getLogger(f"{ROOT}.{origin}")


_installed: list[logging.Handler] = []


def console_level_from_env(environ: Mapping[str, str] | None = None) -> tuple[LogLevel | None, str | None]:
    """Read ORO_LOGLEVEL: (level, or None when logging is off; a problem to log as an error, or None).

    As in RTT 1.6: unset means 4 (Warning); a negative number switches logging off; a value that is
    not an integer is reported and the default is used.  Unlike 1.6 (which maps 7 to Debug), 7 means
    RealTime, and numbers above 7 are reported and clamped.
    """
    env = os.environ if environ is None else environ
    raw = env.get("ORO_LOGLEVEL")
    if raw is None or raw.strip() == "":
        return LogLevel.Warning, None
    try:
        number = int(raw.strip())
    except ValueError:
        return LogLevel.Warning, (
            f"ORO_LOGLEVEL={raw!r} is not an integer: expected 0 (Never) to 7 (RealTime), or negative to "
            "switch logging off; using 4 (Warning)"
        )
    if number < 0:
        return None, None
    if number > 7:
        return LogLevel.RealTime, f"ORO_LOGLEVEL={number} is above 7 (RealTime); using 7 (RealTime)"
    return LogLevel(number), None


def setup_logging(
    console_level: LogLevel | None = None,
    *,
    log_file: str | None = None,
    console: bool = True,
    stream: TextIO | None = None,
    file_logging: bool = True,
    environ: Mapping[str, str] | None = None,
    console_handler: logging.Handler | None = None,
) -> logging.Logger:
    """Install the console and file handlers on the ``rtt`` logger (idempotent).

    ``console_level`` overrides ``ORO_LOGLEVEL`` (as ``--log-level`` does).  ``console_handler``
    replaces the plain stream handler, e.g. by one that adds journald priorities.
    """
    env = os.environ if environ is None else environ
    env_level, problem = console_level_from_env(env)
    level = console_level if console_level is not None else env_level
    shutdown_logging()
    root = logging.getLogger(ROOT)
    formatter = OrocosFormatter()
    lowest = logging.CRITICAL + 100
    if console and level is not None and level is not LogLevel.Never:
        handler = console_handler or logging.StreamHandler(stream or sys.stderr)
        handler.setLevel(STDLIB_LEVEL[level])
        handler.setFormatter(formatter)
        root.addHandler(handler)
        _installed.append(handler)
        lowest = min(lowest, STDLIB_LEVEL[level])
    if file_logging and level is not None:
        path = log_file or env.get("ORO_LOGFILE") or "orocos.log"
        file_level = min(STDLIB_LEVEL[LogLevel.Info], STDLIB_LEVEL[level])
        fhandler = logging.FileHandler(path, delay=True, encoding="utf-8")
        fhandler.setLevel(file_level)
        fhandler.setFormatter(formatter)
        root.addHandler(fhandler)
        _installed.append(fhandler)
        lowest = min(lowest, file_level)
    root.setLevel(lowest)
    log = get_logger("Logger")
    # The file is appended to across runs (a crashed run's lines must survive the restart), so each
    # run says where it begins; the times after it count from this process's start.
    started = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(_START_WALL))
    log.info("Logging started: process %d, time 0.000 = %s", os.getpid(), started)
    if problem:
        log.error(problem)
    return root


def shutdown_logging() -> None:
    """Flush and remove what :func:`setup_logging` installed."""
    root = logging.getLogger(ROOT)
    for handler in _installed:
        root.removeHandler(handler)
        handler.close()
    _installed.clear()
    root.setLevel(logging.NOTSET)  # hand the level back to whoever configured logging before us
    root.propagate = True
