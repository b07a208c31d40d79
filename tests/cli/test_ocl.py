"""``deployer-gnulinux``: OCL's deployer flags."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner, Result

from deployer.cli.main import ocl_cli, ocl_main
from deployer.cli.ocl import split_passthrough
from deployer.cli.options import Settings

VALID = '<?xml version="1.0"?><properties><struct name="{name}" type="OCL::HelloWorld"/></properties>\n'


def _invoke(runner: CliRunner, args: list[str]) -> Result:
    own, passthrough = split_passthrough(args)
    return runner.invoke(ocl_cli, own, obj=Settings(passthrough=passthrough))


def test_split_passthrough_keeps_what_follows_the_double_dash() -> None:
    assert split_passthrough(["-s", "a.xml", "--", "-ORBInitRef", "NameService=x"]) == (
        ["-s", "a.xml"],
        ["-ORBInitRef", "NameService=x"],
    )
    assert split_passthrough(["a.xml"]) == (["a.xml"], [])


def test_check_with_start_files_positional_files_names_ros_args_and_orb_options(
    runner: CliRunner, tmp_path: Path
) -> None:
    (tmp_path / "a.xml").write_text(VALID.format(name="A"))
    (tmp_path / "b.cpf").write_text(VALID.format(name="B"))
    result = _invoke(
        runner,
        [
            "--check",
            "-s",
            "a.xml",
            "b.cpf",
            "__name:=robot",
            "MyDeployer",
            "--",
            "-ORBInitRef",
            "NS=corbaloc::x",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "a.xml, b.cpf: OK" in result.stdout


def test_a_positional_name_picks_its_site_file(runner: CliRunner, tmp_path: Path) -> None:
    (tmp_path / "Robot-site.cpf").write_text(VALID.format(name="FromSite"))
    result = _invoke(runner, ["--check", "Robot"])
    assert result.exit_code == 0, result.output
    assert "Robot-site.cpf: OK" in result.stdout


def test_check_failure_exits_1(runner: CliRunner, tmp_path: Path) -> None:
    (tmp_path / "bad.xml").write_text(
        '<?xml version="1.0"?><properties><struct name="A" type="Nope"/></properties>'
    )
    result = _invoke(runner, ["--check", "-s", "bad.xml"])
    assert result.exit_code == 1
    assert "bad.xml:1: unknown component type 'Nope'" in result.stdout


def test_run_with_daemon_flag_and_duration(runner: CliRunner, tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text(VALID.format(name="A"))
    result = _invoke(runner, ["-d", "--no-consolelog", "-s", "a.xml", "--duration", "0.2"])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(
    "args",
    [["-l", "chatty", "-s", "a.xml"], ["--start"], ["--rtalloc-mem-size", "10"], ["-s", "missing.xml"]],
)
def test_bad_flags_exit_2(runner: CliRunner, tmp_path: Path, args: list[str]) -> None:
    (tmp_path / "a.xml").write_text(VALID.format(name="A"))
    assert _invoke(runner, args).exit_code == 2


def test_an_existing_file_with_an_unknown_extension_is_not_taken_for_a_name(
    runner: CliRunner, tmp_path: Path
) -> None:
    (tmp_path / "notes.txt").write_text("x")
    result = _invoke(runner, ["--check", "notes.txt"])
    assert result.exit_code == 2
    assert "don't know how to start 'notes.txt'" in result.stderr


def test_too_few_cpus_is_refused(runner: CliRunner, tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text(VALID.format(name="A"))
    result = _invoke(runner, ["--minNumberCPU", "100000", "--check", "a.xml"])
    assert result.exit_code == 1
    assert "fewer than --minNumberCPU 100000" in result.stderr


def test_version_and_help(runner: CliRunner) -> None:
    assert "deployer-gnulinux" in _invoke(runner, ["--version"]).output
    help_text = _invoke(runner, ["-h"]).output
    for flag in (
        "--start",
        "--log-level",
        "--no-consolelog",
        "--DeployerName",
        "--site-file",
        "--check",
        "--daemon",
    ):
        assert flag in help_text


def test_ocl_main_is_the_console_script(tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text(VALID.format(name="A"))
    with pytest.raises(SystemExit) as exit_info:
        ocl_main(["--check", "a.xml", "--", "-ORBDottedDecimalAddresses", "1"])
    assert exit_info.value.code == 0
