"""docs/getting-started.md is run as written: its files, its Python sessions and its shell output.

Blocks of the tutorial, by their fence:

* ```` ```LANG title="NAME" ```` is a file the reader writes (blocks of one name are appended);
  with ``generated`` after the title it is a file a command writes, compared instead;
* ```` ```pycon ```` blocks are one interactive session, run in order as doctests;
* ```` ```console ```` blocks are ``$ command`` lines followed by what they print; ``echo $?``
  prints the previous command's exit code.  Commands run as subprocesses in the tutorial folder.

Printed paths are shown under ``/home/me/tutorial``; time stamps of log lines are ignored.
"""

from __future__ import annotations

import doctest
import os
import re
import shlex
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

TUTORIAL = Path(__file__).resolve().parents[2] / "docs" / "getting-started.md"
SHOWN_DIR = "/home/me/tutorial"
_FENCE = re.compile(r"^```(\w+)([^\n]*)\n(.*?)^```$", re.S | re.M)
_TITLE = re.compile(r'title="([^"]+)"')


def _blocks(language: str) -> list[tuple[str, str, int]]:
    """(info string, body, line of the body) of every block in ``language``."""
    text = TUTORIAL.read_text(encoding="utf-8")
    return [
        (m.group(2), m.group(3), text.count("\n", 0, m.start(3)) + 1)
        for m in _FENCE.finditer(text)
        if m.group(1) == language
    ]


def _files(*, generated: bool) -> dict[str, str]:
    files: dict[str, str] = {}
    for language in ("python", "xml", "yaml"):
        for info, body, _ in _blocks(language):
            title = _TITLE.search(info)
            if title is None or ("generated" in info.split()) is not generated:
                continue
            name = title.group(1)
            files[name] = f"{files[name]}\n\n{body}" if name in files else body
    return files


def _console() -> list[tuple[str, list[str]]]:
    """Every ``$ command`` of the console blocks, with the lines it prints."""
    steps: list[tuple[str, list[str]]] = []
    for _, body, _ in _blocks("console"):
        for line in body.splitlines():
            if line.startswith("$ "):
                steps.append((line[2:], []))
            else:
                steps[-1][1].append(line)
    return steps


def _step(containing: str) -> tuple[str, list[str], int]:
    """The console step whose command or output contains ``containing``, and its exit code
    (0 where the tutorial shows none)."""
    steps = [*_console(), ("", [])]
    for i, (command, output) in enumerate(steps[:-1]):
        if containing in command or any(containing in line for line in output):
            follow = steps[i + 1]
            return command, output, int(follow[1][0]) if follow[0] == "echo $?" else 0
    raise AssertionError(f"no console step shows {containing!r}")


@pytest.fixture
def tutorial(tmp_path: Path) -> Iterator[Path]:
    """A folder holding the files the reader writes, importable as the reader's working folder."""
    for name, body in _files(generated=False).items():
        (tmp_path / name).write_text(body, encoding="utf-8")
    saved_path = list(sys.path)
    sys.path.insert(0, str(tmp_path))
    yield tmp_path
    sys.path[:] = saved_path
    sys.modules.pop("my_components", None)


def _run(command: str, cwd: Path) -> tuple[list[str], int]:
    """Run a ``deployer`` command line; its stdout and stderr lines, as shown, and exit code."""
    argv = shlex.split(command)
    assert argv[0] == "deployer"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("ORO_", "NOTIFY_", "WATCHDOG_"))}
    env.pop("JOURNAL_STREAM", None)
    env["PYTHONUNBUFFERED"] = "1"  # stdout and stderr interleave as on a terminal
    done = subprocess.run(
        [sys.executable, "-m", "deployer.cli.main", *argv[1:]],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=30,
        check=False,
    )
    text = done.stdout
    for shown in {str(cwd), os.path.realpath(cwd)}:
        text = text.replace(shown, SHOWN_DIR)
    return text.splitlines(), done.returncode


def test_the_python_sessions_print_what_the_tutorial_shows(
    tutorial: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tutorial)
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.REPORT_NDIFF)
    globs: dict[str, object] = {}  # one session: later blocks use what earlier ones made
    sessions = _blocks("pycon")
    assert len(sessions) >= 5
    for _, body, line in sessions:
        test = parser.get_doctest(body, globs, f"getting-started.md:{line}", str(TUTORIAL), line - 1)
        runner.run(test, clear_globs=False)
        globs = test.globs  # DocTest works on a copy
    assert runner.failures == 0, "a session in docs/getting-started.md prints something else (see above)"
    assert globs["watcher"].in_fatal_error()  # type: ignore[attr-defined]


def test_props_convert_writes_the_yaml_shown(tutorial: Path) -> None:
    command, output, code = _step("deployer props convert")
    assert _run(command, tutorial) == (output, code)
    for name, body in _files(generated=True).items():
        assert (tutorial / name).read_text(encoding="utf-8") == body


def test_check_passes_and_the_deliberate_mistake_prints_the_error_shown(tutorial: Path) -> None:
    command, output, code = _step("app.xml: OK")
    assert _run(command, tutorial) == (output, code) == (["app.xml: OK"], 0)

    app = tutorial / "app.xml"
    text = app.read_text(encoding="utf-8")
    typo = text.rindex('<simple name="Setpoint"')  # the Watcher's Ports entry, the last one
    assert typo > text.index('<struct name="Watcher"')
    app.write_text(text[:typo] + '<simple name="SetPoint"' + text[typo + 23 :], encoding="utf-8")
    command, output, code = _step("does not have a Port 'SetPoint'")
    assert _run(command, tutorial) == (output, code)
    assert code == 1


def test_the_deployment_runs_quietly_and_exits_0(tutorial: Path) -> None:
    command, output, code = _step("deployer run --duration 2 app.xml")
    assert code == 0
    # one second is enough to show it; the tutorial's two would only slow the suite down
    shown = [line.replace("running for 2 s", "running for 1 s") for line in output]
    assert _run(command.replace("--duration 2", "--duration 1"), tutorial) == (shown, 0)


def _log_text(lines: list[str]) -> list[str]:
    """Log lines without their time stamps; the Alarm crossing may be seen a cycle late."""
    lines = [re.sub(r"^\d+\.\d{3} ", "", line) for line in lines]
    return [re.sub(r"setpoint \d+ is above Alarm", "setpoint N is above Alarm", line) for line in lines]


def test_the_supervisor_restarts_twice_then_shuts_down_with_exit_code_3(tutorial: Path) -> None:
    command, output, code = _step("deployer run --duration 2 supervised.xml")
    assert code == 3
    lines, returncode = _run(command, tutorial)
    assert (_log_text(lines), returncode) == (_log_text(output), 3)
    assert "supervision of 2 component(s): Watcher: 4 failure(s), last FatalError, 2 restart(s)" in (
        tutorial / "orocos.log"
    ).read_text(encoding="utf-8")
