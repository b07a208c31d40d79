# ruff: noqa: E501  (deployment XML is clearer on one line)
"""Deployment files -> DeploymentSpec: OCL 1.x and 2.x dialects, merging, includes, every problem located."""

from __future__ import annotations

import logging
import os
from pathlib import Path

import pytest

from deployer.core.osrt import ORO_SCHED_OTHER, ORO_SCHED_RT
from deployer.deployment import Action, ActivityKind, PropertyFileMode, parse_deployment
from deployer.deployment.dialects import OCL_1_6, OCL_1_12, OCL_2
from deployer.deployment.model import Directive
from deployer.errors import TypeMismatchError

from .conftest import Writer


def only_error(path: Path, **kwargs: object) -> str:
    _, errors = parse_deployment(path, **kwargs)  # type: ignore[arg-type]
    assert len(errors) == 1, [e.render() for e in errors]
    return errors[0].render()


def test_an_ocl_2_file_with_every_component_element(write: Writer) -> None:
    path = write(
        "app.xml",
        """
        <simple name="Path" type="string"><value>lib:more</value></simple>
        <struct name="Fast" type="ConnPolicy">
          <simple name="type" type="short"><value>2</value></simple>
          <simple name="size" type="long"><value>8</value></simple>
          <simple name="lock_policy" type="string"><value>LOCKED</value></simple>
          <simple name="init" type="boolean"><value>1</value></simple>
          <simple name="name_id" type="string"><value>topic</value></simple>
        </struct>
        <struct name="A" type="Sensor">
          <struct name="Activity" type="Activity">
            <simple name="Period" type="double"><value>0.5</value></simple>
            <simple name="Priority" type="short"><value>20</value></simple>
            <simple name="Scheduler" type="string"><value>ORO_SCHED_OTHER</value></simple>
            <simple name="CpuAffinity" type="ushort"><value>3</value></simple>
          </struct>
          <simple name="AutoConf" type="boolean"><value>1</value></simple>
          <simple name="AutoStart" type="boolean"><value>true</value></simple>
          <simple name="AutoConnect" type="boolean"><value>1</value></simple>
          <simple name="AutoSave" type="boolean"><value>1</value></simple>
          <simple name="Server" type="boolean"><value>0</value></simple>
          <simple name="UseNamingService" type="boolean"><value>0</value></simple>
          <simple name="LoadProperties" type="string"><value>a.cpf</value></simple>
          <simple name="UpdateProperties" type="string"><value>b.cpf</value></simple>
          <struct name="Properties" type="PropertyBag">
            <simple name="gain" type="double"><value>2.5</value></simple>
          </struct>
          <struct name="Peers" type="PropertyBag"><simple type="string"><value>B</value></simple></struct>
          <struct name="Ports" type="PropertyBag"><simple name="out" type="string"><value>Fast</value></simple></struct>
          <struct name="Supervision" type="PropertyBag">
            <simple name="OnFatalError" type="string"><value>restart</value></simple>
            <simple name="MaxRestarts" type="short"><value>5</value></simple>
            <simple name="RestartBackoff" type="double"><value>0.25</value></simple>
          </struct>
        </struct>
        <struct name="B" type="Sink">
          <struct name="Activity" type="SlaveActivity"><simple name="Master" type="string"><value>A</value></simple></struct>
        </struct>
        """,
    )
    spec, errors = parse_deployment(path)
    assert errors == []
    assert [(d.kind, d.value) for d in spec.directives] == [
        (Directive.IMPORT, "tests.deployment.sample_components"),
        (Directive.PATH, "lib:more"),
    ]
    assert list(spec.components) == ["A", "B"]
    a = spec.components["A"]
    assert (a.type, a.auto_conf, a.auto_start, a.auto_connect, a.auto_save) == (
        "Sensor",
        True,
        True,
        True,
        True,
    )
    assert a.use_naming_service is False
    act = a.activity
    assert act is not None
    assert (act.kind, act.period, act.priority, act.scheduler, act.cpu_affinity) == (
        ActivityKind.ACTIVITY,
        0.5,
        20,
        ORO_SCHED_OTHER,
        3,
    )
    assert [(f.mode, os.path.basename(f.path)) for f in a.property_files] == [
        (PropertyFileMode.LOAD, "a.cpf"),
        (PropertyFileMode.UPDATE, "b.cpf"),
    ]
    assert a.save_file is not None and a.save_file.written == "b.cpf"  # the last one named, as OCL
    assert a.properties is not None and a.properties.find("gain").value == 2.5  # type: ignore[union-attr]
    assert [p.name for p in a.peers] == ["B"]
    assert [(p.port, p.connection) for p in a.ports] == [("out", "Fast")]
    assert a.policy.on_fatal_error is Action.RESTART and a.policy.max_restarts == 5
    assert a.policy.restart_backoff == 0.25 and a.policy.on_run_time_error is Action.IGNORE
    b = spec.components["B"]
    assert b.activity is not None and b.activity.kind is ActivityKind.SLAVE and b.activity.master == "A"
    fast = spec.policies["Fast"].fields
    assert fast == {"type": 2, "size": 8, "lock_policy": 1, "init": True, "name_id": "topic"}


def test_the_ocl_2_deployer_test_file_merges_repeated_structs() -> None:
    ref = Path("/work/shared/reference/orocos/ocl/deployment-tests-2.x.cpf")
    if not ref.exists():
        pytest.skip("reference files not available")
    spec, errors = parse_deployment(ref)
    assert errors == []
    b = spec.components["ComponentB"]
    # the second ComponentB struct overrides AutoStart and adds AutoSave; the rest is kept
    assert (b.auto_conf, b.auto_start, b.auto_save) == (True, False, True)
    assert b.save_file is not None and b.save_file.written == "ComponentB.cpf"
    assert [(p.port, p.connection) for p in b.ports] == [("p2", "AConnection"), ("p1", "BConnection")]
    assert spec.components["ComponentC"].type is None  # type="PropertyBag": an existing component
    assert spec.policies["AConnection"].fields == {"type": 1, "size": 12}


def test_the_ocl_1_example_parses_in_the_1_6_dialect() -> None:
    ref = Path("/work/shared/reference/orocos/rtt-examples-1.x/deployment-example.cpf")
    if not ref.exists():
        pytest.skip("reference files not available")
    spec, errors = parse_deployment(ref, dialect=OCL_1_12)
    assert errors == []
    assert [d.value for d in spec.directives] == ["liborocos-reporting", "."]
    plant = spec.components["Plant"].activity
    assert plant is not None and plant.kind is ActivityKind.NON_PERIODIC and plant.scheduler == ORO_SCHED_RT
    assert spec.connections()["SensorValuesConnection"][0].component == "Controller"


def test_later_structs_win_field_by_field(write: Writer) -> None:
    path = write(
        "app.xml",
        """
        <struct name="A" type="Sensor">
          <simple name="AutoStart" type="boolean"><value>1</value></simple>
          <simple name="UpdateProperties" type="string"><value>one.cpf</value></simple>
          <simple name="UpdateProperties" type="string"><value>two.cpf</value></simple>
          <struct name="Peers" type="PropertyBag"><simple type="string"><value>B</value></simple></struct>
          <struct name="Ports" type="PropertyBag"><simple name="out" type="string"><value>C1</value></simple></struct>
        </struct>
        <struct name="A" type="PropertyBag">
          <simple name="AutoStart" type="boolean"><value>0</value></simple>
          <simple name="UpdateProperties" type="string"><value>three.cpf</value></simple>
          <struct name="Peers" type="PropertyBag"><simple type="string"><value>C</value></simple></struct>
          <struct name="Ports" type="PropertyBag"><simple name="out" type="string"><value>C2</value></simple></struct>
        </struct>
        """,
    )
    spec, errors = parse_deployment(path)
    assert errors == []
    a = spec.components["A"]
    assert a.type == "Sensor" and a.auto_start is False
    assert [f.written for f in a.property_files] == ["three.cpf", "two.cpf"]
    assert [p.name for p in a.peers] == ["B", "C"]
    assert [(p.port, p.connection) for p in a.ports] == [("out", "C2")]


def test_include_is_relative_to_the_including_file(write: Writer) -> None:
    write("parts/inner.xml", "<struct name='B' type='Sink'></struct>", imports=False)
    write(
        "parts/middle.xml",
        '<simple name="Include" type="string"><value>inner.xml</value></simple>',
        imports=False,
    )
    top = write("top.xml", '<simple name="Include" type="string"><value>parts/middle.xml</value></simple>')
    spec, errors = parse_deployment(top)
    assert errors == []
    assert list(spec.components) == ["B"]
    assert [os.path.basename(f) for f in spec.files] == ["top.xml", "middle.xml", "inner.xml"]


def test_include_falls_back_to_the_working_directory_with_a_warning(
    write: Writer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    write("cwd_only.xml", "<struct name='B' type='Sink'></struct>", imports=False)
    nested = write("sub/app.xml", '<simple name="Include" type="string"><value>cwd_only.xml</value></simple>')
    monkeypatch.chdir(tmp_path)
    with caplog.at_level(logging.WARNING, logger="rtt"):
        spec, errors = parse_deployment(nested)
    assert errors == [] and list(spec.components) == ["B"]
    assert "relative to the current directory (the OCL rule)" in caplog.text


def test_an_include_loop_names_the_chain(write: Writer) -> None:
    write("a.xml", '<simple name="Include" type="string"><value>b.xml</value></simple>', imports=False)
    write("b.xml", '\n<simple name="Include" type="string"><value>a.xml</value></simple>', imports=False)
    message = only_error(
        write("top.xml", '<simple name="Include" type="string"><value>a.xml</value></simple>')
    )
    assert "b.xml:5: Include loop:" in message
    assert "a.xml -> " in message and message.count("a.xml") >= 2


def test_a_missing_include_names_the_include_line(write: Writer) -> None:
    message = only_error(
        write("app.xml", '<simple name="Include" type="string"><value>nope.xml</value></simple>')
    )
    assert "app.xml:5: cannot read included file" in message and "nope.xml" in message


def test_malformed_xml_names_line_and_column(write: Writer) -> None:
    path = write(
        "bad.xml", HEADER_TEXT + '<struct name="A" type="Sensor">\n<simple name="x"\n</properties>', raw=True
    )
    message = only_error(path)
    assert message.startswith(f"{path}:7:1: malformed XML")


HEADER_TEXT = '<?xml version="1.0"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n\n'


def test_an_empty_file_is_an_error(write: Writer) -> None:
    assert "Configuration was empty" in only_error(write("empty.xml", "", imports=False))


def test_an_unknown_element_names_file_line_and_the_valid_names(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="A" type="Sensor">
          <simple name="AutoStrat" type="boolean"><value>1</value></simple>
        </struct>
        """,
    )
    message = only_error(path)
    assert message.startswith(f"{path}:6: unknown element 'AutoStrat' in component struct 'A'")
    assert "valid names in dialect rtt-deployer: Activity, AutoConf" in message
    assert "Supervision" in message


def test_dialects_whitelist_what_their_ocl_version_knew(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="A" type="Sensor">
          <simple name="LoadProperties" type="string"><value>a.cpf</value></simple>
        </struct>
        """,
    )
    assert parse_deployment(path, dialect=OCL_1_12)[1] == []
    message = only_error(path, dialect=OCL_1_6)
    assert "unknown element 'LoadProperties'" in message and "dialect ocl-1.6" in message
    assert "Supervision" not in message
    path2 = write("p.xml", '<simple name="Path" type="string"><value>x</value></simple>')
    assert "the Path statement does not exist in dialect ocl-1.12" in only_error(path2, dialect=OCL_1_12)
    assert parse_deployment(path2, dialect=OCL_2)[1] == []


def test_a_flag_of_the_wrong_type_says_how_to_write_it(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="A" type="Sensor">
          <simple name="AutoStart" type="string"><value>yes</value></simple>
        </struct>
        """,
    )
    _, errors = parse_deployment(path)
    assert len(errors) == 1 and isinstance(errors[0], TypeMismatchError)
    text = errors[0].render()
    assert text.startswith(f"{path}:6: 'AutoStart' in component 'A' must be of type boolean, got type string")
    assert '<simple name="AutoStart" type="boolean"><value>1</value></simple>' in text


def test_every_problem_is_reported_not_only_the_first(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="A" type="Sensor">
          <simple name="Bogus" type="boolean"><value>1</value></simple>
          <struct name="Activity" type="PeriodicActivity">
            <simple name="Priority" type="short"><value>1</value></simple>
          </struct>
        </struct>
        <simple name="Stray" type="string"><value>x</value></simple>
        <struct name="B" type="Sink">
          <struct name="Activity" type="Turbo"></struct>
          <struct name="Activity2" type="PeriodicActivity"></struct>
        </struct>
        """,
    )
    _, errors = parse_deployment(path)
    lines = sorted(e.location.line for e in errors if e.location and e.location.line)
    assert lines == [6, 7, 11, 13, 14], [e.render() for e in errors]
    text = "\n".join(e.render() for e in errors)
    assert "PeriodicActivity of 'A' needs a Period > 0 seconds (no Period given)" in text
    assert "'Stray' should be a struct" in text
    assert "Unknown activity type: 'Turbo'" in text


@pytest.mark.parametrize(
    ("activity", "expected"),
    [
        (
            '<struct name="Activity" type="PeriodicActivity"><simple name="Period" type="double"><value>0</value>'
            "</simple></struct>",
            "needs a Period > 0 seconds",
        ),
        (
            '<struct name="Activity" type="NonPeriodicActivity"><simple name="Period" type="double"><value>0.1'
            "</value></simple></struct>",
            "must be 0 (it runs when triggered)",
        ),
        (
            '<struct name="Activity" type="Activity"><simple name="Scheduler" type="string"><value>FIFO</value>'
            "</simple></struct>",
            "Unknown scheduler type: 'FIFO'",
        ),
        (
            '<struct name="Activity" type="Activity"><simple name="Period" type="string"><value>fast</value>'
            "</simple></struct>",
            "'Period' of the Activity of 'A' must be a number (type double), got type string",
        ),
        (
            '<struct name="Activity" type="SlaveActivity"><simple name="Master" type="string"><value>M</value>'
            '</simple><simple name="Period" type="double"><value>1</value></simple></struct>',
            "both a Master and",
        ),
        (
            '<struct name="Activity" type="SequentialActivity"><simple name="Period" type="double"><value>1'
            "</value></simple></struct>",
            "valid fields: none",
        ),
        (
            '<struct name="Activity" type="PeriodicActivity"><simple name="Period" type="double"><value>inf'
            "</value></simple></struct>",
            "'Period' of the PeriodicActivity of 'A' must be a finite number of seconds >= 0, got inf",
        ),
        (
            '<struct name="Activity" type="Activity"><simple name="Period" type="double"><value>nan'
            "</value></simple></struct>",
            "must be a finite number of seconds >= 0, got nan",
        ),
        (
            '<struct name="Activity" type="PeriodicActivity"><simple name="Period" type="double"><value>0.1'
            '</value></simple><simple name="Priority" type="short"><value>200</value></simple></struct>',
            "'Priority' of the PeriodicActivity of 'A' must be 0..99, got 200",
        ),
        (
            '<struct name="Activity" type="NonPeriodicActivity"><simple name="Priority" type="short">'
            "<value>-5</value></simple></struct>",
            "must be 0..99, got -5",
        ),
    ],
)
def test_activity_structs_are_checked(write: Writer, activity: str, expected: str) -> None:
    path = write("app.xml", f'<struct name="A" type="Sensor">{activity}</struct>')
    assert expected in only_error(path)


def test_conn_policy_fields_are_checked(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="C" type="ConnPolicy">
          <simple name="sise" type="short"><value>3</value></simple>
          <simple name="type" type="string"><value>QUEUE</value></simple>
        </struct>
        """,
    )
    _, errors = parse_deployment(path)
    text = "\n".join(e.render() for e in errors)
    assert f"{path}:6: unknown field 'sise' in ConnPolicy 'C'; valid fields: type, size" in text
    assert f"{path}:7: field 'type' of ConnPolicy 'C': unknown value 'QUEUE'" in text


def test_supervision_values_are_checked(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="A" type="Sensor"><struct name="Supervision" type="PropertyBag">
          <simple name="OnFatalError" type="string"><value>reboot</value></simple>
          <simple name="MaxRestarts" type="long"><value>-1</value></simple>
        </struct></struct>
        """,
    )
    _, errors = parse_deployment(path)
    text = "\n".join(e.render() for e in errors)
    assert "'OnFatalError' of the Supervision of 'A' must be one of ignore, restart, shutdown" in text
    assert "'MaxRestarts' of the Supervision of 'A' must be >= 0" in text


def test_scripts_are_accepted_by_the_parser(write: Writer) -> None:
    path = write(
        "app.xml",
        """<struct name="A" type="Sensor">
          <simple name="ProgramScript" type="string"><value>prog.ops</value></simple>
          <simple name="StateMachineScript" type="string"><value>sm.osd</value></simple>
          <simple name="RunScript" type="string"><value>run.ops</value></simple>
        </struct>""",
    )
    spec, errors = parse_deployment(path)
    assert errors == [] and len(spec.components["A"].scripts) == 3  # refused later: "not supported yet"
