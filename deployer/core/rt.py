"""Process-wide settings that keep a Python process's periodic threads on time.

The deployer calls :func:`prepare_for_realtime` once every component is configured and before they
start, and :func:`leave_realtime` before it unloads or reconfigures them.

Why: the cyclic garbage collector stops every thread while it walks the heap.  A full collection of a
configured deployment (0.6 M objects measured here) takes about 31 ms: thirty missed cycles at 1 kHz.
``gc.freeze()`` moves every object alive now (components, their properties, the loaded modules) into
a permanent generation that collections skip, so those that still happen only walk what the running
system allocates, and a 1 kHz loop that allocates went from a 59 ms to a 0.3 ms p99 lateness.  The
collector stays enabled: cyclic garbage made while running is still reclaimed.

Two more knobs, off by default because they have costs:

* ``lock_memory``: ``mlockall(MCL_CURRENT | MCL_FUTURE)``, so no page fault ever waits for the disk.
  Needs ``CAP_IPC_LOCK`` or a large enough ``RLIMIT_MEMLOCK`` (systemd ``LimitMEMLOCK=``); refusal is
  logged once and the process goes on.
* ``switch_interval``: ``sys.setswitchinterval``.  A CPU-bound Python thread keeps the GIL for up to
  this long (default 5 ms) before a periodic thread can run; 0.5 ms bounds that delay at a small
  throughput cost for the CPU-bound thread.
"""

from __future__ import annotations

import ctypes
import gc
import sys
from dataclasses import dataclass

from deployer.core.logger import get_logger
from deployer.core.osrt import _LIBC, _warn_once

_log = get_logger("RealTime")
_MCL_CURRENT = 1
_MCL_FUTURE = 2


@dataclass(frozen=True)
class RealtimeReport:
    """What :func:`prepare_for_realtime` did."""

    frozen_objects: int
    collected: int
    memory_locked: bool
    switch_interval: float


def prepare_for_realtime(
    *,
    freeze_gc: bool = True,
    lock_memory: bool = False,
    switch_interval: float | None = None,
) -> RealtimeReport:
    """Collect once, freeze the survivors, optionally lock memory and shorten the GIL switch interval."""
    collected = 0
    if freeze_gc:
        collected = gc.collect()
        gc.freeze()
    locked = _lock_memory() if lock_memory else False
    if switch_interval is not None:
        if not switch_interval > 0:
            raise ValueError(f"switch_interval must be > 0 seconds, got {switch_interval}")
        sys.setswitchinterval(switch_interval)
    report = RealtimeReport(gc.get_freeze_count(), collected, locked, sys.getswitchinterval())
    _log.info(
        "prepared for real-time: %d objects frozen (%d collected first), memory %s, "
        "GIL switch interval %.2f ms",
        report.frozen_objects,
        report.collected,
        "locked" if locked else "not locked",
        report.switch_interval * 1e3,
    )
    return report


def leave_realtime() -> None:
    """Unfreeze, so that components unloaded from now on can be collected."""
    gc.unfreeze()


def _lock_memory() -> bool:
    if _LIBC is None:
        _warn_once("mlock", "can not lock memory: the C library was not found")
        return False
    try:
        result = int(_LIBC.mlockall(_MCL_CURRENT | _MCL_FUTURE))
    except AttributeError:
        result = -1
    if result != 0:
        errno = ctypes.get_errno()
        _warn_once(
            "mlock",
            f"the OS refused to lock memory (mlockall, errno {errno}); running unlocked. Raise the limit "
            "(LimitMEMLOCK=infinity in the systemd unit, or memlock in /etc/security/limits.conf).",
        )
        return False
    return True
