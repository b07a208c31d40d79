"""The ``deployer`` command line: flags, exit codes, messages."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from click.testing import CliRunner

from deployer.cli.main import cli

BAD = """<?xml version="1.0"?>
<properties>
  <struct name="A" type="NoSuchType">
    <simple name="AutoConf" type="boolean"><value>1</value></simple>
  </struct>
  <struct name="B" type="HelloWorld">
    <simple name="AutoKonf" type="boolean"><value>1</value></simple>
  </struct>
</properties>
"""

HELLO = """<?xml version="1.0"?>
<properties>
  <struct name="{name}" type="HelloWorld">{peers}</struct>
</properties>
"""


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_help_lists_the_commands(runner: CliRunner) -> None:
    result = runner.invoke(cli, ["--help"])
    assert result.exit_code == 0
    for command in ("run", "check", "types", "props"):
        assert command in result.output


def test_version(runner: CliRunner) -> None:
    result = runner.invoke(cli, ["--version"])
    assert result.exit_code == 0
    assert "0.1.0" in result.output


@pytest.mark.parametrize(
    "args", [["--no-such-flag"], ["run", "--duration", "-1", "x.xml"], ["bogus-command"]]
)
def test_bad_flags_are_usage_errors(runner: CliRunner, args: list[str]) -> None:
    assert runner.invoke(cli, args).exit_code == 2


@pytest.mark.parametrize("level", ["loud", "8", "-1", ""])
def test_a_bad_log_level_is_a_usage_error_naming_the_valid_ones(
    runner: CliRunner, configs: Path, level: str
) -> None:
    result = runner.invoke(cli, ["-l", level, "check", str(configs / "demo.xml")])
    assert result.exit_code == 2
    assert "--log-level" in result.stderr


@pytest.mark.parametrize("level", ["debug", "WARNING", "RealTime", "never", "0", "6"])
def test_log_levels_by_name_any_case_or_number(runner: CliRunner, configs: Path, level: str) -> None:
    before = runner.invoke(cli, ["-l", level, "check", str(configs / "demo.xml")])
    after = runner.invoke(cli, ["check", "--log-level", level, str(configs / "demo.xml")])
    assert (before.exit_code, after.exit_code) == (0, 0), before.output + after.output


def test_check_of_a_valid_file_says_ok(runner: CliRunner, configs: Path) -> None:
    result = runner.invoke(cli, ["check", str(configs / "demo.xml")])
    assert result.exit_code == 0
    assert result.stdout.strip().endswith("demo.xml: OK")


def test_check_lists_every_problem_with_file_and_line(runner: CliRunner, tmp_path: Path) -> None:
    bad = _write(tmp_path / "bad.xml", BAD)
    result = runner.invoke(cli, ["check", str(bad)])
    assert result.exit_code == 1
    lines = result.stdout.splitlines()
    assert any(line.startswith(f"{bad}:3") and "NoSuchType" in line for line in lines)
    assert any(line.startswith(f"{bad}:7") and "AutoKonf" in line for line in lines)
    assert lines[-1].startswith("2 problems found")
    assert "Traceback" not in result.output


def test_a_deployment_error_exits_1_with_file_line_message_and_no_traceback(
    runner: CliRunner, tmp_path: Path
) -> None:
    bad = _write(tmp_path / "bad.xml", BAD)
    result = runner.invoke(cli, ["run", "--duration", "5", str(bad)])
    assert result.exit_code == 1
    assert f"{bad}:7: unknown element 'AutoKonf'" in result.stderr
    assert "Traceback" not in result.output
    # each problem once: the console log does not repeat what is printed
    assert result.stderr.count("AutoKonf") == 1


def test_scripts_are_refused_clearly_and_unknown_extensions_are_usage_errors(
    runner: CliRunner, tmp_path: Path
) -> None:
    script = _write(tmp_path / "program.ops", "program p { }\n")
    result = runner.invoke(cli, ["run", str(script)])
    assert result.exit_code == 1
    assert "scripting is not supported yet" in result.stderr
    assert result.stderr.startswith(f"{script}:")

    other = _write(tmp_path / "notes.txt", "hello\n")
    result = runner.invoke(cli, ["run", str(other)])
    assert result.exit_code == 2
    assert "expected a deployment file ending in .xml or .cpf" in result.stderr


def test_nothing_to_deploy_is_a_usage_error(runner: CliRunner) -> None:
    result = runner.invoke(cli, ["run"])
    assert result.exit_code == 2
    assert "nothing to deploy" in result.stderr


def test_the_site_file_is_deployed_first(runner: CliRunner, tmp_path: Path) -> None:
    # b.xml names SiteHello as a peer: only valid when the site file was processed before it
    _write(tmp_path / "Deployer-site.cpf", HELLO.format(name="SiteHello", peers=""))
    peers = (
        '<struct name="Peers" type="PropertyBag"><simple type="string"><value>SiteHello</value></simple>'
        "</struct>"
    )
    b = _write(tmp_path / "b.xml", HELLO.format(name="Other", peers=peers))
    assert runner.invoke(cli, ["check", str(b)]).exit_code == 0
    # another deployer name means another site file, which does not exist
    result = runner.invoke(cli, ["--DeployerName", "Robot", "check", str(b)])
    assert result.exit_code == 1
    assert "SiteHello" in result.stdout
    # an explicit site file
    (tmp_path / "Deployer-site.cpf").rename(tmp_path / "mysite.cpf")
    assert runner.invoke(cli, ["check", "--site-file", "mysite.cpf", str(b)]).exit_code == 0


def test_run_for_a_duration_then_shut_down_cleanly(runner: CliRunner, configs: Path, tmp_path: Path) -> None:
    result = runner.invoke(cli, ["run", "--duration", "0.5", str(configs / "demo.xml")])
    assert result.exit_code == 0, result.output
    assert "3 components: 3 Running" in result.stderr
    with open(tmp_path / "demo-report.csv", newline="") as report:
        rows = list(csv.reader(report))
    assert rows[0] == ["TimeStamp", "Plant.Position", "Controller.Command", "Controller.Setpoint"]
    assert len(rows) > 3


def test_no_consolelog_keeps_the_console_quiet(runner: CliRunner, tmp_path: Path) -> None:
    bad = _write(tmp_path / "bad.xml", BAD)
    result = runner.invoke(cli, ["--no-consolelog", "-l", "debug", "run", str(bad)])
    assert result.exit_code == 1
    assert "[ Debug" not in result.stderr and "[ ERROR" not in result.stderr
    assert f"{bad}:7" in result.stderr  # the problems themselves are still printed
    assert "Failed to load" in (tmp_path / "orocos.log").read_text()


def test_an_internal_error_is_one_line_pointing_at_the_traceback(
    runner: CliRunner, monkeypatch: pytest.MonkeyPatch, configs: Path
) -> None:
    def broken(*args: object, **kwargs: object) -> int:
        raise RuntimeError("something unforeseen\nsecond line")

    monkeypatch.setattr("deployer.cli.check.check_files", broken)
    result = runner.invoke(cli, ["check", str(configs / "demo.xml")])
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "internal error (this is a bug): RuntimeError: something unforeseen" in lines[0]
    where = lines[0].rsplit("written to ", 1)[1]
    assert "Traceback" in Path(where).read_text()


def test_types_lists_the_demo_components_with_typed_interfaces(runner: CliRunner) -> None:
    result = runner.invoke(cli, ["types"])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "FileReporting  (also OCL::FileReporting)" in out
    assert "double Gain = 2.0" in out
    assert "in    double Position" in out
    assert "out   double Command" in out
    assert "bool reportComponent( string component )" in out
    assert "isRunning" not in out  # lifecycle operations only with --all
    assert "isRunning" in runner.invoke(cli, ["types", "--all", "Plant"]).stdout


def test_types_names_and_unknown_type(runner: CliRunner) -> None:
    names = runner.invoke(cli, ["types", "--names"])
    assert names.exit_code == 0
    assert names.stdout.startswith("I can create the following component types:")
    assert "   OCL::FileReporting" in names.stdout
    unknown = runner.invoke(cli, ["types", "Plnat"])
    assert unknown.exit_code == 1
    assert "unknown component type 'Plnat'" in unknown.stderr
    assert "Plant" in unknown.stderr


def test_types_imports_a_users_module(runner: CliRunner) -> None:
    module = Path(__file__).resolve().parents[1] / "service" / "misbehaving.py"
    result = runner.invoke(cli, ["types", "--import", str(module), "Failer"])
    assert result.exit_code == 0, result.output
    assert "int FailAfter = 0" in result.stdout or "FailAfter = 0" in result.stdout


def test_props_commands_are_mounted(runner: CliRunner) -> None:
    result = runner.invoke(cli, ["props", "--help"])
    assert result.exit_code == 0


RAISES = """<?xml version="1.0"?>
<properties>
  <simple name="Import" type="string"><value>tests.deployment.sample_components</value></simple>
  <struct name="R" type="Raises">
    <struct name="Activity" type="SlaveActivity"></struct>
    <simple name="AutoConf" type="boolean"><value>1</value></simple>
  </struct>
</properties>
"""


def test_a_hook_that_raises_is_one_console_line_and_a_traceback_in_the_log_file(
    runner: CliRunner, tmp_path: Path
) -> None:
    app = _write(tmp_path / "app.xml", RAISES)
    result = runner.invoke(cli, ["run", "--duration", "5", str(app)])
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    assert (
        f"{app}:4: Component R returns false in configure(): raised RuntimeError: the hardware is not there ("
        in result.stderr
    )
    logged = [line for line in result.stderr.splitlines() if "R.configure_hook() raised" in line]
    assert len(logged) == 1
    assert logged[0].endswith(f"in configure_hook); traceback in {tmp_path / 'orocos.log'}")
    assert "Traceback" in (tmp_path / "orocos.log").read_text()
    # asked for detail: the console shows the traceback again
    verbose = runner.invoke(cli, ["-l", "debug", "run", "--duration", "5", str(app)])
    assert "Traceback" in verbose.stderr


def test_a_module_that_fails_to_import_names_its_own_line(runner: CliRunner, tmp_path: Path) -> None:
    _write(tmp_path / "broken.py", "import os\nimport no_such_module_here\n")
    app = _write(
        tmp_path / "app.xml",
        '<?xml version="1.0"?>\n<properties>\n'
        '<simple name="Import" type="string"><value>broken.py</value></simple>\n</properties>\n',
    )
    result = runner.invoke(cli, ["check", str(app)])
    assert result.exit_code == 1
    assert result.stdout.startswith(
        f"{app}:3: importing 'broken.py' failed: ModuleNotFoundError: No module named "
        "'no_such_module_here' (broken.py:2 in <module>)"
    )
    assert "Traceback" not in result.output


def test_types_imports_a_bare_module_name_from_the_current_directory(
    runner: CliRunner, tmp_path: Path
) -> None:
    _write(
        tmp_path / "cwd_gripper_parts.py",
        "from deployer import TaskContext, Property\n\n\n"
        "class Gripper(TaskContext):\n    Force = Property(1.0, 'grip force')\n",
    )
    result = runner.invoke(cli, ["types", "--import", "cwd_gripper_parts", "Gripper"])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0] == "Gripper  [cwd_gripper_parts.Gripper]"
    # an undocumented class shows no docstring, rather than TaskContext's
    assert lines[1] == "  Properties:"


def test_a_closed_pipe_is_not_a_bug(runner: CliRunner, monkeypatch: pytest.MonkeyPatch) -> None:
    def reader_left(*args: object, **kwargs: object) -> None:
        raise BrokenPipeError(32, "Broken pipe")  # what `deployer types | head -1` gets

    monkeypatch.setattr("deployer.cli.types_cmd.click.echo", reader_left)
    result = runner.invoke(cli, ["types"])
    assert result.exit_code == 0
    assert "internal error" not in result.output
