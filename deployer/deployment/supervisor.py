"""Supervision: what the deployment does when a component fails while it runs.

The deployer listens to every component's state changes.  A listener runs in the component's
engine thread, in the middle of a step, so it only queues the change; the supervisor's own thread
decides and acts (a lifecycle call from the listener could deadlock the engine it runs in).

Per component, a :class:`~deployer.deployment.model.SupervisionPolicy` says what FatalError and
RunTimeError lead to:

``ignore``
    log it and leave the component as it is.
``restart``
    after a back-off delay (``RestartBackoff``, doubled for each further restart up to
    ``MaxBackoff``): ``reset_error()`` (FatalError) or ``stop()`` (RunTimeError), then
    ``configure()`` and ``start()``.  After ``MaxRestarts`` restarts (counted over
    ``RestartWindow`` seconds, or the whole run when 0) the next failure shuts down instead.
``shutdown``
    ask the service layer to stop the whole deployment with a non-zero exit code, so that systemd
    (``Restart=on-failure``) starts it again from a known state.

The supervisor never reads the wall clock directly: tests give it a ManualClock and call
:meth:`Supervisor.poll` instead of starting its thread, which makes back-off timing deterministic.
"""

from __future__ import annotations

import heapq
import itertools
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

from deployer.core.clock import REAL_CLOCK, Clock
from deployer.core.logger import get_logger
from deployer.core.periodic import PeriodicActivity
from deployer.core.states import TaskState
from deployer.core.task_core import TaskCore
from deployer.deployment.model import DEFAULT_POLICY, Action, SupervisionPolicy

#: exit code asked for when a component's FatalError shuts the deployment down
EXIT_FATAL_ERROR = 3
#: exit code asked for when a component's RunTimeError shuts the deployment down
EXIT_RUN_TIME_ERROR = 4

#: a stepping component is judged "stuck" after this many periods without a cycle ...
_STUCK_PERIODS = 2.0
#: ... plus this many seconds of grace for scheduling noise
_STUCK_GRACE = 0.5

ShutdownRequest = Callable[[int, str], None]


@dataclass(frozen=True)
class Health:
    """The answer a watchdog wants: may the process be told it is alive?"""

    ok: bool
    reason: str


@dataclass
class _Watched:
    task: TaskCore
    policy: SupervisionPolicy
    restart_times: list[float] = field(default_factory=list)
    restarts: int = 0
    failures: int = 0
    last_failure: str = ""
    restart_pending: bool = False
    #: False once unwatched (unloaded): kept so the summary still reports it
    watching: bool = True
    #: (clock time, engine cycle count) of the last health judgement
    last_seen: tuple[float, int] | None = None


class Supervisor:
    """Follows the watched components and applies their policies in its own thread."""

    def __init__(self, *, clock: Clock = REAL_CLOCK, name: str = "Supervisor", threaded: bool = True) -> None:
        self.clock = clock
        #: act from an own thread; False: the owner calls :meth:`poll` (deterministic tests)
        self.threaded = threaded
        self.log = get_logger(name)
        #: set by the service layer: ``on_shutdown_request(exit_code, reason)``
        self.on_shutdown_request: ShutdownRequest | None = None
        #: the first shutdown asked for, for callers without a service layer
        self.shutdown_requested: tuple[int, str] | None = None
        self.shutdown_event = threading.Event()
        self._watched: dict[str, _Watched] = {}
        self._events: queue.SimpleQueue[tuple[TaskCore, TaskState, TaskState] | None] = queue.SimpleQueue()
        self._timers: list[tuple[float, int, str]] = []
        self._seq = itertools.count()
        self._lock = threading.RLock()
        self._thread: threading.Thread | None = None
        self._active = False

    # -- what is watched ----------------------------------------------------------------------
    def watch(self, task: TaskCore, policy: SupervisionPolicy | None = None) -> None:
        """Follow ``task``; a task already in an error state is handled as if it just entered it."""
        with self._lock:
            old = self._watched.get(task.name)
            if old is not None and old.task is task and old.watching:
                old.policy = policy or DEFAULT_POLICY
                return
            if old is not None and old.watching:
                old.task.remove_state_listener(self._on_state)
            self._watched[task.name] = _Watched(task, policy or DEFAULT_POLICY)
        task.add_state_listener(self._on_state)
        state = task.get_task_state()
        if state in (TaskState.FatalError, TaskState.RunTimeError):
            self._events.put((task, TaskState.Running, state))

    def unwatch(self, task: TaskCore) -> None:
        """Stop following ``task`` (it is being unloaded); the summary still reports it."""
        with self._lock:
            entry = self._watched.get(task.name)
            if entry is not None and entry.task is task:
                entry.watching = False
                entry.restart_pending = False
        task.remove_state_listener(self._on_state)

    def watched(self) -> list[TaskCore]:
        with self._lock:
            return [w.task for w in self._watched.values() if w.watching]

    def restarts(self, name: str) -> int:
        entry = self._watched.get(name)
        return entry.restarts if entry is not None else 0

    # -- running ------------------------------------------------------------------------------
    def start(self) -> None:
        """Begin acting on failures (in the supervisor's thread, unless not ``threaded``)."""
        self._active = True
        if self.threaded and self._thread is None:
            self._thread = threading.Thread(target=self._loop, name="supervisor", daemon=True)
            self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Stop acting (the deployment is being torn down); waits for an action in progress."""
        self._active = False
        thread = self._thread
        if thread is not None:
            self._events.put(None)
            if thread is not threading.current_thread():
                thread.join(timeout)
            self._thread = None
        with self._lock:
            self._timers.clear()
            for entry in self._watched.values():
                entry.restart_pending = False

    @property
    def active(self) -> bool:
        return self._active

    def _on_state(self, task: TaskCore, old: TaskState, new: TaskState) -> None:
        # Engine thread: queue only.
        if new is TaskState.FatalError or new is TaskState.RunTimeError or old is TaskState.RunTimeError:
            self._events.put((task, old, new))

    def _loop(self) -> None:
        while True:
            timeout = self._next_timeout()
            try:
                item = self._events.get(timeout=timeout)
            except queue.Empty:
                self.poll()
                continue
            if item is None:
                break
            self._handle(*item)
            self.poll()

    def _next_timeout(self) -> float:
        with self._lock:
            if not self._timers:
                return 1.0
            due = self._timers[0][0]
        return min(1.0, max(0.0, due - self.clock.now()))

    def poll(self) -> None:
        """Handle every queued state change and every restart that is due now."""
        while True:
            try:
                item = self._events.get_nowait()
            except queue.Empty:
                break
            if item is None:
                self._events.put(None)  # keep the stop request for the thread
                break
            self._handle(*item)
        while True:
            with self._lock:
                if not self._timers or self._timers[0][0] > self.clock.now():
                    return
                _, _, name = heapq.heappop(self._timers)
                entry = self._watched.get(name)
            if entry is not None and entry.watching and self._active:
                self._restart(entry)

    # -- decisions -----------------------------------------------------------------------------
    def _handle(self, task: TaskCore, old: TaskState, new: TaskState) -> None:
        if not self._active:
            return
        with self._lock:
            entry = self._watched.get(task.name)
        if entry is None or entry.task is not task or not entry.watching:
            return
        if new is TaskState.FatalError:
            self._failure(entry, "FatalError", entry.policy.on_fatal_error, EXIT_FATAL_ERROR)
        elif new is TaskState.RunTimeError:
            self._failure(entry, "RunTimeError", entry.policy.on_run_time_error, EXIT_RUN_TIME_ERROR)
        elif old is TaskState.RunTimeError and new in (TaskState.Running, TaskState.RunTimeWarning):
            self.log.info("%s recovered from RunTimeError", task.name)

    def _failure(self, entry: _Watched, what: str, action: Action, exit_code: int) -> None:
        name = entry.task.name
        entry.failures += 1
        entry.last_failure = what
        if entry.restart_pending:
            return
        if action is Action.IGNORE:
            if what == "FatalError":
                self.log.error("%s entered FatalError; its policy is 'ignore': leaving it stopped", name)
            else:
                self.log.warning(
                    "%s entered RunTimeError (error #%d); its policy is 'ignore': "
                    "its error_hook keeps running",
                    name,
                    entry.task.get_error_count(),
                )
            return
        if action is Action.SHUTDOWN:
            self._request_shutdown(exit_code, f"{name} entered {what}; its policy is 'shutdown'")
            return
        policy = entry.policy
        now = self.clock.now()
        if policy.restart_window > 0:
            entry.restart_times = [t for t in entry.restart_times if now - t < policy.restart_window]
        done = len(entry.restart_times)
        if done >= policy.max_restarts:
            window = f" within {policy.restart_window:g} s" if policy.restart_window > 0 else ""
            self._request_shutdown(
                exit_code,
                f"{name} entered {what} again after {done} restart(s){window} "
                f"(MaxRestarts {policy.max_restarts})",
            )
            return
        delay = min(policy.restart_backoff * (2.0**done), max(policy.max_backoff, policy.restart_backoff))
        entry.restart_times.append(now)
        entry.restart_pending = True
        with self._lock:
            heapq.heappush(self._timers, (now + delay, next(self._seq), name))
        self.log.warning(
            "%s entered %s; restarting it in %.3g s (restart %d of %d)",
            name,
            what,
            delay,
            done + 1,
            policy.max_restarts,
        )

    def _restart(self, entry: _Watched) -> None:
        entry.restart_pending = False
        task = entry.task
        state = task.get_task_state()
        if state is TaskState.FatalError:
            ok = task.reset_error()
        elif state is TaskState.RunTimeError:
            ok = task.stop()
        else:
            self.log.info("%s is %s now; no restart needed", task.name, state.name)
            return
        ok = ok and task.configure() and task.start()
        if ok:
            entry.restarts += 1
            self.log.warning("%s restarted (%d restart(s) so far)", task.name, entry.restarts)
            return
        self.log.error("restarting %s failed; it is %s", task.name, task.get_state_name())
        what = entry.last_failure or "FatalError"
        code = EXIT_FATAL_ERROR if what == "FatalError" else EXIT_RUN_TIME_ERROR
        self._failure(entry, what, Action.RESTART, code)

    def _request_shutdown(self, exit_code: int, reason: str) -> None:
        if self.shutdown_requested is not None:
            return
        self.shutdown_requested = (exit_code, reason)
        self.log.critical("shutting the deployment down (exit code %d): %s", exit_code, reason)
        self.shutdown_event.set()
        callback = self.on_shutdown_request
        if callback is None:
            self.log.critical("no service layer is listening; call shutdown() to stop the components")
            return
        try:
            callback(exit_code, reason)
        except Exception:
            self.log.exception("the shutdown request handler raised")

    # -- reporting -------------------------------------------------------------------------------
    def health(self) -> Health:
        """Healthy when no watched component is in an unhandled FatalError and every running
        periodic one has stepped since the previous call (judged after two periods plus grace)."""
        now = self.clock.now()
        problems: list[str] = []
        with self._lock:
            entries = [e for e in self._watched.values() if e.watching]
        for entry in entries:
            task = entry.task
            state = task.get_task_state()
            if state is TaskState.FatalError:
                if not entry.restart_pending and entry.policy.on_fatal_error is not Action.IGNORE:
                    problems.append(f"{task.name} is in FatalError")
                continue
            act = task.activity
            if act is None or not task.is_running():
                entry.last_seen = None
                continue
            if not act.is_running():
                problems.append(f"{task.name} is {state.name} but its activity is not running")
                continue
            if act.thread_alive() is False:
                problems.append(f"the engine thread of {task.name} has died")
                continue
            if not isinstance(act, PeriodicActivity):
                continue
            cycles = task.engine.cycles
            seen = entry.last_seen
            if seen is None:
                entry.last_seen = (now, cycles)
                continue
            elapsed = now - seen[0]
            if elapsed < _STUCK_PERIODS * act.period + _STUCK_GRACE:
                continue
            if cycles == seen[1]:
                problems.append(
                    f"{task.name} has not stepped for {elapsed:.3g} s (period {act.period:g} s): "
                    "its update_hook may be blocked"
                )
            else:  # stuck stays stuck until it steps again (not healthy again on the next check)
                entry.last_seen = (now, cycles)
        if problems:
            return Health(False, "; ".join(problems))
        return Health(True, f"{len(entries)} component(s) healthy")

    def summary(self) -> str:
        """One line for the log: restarts, failures and activity overruns per component."""
        with self._lock:
            entries = list(self._watched.values())
        parts: list[str] = []
        for entry in entries:
            bits: list[str] = []
            if entry.failures:
                bits.append(f"{entry.failures} failure(s), last {entry.last_failure}")
            if entry.restarts:
                bits.append(f"{entry.restarts} restart(s)")
            stats = getattr(entry.task.activity, "stats", None)
            overruns = getattr(stats, "overruns", 0)
            if overruns:
                bits.append(
                    f"{overruns} overrun(s), {getattr(stats, 'missed_deadlines', 0)} deadline(s) skipped"
                )
            if bits:
                parts.append(f"{entry.task.name}: {', '.join(bits)}")
        head = f"supervision of {len(entries)} component(s)"
        if not parts:
            return f"{head}: no failures, no restarts, no overruns"
        return f"{head}: " + "; ".join(parts)
