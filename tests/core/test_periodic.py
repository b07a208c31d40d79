"""PeriodicActivity on a ManualClock: deadlines, the skip policy, statistics, shared timer threads.

One test at the end uses a real thread, with bounds wide enough never to flake on a loaded machine.
"""

from __future__ import annotations

import logging
import threading
import time

import pytest

from deployer.core import periodic
from deployer.core.clock import ManualClock
from deployer.core.periodic import PeriodicActivity, timer_threads
from deployer.core.states import TaskState
from tests.core.recorder import Recorder

P = 0.001  # 1 kHz


def stamped(name: str, clock: ManualClock, **kw: object) -> tuple[Recorder, PeriodicActivity, list[float]]:
    """A component whose update_hook records the time it ran."""
    task = Recorder(name)
    act = PeriodicActivity(0, kw.pop("period", P), task.engine, clock=clock, **kw)  # type: ignore[arg-type]
    stamps: list[float] = []
    task.on_update = lambda _t: stamps.append(clock.now())
    return task, act, stamps


def test_steps_on_absolute_deadlines_from_start() -> None:
    clock = ManualClock(start=100.0)
    task, _act, stamps = stamped("a", clock)
    assert task.start()
    clock.advance(0.0105)
    assert stamps == pytest.approx([100.0 + k * P for k in range(11)], abs=1e-12)
    task.stop()


def test_no_cumulative_drift_over_many_cycles() -> None:
    clock = ManualClock(start=12345.678)
    task, act, stamps = stamped("a", clock, period=0.0003)
    task.start()
    for _ in range(100):
        clock.advance(0.03)  # 100 cycles each
    task.stop()
    assert len(stamps) == 10001
    assert stamps[-1] == pytest.approx(12345.678 + 10000 * 0.0003, abs=1e-9)
    assert act.stats.mean_period == pytest.approx(0.0003, rel=1e-9)


def test_overrun_skips_missed_deadlines_and_keeps_the_phase(caplog: pytest.LogCaptureFixture) -> None:
    clock = ManualClock()
    task, act, stamps = stamped("slow", clock)

    def update(_t: Recorder) -> None:
        stamps.append(clock.now())
        if len(stamps) == 3:
            clock.advance(2.5 * P)  # this step takes 2.5 periods

    task.on_update = update
    task.start()
    with caplog.at_level(logging.WARNING, logger="rtt"):
        clock.advance(0.0085)
    # steps at 0, 1, 2 ms; the third ends at 4.5 ms: 3 and 4 ms are skipped, 5 ms is next, on the grid
    assert stamps == pytest.approx([0.0, 0.001, 0.002, 0.005, 0.006, 0.007, 0.008])
    st = act.stats
    assert (st.overruns, st.missed_deadlines, st.cycles) == (1, 2, 7)
    assert st.max_step_time == pytest.approx(2.5 * P)
    warnings = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1
    assert "overrun" in warnings[0].getMessage() and warnings[0].name == "rtt.slow"
    assert "skipped 2 deadlines" in warnings[0].getMessage()
    task.stop()


def test_step_ending_exactly_on_the_next_deadline_is_an_overrun() -> None:
    clock = ManualClock()
    task, act, stamps = stamped("edge", clock)

    def update(_t: Recorder) -> None:
        stamps.append(clock.now())
        if len(stamps) == 1:
            clock.advance(P)  # ends exactly on the next deadline

    task.on_update = update
    task.start()
    clock.advance(0.0025)
    assert stamps == pytest.approx([0.0, 0.002])
    assert (act.stats.overruns, act.stats.missed_deadlines) == (1, 1)
    task.stop()


def test_overrun_warnings_are_rate_limited(caplog: pytest.LogCaptureFixture) -> None:
    clock = ManualClock()
    task, act, _ = stamped("hog", clock)
    task.on_update = lambda _t: clock.advance(1.5 * P)  # every step overruns
    task.start()
    with caplog.at_level(logging.WARNING, logger="rtt"):
        clock.advance(25.0)  # a few thousand overruns
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert act.stats.overruns > 1000
    assert len(warnings) == 3  # at 0 s, ~10 s and ~20 s
    assert "overruns since the last report" in warnings[1]
    task.stop()


def test_stats_on_time() -> None:
    clock = ManualClock()
    task, act, _ = stamped("a", clock)
    task.start()
    clock.advance(0.0999)
    st = act.stats
    assert st.cycles == 100 and st.overruns == 0 and st.max_lateness == 0.0
    assert st.mean_period == pytest.approx(P) and st.max_period == pytest.approx(P)
    assert st.min_period == pytest.approx(P)
    d = act.stats_dict()
    assert d["cycles"] == 100 and d["period"] == P and d["timer"] == act.timer_thread.name  # type: ignore[union-attr]
    assert "100 cycles" in st.summary()
    task.stop()
    assert act.stats.cycles == 100  # kept after stop
    task.start()
    assert act.stats.cycles == 0  # a new run starts new statistics
    task.stop()


def test_same_rate_shares_one_timer_in_start_order() -> None:
    clock = ManualClock()
    journal: list[str] = []
    tasks = []
    for name in ("sensor", "controller", "actuator"):
        task = Recorder(name, journal=journal)
        PeriodicActivity(5, P, task.engine, clock=clock)
        tasks.append(task)
    other = Recorder("slow", journal=journal)
    PeriodicActivity(5, 10 * P, other.engine, clock=clock)
    for task in (tasks[0], other, tasks[1], tasks[2]):
        task.start()
    timers = timer_threads()
    assert len(timers) == 2 and clock.pending == 2
    fast = tasks[0].activity.timer_thread  # type: ignore[union-attr]
    assert fast is not None and all(t.activity.timer_thread is fast for t in tasks)  # type: ignore[union-attr]
    assert [m._label() for m in fast.members] == ["sensor", "controller", "actuator"]
    clock.advance(0.0)  # the first tick of each timer is due at once
    journal.clear()
    clock.advance(P)  # one tick of the fast group
    assert journal == ["sensor.update", "controller.update", "actuator.update"]
    for task in (*tasks, other):
        task.stop()
    assert timer_threads() == [] and clock.pending == 0


def test_lateness_in_a_group_includes_the_steps_before() -> None:
    clock = ManualClock()
    first, act1, _ = stamped("first", clock)
    second, act2, _ = stamped("second", clock)
    first.on_update = lambda _t: clock.advance(0.0002)
    first.start()
    second.start()
    clock.advance(0.0095)
    assert act1.stats.max_lateness == 0.0
    assert act2.stats.max_lateness == pytest.approx(0.0002)
    assert act2.stats.mean_lateness == pytest.approx(0.0002)
    first.stop()
    second.stop()


def test_stopping_one_member_leaves_the_others_undisturbed() -> None:
    clock = ManualClock()
    a, act_a, stamps_a = stamped("a", clock)
    b, act_b, stamps_b = stamped("b", clock)
    c, _act_c, stamps_c = stamped("c", clock)
    for task in (a, b, c):
        task.start()
    clock.advance(0.0045)
    assert b.stop()
    timer = act_a.timer_thread
    assert timer is not None and [m._label() for m in timer.members] == ["a", "c"]
    clock.advance(0.005)
    grid = pytest.approx([k * P for k in range(10)], abs=1e-12)
    assert stamps_a == grid and stamps_c == grid
    assert len(stamps_b) == 5 and act_b.timer_thread is None
    assert b.start()  # rejoins the same timer, at its next tick, in last place
    assert act_b.timer_thread is timer
    assert [m._label() for m in timer.members] == ["a", "c", "b"]
    for task in (a, b, c):
        task.stop()
    assert timer_threads() == []


def test_member_stopping_itself_mid_tick() -> None:
    clock = ManualClock()
    a, _, stamps_a = stamped("a", clock)
    b, _act_b, stamps_b = stamped("b", clock)
    c, _, stamps_c = stamped("c", clock)

    def once(_t: Recorder) -> None:
        stamps_b.append(clock.now())
        _t.stop()

    b.on_update = once
    for task in (a, b, c):
        task.start()
    clock.advance(0.0025)
    assert (len(stamps_a), len(stamps_b), len(stamps_c)) == (3, 1, 3)
    assert b.state is TaskState.Stopped and b.calls == ["start", "update", "stop"]
    a.stop()
    c.stop()


def test_fatal_member_stops_only_its_own_activity() -> None:
    clock = ManualClock()
    a, act_a, _ = stamped("a", clock)
    b, act_b, _ = stamped("b", clock)
    b.on_update = lambda t: t.fatal() and None
    a.start()
    b.start()
    clock.advance(0.0035)
    assert b.state is TaskState.FatalError and b.calls.count("stop") == 1 and not act_b.is_running()
    assert a.state is TaskState.Running and act_a.stats.cycles == 4
    a.stop()


def test_unshared_and_keyed_timers() -> None:
    clock = ManualClock()
    a, act_a, _ = stamped("a", clock)
    b, act_b, _ = stamped("b", clock, shared=False)
    c = Recorder("c")
    act_c = PeriodicActivity(6, P, c.engine, clock=clock)  # another priority: another timer
    d = Recorder("d")
    act_d = PeriodicActivity(0, P, d.engine, clock=clock, cpu_affinity=~0)  # "any CPU" = no affinity
    e = Recorder("e")
    act_e = PeriodicActivity(0, P, e.engine, clock=clock, cpu_affinity=0)  # 0 means any CPU too
    for task in (a, b, c, d, e):
        task.start()
    assert act_b.timer_thread is not act_a.timer_thread
    assert act_c.timer_thread is not act_a.timer_thread
    assert act_d.timer_thread is act_a.timer_thread
    assert act_e.timer_thread is act_a.timer_thread
    assert act_b.timer_thread.name == "b" and not act_b.timer_thread.shared  # type: ignore[union-attr]
    assert len(timer_threads()) == 3
    for task in (a, b, c, d, e):
        task.stop()


def test_default_sharing_can_be_switched_off(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(periodic, "DEFAULT_SHARED", False)
    clock = ManualClock()
    a, act_a, _ = stamped("a", clock)
    b, act_b, _ = stamped("b", clock)
    a.start()
    b.start()
    assert act_a.timer_thread is not act_b.timer_thread
    a.stop()
    b.stop()


def test_periodic_trigger_is_refused_and_period_is_reported() -> None:
    clock = ManualClock()
    a, act, _ = stamped("a", clock, period=0.02)
    a.start()
    assert a.trigger() is False and a.get_period() == 0.02 and act.is_periodic()
    a.stop()


@pytest.mark.parametrize("bad", [0.0, -1.0, float("inf"), float("nan")])
def test_bad_period(bad: float) -> None:
    with pytest.raises(ValueError, match="period"):
        PeriodicActivity(0, bad)


def test_engine_thread_is_known_during_a_tick_only() -> None:
    clock = ManualClock()
    a, _act, _ = stamped("a", clock)
    inside: list[bool] = []
    a.on_update = lambda t: inside.append(t.engine.is_in_engine_thread())
    a.start()
    clock.advance(0.0)
    assert inside == [True] and not a.engine.is_in_engine_thread()
    a.stop()


def test_real_thread_shared_and_on_time() -> None:
    """Two 5 ms activities on a real clock share a thread.

    Bounds are wide for a loaded 2-core CI machine: skipping keeps the mean period at or above the
    period (minus jitter), and a starved thread may stretch it, but never to a second per cycle.
    """
    seen: dict[str, set[threading.Thread]] = {"a": set(), "b": set()}
    tasks = []
    for name in seen:
        task = Recorder(name)
        PeriodicActivity(0, 0.005, task.engine)
        task.on_update = lambda t: seen[t.name].add(threading.current_thread())
        tasks.append(task)
    for task in tasks:
        assert task.start()
    timer = tasks[0].activity.timer_thread  # type: ignore[union-attr]
    deadline = time.monotonic() + 10.0
    while tasks[1].activity.stats.cycles < 40 and time.monotonic() < deadline:  # type: ignore[union-attr]
        time.sleep(0.01)
    for task in tasks:
        assert task.stop()
    stats = tasks[1].activity.stats  # type: ignore[union-attr]
    assert stats.cycles >= 40
    assert seen["a"] == seen["b"] and len(seen["a"]) == 1
    assert 0.0025 < stats.mean_period < 1.0
    assert timer is not None and timer._thread is not None and not timer._thread.is_alive()
    assert timer_threads() == []


def test_thread_alive_on_a_manual_clock_and_for_a_slave() -> None:
    from deployer.core.activity import SlaveActivity

    clock = ManualClock()
    task, act, _ = stamped("a", clock)
    assert act.thread_alive() is None  # not running: no timer
    task.start()
    assert act.thread_alive() is True  # a timer without an OS thread, not closed
    task.stop()
    assert act.thread_alive() is None
    assert SlaveActivity().thread_alive() is None
