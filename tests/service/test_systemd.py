"""``deployer run`` as systemd runs it: the real sd_notify protocol over a real socket, real signals."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from tests.service.notify_socket import NotifyListener
from tests.service.subprocess_run import DeployerProcess, component, deployment

PLANT_AND_CONTROLLER = (
    '<struct name="Plant" type="Plant">{act}<simple name="AutoConf" type="boolean"><value>1</value></simple>'
    '<simple name="AutoStart" type="boolean"><value>1</value></simple>'
    '<struct name="Ports" type="PropertyBag"><simple name="Position" type="string"><value>P</value></simple>'
    '<simple name="Command" type="string"><value>C</value></simple></struct></struct>\n'
    '<struct name="Controller" type="Controller">{act}<simple name="AutoConf" type="boolean"><value>1</value>'
    '</simple><simple name="AutoStart" type="boolean"><value>1</value></simple>'
    '<simple name="UpdateProperties" type="string"><value>controller.cpf</value></simple>'
    '<struct name="Ports" type="PropertyBag"><simple name="Position" type="string"><value>P</value></simple>'
    '<simple name="Command" type="string"><value>C</value></simple></struct></struct>\n'
)
ACT = (
    '<struct name="Activity" type="PeriodicActivity"><simple name="Period" type="double"><value>0.01</value>'
    '</simple><simple name="Priority" type="short"><value>0</value></simple><simple name="Scheduler" '
    'type="string"><value>ORO_SCHED_OTHER</value></simple></struct>'
)
CONTROLLER_CPF = (
    '<?xml version="1.0"?><properties><simple name="Gain" type="double"><value>{gain}</value></simple>'
    "</properties>\n"
)


def _loop_deployment(tmp_path: Path) -> Path:
    (tmp_path / "controller.cpf").write_text(CONTROLLER_CPF.format(gain=2))
    return deployment(tmp_path / "loop.xml", PLANT_AND_CONTROLLER.format(act=ACT), imports=False)


def test_notify_ready_status_watchdog_reload_and_ordered_stop_on_sigterm(
    tmp_path: Path, listener: NotifyListener
) -> None:
    xml = _loop_deployment(tmp_path)
    with DeployerProcess(["run", str(xml)], tmp_path, listener, watchdog_usec=400_000) as proc:
        ready = listener.wait_for(lambda m: m.get("READY") == "1")
        assert ready.get("STATUS") == "2 components: 2 Running"
        # the watchdog is fed at half of WATCHDOG_USEC: a few pings within a second or so
        first = listener.wait_index(lambda m: m.get("WATCHDOG") == "1")
        listener.wait_index(lambda m: m.get("WATCHDOG") == "1", after=first)

        (tmp_path / "controller.cpf").write_text(CONTROLLER_CPF.format(gain=3))
        proc.signal(signal.SIGHUP)
        at = listener.wait_index(lambda m: m.get("RELOADING") == "1")
        assert int(listener.messages[at]["MONOTONIC_USEC"]) > 0
        listener.wait_index(lambda m: m.get("READY") == "1", after=at)

        proc.signal(signal.SIGTERM)
        code, _, err = proc.wait(timeout=10)
    assert code == 0, err
    listener.drain()
    assert listener.has("STOPPING", "1")
    assert "Reloaded properties of Controller" in err
    # ordered shutdown: reverse load order
    assert err.index("Stopped Controller") < err.index("Stopped Plant")
    assert err.index("Cleaned up Controller") < err.index("Cleaned up Plant")


def test_watchdog_stops_when_a_component_goes_fatal_and_the_run_ends_non_zero(
    tmp_path: Path, listener: NotifyListener
) -> None:
    xml = deployment(
        tmp_path / "failing.xml",
        component("Steady", "Failer"),
        component("Doomed", "Failer", props={"FailAfter": ("long", "40")}),
    )
    with DeployerProcess(["run", str(xml)], tmp_path, listener, watchdog_usec=200_000) as proc:
        listener.wait_for(lambda m: m.get("READY") == "1")
        listener.wait_for(lambda m: m.get("WATCHDOG") == "1")
        code, _, err = proc.wait(timeout=15)
    listener.drain()
    # the supervisor's default for FatalError is an ordered shutdown with exit code 3
    assert code == 3, err
    fatal = next(i for i, m in enumerate(listener.messages) if "FatalError" in m.get("STATUS", ""))
    assert "Doomed" in listener.messages[fatal]["STATUS"]
    assert not any(m.get("WATCHDOG") for m in listener.messages[fatal:])
    stopping = listener.wait_for(lambda m: m.get("STOPPING") == "1")
    assert "Doomed" in stopping.get("STATUS", "")
    assert "Doomed fails on purpose" in err


def test_watchdog_stops_when_a_component_stops_cycling(tmp_path: Path, listener: NotifyListener) -> None:
    frozen = component("Frozen", "Blocker", props={"BlockAfter": ("long", "20")})
    xml = deployment(tmp_path / "blocking.xml", frozen)
    args = ["run", "--shutdown-timeout", "0.5", str(xml)]
    with DeployerProcess(args, tmp_path, listener, watchdog_usec=400_000) as proc:
        listener.wait_index(lambda m: m.get("WATCHDOG") == "1")
        unhealthy = listener.wait_index(lambda m: "unhealthy: Frozen" in m.get("STATUS", ""))
        time.sleep(0.6)  # three ping intervals: none may come while Frozen is stuck
        listener.drain()
        assert not any(m.get("WATCHDOG") for m in listener.messages[unhealthy:])
        proc.signal(signal.SIGTERM)
        code, _, err = proc.wait(timeout=15)
    assert code == 1  # its stop cannot finish either: named, bounded
    assert "Frozen" in err


def test_sigterm_with_a_hung_stop_hook_gives_up_in_time_naming_it(tmp_path: Path) -> None:
    xml = deployment(tmp_path / "hang.xml", component("Stuck", "Hanger"))
    with DeployerProcess(["run", "--shutdown-timeout", "0.5", str(xml)], tmp_path) as proc:
        _wait_for_log(tmp_path / "orocos.log", "Successfully loaded")
        proc.signal(signal.SIGTERM)
        began = time.monotonic()
        code, _, err = proc.wait(timeout=15)
        took = time.monotonic() - began
    assert code == 1
    assert "shutdown did not finish within 0.5 s" in err
    assert "Stuck" in err
    assert took < 10  # far below the 30 s the hook would take


def test_a_second_ctrl_c_exits_at_once(tmp_path: Path, listener: NotifyListener) -> None:
    xml = deployment(tmp_path / "hang.xml", component("Stuck", "Hanger"))
    with DeployerProcess(["run", "--shutdown-timeout", "60", str(xml)], tmp_path, listener) as proc:
        listener.wait_for(lambda m: m.get("READY") == "1")
        proc.signal(signal.SIGINT)
        listener.wait_for(lambda m: m.get("STOPPING") == "1")
        proc.signal(signal.SIGINT)
        code, _, err = proc.wait(timeout=10)
    assert code == 130
    assert "second interrupt" in err


def test_journald_mode_prefixes_priorities(tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text('<?xml version="1.0"?><properties><struct name="A" type="Nope"/></properties>\n')
    proc = DeployerProcess(["run", "--journald", str(bad)], tmp_path)
    code, _, err = proc.wait(timeout=15)
    assert code == 1
    lines = [line for line in err.splitlines() if line.startswith("<")]
    assert any(line.startswith("<3>") and "[ ERROR" in line for line in lines), err
    assert any(line.startswith("<6>") for line in lines), err  # Info lines at priority 6
    # the problem itself is still printed plainly, file:line first
    assert f"{bad}:1: unknown component type 'Nope'" in err


def _wait_for_log(path: Path, text: str, timeout: float = 15.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.05)
    raise AssertionError(f"{text!r} not in {path} within {timeout} s")
