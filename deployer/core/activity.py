"""Activities own the thread (or the lack of one) that steps an engine.

* :class:`SlaveActivity` has no thread: a master or a test calls :meth:`~SlaveActivity.execute`.
* :class:`NonPeriodicActivity` sleeps until :meth:`~Activity.trigger` (a command, an event, an
  event port, or the component itself) and then runs one step per trigger burst.  It also steps
  once when started, so a component that re-triggers itself from ``update_hook`` gets going.
* :class:`~deployer.core.periodic.PeriodicActivity` (own module) steps at a fixed rate.

Wake-ups use a C ``SimpleQueue`` and a pending flag that is cleared *before* the step, so a trigger
that races with a step either finds the flag set (and the step about to run sees its work) or
queues a new wake-up: none is lost, and the engine's lock is never needed to signal.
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
        if self._running or self.engine is None:
            return False
        self._running = True
        self.engine.on_start()
        if not self._start_impl():
            self._running = False
            self.engine.on_stop()
            return False
        return True

    def stop(self) -> bool:
        if not self._running:
            return False
        self._running = False
        self._stop_impl()
        if self.engine is not None:
            self.engine.on_stop()
        return True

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

    @property
    def thread_settings(self) -> ThreadSettings:
        return ThreadSettings(self.scheduler, self.priority, self.cpu_affinity)

    def describe(self) -> str:
        kind = type(self).__name__
        return f"{kind}(period={self.period:g}s, priority={self.priority})"

    # -- subclass hooks --------------------------------------------------------------
    def _start_impl(self) -> bool:
        return True

    def _stop_impl(self) -> None:
        pass


class SlaveActivity(Activity):
    """Steps only when told to: by a master component's ``update_hook`` or by a test.

    With a master, ``trigger()`` is forwarded to the master and periodicity is the master's.
    """

    def __init__(
        self,
        master: Activity | None = None,
        engine: ExecutionEngine | None = None,
        *,
        period: float = 0.0,
    ) -> None:
        self.master = master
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
        """Run one engine step now, in the caller's thread; False when not started."""
        if not self._running or self.engine is None:
            return False
        self.engine.step()
        return True

    def is_in_thread(self) -> bool:
        return self._running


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
        super().__init__(priority, 0.0, engine, scheduler=scheduler, cpu_affinity=cpu_affinity, name=name)

    def trigger(self) -> bool:
        if not self._running:
            return False
        if not self._pending:
            self._pending = True
            self._wakeups.put(True)
        return True

    def is_in_thread(self) -> bool:
        return self._thread is not None and threading.current_thread() is self._thread

    def _start_impl(self) -> bool:
        owner = self.engine.owner if self.engine is not None else None
        label = self.name or (f"{owner.name}-np" if owner is not None else "nonperiodic")
        self._pending = False
        self._thread = threading.Thread(target=self._loop, name=label, daemon=True)
        self._thread.start()
        self.trigger()
        return True

    def _stop_impl(self) -> None:
        self._wakeups.put(False)
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()
        self._thread = None

    def _loop(self) -> None:
        apply_thread_settings(self.thread_settings, self.name or "nonperiodic")
        engine = self.engine
        wakeups = self._wakeups
        while True:
            go = wakeups.get()
            if not go or not self._running:
                break
            self._pending = False
            if engine is not None:
                engine.step()
        # drain stale wake-ups so a restart begins clean
        while True:
            try:
                wakeups.get_nowait()
            except queue.Empty:
                break
