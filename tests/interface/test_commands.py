"""Commands: queued by the caller, executed in the receiver's engine, status as RTT 1.6 has it."""

from __future__ import annotations

import logging
import threading

import pytest

from deployer.core.activity import NonPeriodicActivity, SlaveActivity
from deployer.core.states import TaskState
from deployer.errors import ConfigError, TypeMismatchError
from deployer.interface import Command, CommandStatus, TaskContext, command
from deployer.interface.commands import CommandDispatch, CommandProcessor

from .conftest import running

S = CommandStatus


def status(d: CommandDispatch) -> CommandStatus:
    """Read the status afresh: a type checker carries an earlier ``d.status is X`` over to the next read."""
    return d.status


class Mover(TaskContext):
    def __init__(self, name: str = "mover", initial_state: TaskState = TaskState.Stopped) -> None:
        super().__init__(name, initial_state)
        self.position = 0.0
        self.target = 0.0
        self.threads: list[str] = []

    @command("Goto a position.", condition="reached", p="A position endpoint.")
    def goto(self, p: float) -> bool:
        self.threads.append(threading.current_thread().name)
        if p < 0:
            return False
        self.target = p
        return True

    def reached(self, p: float) -> bool:
        return self.position == p

    @command("Start a new cycle.")
    def cycle(self) -> bool:
        return True

    @command("Explode.")
    def explode(self) -> bool:
        raise RuntimeError("boom")

    def update_hook(self) -> None:
        if self.position < self.target:
            self.position += 1.0


def test_status_lifecycle_until_done():
    m = Mover()
    act = running(m)
    d = m.commands().get("goto")(2.0)
    assert d.status is S.Accepted and d.accepted() and not d.executed()
    act.execute()  # executes (condition: 0.0 != 2.0), then update_hook moves to 1.0
    assert status(d) is S.Valid and d.executed() and d.valid() and not d.done()
    act.execute()  # the engine re-checks first (1.0 != 2.0), then update_hook moves to 2.0
    assert status(d) is S.Valid
    act.execute()  # the engine sees it done
    assert status(d) is S.Done and d.done() and d.wait(0) is True


def test_status_order_supports_the_orocos_queries():
    assert (
        S.NotReady
        < S.Ready
        < S.Sent
        < S.NotAccepted
        < S.Accepted
        < S.Executed
        < S.NotValid
        < S.Valid
        < S.Done
    )


def test_a_rejected_command_is_not_valid():
    m = Mover()
    act = running(m)
    d = m.commands().get("goto")(-1.0)
    act.execute()
    assert d.status is S.NotValid
    assert d.executed() and not d.valid() and not d.done()
    assert d.wait(0) is False


def test_a_raising_command_is_not_valid_and_logged(caplog):
    m = Mover()
    act = running(m)
    d = m.commands().get("explode")()
    with caplog.at_level(logging.ERROR, logger="rtt"):
        act.execute()
    assert d.status is S.NotValid and isinstance(d.error, RuntimeError)
    assert "mover.explode raised" in caplog.text
    assert m.is_running()  # the component carries on


@pytest.mark.parametrize("state", [TaskState.Stopped, TaskState.PreOperational])
def test_not_accepted_when_the_receiver_is_not_active(state):
    m = Mover(initial_state=state)
    m.set_activity(SlaveActivity())
    d = m.commands().get("cycle")()
    assert d.status is S.NotAccepted and not d and not d.accepted()
    assert d.wait(0) is False


def test_accepted_in_the_active_state():
    m = Mover()
    act = SlaveActivity()
    m.set_activity(act)
    assert m.activate()
    d = m.commands().get("cycle")()
    act.execute()
    assert d.done()


def test_not_accepted_when_the_queue_is_full():
    m = Mover()
    act = running(m)
    CommandProcessor.of(m.engine).queue_size = 2
    first = [m.commands().get("cycle")() for _ in range(2)]
    third = m.commands().get("cycle")()
    assert [d.status for d in first] == [S.Accepted, S.Accepted]
    assert third.status is S.NotAccepted
    assert CommandProcessor.of(m.engine).rejected == 1
    act.execute()
    assert all(d.done() for d in first)
    assert m.commands().get("cycle")().accepted()  # room again


def test_stopping_the_engine_discards_queued_commands():
    m = Mover()
    running(m)
    d = m.commands().get("cycle")()
    assert d.status is S.Accepted
    assert m.stop()
    assert status(d) is S.NotAccepted and d.wait(0) is False
    assert m.commands().get("cycle")().status is S.NotAccepted


@pytest.mark.parametrize(
    ("condition", "expected_calls"),
    [
        ("all", [(1.0, "x")]),
        ("first", [(1.0,)]),
        ("none", [()]),
    ],
)
def test_completion_condition_forms(condition, expected_calls):
    calls: list[tuple[object, ...]] = []

    def all_args(self, a, b):
        calls.append((a, b))
        return True

    def first_arg(self, a):
        calls.append((a,))
        return True

    def no_args(self):
        calls.append(())
        return True

    forms = {"all": all_args, "first": first_arg, "none": no_args}
    cond = forms[condition]
    cond.__annotations__ = {"a": float, "b": str, "return": bool}
    if condition == "first":
        cond.__annotations__ = {"a": float, "return": bool}
    if condition == "none":
        cond.__annotations__ = {"return": bool}

    class Worker(TaskContext):
        check = cond

        @command("Work.", condition="check")
        def work(self, a: float, b: str) -> bool:
            return True

    w = Worker("w")
    act = running(w)
    d = w.commands().get("work")(1, "x")
    act.execute()
    assert d.done()
    assert calls == expected_calls


def test_a_condition_with_other_arguments_is_refused():
    with pytest.raises(
        ConfigError, match="a completion condition takes the command's arguments, only its first"
    ):

        class Odd(TaskContext):
            def check(self, a: float, b: float) -> bool:
                return True

            @command("Work.", condition="check")
            def work(self, a: float, b: float, c: float) -> bool:
                return True


def test_done_is_evaluated_in_the_callers_thread_when_the_receiver_does_not_step():
    m = Mover()
    act = running(m)
    d = m.commands().get("goto")(5.0)
    act.execute()
    assert not d.done()
    m.position = 5.0  # the effect happened without another engine step
    assert d.done()


def test_arguments_are_checked_in_the_caller():
    m = Mover()
    running(m)
    with pytest.raises(TypeMismatchError, match=r"mover\.goto: argument 'p'"):
        m.commands().get("goto")("far")
    with pytest.raises(TypeError, match=r"mover\.goto\(\) takes 1 positional argument but 2 were given"):
        m.commands().get("goto")(1.0, 2.0)
    d = m.commands().get("goto").invoke([3])  # the script path converts
    assert d.args == (3.0,)


def test_introspection_of_a_command():
    info = Mover().commands().get("goto").describe()
    assert (info.kind, info.return_type, info.description) == ("command", "bool", "Goto a position.")
    assert [(a.name, a.type_name, a.description) for a in info.arguments] == [
        ("p", "double", "A position endpoint.")
    ]


def test_a_command_must_return_bool():
    with pytest.raises(ConfigError, match="must return bool"):

        class Bad(TaskContext):
            @command("Bad.")
            def bad(self) -> int:
                return 1


def test_a_dynamic_command_must_belong_to_a_component():
    def fn() -> bool:
        return True

    cmd = Command("free", fn)
    with pytest.raises(ConfigError, match="belongs to no component"):
        cmd()
    tc = TaskContext("tc")
    tc.commands().add(cmd)
    act = running(tc)
    d = cmd()
    act.execute()
    assert d.done()


def test_commands_run_in_the_receivers_thread_and_wake_a_non_periodic_receiver():
    m = Mover()
    m.set_activity(NonPeriodicActivity(name="mover-thread"))
    assert m.start()
    try:
        d = m.commands().get("goto")(0.0)  # done at once: the position is 0.0 already
        assert d.wait(5.0)
        assert m.threads == ["mover-thread"]
    finally:
        m.stop()


def test_notify_is_called_when_finished():
    m = Mover()
    act = running(m)
    finished: list[str] = []
    d = m.commands().get("cycle").send(notify=lambda: finished.append("done"))
    assert finished == []
    act.execute()
    assert finished == ["done"] and d.done()
    refused = Mover("stopped").commands().get("cycle").send(notify=lambda: finished.append("refused"))
    assert refused.status is S.NotAccepted and finished == ["done", "refused"]


def test_wait_sees_a_condition_that_holds_after_the_receivers_last_step():
    """A waiter that began while the command was queued still polls the condition once it is Valid."""

    class SpyLock:
        def __init__(self, lock: threading.Lock) -> None:
            self.lock = lock
            self.waiting = threading.Event()

        def acquire(self, blocking: bool = True, timeout: float = -1) -> bool:
            self.waiting.set()
            return self.lock.acquire(blocking, timeout)

        def release(self) -> None:
            self.lock.release()

    m = Mover()
    act = running(m)
    d = m.commands().get("goto")(2.0)
    spy = SpyLock(d._done_lock)
    d._done_lock = spy  # type: ignore[assignment]
    results: list[bool] = []
    waiter = threading.Thread(target=lambda: results.append(d.wait()), daemon=True)
    waiter.start()
    assert spy.waiting.wait(10.0)  # the waiter sleeps while the command is only Accepted
    act.execute()  # executed and Valid; position 1.0, not reached
    assert status(d) is S.Valid
    m.position = 2.0  # the condition holds now, and the receiver is not stepped again
    waiter.join(10.0)
    if waiter.is_alive():
        d._finish(S.Done)  # release the stuck waiter before failing
    assert results == [True]


def test_wait_times_out():
    m = Mover()
    running(m)  # a slave activity nobody steps
    d = m.commands().get("cycle")()
    assert d.wait(0.01) is False
    assert d.status is S.Accepted


def test_the_queue_size_is_configurable_per_component():
    m = Mover()
    act = running(m)
    m.command_queue_size = 1
    assert m.commands().get("cycle")().accepted()
    assert not m.commands().get("cycle")().accepted()
    act.execute()
    with pytest.raises(ConfigError, match="at least 1"):
        m.command_queue_size = 0
