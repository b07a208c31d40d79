"""Periodic activities: absolute deadlines, overrun accounting, statistics.

Deadlines are ``start + k * period`` on the activity's clock, so timing never drifts however late a
single wake-up is.  When a step ends after the next deadline (an *overrun*) the missed deadlines are
skipped, not caught up in a burst: the next step runs at the first grid point still in the future.
A burst would hand a controller several samples of stale input in a row; skipping keeps the phase
and the average period exact, and the overrun counter says what was lost.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

from deployer.core.activity import Activity
from deployer.core.clock import REAL_CLOCK, Clock, ManualClock, _ManualTimer
from deployer.core.logger import get_logger
from deployer.core.osrt import ORO_SCHED_OTHER, apply_thread_settings

if TYPE_CHECKING:
    from deployer.core.engine import ExecutionEngine

_log = get_logger("PeriodicActivity")
_STOP_POLL = 0.05  # long periods sleep in slices so stop() answers quickly


@dataclass
class ActivityStats:
    """Per-activity timing figures (seconds)."""

    cycles: int = 0
    overruns: int = 0
    missed_deadlines: int = 0
    max_lateness: float = 0.0
    total_lateness: float = 0.0
    min_period: float = math.inf
    max_period: float = 0.0
    first_wake: float | None = None
    last_wake: float | None = None

    @property
    def mean_period(self) -> float:
        if self.cycles < 2 or self.first_wake is None or self.last_wake is None:
            return 0.0
        return (self.last_wake - self.first_wake) / (self.cycles - 1)

    @property
    def mean_lateness(self) -> float:
        return self.total_lateness / self.cycles if self.cycles else 0.0

    def record_wake(self, now: float, deadline: float) -> None:
        late = now - deadline
        if late < 0:
            late = 0.0
        if late > self.max_lateness:
            self.max_lateness = late
        self.total_lateness += late
        last = self.last_wake
        if last is not None:
            period = now - last
            if period > self.max_period:
                self.max_period = period
            if period < self.min_period:
                self.min_period = period
        else:
            self.first_wake = now
        self.last_wake = now
        self.cycles += 1

    def summary(self) -> str:
        return (
            f"{self.cycles} cycles, mean period {self.mean_period * 1e3:.3f} ms, max period "
            f"{self.max_period * 1e3:.3f} ms, max lateness {self.max_lateness * 1e6:.0f} us, "
            f"{self.overruns} overruns ({self.missed_deadlines} deadlines skipped)"
        )


class PeriodicActivity(Activity):
    """``PeriodicActivity(priority, period, engine)`` as in RTT 1.6."""

    def __init__(
        self,
        priority: int,
        period: float,
        engine: ExecutionEngine | None = None,
        *,
        scheduler: int = ORO_SCHED_OTHER,
        cpu_affinity: int | None = None,
        name: str | None = None,
        clock: Clock | None = None,
    ) -> None:
        if not period > 0:
            raise ValueError(f"a PeriodicActivity needs a period > 0 seconds, got {period}")
        self.clock: Clock = clock or REAL_CLOCK
        self.stats = ActivityStats()
        self._thread: threading.Thread | None = None
        self._timer: _ManualTimer | None = None
        self._stop_event = threading.Event()
        super().__init__(priority, period, engine, scheduler=scheduler, cpu_affinity=cpu_affinity, name=name)

    def trigger(self) -> bool:
        """Periodic activities step on time only; a trigger is accepted and has no other effect."""
        return self._running

    def is_in_thread(self) -> bool:
        if isinstance(self.clock, ManualClock):
            return self._running
        return self._thread is not None and threading.current_thread() is self._thread

    def _label(self) -> str:
        owner = self.engine.owner if self.engine is not None else None
        return self.name or (owner.name if owner is not None else "periodic")

    def _start_impl(self) -> bool:
        self.stats = ActivityStats()
        self._stop_event.clear()
        if isinstance(self.clock, ManualClock):
            self._timer = self.clock.schedule(self.clock.now(), self._manual_step)
            return True
        self._thread = threading.Thread(target=self._loop, name=self._label(), daemon=True)
        self._thread.start()
        return True

    def _stop_impl(self) -> None:
        self._stop_event.set()
        if self._timer is not None and isinstance(self.clock, ManualClock):
            self.clock.cancel(self._timer)
            self._timer = None
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()
        self._thread = None
        if self.stats.overruns:
            _log.info("%s stopped: %s", self._label(), self.stats.summary())

    def _after_step(self, deadline: float, now: float) -> float:
        """Next deadline on the grid; counts and logs overruns (skip policy)."""
        period = self.period
        nxt = deadline + period
        if now >= nxt:
            missed = int((now - deadline) // period)
            nxt = deadline + (missed + 1) * period
            stats = self.stats
            stats.overruns += 1
            stats.missed_deadlines += missed
            if stats.overruns == 1 or stats.overruns % 1000 == 0:
                _log.warning(
                    "%s overran its period of %.6f s (%d overruns so far, %d deadlines skipped)",
                    self._label(),
                    period,
                    stats.overruns,
                    stats.missed_deadlines,
                )
        return nxt

    def _manual_step(self, deadline: float) -> float | None:
        if not self._running or self.engine is None:
            return None
        now = self.clock.now()
        self.stats.record_wake(now, deadline)
        self.engine.step()
        if not self._running:
            return None
        return self._after_step(deadline, self.clock.now())

    def _loop(self) -> None:
        apply_thread_settings(self.thread_settings, self._label())
        clock = self.clock
        engine = self.engine
        stats = self.stats
        stop = self._stop_event
        deadline = clock.now()
        while self._running and engine is not None:
            now = clock.now()
            while now < deadline:
                remaining = deadline - now
                if remaining > _STOP_POLL:
                    if stop.wait(_STOP_POLL):
                        return
                else:
                    clock.sleep_until(deadline)
                now = clock.now()
            if not self._running:
                return
            stats.record_wake(now, deadline)
            engine.step()
            deadline = self._after_step(deadline, clock.now())
