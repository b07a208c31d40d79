"""Property files in YAML: the same content as a CPF file, easier to read and to edit by hand.

Layout (a list, so that order, duplicate names and unnamed entries survive)::

    properties:
      - {name: Period, type: double, value: 0.01, description: Cycle time in seconds}
      - {name: Enabled, type: boolean, value: true}
      - {type: string, value: ComponentB}          # unnamed entry (e.g. in Peers)
      - name: Limits                               # a struct: it has 'properties'
        type: array                                # the struct's type string
        description: Joint limits
        properties:
          - {type: double, value: 1.5}
          - {type: double, value: 2.5}

A simple entry has ``type`` (a CPF type name: boolean, char, octet, short, ushort, long, ulong,
llong, ullong, float, double, string) and ``value``; ``name`` and ``description`` are optional.
An entry with ``properties`` is a struct; its ``type`` is the bag type string and defaults to
``PropertyBag``.  A hand-written simple entry may leave out ``type``: it is taken from the YAML
value (true -> boolean, 3 -> long, 3.0 -> double, text -> string).  The writer always writes it,
which is what makes CPF -> YAML -> CPF lossless.

Values are read as the type says, not as YAML guesses: ``{type: string, value: 1.10}`` is the
text ``1.10``, and ``{type: boolean, value: 1}`` is true.  Errors name file:line:column.

The reader (:mod:`deployer.marshalling.yaml_reader`) is imported on the first read, so that a
run with CPF files only never imports pyyaml; the writer needs no YAML library.
"""

from __future__ import annotations

import functools
import math
import os
import re
from typing import Any

from deployer.errors import ConfigError, SourceLocation
from deployer.interface.properties import PropertyBag, decompose
from deployer.interface.types import BoolType, FloatType, IntType, TypeInfo
from deployer.marshalling.atomic import atomic_write_text
from deployer.marshalling.reading import SIMPLE_TYPES, Problems

HEADER = "# Orocos properties in YAML form (see docs/property-files.md)\n"


def read_yaml_string(text: str, path: str = "<string>", problems: Problems | None = None) -> PropertyBag:
    from deployer.marshalling import yaml_reader  # pyyaml is imported on the first YAML read only

    return yaml_reader.read_yaml_string(text, path, problems)


def read_yaml(path: str | os.PathLike[str], problems: Problems | None = None) -> PropertyBag:
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as stream:
            text = stream.read()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else f"not UTF-8 text ({exc.reason})"
        raise ConfigError(
            f"cannot read property file: {reason or exc}",
            location=SourceLocation(name),
            hint="check the file name and that the file is readable",
        ) from None
    return read_yaml_string(text, name, problems)


# ---------------------------------------------------------------------------------------------
# Writing

_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_./-]*(?: [A-Za-z0-9_./()-]+)*")
_RESERVED = frozenset(
    word
    for base in ("yes", "no", "true", "false", "on", "off", "null", "y", "n")
    for word in (base, base.capitalize(), base.upper())
)


@functools.cache
def _needs_escape() -> re.Pattern[str]:
    """Compiled on first use: its Unicode classes take ~2 ms, a cost only YAML writers pay."""
    return re.compile('["\\\\]|[^\x20-\x7e\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]')


_SHORT_ESCAPES = {'"': '\\"', "\\": "\\\\", "\0": "\\0", "\t": "\\t", "\n": "\\n", "\r": "\\r"}


def _escape_char(match: re.Match[str]) -> str:
    char = match.group()
    short = _SHORT_ESCAPES.get(char)
    if short is not None:
        return short
    code = ord(char)
    if code < 0x100:
        return f"\\x{code:02x}"
    if code < 0x10000:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def scalar(text: str) -> str:
    """``text`` as a YAML scalar that reads back as exactly this string in flow or block context."""
    if _PLAIN.fullmatch(text) is not None and text not in _RESERVED:
        return text
    return '"' + _needs_escape().sub(_escape_char, text) + '"'


def _float_text(value: float) -> str:
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    text = repr(value)
    if "e" in text and "." not in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"  # YAML 1.1 floats need the dot
    return text


def _value_text(info: TypeInfo, value: Any) -> str:
    if isinstance(info, FloatType):
        return _float_text(value)
    if isinstance(info, BoolType):
        return "true" if value else "false"
    if isinstance(info, IntType) or info is SIMPLE_TYPES["octet"]:
        return str(value)
    return scalar(info.to_string(value))


def _write(bag: PropertyBag, indent: str, out: list[str]) -> None:
    for prop in bag:
        if prop.type_info.is_composite:
            flat = decompose(prop)
            members: PropertyBag = flat.value
            lead = f"{indent}- "
            cont = f"{indent}  "
            if prop.name:
                out.append(f"{lead}name: {scalar(prop.name)}\n{cont}type: {scalar(members.type)}\n")
            else:
                out.append(f"{lead}type: {scalar(members.type)}\n")
            if prop.description:
                out.append(f"{cont}description: {scalar(prop.description)}\n")
            if len(members):
                out.append(f"{cont}properties:\n")
                _write(members, cont + "  ", out)
            else:
                out.append(f"{cont}properties: []\n")
            continue
        info = prop.type_info
        parts = [f"name: {scalar(prop.name)}"] if prop.name else []
        parts.append(f"type: {info.cpf_type}")
        parts.append(f"value: {_value_text(info, prop.value)}")
        if prop.description:
            parts.append(f"description: {scalar(prop.description)}")
        out.append(f"{indent}- {{{', '.join(parts)}}}\n")


def yaml_to_string(bag: PropertyBag) -> str:
    out = [HEADER]
    if len(bag):
        out.append("properties:\n")
        _write(bag, "  ", out)
    else:
        out.append("properties: []\n")
    return "".join(out)


def write_yaml(bag: PropertyBag, path: str | os.PathLike[str]) -> None:
    atomic_write_text(path, yaml_to_string(bag))
