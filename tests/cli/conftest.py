from __future__ import annotations

import logging
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from deployer.core.logger import ROOT, shutdown_logging

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def in_tmp_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """Every CLI test runs in its own directory (orocos.log, site files, reports land there)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("ORO_LOGLEVEL", raising=False)
    monkeypatch.delenv("NOTIFY_SOCKET", raising=False)
    monkeypatch.delenv("WATCHDOG_USEC", raising=False)
    monkeypatch.delenv("JOURNAL_STREAM", raising=False)
    rtt = logging.getLogger(ROOT)
    level, propagate = rtt.level, rtt.propagate
    yield tmp_path
    shutdown_logging()  # the handlers point at CliRunner's streams, which are gone now
    rtt.setLevel(level)  # setup_logging raised the threshold; later tests' caplog needs it back
    rtt.propagate = propagate


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture
def configs(tmp_path: Path) -> Path:
    """A copy of the shipped configs/ in the test's directory."""
    target = tmp_path / "configs"
    shutil.copytree(REPO / "configs", target)
    return target
