"""Periodic activities: absolute deadlines, the skip policy for overruns, statistics, timer threads.

**Deadlines.**  A timer's deadlines are ``t0 + k * period`` on its clock (computed from ``k``, not
accumulated), so timing never drifts however late a single wake-up is.

**Overruns: skip, do not catch up.**  When a step ends at or after the next deadline, the deadlines
already passed are skipped: the next step runs at the first grid point still in the future.  A
catch-up burst would hand a controller several samples of stale input in a row; skipping keeps the
phase and the average period exact, and the counters say what was lost (``overruns`` = late ticks,
``missed_deadlines`` = grid points skipped).  The first overrun of a timer is logged as a warning
at once, later ones at most every ``OVERRUN_LOG_INTERVAL`` seconds, with the counts since.

**Timer threads (rate groups).**  As RTT 1.x's ``TimerThread``, activities with the same period,
priority, scheduler, CPU set and clock share one thread that steps their engines one after the
other, in start order, at each deadline.  On this 2-vCPU VM it measured better than one thread per
activity on p99 lateness, CPU and achieved rate (``python -m benchmarks core``; 10 activities at
1 kHz: p99 91 vs 175 us, 3 vs 14 % of a core; 100: 0.17 vs 7 ms, 9 vs 124 %, no cycles lost vs half):
Python threads contend for one GIL, so N threads waking at the same instant serialize anyway, and
each wake-up costs a context switch.  The price is a median lateness that grows by the steps ahead
in the tick (about 0.5 us per empty component).  Sharing is the default (``DEFAULT_SHARED``); pass
``shared=False`` for an activity that must not wait behind others of its rate.  Each activity keeps
its own statistics (its lateness includes the steps run before it in the tick).  ``stop()`` of one
activity waits for a tick in progress, removes it and leaves the others undisturbed; the thread
ends when its last activity leaves.

With a :class:`~deployer.core.clock.ManualClock`, a timer has no thread: it is a callback that
``clock.advance`` fires, so tests see exactly the code a thread runs.
"""

from __future__ import annotations

import math
import threading
from typing import TYPE_CHECKING, Any

from deployer.core.activity import Activity
from deployer.core.clock import REAL_CLOCK, Clock, ManualClock, _ManualTimer
from deployer.core.logger import get_logger
from deployer.core.osrt import (
    ORO_SCHED_OTHER,
    ThreadSettings,
    apply_thread_settings,
    cpus_of_mask,
    pinned_cpus,
)

if TYPE_CHECKING:
    from deployer.core.engine import ExecutionEngine

_log = get_logger("PeriodicActivity")
_STOP_POLL = 0.05  # long periods sleep in slices so that an emptied timer ends quickly
#: Activities of one (period, priority, scheduler, CPU set, clock) share a thread unless told not to.
DEFAULT_SHARED = True
#: Seconds between two overrun warnings of one timer (the first one is logged at once).
OVERRUN_LOG_INTERVAL = 10.0


class ActivityStats:
    """Per-activity timing figures, in seconds, since the activity's last start.

    ``lateness`` is how long after its deadline a step began; ``period`` the time between two
    consecutive step starts; ``step_time`` how long the step (the engine: processors and hooks) ran.
    Set :attr:`lateness_samples` to a list to record every lateness (diagnostics, benchmarks).
    """

    __slots__ = (
        "cycles",
        "first_wake",
        "last_wake",
        "lateness_samples",
        "max_lateness",
        "max_period",
        "max_step_time",
        "min_period",
        "missed_deadlines",
        "overruns",
        "total_lateness",
        "total_step_time",
    )

    def __init__(self) -> None:
        self.cycles = 0
        self.overruns = 0
        self.missed_deadlines = 0
        self.max_lateness = 0.0
        self.total_lateness = 0.0
        self.min_period = math.inf
        self.max_period = 0.0
        self.max_step_time = 0.0
        self.total_step_time = 0.0
        self.first_wake: float | None = None
        self.last_wake: float | None = None
        self.lateness_samples: list[float] | None = None

    @property
    def mean_period(self) -> float:
        if self.cycles < 2 or self.first_wake is None or self.last_wake is None:
            return 0.0
        return (self.last_wake - self.first_wake) / (self.cycles - 1)

    @property
    def mean_lateness(self) -> float:
        return self.total_lateness / self.cycles if self.cycles else 0.0

    @property
    def mean_step_time(self) -> float:
        return self.total_step_time / self.cycles if self.cycles else 0.0

    def as_dict(self) -> dict[str, float | int]:
        return {
            "cycles": self.cycles,
            "overruns": self.overruns,
            "missed_deadlines": self.missed_deadlines,
            "mean_period": self.mean_period,
            "min_period": self.min_period if self.cycles > 1 else 0.0,
            "max_period": self.max_period,
            "mean_lateness": self.mean_lateness,
            "max_lateness": self.max_lateness,
            "mean_step_time": self.mean_step_time,
            "max_step_time": self.max_step_time,
        }

    def summary(self) -> str:
        return (
            f"{self.cycles} cycles, mean period {self.mean_period * 1e3:.3f} ms, max period "
            f"{self.max_period * 1e3:.3f} ms, max lateness {self.max_lateness * 1e6:.0f} us, "
            f"max step {self.max_step_time * 1e6:.0f} us, "
            f"{self.overruns} overruns ({self.missed_deadlines} deadlines skipped)"
        )

    def __repr__(self) -> str:
        return f"<ActivityStats {self.summary()}>"


_GroupKey = tuple[int, int, int, "frozenset[int] | None", int]
_REGISTRY_LOCK = threading.Lock()
_SHARED: dict[_GroupKey, TimerThread] = {}
_LIVE: list[TimerThread] = []


def timer_threads() -> list[TimerThread]:
    """The timers running now (shared and private), oldest first."""
    with _REGISTRY_LOCK:
        return list(_LIVE)


def _cpu_set(mask: int | None) -> frozenset[int] | None:
    """The group key's CPU set: None for every mask that runs on any CPU (no restriction, every
    existing CPU, or none of them: the thread then runs on all, with a warning)."""
    cpus = pinned_cpus(mask)
    return None if not cpus or cpus == cpus_of_mask(~0) else cpus


class TimerThread:
    """One thread (or ManualClock timer) stepping a group of periodic activities at one rate."""

    def __init__(
        self, key: _GroupKey, period: float, settings: ThreadSettings, clock: Clock, *, shared: bool
    ) -> None:
        self.key = key
        self.period = period
        self.settings = settings
        self.clock = clock
        self.shared = shared
        #: What the OS granted (None until the thread ran; a ManualClock timer keeps what was asked).
        self.obtained: ThreadSettings | None = None
        self.ticks = 0
        self._members: tuple[PeriodicActivity, ...] = ()
        self._closed = False
        self._started = False
        self._thread: threading.Thread | None = None
        self._tick_ident: int | None = None  # ManualClock: the thread running the tick, during the tick
        self._manual: _ManualTimer | None = None
        self._tick_lock = threading.RLock()  # held for a whole tick: stop() of a member waits for it
        self._wake = threading.Event()
        self._t0 = 0.0
        self._k = 0
        self._overruns_unlogged = 0
        self._next_overrun_log = -math.inf

    # -- introspection -------------------------------------------------------------------------
    @property
    def members(self) -> tuple[PeriodicActivity, ...]:
        return self._members

    @property
    def name(self) -> str:
        members = self._members
        if not self.shared and members:
            return members[0]._label()
        return f"Timer-{self.period:g}s-p{self.settings.priority}"

    def is_alive(self) -> bool:
        return not self._closed

    def thread_alive(self) -> bool:
        """Not closed, and its OS thread (when it has one: not on a ManualClock) still runs."""
        thread = self._thread
        return not self._closed and (thread is None or thread.is_alive())

    def in_thread(self) -> bool:
        thread = self._thread
        if thread is not None:
            return thread is threading.current_thread()
        return self._tick_ident == threading.get_ident()

    def __repr__(self) -> str:
        names = ", ".join(m._label() for m in self._members)
        return f"<TimerThread {self.name} [{names}]{' closed' if self._closed else ''}>"

    # -- membership (under _REGISTRY_LOCK) ------------------------------------------------------
    def _start(self) -> None:
        self._started = True
        _LIVE.append(self)
        clock = self.clock
        self._t0 = clock.now()
        self._k = 0
        if isinstance(clock, ManualClock):
            self.obtained = self.settings
            self._manual = clock.schedule(self._t0, self._manual_tick)
            return
        self._thread = threading.Thread(target=self._loop, name=self.name, daemon=True)
        self._thread.start()

    def _close(self) -> None:
        self._closed = True
        if _SHARED.get(self.key) is self:
            del _SHARED[self.key]
        if self in _LIVE:
            _LIVE.remove(self)
        self._wake.set()

    def remove(self, activity: PeriodicActivity) -> None:
        """Take ``activity`` out, after the tick in progress; the timer ends when it empties."""
        with self._tick_lock, _REGISTRY_LOCK:
            self._members = tuple(m for m in self._members if m is not activity)
            empty = not self._members and not self._closed
            if empty:
                self._close()
        if not empty:
            return
        if self._manual is not None:
            if self._tick_ident is None:  # inside a tick the clock cancels us when we return None
                clock = self.clock
                assert isinstance(clock, ManualClock)
                clock.cancel(self._manual)
            return
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()

    # -- running ------------------------------------------------------------------------------
    def _manual_tick(self, deadline: float) -> float | None:
        with self._tick_lock:
            self._tick_ident = threading.get_ident()
            try:
                return self._tick(deadline)
            finally:
                self._tick_ident = None

    def _loop(self) -> None:
        self.obtained = apply_thread_settings(self.settings, self.name)
        clock = self.clock
        now = clock.now
        sleep_until = clock.sleep_until
        wake = self._wake
        tick_lock = self._tick_lock
        deadline: float | None = self._t0
        while deadline is not None:
            t = now()
            while t < deadline:
                if deadline - t > _STOP_POLL:
                    wake.wait(_STOP_POLL)
                    if self._closed:
                        return
                else:
                    sleep_until(deadline)
                t = now()
            if self._closed:
                return
            with tick_lock:
                try:
                    deadline = self._tick(deadline)
                except Exception:  # hooks and processors are guarded; this is a last resort
                    _log.exception("%s: unexpected error in a tick; the timer goes on", self.name)
                    deadline = self._t0 + (self._k + 1) * self.period
                    self._k += 1

    def _tick(self, deadline: float) -> float | None:
        """Step every member once; return the next deadline, or None once the group is empty."""
        members = self._members
        if not members or self._closed:
            return None
        self.ticks += 1
        now = self.clock.now
        t = now()
        stepped: list[PeriodicActivity] = []
        longest: PeriodicActivity | None = None
        longest_dt = -1.0
        for member in members:
            if not member._running:
                continue
            engine = member.engine
            if engine is None:
                continue
            st = member.stats
            # ActivityStats are kept here, inline: a method call costs ~3% of the per-member tick
            late = t - deadline
            if late < 0.0:
                late = 0.0
            st.cycles += 1
            st.total_lateness += late
            if late > st.max_lateness:
                st.max_lateness = late
            last = st.last_wake
            if last is None:
                st.first_wake = t
            else:
                gap = t - last
                if gap > st.max_period:
                    st.max_period = gap
                if gap < st.min_period:
                    st.min_period = gap
            st.last_wake = t
            samples = st.lateness_samples
            if samples is not None:
                samples.append(late)
            engine.step()
            t_end = now()
            dt = t_end - t
            st.total_step_time += dt
            if dt > st.max_step_time:
                st.max_step_time = dt
            if dt > longest_dt:
                longest_dt = dt
                longest = member
            stepped.append(member)
            t = t_end
        period = self.period
        k = self._k + 1
        nxt = self._t0 + k * period
        if t >= nxt:
            missed = int((t - nxt) // period) + 1
            k += missed
            nxt = self._t0 + k * period
            while nxt <= t:  # float rounding at the boundary
                k += 1
                missed += 1
                nxt = self._t0 + k * period
            for member in stepped:
                member.stats.overruns += 1
                member.stats.missed_deadlines += missed
            self._report_overrun(t, deadline, missed, longest, longest_dt)
        self._k = k
        if not self._members or self._closed:
            return None
        return nxt

    def _report_overrun(
        self, t: float, deadline: float, missed: int, longest: PeriodicActivity | None, longest_dt: float
    ) -> None:
        self._overruns_unlogged += 1
        if t < self._next_overrun_log:
            return
        self._next_overrun_log = t + OVERRUN_LOG_INTERVAL
        count = self._overruns_unlogged
        self._overruns_unlogged = 0
        who = longest._label() if longest is not None else self.name
        log = get_logger(who)
        blame = f"{who} ran {longest_dt * 1e3:.3f} ms" if longest is not None else "no step ran"
        group = (
            f" in {self.name} ({len(self._members)} activities)"
            if self.shared and len(self._members) > 1
            else ""
        )
        log.warning(
            "overrun of the %g s period%s: the tick ended %.3f ms after its deadline (%s); skipped %d "
            "deadline%s; %d overrun%s since the last report",
            self.period,
            group,
            (t - deadline) * 1e3,
            blame,
            missed,
            "" if missed == 1 else "s",
            count,
            "" if count == 1 else "s",
        )


def _join_timer(activity: PeriodicActivity, shared: bool) -> TimerThread:
    clock = activity.clock
    settings = activity.thread_settings
    key: _GroupKey = (
        round(activity.period * 1e9),
        settings.priority,
        settings.scheduler,
        _cpu_set(settings.cpu_affinity),
        id(clock),
    )
    with _REGISTRY_LOCK:
        timer = _SHARED.get(key) if shared else None
        if timer is None or timer._closed:
            timer = TimerThread(key, activity.period, settings, clock, shared=shared)
            if shared:
                _SHARED[key] = timer
        timer._members = (*timer._members, activity)
        if not timer._started:
            timer._start()
        return timer


class PeriodicActivity(Activity):
    """``PeriodicActivity(priority, period, engine)`` as in RTT 1.6, stepped by a :class:`TimerThread`.

    Unlike 1.6 (whose two-argument constructor asked for ORO_SCHED_RT), the scheduler defaults to
    ORO_SCHED_OTHER: a Python process should opt in to SCHED_FIFO.  ``trigger()`` returns False (the
    base class's answer), as in 1.6: a periodic activity steps on time only.
    """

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
        shared: bool | None = None,
    ) -> None:
        if not period > 0 or not math.isfinite(period):
            raise ValueError(f"a PeriodicActivity needs a finite period > 0 seconds, got {period}")
        self.clock: Clock = clock or REAL_CLOCK
        self.shared = DEFAULT_SHARED if shared is None else shared
        self.stats = ActivityStats()
        self._timer: TimerThread | None = None
        super().__init__(priority, period, engine, scheduler=scheduler, cpu_affinity=cpu_affinity, name=name)

    @property
    def timer_thread(self) -> TimerThread | None:
        """The timer stepping this activity while it runs."""
        return self._timer if self._running else None

    @property
    def effective_settings(self) -> ThreadSettings | None:
        """Scheduler, priority and affinity the OS granted (after a refusal: ORO_SCHED_OTHER)."""
        timer = self._timer
        return timer.obtained if timer is not None else None

    def is_in_thread(self) -> bool:
        timer = self._timer
        return timer is not None and timer.in_thread()

    def thread_alive(self) -> bool | None:
        timer = self.timer_thread
        return None if timer is None else timer.thread_alive()

    def _before_start(self) -> None:
        self.stats = ActivityStats()

    def _start_impl(self) -> bool:
        self._timer = _join_timer(self, self.shared)
        return True

    def _stop_impl(self) -> None:
        # The timer reference stays until the next start: is_in_thread() must keep answering for
        # the stop hooks that run next, from this thread when the activity stopped itself.
        timer = self._timer
        if timer is not None:
            timer.remove(self)
        if self.stats.overruns:
            _log.info("%s stopped: %s", self._label(), self.stats.summary())

    def stats_dict(self) -> dict[str, Any]:
        """Statistics plus the timer's identity, for consoles and reports."""
        out: dict[str, Any] = dict(self.stats.as_dict())
        timer = self._timer
        out["period"] = self.period
        out["timer"] = timer.name if timer is not None else None
        return out
