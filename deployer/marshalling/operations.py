"""Reading a file into a bag of properties and writing a bag into a file, with Orocos semantics.

=====================  =====================================================================
operation              effect
=====================  =====================================================================
load_properties        read the file; update matching properties, create the ones missing
read_properties        strict: every property of the bag must be in the file, well typed
update_properties      update the properties the file has; skip the others
read_property          one property, by name or dotted path (``bag.member``)
write_properties       merge into the file: update its entries, add ours, keep the others
update_file            update only the entries already in the file; add nothing
write_property         merge one property (name or dotted path) into the file
store_properties       overwrite the file with exactly our properties
=====================  =====================================================================

Every function raises a ConfigError naming file:line on failure, and is transactional: a failed
read leaves every property as it was, a failed write leaves the file as it was (writes are
atomic).  Struct and sequence values are written as their bags, and read back into them.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from deployer.errors import ConfigError, NameNotFoundError, SourceLocation
from deployer.interface import properties as bags
from deployer.interface.properties import PropertyBag, decompose_bag
from deployer.marshalling.files import read_property_file, write_property_file
from deployer.marshalling.reading import gc_paused, with_location

PathLike = str | os.PathLike[str]


def _apply(path: PathLike, merge: Callable[[], object]) -> None:
    """Run a merge, placing any error it raises without a location in the file."""
    try:
        with gc_paused():
            merge()
    except ConfigError as exc:
        raise with_location(exc, SourceLocation(os.fspath(path))) from None


def _source(bag: PropertyBag, file_bag: PropertyBag) -> PropertyBag:
    """Our properties as a file holds them, typed like the file's root so merging never rebuilds it."""
    flat = decompose_bag(bag)
    flat.type = file_bag.type
    return flat


def load_properties(target: PropertyBag, path: PathLike) -> None:
    file_bag = read_property_file(path)
    file_bag.type = target.type
    _apply(path, lambda: bags.update_properties(target, file_bag, raise_errors=True, consume=True))


def read_properties(target: PropertyBag, path: PathLike) -> None:
    file_bag = read_property_file(path)
    _apply(path, lambda: bags.refresh_properties(target, file_bag, strict=True, raise_errors=True))


def update_properties(target: PropertyBag, path: PathLike) -> None:
    file_bag = read_property_file(path)
    _apply(path, lambda: bags.refresh_properties(target, file_bag, strict=False, raise_errors=True))


def _require(bag: PropertyBag, name: str, what: str, path: PathLike) -> None:
    if bag.get_path(name) is None:
        raise NameNotFoundError(
            f"no property {name!r} in {what}",
            location=SourceLocation(os.fspath(path)),
            hint="check the name; members of a struct are named struct.member",
        )


def read_property(target: PropertyBag, name: str, path: PathLike) -> None:
    file_bag = read_property_file(path)
    _require(target, name, "the component", path)
    _require(file_bag, name, "the file", path)
    _apply(path, lambda: bags.refresh_property(target, file_bag, name, raise_errors=True))


def _existing(path: PathLike) -> PropertyBag | None:
    return read_property_file(path) if Path(path).exists() else None


def write_properties(source: PropertyBag, path: PathLike) -> None:
    file_bag = _existing(path)
    if file_bag is None:
        write_property_file(decompose_bag(source), path)
        return
    mine = _source(source, file_bag)
    _apply(path, lambda: bags.update_properties(file_bag, mine, raise_errors=True, consume=True))
    write_property_file(file_bag, path)


def update_file(source: PropertyBag, path: PathLike) -> None:
    file_bag = _existing(path)
    if file_bag is None:
        raise ConfigError(
            "cannot update the file: it does not exist",
            location=SourceLocation(os.fspath(path)),
            hint="use writeProperties (or storeProperties) to create it",
        )
    mine = _source(source, file_bag)
    _apply(path, lambda: bags.refresh_properties(file_bag, mine, raise_errors=True))
    write_property_file(file_bag, path)


def write_property(source: PropertyBag, name: str, path: PathLike) -> None:
    _require(source, name, "the component", path)
    file_bag = _existing(path)
    if file_bag is None:
        file_bag = PropertyBag()
    mine = _source(source, file_bag)
    _apply(path, lambda: bags.update_property(file_bag, mine, name, raise_errors=True))
    write_property_file(file_bag, path)


def store_properties(source: PropertyBag, path: PathLike) -> None:
    write_property_file(decompose_bag(source), path)
