"""The run loop's inbox: events from signal handlers and other threads, and a wake-up for select.

Signal handlers may only do tiny, non-blocking things; other threads (a supervisor, a state
listener in an engine thread) must never wait on the main thread.  Both just :meth:`post` an
event: a deque append plus one byte on a non-blocking self-pipe that wakes :meth:`wait`.  No lock
is taken, so posting from a signal handler that interrupted the loop itself cannot deadlock.
"""

from __future__ import annotations

import contextlib
import os
import select
from collections import deque
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Event:
    """``kind`` is one of ``signal``, ``shutdown-request``, ``state``; ``args`` depend on it."""

    kind: str
    args: tuple[object, ...] = field(default=())


class Inbox:
    def __init__(self) -> None:
        self._events: deque[Event] = deque()
        self._rfd, self._wfd = os.pipe2(os.O_NONBLOCK | os.O_CLOEXEC)
        self._closed = False

    def post(self, kind: str, *args: object) -> None:
        if self._closed:
            return  # a late listener: its fd number may already belong to another file
        self._events.append(Event(kind, args))
        # a full pipe means a wake-up is already pending (an OSError: we are closing)
        with contextlib.suppress(OSError):
            os.write(self._wfd, b"\0")

    def wait(self, timeout: float | None) -> list[Event]:
        """Events posted so far; waits up to ``timeout`` seconds for the first one."""
        if not self._events:
            with contextlib.suppress(OSError, ValueError):
                select.select([self._rfd], [], [], None if timeout is None else max(0.0, timeout))
        try:
            while os.read(self._rfd, 4096):
                pass
        except (BlockingIOError, OSError):
            pass
        out: list[Event] = []
        while self._events:
            out.append(self._events.popleft())
        return out

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        for fd in (self._rfd, self._wfd):
            with contextlib.suppress(OSError):
                os.close(fd)
