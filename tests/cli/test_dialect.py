"""``--dialect``: which deployer's file format ``run``, ``check`` and ``deployer-gnulinux`` accept."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from deployer.cli.main import cli, ocl_cli
from deployer.cli.options import Settings
from deployer.deployment.dialects import DIALECTS

SUPERVISED = """<?xml version="1.0"?>
<properties>
  <struct name="Hello" type="HelloWorld">
    <struct name="Supervision" type="PropertyBag">
      <simple name="OnFatalError" type="string"><value>restart</value></simple>
    </struct>
  </struct>
</properties>
"""

LOADS_PROPERTIES = """<?xml version="1.0"?>
<properties>
  <struct name="Hello" type="HelloWorld">
    <simple name="LoadProperties" type="string"><value>hello.cpf</value></simple>
  </struct>
</properties>
"""

EMPTY_CPF = '<?xml version="1.0"?>\n<properties>\n</properties>\n'


@pytest.fixture
def supervised(tmp_path: Path) -> Path:
    path = tmp_path / "supervised.xml"
    path.write_text(SUPERVISED)
    return path


@pytest.fixture
def loads_properties(tmp_path: Path) -> Path:
    (tmp_path / "hello.cpf").write_text(EMPTY_CPF)
    path = tmp_path / "loads.xml"
    path.write_text(LOADS_PROPERTIES)
    return path


def _unknown(path: Path, line: int, element: str) -> str:
    return f"{path}:{line}: unknown element '{element}' in component struct 'Hello'"


def test_supervision_is_valid_by_default_and_unknown_in_an_ocl_dialect(
    runner: CliRunner, supervised: Path
) -> None:
    ok = runner.invoke(cli, ["check", str(supervised)])
    assert ok.exit_code == 0, ok.output
    assert ok.stdout.strip().endswith("supervised.xml: OK")

    bad = runner.invoke(cli, ["check", "--dialect", "ocl-2", str(supervised)])
    assert bad.exit_code == 1
    line = next(line for line in bad.stdout.splitlines() if "Supervision" in line)
    assert line.startswith(_unknown(supervised, 4, "Supervision"))
    assert "valid names in dialect ocl-2: " in line
    assert "LoadProperties" in line  # the names that are valid are listed
    assert "Traceback" not in bad.output


def test_load_properties_came_with_ocl_1_12(runner: CliRunner, loads_properties: Path) -> None:
    ok = runner.invoke(cli, ["check", "--dialect", "ocl-1.12", str(loads_properties)])
    assert ok.exit_code == 0, ok.output

    bad = runner.invoke(cli, ["check", "--dialect", "ocl-1.6", str(loads_properties)])
    assert bad.exit_code == 1
    assert _unknown(loads_properties, 4, "LoadProperties") in bad.stdout
    assert "valid names in dialect ocl-1.6: " in bad.stdout


def test_the_option_is_accepted_before_the_files_or_after_them(
    runner: CliRunner, loads_properties: Path
) -> None:
    result = runner.invoke(cli, ["check", str(loads_properties), "--dialect", "ocl-1.6"])
    assert result.exit_code == 1
    assert "valid names in dialect ocl-1.6" in result.stdout


def test_run_refuses_an_element_of_another_dialect_before_starting_anything(
    runner: CliRunner, supervised: Path
) -> None:
    result = runner.invoke(cli, ["run", "--dialect", "ocl-1.12", "--duration", "5", str(supervised)])
    assert result.exit_code == 1
    assert _unknown(supervised, 4, "Supervision") in result.stderr
    assert "valid names in dialect ocl-1.12" in result.stderr
    assert "running for" not in result.stderr


def test_run_under_the_dialect_that_has_the_element(runner: CliRunner, loads_properties: Path) -> None:
    result = runner.invoke(cli, ["run", "--dialect", "ocl-1.12", "--duration", "0.05", str(loads_properties)])
    assert result.exit_code == 0, result.output


def test_deployer_gnulinux_takes_the_dialect_too(runner: CliRunner, supervised: Path) -> None:
    ok = runner.invoke(ocl_cli, ["--check", "-s", str(supervised)], obj=Settings())
    assert ok.exit_code == 0, ok.output
    bad = runner.invoke(ocl_cli, ["--check", "--dialect", "ocl-1.6", "-s", str(supervised)], obj=Settings())
    assert bad.exit_code == 1
    assert "valid names in dialect ocl-1.6" in bad.stdout


def test_an_unknown_dialect_is_a_usage_error_naming_the_valid_ones(
    runner: CliRunner, supervised: Path
) -> None:
    result = runner.invoke(cli, ["check", "--dialect", "ocl-3", str(supervised)])
    assert result.exit_code == 2
    assert "'ocl-3' is not one of" in result.stderr
    for name in DIALECTS:
        assert name in result.stderr


@pytest.mark.parametrize("command", ["run", "check"])
def test_help_names_every_dialect(runner: CliRunner, command: str) -> None:
    result = runner.invoke(cli, [command, "--help"])
    assert result.exit_code == 0
    assert "--dialect NAME" in result.output
    flat = " ".join(result.output.split())
    assert "[one of: " + ", ".join(DIALECTS) + "]" in flat


def test_the_cli_loads_without_the_layers_only_run_and_check_need() -> None:
    """``deployer --help`` and ``deployer props`` do not pay for the deployment layer's import."""
    probe = (
        "import sys, deployer.cli.main\n"
        "heavy = ('deployer.deployment', 'deployer.service.runner', 'deployer.marshalling',"
        " 'deployer.interface')\n"
        "print(sorted(m for m in sys.modules if m.startswith(heavy)))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
