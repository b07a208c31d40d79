"""Supervision: FatalError/RunTimeError policies, restart back-off on a ManualClock, health, summary."""

from __future__ import annotations

import logging
import threading
import time

import pytest

from deployer.core.clock import ManualClock
from deployer.core.states import TaskState
from deployer.core.task_core import TaskCore
from deployer.deployment import (
    EXIT_FATAL_ERROR,
    EXIT_RUN_TIME_ERROR,
    ComponentRegistry,
    DeploymentComponent,
    Supervisor,
)
from tests.deployment.sample_components import Fragile

from .conftest import Writer, component, flags, periodic, slave


def supervision(**fields: str) -> str:
    kinds = {
        "MaxRestarts": "long",
        "RestartBackoff": "double",
        "MaxBackoff": "double",
        "RestartWindow": "double",
    }
    inner = "".join(
        f'<simple name="{k}" type="{kinds.get(k, "string")}"><value>{v}</value></simple>'
        for k, v in fields.items()
    )
    return f'<struct name="Supervision" type="PropertyBag">{inner}</struct>'


class Requests:
    def __init__(self) -> None:
        self.calls: list[tuple[int, str]] = []

    def __call__(self, exit_code: int, reason: str) -> None:
        self.calls.append((exit_code, reason))


@pytest.fixture
def requests(deployer: DeploymentComponent) -> Requests:
    recorder = Requests()
    deployer.supervisor.on_shutdown_request = recorder
    return recorder


def start_fragile(deployer: DeploymentComponent, write: Writer, *parts: str) -> Fragile:
    path = write("app.xml", component("F", "Fragile", slave(), flags(), *parts))
    assert deployer.kick_start(str(path)), [e.render() for e in deployer.errors]
    fragile = deployer.get_component("F")
    assert isinstance(fragile, Fragile)
    return fragile


def fail(fragile: Fragile, *, fatal: bool = True) -> None:
    if fatal:
        fragile.fail_fatal = True
    else:
        fragile.fail_error = True
    fragile.update()  # the engine step runs update_hook, which fails


def test_fatal_error_shuts_the_deployment_down_by_default(
    deployer: DeploymentComponent, write: Writer, requests: Requests
) -> None:
    fragile = start_fragile(deployer, write)
    fail(fragile)
    assert fragile.get_task_state() is TaskState.FatalError
    assert requests.calls == []  # the listener only queued it; the supervisor acts in poll()
    deployer.supervisor.poll()
    assert requests.calls == [(EXIT_FATAL_ERROR, "F entered FatalError; its policy is 'shutdown'")]
    health = deployer.health()
    assert not health.ok and health.reason == "F is in FatalError"
    assert deployer.status_line() == "1 component: 1 FatalError (F)"


def test_run_time_error_is_ignored_with_a_warning_by_default(
    deployer: DeploymentComponent, write: Writer, requests: Requests, caplog: pytest.LogCaptureFixture
) -> None:
    fragile = start_fragile(deployer, write)
    fail(fragile, fatal=False)
    with caplog.at_level(logging.WARNING, logger="rtt"):
        deployer.supervisor.poll()
    assert fragile.get_task_state() is TaskState.RunTimeError
    assert requests.calls == []
    assert "F entered RunTimeError (error #1); its policy is 'ignore'" in caplog.text
    assert deployer.health().ok


def test_restart_with_exponential_backoff_then_shutdown_when_exhausted(
    deployer: DeploymentComponent,
    write: Writer,
    requests: Requests,
    clock: ManualClock,
    events: list[tuple[str, str]],
) -> None:
    fragile = start_fragile(
        deployer, write, supervision(OnFatalError="restart", MaxRestarts="2", RestartBackoff="1.0")
    )
    supervisor = deployer.supervisor
    fail(fragile)
    supervisor.poll()
    assert deployer.health().ok  # a restart is on its way
    clock.advance(0.9)
    supervisor.poll()
    assert fragile.get_task_state() is TaskState.FatalError
    events.clear()
    clock.advance(0.2)
    supervisor.poll()
    assert fragile.get_task_state() is TaskState.Running
    assert events == [("F", "configure"), ("F", "start")]  # stop_hook ran when it failed
    assert supervisor.restarts("F") == 1

    fail(fragile)
    supervisor.poll()
    clock.advance(1.9)  # the second delay is doubled: 2 s
    supervisor.poll()
    assert fragile.get_task_state() is TaskState.FatalError
    clock.advance(0.2)
    supervisor.poll()
    assert fragile.get_task_state() is TaskState.Running and supervisor.restarts("F") == 2

    fail(fragile)
    supervisor.poll()
    assert requests.calls == [
        (EXIT_FATAL_ERROR, "F entered FatalError again after 2 restart(s) (MaxRestarts 2)")
    ]
    assert "F: 3 failure(s), last FatalError, 2 restart(s)" in supervisor.summary()


def test_restarts_older_than_the_window_are_forgotten(
    deployer: DeploymentComponent, write: Writer, requests: Requests, clock: ManualClock
) -> None:
    fragile = start_fragile(
        deployer,
        write,
        supervision(OnFatalError="restart", MaxRestarts="1", RestartBackoff="0.5", RestartWindow="10"),
    )
    for _ in range(3):
        fail(fragile)
        deployer.supervisor.poll()
        clock.advance(0.6)
        deployer.supervisor.poll()
        assert fragile.is_running()
        clock.advance(20.0)
    assert requests.calls == [] and deployer.supervisor.restarts("F") == 3


def test_run_time_error_restart_stops_and_starts_again(
    deployer: DeploymentComponent, write: Writer, clock: ManualClock, events: list[tuple[str, str]]
) -> None:
    fragile = start_fragile(deployer, write, supervision(OnRunTimeError="restart", RestartBackoff="0"))
    fail(fragile, fatal=False)
    events.clear()
    deployer.supervisor.poll()
    assert fragile.get_task_state() is TaskState.Running
    assert events == [("F", "stop"), ("F", "configure"), ("F", "start")]


def test_run_time_error_can_shut_down_with_its_own_exit_code(
    deployer: DeploymentComponent, write: Writer, requests: Requests
) -> None:
    fragile = start_fragile(deployer, write, supervision(OnRunTimeError="shutdown"))
    fail(fragile, fatal=False)
    deployer.supervisor.poll()
    assert requests.calls and requests.calls[0][0] == EXIT_RUN_TIME_ERROR


def test_ignored_fatal_errors_do_not_fail_health(
    deployer: DeploymentComponent, write: Writer, requests: Requests
) -> None:
    fragile = start_fragile(deployer, write, supervision(OnFatalError="ignore"))
    fail(fragile)
    deployer.supervisor.poll()
    assert requests.calls == [] and deployer.health().ok


def test_without_a_service_layer_the_request_is_recorded(
    deployer: DeploymentComponent, write: Writer
) -> None:
    fragile = start_fragile(deployer, write)
    fail(fragile)
    deployer.supervisor.poll()
    assert deployer.supervisor.shutdown_requested is not None
    assert deployer.supervisor.shutdown_event.is_set()


def test_health_sees_a_periodic_component_that_stopped_stepping(write: Writer) -> None:
    activity_clock, supervisor_clock = ManualClock(), ManualClock()
    deployer = DeploymentComponent(
        registry=ComponentRegistry(),
        clock=activity_clock,
        supervisor=Supervisor(clock=supervisor_clock, threaded=False),
        prepare_realtime=False,
    )
    try:
        path = write("app.xml", component("S", "Sensor", periodic(0.1), flags()))
        assert deployer.kick_start(str(path))
        assert deployer.health().ok  # first call: the baseline
        supervisor_clock.advance(0.6)  # less than two periods plus grace: not judged yet
        assert deployer.health().ok
        supervisor_clock.advance(0.2)  # 0.8 s and not one cycle: stuck
        health = deployer.health()
        assert not health.ok and "S has not stepped for 0.8 s (period 0.1 s)" in health.reason
        activity_clock.advance(1.0)
        supervisor_clock.advance(1.0)
        assert deployer.health().ok
    finally:
        deployer.shutdown()


def test_the_summary_reports_overruns(
    deployer: DeploymentComponent, write: Writer, clock: ManualClock
) -> None:
    path = write("app.xml", component("S", "Sensor", periodic(0.01), flags()))
    assert deployer.kick_start(str(path))
    sensor = deployer.get_component("S")
    original = sensor.update_hook

    def slow_step() -> None:
        original()
        clock.sleep_until(clock.now() + 0.025)  # the step takes 2.5 periods

    sensor.update_hook = slow_step  # type: ignore[method-assign]
    clock.advance(0.001)
    assert "S: 1 overrun(s), 2 deadline(s) skipped" in deployer.supervisor.summary()


def test_the_supervisor_thread_restarts_a_component(write: Writer) -> None:
    """Real threads: generous bounds, no timing assertions."""
    deployer = DeploymentComponent(registry=ComponentRegistry(), prepare_realtime=False)
    try:
        path = write(
            "app.xml",
            component(
                "F", "Fragile", slave(), flags(), supervision(OnFatalError="restart", RestartBackoff="0.01")
            ),
        )
        assert deployer.kick_start(str(path))
        fragile = deployer.get_component("F")
        assert isinstance(fragile, Fragile)
        restarted = threading.Event()

        def on_change(task: TaskCore, old: TaskState, new: TaskState) -> None:
            if new is TaskState.Running:
                restarted.set()

        fragile.add_state_listener(on_change)
        fail(fragile)
        assert restarted.wait(10.0)
        deadline = time.monotonic() + 10.0
        while deployer.supervisor.restarts("F") != 1 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert deployer.supervisor.restarts("F") == 1
    finally:
        assert deployer.shutdown()
