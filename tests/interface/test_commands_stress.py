"""100,000 commands in a row between two non-periodic components: none lost, no hang."""

from __future__ import annotations

import threading

from deployer.core.activity import NonPeriodicActivity
from deployer.interface import CommandDispatch, TaskContext, command

N = 100_000
TIMEOUT = 120.0  # generous: the run takes a few seconds


class Receiver(TaskContext):
    def __init__(self) -> None:
        super().__init__("receiver")
        self.executed = 0

    @command("Count one.")
    def tick(self, n: int) -> bool:
        self.executed += 1
        return n == self.executed


class Sender(TaskContext):
    """Sends the next command from update_hook when the previous one finished (it wakes us)."""

    def __init__(self, receiver: Receiver) -> None:
        super().__init__("sender")
        self.tick = receiver.commands().get("tick")
        self.pending: CommandDispatch | None = None
        self.completed = 0
        self.failed: list[CommandDispatch] = []
        self.all_done = threading.Event()

    def update_hook(self) -> None:
        pending = self.pending
        if pending is not None:
            if not pending.finished():
                return  # woken for something else; the dispatch wakes us when it finishes
            if pending.done():
                self.completed += 1
            else:
                self.failed.append(pending)
        if self.completed + len(self.failed) >= N:
            self.all_done.set()
            return
        self.pending = self.tick.send(self.completed + 1, notify=self.engine.wake)


def test_a_hundred_thousand_commands_all_complete():
    receiver = Receiver()
    sender = Sender(receiver)
    receiver.set_activity(NonPeriodicActivity())
    sender.set_activity(NonPeriodicActivity())
    assert receiver.start()
    assert sender.start()  # the first step sends the first command
    try:
        assert sender.all_done.wait(TIMEOUT), f"hung after {sender.completed} commands"
    finally:
        sender.stop()
        receiver.stop()
    assert sender.failed == []
    assert sender.completed == N
    assert receiver.executed == N


def test_a_hundred_thousand_commands_from_a_plain_thread():
    receiver = Receiver()
    receiver.set_activity(NonPeriodicActivity())
    assert receiver.start()
    tick = receiver.commands().get("tick")
    try:
        for n in range(1, N + 1):
            assert tick(n).wait(TIMEOUT), f"command {n} did not complete"
    finally:
        receiver.stop()
    assert receiver.executed == N
