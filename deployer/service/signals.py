"""Signals as events: SIGINT/SIGTERM ask for an ordered shutdown, SIGHUP for a reload.

The handlers only post to the run loop's :class:`~deployer.service.inbox.Inbox`; the loop does the
work in the main thread, between waits, where it may take locks and log.  One exception: a second
SIGINT means the user is done waiting for a shutdown that seems stuck, so the handler itself ends
the process at once (exit status 130, as a shell reports an interrupted program).
"""

from __future__ import annotations

import os
import signal
import threading
from types import FrameType, TracebackType
from typing import Any

from deployer.service.inbox import Inbox

FORCED_EXIT_STATUS = 128 + signal.SIGINT
HANDLED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class SignalEvents:
    """Context manager installing the handlers (main thread only) and restoring the old ones."""

    def __init__(self, inbox: Inbox) -> None:
        self.inbox = inbox
        self.interrupts = 0
        self._previous: dict[int, Any] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if signum == signal.SIGINT:
            self.interrupts += 1
            if self.interrupts >= 2:
                os.write(2, b"deployer: second interrupt: exiting now, without finishing the shutdown\n")
                os._exit(FORCED_EXIT_STATUS)
        self.inbox.post("signal", signum)

    def __enter__(self) -> SignalEvents:
        if threading.current_thread() is not threading.main_thread():
            return self  # signals can only be caught in the main thread; run without them
        for signum in HANDLED:
            self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        for signum, previous in self._previous.items():
            signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
        self._previous.clear()
