"""Core benchmarks: periodic timing against bare Python threads, engine step cost, CPU share.

``python -m benchmarks core [--quick]``.  Every figure is printed beside a baseline measured in the
same run, interleaved (ours, bare, ours, bare...), because the 2 cores are shared and timings drift.

* Lateness: how long after its deadline each step (ours) or each loop iteration (bare) began, at
  1 kHz, for 1, 10 and 100 components with an empty ``update_hook``.  The bare baseline is N Python
  threads each running an absolute-deadline ``time.sleep`` loop with the same skip rule and the same
  timer slack (1 ns, ``PR_SET_TIMERSLACK``) as our timer threads, SCHED_OTHER for both.
* Rate groups: our default (activities of one rate share a timer thread) against one timer thread per
  activity (``shared=False``), to justify the default.
* Engine step: an empty component's ``engine.step()`` against a bare bound-method call.
* CPU: share of one core used by one component at 100 Hz (process CPU time over wall time, the main
  thread asleep), beside the bare loop's.  ROS 2 Iron rclpy needs 16 % for a 100 Hz timer.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import math
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from benchmarks._report import header, median, percentile, row
from deployer.core.activity import SlaveActivity
from deployer.core.clock import ManualClock
from deployer.core.osrt import ORO_SCHED_OTHER, ORO_SCHED_RT, set_timer_slack
from deployer.core.periodic import PeriodicActivity, timer_threads
from deployer.core.task_core import TaskCore

PERIOD = 0.001
WARMUP = 0.1  # seconds of samples dropped at the start of every run


@dataclass
class Run:
    """Pooled figures of one configuration over all its rounds."""

    lateness: list[float] = field(default_factory=list)
    p50s: list[float] = field(default_factory=list)  # per round
    p99s: list[float] = field(default_factory=list)
    rates: list[float] = field(default_factory=list)  # achieved Hz per component
    period_errors: list[float] = field(default_factory=list)  # |achieved mean period / nominal - 1|
    drifts: list[float] = field(default_factory=list)  # |grid period (skips counted) / nominal - 1|
    cpu: list[float] = field(default_factory=list)  # share of one core
    overruns: int = 0
    missed: int = 0
    cycles: int = 0
    scheduler: str = "SCHED_OTHER"

    def missed_share(self) -> float:
        return 100 * self.missed / max(1, self.cycles + self.missed)

    def close_round(self, start: int) -> None:
        samples = self.lateness[start:]
        self.p50s.append(percentile(samples, 50))
        self.p99s.append(percentile(samples, 99))

    def account(self, cycles: int, first: float, last: float, missed: int) -> None:
        """One component's window: ``cycles`` steps from ``first`` to ``last``, ``missed`` skipped."""
        self.cycles += cycles
        self.missed += missed
        if cycles > 1:
            span = last - first
            self.rates.append((cycles - 1) / span)
            self.period_errors.append(abs(span / (cycles - 1) / PERIOD - 1))
            self.drifts.append(abs(span / (cycles - 1 + missed) / PERIOD - 1))


class Empty(TaskCore):
    """A component whose update_hook does nothing (TaskCore's default hooks)."""


def _cpu_window(fn: Callable[[], object], duration: float) -> float:
    """Run ``fn`` (starts the load), sleep ``duration``; CPU share of one core meanwhile."""
    c0, w0 = time.process_time(), time.monotonic()
    fn()
    time.sleep(duration)
    return (time.process_time() - c0) / (time.monotonic() - w0)


def run_ours(
    n: int, duration: float, out: Run, *, shared: bool = True, scheduler: int = ORO_SCHED_OTHER
) -> None:
    """N empty components at 1 kHz; the figures of the window after the warm-up go to ``out``."""
    gc.collect()
    priority = 1 if scheduler == ORO_SCHED_RT else 0
    tasks = [Empty(f"c{i}") for i in range(n)]
    acts = [PeriodicActivity(priority, PERIOD, t.engine, shared=shared, scheduler=scheduler) for t in tasks]
    for task in tasks:
        task.start()
    time.sleep(WARMUP)
    for act in acts:
        act.stats.lateness_samples = []
    base = [(a.stats.cycles, a.stats.last_wake, a.stats.overruns, a.stats.missed_deadlines) for a in acts]
    start = len(out.lateness)
    cpu = _cpu_window(lambda: None, duration)
    for task in tasks:
        task.stop()
    for act, (c0, w0, o0, m0) in zip(acts, base, strict=True):
        st = act.stats
        assert st.lateness_samples is not None and st.last_wake is not None and w0 is not None
        out.lateness.extend(st.lateness_samples)
        out.overruns += st.overruns - o0
        # the wake at w0 (cycle c0) opens the window: cycles - c0 intervals follow it
        out.account(st.cycles - c0 + 1, w0, st.last_wake, st.missed_deadlines - m0)
    out.close_round(start)
    effective = acts[0].effective_settings
    if effective is not None:
        out.scheduler = "SCHED_FIFO" if effective.scheduler == ORO_SCHED_RT else "SCHED_OTHER"
    out.cpu.append(cpu)
    assert timer_threads() == [], "benchmark left timers running"


def _bare_loop(
    period: float, stop_at: float, record_from: float, samples: list[float], stats: list[float], fifo: bool
) -> None:
    set_timer_slack(1)
    if fifo:
        with contextlib.suppress(OSError):
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
    monotonic = time.monotonic
    sleep = time.sleep
    t0 = monotonic()
    k = 0
    first = last = t0
    cycles = 0
    missed = 0
    while True:
        deadline = t0 + k * period
        delay = deadline - monotonic()
        if delay > 0:
            sleep(delay)
        now = monotonic()
        if now >= stop_at:
            break
        recording = now >= record_from
        if recording:
            samples.append(now - deadline)
            if cycles == 0:
                first = now
            last = now
            cycles += 1
        k += 1
        nxt = t0 + k * period
        end = monotonic()
        if end >= nxt:  # the same skip rule as our timers
            skip = int((end - nxt) // period) + 1
            k += skip
            if recording:
                missed += skip
    stats.extend([cycles, first, last, missed])


def run_bare(n: int, duration: float, out: Run, *, fifo: bool = False) -> None:
    gc.collect()
    begin = time.monotonic()
    record_from = begin + WARMUP
    stop_at = record_from + duration
    per_thread: list[tuple[list[float], list[float]]] = [([], []) for _ in range(n)]
    threads = [
        threading.Thread(target=_bare_loop, args=(PERIOD, stop_at, record_from, s, st, fifo), daemon=True)
        for s, st in per_thread
    ]
    for thread in threads:
        thread.start()
    time.sleep(WARMUP)
    c0, w0 = time.process_time(), time.monotonic()
    for thread in threads:
        thread.join()
    out.cpu.append((time.process_time() - c0) / (time.monotonic() - w0))
    start = len(out.lateness)
    for samples, st in per_thread:
        out.lateness.extend(samples)
        cycles, first, last, missed = st
        # the missed deadlines after the last recorded step do not belong to the window
        out.account(int(cycles), first, last, int(missed))
    out.close_round(start)
    if fifo:
        out.scheduler = "SCHED_FIFO"


def _interleaved(rounds: int, runs: list[Callable[[], None]]) -> None:
    """Run each configuration once per round, the order reversed every other round."""
    for r in range(rounds):
        for fn in runs if r % 2 == 0 else runs[::-1]:
            fn()


def _compare(label: str, ours: Run, base: Run, base_name: str, p99_target: str = "") -> None:
    us = 1e6
    row(f"{label}: lateness p50", median(ours.p50s) * us, median(base.p50s) * us, "us", base_name)
    row(f"{label}: lateness p99", median(ours.p99s) * us, median(base.p99s) * us, "us", base_name, p99_target)
    row(f"{label}: lateness max", max(ours.lateness) * us, max(base.lateness) * us, "us", base_name)
    row(f"{label}: rate per component", median(ours.rates), median(base.rates), "Hz", base_name)
    row(f"{label}: missed deadlines", ours.missed_share(), base.missed_share(), "%", base_name)
    med_ours, med_base = median(ours.period_errors) * 100, median(base.period_errors) * 100
    row(f"{label}: mean period error (median)", med_ours, med_base, "%", base_name, "target <= 0.1 %")
    err_ours, err_base = max(ours.period_errors) * 100, max(base.period_errors) * 100
    row(f"{label}: mean period error (worst round)", err_ours, err_base, "%", base_name, "skips included")
    drift_ours, drift_base = max(ours.drifts) * 100, max(base.drifts) * 100
    row(f"{label}: drift, skips counted (worst)", drift_ours, drift_base, "%", base_name)
    row(f"{label}: CPU", median(ours.cpu) * 100, median(base.cpu) * 100, "%", base_name, "of one core")


def _lateness_for(n: int, rounds: int, duration: float) -> None:
    ours, bare, unshared = Run(), Run(), Run()

    def run_default() -> None:
        run_ours(n, duration, ours)

    def run_baseline() -> None:
        run_bare(n, duration, bare)

    def run_unshared() -> None:
        run_ours(n, duration, unshared, shared=False)

    _interleaved(rounds, [run_default, run_baseline, *([run_unshared] if n > 1 else [])])
    print(f"   -- {n} component(s), {rounds} rounds x {duration:g} s")
    label = f"{n:>3} comp"
    _compare(label, ours, bare, "bare threads", "target <= 1.3x" if n <= 10 else "")
    print(f"   {'':<46} ours: {ours.overruns} overruns reported, {ours.missed} deadlines skipped")
    if n > 1:
        _compare(f"{label} shared", ours, unshared, "shared=False")


def lateness_section(quick: bool) -> None:
    header("Periodic 1 kHz wake-up lateness, empty update_hook (median of per-round figures)")
    print("   bare = N Python threads, absolute-deadline time.sleep loop, same skip rule;")
    print("   both: timer slack 1 ns (PR_SET_TIMERSLACK), SCHED_OTHER; lateness = step start - deadline;")
    print("   rounds interleaved, order alternating; max, rates and errors pooled over all rounds")
    plan = {1: (8, 0.25), 10: (8, 0.25), 100: (2, 0.4)}
    if not quick:
        plan = {1: (16, 0.5), 10: (16, 0.5), 100: (8, 0.75)}
    for n, (rounds, duration) in plan.items():
        _lateness_for(n, rounds, duration)
    if quick:
        return
    ours, bare = Run(), Run()

    def run_rt() -> None:
        run_ours(1, 1.0, ours, scheduler=ORO_SCHED_RT)

    def run_fifo() -> None:
        run_bare(1, 1.0, bare, fifo=True)

    _interleaved(6, [run_rt, run_fifo])
    print(f"   -- ORO_SCHED_RT (granted: {ours.scheduler}), bare loop {bare.scheduler}, 6 rounds x 1 s")
    _compare("  1 comp RT", ours, bare, "bare thread", "target <= 1.3x")


def _best_ns(fn: Callable[[], object], n: int, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter_ns()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter_ns() - t0) / n)
    return best


def step_section(quick: bool) -> None:
    n, repeat = (100_000, 3) if quick else (500_000, 7)
    header("Engine step overhead (best of runs)")
    task = Empty("e")
    act = SlaveActivity(engine=task.engine)
    task.start()
    bound = task.update_hook
    bare = _best_ns(bound, n, repeat)
    step = _best_ns(task.engine.step, n, repeat)
    execute = _best_ns(act.execute, n, repeat)
    task.stop()
    row("empty component engine.step()", step, bare, "ns", "bound-method call", "target <= 2000 ns")
    row("SlaveActivity.execute() (step + checks)", execute, bare, "ns", "bound-method call")
    # one timer tick for 100 members: statistics and steps, per member
    clock = ManualClock()
    tasks = [Empty(f"m{i}") for i in range(100)]
    for t in tasks:
        PeriodicActivity(0, PERIOD, t.engine, clock=clock)
        t.start()
    ticks = max(100, n // 1000)
    t0 = time.perf_counter_ns()
    clock.advance(ticks * PERIOD)
    per_member = (time.perf_counter_ns() - t0) / (ticks * 100)
    for t in tasks:
        t.stop()
    row("timer tick per member (stats + step)", per_member, bare, "ns", "bound-method call")


def cpu_section(quick: bool) -> None:
    duration = 2.0 if quick else 5.0
    header(f"CPU share of one core, one component at 100 Hz ({duration:g} s windows)")
    ours_cpu: list[float] = []
    bare_cpu: list[float] = []
    for _ in range(1 if quick else 2):
        task = Empty("c100")
        act = PeriodicActivity(0, 0.01, task.engine)
        ours_cpu.append(_cpu_window(task.start, duration))
        task.stop()
        cycles = act.stats.cycles
        run = Run()
        stop_at = time.monotonic() + duration
        samples: list[float] = []
        st: list[float] = []
        thread = threading.Thread(target=_bare_loop, args=(0.01, stop_at, 0.0, samples, st, False))
        c0, w0 = time.process_time(), time.monotonic()
        thread.start()
        thread.join()
        bare_cpu.append((time.process_time() - c0) / (time.monotonic() - w0))
        del run
    row("one component at 100 Hz", median(ours_cpu) * 100, median(bare_cpu) * 100, "%", "bare loop",
        "target <= 1 % (rclpy: 16 %)")  # fmt: skip
    print(f"   {'':<46} ({cycles} cycles in the last window)")


class _Counter(logging.Handler):
    """Counts the overrun warnings instead of printing hundreds of them between the figures."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.count = 0

    def emit(self, record: logging.LogRecord) -> None:
        self.count += 1


def run(quick: bool = False) -> None:
    started = time.monotonic()
    rtt = logging.getLogger("rtt")
    counter = _Counter()
    saved = rtt.propagate
    rtt.addHandler(counter)
    rtt.propagate = False
    try:
        step_section(quick)
        cpu_section(quick)
        lateness_section(quick)
    finally:
        rtt.removeHandler(counter)
        rtt.propagate = saved
    print(f"\n   {counter.count} warnings logged (overrun reports, at most one per timer per 10 s)")
    print(f"   core suite: {time.monotonic() - started:.1f} s{' (quick)' if quick else ''}")
