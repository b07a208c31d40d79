"""The run loop against a stand-in deployment: phases, notifications, exit codes, a hung shutdown."""

from __future__ import annotations

import signal
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field

from deployer.errors import ConfigError, SourceLocation
from deployer.service.runner import Runner, RunSettings
from deployer.service.sd_notify import Notifier
from tests.service.notify_socket import NotifyListener


@dataclass
class Health:
    ok: bool
    reason: str = ""


class Supervisor:
    def __init__(self) -> None:
        self.on_shutdown_request = None

    def summary(self) -> str:
        return "no restarts"


@dataclass
class FakeDeployment:
    fail_on: str | None = None
    hang_shutdown: threading.Event | None = None
    healthy: bool = True
    calls: list[str] = field(default_factory=list)
    errors: list[ConfigError] = field(default_factory=list)
    supervisor: Supervisor = field(default_factory=Supervisor)
    on_kick_start: object = None

    def kick_start(self, path: str) -> bool:
        self.calls.append(f"kick_start {path}")
        if callable(self.on_kick_start):
            self.on_kick_start()
        if path == self.fail_on:
            self.errors = [ConfigError("no such component type 'Nope'", location=SourceLocation(path, 7))]
            return False
        return True

    def shutdown(self, timeout: float = 5.0) -> bool:
        self.calls.append("shutdown")
        if self.hang_shutdown is not None:
            self.stuck_stop_hook()
        return True

    def stuck_stop_hook(self) -> None:
        assert self.hang_shutdown is not None
        self.hang_shutdown.wait()

    def reload(self) -> bool:
        self.calls.append("reload")
        return True

    def status_line(self) -> str:
        return "Plant[R] Controller[R]"

    def health(self) -> Health:
        return Health(self.healthy, "" if self.healthy else "Plant is in FatalError")

    def component_names(self) -> list[str]:
        return ["Plant", "Controller"]


def _runner(dep: FakeDeployment, listener: NotifyListener, **settings: float) -> tuple[Runner, list[str]]:
    reported: list[str] = []

    def report(errors: Sequence[ConfigError]) -> None:
        reported.extend(e.render() for e in errors)

    env = {"NOTIFY_SOCKET": listener.address, "WATCHDOG_USEC": "400000"}
    runner = Runner(
        dep,
        settings=RunSettings(**settings),  # type: ignore[arg-type]
        notifier=Notifier(environ=env),
        environ=env,
        report_errors=report,
    )
    return runner, reported


def test_bounded_run_notifies_ready_status_watchdog_then_stopping(listener: NotifyListener) -> None:
    dep = FakeDeployment()
    runner, reported = _runner(dep, listener, duration=0.3)
    assert runner.run(["site.cpf", "demo.xml"]) == 0
    assert dep.calls == ["kick_start site.cpf", "kick_start demo.xml", "shutdown"]
    assert reported == []
    listener.drain()
    ready = listener.index_of("READY", "1")
    assert 0 <= ready < listener.index_of("WATCHDOG", "1") < listener.index_of("STOPPING", "1")
    assert listener.has("STATUS", "Plant[R] Controller[R]")


def test_a_failed_file_stops_the_start_reports_file_line_and_tears_down(listener: NotifyListener) -> None:
    dep = FakeDeployment(fail_on="bad.xml")
    runner, reported = _runner(dep, listener, duration=5)
    assert runner.run(["good.xml", "bad.xml", "never.xml"]) == 1
    assert dep.calls == ["kick_start good.xml", "kick_start bad.xml", "shutdown"]
    assert reported == ["bad.xml:7: no such component type 'Nope'"]
    assert not listener.has("READY")
    assert listener.has("STOPPING", "1")


def test_a_supervisor_shutdown_request_ends_the_run_with_its_exit_code(listener: NotifyListener) -> None:
    dep = FakeDeployment()
    runner, _ = _runner(dep, listener, duration=30)
    assert dep.supervisor.on_shutdown_request is not None
    threading.Timer(0.1, dep.supervisor.on_shutdown_request, args=(3, "Plant entered FatalError")).start()
    assert runner.run(["demo.xml"]) == 3
    assert "supervisor" in runner.stop_reason
    assert dep.calls[-1] == "shutdown"


def test_sighup_reloads_between_reloading_and_ready(listener: NotifyListener) -> None:
    dep = FakeDeployment()
    runner, _ = _runner(dep, listener, duration=30)

    def poke() -> None:
        listener.wait_for(lambda m: m.get("READY") == "1")
        runner.inbox.post("signal", signal.SIGHUP)
        at = listener.wait_index(lambda m: "RELOADING" in m)
        listener.wait_index(lambda m: m.get("READY") == "1", after=at)
        runner.inbox.post("signal", signal.SIGTERM)

    helper = threading.Thread(target=poke)
    helper.start()
    assert runner.run(["demo.xml"]) == 0
    helper.join(10)
    assert dep.calls == ["kick_start demo.xml", "reload", "shutdown"]
    reloading = listener.index_of("RELOADING", "1")
    assert "MONOTONIC_USEC" in listener.messages[reloading]
    assert any(m.get("READY") == "1" for m in listener.messages[reloading + 1 :])


def test_a_stop_signal_during_start_up_skips_the_remaining_files(listener: NotifyListener) -> None:
    dep = FakeDeployment()
    runner, _ = _runner(dep, listener, duration=30)
    dep.on_kick_start = lambda: runner.inbox.post("signal", signal.SIGINT)
    assert runner.run(["a.xml", "b.xml"]) == 0
    assert dep.calls == ["kick_start a.xml", "shutdown"]


def test_no_watchdog_pings_while_unhealthy(listener: NotifyListener) -> None:
    dep = FakeDeployment(healthy=False)
    runner, _ = _runner(dep, listener, duration=0.5)
    assert runner.run(["demo.xml"]) == 0
    assert listener.has("READY", "1")
    assert not listener.has("WATCHDOG")
    assert any("unhealthy: Plant is in FatalError" in m.get("STATUS", "") for m in listener.messages)


def test_a_hung_shutdown_gives_up_in_time_and_names_the_hook(listener: NotifyListener) -> None:
    release = threading.Event()
    dep = FakeDeployment(hang_shutdown=release)
    runner, reported = _runner(dep, listener, duration=0.05, shutdown_timeout=0.2)
    try:
        assert runner.run(["demo.xml"]) == 1
        assert runner.hung
        assert len(reported) == 1
        assert "shutdown did not finish within 0.2 s: stuck in stuck_stop_hook" in reported[0]
        assert "Plant[R] Controller[R]" in reported[0]
    finally:
        release.set()


def test_a_status_line_that_raises_during_a_reload_does_not_end_the_service(listener: NotifyListener) -> None:
    class BrokenStatus(FakeDeployment):
        def status_line(self) -> str:
            if "reload" in self.calls:
                raise RuntimeError("state table torn")
            return super().status_line()

    dep = BrokenStatus()
    runner, _ = _runner(dep, listener, duration=30)
    assert runner.reload() is True
    assert listener.wait_for(lambda m: m.get("READY") == "1").get("STATUS") == "status unknown"
    assert dep.calls == ["reload"]
    runner.inbox.close()
