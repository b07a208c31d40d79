from __future__ import annotations

import os

import pytest

from deployer.service.sd_notify import Notifier, monotonic_usec, watchdog_interval
from tests.service.notify_socket import NotifyListener


def test_without_notify_socket_every_call_is_a_quiet_no_op() -> None:
    notifier = Notifier(environ={})
    assert not notifier.enabled
    assert notifier.ready() is False
    assert notifier.watchdog() is False


def test_messages_reach_a_path_socket(listener: NotifyListener) -> None:
    notifier = Notifier(environ={"NOTIFY_SOCKET": listener.address})
    assert notifier.ready(status="3 components running")
    assert notifier.watchdog()
    assert notifier.stopping()
    listener.drain()
    assert listener.messages == [
        {"READY": "1", "STATUS": "3 components running"},
        {"WATCHDOG": "1"},
        {"STOPPING": "1"},
    ]


def test_abstract_namespace_addresses_start_with_at(abstract_listener: NotifyListener) -> None:
    notifier = Notifier(environ={"NOTIFY_SOCKET": abstract_listener.address})
    assert notifier.status("hello")
    assert abstract_listener.wait_for(lambda m: "STATUS" in m) == {"STATUS": "hello"}


def test_reloading_carries_the_monotonic_time(listener: NotifyListener) -> None:
    notifier = Notifier(listener.address)
    before = monotonic_usec()
    notifier.reloading()
    message = listener.wait_for(lambda m: "RELOADING" in m)
    assert message["RELOADING"] == "1"
    assert before <= int(message["MONOTONIC_USEC"]) <= monotonic_usec()


def test_a_newline_in_a_status_cannot_inject_an_assignment(listener: NotifyListener) -> None:
    Notifier(listener.address).status("bad\nREADY=1")
    listener.drain()
    assert listener.messages == [{"STATUS": "bad READY=1"}]


def test_a_vanished_socket_is_reported_once_and_never_raises(caplog: pytest.LogCaptureFixture) -> None:
    notifier = Notifier("/tmp/no-such-dir-for-rtt-deployer/notify")
    assert notifier.ready() is False
    assert notifier.watchdog() is False
    warnings = [r for r in caplog.records if "cannot notify" in r.getMessage()]
    assert len(warnings) == 1


def test_watchdog_interval_reads_usec_and_respects_watchdog_pid() -> None:
    assert watchdog_interval({}) is None
    assert watchdog_interval({"WATCHDOG_USEC": "2000000"}) == 2.0
    assert watchdog_interval({"WATCHDOG_USEC": "2000000", "WATCHDOG_PID": str(os.getpid())}) == 2.0
    assert watchdog_interval({"WATCHDOG_USEC": "2000000", "WATCHDOG_PID": "1"}) is None
    assert watchdog_interval({"WATCHDOG_USEC": "soon"}) is None
    assert watchdog_interval({"WATCHDOG_USEC": "0"}) is None
