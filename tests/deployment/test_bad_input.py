"""Bad input: each gives a clear, located error; kick_start returns False and leaves nothing running."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest

from deployer.deployment import DeploymentComponent
from deployer.errors import NameNotFoundError, TypeMismatchError

from .conftest import (
    HEADER,
    IMPORT,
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


def refused(deployer: DeploymentComponent, path: Path) -> str:
    """kick_start fails, nothing stays loaded or running; returns the first error, rendered."""
    assert deployer.kick_start(str(path)) is False
    assert deployer.errors, "a failed kick-start must say why"
    assert deployer.component_names() == []
    assert deployer.peers() == []
    return deployer.errors[0].render()


def sensor_setting_on_line_6(setting: str) -> str:
    """Component ``S`` (a Sensor, on line 5 of the file ``write`` makes) with only ``setting``."""
    return f'<struct name="S" type="Sensor">\n{setting}</struct>'


def test_malformed_xml(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", HEADER + IMPORT + '<struct name="S" type="Sensor">\n</properties>', raw=True)
    assert refused(deployer, path).startswith(f"{path}:6:")
    assert "malformed XML" in deployer.errors[0].message


def test_unknown_component_type(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", '<struct name="S" type="Sensr">\n</struct>')
    text = refused(deployer, path)
    assert text.startswith(f"{path}:5: unknown component type 'Sensr'; known types: ")
    assert "Sensor" in text and "HelloWorld" in text


def test_unknown_sub_element(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", sensor_setting_on_line_6(simple("AutoStrat", "boolean", 1)))
    text = refused(deployer, path)
    assert text.startswith(f"{path}:6: unknown element 'AutoStrat' in component struct 'S'")
    assert "valid names in dialect rtt-deployer: Activity, AutoConf, AutoConnect" in text


def test_wrong_value_type_for_a_flag(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", sensor_setting_on_line_6(simple("AutoConf", "long", 1)))
    text = refused(deployer, path)
    assert text.startswith(f"{path}:6: 'AutoConf' in component 'S' must be of type boolean, got type long")
    assert isinstance(deployer.errors[0], TypeMismatchError)


def test_missing_property_file(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", sensor_xml("\n" + simple("PropertyFile", "string", "nope.cpf")))
    text = refused(deployer, path)
    assert "nope.cpf" in text and "cannot read property file" in text
    assert f"(PropertyFile 'nope.cpf' of 'S' at {path}:6)" in text


def test_property_file_that_does_not_fit(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    property_file(tmp_path / "s.cpf", simple("gain", "string", "loud"))
    path = write("app.xml", sensor_xml(simple("UpdateProperties", "string", "s.cpf")))
    text = refused(deployer, path)
    assert text.startswith(f"{tmp_path / 's.cpf'}:3:")
    assert "'gain' has type double, got string" in text


def test_strict_property_file_missing_a_property(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    gain_file(tmp_path / "s.cpf", 2)
    path = write("app.xml", sensor_xml(simple("PropertyFile", "string", "s.cpf")))
    assert "property 'label' is missing" in refused(deployer, path)
    assert isinstance(deployer.errors[0], NameNotFoundError)


def fed_by_sensor(name: str, type_name: str, **mapping: str) -> str:
    """Sensor ``S`` writing connection ``C``, then component ``name`` with Ports ``mapping`` on line 7."""
    return (
        sensor_xml(ports(out="C"))
        + f'<struct name="{name}" type="{type_name}">\n{ports(**mapping)}</struct>\n'
    )


def test_port_that_does_not_exist(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", fed_by_sensor("K", "Sink", input="C"))
    text = refused(deployer, path)
    assert text.startswith(
        f"{path}:7: Component 'K' does not have a Port 'input' (connection 'C'); its ports are: inp"
    )


def test_ports_of_different_types_in_one_connection(deployer: DeploymentComponent, write: Writer) -> None:
    path = write("app.xml", fed_by_sensor("I", "IntSink", inp="C"))
    text = refused(deployer, path)
    assert text.startswith(f"{path}:7: ports of different types in connection 'C': S.out (double")
    assert "I.inp (int)" in text


def test_one_name_given_two_types(deployer: DeploymentComponent, write: Writer) -> None:
    path = write(
        "app.xml", '<struct name="S" type="Sensor"></struct>\n<struct name="S" type="Sink"></struct>'
    )
    text = refused(deployer, path)
    assert text.startswith(
        f"{path}:6: component 'S' is given two different types: 'Sensor' (at {path}:5) and 'Sink'"
    )


def test_include_loop(deployer: DeploymentComponent, write: Writer) -> None:
    write("b.xml", '<simple name="Include" type="string"><value>app.xml</value></simple>', imports=False)
    path = write("app.xml", '<simple name="Include" type="string"><value>b.xml</value></simple>')
    assert "Include loop:" in refused(deployer, path)


def test_configure_hook_returning_false_tears_down_what_was_brought_up(
    deployer: DeploymentComponent, write: Writer, events: list[tuple[str, str]]
) -> None:
    path = write(
        "app.xml", component("S", "Sensor", periodic(), flags()) + component("R", "Refuses", slave(), flags())
    )
    text = refused(deployer, path)
    assert text.startswith(f"{path}:6: Component R returns false in configure()")
    assert events == [("S", "configure"), ("R", "configure"), ("S", "cleanup")]


def test_configure_hook_that_raises(
    deployer: DeploymentComponent, write: Writer, caplog: pytest.LogCaptureFixture
) -> None:
    path = write("app.xml", component("R", "Raises", slave(), flags()))
    with caplog.at_level(logging.ERROR, logger="rtt"):
        text = refused(deployer, path)
    # the error says what the hook raised and where, not only that configure() failed
    assert text.startswith(
        f"{path}:5: Component R returns false in configure(): "
        "raised RuntimeError: the hardware is not there ("
    )
    assert "sample_components.py:" in text and "in configure_hook)" in text
    assert "Traceback" in caplog.text  # the traceback is logged


def test_configure_hook_that_refuses_says_what_the_component_logged(
    deployer: DeploymentComponent, write: Writer
) -> None:
    path = write("app.xml", component("R", "RefusesSaying", slave(), flags()))
    assert refused(deployer, path).startswith(
        f"{path}:5: Component R returns false in configure(): the gripper is not calibrated"
    )


def test_a_data_port_in_a_buffer_connection_is_found_by_check_too(
    deployer: DeploymentComponent, write: Writer
) -> None:
    body = (
        component("W", "BufferWriter", slave(), flags(), ports(outbuf="C"))
        + component("R", "DataReader", slave(), flags(), ports(inp="C"))
        + '<struct name="C" type="ConnPolicy"><simple name="type" type="short"><value>1</value></simple>'
        '<simple name="size" type="short"><value>4</value></simple></struct>\n'
    )
    path = write("app.xml", body)
    expected = (
        f"{path}:6: R.inp is an RTT 1.x data port; connection 'C' is BUFFER(size=4) "
        "(a data port takes DATA connections)"
    )
    assert [e.render().splitlines()[0] for e in deployer.check([str(path)])] == [expected]
    assert refused(deployer, path).startswith(expected)


def test_cpu_affinity_naming_no_cpu_of_this_machine(
    deployer: DeploymentComponent, write: Writer, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    activity = (
        '<struct name="Activity" type="PeriodicActivity"><simple name="Period" type="double"><value>0.01'
        '</value></simple><simple name="CpuAffinity" type="ushort"><value>4</value></simple></struct>'
    )
    path = write("app.xml", component("S", "Sensor", activity, flags()))
    assert refused(deployer, path).startswith(
        f"{path}:5: CpuAffinity 0x4 of the activity of 'S' names no CPU of this machine "
        "(it has 2: CPUs 0-1, mask 0x3)"
    )


def test_a_start_failure_stops_the_components_already_started(
    deployer: DeploymentComponent, write: Writer, events: list[tuple[str, str]]
) -> None:
    path = write("app.xml", component("S", "Sensor", periodic(), flags()) + component("K", "Sink", flags()))
    text = refused(deployer, path)
    assert "Component K could not be started: it has no activity" in text
    assert events == [
        ("S", "configure"),
        ("K", "configure"),
        ("S", "start"),
        ("S", "stop"),
        ("K", "cleanup"),
        ("S", "cleanup"),
    ]


def test_scripts_are_not_supported_yet(deployer: DeploymentComponent, write: Writer) -> None:
    path = write(
        "app.xml",
        '<struct name="S" type="Sensor">\n'
        '<simple name="ProgramScript" type="string"><value>p.ops</value></simple></struct>',
    )
    text = refused(deployer, path)
    assert text.startswith(f"{path}:6: ProgramScript is not supported yet")


def test_an_unknown_peer_and_an_unknown_master(deployer: DeploymentComponent, write: Writer) -> None:
    path = write(
        "app.xml",
        '<struct name="S" type="Sensor">\n' + peers("Sinc") + "\n"
        '<struct name="Activity" type="SlaveActivity"><simple name="Master" type="string"><value>M</value>'
        "</simple></struct></struct>\n"
        '<struct name="Sink" type="Sink"></struct>',
    )
    refused(deployer, path)
    texts = [e.render() for e in deployer.errors]
    assert any(
        "peer 'Sinc' of 'S' is not a component of this deployment" in t and "did you mean 'Sink'" in t
        for t in texts
    )
    assert any("Master 'M' of the SlaveActivity of 'S' is not a component" in t for t in texts)


def test_a_failed_second_file_leaves_the_first_running(deployer: DeploymentComponent, write: Writer) -> None:
    good = write("good.xml", component("S", "Sensor", slave(), flags(), ports(out="C")))
    bad = write(
        "bad.xml",
        component("K", "Sink", slave(), flags(), ports(inp="C")) + component("R", "Refuses", flags()),
    )
    assert deployer.kick_start(str(good))
    assert deployer.kick_start(str(bad)) is False
    assert deployer.component_names() == ["S"]
    sensor = deployer.get_component("S")
    assert sensor.is_running() and not sensor.ports().get("out").connected()


def test_auto_save_without_a_file(deployer: DeploymentComponent, write: Writer) -> None:
    path = write(
        "app.xml",
        '<struct name="S" type="Sensor">\n<simple name="AutoSave" type="boolean">'
        "<value>1</value></simple></struct>",
    )
    text = refused(deployer, path)
    assert text.startswith(f"{path}:6: AutoSave set but no property file specified for 'S'")
