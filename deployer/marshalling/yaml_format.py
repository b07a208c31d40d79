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
"""

from __future__ import annotations

import math
import os
import re
from typing import Any

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from deployer.errors import ConfigError, SourceLocation, TypeMismatchError
from deployer.interface.properties import BAG_TYPE, Property, PropertyBag, decompose
from deployer.interface.types import BoolType, FloatType, IntType, TypeInfo
from deployer.marshalling.atomic import atomic_write_text
from deployer.marshalling.reading import (
    LOG,
    SIMPLE_TYPES,
    Problems,
    describe,
    gc_paused,
    parse_value,
    simple_type,
)

_Loader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_STR_TAG = "tag:yaml.org,2002:str"
_TEXT_TYPES = ("string", "char")
_ENTRY_KEYS = ("name", "type", "value", "description", "properties")

HEADER = "# Orocos properties in YAML form (see docs/property-files.md)\n"


def _location(path: str, node: Node) -> SourceLocation:
    mark = node.start_mark
    return SourceLocation(path, mark.line + 1, mark.column + 1)


class _Reader:
    __slots__ = ("constructor", "path", "problems")

    def __init__(self, path: str, problems: Problems) -> None:
        self.path = path
        self.problems = problems
        self.constructor = SafeConstructor()

    def fail(self, message: str, node: Node, hint: str | None = None) -> ConfigError:
        return ConfigError(message, location=_location(self.path, node), hint=hint)

    def document(self, root: Node | None) -> PropertyBag:
        bag = PropertyBag()
        if root is None:
            self.problems.report(
                ConfigError(
                    "empty property file; expected a mapping with a 'properties' list",
                    location=SourceLocation(self.path, 1, 1),
                    hint="start the file with 'properties:'",
                )
            )
            return bag
        entries: Node | None = None
        if isinstance(root, MappingNode):
            for key, value in root.value:
                if isinstance(key, ScalarNode) and key.value == "properties":
                    entries = value
                else:
                    LOG.warning("%s: unknown top-level key ignored", _location(self.path, key))
        if entries is None:
            self.problems.report(
                self.fail(
                    "expected a mapping with a 'properties' list at the top of the file",
                    root,
                    "start the file with 'properties:' followed by a list of entries",
                )
            )
            return bag
        self.fill(entries, bag)
        return bag

    def fill(self, entries: Node, bag: PropertyBag) -> None:
        if isinstance(entries, ScalarNode) and entries.value in ("", "~", "null"):
            return  # 'properties:' with nothing after it: an empty bag
        if not isinstance(entries, SequenceNode):
            self.problems.report(self.fail("expected a list of entries under 'properties'", entries))
            return
        found: list[Property[Any]] = []
        for entry in entries.value:
            try:
                prop = self.entry(entry)
            except ConfigError as exc:
                self.problems.report(exc)
                continue
            if prop is not None:
                found.append(prop)
        bag.extend(found)

    def entry(self, node: Node) -> Property[Any] | None:
        if not isinstance(node, MappingNode):
            raise self.fail(
                "expected an entry mapping such as {name: x, type: double, value: 1.0}",
                node,
            )
        fields: dict[str, Node] = {}
        for key, value in node.value:
            word = key.value if isinstance(key, ScalarNode) else None
            if word not in _ENTRY_KEYS:
                LOG.warning("%s: unknown key %r in entry ignored", _location(self.path, key), word)
                continue
            assert isinstance(word, str)
            if word in fields:
                raise self.fail(f"duplicate key {word!r} in entry", key, "keep one of the two")
            fields[word] = value
        name = self.text(fields.get("name"), "name")
        description = self.text(fields.get("description"), "description")
        type_node = fields.get("type")
        type_string = self.text(type_node, "type") if type_node is not None else None
        location = _location(self.path, node)
        members = fields.get("properties")
        if members is not None:
            if "value" in fields:
                raise self.fail(f"{describe(name)} has both 'value' and 'properties'", node, "keep one")
            bag = PropertyBag(type_string or "PropertyBag")
            self.fill(members, bag)
            return Property.trusted(name, bag, BAG_TYPE, description, location)
        value_node = fields.get("value")
        if value_node is None:
            raise self.fail(
                f"{describe(name)} has no 'value' (nor 'properties' for a struct)",
                node,
                "add 'value: ...'",
            )
        if not isinstance(value_node, ScalarNode):
            raise self.fail(
                f"{describe(name)}: expected a single value",
                value_node,
                "write lists and structs as an entry with 'properties'",
            )
        type_location = _location(self.path, type_node) if type_node is not None else location
        info, value = self.value(type_string, type_location, value_node, name)
        return Property.trusted(name, value, info, description, location)

    def text(self, node: Node | None, key: str) -> str:
        if node is None:
            return ""
        if not isinstance(node, ScalarNode):
            raise self.fail(f"expected text for {key!r}", node)
        return str(node.value)

    def value(
        self, type_string: str | None, type_location: SourceLocation, node: ScalarNode, name: str
    ) -> tuple[TypeInfo, Any]:
        location = _location(self.path, node)
        raw = str(node.value)
        if type_string is None:
            type_string = self.infer(node)
        info = simple_type(type_string, name, type_location)
        if type_string in _TEXT_TYPES or node.tag == _STR_TAG:
            return parse_value(info, type_string, raw, name, location)
        try:
            return info, info.convert(self.constructor.construct_object(node))
        except (TypeMismatchError, yaml.YAMLError, ValueError):
            return parse_value(info, type_string, raw, name, location)

    def infer(self, node: ScalarNode) -> str:
        try:
            value = self.constructor.construct_object(node)
        except (yaml.YAMLError, ValueError):
            return "string"
        if isinstance(value, bool):
            return "boolean"
        if isinstance(value, int):
            return "long" if -(2**31) <= value < 2**31 else "llong"
        if isinstance(value, float):
            return "double"
        return "string"


def read_yaml_string(text: str, path: str = "<string>", problems: Problems | None = None) -> PropertyBag:
    with gc_paused():
        return _read_yaml(text, path, problems or Problems())


def _read_yaml(text: str, path: str, problems: Problems) -> PropertyBag:
    try:
        root = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        location = SourceLocation(path, mark.line + 1, mark.column + 1) if mark else SourceLocation(path)
        raise ConfigError(
            f"malformed YAML: {exc.problem or exc.context}",
            location=location,
            hint="fix the YAML syntax; see docs/property-files.md for the layout",
        ) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"malformed YAML: {exc}", location=SourceLocation(path)) from None
    return _Reader(path, problems).document(root)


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
_NEEDS_ESCAPE = re.compile('["\\\\]|[^\x20-\x7e\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]')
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
    return '"' + _NEEDS_ESCAPE.sub(_escape_char, text) + '"'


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
