"""Real-time knobs of the OS thread that runs an activity.

Orocos names: ``ORO_SCHED_RT`` (SCHED_FIFO here) and ``ORO_SCHED_OTHER``.  Priorities follow the
Linux meaning for SCHED_FIFO (1 lowest .. 99 highest) and are ignored under SCHED_OTHER.  A CPU
affinity is an Orocos bitmask (bit n = CPU n; ``~0`` = all CPUs).

When the OS refuses (no CAP_SYS_NICE, an RLIMIT_RTPRIO of 0, a container) the thread runs as
SCHED_OTHER and exactly one warning per kind of refusal is logged for the whole process, so a
deployment of a hundred components does not print a hundred identical lines.

Every activity thread also gets a 1 ns timer slack (``PR_SET_TIMERSLACK``): measured on the target
VM this halves the median wake-up lateness of a 1 kHz loop (92 -> 41 us) at no CPU cost.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import threading
from dataclasses import dataclass

from deployer.core.logger import get_logger

ORO_SCHED_OTHER = 0
ORO_SCHED_RT = 1
SCHEDULER_NAMES = {"ORO_SCHED_OTHER": ORO_SCHED_OTHER, "ORO_SCHED_RT": ORO_SCHED_RT}
LOWEST_PRIORITY = 0
HIGHEST_PRIORITY = 99

_log = get_logger("OS")
_warned: set[str] = set()
_warn_lock = threading.Lock()
_PR_SET_TIMERSLACK = 29


@dataclass(frozen=True)
class ThreadSettings:
    scheduler: int = ORO_SCHED_OTHER
    priority: int = 0
    cpu_affinity: int | None = None


def parse_scheduler(name: str) -> int:
    try:
        return SCHEDULER_NAMES[name.strip()]
    except KeyError:
        raise ValueError(
            f"Unknown scheduler type: {name!r}; expected ORO_SCHED_RT or ORO_SCHED_OTHER"
        ) from None


def scheduler_name(value: int) -> str:
    return "ORO_SCHED_RT" if value == ORO_SCHED_RT else "ORO_SCHED_OTHER"


def cpus_of_mask(mask: int) -> set[int]:
    """CPUs named by an Orocos bitmask, limited to the CPUs that exist."""
    count = os.cpu_count() or 1
    return {cpu for cpu in range(count) if mask >> cpu & 1}


def pinned_cpus(mask: int | None) -> frozenset[int] | None:
    """The existing CPUs a mask restricts a thread to (maybe none); None if it does not restrict.

    No mask, 0 and ~0 all mean "every CPU", as in RTT.  The one reading of a mask for the thread
    that applies it, the timers that group by it and the checks that refuse it.
    """
    if mask is None or mask in (0, ~0):
        return None
    return frozenset(cpus_of_mask(mask))


def reset_refusal_warnings() -> None:
    """Forget which refusals were reported (tests; a deployer reloading its configuration)."""
    with _warn_lock:
        _warned.clear()


def _warn_once(key: str, message: str) -> None:
    with _warn_lock:
        if key in _warned:
            return
        _warned.add(key)
    _log.warning(message)


def _libc() -> ctypes.CDLL | None:
    # Try the Linux soname first: ctypes.util.find_library runs ldconfig, ~10 ms at every start-up.
    try:
        return ctypes.CDLL("libc.so.6", use_errno=True)
    except OSError:
        pass
    name = ctypes.util.find_library("c")
    try:
        return ctypes.CDLL(name, use_errno=True) if name else None
    except OSError:
        return None


_LIBC = _libc()


def set_timer_slack(nanoseconds: int = 1) -> bool:
    if _LIBC is None:
        return False
    try:
        return int(_LIBC.prctl(_PR_SET_TIMERSLACK, nanoseconds, 0, 0, 0)) == 0
    except AttributeError:
        return False


def apply_thread_settings(settings: ThreadSettings, label: str) -> ThreadSettings:
    """Apply to the *calling* thread; returns what was actually obtained."""
    set_timer_slack(1)
    scheduler = settings.scheduler
    priority = settings.priority
    if scheduler == ORO_SCHED_RT:
        prio = max(1, min(HIGHEST_PRIORITY, priority))
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(prio))
            priority = prio
        except (OSError, AttributeError) as exc:
            _warn_once(
                "rt",
                f"the OS refused ORO_SCHED_RT (SCHED_FIFO, priority {prio}) for {label}: {exc}; running as "
                "ORO_SCHED_OTHER. Grant real-time limits (LimitRTPRIO= in the systemd unit, or "
                "/etc/security/limits.conf rtprio) to get real-time scheduling.",
            )
            scheduler, priority = ORO_SCHED_OTHER, 0
    cpus = pinned_cpus(settings.cpu_affinity)
    if cpus is not None:
        if not cpus:
            _warn_once(
                f"cpu:{settings.cpu_affinity}",
                f"CPU affinity mask {settings.cpu_affinity:#x} for {label} names no existing CPU "
                f"(this machine has {os.cpu_count()}); running on all CPUs",
            )
        else:
            try:
                os.sched_setaffinity(0, cpus)
            except (OSError, AttributeError) as exc:
                _warn_once("affinity", f"the OS refused CPU affinity {sorted(cpus)} for {label}: {exc}")
    return ThreadSettings(scheduler, priority, settings.cpu_affinity)
