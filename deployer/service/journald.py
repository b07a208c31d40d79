"""Log lines that journald files under the right priority.

When systemd connects stderr to the journal it reads a ``<N>`` prefix on each line as the syslog
priority (``SyslogLevelPrefix=yes``, the default).  Without it every line, a Fatal one included,
lands at the unit's default priority and ``journalctl -p err`` finds nothing.  Each physical line
gets the prefix, so a traceback's continuation lines keep the priority of the record.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Mapping
from typing import TextIO

from deployer.core.logger import LogLevel, orocos_level_of

#: Orocos level -> syslog priority (0 emerg .. 7 debug).
SYSLOG_PRIORITY: dict[LogLevel, int] = {
    LogLevel.Never: 2,
    LogLevel.Fatal: 2,
    LogLevel.Critical: 2,
    LogLevel.Error: 3,
    LogLevel.Warning: 4,
    LogLevel.Info: 6,
    LogLevel.Debug: 7,
    LogLevel.RealTime: 7,
}


def priority_of(record: logging.LogRecord) -> int:
    return SYSLOG_PRIORITY[orocos_level_of(record.levelno)]


def stderr_is_journal(environ: Mapping[str, str] | None = None, stream: TextIO | None = None) -> bool:
    """Is our stderr the journal stream systemd gave us?

    systemd sets ``JOURNAL_STREAM=<device>:<inode>`` of that stream.  A child that redirected its
    stderr elsewhere inherits the variable, so the identity is compared when it can be read.
    """
    env = os.environ if environ is None else environ
    raw = env.get("JOURNAL_STREAM", "").strip()
    if not raw:
        return False
    target = stream or sys.stderr
    try:
        dev_text, ino_text = raw.split(":", 1)
        st = os.fstat(target.fileno())
    except (ValueError, OSError, AttributeError):
        return True  # set but unreadable: trust the manager that set it
    try:
        return st.st_dev == int(dev_text) and st.st_ino == int(ino_text)
    except ValueError:
        return True


class JournaldPriorityHandler(logging.StreamHandler):  # type: ignore[type-arg]
    """A stream handler that prefixes every line with ``<priority>``."""

    def format(self, record: logging.LogRecord) -> str:
        prefix = f"<{priority_of(record)}>"
        return "\n".join(prefix + line for line in super().format(record).split("\n"))
