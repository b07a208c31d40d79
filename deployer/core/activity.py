"""Activities own the thread (or the lack of one) that steps an engine.

* :class:`SlaveActivity` has no thread: a master or a test calls :meth:`~SlaveActivity.execute`.
* :class:`NonPeriodicActivity` sleeps until :meth:`~Activity.trigger` (a command, an event, an
  event port, or the component itself) and then runs one step per trigger burst.  It also steps
  once when started, so a component that re-triggers itself from ``update_hook`` gets going.
* :class:`~deployer.core.periodic.PeriodicActivity` (own module) steps at a fixed rate.

Starting an activity initializes its engine (the tasks' start or activate hooks run, in the caller's
thread, before the first step); stopping it waits for a step in progress to end and then finalizes
the engine (every ``stop_hook``) in the caller's thread, as in RTT 1.6.  An activity may stop itself
from its own thread (a component calling ``stop()`` in ``update_hook``, or the engine handling a
FatalError): the engine is then finalized right there and the thread ends after the step.

Wake-ups use a C ``SimpleQueue`` (the cheapest cross-thread hand-off measured here) and a pending
flag that is cleared *before* the step, so a trigger that races with a step either finds the flag
set (and the step about to run sees its work) or queues a new wake-up: none is lost, and the
engine's lock is never needed to signal.
"""

from __future__ import annotations

import queue
import threading
from typing import TYPE_CHECKING

from deployer.core.logger import get_logger
from deployer.core.osrt import ORO_SCHED_OTHER, ThreadSettings, apply_thread_settings

if TYPE_CHECKING:
    from deployer.core.engine import ExecutionEngine

_log = get_logger("Activity")
_get_ident = threading.get_ident


class Activity:
    """Common part: attachment to an engine, start/stop bookkeeping, the RTT 1.6 query API."""

    def __init__(
        self,
        priority: int = 0,
        period: float = 0.0,
        engine: ExecutionEngine | None = None,
        *,
        scheduler: int = ORO_SCHED_OTHER,
        cpu_affinity: int | None = None,
        name: str | None = None,
    ) -> None:
        if period < 0:
            raise ValueError(f"activity period must be >= 0 seconds, got {period}")
        self.priority = priority
        self.period = float(period)
        self.scheduler = scheduler
        self.cpu_affinity = cpu_affinity
        self.name = name
        self.engine: ExecutionEngine | None = None
        self._running = False
        # Held through start() and stop() (including the engine's hooks).  Re-entrant so that a
        # start_hook may stop its own component; taken without waiting from the activity's thread.
        self._lifecycle = threading.RLock()
        if engine is not None:
            self.run(engine)

    # -- RTT 1.6 ActivityInterface ---------------------------------------------------
    def run(self, engine: ExecutionEngine | None) -> bool:
        """Attach to an engine (detaching any previous activity of that engine)."""
        if self._running:
            return False
        if self.engine is not None and self.engine.activity is self:
            self.engine.set_activity(None)
        self.engine = engine
        if engine is not None:
            old = engine.activity
            if old is not None and old is not self:
                if old.is_running():
                    old.stop()
                old.engine = None
            engine.set_activity(self)
        return True

    def start(self) -> bool:
        """Initialize the engine (start hooks) and begin stepping it; False if anything refused."""
        with self._lifecycle:
            engine = self.engine
            if self._running or engine is None or not self._can_start():
                return False
            self._before_start()
            self._running = True
            if not engine.initialize():
                self._running = False
                return False
            if not self._start_impl():
                self._running = False
                engine.finalize()
                return False
            return True

    def stop(self) -> bool:
        """Stop stepping (waiting for a step in progress) and finalize the engine (stop hooks)."""
        lock = self._lifecycle
        # From our own thread never wait: whoever holds the lock may be waiting for this step.
        if not lock.acquire(blocking=not self.is_in_thread()):
            return False
        try:
            if not self._running:
                return False
            self._running = False
            self._stop_impl()
            if self.engine is not None:
                self.engine.finalize()
            return True
        finally:
            lock.release()

    def is_running(self) -> bool:
        return self._running

    def is_active(self) -> bool:
        return self._running

    def is_periodic(self) -> bool:
        return self.period > 0

    def get_period(self) -> float:
        return self.period

    def trigger(self) -> bool:
        return False

    def execute(self) -> bool:
        return False

    def is_in_thread(self) -> bool:
        return False

    def thread_alive(self) -> bool | None:
        """Whether the OS thread stepping this activity is alive; None if it has no thread of its own.

        For supervisors and watchdogs: a running activity whose thread died steps nothing, and its
        state alone does not show it.  Slave activities (and periodic ones on a ManualClock, whose
        timer has no thread but can still be closed) answer without a thread.
        """
        return None

    @property
    def thread_settings(self) -> ThreadSettings:
        return ThreadSettings(self.scheduler, self.priority, self.cpu_affinity)

    def describe(self) -> str:
        kind = type(self).__name__
        return f"{kind}(period={self.period:g}s, priority={self.priority})"

    def _label(self) -> str:
        owner = self.engine.owner if self.engine is not None else None
        return self.name or (owner.name if owner is not None else type(self).__name__)

    # -- subclass hooks --------------------------------------------------------------
    def _can_start(self) -> bool:
        return True

    def _before_start(self) -> None:
        """Reset per-run state before the engine's hooks run (they may already trigger us)."""

    def _start_impl(self) -> bool:
        return True

    def _stop_impl(self) -> None:
        pass


class SlaveActivity(Activity):
    """Steps only when told to: by a master component's ``update_hook`` or by a test.

    With a master, ``trigger()`` is forwarded to the master, periodicity is the master's, and (as in
    1.6) the slave can only start while the master's activity runs.
    """

    def __init__(
        self,
        master: Activity | None = None,
        engine: ExecutionEngine | None = None,
        *,
        period: float = 0.0,
    ) -> None:
        self.master = master
        self._exec_thread: int | None = None
        self._exec_lock = threading.Lock()  # one step at a time; stop() waits for a step in progress
        super().__init__(0, period, engine)

    def is_periodic(self) -> bool:
        if self.master is not None:
            return self.master.is_periodic()
        return self.period > 0

    def get_period(self) -> float:
        return self.master.get_period() if self.master is not None else self.period

    def trigger(self) -> bool:
        return self.master.trigger() if self.master is not None else False

    def execute(self) -> bool:
        """Run one engine step now, in the caller's thread; False when not started (or re-entered)."""
        engine = self.engine
        if not self._running or engine is None:
            return False
        lock = self._exec_lock
        if not lock.acquire(False):
            return False
        self._exec_thread = _get_ident()
        try:
            if self._running:
                engine.step()
        finally:
            self._exec_thread = None
            lock.release()
        return True

    def is_in_thread(self) -> bool:
        if self._exec_thread == _get_ident():
            return True
        return self.master is not None and self.master.is_in_thread()

    def _stop_impl(self) -> None:
        if self._exec_thread != _get_ident():
            with self._exec_lock:  # a step running in another thread ends first
                pass

    def _can_start(self) -> bool:
        if self.master is not None and not self.master.is_active():
            _log.error(
                "%s can not start: its master activity is not running; start the master first", self._label()
            )
            return False
        return True


class NonPeriodicActivity(Activity):
    """A thread that runs an engine step each time it is triggered."""

    def __init__(
        self,
        priority: int = 0,
        engine: ExecutionEngine | None = None,
        *,
        scheduler: int = ORO_SCHED_OTHER,
        cpu_affinity: int | None = None,
        name: str | None = None,
    ) -> None:
        self._wakeups: queue.SimpleQueue[bool] = queue.SimpleQueue()
        self._pending = False
        self._thread: threading.Thread | None = None
        self.steps = 0
        super().__init__(priority, 0.0, engine, scheduler=scheduler, cpu_affinity=cpu_affinity, name=name)

    def trigger(self) -> bool:
        if not self._running:
            return False
        if not self._pending:
            self._pending = True
            self._wakeups.put(True)
        return True

    def is_in_thread(self) -> bool:
        thread = self._thread
        return thread is not None and thread is threading.current_thread()

    def thread_alive(self) -> bool | None:
        thread = self._thread
        return None if thread is None else thread.is_alive()

    def _before_start(self) -> None:
        old = self._thread
        if old is not None and old.is_alive() and old is not threading.current_thread():
            old.join()  # it stopped itself and is finishing its last step
        # A fresh queue per run: a thread of a previous run can never take this run's wake-ups.
        self._wakeups = queue.SimpleQueue()
        self._pending = False
        self.steps = 0

    def _start_impl(self) -> bool:
        wakeups = self._wakeups
        self._thread = threading.Thread(target=self._loop, args=(wakeups,), name=self._label(), daemon=True)
        self._thread.start()
        self.trigger()
        return True

    def _stop_impl(self) -> None:
        self._wakeups.put(False)
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()

    def _loop(self, wakeups: queue.SimpleQueue[bool]) -> None:
        apply_thread_settings(self.thread_settings, self._label())
        engine = self.engine
        while True:
            go = wakeups.get()
            if not go or not self._running or wakeups is not self._wakeups:
                return
            self._pending = False
            self.steps += 1
            if engine is not None:
                try:
                    engine.step()
                except Exception:  # hooks and processors are guarded; this is a last resort
                    _log.exception("%s: unexpected error in a step; the activity goes on", self._label())
