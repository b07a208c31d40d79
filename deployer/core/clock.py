"""Clocks: the real monotonic one, and a manual one that lets tests drive time by hand.

Activities never call ``time`` directly; they ask their clock.  With a :class:`ManualClock`, periodic
activities have no thread at all: ``clock.advance(dt)`` runs every activity that became due, in
deadline order, in the caller's thread.  That makes timing behaviour (deadlines, overruns, the
skip policy, statistics) testable without sleeping.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Protocol


class Clock(Protocol):
    def now(self) -> float:
        """Seconds on a monotonic time line."""
        ...

    def sleep_until(self, deadline: float) -> None: ...


class MonotonicClock:
    """``time.monotonic``; Python 3.11 sleeps with ``clock_nanosleep`` to an absolute deadline."""

    def now(self) -> float:
        return time.monotonic()

    def sleep_until(self, deadline: float) -> None:
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)


REAL_CLOCK = MonotonicClock()


class ManualClock:
    """Time that moves only when a test says so.

    Periodic activities bound to this clock register a due-callback instead of starting a thread;
    :meth:`advance` fires them.  Inside a callback (a component's step), ``advance(dt)`` and
    ``sleep_until`` only move the time forward: that is how a test makes a step "take" ``dt`` and
    so provokes an overrun.  Nobody else would move the time, so nothing here ever blocks.
    """

    def __init__(self, start: float = 0.0) -> None:
        self._now = start
        self._lock = threading.RLock()
        self._timers: list[_ManualTimer] = []
        self._firing = False

    def now(self) -> float:
        return self._now

    def sleep_until(self, deadline: float) -> None:
        with self._lock:
            if deadline > self._now:
                self._now = deadline

    def schedule(self, first_deadline: float, callback: Callable[[float], float | None]) -> _ManualTimer:
        """Run ``callback(deadline)`` when time reaches ``deadline``; it returns the next one or None."""
        timer = _ManualTimer(first_deadline, callback)
        with self._lock:
            self._timers.append(timer)
        return timer

    def cancel(self, timer: _ManualTimer) -> None:
        with self._lock:
            if timer in self._timers:
                self._timers.remove(timer)

    @property
    def pending(self) -> int:
        """Number of scheduled timers (one per running timer group)."""
        return len(self._timers)

    def advance(self, dt: float) -> None:
        """Move time forward by ``dt``, firing every due timer in deadline order (ties: FIFO)."""
        if dt < 0:
            raise ValueError(f"a ManualClock only moves forward; advance({dt}) is negative")
        with self._lock:
            target = self._now + dt
            if self._firing:  # a step that takes time: no timer fires from inside another
                self._now = target
                return
            self._firing = True
            try:
                while True:
                    timer = None
                    for candidate in self._timers:
                        if candidate.deadline <= target and (
                            timer is None or candidate.deadline < timer.deadline
                        ):
                            timer = candidate
                    if timer is None:
                        break
                    self._now = max(self._now, timer.deadline)
                    nxt = timer.callback(timer.deadline)
                    if nxt is None:
                        self.cancel(timer)
                    else:
                        timer.deadline = nxt
                self._now = max(self._now, target)
            finally:
                self._firing = False


class _ManualTimer:
    __slots__ = ("callback", "deadline")

    def __init__(self, deadline: float, callback: Callable[[float], float | None]) -> None:
        self.deadline = deadline
        self.callback = callback
