"""The ExecutionEngine: one step runs every processor, then the hooks of the tasks it serves.

Step order is RTT 1.6's: programs, state machines, commands, events, then ``update_hook`` for a
task in Running/RunTimeWarning or ``error_hook`` in RunTimeError.  The engine does not know what a
command or a program is: each is a :class:`Processor` plugged in at a *slot*, and processors are
sorted by slot.  A task in FatalError gets its ``stop_hook`` and, if it owns the engine, the
activity is stopped.

An engine serves its owner and any number of child tasks (RTT 1.x child TaskContexts sharing one
engine); children are stepped after the owner, in the order they were added.

Hook exceptions never leave the engine: they are logged with their traceback and the task goes to
FatalError (an extension over RTT 1.6, where the exception would have ended the thread).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from deployer.core.logger import get_logger
from deployer.core.states import TaskState

if TYPE_CHECKING:
    from deployer.core.activity import Activity
    from deployer.core.task_core import TaskCore

#: Processor slots.  Lower runs first; leave gaps so plug-ins can go between.
PROGRAMS = 100
STATE_MACHINES = 200
COMMANDS = 300
EVENTS = 400

_log = get_logger("ExecutionEngine")


@runtime_checkable
class Processor(Protocol):
    """A part of the engine's work that runs once per step, in the engine's thread."""

    #: Position in the step; see the module constants.
    slot: int

    def step(self) -> None: ...

    def on_engine_start(self) -> None:
        """The engine's activity started: begin accepting work."""
        ...

    def on_engine_stop(self) -> None:
        """The activity stopped: stop programs, reject queued work."""
        ...


class ExecutionEngine:
    """Runs processors and task hooks; driven by exactly one activity at a time."""

    __slots__ = (
        "_fatal_pending",
        "_lock",
        "_processors",
        "_tasks",
        "activity",
        "cycles",
        "owner",
    )

    def __init__(self, owner: TaskCore | None = None) -> None:
        self.owner = owner
        self.activity: Activity | None = None
        self._processors: tuple[Processor, ...] = ()
        self._tasks: tuple[TaskCore, ...] = (owner,) if owner is not None else ()
        self._lock = threading.RLock()
        self._fatal_pending = False
        self.cycles = 0

    # -- composition ---------------------------------------------------------------------
    def add_processor(self, processor: Processor) -> None:
        with self._lock:
            procs = [*self._processors, processor]
            procs.sort(key=lambda p: p.slot)
            self._processors = tuple(procs)
        if self.activity is not None and self.activity.is_running():
            processor.on_engine_start()

    def remove_processor(self, processor: Processor) -> bool:
        with self._lock:
            if processor not in self._processors:
                return False
            self._processors = tuple(p for p in self._processors if p is not processor)
            return True

    @property
    def processors(self) -> tuple[Processor, ...]:
        return self._processors

    def add_task(self, task: TaskCore) -> None:
        """Let a child task share this engine."""
        with self._lock:
            if task not in self._tasks:
                self._tasks = (*self._tasks, task)

    def remove_task(self, task: TaskCore) -> None:
        with self._lock:
            self._tasks = tuple(t for t in self._tasks if t is not task)

    @property
    def tasks(self) -> tuple[TaskCore, ...]:
        return self._tasks

    # -- activity side -------------------------------------------------------------------
    def set_activity(self, activity: Activity | None) -> None:
        self.activity = activity

    def is_in_engine_thread(self) -> bool:
        act = self.activity
        return act is not None and act.is_in_thread()

    def wake(self) -> None:
        """New work arrived (a command, an event, a port sample): let the activity run a step."""
        act = self.activity
        if act is not None:
            act.trigger()

    def request_fatal_handling(self) -> None:
        self._fatal_pending = True
        self.wake()

    def on_start(self) -> None:
        for processor in self._processors:
            _guard(processor.on_engine_start, "on_engine_start", processor)

    def on_stop(self) -> None:
        """The activity stopped: processors drop their work, tasks get their stop_hook."""
        for processor in self._processors:
            _guard(processor.on_engine_stop, "on_engine_stop", processor)
        for task in self._tasks:
            task._finalize()

    def step(self) -> None:
        """One execution cycle.  Called by the activity, in its thread."""
        self.cycles += 1
        if self._fatal_pending:
            self._handle_fatal()
        for processor in self._processors:
            try:
                processor.step()
            except Exception:
                _log.exception("processor %s raised in step(); it keeps its place", type(processor).__name__)
        for task in self._tasks:
            state = task._state
            if state is TaskState.Running or state is TaskState.RunTimeWarning:
                task._run_update_hook()
            elif state is TaskState.RunTimeError:
                task._run_error_hook()
        if self._fatal_pending:
            self._handle_fatal()

    def _handle_fatal(self) -> None:
        self._fatal_pending = False
        for task in self._tasks:
            if task._state is TaskState.FatalError and task._stop_hook_owed:
                task._stop_hook_owed = False
                task._run_stop_hook()
        owner = self.owner
        act = self.activity
        if owner is not None and owner._state is TaskState.FatalError and act is not None and act.is_running():
            act.stop()


def _guard(fn: Callable[[], None], what: str, processor: Processor) -> None:
    try:
        fn()
    except Exception:
        _log.exception("processor %s raised in %s()", type(processor).__name__, what)
