"""Small components for the deployment tests; deployment files Import this file by path."""

from __future__ import annotations

import threading

from deployer import TaskContext
from deployer.interface import (
    InputPort,
    OutputPort,
    Property,
    ReadBufferPort,
    ReadDataPort,
    WriteBufferPort,
)

#: every component that ran a hook, in order: ("Name", "hook"); tests clear it
EVENTS: list[tuple[str, str]] = []


class _Recording(TaskContext):
    def configure_hook(self) -> bool:
        EVENTS.append((self.name, "configure"))
        return True

    def start_hook(self) -> bool:
        EVENTS.append((self.name, "start"))
        return True

    def stop_hook(self) -> None:
        EVENTS.append((self.name, "stop"))

    def cleanup_hook(self) -> None:
        EVENTS.append((self.name, "cleanup"))


class Sensor(_Recording):
    """Writes its cycle count on ``out`` each step."""

    out = OutputPort(float)
    gain = Property(1.0, "Scale of the output.")
    label = Property("sensor", "A name.")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.cycles = 0

    def update_hook(self) -> None:
        self.cycles += 1
        self.out.write(self.cycles * self.gain)


class Sink(_Recording):
    """Reads ``inp``."""

    inp = InputPort(float)
    limit = Property(10.0, "A limit.")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.last: float | None = None

    def update_hook(self) -> None:
        status, value = self.inp.read()
        if status:
            self.last = value


class IntSink(_Recording):
    """An input port of another type than Sensor's output."""

    inp = InputPort(int)


class BufferWriter(_Recording):
    """RTT 1.x buffer ports, connected by connection name."""

    outbuf = WriteBufferPort(float, size=4)


class BufferReader(_Recording):
    inbuf = ReadBufferPort(float)


class Refuses(_Recording):
    """configure_hook returns False."""

    def configure_hook(self) -> bool:
        EVENTS.append((self.name, "configure"))
        return False


class RefusesSaying(_Recording):
    """configure_hook logs why, then returns False."""

    def configure_hook(self) -> bool:
        self.log.error("the gripper is not calibrated")
        return False


class DataReader(_Recording):
    """An RTT 1.x data port that reads floats."""

    inp = ReadDataPort(float)


class Raises(_Recording):
    """configure_hook raises."""

    def configure_hook(self) -> bool:
        EVENTS.append((self.name, "configure"))
        raise RuntimeError("the hardware is not there")


class Fragile(_Recording):
    """Goes to FatalError or RunTimeError when its flags say so (from update_hook)."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.fail_fatal = False
        self.fail_error = False
        self.steps = 0

    def update_hook(self) -> None:
        self.steps += 1
        if self.fail_fatal:
            self.fail_fatal = False
            raise RuntimeError("sensor cable unplugged")
        if self.fail_error:
            self.fail_error = False
            self.error()


class OutListener(_Recording):
    """Has an input port named like Sensor's output, for AutoConnect."""

    out = InputPort(float)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.last: float | None = None

    def update_hook(self) -> None:
        status, value = self.out.read()
        if status:
            self.last = value


class Stuck(_Recording):
    """stop_hook blocks until ``release`` is set: a hook that does not return."""

    release = threading.Event()

    def stop_hook(self) -> None:
        EVENTS.append((self.name, "stop"))
        Stuck.release.wait(30.0)
