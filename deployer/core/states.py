"""The RTT 1.6 TaskContext states and the table of which lifecycle call is allowed from where.

The states are ordered as in RTT 1.6 because the queries are defined by comparison
(``isRunning`` is ``state >= Running``, ``isConfigured`` is ``state >= Stopped``).  The table is data
so one table-driven test covers every call from every state, and so the console can tell a user
*why* a call was refused.
"""

from __future__ import annotations

from enum import IntEnum


class TaskState(IntEnum):
    Init = 0
    PreOperational = 1
    FatalError = 2
    Stopped = 3
    Active = 4
    Running = 5
    RunTimeWarning = 6
    RunTimeError = 7

    def __str__(self) -> str:  # IntEnum would print the number; people read state names
        return self.name

    @property
    def letter(self) -> str:
        """The status character the TaskBrowser prints after a component name."""
        return _LETTERS[self]


_LETTERS = {
    TaskState.Init: "U",
    TaskState.PreOperational: "U",
    TaskState.FatalError: "F",
    TaskState.Stopped: "S",
    TaskState.Active: "A",
    TaskState.Running: "R",
    TaskState.RunTimeWarning: "W",
    TaskState.RunTimeError: "E",
}

_S = TaskState
RUNNING_STATES = frozenset({_S.Running, _S.RunTimeWarning, _S.RunTimeError})
ACTIVE_STATES = frozenset({_S.Active}) | RUNNING_STATES

#: Lifecycle call -> states of the *calling* task it is allowed from (RTT 1.6 TaskCore semantics).
#: Besides the state: ``activate`` and ``start`` need an activity, ``activate`` a stopped engine, and
#: ``stop`` a running one; tasks sharing an engine share its lifecycle (see ``task_core``).
ALLOWED_FROM: dict[str, frozenset[TaskState]] = {
    # configure is allowed while "state <= Stopped"; that includes FatalError in 1.6.
    "configure": frozenset({_S.Init, _S.PreOperational, _S.FatalError, _S.Stopped}),
    "cleanup": frozenset({_S.Stopped}),
    "activate": frozenset({_S.Stopped}),
    "start": frozenset({_S.Stopped, _S.Active}),
    # 1.6 stops whenever the activity runs: that includes a FatalError not yet handled by the engine.
    "stop": ACTIVE_STATES | {_S.FatalError},
    "reset_error": frozenset({_S.FatalError}),
    # the protected run-time transitions; warning/error count every call made from these states
    "warning": RUNNING_STATES,
    "error": RUNNING_STATES,
    "recovered": frozenset({_S.RunTimeWarning, _S.RunTimeError}),
    "fatal": frozenset(TaskState),
}
