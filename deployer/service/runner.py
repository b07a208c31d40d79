"""The service run loop: kick-start, tell systemd, wait for signals, shut down in order, in time.

Life of a ``deployer run``::

    kick-start each file in order      STATUS=Starting ...   (a failure stops here: exit 1)
    READY=1, STATUS=<status line>
    loop: signals, supervisor requests, --duration, STATUS refresh, gated WATCHDOG=1
          SIGHUP -> RELOADING=1 + MONOTONIC_USEC, reload(), READY=1
    STOPPING=1, ordered shutdown in a helper thread, bounded by the shutdown timeout

Everything that arrives asynchronously (signals, supervisor requests from engine threads, state
changes) is posted to an :class:`Inbox` and handled here, in the main thread; nothing else in the
process ever waits for this loop.  The shutdown runs in its own thread so that a component whose
``stop_hook`` never returns cannot hold the process hostage: after the timeout the loop names the
place it is stuck in and gives up (``hung`` tells the caller to exit without joining threads).
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from deployer.core.logger import get_logger
from deployer.errors import ConfigError
from deployer.service.inbox import Event, Inbox
from deployer.service.sd_notify import Notifier, watchdog_interval
from deployer.service.signals import SignalEvents
from deployer.service.watchdog import HealthReport, WatchdogGate

_log = get_logger("Service")

EXIT_OK = 0
EXIT_FAILURE = 1
#: Extra time granted to the shutdown thread beyond the deployment's own timeout.
SHUTDOWN_GRACE = 1.0


class HealthLike(Protocol):
    @property
    def ok(self) -> bool: ...

    @property
    def reason(self) -> str: ...


class Deployment(Protocol):
    """What the run loop needs of a DeploymentComponent."""

    errors: list[ConfigError]

    def kick_start(self, path: str) -> bool: ...

    def shutdown(self, timeout: float = ...) -> bool: ...

    def reload(self) -> bool: ...

    def status_line(self) -> str: ...

    def health(self) -> Any: ...

    def component_names(self) -> list[str]: ...


@dataclass
class RunSettings:
    #: Stop on our own after this many seconds (None: run until a signal).
    duration: float | None = None
    #: Bound for the ordered shutdown before the process gives up naming what hung.
    shutdown_timeout: float = 10.0
    #: How often the loop wakes at most to refresh STATUS= and check health.
    poll_interval: float = 0.5


ErrorReporter = Callable[[Sequence[ConfigError]], None]


def _log_errors(errors: Sequence[ConfigError]) -> None:
    for error in errors:
        _log.error("%s", error.render())


class Runner:
    """One deployment's life as a service.  Call :meth:`run` from the main thread."""

    def __init__(
        self,
        deployment: Deployment,
        *,
        settings: RunSettings | None = None,
        notifier: Notifier | None = None,
        environ: Mapping[str, str] | None = None,
        report_errors: ErrorReporter = _log_errors,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.deployment = deployment
        self.settings = settings or RunSettings()
        self.notifier = notifier or Notifier(environ=environ)
        self.inbox = Inbox()
        self.report_errors = report_errors
        self.clock = clock
        self.watchdog = WatchdogGate(self.notifier, watchdog_interval(environ), self._health)
        #: Set when the shutdown did not finish in time: the caller must exit without joining threads.
        self.hung = False
        self.stop_reason = ""
        self._status = ""
        self._listening: set[int] = set()
        self._attach_supervisor()

    # -- wiring --------------------------------------------------------------------------
    def _attach_supervisor(self) -> None:
        supervisor = getattr(self.deployment, "supervisor", None)
        if supervisor is not None:
            supervisor.on_shutdown_request = self._shutdown_requested

    def _shutdown_requested(self, exit_code: int, reason: str) -> None:
        self.inbox.post("shutdown-request", exit_code, reason)

    def _on_state_change(self, task: object, old: object, new: object) -> None:
        self.inbox.post("state")

    def _listen_to_components(self) -> None:
        """Have state changes wake the loop, so STATUS= and the watchdog react at once."""
        find = getattr(self.deployment, "get_component", None) or getattr(self.deployment, "get_peer", None)
        if find is None:
            return
        for name in self.deployment.component_names():
            try:
                component = find(name)
            except Exception:  # a name that went away; polling still covers it
                continue
            if component is None or id(component) in self._listening:
                continue
            add = getattr(component, "add_state_listener", None)
            if add is not None:
                add(self._on_state_change)
                self._listening.add(id(component))

    def _health(self) -> HealthReport:
        try:
            report = self.deployment.health()
            return HealthReport(bool(report.ok), str(report.reason))
        except Exception as exc:  # a broken health check is unhealthy, and a bug worth a traceback
            _log.exception("the deployment health check raised")
            return HealthReport(False, f"health check raised {type(exc).__name__}: {exc}")

    def _status_line(self) -> str:
        try:
            return self.deployment.status_line()
        except Exception:
            _log.exception("status_line() raised")
            return "status unknown"

    def _status_text(self) -> str:
        line = self._status_line()
        if self.watchdog.withheld_reason:
            line = f"{line} | unhealthy: {self.watchdog.withheld_reason}"
        return line

    def _refresh_status(self) -> None:
        if not self.notifier.enabled:
            return
        line = self._status_text()
        if line != self._status:
            self._status = line
            self.notifier.status(line)

    # -- phases ----------------------------------------------------------------------------
    def start(self, files: Sequence[str]) -> bool:
        """Kick-start each file in order; stop at the first failure or at a stop signal."""
        for path in files:
            self.notifier.status(f"Starting {Path(path).name}")
            ok = self.deployment.kick_start(path)
            if not ok:
                errors = list(self.deployment.errors)
                if not errors:
                    errors = [ConfigError(f"could not deploy {path}; see the log for details")]
                self.report_errors(errors)
                self.stop_reason = f"failed to deploy {path}"
                return False
            pending = self.inbox.wait(0)
            stops = [e for e in pending if self._is_stop(e)]
            for event in pending:
                if not self._is_stop(event):
                    self.inbox.post(event.kind, *event.args)  # handled once we run
            if stops:
                self.stop_reason = "stop requested during start-up"
                _log.warning("%s; not deploying the remaining files", self.stop_reason)
                return True
        self._listen_to_components()
        return True

    @staticmethod
    def _is_stop(event: Event) -> bool:
        return event.kind == "signal" and event.args[0] in (signal.SIGINT, signal.SIGTERM)

    def serve(self) -> int:
        """Run until a stop signal, the duration, or a supervisor request; return the exit code."""
        settings = self.settings
        now = self.clock()
        end = now + settings.duration if settings.duration is not None else None
        self._status = self._status_text()
        self.notifier.ready(status=self._status)
        self.watchdog.tick(now)
        while True:
            now = self.clock()
            wake = now + settings.poll_interval
            due = self.watchdog.next_due(now)
            if due is not None:
                wake = min(wake, due)
            if end is not None:
                if now >= end:
                    self.stop_reason = f"ran for {settings.duration:g} s"
                    return EXIT_OK
                wake = min(wake, end)
            for event in self.inbox.wait(wake - now):
                code = self._handle(event)
                if code is not None:
                    return code
            now = self.clock()
            self.watchdog.tick(now)
            self._refresh_status()

    def _handle(self, event: Event) -> int | None:
        if event.kind == "signal":
            signum = int(event.args[0])  # type: ignore[call-overload]
            if signum == signal.SIGHUP:
                self.reload()
                return None
            self.stop_reason = f"received {signal.Signals(signum).name}"
            _log.info("%s: shutting down", self.stop_reason)
            return EXIT_OK
        if event.kind == "shutdown-request":
            code, reason = event.args
            self.stop_reason = f"supervisor: {reason}"
            # the supervisor logged the reason as critical already; this only marks the shutdown
            _log.info("shutting down at the supervisor's request (exit code %s)", code)
            return int(code) if isinstance(code, int) and code != 0 else EXIT_FAILURE
        if event.kind == "state":
            self._refresh_status()  # at once: a shutdown request may follow in the same batch
        return None

    def reload(self) -> bool:
        """SIGHUP: re-read the components' property files, telling systemd around it."""
        self.notifier.reloading()
        _log.info("reloading property files")
        try:
            ok = self.deployment.reload()
        except Exception:
            _log.exception("reload() raised; the deployment keeps running with its current values")
            ok = False
        if not ok:
            errors = list(self.deployment.errors)
            if errors:
                self.report_errors(errors)
            _log.error("reload failed; the deployment keeps running with its current values")
        status = self._status_line() + ("" if ok else " | last reload failed")
        self._status = status
        self.notifier.ready(status=status)
        return ok

    def stop(self) -> int:
        """Ordered shutdown within the timeout; the exit code it adds (0 when it went well)."""
        timeout = self.settings.shutdown_timeout
        self.notifier.stopping(status=f"Stopping ({self.stop_reason})" if self.stop_reason else "Stopping")
        outcome: dict[str, bool] = {}

        def shut_down() -> None:
            try:
                outcome["ok"] = self.deployment.shutdown(timeout)
            except Exception:
                _log.exception("shutdown() raised")
                outcome["ok"] = False
            finally:
                self.inbox.post("shutdown-done")

        worker = threading.Thread(target=shut_down, name="shutdown", daemon=True)
        began = self.clock()
        worker.start()
        deadline = began + timeout + SHUTDOWN_GRACE
        while worker.is_alive():
            remaining = deadline - self.clock()
            if remaining <= 0:
                break
            for event in self.inbox.wait(min(remaining, self.settings.poll_interval)):
                if event.kind == "signal" and event.args[0] == signal.SIGTERM:
                    _log.warning("SIGTERM again: already shutting down (Ctrl-C twice forces the exit)")
            worker.join(0.01)
        if worker.is_alive():
            self.hung = True
            where = stuck_at(worker)
            states = self._status_line()
            self.report_errors(
                [
                    ConfigError(
                        f"shutdown did not finish within {timeout:g} s: stuck in {where}",
                        hint=f"component states: {states}; fix or bound that hook, or raise "
                        "--shutdown-timeout",
                    )
                ]
            )
            return EXIT_FAILURE
        if not outcome.get("ok", False):
            if self.clock() - began >= timeout:
                self.hung = True  # the deployment gave up waiting itself: a hook is still running
            errors = list(self.deployment.errors) or [
                ConfigError("the ordered shutdown reported a failure; see the log for details")
            ]
            self.report_errors(errors)
            return EXIT_FAILURE
        return EXIT_OK

    def run(self, files: Sequence[str], *, on_ready: Callable[[], None] | None = None) -> int:
        """The whole life: start, serve, stop.  Installs the signal handlers for its duration."""
        with SignalEvents(self.inbox):
            try:
                started = self.start(files)
                if started and not self.stop_reason:
                    if on_ready is not None:
                        on_ready()
                    code = self.serve()
                else:
                    code = EXIT_OK if started else EXIT_FAILURE
            finally:
                stop_code = self.stop()
        if not self.hung:
            self.inbox.close()
            self.notifier.close()
        return code if code != EXIT_OK else stop_code


def stuck_at(thread: threading.Thread) -> str:
    """The innermost frame of ``thread`` outside the standard library, as ``func (file:line)``."""
    frames = sys._current_frames()
    frame = frames.get(thread.ident) if thread.ident is not None else None
    innermost = frame
    stdlib = str(Path(threading.__file__).parent)
    while frame is not None:
        if not frame.f_code.co_filename.startswith(stdlib):
            break
        frame = frame.f_back
    chosen = frame or innermost
    if chosen is None:
        return "an unknown place"
    return f"{chosen.f_code.co_name} ({chosen.f_code.co_filename}:{chosen.f_lineno})"
