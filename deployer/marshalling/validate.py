"""Check a property file and report every problem, each with file:line:column.

Reading stops at the first problem and skips unknown tags, as Orocos does; validating is for
a person fixing a file, so it goes on: structure is checked against ``schemas/cpf.xsd`` (which
also flags what the reader tolerates, such as ``<description>`` after ``<value>``), values and
unknown tags with the reader's own code.  YAML files have no schema; the reader checks them.

libxml2 stops checking a parent's content at the first misplaced child and reports no columns
for elements, so elements are re-checked one by one below a parent in error, and the column is
the element's start tag on the reported line.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, cast

from deployer.errors import ConfigError, SourceLocation
from deployer.marshalling.cpf_reader import parse_xml, read_bytes, read_root
from deployer.marshalling.files import file_format
from deployer.marshalling.reading import Problems
from deployer.marshalling.yaml_format import read_yaml

if TYPE_CHECKING:
    from lxml import etree

SCHEMA_PATH = Path(__file__).resolve().parents[1] / "schemas" / "cpf.xsd"

_SCHEMA_HINT = "see schemas/cpf.xsd for the elements and attributes a CPF file may hold"
_CHECKED_ALONE = ("simple", "struct", "sequence")  # the schema's global elements
_ELEMENT_IN_MESSAGE = re.compile(r"Element '([^']+)'")


@lru_cache(maxsize=1)
def _schema() -> etree.XMLSchema:
    from lxml import etree  # imported on the first validation, not at start-up

    try:
        return etree.XMLSchema(etree.parse(str(SCHEMA_PATH)))
    except (OSError, etree.XMLSchemaParseError) as exc:
        raise ConfigError(
            f"cannot load the CPF schema: {exc}",
            location=SourceLocation(str(SCHEMA_PATH)),
            hint="reinstall rtt-deployer; the schemas folder ships beside the deployer package",
        ) from None


def _schema_errors(element: etree._Element) -> list[tuple[int, str]]:
    """(line, message) of every schema error in ``element``, looking past the first in each parent."""
    schema = _schema()
    if schema.validate(element):
        return []
    found = [(entry.line, entry.message) for entry in cast("Iterable[etree._LogEntry]", schema.error_log)]
    for child in element:
        if child.tag in _CHECKED_ALONE:
            found.extend(_schema_errors(child))
    return found


def validate_file(path: str | os.PathLike[str]) -> list[ConfigError]:
    """Every problem in the file, in line order; empty if the file is valid."""
    name = os.fspath(path)
    problems = Problems(collect=True)
    try:
        if file_format(name) == "yaml":
            read_yaml(name, problems)
            return _ordered(problems.items)
        data = read_bytes(name)
        root = parse_xml(data, name)
    except ConfigError as exc:
        return [exc, *problems.items]
    read_root(root, name, problems)
    # Where the reader has something to say about a line, its message is the more precise one.
    taken = {p.location.line for p in problems.items if p.location is not None}
    seen: set[tuple[int, str]] = set()
    for line, message in _schema_errors(root):
        if line in taken or (line, message) in seen:
            continue
        seen.add((line, message))
        problems.items.append(ConfigError(message, location=SourceLocation(name, line), hint=_SCHEMA_HINT))
    lines = data.decode("utf-8", "replace").splitlines()
    return _ordered([_with_column(p, lines) for p in problems.items])


def _with_column(error: ConfigError, lines: list[str]) -> ConfigError:
    where = error.location
    if where is None or where.line is None or where.column is not None or not 0 < where.line <= len(lines):
        return error
    text = lines[where.line - 1]
    named = _ELEMENT_IN_MESSAGE.search(error.message)
    position = text.find(f"<{named.group(1)}") if named else -1
    if position < 0:
        position = len(text) - len(text.lstrip())
    column = SourceLocation(where.path, where.line, position + 1)
    return type(error)(error.message, location=column, hint=error.hint)


def _ordered(items: list[ConfigError]) -> list[ConfigError]:
    def key(error: ConfigError) -> tuple[int, int]:
        where = error.location
        return (where.line or 0, where.column or 0) if where is not None else (0, 0)

    return sorted(items, key=key)
