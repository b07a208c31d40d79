"""Activity specs -> core activity objects.

The deployer is the only place that turns the XML ``Activity`` kinds into objects, so the
``set*Activity`` operations and the deployment file build exactly the same thing.
"""

from __future__ import annotations

import threading

from deployer.core.activity import Activity, NonPeriodicActivity, SlaveActivity
from deployer.core.clock import Clock
from deployer.core.periodic import PeriodicActivity
from deployer.deployment.model import ActivityKind, ActivitySpec
from deployer.errors import ConfigError


class SequentialActivity(SlaveActivity):
    """OCL 2's SequentialActivity: a trigger runs one step at once, in the triggering thread.

    A trigger that arrives while a step is running (from the step itself, or from another
    thread) is remembered and runs right after, so no wake-up is lost and steps never overlap.
    """

    def __init__(self) -> None:
        super().__init__(None)
        self._step_lock = threading.Lock()
        self._again = False

    def trigger(self) -> bool:
        if not self._running:
            return False
        self._again = True
        while self._again:
            if not self._step_lock.acquire(blocking=False):
                return True  # the thread holding the lock will run the step we asked for
            try:
                self._again = False
                self.execute()
            finally:
                self._step_lock.release()
        return True


def build_activity(
    spec: ActivitySpec, *, clock: Clock | None = None, master: Activity | None = None
) -> Activity:
    """A new, unattached activity as ``spec`` describes; ``master`` is the SlaveActivity's master."""
    kind = spec.kind
    if kind is ActivityKind.PERIODIC or (kind is ActivityKind.ACTIVITY and spec.period > 0):
        return PeriodicActivity(
            spec.priority, spec.period, scheduler=spec.scheduler, cpu_affinity=spec.cpu_affinity, clock=clock
        )
    if kind in (ActivityKind.NON_PERIODIC, ActivityKind.ACTIVITY):
        return NonPeriodicActivity(spec.priority, scheduler=spec.scheduler, cpu_affinity=spec.cpu_affinity)
    if kind is ActivityKind.SLAVE:
        if spec.master is not None and master is None:
            raise ConfigError(
                f"the Master '{spec.master}' of a SlaveActivity has no activity",
                location=spec.location,
                hint="give the master an activity first",
            )
        return SlaveActivity(master, period=0.0 if master is not None else spec.period)
    if kind is ActivityKind.SEQUENTIAL:
        return SequentialActivity()
    raise ConfigError(f"{kind.value} is not supported yet", location=spec.location)
