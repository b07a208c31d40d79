"""Watchdog gating: ping systemd only while the deployment is healthy.

A watchdog that is fed by a timer proves only that the timer runs.  Here each ping is preceded
by a health check of the deployment (no component in FatalError, the supervisor content, ...), so
a deployment that broke stops pinging and systemd restarts it after ``WatchdogSec=``.  Pings go
out at half the timeout, the rate ``sd_watchdog_enabled(3)`` recommends.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from deployer.core.logger import get_logger
from deployer.service.sd_notify import Notifier

_log = get_logger("Watchdog")
RECHECK_UNHEALTHY = 0.5  # seconds


@dataclass(frozen=True)
class HealthReport:
    """What a health check answers; structurally the same as the deployment's ``Health``."""

    ok: bool
    reason: str = ""


class WatchdogGate:
    """Decides, at each :meth:`tick`, whether a ``WATCHDOG=1`` is due and deserved."""

    def __init__(
        self,
        notifier: Notifier,
        timeout: float | None,
        health: Callable[[], HealthReport],
    ) -> None:
        self.notifier = notifier
        self.interval = timeout / 2 if timeout else None
        self._health = health
        self._next: float | None = None
        self.withheld_reason: str | None = None
        self.pings = 0

    @property
    def enabled(self) -> bool:
        return self.interval is not None

    def next_due(self, now: float) -> float | None:
        if self.interval is None:
            return None
        return now if self._next is None else self._next

    def tick(self, now: float) -> bool:
        """Ping if one is due and the deployment is healthy; True when a ping was sent."""
        due = self.next_due(now)
        if due is None or now < due:
            return False
        assert self.interval is not None
        report = self._health()
        if not report.ok:
            # look again soon: recovery should resume the pings before systemd gives up
            self._next = now + min(self.interval, RECHECK_UNHEALTHY)
            if self.withheld_reason != report.reason:
                _log.error(
                    "deployment unhealthy: %s; no longer feeding the systemd watchdog", report.reason or "?"
                )
                self.withheld_reason = report.reason
            return False
        if self.withheld_reason is not None:
            _log.warning("deployment healthy again; feeding the systemd watchdog")
            self.withheld_reason = None
        self._next = now + self.interval
        self.pings += 1
        self.notifier.watchdog()
        return True
