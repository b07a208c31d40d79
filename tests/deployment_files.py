"""Builders for the XML of deployment and property files, shared by in-process and subprocess tests."""

from __future__ import annotations

HEADER = '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
FOOTER = "</properties>\n"
#: a property file; ``{}`` takes its elements, which start on line 3
CPF = '<?xml version="1.0"?>\n<properties>\n{}</properties>\n'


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


def simple(name: str, type_name: str, value: object) -> str:
    return f'<simple name="{name}" type="{type_name}"><value>{value}</value></simple>'
