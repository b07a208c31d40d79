"""kick_start and shutdown: OCL's order of operations, wiring, properties, AutoSave, the Orocos names."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest

from deployer.core.activity import SlaveActivity
from deployer.core.clock import ManualClock
from deployer.core.periodic import PeriodicActivity
from deployer.core.states import TaskState
from deployer.deployment import ComponentRegistry, DeploymentComponent
from deployer.marshalling import read_cpf
from tests.deployment.sample_components import Sensor, Sink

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

UPDATE_FROM_S_CPF = simple("UpdateProperties", "string", "s.cpf")
AUTO_SAVE = simple("AutoSave", "boolean", 1)


def two_components(write: Writer, sensor_extra: str = "", sink_extra: str = "") -> Path:
    return write(
        "app.xml",
        component("S", "Sensor", slave(), flags(), ports(out="C"), sensor_extra)
        + component(
            "K",
            "Sink",
            slave(),
            flags(),
            ports(inp="C"),
            peers("S"),
            sink_extra,
        ),
    )


def test_load_configure_start_in_file_order_and_tear_down_in_reverse(
    deployer: DeploymentComponent,
    write: Writer,
    events: list[tuple[str, str]],
    caplog: pytest.LogCaptureFixture,
) -> None:
    path = two_components(write)
    with caplog.at_level(logging.INFO, logger="rtt"):
        assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    assert events == [("S", "configure"), ("K", "configure"), ("S", "start"), ("K", "start")]
    for message in (
        "Adding S as new peer:  OK.",
        "Configuration successful.",
        "Startup successful.",
        f"Successfully loaded, configured and started components from {path}",
    ):
        assert message in caplog.text
    assert deployer.component_names() == ["S", "K"]
    assert deployer.peers() == ["S", "K"]
    s, k = deployer.get_peer("S"), deployer.get_peer("K")
    assert isinstance(s, Sensor) and isinstance(k, Sink)
    assert k.has_peer("S") and not s.has_peer("K")  # Peers are one way
    assert deployer.status_line() == "2 components: 2 Running"

    s.update()  # one step of each slave activity: data flows through connection C
    k.update()
    assert k.last == 1.0

    events.clear()
    with caplog.at_level(logging.INFO, logger="rtt"):
        assert deployer.shutdown()
    assert events == [("K", "stop"), ("S", "stop"), ("K", "cleanup"), ("S", "cleanup")]
    assert deployer.component_names() == [] and deployer.peers() == []
    assert not s.ports().get("out").connected()
    assert "Kick-out successful." in caplog.text


def test_periodic_activities_run_on_the_deployers_clock(
    deployer: DeploymentComponent, write: Writer, clock: ManualClock
) -> None:
    path = write("app.xml", component("S", "Sensor", periodic(0.01), flags()))
    assert deployer.kick_start(str(path))
    sensor = deployer.get_component("S")
    assert isinstance(sensor.activity, PeriodicActivity) and sensor.activity.period == 0.01
    clock.advance(0.0451)
    assert sensor.cycles == 5  # type: ignore[attr-defined]


def test_a_slave_with_a_master_becomes_its_peer(deployer: DeploymentComponent, write: Writer) -> None:
    path = write(
        "app.xml",
        component("M", "Sensor", periodic(0.1), flags())
        + component(
            "L",
            "Sink",
            '<struct name="Activity" type="SlaveActivity">'
            '<simple name="Master" type="string"><value>M</value>'
            "</simple></struct>",
            flags(),
        ),
    )
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    master, slave_component = deployer.get_component("M"), deployer.get_component("L")
    assert isinstance(slave_component.activity, SlaveActivity)
    assert slave_component.activity.master is master.activity
    assert master.has_peer("L")
    assert slave_component.get_period() == 0.1


def test_inline_properties_then_property_files_in_order(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    gain_file(tmp_path / "s.cpf", 3.0, simple("extra", "long", 7))
    path = write(
        "app.xml",
        sensor_xml(
            '<struct name="Properties" type="PropertyBag">'
            '<simple name="gain" type="double"><value>2.0</value>'
            '</simple><simple name="label" type="string"><value>inline</value></simple></struct>',
            simple("LoadProperties", "string", "s.cpf"),
        ),
    )
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    props = deployer.get_component("S").properties()
    assert props.find("gain").value == 3.0  # type: ignore[union-attr]  # the file overrides the inline value
    assert props.find("label").value == "inline"  # type: ignore[union-attr]
    assert props.find("extra").value == 7  # type: ignore[union-attr]  # LoadProperties creates


def test_auto_save_writes_the_property_file_back_at_shutdown(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    cpf = gain_file(tmp_path / "s.cpf", 3.0)
    path = write("app.xml", sensor_xml(UPDATE_FROM_S_CPF, AUTO_SAVE))
    assert deployer.kick_start(str(path))
    deployer.get_component("S").properties().find("gain").value = 7.5  # type: ignore[union-attr]
    assert deployer.shutdown()
    saved = read_cpf(cpf)
    assert saved.find("gain").value == 7.5  # type: ignore[union-attr]
    assert saved.find("label").value == "sensor"  # type: ignore[union-attr]  # written with all properties
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


def test_a_failed_kick_start_does_not_auto_save(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    cpf = gain_file(tmp_path / "s.cpf", 3.0)
    before = cpf.read_text()
    path = write(
        "app.xml", sensor_xml(UPDATE_FROM_S_CPF, AUTO_SAVE) + component("R", "Refuses", slave(), flags())
    )
    assert not deployer.kick_start(str(path))
    assert cpf.read_text() == before


def test_the_deployer_itself_is_configured_by_its_name(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    (tmp_path / "plugins").mkdir()
    path = write(
        "Deployer-site.cpf",
        '<struct name="Deployer" type="PropertyBag"><struct name="Properties" type="PropertyBag">'
        f'<simple name="RTT_COMPONENT_PATH" type="string"><value>{tmp_path / "plugins"}</value></simple>'
        "</struct></struct>",
        imports=False,
    )
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    assert str(tmp_path / "plugins") in deployer.registry.path
    assert deployer.component_names() == []


def test_an_existing_component_is_configured_by_a_property_bag_struct(
    deployer: DeploymentComponent, write: Writer, events: list[tuple[str, str]]
) -> None:
    deployer.import_("tests.deployment.sample_components")
    existing = deployer.load_component("S", "Sensor")
    deployer.set_slave_activity("S", 0.0)
    path = write("app.xml", component("S", "PropertyBag", flags()))
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    assert deployer.get_component("S") is existing and existing.is_running()
    assert events == [("S", "configure"), ("S", "start")]


def test_auto_connect_connects_same_named_ports_of_peers(
    deployer: DeploymentComponent, write: Writer
) -> None:
    auto = '<simple name="AutoConnect" type="boolean"><value>1</value></simple>'
    peer = '<struct name="Peers" type="PropertyBag"><simple type="string"><value>S</value></simple></struct>'
    path = write(
        "app.xml",
        component("S", "Sensor", slave(), flags(), auto)
        + component("L", "OutListener", slave(), flags(), auto, peer),
    )
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    sensor, listener = deployer.get_component("S"), deployer.get_component("L")
    sensor.update()
    listener.update()
    assert listener.last == 1.0  # type: ignore[attr-defined]


def test_a_conn_policy_struct_gives_the_connection_its_policy(
    deployer: DeploymentComponent, write: Writer
) -> None:
    policy = (
        '<struct name="C" type="ConnPolicy"><simple name="type" type="string"><value>BUFFER</value></simple>'
        '<simple name="size" type="short"><value>4</value></simple></struct>\n'
    )
    path = write(
        "app.xml",
        policy
        + component("S", "Sensor", slave(), flags(), ports(out="C"))
        + component("K", "Sink", slave(), flags(), ports(inp="C")),
    )
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    conn = deployer.get_component("K").ports().get("inp").connection
    assert conn is not None and conn.policy.type == 1 and conn.policy.size == 4 and conn.name == "C"


def test_connection_names_are_shared_by_later_kick_starts(
    deployer: DeploymentComponent, write: Writer, events: list[tuple[str, str]]
) -> None:
    first = write("a.xml", component("S", "Sensor", slave(), flags(), ports(out="C")))
    second = write("b.xml", component("K", "Sink", slave(), flags(), ports(inp="C")))
    assert deployer.kick_start(str(first))
    assert deployer.kick_start(str(second)), [e.render() for e in deployer.errors]
    sensor, sink = deployer.get_component("S"), deployer.get_component("K")
    sensor.update()
    sink.update()
    assert sink.last == 1.0  # type: ignore[attr-defined]
    events.clear()
    assert deployer.shutdown()
    assert events[:2] == [("K", "stop"), ("S", "stop")]  # the latest kick-start goes first


def test_reload_rereads_property_files_without_stopping(
    deployer: DeploymentComponent, write: Writer, tmp_path: Path
) -> None:
    cpf = gain_file(tmp_path / "s.cpf", 3.0)
    path = write("app.xml", sensor_xml(UPDATE_FROM_S_CPF))
    assert deployer.kick_start(str(path))
    sensor = deployer.get_component("S")
    gain_file(cpf, 4.0)
    assert deployer.reload() and sensor.properties().find("gain").value == 4.0  # type: ignore[union-attr]
    property_file(cpf, simple("gain", "string", "loud"))
    assert not deployer.reload()
    assert "s.cpf" in deployer.errors[0].render()
    assert sensor.properties().find("gain").value == 4.0  # type: ignore[union-attr]
    assert sensor.get_task_state() is TaskState.Running


def test_orocos_names_return_bool_and_record_errors(
    deployer: DeploymentComponent, write: Writer, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write("app.xml", sensor_xml())
    assert deployer.kickStart(str(path)) is True  # type: ignore[attr-defined]
    assert deployer.loadComponent("X", "NoSuchType") is False  # type: ignore[attr-defined]
    assert "unknown component type 'NoSuchType'" in deployer.errors[0].message
    assert deployer.loadComponent("H", "OCL::HelloWorld") is True  # type: ignore[attr-defined]
    assert deployer.setPeriodicActivity("H", 0.5, 0, 0) is True  # type: ignore[attr-defined]
    assert deployer.get_component("H").get_period() == 0.5
    assert "HelloWorld" in deployer.getComponentTypes()  # type: ignore[attr-defined]
    deployer.displayComponentTypes()  # type: ignore[attr-defined]
    assert capsys.readouterr().out.startswith("I can create the following component types:\n   ")
    assert deployer.stopComponent("S") is True  # type: ignore[attr-defined]
    assert deployer.unloadComponent("S") is True  # type: ignore[attr-defined]
    assert deployer.component_names() == ["H"]


def test_orocos_operations_are_console_methods(deployer: DeploymentComponent, write: Writer) -> None:
    method = deployer.methods().get("kickStart")
    assert method.signature_text() == "bool kickStart( string File )"
    path = write("app.xml", sensor_xml())
    assert method.invoke([str(path)]) is True
    assert deployer.methods().get("getComponentTypes").type_name == "strings"
    assert deployer.methods().get("loadComponent").invoke(["Z", "Nope"]) is False


def test_kick_out_component_and_unload_refuse_running(deployer: DeploymentComponent, write: Writer) -> None:
    path = two_components(write)
    assert deployer.kick_start(str(path))
    assert deployer.unloadComponent("K") is False  # type: ignore[attr-defined]
    assert "it is Running" in deployer.errors[0].message
    assert deployer.kickOutComponent("K") is True  # type: ignore[attr-defined]
    assert deployer.component_names() == ["S"]
    assert not deployer.get_component("S").ports().get("out").connected()


def test_shutdown_is_bounded_and_names_the_step_it_is_stuck_in(write: Writer) -> None:
    """Real threads; the outcome does not depend on timing: the hook blocks until released."""
    from tests.deployment.sample_components import Stuck

    deployer = DeploymentComponent(registry=ComponentRegistry(), prepare_realtime=False)
    Stuck.release.clear()
    path = write("app.xml", sensor_xml() + component("X", "Stuck", slave(), flags()))
    assert deployer.kick_start(str(path))
    try:
        assert deployer.shutdown(timeout=0.2) is False
        assert deployer.errors[0].message == "shutdown did not finish within 0.2 s: stuck stopping X"
    finally:
        Stuck.release.set()


def test_the_supervisor_finishing_a_restart_counts_towards_the_shutdown_timeout(write: Writer) -> None:
    """Real threads: a supervisor that needs the whole timeout leaves none for a stuck stop_hook."""
    import time

    from deployer.deployment import Supervisor
    from tests.deployment.sample_components import Stuck

    class SlowToStop(Supervisor):
        def stop(self, timeout: float = 5.0) -> None:
            time.sleep(timeout)  # as when joining a thread busy in a restart
            super().stop(timeout)

    deployer = DeploymentComponent(
        registry=ComponentRegistry(), prepare_realtime=False, supervisor=SlowToStop(threaded=False)
    )
    Stuck.release.clear()
    path = write("app.xml", sensor_xml() + component("X", "Stuck", slave(), flags()))
    assert deployer.kick_start(str(path))
    try:
        began = time.monotonic()
        assert deployer.shutdown(timeout=1.0) is False
        assert time.monotonic() - began < 1.8  # not 1 s for the supervisor and 1 s more for the rest
        assert deployer.errors[0].message.startswith("shutdown did not finish within 1 s: stuck ")
    finally:
        Stuck.release.set()


def test_a_master_may_come_after_its_slave_in_the_file(deployer: DeploymentComponent, write: Writer) -> None:
    slave_of_m = (
        '<struct name="Activity" type="SlaveActivity"><simple name="Master" type="string"><value>M</value>'
        "</simple></struct>"
    )
    path = write(
        "app.xml", component("L", "Sink", slave_of_m, flags()) + component("M", "Sensor", periodic(), flags())
    )
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    assert deployer.get_component("L").activity.master is deployer.get_component("M").activity  # type: ignore[union-attr]
