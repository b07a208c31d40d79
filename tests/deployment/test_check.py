"""check(): every problem of a deployment, located, without configuring or starting anything."""

from __future__ import annotations

from pathlib import Path

import pytest

from deployer.deployment import DeploymentComponent

from .conftest import (
    Writer,
    component,
    flags,
    gain_file,
    peers,
    periodic,
    ports,
    property_file,
    sensor_xml,
    simple,
    slave,
)


def test_a_valid_deployment_checks_clean_and_nothing_is_created(
    deployer: DeploymentComponent, write: Writer, events: list[tuple[str, str]], tmp_path: Path
) -> None:
    gain_file(tmp_path / "s.cpf", 2)
    path = write(
        "app.xml",
        component(
            "S",
            "Sensor",
            periodic(),
            flags(),
            ports(out="C"),
            simple("UpdateProperties", "string", "s.cpf"),
        )
        + component("K", "Sink", slave(), flags(), ports(inp="C")),
    )
    assert deployer.check([str(path)]) == []
    assert deployer.component_names() == [] and deployer.peers() == [] and events == []


def test_every_problem_is_listed_with_file_and_line(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    property_file(tmp_path / "bad.cpf", simple("gain", "string", "x"))
    path = write(
        "app.xml",
        """<struct name="S" type="Sensor">
          <simple name="UpdateProperties" type="string"><value>bad.cpf</value></simple>
          <simple name="PropertyFile" type="string"><value>missing.cpf</value></simple>
          <struct name="Ports" type="PropertyBag">
            <simple name="out" type="string"><value>C</value></simple>
            <simple name="nope" type="string"><value>D</value></simple>
          </struct>
        </struct>
        <struct name="I" type="IntSink">
          <struct name="Ports" type="PropertyBag">
            <simple name="inp" type="string"><value>C</value></simple></struct>
          <simple name="AutoStart" type="string"><value>1</value></simple>
        </struct>
        <struct name="X" type="NoSuchType"></struct>
        <struct name="W" type="Sink">
          <struct name="Peers" type="PropertyBag"><simple type="string"><value>Ghost</value></simple></struct>
        </struct>
        """,
    )
    problems = deployer.check([str(path)])
    rendered = [p.render() for p in problems]
    text = "\n".join(rendered)
    expected = [
        (f"{tmp_path / 'bad.cpf'}:3:", "'gain' has type double, got string"),
        (f"{tmp_path / 'missing.cpf'}", "cannot read property file"),
        (f"{path}:10:", "Component 'S' does not have a Port 'nope'"),
        (f"{path}:15:", "ports of different types in connection 'C'"),
        (f"{path}:16:", "'AutoStart' in component 'I' must be of type boolean"),
        (f"{path}:18:", "unknown component type 'NoSuchType'"),
        (f"{path}:20:", "peer 'Ghost' of 'W' is not a component"),
    ]
    for where, what in expected:
        assert any(r.startswith(where) and what in r for r in rendered), f"{where} {what} not in:\n{text}"
    assert len(problems) == len(expected), text
    assert deployer.component_names() == [] and deployer.peers() == []


def test_several_files_are_checked_as_one_deployment(deployer: DeploymentComponent, write: Writer) -> None:
    first = write("a.xml", component("S", "Sensor", ports(out="C")))
    second = write(
        "b.xml",
        component(
            "K",
            "Sink",
            ports(inp="C"),
            peers("S"),
        ),
    )
    assert deployer.check([str(first), str(second)]) == []
    assert "peer 'S' of 'K'" in deployer.check([str(second)])[0].message


def test_check_never_changes_running_components(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    running = write("run.xml", sensor_xml())
    assert deployer.kick_start(str(running))
    sensor = deployer.get_component("S")
    gain_file(tmp_path / "g.cpf", 9)
    again = write("again.xml", component("S", "PropertyBag", simple("UpdateProperties", "string", "g.cpf")))
    assert deployer.check([str(again)]) == []
    assert sensor.properties().find("gain").value == 1.0  # type: ignore[union-attr]
    assert sensor.is_running()


@pytest.mark.parametrize("script", ["ProgramScript", "StateMachineScript", "RunScript"])
def test_scripts_fail_clearly_until_the_scripting_language_exists(
    deployer: DeploymentComponent, write: Writer, script: str
) -> None:
    path = write(
        "app.xml",
        f'<struct name="S" type="Sensor"><simple name="{script}" type="string">'
        "<value>x.ops</value></simple></struct>",
    )
    (problem,) = deployer.check([str(path)])
    assert problem.message.startswith(f"{script} is not supported yet")
