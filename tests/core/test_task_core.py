"""TaskCore: hook order, hook exceptions, run-time error states, counters, listeners."""

from __future__ import annotations

import logging

import pytest

from deployer.core.activity import SlaveActivity
from deployer.core.states import TaskState
from deployer.core.task_core import LIFECYCLE_OPERATIONS, OROCOS_TO_PYTHON, TaskCore
from tests.core.recorder import Recorder

S = TaskState


def running(name: str = "t") -> tuple[Recorder, SlaveActivity]:
    task = Recorder(name)
    act = SlaveActivity(engine=task.engine)
    assert task.start()
    return task, act


def test_full_life_calls_hooks_in_order() -> None:
    task = Recorder("t", S.PreOperational)
    act = SlaveActivity(engine=task.engine)
    assert task.start() is False  # PreOperational needs configure first
    assert task.configure() and task.start()
    act.execute()
    act.execute()
    assert task.stop() and task.cleanup()
    assert task.calls == ["configure", "start", "update", "update", "stop", "cleanup"]
    assert task.state is S.PreOperational


def test_activate_then_start_then_stop() -> None:
    task = Recorder()
    act = SlaveActivity(engine=task.engine)
    assert task.activate()
    act.execute()  # Active: processors run, update_hook does not
    assert task.start()
    act.execute()
    assert task.stop()
    assert task.calls == ["activate", "start", "update", "stop"]


def test_refusing_hooks() -> None:
    task = Recorder()
    act = SlaveActivity(engine=task.engine)
    task.refuse = {"configure"}
    assert task.configure() is False and task.state is S.PreOperational
    task.refuse = {"activate", "start"}
    assert task.configure()
    assert task.activate() is False and task.get_task_state() is S.Stopped and not act.is_running()
    assert task.start() is False and task.get_task_state() is S.Stopped and not act.is_running()
    task.refuse = set()
    assert task.start() and task.fatal()
    act.execute()
    task.refuse = {"reset"}
    assert task.reset_error() is True  # 1.6: resetHook false still leaves FatalError...
    assert task.state is S.PreOperational  # ...to PreOperational


def test_error_hook_replaces_update_hook_until_recovered() -> None:
    task, act = running()
    task.warning()
    act.execute()
    task.error()
    act.execute()
    task.recovered()
    act.execute()
    assert task.calls == ["start", "update", "error", "update"]


def test_warning_and_error_count_every_call_and_cleanup_resets() -> None:
    task, _act = running()
    for _ in range(3):
        task.warning()
    task.error()
    task.error()
    task.recovered()
    task.warning()
    assert (task.get_warning_count(), task.get_error_count()) == (4, 2)
    assert task.stop()
    assert task.warning() is False and task.get_warning_count() == 4  # not running: no count
    assert task.cleanup()
    assert (task.get_warning_count(), task.get_error_count()) == (0, 0)


def test_queries_follow_state_order() -> None:
    task, _act = running()
    assert task.is_running() and task.is_active() and task.is_configured()
    task.error()
    assert task.is_running() and task.in_run_time_error() and not task.in_run_time_warning()
    task.stop()
    assert not task.is_active() and task.is_configured()
    task.fatal()
    assert task.in_fatal_error() and not task.is_configured()
    assert task.get_state_name() == "FatalError" and task.state.letter == "F"


def test_slave_period_and_get_period() -> None:
    task = Recorder()
    SlaveActivity(engine=task.engine, period=0.01)
    assert task.get_period() == 0.01


@pytest.mark.parametrize("hook", ["configure", "activate", "start"])
def test_raising_transition_hook_refuses_the_transition(hook: str, caplog: pytest.LogCaptureFixture) -> None:
    task = Recorder()
    act = SlaveActivity(engine=task.engine)
    task.raise_in = {hook}
    with caplog.at_level(logging.ERROR, logger="rtt"):
        assert getattr(task, hook)() is False
    assert task.state is (S.PreOperational if hook == "configure" else S.Stopped)
    assert not act.is_running()
    assert any(r.exc_info and f"{hook}_hook() raised" in r.getMessage() for r in caplog.records)


@pytest.mark.parametrize("hook", ["update", "error"])
def test_raising_run_hook_enters_fatal_error(hook: str, caplog: pytest.LogCaptureFixture) -> None:
    task, act = running()
    if hook == "error":
        task.error()
    task.raise_in = {hook}
    with caplog.at_level(logging.ERROR, logger="rtt"):
        act.execute()
    assert task.state is S.FatalError
    assert task.calls == ["start", hook, "stop"]  # stop_hook once, activity stopped
    assert not act.is_running()
    assert any(r.exc_info and f"{hook}_hook() raised" in r.getMessage() for r in caplog.records)
    task.raise_in = set()
    assert task.reset_error() and task.get_task_state() is S.Stopped
    assert task.start()  # usable again


def test_raising_stop_hook(caplog: pytest.LogCaptureFixture) -> None:
    task, act = running()
    task.raise_in = {"stop"}
    with caplog.at_level(logging.ERROR, logger="rtt"):
        assert task.stop() is False
    assert task.state is S.FatalError and not act.is_running()
    assert any(r.exc_info and "stop_hook() raised" in r.getMessage() for r in caplog.records)


def test_raising_cleanup_hook() -> None:
    task = Recorder()
    task.raise_in = {"cleanup"}
    assert task.cleanup() is False
    assert task.state is S.FatalError


def test_raising_reset_hook_stays_in_fatal_error() -> None:
    task, act = running()
    task.fatal()
    act.execute()
    task.raise_in = {"reset"}
    assert task.reset_error() is False
    assert task.state is S.FatalError
    task.raise_in = set()
    assert task.reset_error() is True


def test_component_stopping_itself_from_update_hook() -> None:
    task, act = running()
    task.on_update = lambda t: t.stop() and None
    act.execute()
    assert task.calls == ["start", "update", "stop"]
    assert task.state is S.Stopped and not act.is_running()


def test_listeners_see_every_transition_in_order(caplog: pytest.LogCaptureFixture) -> None:
    task = Recorder("t", S.PreOperational)
    act = SlaveActivity(engine=task.engine)
    seen: list[tuple[str, TaskState, TaskState]] = []

    def bad(_task: TaskCore, _old: TaskState, _new: TaskState) -> None:
        raise ValueError("listener bug")

    task.add_state_listener(bad)
    task.add_state_listener(lambda t, old, new: seen.append((t.name, old, new)))
    with caplog.at_level(logging.ERROR, logger="rtt"):
        task.configure()
        task.start()
        task.warning()
        task.warning()  # no change of state: no event
        task.recovered()
        task.fatal()
        act.execute()
    assert seen == [
        ("t", S.PreOperational, S.Stopped),
        ("t", S.Stopped, S.Running),
        ("t", S.Running, S.RunTimeWarning),
        ("t", S.RunTimeWarning, S.Running),
        ("t", S.Running, S.FatalError),
    ]
    assert any("listener" in r.getMessage() for r in caplog.records)
    task.remove_state_listener(bad)
    seen.clear()
    task.reset_error()
    assert seen == [("t", S.FatalError, S.Stopped)]


def test_initial_state_must_be_stopped_or_preoperational() -> None:
    with pytest.raises(ValueError, match="Stopped or PreOperational"):
        TaskCore("x", S.Running)


def test_set_activity_refused_while_running() -> None:
    task, act = running()
    assert task.set_activity(SlaveActivity()) is False
    assert task.activity is act
    task.stop()
    other = SlaveActivity()
    assert task.set_activity(other) and task.activity is other and act.engine is None


def test_a_refused_activity_change_keeps_the_current_activity() -> None:
    _, busy = running()  # an activity that runs for another component
    task = Recorder("t")
    mine = SlaveActivity(engine=task.engine)
    assert task.set_activity(busy) is False
    assert task.activity is mine and mine.engine is task.engine
    assert task.set_activity(None) and task.activity is None and mine.engine is None


def test_lifecycle_operation_table_names_real_methods() -> None:
    task = Recorder()
    for op in LIFECYCLE_OPERATIONS:
        assert callable(getattr(task, op.python_name)), op
    assert OROCOS_TO_PYTHON["resetError"] == "reset_error"
    assert OROCOS_TO_PYTHON["isRunning"] == "is_running"


def test_update_and_trigger_forward_to_the_activity() -> None:
    task = Recorder()
    assert task.update() is False and task.trigger() is False
    act = SlaveActivity(engine=task.engine)
    assert task.update() is False  # not started
    task.start()
    assert task.update() is True
    assert task.calls == ["start", "update"]
    assert act.trigger() is False  # a slave without master has nobody to ask


def test_states_print_by_name() -> None:
    assert str(TaskState.RunTimeWarning) == "RunTimeWarning"
    assert f"{TaskState.Running}" == "Running"
