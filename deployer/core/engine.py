"""The ExecutionEngine: one step runs every processor, then the hooks of the tasks it serves.

Step order is RTT 1.6's: programs, state machines, commands, events, then ``update_hook`` for a
task in Running/RunTimeWarning or ``error_hook`` in RunTimeError.  The engine does not know what a
command or a program is: each is a :class:`Processor` plugged in at a *slot*, and processors are
sorted by slot.  If a step stops the activity (a program calling ``stop()``), the rest of the step is
skipped, as in 1.6.

An engine serves its owner and any number of child tasks (RTT 1.x child TaskContexts sharing one
engine); children are stepped after the owner, in the order they were added.  Tasks sharing an
engine share its lifecycle, as in 1.6: ``start()``/``activate()`` on any of them runs the hooks of
all of them (owner first; a failing hook rewinds those already started), ``stop()`` stops the
activity and ``stop_hook`` runs for every task, children in reverse order, owner last.  A task of
the run that ends up in FatalError (``fatal()``, or a hook that raised) makes the engine stop its
activity at the end of that task's turn in the step; every task then gets its ``stop_hook`` and the
FatalError task keeps its state while the others go to Stopped.

The engine drives the hooks; :class:`~deployer.core.task_core.TaskCore` only checks whether a call
is allowed and forwards it here.  That way ``activity.start()`` called directly (1.6 code did
``PeriodicActivity act(5, 0.001, task->engine()); act.start();``) starts the tasks too.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from enum import IntEnum
from typing import TYPE_CHECKING, Protocol, TypeVar, runtime_checkable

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
_S = TaskState


class EngineState(IntEnum):
    """Where the engine's run is (RTT 1.6 ``ExecutionEngine::estate``)."""

    Stopped = 0
    Activating = 1
    Active = 2
    Running = 3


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


PT = TypeVar("PT", bound=Processor)


class ExecutionEngine:
    """Runs processors and task hooks; driven by exactly one activity at a time."""

    __slots__ = (
        "_lock",
        "_processors",
        "_tasks",
        "activity",
        "cycles",
        "lifecycle_lock",
        "owner",
        "state",
    )

    def __init__(self, owner: TaskCore | None = None) -> None:
        self.owner = owner
        self.activity: Activity | None = None
        self._processors: tuple[Processor, ...] = ()
        self._tasks: tuple[TaskCore, ...] = (owner,) if owner is not None else ()
        self._lock = threading.RLock()
        #: Serialises the lifecycle calls of every task served by this engine.
        self.lifecycle_lock = threading.RLock()
        self.state = EngineState.Stopped
        self.cycles = 0

    # -- composition ---------------------------------------------------------------------
    def add_processor(self, processor: Processor) -> None:
        with self._lock:
            self._insert(processor)
        if self.is_running():
            _guard(processor.on_engine_start, "on_engine_start", processor)

    def processor_of(self, kind: type[PT], create: Callable[[], PT]) -> PT:
        """The engine's processor of ``kind``, ``create()``-d and added on first use, so that the
        tasks sharing an engine share one (one command queue, one event queue)."""
        with self._lock:
            for processor in self._processors:
                if isinstance(processor, kind):
                    return processor
            made = create()
            self._insert(made)
        if self.is_running():
            _guard(made.on_engine_start, "on_engine_start", made)
        return made

    def _insert(self, processor: Processor) -> None:
        procs = [*self._processors, processor]
        procs.sort(key=lambda p: p.slot)
        self._processors = tuple(procs)

    def remove_processor(self, processor: Processor) -> bool:
        with self._lock:
            if processor not in self._processors:
                return False
            self._processors = tuple(p for p in self._processors if p is not processor)
        if self.is_running():
            _guard(processor.on_engine_stop, "on_engine_stop", processor)
        return True

    @property
    def processors(self) -> tuple[Processor, ...]:
        return self._processors

    def add_task(self, task: TaskCore) -> None:
        """Let a child task share this engine (joining a running one, it takes part from the next start)."""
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

    def is_running(self) -> bool:
        """Is the activity started (Active or Running engine)?"""
        act = self.activity
        return act is not None and act._running

    def is_in_engine_thread(self) -> bool:
        act = self.activity
        return act is not None and act.is_in_thread()

    def wake(self) -> None:
        """New work arrived (a command, an event, a port sample): let the activity run a step."""
        act = self.activity
        if act is not None:
            act.trigger()

    def request_fatal_handling(self) -> None:
        """A task entered FatalError: make sure a step comes soon to stop the activity."""
        self.wake()

    # -- lifecycle, engine-wide ----------------------------------------------------------
    def start(self) -> bool:
        """Stopped engine: start the activity (which runs every start_hook); Active: start the tasks."""
        act = self.activity
        if act is None:
            return False
        if not act._running:
            return act.start()
        if self.state is EngineState.Active:
            return self._start_contexts(EngineState.Running)
        return False

    def activate(self) -> bool:
        """Start the activity in Active mode: activate_hook runs, processors run, update_hook not."""
        act = self.activity
        if act is None or act._running or self.state is not EngineState.Stopped:
            return False
        self.state = EngineState.Activating
        if act.start():
            return True
        if self.state is EngineState.Activating:
            self.state = EngineState.Stopped
        return False

    def stop(self) -> bool:
        act = self.activity
        return act is not None and act.stop()

    def initialize(self) -> bool:
        """Called by the activity when it starts, before its first step, in the caller's thread."""
        target = EngineState.Active if self.state is EngineState.Activating else EngineState.Running
        if not self._start_contexts(target):
            return False
        for processor in self._processors:
            _guard(processor.on_engine_start, "on_engine_start", processor)
        return True

    def finalize(self) -> None:
        """Called by the activity once it no longer steps: processors drop work, tasks get stop_hook."""
        for processor in self._processors:
            _guard(processor.on_engine_stop, "on_engine_stop", processor)
        for task in reversed(self._tasks):
            task._finalize()
        self.state = EngineState.Stopped

    def _start_contexts(self, target: EngineState) -> bool:
        """Run start_hook (or activate_hook) of every task; all or none end up in the target state."""
        from_active = self.state is EngineState.Active
        if from_active:
            tasks = [t for t in self._tasks if t._in_run]
            before = _S.Active
        else:
            tasks = list(self._tasks)
            before = _S.Stopped
        verb = "start" if target is EngineState.Running else "activate"
        for task in tasks:
            if task._state is not before:
                task.log.error(
                    "can not %s %s: %s sharing its engine is %s, expected %s",
                    verb,
                    self._name(),
                    task.name,
                    task._state.name,
                    before.name,
                )
                self.state = EngineState.Active if from_active else EngineState.Stopped
                return False
        done: list[TaskCore] = []
        new_state = _S.Running if target is EngineState.Running else _S.Active
        for task in tasks:
            hook = task.start_hook if target is EngineState.Running else task.activate_hook
            if not task._call_bool_hook(hook, f"{verb}_hook"):
                for started in reversed(done):
                    if from_active:  # they keep their Active role: their stop_hook comes at stop()
                        started._set_state(_S.Active)
                    else:
                        started._finalize()
                self.state = EngineState.Active if from_active else EngineState.Stopped
                return False
            task._in_run = True
            task._set_state(new_state)
            done.append(task)
        self.state = target
        return True

    def _name(self) -> str:
        return self.owner.name if self.owner is not None else "an engine without owner"

    # -- the step ----------------------------------------------------------------------
    def step(self) -> None:
        """One execution cycle.  Called by the activity, in its thread."""
        self.cycles += 1
        act = self.activity
        for processor in self._processors:
            try:
                processor.step()
            except Exception:
                _log.exception("processor %s raised in step(); it keeps its place", type(processor).__name__)
            if act is not None and not act._running:
                return
        for task in self._tasks:
            state = task._state
            if state is _S.Running or state is _S.RunTimeWarning:
                task._run_update_hook()
            elif state is _S.RunTimeError:
                task._run_error_hook()
            if task._state is _S.FatalError and task._in_run:
                # stop() runs finalize(), every stop_hook.  It is refused while another thread
                # holds the activity (a start() whose first step this is): ask for another step.
                if act is not None and not act.stop():
                    self.request_fatal_handling()
                return
            if act is not None and not act._running:
                return


def _guard(fn: Callable[[], None], what: str, processor: Processor) -> None:
    try:
        fn()
    except Exception:
        _log.exception("processor %s raised in %s()", type(processor).__name__, what)
