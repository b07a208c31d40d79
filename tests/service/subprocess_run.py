"""Run ``deployer`` as a real process, the way systemd would, and look at what it says."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.deployment_files import FOOTER, HEADER, flags, periodic, simple
from tests.service.notify_socket import NotifyListener

MISBEHAVING = Path(__file__).with_name("misbehaving.py")
REPO = Path(__file__).resolve().parents[2]


def component(
    name: str,
    type_name: str,
    *,
    props: dict[str, tuple[str, str]] | None = None,
    period: float = 0.01,
    extra: str = "",
) -> str:
    inline = ""
    if props:
        inline = (
            '<struct name="Properties" type="PropertyBag">'
            + "".join(simple(k, t, v) for k, (t, v) in props.items())
            + "</struct>"
        )
    return f'<struct name="{name}" type="{type_name}">{periodic(period)}{inline}{flags()}{extra}</struct>\n'


def deployment(path: Path, *components: str, imports: bool = True) -> Path:
    body = HEADER
    if imports:
        body += f'<simple name="Import" type="string"><value>{MISBEHAVING}</value></simple>\n'
    body += "".join(components) + FOOTER
    path.write_text(body)
    return path


class DeployerProcess:
    """``python -m deployer.cli.main ARGS`` with NOTIFY_SOCKET (and WATCHDOG_USEC) set."""

    def __init__(
        self,
        args: list[str],
        cwd: Path,
        listener: NotifyListener | None = None,
        *,
        watchdog_usec: int | None = None,
        extra_env: dict[str, str] | None = None,
        module: str = "deployer.cli.main",
    ) -> None:
        env = dict(os.environ)
        env.pop("JOURNAL_STREAM", None)
        env.pop("NOTIFY_SOCKET", None)
        env.pop("WATCHDOG_USEC", None)
        env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
        env["ORO_LOGLEVEL"] = "5"  # Info on the console: the tests read the shutdown order from it
        if listener is not None:
            env["NOTIFY_SOCKET"] = listener.address
        if watchdog_usec is not None:
            env["WATCHDOG_USEC"] = str(watchdog_usec)
        env.update(extra_env or {})
        self.started = time.monotonic()
        self.err: str | None = None
        self.proc = subprocess.Popen(
            [sys.executable, "-m", module, *args],
            cwd=cwd,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    def signal(self, signum: int = signal.SIGTERM) -> None:
        self.proc.send_signal(signum)

    def wait(self, timeout: float = 20.0) -> tuple[int, str, str]:
        try:
            out, err = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, err = self.proc.communicate()
            self.err = err
            raise AssertionError(f"deployer did not exit within {timeout} s; stderr:\n{err}") from None
        self.err = err
        return self.proc.returncode, out, err

    def __enter__(self) -> DeployerProcess:
        return self

    def __exit__(self, exc_type: object, exc: BaseException | None, tb: object) -> None:
        """Never leave the process behind; a failing test shows what the deployer said."""
        if self.err is None:
            if self.proc.poll() is None:
                self.proc.kill()
            _, self.err = self.proc.communicate(timeout=10)
        if exc is not None and self.err:
            exc.add_note(f"deployer stderr:\n{self.err}")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.communicate()
