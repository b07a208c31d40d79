from __future__ import annotations

import textwrap
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from deployer.core.clock import ManualClock
from deployer.deployment import ComponentRegistry, DeploymentComponent, Supervisor
from tests.deployment import sample_components
from tests.deployment_files import (
    CPF,
    FOOTER,
    HEADER,
    component,
    flags,
    peers,
    periodic,
    ports,
    simple,
    slave,
)

__all__ = [
    "CPF",
    "FOOTER",
    "HEADER",
    "IMPORT",
    "Writer",
    "component",
    "flags",
    "gain_file",
    "peers",
    "periodic",
    "ports",
    "property_file",
    "sensor_xml",
    "simple",
    "slave",
]

#: the Import line every test deployment starts with
IMPORT = '<simple name="Import" type="string"><value>tests.deployment.sample_components</value></simple>\n'


Writer = Callable[..., Path]


@pytest.fixture
def write(tmp_path: Path) -> Writer:
    """write(name, body, *, imports=True, raw=False) -> path of a deployment file in tmp_path."""

    def _write(name: str, body: str, *, imports: bool = True, raw: bool = False) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        text = textwrap.dedent(body)
        if not raw:
            text = HEADER + (IMPORT if imports else "") + text + FOOTER
        path.write_text(text)
        return path

    return _write


@pytest.fixture
def clock() -> ManualClock:
    return ManualClock()


@pytest.fixture
def deployer(clock: ManualClock) -> Iterator[DeploymentComponent]:
    """A deployer whose periodic activities and supervisor run on a ManualClock, without threads."""
    sample_components.EVENTS.clear()
    dc = DeploymentComponent(
        "Deployer",
        registry=ComponentRegistry(),
        clock=clock,
        supervisor=Supervisor(clock=clock, threaded=False),
        prepare_realtime=False,
    )
    yield dc
    dc.shutdown(timeout=5.0)


@pytest.fixture
def events() -> list[tuple[str, str]]:
    return sample_components.EVENTS


def sensor_xml(*parts: str) -> str:
    """Component ``S`` of type Sensor on a SlaveActivity, auto-configured and started, plus ``parts``."""
    return component("S", "Sensor", slave(), flags(), *parts)


def property_file(path: Path, *elements: str) -> Path:
    """Write a property file holding ``elements``, one per line from line 3."""
    path.write_text(CPF.format("".join(f"{element}\n" for element in elements)))
    return path


def gain_file(path: Path, gain: object, *extra: str) -> Path:
    """A property file for a Sensor: its ``gain`` as a double (line 3), then ``extra``."""
    return property_file(path, simple("gain", "double", gain), *extra)
