"""Every lifecycle call from every reachable state: result, hooks run, state reached.

The expectations are written out here, independently of ``ALLOWED_FROM``; the test also checks that
the two agree, so the table the console shows users cannot drift from what the code does.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from deployer.core.activity import SlaveActivity
from deployer.core.states import ALLOWED_FROM, TaskState
from tests.core.recorder import Recorder

S = TaskState


def _in(state: TaskState, *steps: str) -> Callable[[], tuple[Recorder, SlaveActivity]]:
    def make() -> tuple[Recorder, SlaveActivity]:
        task = Recorder("t", S.PreOperational if state is S.PreOperational else S.Stopped)
        act = SlaveActivity(engine=task.engine)
        for step in steps:
            if step == "execute":
                act.execute()
            else:
                assert getattr(task, step)() is True, step
        assert task.state is state
        task.calls.clear()
        return task, act

    return make


#: label -> (setup, activity runs afterwards)
SETUPS: dict[str, tuple[Callable[[], tuple[Recorder, SlaveActivity]], bool]] = {
    "PreOperational": (_in(S.PreOperational), False),
    "Stopped": (_in(S.Stopped), False),
    "Active": (_in(S.Active, "activate"), True),
    "Running": (_in(S.Running, "start"), True),
    "RunTimeWarning": (_in(S.RunTimeWarning, "start", "warning"), True),
    "RunTimeError": (_in(S.RunTimeError, "start", "error"), True),
    # fatal() handled by the engine's next step: activity stopped, stop_hook already ran
    "FatalError": (_in(S.FatalError, "start", "fatal", "execute"), False),
    # fatal() called, the engine has not stepped yet: the activity still runs
    "FatalError-pending": (_in(S.FatalError, "start", "fatal"), True),
}

#: (call, setup label) -> (returns, hooks run, state after, activity runs after).  Missing = refused.
ALLOWED: dict[tuple[str, str], tuple[bool, list[str], TaskState, bool]] = {
    ("configure", "PreOperational"): (True, ["configure"], S.Stopped, False),
    ("configure", "Stopped"): (True, ["configure"], S.Stopped, False),
    ("configure", "FatalError"): (True, ["configure"], S.Stopped, False),
    ("configure", "FatalError-pending"): (True, ["stop", "configure"], S.Stopped, False),
    ("cleanup", "Stopped"): (True, ["cleanup"], S.PreOperational, False),
    ("activate", "Stopped"): (True, ["activate"], S.Active, True),
    ("start", "Stopped"): (True, ["start"], S.Running, True),
    ("start", "Active"): (True, ["start"], S.Running, True),
    ("stop", "Active"): (True, ["stop"], S.Stopped, False),
    ("stop", "Running"): (True, ["stop"], S.Stopped, False),
    ("stop", "RunTimeWarning"): (True, ["stop"], S.Stopped, False),
    ("stop", "RunTimeError"): (True, ["stop"], S.Stopped, False),
    ("stop", "FatalError-pending"): (True, ["stop"], S.FatalError, False),
    ("reset_error", "FatalError"): (True, ["reset"], S.Stopped, False),
    ("reset_error", "FatalError-pending"): (True, ["stop", "reset"], S.Stopped, False),
    ("warning", "Running"): (True, [], S.RunTimeWarning, True),
    ("warning", "RunTimeWarning"): (True, [], S.RunTimeWarning, True),
    ("warning", "RunTimeError"): (True, [], S.RunTimeWarning, True),
    ("error", "Running"): (True, [], S.RunTimeError, True),
    ("error", "RunTimeWarning"): (True, [], S.RunTimeError, True),
    ("error", "RunTimeError"): (True, [], S.RunTimeError, True),
    ("recovered", "RunTimeWarning"): (True, [], S.Running, True),
    ("recovered", "RunTimeError"): (True, [], S.Running, True),
}
for _label, (_setup, _runs) in SETUPS.items():
    # fatal() from anywhere: FatalError at once; the engine's next step (if it runs) does the rest
    ALLOWED[("fatal", _label)] = (True, [], S.FatalError, _runs)

#: In ALLOWED_FROM by state, but refused for another reason the table's comment names.
REFUSED_BY_CONDITION = {("stop", "FatalError")}  # the activity no longer runs

CALLS = sorted(ALLOWED_FROM)


@pytest.mark.parametrize("label", list(SETUPS))
@pytest.mark.parametrize("call", CALLS)
def test_call_from_state(call: str, label: str) -> None:
    setup, runs_before = SETUPS[label]
    task, act = setup()
    before = task.state
    result = getattr(task, call)()
    expected = ALLOWED.get((call, label))
    if expected is None:
        assert result is False
        assert task.calls == []
        assert task.state is before
        assert act.is_running() is runs_before
    else:
        returns, hooks, state, runs = expected
        assert result is returns
        assert task.calls == hooks
        assert task.state is state
        assert act.is_running() is runs


@pytest.mark.parametrize("call", CALLS)
def test_table_agrees_with_allowed_from(call: str) -> None:
    for label in SETUPS:
        state = S.FatalError if label.startswith("FatalError") else S.__members__[label]
        allowed_here = (call, label) in ALLOWED
        if (call, label) in REFUSED_BY_CONDITION:
            assert state in ALLOWED_FROM[call] and not allowed_here
            continue
        assert allowed_here is (state in ALLOWED_FROM[call]), (call, label)


def test_lifecycle_calls_need_an_activity() -> None:
    task = Recorder()
    assert task.get_period() == -1.0
    assert task.activate() is False
    assert task.start() is False
    assert task.stop() is False
    assert task.calls == []
    assert task.state is S.Stopped


def test_fatal_from_a_running_state_stops_at_the_next_step() -> None:
    for label in ("Active", "Running", "RunTimeWarning", "RunTimeError"):
        task, act = SETUPS[label][0]()
        task.fatal()
        assert task.calls == []
        act.execute()
        assert task.calls == ["stop"], label
        assert task.state is S.FatalError
        assert not act.is_running()
        act.execute()  # nothing more happens
        assert task.calls == ["stop"]
