"""Write a PropertyBag as a CPF file, in exactly the layout the Orocos writer uses.

Built as text rather than through lxml: it is faster, and it lets the output match Orocos byte
for byte (declaration, DOCTYPE, one ``<simple>`` per line, 2 spaces at the top and 3 more per
struct level, no ``name`` when empty, no ``<description>`` when empty).

Escaping goes beyond Orocos (which escapes only ``& < >``) where Orocos would produce a file that
reads back differently or not at all: quotes in attributes, and carriage returns and tabs, are
written as character references.  Characters XML 1.0 cannot carry at all are refused.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from typing import Any, NamedTuple

from deployer.errors import ConfigError
from deployer.interface.properties import Property, PropertyBag, decompose
from deployer.interface.types import BoolType, FloatType, IntType, TypeInfo
from deployer.marshalling.atomic import atomic_write_text
from deployer.marshalling.reading import describe

HEADER = '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
FOOTER = "</properties>\n"

_SPECIAL = re.compile('[&<>"\r\t\n\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]')
_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")
_TEXT_ESCAPES = {"&": "&amp;", "<": "&lt;", ">": "&gt;", "\r": "&#13;"}
_ATTR_ESCAPES = {**_TEXT_ESCAPES, '"': "&quot;", "\t": "&#9;", "\n": "&#10;"}
_TEXT_SPECIAL = re.compile("[&<>\r]")
_ATTR_SPECIAL = re.compile('[&<>\r"\t\n]')


def _escape(text: str, attribute: bool, name: str) -> str:
    bad = _INVALID.search(text)
    if bad is not None:
        raise ConfigError(
            f"{describe(name)} contains character U+{ord(bad.group()):04X}, which an XML file cannot hold",
            hint="remove control characters from the value, or store it as YAML",
        )
    if attribute:
        return _ATTR_SPECIAL.sub(lambda m: _ATTR_ESCAPES[m.group()], text)
    return _TEXT_SPECIAL.sub(lambda m: _TEXT_ESCAPES[m.group()], text)


def _safe(text: str, attribute: bool, name: str) -> str:
    return text if _SPECIAL.search(text) is None else _escape(text, attribute, name)


def _bool_text(value: object) -> str:
    return "1" if value else "0"


class _Layout(NamedTuple):
    """How the values of one type are written (worked out once per type and file)."""

    named: str  # what follows the name: '" type="double"><value>'
    named_described: str  # ... when a description comes first: '" type="double"><description>'
    unnamed: str  # what follows '<simple' when there is no name: ' type="double"><value>'
    unnamed_described: str
    formatter: Callable[[Any], str]
    escaped: bool  # whether value text may need escaping (numbers and 1/0 never do)


def _layout(info: TypeInfo) -> _Layout:
    typed = f' type="{info.cpf_type}">'
    formatter: Callable[[Any], str] = info.to_string
    if isinstance(info, FloatType):
        formatter = float.__repr__
    elif isinstance(info, IntType):
        formatter = int.__str__
    elif isinstance(info, BoolType):
        formatter = _bool_text
    plain = isinstance(info, (FloatType, IntType, BoolType))
    value, description = f"{typed}<value>", f"{typed}<description>"
    return _Layout(f'"{value}', f'"{description}', value, description, formatter, not plain)


class _Writer:
    __slots__ = ("layouts", "out")

    def __init__(self) -> None:
        self.out: list[str] = []
        self.layouts: dict[TypeInfo, _Layout] = {}

    def bag(self, bag: PropertyBag, indent: str) -> None:
        # The hot loop of every store: it reads the Property slots directly, skipping the
        # read-only property wrappers (a third of the time for a bag of doubles).
        append = self.out.append
        layouts = self.layouts
        simple = f"{indent}<simple"
        named = f'{indent}<simple name="'
        special = _SPECIAL.search
        last: TypeInfo | None = None  # bags mostly run of one type: look its layout up once a run
        named_tail = named_described = unnamed_tail = unnamed_described = ""
        formatter: Callable[[Any], str] = str
        escaped = True
        for prop in bag:
            info = prop._type_info
            if info is not last:
                layout = layouts.get(info)
                if layout is None:
                    if info.is_composite:
                        self.struct(prop, indent)
                        continue
                    layout = layouts[info] = _layout(info)
                named_tail, named_described, unnamed_tail, unnamed_described, formatter, escaped = layout
                last = info
            name = prop._name
            text = formatter(prop._value)
            if escaped and special(text) is not None:
                text = _escape(text, False, name)
            description = prop.description
            if description:
                if special(description) is not None:
                    description = _escape(description, False, name)
                if name:
                    head = named + _safe(name, True, name) + named_described
                else:
                    head = simple + unnamed_described
                append(f"{head}{description}</description><value>{text}</value></simple>\n")
            elif name.isidentifier():  # the common case: no escaping to check for
                append(f"{named}{name}{named_tail}{text}</value></simple>\n")
            elif name:
                append(f"{named}{_safe(name, True, name)}{named_tail}{text}</value></simple>\n")
            else:
                append(f"{simple}{unnamed_tail}{text}</value></simple>\n")

    def struct(self, prop: Property[Any], indent: str) -> None:
        flat = decompose(prop)
        bag: PropertyBag = flat.value
        name = prop.name
        name_attr = f' name="{_safe(name, True, name)}"' if name else ""
        self.out.append(f'{indent}<struct{name_attr} type="{_safe(bag.type, True, name)}">\n')
        inner = indent + "   "
        if prop.description:
            self.out.append(f"{inner}<description>{_safe(prop.description, False, name)}</description>\n")
        self.bag(bag, inner)
        self.out.append(f"{indent}</struct>\n")


def cpf_to_string(bag: PropertyBag) -> str:
    """The CPF text of ``bag``; struct and sequence values are written as their bags."""
    writer = _Writer()
    writer.out.append(HEADER)
    writer.bag(bag, "  ")
    writer.out.append(FOOTER)
    return "".join(writer.out)


def write_cpf(bag: PropertyBag, path: str | os.PathLike[str]) -> None:
    """Write ``bag`` to ``path`` atomically (see :mod:`deployer.marshalling.atomic`)."""
    atomic_write_text(path, cpf_to_string(bag))
