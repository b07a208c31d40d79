"""Start-up and orderly tear-down of deployments of 1, 10, 100 and 1000 periodic components.

Each deployment is generated as XML into a temp dir and run as a real service would be:
``python -m deployer.cli.main run FILE`` in a subprocess whose ``NOTIFY_SOCKET`` is a datagram
socket bound here.  Start-up is measured from just before the process is spawned to the receipt of
``READY=1``; tear-down from sending SIGTERM to the process's exit.  The baseline for start-up is a
process that only imports ``deployer`` (interpreter + package start-up), so the difference is
what the deployment itself costs.

The component type is a trivial one defined in a ``.py`` file the XML Imports.  All components
have the same period, so the core's rate groups step them from one shared timer thread (not one
thread per component).  Reference (C++ OCL deployer on this kind of machine, not measured here):
about 38 ms for 1 component and 95 ms for 100 (0.6 ms per extra component).
"""

from __future__ import annotations

import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks._report import header, row

COMPONENT = '''
from deployer import TaskContext


class Tick(TaskContext):
    """Does nothing at 1 Hz."""

    def update_hook(self) -> None:
        pass
'''

COMPONENT_XML = """  <struct name="Tick{i}" type="Tick">
    <struct name="Activity" type="PeriodicActivity">
      <simple name="Period" type="double"><value>1.0</value></simple>
      <simple name="Priority" type="short"><value>0</value></simple>
      <simple name="Scheduler" type="string"><value>ORO_SCHED_OTHER</value></simple>
    </struct>
    <simple name="AutoConf" type="boolean"><value>1</value></simple>
    <simple name="AutoStart" type="boolean"><value>1</value></simple>
  </struct>
"""

#: Used only if the CLI is not importable: the same life (kick-start, READY=1, SIGTERM, shutdown).
FALLBACK_RUNNER = """
import os, signal, socket, sys, threading
from deployer.deployment import DeploymentComponent
dc = DeploymentComponent()
if not dc.kick_start(sys.argv[1]):
    sys.exit(1)
stop = threading.Event()
signal.signal(signal.SIGTERM, lambda *a: stop.set())
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.sendto(b"READY=1", os.environ["NOTIFY_SOCKET"])
stop.wait()
sys.exit(0 if dc.shutdown(10.0) else 1)
"""

_TIMEOUT = 120.0


def _write_deployment(folder: Path, count: int) -> Path:
    body = "".join(COMPONENT_XML.format(i=i) for i in range(count))
    path = folder / f"ticks-{count}.xml"
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
        '  <simple name="Import" type="string"><value>bench_ticks.py</value></simple>\n'
        f"{body}</properties>\n"
    )
    return path


def _command(path: Path) -> list[str]:
    try:
        import deployer.cli.main  # noqa: F401
    except ImportError:
        return [sys.executable, "-c", FALLBACK_RUNNER, str(path)]
    return [sys.executable, "-m", "deployer.cli.main", "run", str(path)]


def _import_only(folder: Path, modules: str = "deployer") -> float:
    start = time.monotonic()
    subprocess.run([sys.executable, "-c", f"import {modules}"], cwd=folder, check=True)
    return time.monotonic() - start


def _life(folder: Path, path: Path) -> tuple[float, float]:
    """(spawn -> READY=1, SIGTERM -> exit) in seconds, for one run of the deployment."""
    sock_path = folder / f"notify-{os.getpid()}.sock"
    if sock_path.exists():
        sock_path.unlink()
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock.bind(str(sock_path))
    sock.settimeout(_TIMEOUT)
    env = dict(os.environ, NOTIFY_SOCKET=str(sock_path), ORO_LOGLEVEL="3")
    try:
        start = time.monotonic()
        proc = subprocess.Popen(
            _command(path), cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        try:
            ready = None
            while ready is None:
                try:
                    data = sock.recv(4096)
                except TimeoutError:
                    raise RuntimeError(f"no READY=1 from {path.name} within {_TIMEOUT:g} s") from None
                if b"READY=1" in data.split(b"\n"):
                    ready = time.monotonic()
            term = time.monotonic()
            proc.send_signal(signal.SIGTERM)
            code = proc.wait(_TIMEOUT)
            end = time.monotonic()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        if code != 0:
            errors = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
            raise RuntimeError(f"{path.name} exited with {code}: {errors[-500:]}")
        return ready - start, end - term
    finally:
        sock.close()
        if sock_path.exists():
            sock_path.unlink()


def run(quick: bool = False) -> None:
    sizes = (1, 10, 100) if quick else (1, 10, 100, 1000)
    repeats = 1 if quick else 3
    with tempfile.TemporaryDirectory(prefix="rtt-bench-") as tmp:
        folder = Path(tmp)
        (folder / "bench_ticks.py").write_text(COMPONENT)
        files = {n: _write_deployment(folder, n) for n in sizes}
        _life(folder, files[1])  # warm the file system caches and the .pyc files
        imports = statistics.median(_import_only(folder) for _ in range(repeats + 2))
        layers = statistics.median(
            _import_only(folder, "deployer.cli.main, deployer.deployment, deployer.service.runner")
            for _ in range(repeats + 2)
        )
        starts: dict[int, float] = {}
        stops: dict[int, float] = {}
        for n in sizes:
            lives = [_life(folder, files[n]) for _ in range(repeats)]
            starts[n] = statistics.median(t for t, _ in lives)
            stops[n] = statistics.median(t for _, t in lives)

    ms = 1e3
    header("deployer: start-up (spawn -> READY=1) and tear-down (SIGTERM -> exit), periodic components")
    row("process that only imports deployer", imports * ms, None, "ms", "", "")
    row(
        "process that imports the CLI, deployment, service",
        layers * ms,
        imports * ms,
        "ms",
        "import deployer",
    )
    row("start-up, 1 component", starts[1] * ms, layers * ms, "ms", "imports of the layers", "OCL C++ ~38 ms")
    targets = {10: "", 100: "<= +200 ms over 1; OCL C++ ~95 ms", 1000: "<= +2000 ms over 1"}
    for n in sizes[1:]:
        row(
            f"start-up, {n} components",
            starts[n] * ms,
            starts[1] * ms,
            "ms",
            "1 component",
            targets.get(n, ""),
        )
    for n in sizes[1:]:
        row(
            f"  added by {n - 1} more components",
            (starts[n] - starts[1]) * ms,
            None,
            "ms",
            "",
            targets.get(n, "").split(";")[0],
        )
    per100 = (starts[100] - starts[1]) / 99
    for n in sizes[1:]:
        per = (starts[n] - starts[1]) / (n - 1)
        row(
            f"  start-up per extra component ({n})",
            per * ms,
            per100 * ms,
            "ms",
            "per extra at 100",
            "linear: ratio ~1; OCL C++ ~0.6 ms",
        )
    row("tear-down, 1 component", stops[1] * ms, None, "ms", "", "")
    for n in sizes[1:]:
        row(f"tear-down, {n} components", stops[n] * ms, stops[1] * ms, "ms", "1 component", "")
    print("   (all components share one timer thread: same period, priority and scheduler)")


if __name__ == "__main__":
    run(quick="--quick" in sys.argv)
