"""Start-up and orderly tear-down of deployments of 1, 10, 100 and 1000 periodic components.

Each deployment is generated as XML into a temp dir and run as a real service would be:
``python -m deployer.cli.main run FILE`` in a subprocess whose ``NOTIFY_SOCKET`` is a datagram
socket bound here.  Start-up is measured from just before the process is spawned to the receipt of
``READY=1``; tear-down from sending SIGTERM to the process's exit.  The baselines are the bare
interpreter (``python -c pass``), then a process that only imports ``deployer`` and the layers the
CLI needs, so each difference is what the next step costs.

Bytecode: a pip-installed deployer has its ``.pyc`` files, but a development environment may set
``PYTHONDONTWRITEBYTECODE=1``, so every start there compiles all of the deployer's sources (about
80 ms more).  The main figures are an installed deployer's: the children run with bytecode caching
on, into a private ``PYTHONPYCACHEPREFIX`` warmed by one run first (so the shared source tree gets no
``.pyc`` files).  For information, start-up is also measured without the project's bytecode
(everything else still cached), which is what each start in such a development environment costs.

The component type is a trivial one defined in a ``.py`` file the XML Imports.  All components
have the same period, so the core's rate groups step them from one shared timer thread (not one
thread per component).  Reference (C++ OCL deployer on this kind of machine, not measured here):
about 38 ms for 1 component and 95 ms for 100 (0.6 ms per extra component).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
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

#: the project's packages: their bytecode is what the no-bytecode figures leave out
PROJECT_PACKAGES = ("deployer", "components")
_BYTECODE_VARIABLES = ("PYTHONDONTWRITEBYTECODE", "PYTHONPYCACHEPREFIX")

Env = dict[str, str]


def _cached_env(folder: Path) -> Env:
    """Bytecode caching on, as for an installed deployer, into a prefix private to this run."""
    env = {k: v for k, v in os.environ.items() if k not in _BYTECODE_VARIABLES}
    env["PYTHONPYCACHEPREFIX"] = str(folder / "pycache")
    return env


def _without_project_bytecode(folder: Path, cached: Env) -> Env:
    """A copy of the warmed prefix minus the project's (and the component file's) bytecode, read-only:
    each start compiles those sources again, as with PYTHONDONTWRITEBYTECODE=1 in a source tree."""
    warmed = Path(cached["PYTHONPYCACHEPREFIX"])
    prefix = folder / "pycache-no-project"
    shutil.copytree(warmed, prefix)
    sources = [folder]
    for name in PROJECT_PACKAGES:
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.origin is not None:
            sources.append(Path(spec.origin).resolve().parent)
    for source in sources:
        shutil.rmtree(prefix / source.resolve().relative_to(source.anchor), ignore_errors=True)
    return dict(cached, PYTHONPYCACHEPREFIX=str(prefix), PYTHONDONTWRITEBYTECODE="1")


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


def _python(folder: Path, env: Env, code: str) -> float:
    """Seconds for a process running ``python -c code``, from spawn to exit."""
    start = time.monotonic()
    subprocess.run([sys.executable, "-c", code], cwd=folder, env=env, check=True)
    return time.monotonic() - start


def _interleaved(probes: dict[str, Callable[[], float]], rounds: int) -> dict[str, float]:
    """Median of each probe over rounds that run every probe once in turn, so that a busy spell on
    the shared cores hits all of them alike instead of one figure."""
    times: dict[str, list[float]] = {name: [] for name in probes}
    for _ in range(rounds):
        for name, probe in probes.items():
            times[name].append(probe())
    return {name: statistics.median(values) for name, values in times.items()}


def _life(folder: Path, path: Path, base_env: Env) -> tuple[float, float]:
    """(spawn -> READY=1, SIGTERM -> exit) in seconds, for one run of the deployment."""
    sock_path = folder / f"notify-{os.getpid()}.sock"
    if sock_path.exists():
        sock_path.unlink()
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock.bind(str(sock_path))
    sock.settimeout(_TIMEOUT)
    env = dict(base_env, NOTIFY_SOCKET=str(sock_path), ORO_LOGLEVEL="3")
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
    layer_imports = "import deployer.cli.main, deployer.deployment, deployer.service.runner"
    with tempfile.TemporaryDirectory(prefix="rtt-bench-") as tmp:
        folder = Path(tmp)
        (folder / "bench_ticks.py").write_text(COMPONENT)
        files = {n: _write_deployment(folder, n) for n in sizes}
        cached = _cached_env(folder)
        _life(folder, files[1], cached)  # warm the file system caches and write the .pyc files
        compiling = _without_project_bytecode(folder, cached)
        one: dict[str, Callable[[], float]] = {
            "interpreter": lambda: _python(folder, cached, "pass"),
            "imports": lambda: _python(folder, cached, "import deployer"),
            "layers": lambda: _python(folder, cached, layer_imports),
            "start": lambda: _life(folder, files[1], cached)[0],
            "layers compiling": lambda: _python(folder, compiling, layer_imports),
            "start compiling": lambda: _life(folder, files[1], compiling)[0],
        }
        t = _interleaved(one, repeats + 2)
        interpreter, imports, layers = t["interpreter"], t["imports"], t["layers"]
        layers_compiling, start_compiling = t["layers compiling"], t["start compiling"]
        starts: dict[int, float] = {1: t["start"]}
        stops: dict[int, float] = {}
        for n in sizes:
            lives = [_life(folder, files[n], cached) for _ in range(repeats)]
            if n != 1:  # 1 was measured beside its baselines
                starts[n] = statistics.median(up for up, _ in lives)
            stops[n] = statistics.median(down for _, down in lives)

    ms = 1e3
    header("deployer: start-up (spawn -> READY=1) and tear-down (SIGTERM -> exit), periodic components")
    print("   (children use cached bytecode, as an installed deployer does)")
    row("interpreter start-up: python -c pass", interpreter * ms, None, "ms", "", "")
    row("process that only imports deployer", imports * ms, interpreter * ms, "ms", "python -c pass")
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

    header("deployer: for information, without the project's bytecode (PYTHONDONTWRITEBYTECODE=1 tree)")
    row(
        "imports of the CLI, deployment, service", layers_compiling * ms, layers * ms, "ms", "cached bytecode"
    )
    row("start-up, 1 component", start_compiling * ms, starts[1] * ms, "ms", "cached bytecode")


if __name__ == "__main__":
    run(quick="--quick" in sys.argv)
