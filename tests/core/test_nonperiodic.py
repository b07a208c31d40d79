"""NonPeriodicActivity: one step on start, a step per trigger burst, no wake-up ever lost."""

from __future__ import annotations

import collections
import threading

from deployer.core.activity import NonPeriodicActivity
from deployer.core.states import TaskState
from tests.core.recorder import Recorder

WAIT = 10.0  # seconds; only reached if something is broken


class Consumer(Recorder):
    """Drains a work queue in update_hook, as a component fed by commands or event ports does."""

    def __init__(self) -> None:
        super().__init__("consumer")
        self.work: collections.deque[int] = collections.deque()
        self.done: list[int] = []
        self.progress = threading.Condition()

    def update_hook(self) -> None:
        while self.work:
            self.done.append(self.work.popleft())
        with self.progress:
            self.progress.notify_all()

    def wait_done(self, count: int) -> bool:
        with self.progress:
            return self.progress.wait_for(lambda: len(self.done) >= count, WAIT)

    def post(self, item: int) -> None:
        self.work.append(item)
        self.engine.wake()


def test_steps_once_on_start_and_on_each_trigger() -> None:
    task = Consumer()
    act = NonPeriodicActivity(0, task.engine)
    assert task.start()
    assert task.wait_done(0)
    for i in range(50):  # one at a time: every single trigger must produce a step
        task.post(i)
        assert task.wait_done(i + 1), f"wake-up {i} lost"
    assert task.stop()
    assert task.done == list(range(50))
    assert act.steps >= 50 and act.is_periodic() is False and task.get_period() == 0.0


def test_no_lost_wake_up_under_a_hammering_thread() -> None:
    task = Consumer()
    NonPeriodicActivity(0, task.engine)
    task.start()
    total = 20000
    posters = []
    for part in range(2):

        def hammer(base: int = part * total) -> None:
            for i in range(base, base + total):
                task.post(i)

        posters.append(threading.Thread(target=hammer))
    for poster in posters:
        poster.start()
    for poster in posters:
        poster.join()
    assert task.wait_done(2 * total), f"only {len(task.done)} of {2 * total} processed: a wake-up was lost"
    task.stop()
    assert sorted(task.done) == list(range(2 * total))


def test_trigger_refused_when_stopped_and_restart_is_clean() -> None:
    task = Consumer()
    act = NonPeriodicActivity(0, task.engine)
    assert act.trigger() is False
    for _ in range(3):
        assert task.start()
        task.post(1)
        assert task.wait_done(1)
        assert task.stop() and task.state is TaskState.Stopped
        task.done.clear()
    thread = act._thread
    assert thread is not None and not thread.is_alive()


def test_component_stopping_itself_and_being_restarted() -> None:
    task = Recorder("self-stopper")
    act = NonPeriodicActivity(0, task.engine)
    stopped = threading.Event()

    def once(t: Recorder) -> None:
        t.stop()
        stopped.set()

    task.on_update = once
    for _ in range(3):
        stopped.clear()
        assert task.start()
        assert stopped.wait(WAIT)
        assert task.state is TaskState.Stopped
    assert task.calls == ["start", "update", "stop"] * 3
    act._before_start()  # joins the last thread
    assert act._thread is not None and not act._thread.is_alive()


def test_fatal_in_update_hook_stops_the_thread() -> None:
    task = Recorder("fatal")
    act = NonPeriodicActivity(0, task.engine)
    stopped = threading.Event()
    task.on_update = lambda t: t.fatal() and None
    task.stop_hook = lambda: stopped.set()  # type: ignore[method-assign]
    task.start()
    assert stopped.wait(WAIT)
    act._before_start()  # joins the thread, which ends after that step
    assert not act.is_running() and task.state is TaskState.FatalError
    assert task.calls == ["start", "update"]


def test_fatal_in_the_first_step_during_start_still_stops_the_activity() -> None:
    """The first step may run before start() returns; its FatalError must not be left unhandled."""
    failed = threading.Event()
    stopped = threading.Event()

    class SlowStart(NonPeriodicActivity):
        def _start_impl(self) -> bool:
            ok = super()._start_impl()
            assert failed.wait(WAIT)  # the first step fails while start() still holds the activity
            return ok

    task = Recorder("early-fatal")
    task.raise_in.add("update")
    task.add_state_listener(lambda t, old, new: failed.set() if new is TaskState.FatalError else None)
    task.stop_hook = lambda: stopped.set()  # type: ignore[method-assign]
    act = SlowStart(0, task.engine)
    assert task.start()
    assert stopped.wait(WAIT), "the FatalError of the first step was never handled"
    act._before_start()  # joins the thread
    assert not act.is_running() and task.state is TaskState.FatalError


def test_thread_alive_tells_a_supervisor_whether_the_thread_runs() -> None:
    task = Recorder("t")
    act = NonPeriodicActivity(engine=task.engine)
    assert act.thread_alive() is None  # not started: no thread yet
    assert task.start()
    assert act.thread_alive() is True
    assert task.stop()
    assert not act.thread_alive()  # joined (or dropped) on stop
