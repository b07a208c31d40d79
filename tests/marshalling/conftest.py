"""Shared helpers: the Orocos reference files (optional) and a reader that skips the fast path."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from deployer.interface.properties import PropertyBag
from deployer.marshalling.cpf_reader import parse_xml, read_root
from deployer.marshalling.reading import Problems

REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "orocos"


def reference_files() -> list[Path]:
    return sorted(REFERENCE.glob("*/*.cpf")) + sorted(REFERENCE.glob("*/*.xml"))


@pytest.fixture
def reference() -> Path:
    if not REFERENCE.is_dir():
        pytest.skip("the Orocos reference files (../shared/reference/orocos) are not here")
    return REFERENCE


def read_with_lxml(data: bytes, path: str = "<string>") -> PropertyBag:
    """Always the lxml tree reader, never the fast scanner: the reference the scanner must match."""
    return read_root(parse_xml(data, path), path, Problems())


def tree(bag: PropertyBag) -> list[Any]:
    """Everything a reader produces, for exact comparisons: names, types, values, docs, lines."""
    out: list[Any] = []
    for prop in bag:
        source = prop.source
        where = (source.path, source.line, source.column) if source else None
        value = prop.value
        if isinstance(value, PropertyBag):
            out.append((prop.name, prop.type_name, value.type, tree(value), prop.description, where))
        else:
            out.append((prop.name, prop.type_name, value, prop.description, where))
    return out
