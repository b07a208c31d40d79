"""Reading YAML property files (the layout is in :mod:`deployer.marshalling.yaml_format`).

A module of its own because importing pyyaml costs start-up time: a deployment that reads only
CPF files never imports it (``yaml_format`` imports this module on the first YAML read).
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from deployer.errors import ConfigError, SourceLocation, TypeMismatchError
from deployer.interface.properties import BAG_TYPE, Property, PropertyBag
from deployer.interface.types import TypeInfo
from deployer.marshalling.reading import LOG, Problems, describe, gc_paused, parse_value, simple_type

_Loader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_STR_TAG = "tag:yaml.org,2002:str"
_TEXT_TYPES = ("string", "char")
_ENTRY_KEYS = ("name", "type", "value", "description", "properties")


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
