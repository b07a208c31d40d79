"""ExecutionEngine: step order, pluggable processors, FatalError, child tasks sharing an engine."""

from __future__ import annotations

import logging

import pytest

from deployer.core.activity import SlaveActivity
from deployer.core.engine import COMMANDS, EVENTS, PROGRAMS, STATE_MACHINES, ExecutionEngine, Processor
from deployer.core.states import TaskState
from tests.core.recorder import Recorder

S = TaskState


class Proc:
    def __init__(self, name: str, slot: int, journal: list[str]) -> None:
        self.name = name
        self.slot = slot
        self.journal = journal
        self.raise_in_step = False
        self.stop_activity = False

    def step(self) -> None:
        self.journal.append(self.name)
        if self.raise_in_step:
            raise RuntimeError("processor bug")
        if self.stop_activity:
            self.stop_activity = False
            act = engine_of[self].activity
            assert act is not None
            act.stop()

    def on_engine_start(self) -> None:
        self.journal.append(f"{self.name}.start")

    def on_engine_stop(self) -> None:
        self.journal.append(f"{self.name}.stop")


engine_of: dict[Proc, ExecutionEngine] = {}


def family(journal: list[str]) -> tuple[Recorder, Recorder, Recorder, SlaveActivity]:
    owner = Recorder("owner", journal=journal)
    child1 = Recorder("child1", engine=owner.engine, journal=journal)
    child2 = Recorder("child2", engine=owner.engine, journal=journal)
    return owner, child1, child2, SlaveActivity(engine=owner.engine)


def with_processors(engine: ExecutionEngine, journal: list[str]) -> dict[str, Proc]:
    procs = {
        name: Proc(name, slot, journal)
        for name, slot in [
            ("events", EVENTS),
            ("programs", PROGRAMS),
            ("plugin", 250),
            ("commands", COMMANDS),
            ("states", STATE_MACHINES),
        ]
    }
    for proc in procs.values():  # added out of order on purpose
        engine.add_processor(proc)
        engine_of[proc] = engine
    return procs


def test_processor_protocol() -> None:
    assert isinstance(Proc("p", 1, []), Processor)


def test_step_order_processors_then_owner_then_children() -> None:
    journal: list[str] = []
    owner, _c1, _c2, act = family(journal)
    with_processors(owner.engine, journal)
    assert owner.start()
    assert journal == [
        "owner.start",
        "child1.start",
        "child2.start",
        "programs.start",
        "states.start",
        "plugin.start",
        "commands.start",
        "events.start",
    ]
    journal.clear()
    act.execute()
    assert journal == [
        "programs",
        "states",
        "plugin",
        "commands",
        "events",
        "owner.update",
        "child1.update",
        "child2.update",
    ]
    journal.clear()
    owner.stop()
    # processors finalize first; then stop hooks: children in reverse order, owner last (1.6 finalize)
    assert journal == [
        "programs.stop",
        "states.stop",
        "plugin.stop",
        "commands.stop",
        "events.stop",
        "child2.stop",
        "child1.stop",
        "owner.stop",
    ]


def owner_with_processors(journal: list[str]) -> tuple[Recorder, SlaveActivity, dict[str, Proc]]:
    """A stopped owner on a SlaveActivity whose engine has every kind of processor."""
    owner = Recorder("owner", journal=journal)
    act = SlaveActivity(engine=owner.engine)
    return owner, act, with_processors(owner.engine, journal)


def test_raising_processor_keeps_its_place(caplog: pytest.LogCaptureFixture) -> None:
    journal: list[str] = []
    owner, act, procs = owner_with_processors(journal)
    procs["states"].raise_in_step = True
    owner.start()
    journal.clear()
    with caplog.at_level(logging.ERROR, logger="rtt"):
        act.execute()
        act.execute()
    assert journal.count("states") == 2 and journal.count("owner.update") == 2
    assert owner.state is S.Running
    assert any("raised in step()" in r.getMessage() for r in caplog.records)


def test_processor_stopping_the_activity_ends_the_step() -> None:
    journal: list[str] = []
    owner, act, procs = owner_with_processors(journal)
    procs["plugin"].stop_activity = True
    owner.start()
    journal.clear()
    act.execute()
    assert journal[:3] == ["programs", "states", "plugin"]
    assert "commands" not in journal and "owner.update" not in journal
    assert owner.state is S.Stopped and journal[-1] == "owner.stop"


def test_processor_added_while_running_is_started_and_removed_is_stopped() -> None:
    journal: list[str] = []
    owner = Recorder("owner", journal=journal)
    SlaveActivity(engine=owner.engine)
    owner.start()
    late = Proc("late", COMMANDS, journal)
    owner.engine.add_processor(late)
    assert owner.engine.remove_processor(late) is True
    assert owner.engine.remove_processor(late) is False
    assert journal == ["owner.start", "late.start", "late.stop"]


def test_fatal_error_calls_stop_hook_once_and_stops_the_activity() -> None:
    journal: list[str] = []
    owner, act, _ = owner_with_processors(journal)
    owner.start()
    owner.on_update = lambda t: t.fatal() and None
    journal.clear()
    act.execute()
    assert not act.is_running()
    assert owner.state is S.FatalError
    # the rest of the step is skipped, processors drop their work, then the one stop_hook
    assert journal[-1] == "owner.stop" and journal.count("owner.stop") == 1
    assert journal[:-1] == ["programs", "states", "plugin", "commands", "events", "owner.update"] + [
        f"{p}.stop" for p in ("programs", "states", "plugin", "commands", "events")
    ]
    act.execute()
    owner.stop()
    assert journal.count("owner.stop") == 1


def test_fatal_error_of_a_child_stops_the_shared_engine() -> None:
    journal: list[str] = []
    owner, child1, child2, act = family(journal)
    owner.start()
    child1.on_update = lambda t: t.fatal() and None
    journal.clear()
    act.execute()
    assert journal == ["owner.update", "child1.update", "child2.stop", "child1.stop", "owner.stop"]
    assert (owner.state, child1.state, child2.state) == (S.Stopped, S.FatalError, S.Stopped)
    assert not act.is_running()
    assert owner.start() is False  # 1.6: a task of the engine is in FatalError
    assert child1.reset_error() and owner.start()
    assert {t.state for t in (owner, child1, child2)} == {S.Running}


def test_any_task_starts_and_stops_the_whole_engine() -> None:
    journal: list[str] = []
    owner, child1, child2, act = family(journal)
    assert child2.start()
    assert {t.state for t in (owner, child1, child2)} == {S.Running}
    assert child1.stop()
    assert {t.state for t in (owner, child1, child2)} == {S.Stopped}
    assert child1.activate() and {t.state for t in (owner, child1, child2)} == {S.Active}
    assert owner.start() and {t.state for t in (owner, child1, child2)} == {S.Running}
    assert journal.count("child2.stop") == 1 and act.is_running()


def test_unconfigured_child_prevents_start(caplog: pytest.LogCaptureFixture) -> None:
    journal: list[str] = []
    owner = Recorder("owner", journal=journal)
    Recorder("child", S.PreOperational, engine=owner.engine, journal=journal)
    act = SlaveActivity(engine=owner.engine)
    with caplog.at_level(logging.ERROR, logger="rtt"):
        assert owner.start() is False
    assert journal == [] and owner.state is S.Stopped and not act.is_running()
    assert any("child sharing its engine is PreOperational" in r.getMessage() for r in caplog.records)


def test_failing_child_start_rewinds_those_already_started() -> None:
    journal: list[str] = []
    owner, child1, child2, act = family(journal)
    child2.refuse = {"start"}
    assert owner.start() is False
    assert journal == ["owner.start", "child1.start", "child2.start", "child1.stop", "owner.stop"]
    assert {t.state for t in (owner, child1, child2)} == {S.Stopped}
    assert not act.is_running()


def test_failing_start_from_active_keeps_everyone_active() -> None:
    journal: list[str] = []
    owner, child1, child2, act = family(journal)
    assert owner.activate()
    child1.refuse = {"start"}
    journal.clear()
    assert owner.start() is False
    assert journal == ["owner.start", "child1.start"]
    assert {t.state for t in (owner, child1, child2)} == {S.Active} and act.is_running()
    assert owner.stop()
    assert journal[-3:] == ["child2.stop", "child1.stop", "owner.stop"]


def test_task_joining_a_running_engine_waits_for_the_next_start() -> None:
    journal: list[str] = []
    owner = Recorder("owner", journal=journal)
    act = SlaveActivity(engine=owner.engine)
    owner.start()
    late = Recorder("late", engine=owner.engine, journal=journal)
    assert late.start() is False and late.stop() is False
    act.execute()
    assert "late.update" not in journal
    owner.stop()
    assert "late.stop" not in journal
    assert owner.start() and late.state is S.Running


def test_starting_the_activity_directly_starts_the_tasks() -> None:
    # 1.6 code: PeriodicActivity act(5, 0.001, task->engine()); act.start();
    task = Recorder()
    act = SlaveActivity(engine=task.engine)
    assert act.start() and task.state is S.Running
    assert act.stop() and task.get_task_state() is S.Stopped
    assert task.calls == ["start", "stop"]


def test_slave_needs_a_running_master() -> None:
    master_task = Recorder("master")
    master = SlaveActivity(engine=master_task.engine, period=0.01)
    slave_task = Recorder("slave")
    slave = SlaveActivity(master, slave_task.engine)
    assert slave_task.start() is False
    master_task.start()
    assert slave_task.start()
    assert slave.get_period() == 0.01 and slave.is_periodic()
    master_task.on_update = lambda _t: slave.execute() and None
    master.execute()
    assert slave_task.calls == ["start", "update"]
    assert slave.is_in_thread() is False  # only while its step runs


def test_slave_stop_from_another_thread_waits_for_the_step_in_progress() -> None:
    import threading

    task = Recorder("slave")
    act = SlaveActivity(engine=task.engine)
    task.start()
    entered, release = threading.Event(), threading.Event()

    def slow(_t: Recorder) -> None:
        entered.set()
        release.wait(10.0)

    task.on_update = slow
    stepper = threading.Thread(target=act.execute)
    stepper.start()
    assert entered.wait(10.0)
    stopper = threading.Thread(target=task.stop)
    stopper.start()
    stopper.join(0.05)
    assert stopper.is_alive() and task.calls == ["start", "update"]  # stop_hook not during update_hook
    release.set()
    stopper.join(10.0)
    stepper.join(10.0)
    assert task.calls == ["start", "update", "stop"] and task.state is S.Stopped
