from __future__ import annotations

import textwrap
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from deployer.core.clock import ManualClock
from deployer.deployment import ComponentRegistry, DeploymentComponent, Supervisor
from tests.deployment import sample_components

HEADER = '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
FOOTER = "</properties>\n"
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


def periodic(period: float = 0.01) -> str:
    return (
        '<struct name="Activity" type="PeriodicActivity">'
        f'<simple name="Period" type="double"><value>{period}</value></simple>'
        '<simple name="Priority" type="short"><value>0</value></simple>'
        '<simple name="Scheduler" type="string"><value>ORO_SCHED_OTHER</value></simple></struct>'
    )


def slave() -> str:
    return '<struct name="Activity" type="SlaveActivity"></struct>'


def flags(conf: bool = True, start: bool = True) -> str:
    return (
        f'<simple name="AutoConf" type="boolean"><value>{int(conf)}</value></simple>'
        f'<simple name="AutoStart" type="boolean"><value>{int(start)}</value></simple>'
    )


def ports(**mapping: str) -> str:
    inner = "".join(
        f'<simple name="{p}" type="string"><value>{c}</value></simple>' for p, c in mapping.items()
    )
    return f'<struct name="Ports" type="PropertyBag">{inner}</struct>'


def peers(*names: str) -> str:
    inner = "".join(f'<simple type="string"><value>{n}</value></simple>' for n in names)
    return f'<struct name="Peers" type="PropertyBag">{inner}</struct>'


def component(name: str, type_name: str, *parts: str) -> str:
    return f'<struct name="{name}" type="{type_name}">{"".join(parts)}</struct>\n'
