"""Helpers for interface tests: components driven by hand with a SlaveActivity."""

from __future__ import annotations

import pytest

from deployer.core.activity import SlaveActivity
from deployer.interface.task_context import TaskContext


def running(tc: TaskContext) -> SlaveActivity:
    """Give ``tc`` a slave activity and start it; the test steps it with ``act.execute()``."""
    act = SlaveActivity()
    assert tc.set_activity(act)
    assert tc.start()
    return act


@pytest.fixture
def make_running():
    started: list[TaskContext] = []

    def make(tc: TaskContext) -> SlaveActivity:
        started.append(tc)
        return running(tc)

    yield make
    for tc in started:
        if tc.is_active():
            tc.stop()
