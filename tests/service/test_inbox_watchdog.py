from __future__ import annotations

import threading
import time

from deployer.service.inbox import Inbox
from deployer.service.sd_notify import Notifier
from deployer.service.watchdog import HealthReport, WatchdogGate
from tests.service.notify_socket import NotifyListener


def test_inbox_wakes_a_waiter_from_another_thread() -> None:
    inbox = Inbox()
    try:
        threading.Timer(0.05, inbox.post, args=("state",)).start()
        events: list[object] = []
        deadline = time.monotonic() + 10
        while not events and time.monotonic() < deadline:
            events = list(inbox.wait(5.0))
        assert [e.kind for e in events] == ["state"]  # type: ignore[attr-defined]
        assert inbox.wait(0) == []
    finally:
        inbox.close()


def test_inbox_keeps_events_in_order_with_their_arguments() -> None:
    inbox = Inbox()
    try:
        inbox.post("signal", 15)
        inbox.post("shutdown-request", 3, "Plant failed")
        events = inbox.wait(1.0)
        assert [(e.kind, e.args) for e in events] == [
            ("signal", (15,)),
            ("shutdown-request", (3, "Plant failed")),
        ]
    finally:
        inbox.close()


def test_watchdog_pings_at_half_the_timeout_while_healthy(listener: NotifyListener) -> None:
    gate = WatchdogGate(Notifier(listener.address), 2.0, lambda: HealthReport(True))
    assert gate.interval == 1.0
    assert gate.tick(100.0)  # first tick: at once
    assert not gate.tick(100.5)
    assert gate.tick(101.0)
    assert gate.pings == 2
    listener.drain()
    assert listener.messages == [{"WATCHDOG": "1"}, {"WATCHDOG": "1"}]


def test_watchdog_withholds_pings_while_unhealthy_and_resumes(listener: NotifyListener) -> None:
    health = {"report": HealthReport(True)}
    gate = WatchdogGate(Notifier(listener.address), 2.0, lambda: health["report"])
    assert gate.tick(0.0)
    health["report"] = HealthReport(False, "Plant is in FatalError")
    assert not gate.tick(1.0)
    assert gate.withheld_reason == "Plant is in FatalError"
    assert not gate.tick(5.0)
    health["report"] = HealthReport(True)
    assert gate.tick(5.5)  # rechecked soon after, not a whole interval later
    assert gate.withheld_reason is None


def test_watchdog_is_off_without_a_timeout() -> None:
    gate = WatchdogGate(Notifier(environ={}), None, lambda: HealthReport(True))
    assert not gate.enabled
    assert gate.next_due(0.0) is None
    assert not gate.tick(0.0)
