"""Events: synchronous and asynchronous subscribers, storage policies, failing callbacks."""

from __future__ import annotations

import logging
import threading

import pytest

from deployer.core.activity import NonPeriodicActivity, SlaveActivity
from deployer.errors import ConfigError, TypeMismatchError
from deployer.interface import Event, OnlyFirst, OnlyLast, TaskContext
from deployer.interface.events import Handle

from .conftest import running


class Switch(TaskContext):
    turn = Event(bool, "Turn switch description", d="Direction")
    move = Event(float, float, float, "Move the axis.", x="X axis position", y="Y axis position", z="Z axis")


def test_synchronous_callbacks_run_in_the_emitters_thread_in_connect_order():
    s = Switch("s")
    seen: list[tuple[str, object, str]] = []
    s.turn.connect(lambda d: seen.append(("a", d, threading.current_thread().name)))
    s.turn.connect(lambda d: seen.append(("b", d, threading.current_thread().name)))
    s.turn(True)
    me = threading.current_thread().name
    assert seen == [("a", True, me), ("b", True, me)]


def test_handles_connect_and_disconnect():
    s = Switch("s")
    seen: list[float] = []
    h = s.move.setup(lambda x, y, z: seen.append(x + y + z))
    assert not h.connected()
    s.move.emit(1.0, 2.0, 3.0)
    assert seen == []
    assert h.connect() and h.connected() and not h.connect()
    s.move.emit(1.0, 2.0, 3.0)
    assert h.disconnect() and not h.connected()
    s.move.emit(4.0, 5.0, 6.0)
    assert seen == [6.0]
    h.connect()
    s.move(4, 5, 6)  # ints are converted for doubles
    assert seen == [6.0, 15.0]


def test_asynchronous_callbacks_run_in_the_chosen_components_engine():
    s = Switch("s")
    b = TaskContext("b")
    act = running(b)
    seen: list[bool] = []
    h = s.turn.connect(seen.append, b)
    assert not h.synchronous
    s.turn(True)
    assert seen == []
    act.execute()
    assert seen == [True]


@pytest.mark.parametrize(("policy", "expected"), [(OnlyFirst, [1.0]), (OnlyLast, [3.0])])
def test_storage_policy_when_fired_twice_before_handled(policy, expected):
    s = Switch("s")
    b = TaskContext("b")
    act = running(b)
    seen: list[float] = []
    h = s.move.connect(lambda x, y, z: seen.append(x), b, policy)
    for x in (1.0, 2.0, 3.0):
        s.move(x, 0.0, 0.0)
    act.execute()
    assert seen == expected
    assert h.dropped == (2 if policy is OnlyFirst else 0)
    s.move(4.0, 0.0, 0.0)  # handled: the next emission is stored again
    act.execute()
    assert seen == [*expected, 4.0]


def test_asynchronous_emissions_are_dropped_while_the_engine_is_not_running():
    s = Switch("s")
    b = TaskContext("b")
    b.set_activity(SlaveActivity())
    seen: list[bool] = []
    h = s.turn.connect(seen.append, b)
    s.turn(True)
    assert h.dropped == 1
    act = running(b)
    act.execute()
    assert seen == []
    s.turn(False)
    b.stop()  # queued but not handled: dropped on stop
    assert h.dropped == 2
    running(b).execute()
    assert seen == []


def test_a_raising_callback_is_logged_and_the_others_still_run(caplog):
    s = Switch("s")
    b = TaskContext("b")
    act = running(b)
    seen: list[str] = []

    def bad(d: bool) -> None:
        raise ValueError("broken subscriber")

    s.turn.connect(bad)
    s.turn.connect(lambda d: seen.append("sync"))
    s.turn.connect(bad, b)
    s.turn.connect(lambda d: seen.append("async"), b)
    with caplog.at_level(logging.ERROR, logger="rtt"):
        s.turn(True)  # the emitter is not affected
        act.execute()
    assert seen == ["sync", "async"]
    failures = [r for r in caplog.records if r.exc_info and "broken subscriber" in str(r.exc_info[1])]
    assert len(failures) == 2
    assert all("s.turn" in r.getMessage() and "bad" in r.getMessage() for r in failures)


def test_a_callback_may_disconnect_itself_during_emit():
    s = Switch("s")
    seen: list[int] = []
    handles: list[Handle] = []

    def once(d: bool) -> None:
        seen.append(1)
        handles[0].disconnect()

    handles.append(s.turn.connect(once))
    s.turn.connect(lambda d: seen.append(2))
    s.turn(True)
    s.turn(True)
    assert seen == [1, 2, 2]


def test_emit_checks_arguments():
    s = Switch("s")
    with pytest.raises(TypeError, match=r"s\.move\(\) missing 1 required positional argument"):
        s.move(1.0, 2.0)
    with pytest.raises(TypeMismatchError, match=r"s\.turn: argument 'd': expected a value of type bool"):
        s.turn(1)


def test_introspection_and_declaration_errors():
    s = Switch("s")
    info = s.events().get("move").describe()
    assert info.signature() == "void move( double x, double y, double z )"
    assert info.description == "Move the axis."
    assert Event(int, float).arguments[1].name == "arg2"
    with pytest.raises(ConfigError, match="describes 2 arguments but has 1 types"):
        Event(int, a="A", b="B")


def test_each_component_gets_its_own_event():
    a, b = Switch("a"), Switch("b")
    seen: list[bool] = []
    a.turn.connect(seen.append)
    b.turn(True)
    assert seen == [] and a.turn is not b.turn


def test_asynchronous_event_wakes_a_non_periodic_component():
    s = Switch("s")
    b = TaskContext("b")
    b.set_activity(NonPeriodicActivity())
    assert b.start()
    got = threading.Event()
    threads: list[str] = []

    def handler(d: bool) -> None:
        threads.append(threading.current_thread().name)
        got.set()

    try:
        s.turn.connect(handler, b)
        s.turn(True)
        assert got.wait(5.0)
    finally:
        b.stop()
    assert len(threads) == 1 and threads[0] != threading.current_thread().name


def test_two_handles_of_one_callback_are_independent():
    s = Switch("s")
    seen: list[bool] = []
    first, second = s.turn.connect(seen.append), s.turn.connect(seen.append)
    first.disconnect()
    s.turn(True)
    assert seen == [True] and second.connected()
