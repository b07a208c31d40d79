"""Interface benchmarks: ports, methods, commands and events against bare Python equivalents.

``python -m benchmarks interface [--quick]``.  Each figure is measured beside its baseline in the
same run, in alternating rounds (ours, bare, ours, bare...) because the 2 cores are shared; the best
round of each is reported (the least disturbed one).

* Ports, one thread: a connected 1.x ``DataPort`` ``Set`` + ``Get`` and a 2.x ``write`` + ``read``
  against a bare slot object (plain attributes, and through ``set``/``get`` methods); a buffer
  ``Push`` + ``Pop`` against ``collections.deque`` ``append`` + ``popleft``.  Target: <= 3x.
* Ports, two threads: a producer thread pushes N samples while a consumer pops them, per sample,
  against a bare deque behind push/pop methods; a data connection written N times by one thread
  while another reads it N times, against a bare slot behind set/get methods.
* Method call: a member's checked caller (``member.call``, exact-type fast path) against a bare
  bound-method call.  Target: <= 2x.  Calling the member object itself (``member(x)``) adds
  CPython 3.11's cost of calling an instance of a Python class (no vectorcall for heap types
  before 3.12); it is shown for information.
* Command round trip: sent from thread A, executed in B's engine on a NonPeriodicActivity, done
  seen in A (``wait``), against a bare ``SimpleQueue`` + ``threading.Event`` hand-off doing the
  same (B gets, runs, sets; A waits).  Target: <= 1.5x.
* Asynchronous event latency: from ``emit`` in thread A to the callback starting in B's engine,
  against a bare ``SimpleQueue`` hand-off to a waiting thread.
"""

from __future__ import annotations

import collections
import gc
import queue
import threading
import time
from collections.abc import Callable

from benchmarks._report import header, median, percentile, row
from deployer.core.activity import NonPeriodicActivity
from deployer.interface import (
    BufferPort,
    ConnPolicy,
    DataPort,
    InputPort,
    OutputPort,
    TaskContext,
    command,
    connect,
    method,
)
from deployer.interface.events import Event

ROUNDS = 5


def _best(fn: Callable[[int], float], n: int, rounds: int) -> float:
    return min(fn(n) for _ in range(rounds))


def _pair(
    ours: Callable[[int], float], bare: Callable[[int], float], n: int, rounds: int
) -> tuple[float, float]:
    """Best ns/op of each, measured in alternating rounds."""
    a, b = [], []
    for _ in range(rounds):
        a.append(ours(n))
        b.append(bare(n))
    return min(a), min(b)


def _timed(loop: Callable[[], None], n: int) -> float:
    gc.disable()
    try:
        t0 = time.perf_counter_ns()
        loop()
        return (time.perf_counter_ns() - t0) / n
    finally:
        gc.enable()


# -- bare baselines ----------------------------------------------------------------------------


class _Slot:
    __slots__ = ("value",)

    def __init__(self) -> None:
        self.value = 0.0


class _MethodSlot:
    __slots__ = ("value",)

    def __init__(self) -> None:
        self.value = 0.0

    def set(self, v: float) -> None:
        self.value = v

    def get(self) -> float:
        return self.value


def _bare_slot(n: int) -> float:
    s = _Slot()

    def loop() -> None:
        for _ in range(n):
            s.value = 1.5
            _ = s.value

    return _timed(loop, n)


def _write_read(write: Callable[[float], object], read: Callable[[], object], n: int) -> float:
    """ns per write + read in one thread.  Ours and every baseline go through this one loop, each
    with its bound methods looked up once, so the figures differ only by what the methods do."""

    def loop() -> None:
        for _ in range(n):
            write(1.5)
            read()

    return _timed(loop, n)


def _bare_method_slot(n: int) -> float:
    s = _MethodSlot()
    return _write_read(s.set, s.get, n)


class _MethodQueue:
    __slots__ = ("q",)

    def __init__(self) -> None:
        self.q: collections.deque[float] = collections.deque()

    def push(self, v: float) -> bool:
        self.q.append(v)
        return True

    def pop(self) -> tuple[bool, float | None]:
        q = self.q
        return (True, q.popleft()) if q else (False, None)


def _bare_method_deque(n: int) -> float:
    q = _MethodQueue()
    return _write_read(q.push, q.pop, n)


def _bare_deque(n: int) -> float:
    d: collections.deque[float] = collections.deque()
    return _write_read(d.append, d.popleft, n)


# -- ours ---------------------------------------------------------------------------------------


def _data_port(n: int) -> float:
    w, r = DataPort(float, "w"), DataPort(float, "r")
    w.connect_to(r)
    return _write_read(w.set, r.get, n)


def _rtt2_data(n: int) -> float:
    out, inp = OutputPort(float, "o"), InputPort(float, "i")
    connect(out, inp)
    return _write_read(out.write, inp.read, n)


def _buffer_port(n: int) -> float:
    w, r = BufferPort(float, "w", size=16), BufferPort(float, "r", size=16)
    w.connect_to(r)
    return _write_read(w.push, r.pop, n)


def _circular(n: int) -> float:
    out, inp = OutputPort(float, "o"), InputPort(float, "i")
    connect(out, inp, ConnPolicy.circular_buffer(16))
    return _write_read(out.write, inp.read, n)


def _writer_thread(write: Callable[[float], object], n: int, start: threading.Barrier) -> threading.Thread:
    """A started thread that writes n samples once every party has reached ``start``."""

    def produce() -> None:
        start.wait()
        for _ in range(n):
            write(1.5)

    t = threading.Thread(target=produce)
    t.start()
    return t


def _two_threads(push: Callable[[float], object], pop: Callable[[], bool], n: int) -> float:
    """Wall ns per sample: a producer thread pushes n, the consumer (this thread) pops n."""
    start = threading.Barrier(2)
    t = _writer_thread(push, n, start)
    start.wait()
    t0 = time.perf_counter_ns()
    got = 0
    while got < n:
        if pop():
            got += 1
    elapsed = time.perf_counter_ns() - t0
    t.join()
    return elapsed / n


def _buffer_two_threads(n: int) -> float:
    w, r = BufferPort(float, "w", size=n), BufferPort(float, "r", size=n)
    w.connect_to(r)
    return _two_threads(w.push, lambda: r.pop()[0], n)


def _deque_two_threads(n: int) -> float:
    q = _MethodQueue()
    return _two_threads(q.push, lambda: q.pop()[0], n)


def _concurrently(write: Callable[[float], object], read: Callable[[], object], n: int) -> float:
    """Wall ns per operation: one thread writes n times while another reads n times."""
    start = threading.Barrier(3)

    def reader() -> None:
        start.wait()
        for _ in range(n):
            read()

    threads = [_writer_thread(write, n, start), threading.Thread(target=reader)]
    threads[1].start()
    start.wait()
    t0 = time.perf_counter_ns()
    for t in threads:
        t.join()
    return (time.perf_counter_ns() - t0) / n


def _data_two_threads(n: int) -> float:
    out, inp = OutputPort(float, "o"), InputPort(float, "i")
    connect(out, inp)
    return _concurrently(out.write, inp.read, n)


def _slot_two_threads(n: int) -> float:
    s = _MethodSlot()
    return _concurrently(s.set, s.get, n)


# -- methods -------------------------------------------------------------------------------------


class _Calc(TaskContext):
    @method("Zero arguments.")
    def zero(self) -> str:
        return "x"

    @method("One argument.")
    def one(self, v: float) -> float:
        return v

    @method("Two arguments.")
    def two(self, a: float, b: str) -> str:
        return b


def _method_pairs(n: int, rounds: int) -> list[tuple[str, float, float]]:
    c = _Calc("calc")
    results = []
    zero, one, two = (c.methods().get(name) for name in ("zero", "one", "two"))
    for label, member, bare, args in (
        ("member(), 0 args", zero, c.zero, ()),
        ("member(x), 1 arg (double)", one, c.one, (1.5,)),
        ("member(x, s), 2 args (double, string)", two, c.two, (1.5, "s")),
        ("member.call(), 0 args", zero.call, c.zero, ()),
        ("member.call(x), 1 arg (double)", one.call, c.one, (1.5,)),
        ("member.call(x, s), 2 args (double, string)", two.call, c.two, (1.5, "s")),
    ):
        ours = _call_loop(member, args)
        base = _call_loop(bare, args)
        o, b = _pair(ours, base, n, rounds)
        results.append((label, o, b))
    return results


def _call_loop(fn: Callable[..., object], args: tuple[object, ...]) -> Callable[[int], float]:
    if not args:

        def run0(n: int) -> float:
            def loop() -> None:
                for _ in range(n):
                    fn()

            return _timed(loop, n)

        return run0
    if len(args) == 1:
        (a,) = args

        def run1(n: int) -> float:
            def loop() -> None:
                for _ in range(n):
                    fn(a)

            return _timed(loop, n)

        return run1
    a, b = args

    def run2(n: int) -> float:
        def loop() -> None:
            for _ in range(n):
                fn(a, b)

        return _timed(loop, n)

    return run2


# -- commands and events --------------------------------------------------------------------------


class _Receiver(TaskContext):
    def __init__(self) -> None:
        super().__init__("receiver")
        self.count = 0
        self.ev = Event(float, "Seen.", name="ev")
        self.events().add(self.ev)

    @command("Count.")
    def tick(self, v: float) -> bool:
        self.count += 1
        return True


def _command_round_trip(n: int) -> float:
    rx = _Receiver()
    rx.set_activity(NonPeriodicActivity())
    rx.start()
    tick = rx.commands().get("tick")
    try:
        t0 = time.perf_counter_ns()
        for _ in range(n):
            if not tick(1.5).wait(5.0):
                raise RuntimeError("a command did not complete")
        return (time.perf_counter_ns() - t0) / n
    finally:
        rx.stop()


def _bare_event_hand_off(n: int) -> float:
    q: queue.SimpleQueue[float | None] = queue.SimpleQueue()
    done = threading.Event()
    count = [0]

    def serve() -> None:
        while True:
            item = q.get()
            if item is None:
                return
            count[0] += 1
            done.set()

    t = threading.Thread(target=serve)
    t.start()
    try:
        t0 = time.perf_counter_ns()
        for _ in range(n):
            done.clear()
            q.put(1.5)
            done.wait(5.0)
        return (time.perf_counter_ns() - t0) / n
    finally:
        q.put(None)
        t.join()


def _bare_lock_hand_off(n: int) -> float:
    q: queue.SimpleQueue[threading.Lock | None] = queue.SimpleQueue()

    def serve() -> None:
        while True:
            lock = q.get()
            if lock is None:
                return
            lock.release()

    t = threading.Thread(target=serve)
    t.start()
    try:
        t0 = time.perf_counter_ns()
        for _ in range(n):
            lock = threading.Lock()
            lock.acquire()
            q.put(lock)
            lock.acquire(timeout=5.0)
        return (time.perf_counter_ns() - t0) / n
    finally:
        q.put(None)
        t.join()


def _event_latencies(n: int) -> list[float]:
    rx = _Receiver()
    rx.set_activity(NonPeriodicActivity())
    rx.start()
    seen = threading.Lock()
    seen.acquire()
    stamps: list[int] = []

    def handler(v: float) -> None:
        stamps.append(time.perf_counter_ns())
        seen.release()

    rx.ev.connect(handler, rx)
    latencies = []
    try:
        for _ in range(n):
            t0 = time.perf_counter_ns()
            rx.ev.emit(1.5)
            if not seen.acquire(timeout=5.0):
                raise RuntimeError("an event was not delivered")
            latencies.append((stamps[-1] - t0) / 1000)
    finally:
        rx.stop()
    return latencies


def _bare_latencies(n: int) -> list[float]:
    q: queue.SimpleQueue[int | None] = queue.SimpleQueue()
    seen = threading.Lock()
    seen.acquire()
    stamps: list[int] = []

    def serve() -> None:
        while True:
            item = q.get()
            if item is None:
                return
            stamps.append(time.perf_counter_ns())
            seen.release()

    t = threading.Thread(target=serve)
    t.start()
    latencies = []
    try:
        for _ in range(n):
            t0 = time.perf_counter_ns()
            q.put(1)
            seen.acquire(timeout=5.0)
            latencies.append((stamps[-1] - t0) / 1000)
    finally:
        q.put(None)
        t.join()
    return latencies


# -- report ------------------------------------------------------------------------------------------


def run(quick: bool = False) -> None:
    n = 50_000 if quick else 300_000
    n_threads = 50_000 if quick else 200_000
    n_rt = 2_000 if quick else 10_000
    rounds = 3 if quick else ROUNDS

    header("interface: ports, one thread (per write + read)")
    ours, slot = _pair(_data_port, _bare_slot, n, rounds)
    methods_slot = _best(_bare_method_slot, n, rounds)
    row("DataPort Set+Get vs plain slot attributes", ours, slot, "ns", "slot.value=; slot.value", "")
    row(
        "DataPort Set+Get vs slot through methods",
        ours,
        methods_slot,
        "ns",
        "slot.set(); slot.get()",
        "<= 3x",
    )
    ours2, _ = _pair(_rtt2_data, _bare_method_slot, n, rounds)
    row(
        "OutputPort.write+InputPort.read (DATA)", ours2, methods_slot, "ns", "slot.set(); slot.get()", "<= 3x"
    )
    ours_b, dq = _pair(_buffer_port, _bare_deque, n, rounds)
    methods_dq = _best(_bare_method_deque, n, rounds)
    row("BufferPort Push+Pop vs deque", ours_b, dq, "ns", "deque append+popleft", "")
    row(
        "BufferPort Push+Pop vs deque through methods", ours_b, methods_dq, "ns", "q.push(); q.pop()", "<= 3x"
    )
    ours_c, _ = _pair(_circular, _bare_method_deque, n, rounds)
    row("write+read (CIRCULAR_BUFFER)", ours_c, methods_dq, "ns", "q.push(); q.pop()", "<= 3x")

    header("interface: ports, two threads (per sample, producer and consumer)")
    o, b = _pair(_buffer_two_threads, _deque_two_threads, n_threads, rounds)
    row("BufferPort Push / Pop across threads", o, b, "ns", "q.push/q.pop across threads", "<= 3x")
    o, b = _pair(_data_two_threads, _slot_two_threads, n_threads, rounds)
    row("OutputPort.write / InputPort.read (DATA)", o, b, "ns", "slot set/get across threads", "<= 3x")

    header("interface: methods (per call)")
    for label, o, b in _method_pairs(n, rounds):
        row(label, o, b, "ns", "bound-method call", "<= 2x" if ".call" in label else "")

    header("interface: commands and events (cross-thread, NonPeriodicActivity receiver)")
    o, b = _pair(_command_round_trip, _bare_event_hand_off, n_rt // 2, rounds * 2)
    lock_base = _best(_bare_lock_hand_off, n_rt // 2, rounds * 2)
    row(
        "command round trip (send, execute, wait done)",
        o / 1000,
        b / 1000,
        "us",
        "SimpleQueue+Event",
        "<= 1.5x",
    )
    row(
        "command round trip vs the cheapest hand-off",
        o / 1000,
        lock_base / 1000,
        "us",
        "SimpleQueue+Lock",
        "",
    )
    ours_l: list[float] = []
    bare_l: list[float] = []
    for _ in range(rounds * 2):
        ours_l += _event_latencies(n_rt // (rounds * 2))
        bare_l += _bare_latencies(n_rt // (rounds * 2))
    row("async event latency, median", median(ours_l), median(bare_l), "us", "SimpleQueue to a thread", "")
    row(
        "async event latency, p99",
        percentile(ours_l, 99),
        percentile(bare_l, 99),
        "us",
        "SimpleQueue to a thread",
        "",
    )


if __name__ == "__main__":
    run()
