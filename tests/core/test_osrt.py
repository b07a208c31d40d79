"""Real-time refusals: one clear warning per process, and the activity runs anyway."""

from __future__ import annotations

import logging
import os
import threading

import pytest

from deployer.core import osrt
from deployer.core.activity import NonPeriodicActivity
from deployer.core.osrt import ORO_SCHED_OTHER, ORO_SCHED_RT, parse_scheduler, scheduler_name
from deployer.core.periodic import PeriodicActivity
from tests.core.recorder import Recorder

WAIT = 10.0


def refuse(*_args: object) -> None:
    raise PermissionError(1, "Operation not permitted")


def started(task: Recorder) -> threading.Event:
    ran = threading.Event()
    task.on_update = lambda _t: ran.set()
    return ran


def test_rt_refusal_warns_once_and_runs_as_sched_other(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    tasks = [Recorder(f"rt{i}") for i in range(3)]
    acts = [
        PeriodicActivity(80, 0.010, tasks[0].engine, scheduler=ORO_SCHED_RT),
        PeriodicActivity(70, 0.020, tasks[1].engine, scheduler=ORO_SCHED_RT),  # a second thread
    ]
    NonPeriodicActivity(60, tasks[2].engine, scheduler=ORO_SCHED_RT)
    events = [started(t) for t in tasks]
    with caplog.at_level(logging.WARNING, logger="rtt"):
        for task in tasks:
            assert task.start()
        for event in events:
            assert event.wait(WAIT)
        for task in tasks:
            assert task.stop()
    refusals = [r for r in caplog.records if "refused ORO_SCHED_RT" in r.getMessage()]
    assert len(refusals) == 1
    assert "running as ORO_SCHED_OTHER" in refusals[0].getMessage()
    assert "LimitRTPRIO" in refusals[0].getMessage()  # says what to do
    for act in acts:
        assert act.effective_settings is not None
        assert act.effective_settings.scheduler == ORO_SCHED_OTHER


def test_affinity_refusal_warns_once(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr(os, "sched_setaffinity", refuse)
    settings = osrt.ThreadSettings(ORO_SCHED_OTHER, 0, 0b1)
    with caplog.at_level(logging.WARNING, logger="rtt"):
        osrt.apply_thread_settings(settings, "a")
        osrt.apply_thread_settings(settings, "b")
    assert len([r for r in caplog.records if "CPU affinity" in r.getMessage()]) == 1


def test_affinity_mask_naming_no_cpu(caplog: pytest.LogCaptureFixture) -> None:
    mask = 1 << 200
    with caplog.at_level(logging.WARNING, logger="rtt"):
        got = osrt.apply_thread_settings(osrt.ThreadSettings(ORO_SCHED_OTHER, 0, mask), "x")
    assert got.cpu_affinity == mask
    assert any("names no existing CPU" in r.getMessage() for r in caplog.records)


@pytest.mark.parametrize("mask", [0, ~0])
def test_affinity_zero_and_all_ones_mean_every_cpu(
    mask: int, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    calls: list[object] = []
    monkeypatch.setattr(os, "sched_setaffinity", lambda *a: calls.append(a))
    with caplog.at_level(logging.WARNING, logger="rtt"):
        osrt.apply_thread_settings(osrt.ThreadSettings(ORO_SCHED_OTHER, 0, mask), "all")
    assert calls == [] and not caplog.records


def test_rt_granted(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[tuple[int, int, int]] = []

    def grant(pid: int, policy: int, param: os.sched_param) -> None:
        calls.append((pid, policy, param.sched_priority))

    monkeypatch.setattr(os, "sched_setscheduler", grant)
    got = osrt.apply_thread_settings(osrt.ThreadSettings(ORO_SCHED_RT, 0, None), "x")
    assert calls == [(0, os.SCHED_FIFO, 1)]  # priority 0 is not a SCHED_FIFO priority: raised to 1
    assert (got.scheduler, got.priority) == (ORO_SCHED_RT, 1)


def test_scheduler_names() -> None:
    assert parse_scheduler(" ORO_SCHED_RT ") == ORO_SCHED_RT
    assert scheduler_name(ORO_SCHED_OTHER) == "ORO_SCHED_OTHER"
    with pytest.raises(ValueError, match="Unknown scheduler type: 'SCHED_FIFO'"):
        parse_scheduler("SCHED_FIFO")


def test_timer_slack() -> None:
    result: list[bool] = []
    thread = threading.Thread(target=lambda: result.append(osrt.set_timer_slack(1)))
    thread.start()
    thread.join()
    assert result in ([True], [False])  # False only where prctl is missing
