"""The systemd notification protocol (``sd_notify(3)``), spoken over a stdlib socket.

A service manager that wants to hear from us puts a socket address in ``NOTIFY_SOCKET``: a
filesystem path, or an abstract-namespace name written with a leading ``@``.  Every message is one
``AF_UNIX`` datagram of newline-separated ``KEY=VALUE`` assignments (``READY=1``, ``STATUS=...``).

Outside systemd the variable is absent and every call is a cheap no-op, so the run loop does not
need two code paths.  A failing send (systemd restarted, socket gone) is logged once and never
stops the deployment: notification is a courtesy to the manager, not part of the control loop.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Mapping

from deployer.core.logger import get_logger

_log = get_logger("sd_notify")


def _address(raw: str) -> str | bytes:
    if raw.startswith("@"):
        return b"\0" + raw[1:].encode()  # abstract namespace: leading NUL, no file
    return raw


def monotonic_usec() -> int:
    """CLOCK_MONOTONIC in microseconds: what ``RELOADING=1`` pairs with ``MONOTONIC_USEC=``."""
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC) // 1000


def watchdog_interval(environ: Mapping[str, str] | None = None) -> float | None:
    """The watchdog timeout systemd expects pings against, in seconds, or None when it is off.

    Honours ``WATCHDOG_PID``: a watchdog meant for another process (our parent, say) is not ours.
    """
    env = os.environ if environ is None else environ
    raw = env.get("WATCHDOG_USEC", "").strip()
    if not raw:
        return None
    pid = env.get("WATCHDOG_PID", "").strip()
    if pid and pid != str(os.getpid()):
        return None
    try:
        usec = int(raw)
    except ValueError:
        _log.warning("ignoring WATCHDOG_USEC=%r: not a whole number of microseconds", raw)
        return None
    return usec / 1e6 if usec > 0 else None


class Notifier:
    """Sends state to the service manager named by ``NOTIFY_SOCKET`` (if any)."""

    def __init__(self, address: str | None = None, *, environ: Mapping[str, str] | None = None) -> None:
        env = os.environ if environ is None else environ
        raw = address if address is not None else env.get("NOTIFY_SOCKET", "")
        self.address: str | None = raw or None
        self._sock: socket.socket | None = None
        self._failed = False

    @property
    def enabled(self) -> bool:
        return self.address is not None

    def notify(self, *assignments: str, **fields: object) -> bool:
        """Send one datagram; ``notify("READY=1", STATUS="up")``.  True when it was delivered."""
        if self.address is None:
            return False
        lines = [*assignments, *(f"{key}={value}" for key, value in fields.items())]
        # A newline inside STATUS would start a bogus assignment: keep the message on one line.
        payload = "\n".join(line.replace("\n", " ") for line in lines).encode("utf-8", "replace")
        try:
            if self._sock is None:
                self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM | socket.SOCK_CLOEXEC)
            self._sock.sendto(payload, _address(self.address))
        except OSError as exc:
            if not self._failed:
                self._failed = True
                _log.warning("cannot notify the service manager at %s: %s", self.address, exc)
            return False
        if self._failed:
            self._failed = False
            _log.info("notifications to %s work again", self.address)
        return True

    # -- the messages the run loop sends -------------------------------------------------
    def ready(self, status: str | None = None) -> bool:
        return self.notify("READY=1", **({"STATUS": status} if status is not None else {}))

    def status(self, text: str) -> bool:
        return self.notify(STATUS=text)

    def reloading(self) -> bool:
        return self.notify("RELOADING=1", MONOTONIC_USEC=monotonic_usec())

    def stopping(self, status: str | None = None) -> bool:
        return self.notify("STOPPING=1", **({"STATUS": status} if status is not None else {}))

    def watchdog(self) -> bool:
        return self.notify("WATCHDOG=1")

    def close(self) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None
