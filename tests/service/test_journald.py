from __future__ import annotations

import io
import logging
import os

import pytest

from deployer.core.logger import STDLIB_LEVEL, LogLevel, OrocosFormatter
from deployer.service.journald import JournaldPriorityHandler, stderr_is_journal


def _emit(level: LogLevel, message: str, exc: bool = False) -> str:
    stream = io.StringIO()
    handler = JournaldPriorityHandler(stream)
    handler.setFormatter(OrocosFormatter())
    exc_info = None
    if exc:
        try:
            raise ValueError("boom")
        except ValueError as error:
            exc_info = (ValueError, error, error.__traceback__)
    record = logging.LogRecord("rtt.Plant", STDLIB_LEVEL[level], __file__, 1, message, (), exc_info)
    handler.emit(record)
    return stream.getvalue()


@pytest.mark.parametrize(
    ("level", "priority"),
    [
        (LogLevel.Fatal, 2),
        (LogLevel.Critical, 2),
        (LogLevel.Error, 3),
        (LogLevel.Warning, 4),
        (LogLevel.Info, 6),
        (LogLevel.Debug, 7),
        (LogLevel.RealTime, 7),
    ],
)
def test_orocos_levels_map_to_syslog_priorities(level: LogLevel, priority: int) -> None:
    line = _emit(level, "hello")
    assert line.startswith(f"<{priority}>")
    assert "[Plant] hello" in line


def test_every_line_of_a_traceback_keeps_the_priority() -> None:
    text = _emit(LogLevel.Error, "update failed", exc=True)
    lines = text.rstrip("\n").split("\n")
    assert len(lines) > 2
    assert all(line.startswith("<3>") for line in lines)
    assert "ValueError: boom" in text


def test_journal_stream_must_name_our_stderr(tmp_path: object) -> None:
    with open(os.devnull, "w") as devnull:
        st = os.fstat(devnull.fileno())
        assert stderr_is_journal({"JOURNAL_STREAM": f"{st.st_dev}:{st.st_ino}"}, devnull)
        assert not stderr_is_journal({"JOURNAL_STREAM": "1:2"}, devnull)
        assert not stderr_is_journal({}, devnull)
