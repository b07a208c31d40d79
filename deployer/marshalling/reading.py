"""What the CPF and YAML readers share: the file type names, value parsing, and error reporting.

Both readers turn ``(type string, text)`` into a typed value the same way, so a file converted
from one format to the other reads back identically and fails with the same message.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from deployer.core.logger import get_logger
from deployer.errors import ConfigError, SourceLocation, TypeMismatchError
from deployer.interface.properties import Property
from deployer.interface.types import TypeInfo, types

LOG = get_logger("marshalling")

#: CPF ``type`` attribute -> type; the 1.6 names plus the 2.x ``llong``, ``ullong``, ``octet``.
SIMPLE_TYPES: dict[str, TypeInfo] = {
    cpf: types.by_name(cpf)
    for cpf in (
        "boolean",
        "char",
        "uchar",
        "octet",
        "double",
        "float",
        "short",
        "long",
        "ushort",
        "ulong",
        "llong",
        "ullong",
        "string",
    )
}
_STRING = SIMPLE_TYPES["string"]
_trusted = Property.trusted
_TYPE_LIST = ", ".join(name for name in SIMPLE_TYPES if name != "uchar")

#: 16-bit types Orocos reads into 32-bit ints; a wider value is kept (as long/ulong) with a warning
_WIDER = {"short": "long", "ushort": "ulong"}

_EXAMPLES = {
    "boolean": "1, 0, true or false",
    "char": "one character",
    "octet": "one character",
    "uchar": "one character",
    "double": "a number such as 3.5 or -1e-3",
    "float": "a number such as 3.5",
    **{
        name: "a whole number that fits the type (llong and ullong take 64 bits)"
        for name in ("short", "ushort", "long", "ulong", "llong", "ullong")
    },
}


@contextmanager
def gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while a file's many small (acyclic) objects are made.

    Each full collection walks every live object, so with it running, reading a file of N
    properties costs more than N times reading one: reading would not stay linear.
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


class Problems:
    """Raise the first problem (reading a file) or collect every one (validating a file)."""

    __slots__ = ("collect", "items")

    def __init__(self, collect: bool = False) -> None:
        self.collect = collect
        self.items: list[ConfigError] = []

    def report(self, error: ConfigError) -> None:
        if not self.collect:
            raise error
        self.items.append(error)


def describe(name: str) -> str:
    return f"property {name!r}" if name else "unnamed property"


def simple_type(type_string: str | None, name: str, location: SourceLocation) -> TypeInfo:
    info = SIMPLE_TYPES.get(type_string) if type_string is not None else None
    if info is not None:
        return info
    if type_string is None:
        message = f"{describe(name)} has no type; expected one of {_TYPE_LIST}"
    else:
        message = f"{describe(name)} has unknown type {type_string!r}; expected one of {_TYPE_LIST}"
    raise ConfigError(
        message,
        location=location,
        hint="a struct or sequence value is written as a struct whose type is the struct's type name",
    )


def parse_value(
    info: TypeInfo, type_string: str, text: str, name: str, location: SourceLocation
) -> tuple[TypeInfo, Any]:
    """The typed value of ``text``; a too-wide short/ushort becomes long/ulong, with a warning."""
    try:
        return info, info.from_string(text)
    except TypeMismatchError as exc:
        wider = _WIDER.get(type_string)
        if wider is not None:
            try:
                value = SIMPLE_TYPES[wider].from_string(text)
            except TypeMismatchError:
                pass
            else:
                LOG.warning(
                    "%s: %s of type %s holds %s, which needs 32 bits; reading it as type %s",
                    location,
                    describe(name),
                    type_string,
                    text.strip(),
                    wider,
                )
                return SIMPLE_TYPES[wider], value
        example = _EXAMPLES.get(type_string, f"a {type_string} value")
        raise ConfigError(
            f"{describe(name)} of type {type_string}: {exc.message}",
            location=location,
            hint=f"write the value as {example}",
        ) from None


def simple_property(
    path: str, name: str, type_string: str | None, text: str | None, description: str, line: int | None
) -> Property[Any]:
    """The property a ``<simple>`` element describes, or a ConfigError saying what is wrong with it."""
    location = SourceLocation(path, line)
    info = simple_type(type_string, name, location)
    assert type_string is not None
    if text is None:
        if info is not _STRING:
            raise ConfigError(
                f"{describe(name)} of type {type_string} has no <value> element",
                location=location,
                hint="add <value>...</value> inside the <simple>",
            )
        text = ""
    info, parsed = parse_value(info, type_string, text, name, location)
    return _trusted(name, parsed, info, description, location)


def with_location(error: ConfigError, location: SourceLocation | None) -> ConfigError:
    """The same error (same class), placed at ``location`` if it had no place of its own."""
    if error.location is not None or location is None:
        return error
    return type(error)(error.message, location=location, hint=error.hint)
