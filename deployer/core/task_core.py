"""TaskCore: the RTT 1.6 lifecycle of a component, its hooks and its run-time error states.

Lifecycle calls return True or False and never raise for a refused transition: a supervisor or a
script asks, and reads the answer.  Which call is allowed from which state is the table in
:mod:`deployer.core.states`; the engine (:mod:`deployer.core.engine`) runs the hooks.  As in 1.6:

* ``activate()`` (Stopped, an activity attached, the engine stopped) runs ``activate_hook`` and
  starts the activity in Active mode: commands and events are processed, ``update_hook`` is not.
* ``start()`` from Stopped starts the activity; from Active it only runs ``start_hook``.
* ``stop()`` from Active, Running, RunTimeWarning/RunTimeError, or a FatalError the engine has not
  handled yet, stops the activity; ``stop_hook`` runs (from Active too) and the task is Stopped.
* ``warning()``/``error()`` count every call made in a running state (the 1.6 code does
  ``++count`` on each call, although its header says "entered").  ``cleanup()`` resets the counts.
* ``fatal()`` works from any state; if the task takes part in a run, the engine stops the activity
  at its next step and ``stop_hook`` runs; the state stays FatalError until ``reset_error()``
  (``reset_hook`` True -> Stopped, False -> PreOperational) or ``configure()``.
* Tasks sharing one engine (children) share its lifecycle: start/activate/stop act on all of them.

Hooks that raise (an extension over RTT 1.6, whose thread died with the exception):

* ``configure_hook``, ``activate_hook``, ``start_hook``: logged with the traceback and treated as
  returning False (configure drops to PreOperational, start/activate stay where they were).
* ``update_hook``, ``error_hook``, ``stop_hook``, ``cleanup_hook``: logged, and the component enters
  FatalError, because its state can no longer be trusted.  From FatalError, ``reset_error()`` runs
  ``reset_hook`` and, as in 1.6, leads to Stopped (True) or PreOperational (False).  ``stop()``
  returns False when the caller's ``stop_hook`` raised.
* ``reset_hook``: logged; the component stays in FatalError and ``reset_error()`` returns False.

State changes are announced to listeners ``(task, old, new)`` in the thread that made them (the
engine thread for run-time transitions), so a supervisor reacts without polling.  A listener must
be quick and must not call lifecycle methods of the same task; it should hand work to its own
thread.  A listener that raises is logged and otherwise ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from deployer.core.activity import Activity
from deployer.core.engine import ExecutionEngine
from deployer.core.logger import get_logger
from deployer.core.states import ALLOWED_FROM, RUNNING_STATES, TaskState

StateListener = Callable[["TaskCore", TaskState, TaskState], None]

_S = TaskState


@dataclass(frozen=True)
class LifecycleOperation:
    """A lifecycle member as scripts and the console see it."""

    orocos_name: str
    python_name: str
    description: str


#: The one table from Orocos names (scripts, TaskBrowser, XML) to the Python API.
LIFECYCLE_OPERATIONS: tuple[LifecycleOperation, ...] = (
    LifecycleOperation("configure", "configure", "Configure this component (PreOperational -> Stopped)."),
    LifecycleOperation("cleanup", "cleanup", "Undo configure (Stopped -> PreOperational)."),
    LifecycleOperation("activate", "activate", "Process commands and events without updateHook."),
    LifecycleOperation("start", "start", "Start running updateHook (Stopped/Active -> Running)."),
    LifecycleOperation("stop", "stop", "Stop the activity and call stopHook (-> Stopped)."),
    LifecycleOperation("resetError", "reset_error", "Leave FatalError through resetHook."),
    LifecycleOperation("warning", "warning", "Enter the RunTimeWarning state."),
    LifecycleOperation("error", "error", "Enter the RunTimeError state (errorHook instead of updateHook)."),
    LifecycleOperation("recovered", "recovered", "Leave RunTimeWarning/RunTimeError back to Running."),
    LifecycleOperation("fatal", "fatal", "Enter FatalError: the activity is stopped."),
    LifecycleOperation("trigger", "trigger", "Ask the activity for an extra engine step."),
    LifecycleOperation("update", "update", "Run one engine step now, when the activity is a slave."),
    LifecycleOperation("isRunning", "is_running", "Is this component Running (or a run-time sub-state)?"),
    LifecycleOperation("isActive", "is_active", "Is this component Active or running?"),
    LifecycleOperation("isConfigured", "is_configured", "Is this component configured (Stopped or beyond)?"),
    LifecycleOperation("inFatalError", "in_fatal_error", "Is this component in FatalError?"),
    LifecycleOperation("inRunTimeWarning", "in_run_time_warning", "Is this component in RunTimeWarning?"),
    LifecycleOperation("inRunTimeError", "in_run_time_error", "Is this component in RunTimeError?"),
    LifecycleOperation("getWarningCount", "get_warning_count", "warning() calls since the last cleanup()."),
    LifecycleOperation("getErrorCount", "get_error_count", "error() calls since the last cleanup()."),
    LifecycleOperation("getPeriod", "get_period", "Period in seconds: 0 non-periodic, -1 no activity."),
    LifecycleOperation("getState", "get_state_name", "The name of the current state."),
)
OROCOS_TO_PYTHON = {op.orocos_name: op.python_name for op in LIFECYCLE_OPERATIONS}


class TaskCore:
    """Lifecycle and hooks.  Subclass and override the ``*_hook`` methods."""

    def __init__(
        self,
        name: str,
        initial_state: TaskState = TaskState.Stopped,
        *,
        engine: ExecutionEngine | None = None,
    ) -> None:
        if initial_state not in (_S.Stopped, _S.PreOperational):
            raise ValueError(f"a component starts in Stopped or PreOperational, not {initial_state.name}")
        self.name = name
        self.log = get_logger(name)
        self._state = _S.Init
        self._warnings = 0
        self._errors = 0
        self._listeners: tuple[StateListener, ...] = ()
        #: True from a successful start/activate until the engine finalizes: stop_hook is owed.
        self._in_run = False
        self._stop_failed = False
        if engine is None:
            self._engine = ExecutionEngine(self)
        else:
            self._engine = engine
            engine.add_task(self)
        self._lock = self._engine.lifecycle_lock
        self._state = initial_state

    # -- engine and activity ------------------------------------------------------------
    @property
    def engine(self) -> ExecutionEngine:
        return self._engine

    @property
    def activity(self) -> Activity | None:
        return self._engine.activity

    def set_activity(self, activity: Activity | None) -> bool:
        """Attach an activity to this component's engine; refused while either runs.

        ``activity.run`` detaches the previous activity itself, and only once it accepted, so a
        refused change leaves the component with the activity it had.
        """
        current = self._engine.activity
        if current is not None and current.is_running():
            self.log.error("cannot change the activity of %s while it is running; stop it first", self.name)
            return False
        if activity is not None:
            return activity.run(self._engine)
        if current is not None:
            current.run(None)
        return True

    # -- listeners ------------------------------------------------------------------------
    def add_state_listener(self, listener: StateListener) -> None:
        self._listeners = (*self._listeners, listener)

    def remove_state_listener(self, listener: StateListener) -> None:
        self._listeners = tuple(cb for cb in self._listeners if cb is not listener)

    def _set_state(self, new: TaskState) -> None:
        old = self._state
        if old is new:
            return
        self._state = new
        for listener in self._listeners:
            try:
                listener(self, old, new)
            except Exception:
                self.log.exception("state listener %r raised on %s -> %s", listener, old.name, new.name)

    # -- queries ------------------------------------------------------------------------
    def get_task_state(self) -> TaskState:
        return self._state

    @property
    def state(self) -> TaskState:
        return self._state

    def get_state_name(self) -> str:
        return self._state.name

    def is_running(self) -> bool:
        return self._state >= _S.Running

    def is_active(self) -> bool:
        return self._state >= _S.Active

    def is_configured(self) -> bool:
        return self._state >= _S.Stopped

    def in_fatal_error(self) -> bool:
        return self._state is _S.FatalError

    def in_run_time_warning(self) -> bool:
        return self._state is _S.RunTimeWarning

    def in_run_time_error(self) -> bool:
        return self._state is _S.RunTimeError

    def get_warning_count(self) -> int:
        return self._warnings

    def get_error_count(self) -> int:
        return self._errors

    def get_period(self) -> float:
        act = self._engine.activity
        return -1.0 if act is None else act.get_period()

    # -- hooks (override) -----------------------------------------------------------------
    def configure_hook(self) -> bool:
        return True

    def activate_hook(self) -> bool:
        return True

    def start_hook(self) -> bool:
        return True

    def update_hook(self) -> None:
        pass

    def error_hook(self) -> None:
        pass

    def stop_hook(self) -> None:
        pass

    def cleanup_hook(self) -> None:
        pass

    def reset_hook(self) -> bool:
        return True

    # -- guarded hook calls -------------------------------------------------------------
    def _call_bool_hook(self, hook: Callable[[], bool], hook_name: str) -> bool:
        try:
            return bool(hook())
        except Exception:
            self.log.exception("%s.%s() raised; the transition is refused", self.name, hook_name)
            return False

    def _hook_raised(self, hook_name: str) -> None:
        """In an ``except`` block: a hook after which the state cannot be trusted raised."""
        self.log.exception("%s.%s() raised; entering FatalError", self.name, hook_name)
        self._set_state(_S.FatalError)

    def _run_update_hook(self) -> None:
        try:
            self.update_hook()
        except Exception:
            self._hook_raised("update_hook")

    def _run_error_hook(self) -> None:
        try:
            self.error_hook()
        except Exception:
            self._hook_raised("error_hook")

    def _finalize(self) -> None:
        """The engine no longer steps this task: stop_hook, then Stopped unless in FatalError."""
        if not self._in_run:
            return
        self._in_run = False
        try:
            self.stop_hook()
        except Exception:
            self._stop_failed = True
            self._hook_raised("stop_hook")
            return
        if self._state is not _S.FatalError:
            self._set_state(_S.Stopped)

    # -- transitions ------------------------------------------------------------------------
    def _acquire(self) -> bool:
        # From the engine thread, never wait: the thread holding the lock may be joining us.
        if self._engine.is_in_engine_thread():
            return self._lock.acquire(blocking=False)
        self._lock.acquire()
        return True

    def _refuse(self, call: str, why: str = "") -> bool:
        self.log.debug("%s() refused in state %s%s", call, self._state.name, f": {why}" if why else "")
        return False

    def _settle_fatal(self) -> None:
        """A FatalError the engine has not handled yet (the activity still runs): handle it now."""
        if self._in_run and self._engine.is_running():
            self._engine.stop()

    def configure(self) -> bool:
        if not self._acquire():
            return False
        try:
            if self._state not in ALLOWED_FROM["configure"]:
                return self._refuse("configure")
            if self._state is _S.FatalError:
                self._settle_fatal()
            ok = self._call_bool_hook(self.configure_hook, "configure_hook")
            self._set_state(_S.Stopped if ok else _S.PreOperational)
            return ok
        finally:
            self._lock.release()

    def cleanup(self) -> bool:
        if not self._acquire():
            return False
        try:
            if self._state not in ALLOWED_FROM["cleanup"]:
                return self._refuse("cleanup")
            try:
                self.cleanup_hook()
            except Exception:
                self._hook_raised("cleanup_hook")
                return False
            self._warnings = 0
            self._errors = 0
            self._set_state(_S.PreOperational)
            return True
        finally:
            self._lock.release()

    def activate(self) -> bool:
        """Stopped -> Active: processors run, update_hook does not (every task of the engine)."""
        if not self._acquire():
            return False
        try:
            if self._state not in ALLOWED_FROM["activate"]:
                return self._refuse("activate")
            if self._engine.activity is None:
                self.log.error("%s can not activate: it has no activity; attach one first", self.name)
                return False
            if self._engine.is_running():
                return self._refuse("activate", "its engine already runs")
            return self._engine.activate()
        finally:
            self._lock.release()

    def start(self) -> bool:
        """Stopped/Active -> Running: start_hook of every task of the engine, owner first."""
        if not self._acquire():
            return False
        try:
            if self._state not in ALLOWED_FROM["start"]:
                return self._refuse("start")
            if self._engine.activity is None:
                self.log.error("%s can not start: it has no activity; attach one first", self.name)
                return False
            if self._engine.is_running() and not self._in_run:
                return self._refuse("start", "it joined a running engine; it takes part from the next start")
            return self._engine.start()
        finally:
            self._lock.release()

    def stop(self) -> bool:
        """Stop the activity; stop_hook runs for every task of the engine.  False if ours raised."""
        if not self._acquire():
            return False
        try:
            if self._state not in ALLOWED_FROM["stop"]:
                return self._refuse("stop")
            if not self._in_run or not self._engine.is_running():
                return self._refuse("stop", "its activity does not run")
            self._stop_failed = False
            return self._engine.stop() and not self._stop_failed
        finally:
            self._lock.release()

    def reset_error(self) -> bool:
        if not self._acquire():
            return False
        try:
            if self._state not in ALLOWED_FROM["reset_error"]:
                return self._refuse("reset_error")
            self._settle_fatal()
            try:
                ok = bool(self.reset_hook())
            except Exception:
                self.log.exception("%s.reset_hook() raised; staying in FatalError", self.name)
                return False
            self._set_state(_S.Stopped if ok else _S.PreOperational)
            return True
        finally:
            self._lock.release()

    # -- run-time transitions (usually from the engine thread; lock-free) -----------------
    def warning(self) -> bool:
        """Enter RunTimeWarning.  Every call from a running state counts, as in 1.6."""
        if self._state not in RUNNING_STATES:
            return False
        self._warnings += 1
        self._set_state(_S.RunTimeWarning)
        return True

    def error(self) -> bool:
        """Enter RunTimeError (error_hook instead of update_hook).  Every call counts, as in 1.6."""
        if self._state not in RUNNING_STATES:
            return False
        self._errors += 1
        self._set_state(_S.RunTimeError)
        return True

    def recovered(self) -> bool:
        if self._state not in ALLOWED_FROM["recovered"]:
            return False
        self._set_state(_S.Running)
        return True

    def fatal(self) -> bool:
        """Enter FatalError from any state; the engine then stops the activity (stop_hook runs)."""
        if self._state is _S.FatalError:
            return True
        self._set_state(_S.FatalError)
        if self._in_run:
            self._engine.request_fatal_handling()
        return True

    fatal_error = fatal  # the manual's spelling

    def trigger(self) -> bool:
        act = self._engine.activity
        return act.trigger() if act is not None else False

    def update(self) -> bool:
        act = self._engine.activity
        return act.execute() if act is not None else False

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} [{self._state.name}]>"
