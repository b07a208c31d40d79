"""prepare_for_realtime / leave_realtime: what the deployer calls around the running phase."""

from __future__ import annotations

import gc
import logging
import sys
from collections.abc import Iterator

import pytest

from deployer.core import rt


@pytest.fixture(autouse=True)
def restore() -> Iterator[None]:
    interval = sys.getswitchinterval()
    yield
    gc.unfreeze()
    sys.setswitchinterval(interval)


def test_freezes_what_is_alive_and_unfreezes() -> None:
    report = rt.prepare_for_realtime()
    assert report.frozen_objects == gc.get_freeze_count() > 1000
    assert report.memory_locked is False
    assert gc.isenabled()  # cyclic garbage made while running is still collected
    rt.leave_realtime()
    assert gc.get_freeze_count() == 0


def test_switch_interval() -> None:
    report = rt.prepare_for_realtime(freeze_gc=False, switch_interval=0.0005)
    assert report.switch_interval == pytest.approx(0.0005) and report.frozen_objects == 0
    with pytest.raises(ValueError, match="switch_interval"):
        rt.prepare_for_realtime(freeze_gc=False, switch_interval=0)


class _RefusingLibc:
    def mlockall(self, _flags: int) -> int:
        return -1


def test_memory_lock_refusal_warns_once(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr(rt, "_LIBC", _RefusingLibc())
    with caplog.at_level(logging.WARNING, logger="rtt"):
        first = rt.prepare_for_realtime(freeze_gc=False, lock_memory=True)
        rt.prepare_for_realtime(freeze_gc=False, lock_memory=True)
    assert first.memory_locked is False
    refusals = [r for r in caplog.records if "lock memory" in r.getMessage()]
    assert len(refusals) == 1 and "LimitMEMLOCK" in refusals[0].getMessage()
