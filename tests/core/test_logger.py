"""The Orocos logger: line format, levels, ORO_LOGLEVEL and ORO_LOGFILE."""

from __future__ import annotations

import io
import logging
import re
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from deployer.core.logger import (
    FATAL,
    PREFIX,
    REALTIME,
    LogLevel,
    OrocosFormatter,
    console_level_from_env,
    get_logger,
    orocos_level_of,
    parse_level,
    setup_logging,
    shutdown_logging,
)

LINE = re.compile(r"^\d+\.\d{3} (\[.{8}\])\[([^\]]+)\] (.*)$")


@pytest.fixture
def rtt_logger() -> Iterator[logging.Logger]:
    root = logging.getLogger("rtt")
    level, propagate = root.level, root.propagate
    yield root
    shutdown_logging()
    root.setLevel(level)
    root.propagate = propagate


def format_one(level: int, message: str = "hello", origin: str = "Hello") -> str:
    record = logging.LogRecord(f"rtt.{origin}", level, __file__, 1, message, (), None)
    return OrocosFormatter().format(record)


def test_line_matches_the_seed_format() -> None:
    line = format_one(logging.INFO, "Hello World !", "Hello")
    match = LINE.match(line)
    assert match is not None, line
    assert match.groups() == ("[ Info   ]", "Hello", "Hello World !")


@pytest.mark.parametrize(
    ("level", "prefix"),
    [
        (FATAL, "[ FATAL  ]"),
        (logging.CRITICAL, "[CRITICAL]"),
        (logging.ERROR, "[ ERROR  ]"),
        (logging.WARNING, "[ Warning]"),
        (logging.INFO, "[ Info   ]"),
        (logging.DEBUG, "[ Debug  ]"),
        (REALTIME, "[RealTime]"),
        (25, "[ Info   ]"),  # a stdlib level between two Orocos ones reads as the lower one
    ],
)
def test_level_column_is_rtt_1_6s(level: int, prefix: str) -> None:
    assert format_one(level).split(" ", 1)[1].startswith(prefix + "[Hello] ")
    assert all(len(p) == 10 for p in PREFIX.values())


def test_traceback_follows_on_the_next_lines() -> None:
    try:
        raise ValueError("bad")
    except ValueError:
        import sys

        record = logging.LogRecord("rtt.X", logging.ERROR, __file__, 1, "failed", (), sys.exc_info())
    lines = OrocosFormatter().format(record).splitlines()
    assert LINE.match(lines[0]) and lines[-1] == "ValueError: bad"


def test_orocos_level_of_round_trips() -> None:
    for level in LogLevel:
        if level is not LogLevel.Never:
            from deployer.core.logger import STDLIB_LEVEL

            assert orocos_level_of(STDLIB_LEVEL[level]) is level


@pytest.mark.parametrize(
    ("text", "level"),
    [
        ("4", LogLevel.Warning),
        (" 5 ", LogLevel.Info),
        ("+6", LogLevel.Debug),
        (0, LogLevel.Never),
        (7, LogLevel.RealTime),
        ("warning", LogLevel.Warning),
        ("DEBUG", LogLevel.Debug),
        ("RealTime", LogLevel.RealTime),
    ],
)
def test_parse_level(text: str | int, level: LogLevel) -> None:
    assert parse_level(text) is level


@pytest.mark.parametrize("bad", ["8", "-1", 9, -1, "loud", "", "4.5", "0x4", True, 4.0, None])
def test_parse_level_rejects_with_a_useful_message(bad: object) -> None:
    with pytest.raises(ValueError) as info:
        parse_level(bad)  # type: ignore[arg-type]
    message = str(info.value)
    assert "\n" not in message
    assert ("0 (Never) to 7 (RealTime)" in message) or ("4 Warning" in message and "7 RealTime" in message)


@pytest.mark.parametrize(
    ("value", "level", "problem"),
    [
        (None, LogLevel.Warning, None),  # unset: Warning
        ("", LogLevel.Warning, None),
        ("0", LogLevel.Never, None),
        ("5", LogLevel.Info, None),
        (" 6 ", LogLevel.Debug, None),
        ("7", LogLevel.RealTime, None),
        ("-1", None, None),  # negative: logging off
        ("-42", None, None),
        ("9", LogLevel.RealTime, "above 7"),
        ("abc", LogLevel.Warning, "is not an integer"),
        ("4.5", LogLevel.Warning, "is not an integer"),
        ("Info", LogLevel.Warning, "is not an integer"),
    ],
)
def test_oro_loglevel(value: str | None, level: LogLevel | None, problem: str | None) -> None:
    env = {} if value is None else {"ORO_LOGLEVEL": value}
    got_level, got_problem = console_level_from_env(env)
    assert got_level is level
    if problem is None:
        assert got_problem is None
    else:
        assert got_problem is not None and problem in got_problem and "ORO_LOGLEVEL" in got_problem


def test_console_at_warning_file_at_info(rtt_logger: logging.Logger, tmp_path: Path) -> None:
    stream = io.StringIO()
    logfile = tmp_path / "orocos.log"
    setup_logging(stream=stream, environ={"ORO_LOGFILE": str(logfile)})
    log = get_logger("Comp")
    log.info("only in the file")
    log.warning("in both")
    log.debug("nowhere")
    shutdown_logging()
    console = stream.getvalue().splitlines()
    header, *infile = logfile.read_text().splitlines()
    assert re.search(r"\[Logger\] Logging started: process \d+, time 0\.000 = \d{4}-\d\d-\d\d ", header)
    assert [LINE.match(x).group(3) for x in console] == ["in both"]  # type: ignore[union-attr]
    assert [LINE.match(x).group(3) for x in infile] == ["only in the file", "in both"]  # type: ignore[union-attr]
    assert LINE.match(infile[0]).group(2) == "Comp"  # type: ignore[union-attr]


def log_at(level: str, log_file: Path, emit: Callable[[logging.Logger], object]) -> str:
    """Set logging up with ``ORO_LOGLEVEL=level`` and ``log_file``, emit, shut down; the console text."""
    stream = io.StringIO()
    setup_logging(stream=stream, log_file=str(log_file), environ={"ORO_LOGLEVEL": level})
    emit(get_logger("C"))
    shutdown_logging()
    return stream.getvalue()


def test_verbose_console_makes_the_file_verbose(rtt_logger: logging.Logger, tmp_path: Path) -> None:
    logfile = tmp_path / "x.log"
    console = log_at("6", logfile, lambda log: log.debug("dbg"))
    assert "dbg" in console and "dbg" in logfile.read_text()


def test_level_never_keeps_the_file_at_info(rtt_logger: logging.Logger, tmp_path: Path) -> None:
    logfile = tmp_path / "x.log"
    console = log_at("0", logfile, lambda log: log.error("err"))
    assert console == "" and "err" in logfile.read_text()


def test_negative_level_switches_logging_off(rtt_logger: logging.Logger, tmp_path: Path) -> None:
    logfile = tmp_path / "x.log"
    console = log_at("-1", logfile, lambda log: log.critical("crit"))
    assert console == "" and not logfile.exists()


def test_bad_oro_loglevel_is_reported_on_the_console(rtt_logger: logging.Logger) -> None:
    stream = io.StringIO()
    setup_logging(stream=stream, file_logging=False, environ={"ORO_LOGLEVEL": "loud"})
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1
    prefix, origin, message = LINE.match(lines[0]).groups()  # type: ignore[union-attr]
    assert prefix == "[ ERROR  ]" and origin == "Logger"
    assert message.startswith("ORO_LOGLEVEL='loud' is not an integer") and "using 4 (Warning)" in message


def test_explicit_level_overrides_the_environment(rtt_logger: logging.Logger) -> None:
    stream = io.StringIO()
    setup_logging(LogLevel.Info, stream=stream, file_logging=False, environ={"ORO_LOGLEVEL": "1"})
    get_logger("C").info("shown")
    setup_logging(LogLevel.Error, stream=stream, file_logging=False, environ={})  # idempotent: replaces
    get_logger("C").warning("hidden")
    assert stream.getvalue().count("shown") == 1 and "hidden" not in stream.getvalue()
