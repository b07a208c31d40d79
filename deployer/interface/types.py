"""The value types a property, attribute, port or argument can hold, and how each reads and writes.

Orocos keeps two name spaces for one type: the script/typekit name the console shows (``int``,
``uint``, ``bool``, ``array``) and the CPF ``type`` attribute files use (``long``, ``ulong``,
``boolean``, ``array``).  A :class:`TypeInfo` carries both, so a value read from a file can be
written back with the very type string it came with, and a value typed at the console finds the
same type by its script name.

Python has one ``int`` and one ``float``; the C++ widths (32-bit ``uint``, 16-bit ``short``,
single precision ``float``...) are kept as ``NewType`` markers and as range checks in
:meth:`TypeInfo.convert`, so CPF -> Python -> CPF loses nothing and an out-of-range value is refused
where it is set rather than where a C++ peer would have truncated it.

Struct (dataclass) and sequence types decompose to a :class:`~deployer.interface.properties.PropertyBag`
and compose back from one; that is how they reach files and how files reach them.
"""

from __future__ import annotations

import copy as _copy
import dataclasses
import math
import operator
import typing
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, NewType

from deployer.errors import ConfigError, DuplicateNameError, NameNotFoundError, TypeMismatchError

if TYPE_CHECKING:
    from deployer.interface.properties import PropertyBag

UInt = NewType("UInt", int)
Char = NewType("Char", str)
Float32 = NewType("Float32", float)
LLong = NewType("LLong", int)
ULLong = NewType("ULLong", int)
Short = NewType("Short", int)
UShort = NewType("UShort", int)
Octet = NewType("Octet", int)

_FLOAT32_MAX = 3.4028234663852886e38


def _describe(value: object) -> str:
    """Short, bounded rendering of an offending value, so one error stays one readable line."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


@dataclass(frozen=True, eq=False)
class TypeInfo:
    """One value type.  The base class suits opaque types: values are checked with ``isinstance``.

    Compared and hashed by identity (each type is registered once), which keeps the many
    per-value lookups keyed by type cheap.

    Subclasses below implement the CPF primitives, sequences and structs; a user type that needs
    no text form can be registered as a plain ``TypeInfo(name, cls, name)``.
    """

    name: str
    py_type: type
    cpf_type: str

    is_struct: ClassVar[bool] = False
    is_sequence: ClassVar[bool] = False
    is_bag: ClassVar[bool] = False
    #: any of the three above: values are written to files as a ``<struct>``
    is_composite: ClassVar[bool] = False
    #: values never change in place, so copying a property may share them
    immutable: ClassVar[bool] = False

    def mismatch(self, value: object, detail: str = "") -> TypeMismatchError:
        """The one wording for 'this value is not of this type', shared by every subclass."""
        extra = f" ({detail})" if detail else ""
        return TypeMismatchError(f"expected a value of type {self.name}, got {_describe(value)}{extra}")

    def convert(self, value: object) -> Any:
        if isinstance(value, self.py_type):
            return value
        raise self.mismatch(value)

    def from_string(self, text: str) -> Any:
        raise TypeMismatchError(
            f"type {self.name} has no text form, cannot read {text!r}",
            hint=f"register {self.name} as a struct or with its own TypeInfo subclass",
        )

    def to_string(self, value: Any) -> str:
        return str(value)

    def default(self) -> Any:
        return self.py_type()

    def copy_value(self, value: Any) -> Any:
        """A copy that shares no mutable state with ``value`` (used by ``Property.copy``)."""
        return value if self.immutable else _copy.deepcopy(value)

    def to_bag(self, value: Any) -> PropertyBag:
        raise TypeMismatchError(f"type {self.name} is not a struct or sequence, it has no bag form")

    def from_bag(self, bag: PropertyBag) -> Any:
        raise TypeMismatchError(
            f"type {self.name} is not a struct or sequence, cannot compose it from a bag of type {bag.type!r}"
        )


def _check_number_text(text: str, type_name: str) -> str:
    """Refuse what Python accepts but a C ``sscanf`` never would (``1_000``, non-ASCII digits)."""
    stripped = text.strip()
    if not stripped or "_" in stripped or not stripped.isascii():
        raise TypeMismatchError(f"expected a {type_name} number, got {text!r}")
    return stripped


@dataclass(frozen=True, eq=False)
class IntType(TypeInfo):
    """An integer with the range of its C++ counterpart."""

    lo: int = -(2**31)
    hi: int = 2**31 - 1
    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> int:
        if type(value) is not int:
            if isinstance(value, bool) or not hasattr(type(value), "__index__"):
                raise self.mismatch(value)
            value = operator.index(typing.cast(typing.SupportsIndex, value))
        assert isinstance(value, int)
        if self.lo <= value <= self.hi:
            return value
        raise TypeMismatchError(
            f"{value} is out of range for {self.name} ({self.lo}..{self.hi})",
            hint="use a wider integer type (llong, ullong) or a smaller value",
        )

    def from_string(self, text: str) -> int:
        try:
            value = int(_check_number_text(text, self.name))
        except ValueError:
            raise TypeMismatchError(f"expected a {self.name} (integer) number, got {text!r}") from None
        return self.convert(value)

    def to_string(self, value: Any) -> str:
        return str(value)

    def default(self) -> int:
        return 0


@dataclass(frozen=True, eq=False)
class FloatType(TypeInfo):
    """``double`` (and single precision ``float`` with ``limit`` set); ints are accepted, bools not."""

    limit: float | None = None
    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> float:
        kind = type(value)
        if kind is float:
            result = typing.cast(float, value)
        elif kind is int:
            try:
                result = float(typing.cast(int, value))
            except OverflowError:
                raise self.mismatch(value, "too large") from None
        elif isinstance(value, bool) or not hasattr(kind, "__float__") or isinstance(value, (str, bytes)):
            raise self.mismatch(value)
        else:
            result = float(value)  # type: ignore[arg-type]
        if self.limit is not None and abs(result) > self.limit and not math.isinf(result):
            raise TypeMismatchError(
                f"{result!r} is out of range for {self.name} (magnitude at most {self.limit!r})",
                hint="use type double for larger values",
            )
        return result

    def from_string(self, text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise TypeMismatchError(f"expected a {self.name} number, got {text!r}") from None
        if "_" in text or not text.isascii():
            _check_number_text(text, self.name)  # raises: Python-only spellings are not numbers here
        if self.limit is not None:
            return self.convert(value)
        return value

    def to_string(self, value: Any) -> str:
        return repr(float(value))

    def default(self) -> float:
        return 0.0


_DOUBLE = FloatType("double", float, "double")


@dataclass(frozen=True, eq=False)
class BoolType(TypeInfo):
    """Files spell booleans ``1``/``0`` (what Orocos writes) or ``true``/``false``."""

    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> bool:
        if value is True or value is False:
            return value
        raise self.mismatch(value, "use True or False; integers are not booleans")

    def from_string(self, text: str) -> bool:
        word = text.strip().lower()
        if word in ("1", "true"):
            return True
        if word in ("0", "false"):
            return False
        raise TypeMismatchError(f"expected a boolean (1, 0, true or false), got {text!r}")

    def to_string(self, value: Any) -> str:
        return "1" if value else "0"

    def default(self) -> bool:
        return False


@dataclass(frozen=True, eq=False)
class CharType(TypeInfo):
    """One character; an empty file value is the NUL character, as the 2.x reader has it."""

    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> str:
        if isinstance(value, str) and len(value) == 1:
            return str(value)
        raise self.mismatch(value, "a char is a string of exactly one character")

    def from_string(self, text: str) -> str:
        if len(text) > 1:
            raise TypeMismatchError(f"expected a single character for char, got {text!r}")
        return text or "\0"

    def to_string(self, value: Any) -> str:
        return "" if value == "\0" else str(value)

    def default(self) -> str:
        return "\0"


@dataclass(frozen=True, eq=False)
class OctetType(TypeInfo):
    """An unsigned byte held as an ``int``; files carry it as the one character with that code."""

    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> int:
        if type(value) is int and 0 <= value <= 255:  # type: ignore[operator]
            return value  # type: ignore[return-value]
        if isinstance(value, str) and len(value) == 1 and ord(value) <= 255:
            return ord(value)
        raise self.mismatch(value, "an octet is an integer 0..255")

    def from_string(self, text: str) -> int:
        if len(text) > 1 or (text and ord(text) > 255):
            raise TypeMismatchError(f"expected a single byte character for octet, got {text!r}")
        return ord(text) if text else 0

    def to_string(self, value: Any) -> str:
        return chr(value) if value else ""

    def default(self) -> int:
        return 0


@dataclass(frozen=True, eq=False)
class StringType(TypeInfo):
    """Text taken as-is: no trimming, so whitespace in a file value is kept."""

    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> str:
        if type(value) is str:
            return value
        if isinstance(value, str):
            return str(value)
        raise self.mismatch(value)

    def from_string(self, text: str) -> str:
        return text

    def to_string(self, value: Any) -> str:
        return typing.cast(str, value)

    def default(self) -> str:
        return ""


@dataclass(frozen=True, eq=False)
class SequenceType(TypeInfo):
    """A ``list`` of one element type (``array`` is the 1.6 ``std::vector<double>``).

    In a file it is a struct of unnamed elements (1.x) or ``Element0``, ``Element1``... (2.x);
    elements compose by position and a legacy ``Size`` element is skipped, so both dialects read.
    """

    element: TypeInfo = field(default_factory=lambda: _DOUBLE)
    #: other bag type strings files use for this sequence (``std::vector<double>`` for ``array``)
    aliases: tuple[str, ...] = ()
    is_sequence: ClassVar[bool] = True
    is_composite: ClassVar[bool] = True

    def accepts_bag_type(self, bag_type: str) -> bool:
        return bag_type in (self.name, self.cpf_type, "Sequence") or bag_type in self.aliases

    def convert(self, value: object) -> list[Any]:
        if isinstance(value, (list, tuple)):
            conv = self.element.convert
            result: list[Any] = []
            for index, item in enumerate(value):
                try:
                    result.append(conv(item))
                except TypeMismatchError as exc:
                    raise TypeMismatchError(f"element {index}: {exc.message}", hint=exc.hint) from None
            return result
        if isinstance(value, _properties.PropertyBag):
            return self.from_bag(value)
        raise self.mismatch(value)

    def from_string(self, text: str) -> list[Any]:
        raise TypeMismatchError(f"a {self.name} is written as a struct of elements, not as text {text!r}")

    def to_string(self, value: Any) -> str:
        return "[" + ", ".join(self.element.to_string(v) for v in value) + "]"

    def default(self) -> list[Any]:
        return []

    def copy_value(self, value: Any) -> Any:
        if self.element.immutable:
            return list(value)
        return [self.element.copy_value(v) for v in value]

    def to_bag(self, value: Any) -> PropertyBag:
        make = _properties.Property.trusted
        element = self.element
        return _properties.PropertyBag(self.cpf_type, [make("", v, element) for v in value])

    def from_bag(self, bag: PropertyBag) -> list[Any]:
        if not self.accepts_bag_type(bag.type):
            raise TypeMismatchError(
                f"expected a struct of type {self.cpf_type!r} for {self.name}, got {bag.type!r}"
            )
        element = self.element
        result: list[Any] = []
        for prop in bag:
            if prop.name == "Size":
                continue
            try:
                result.append(_compose(element, prop.value))
            except TypeMismatchError as exc:
                message = f"element {len(result)}: {exc.message}"
                raise TypeMismatchError(message, location=prop.source) from None
        return result


def _compose(info: TypeInfo, value: object) -> Any:
    """Convert a value, composing from a bag when the target is a struct or sequence."""
    if info.is_composite and not info.is_bag and isinstance(value, _properties.PropertyBag):
        return info.from_bag(value)
    return info.convert(value)


@dataclass(frozen=True, eq=False)
class StructType(TypeInfo):
    """A dataclass whose fields are typed members; in a file, a struct whose ``type`` is ``name``."""

    members: tuple[tuple[str, TypeInfo], ...] = ()
    is_struct: ClassVar[bool] = True
    is_composite: ClassVar[bool] = True

    def convert(self, value: object) -> Any:
        if isinstance(value, _properties.PropertyBag):
            return self.from_bag(value)
        if not isinstance(value, self.py_type):
            raise self.mismatch(value)
        changes: dict[str, Any] = {}
        for member, info in self.members:
            current = getattr(value, member)
            try:
                checked = info.convert(current)
            except TypeMismatchError as exc:
                raise TypeMismatchError(f"member {member}: {exc.message}", hint=exc.hint) from None
            if checked is not current:
                changes[member] = checked
        return dataclasses.replace(value, **changes) if changes else value  # type: ignore[type-var]

    def to_string(self, value: Any) -> str:
        inner = ", ".join(f"{m}: {info.to_string(getattr(value, m))}" for m, info in self.members)
        return "{" + inner + "}"

    def default(self) -> Any:
        defaults: dict[str, Any] = {}
        for fld in dataclasses.fields(self.py_type):
            if fld.init and fld.default is dataclasses.MISSING and fld.default_factory is dataclasses.MISSING:
                defaults[fld.name] = dict(self.members)[fld.name].default()
        return self.py_type(**defaults)

    def to_bag(self, value: Any) -> PropertyBag:
        make = _properties.Property.trusted
        items = [make(m, getattr(value, m), info) for m, info in self.members]
        return _properties.PropertyBag(self.name, items)

    def from_bag(self, bag: PropertyBag) -> Any:
        if bag.type != self.name:
            raise TypeMismatchError(
                f"expected a struct of type {self.name!r}, got one of type {bag.type!r}",
                hint=f'set type="{self.name}" on the struct',
            )
        members = dict(self.members)
        kwargs: dict[str, Any] = {}
        for fld in dataclasses.fields(self.py_type):
            if not fld.init:
                continue
            prop = bag.find(fld.name)
            if prop is None:
                if fld.default is dataclasses.MISSING and fld.default_factory is dataclasses.MISSING:
                    raise TypeMismatchError(f"struct {self.name} lacks member {fld.name!r}")
                continue
            try:
                kwargs[fld.name] = _compose(members[fld.name], prop.value)
            except TypeMismatchError as exc:
                raise TypeMismatchError(
                    f"member {fld.name}: {exc.message}", location=exc.location or prop.source
                ) from None
        return self.py_type(**kwargs)


class TypeRegistry:
    """Finds a TypeInfo by script name, CPF name, Python annotation or example value."""

    def __init__(self) -> None:
        self._by_name: dict[str, TypeInfo] = {}
        self._order: list[str] = []
        self._by_python: dict[object, TypeInfo] = {}
        self._sequence_bag_types: set[str] = {"Sequence"}

    def register(
        self, info: TypeInfo, *, aliases: Iterable[str] = (), annotations: Iterable[object] = ()
    ) -> TypeInfo:
        """Add a type; its CPF name and ``aliases`` also find it unless an earlier type took them.

        Registering the same (equal) TypeInfo again is a no-op, so modules may register at import.
        """
        existing = self._by_name.get(info.name)
        if existing is not None and info.name in self._order:
            if existing is info or (type(existing) is type(info) and vars(existing) == vars(info)):
                return existing
            raise DuplicateNameError(
                f"a different type is already registered as {info.name!r}",
                hint="choose another name for the new type",
            )
        self._by_name[info.name] = info
        self._order.append(info.name)
        own_aliases = info.aliases if isinstance(info, SequenceType) else ()
        for alias in (info.cpf_type, *aliases, *own_aliases):
            self._by_name.setdefault(alias, info)
        for annotation in (*annotations, info.py_type):
            self._by_python.setdefault(annotation, info)
        if isinstance(info, SequenceType):
            self._sequence_bag_types.update((info.name, info.cpf_type, *info.aliases))
        return info

    def register_struct(self, cls: type, name: str | None = None) -> TypeInfo:
        """Make a dataclass a struct type; nested dataclass members are registered on the way."""
        if not dataclasses.is_dataclass(cls):
            raise ConfigError(
                f"cannot register {cls!r} as a struct type: it is not a dataclass",
                hint="decorate the class with @dataclasses.dataclass",
            )
        known = self._by_python.get(cls)
        if known is not None and (name is None or known.name == name):
            return known
        hints = typing.get_type_hints(cls)
        members: list[tuple[str, TypeInfo]] = []
        for fld in dataclasses.fields(cls):
            annotation = hints.get(fld.name, Any)
            if dataclasses.is_dataclass(annotation) and annotation not in self._by_python:
                assert isinstance(annotation, type)
                self.register_struct(annotation)
            members.append((fld.name, self.for_python(annotation)))
        type_name = name or cls.__name__
        return self.register(StructType(type_name, cls, type_name, members=tuple(members)))

    def by_name(self, name: str) -> TypeInfo:
        info = self._by_name.get(name)
        if info is None:
            raise NameNotFoundError(
                f"unknown type {name!r}; known types: {', '.join(self._order)}",
                hint="use one of the known type names, or register the type first",
            )
        return info

    def find(self, name: str) -> TypeInfo | None:
        """Like :meth:`by_name` without the error, for readers that report it themselves."""
        return self._by_name.get(name)

    def for_python(self, annotation: object) -> TypeInfo:
        info = self._by_python.get(annotation)
        if info is not None:
            return info
        if isinstance(annotation, str):
            return self.by_name(annotation)
        origin = typing.get_origin(annotation)
        if origin in (list, tuple) or annotation in (list, tuple):
            args = typing.get_args(annotation)
            element = self.for_python(args[0]) if args else _DOUBLE
            return self.sequence_of(element)
        raise ConfigError(
            f"no property type for Python type {annotation!r}",
            hint="use int, float, bool, str, list[float], PropertyBag, a NewType from "
            "deployer.interface.types, or register a dataclass with types.register_struct(cls)",
        )

    def sequence_of(self, element: TypeInfo) -> TypeInfo:
        """The list type of ``element`` (``array`` for double, else ``<name>s`` like 2.x ``ints``)."""
        if element is _DOUBLE:
            return self.by_name("array")
        name = f"{element.name}s"
        known = self._by_name.get(name)
        if isinstance(known, SequenceType) and known.element is element:
            return known
        return self.register(SequenceType(name, list, name, element=element))

    def for_value(self, value: object) -> TypeInfo:
        info = self._by_python.get(type(value))
        if info is not None and not info.is_sequence:
            return info
        if isinstance(value, (list, tuple)):
            return self._for_sequence(value)
        raise ConfigError(
            f"cannot infer a property type from {_describe(value)}",
            hint="pass type_info= explicitly, or register the class with types.register_struct(cls)",
        )

    def _for_sequence(self, value: list[Any] | tuple[Any, ...]) -> TypeInfo:
        if all(type(v) in (int, float) for v in value):
            return self.by_name("array")
        element = self.for_value(value[0])
        for item in value:
            if self.for_value(item) is not element:
                raise TypeMismatchError(
                    f"cannot infer one element type for a list mixing {element.name} and {_describe(item)}",
                    hint="pass type_info= explicitly",
                )
        return self.sequence_of(element)

    def is_sequence_bag(self, bag_type: str) -> bool:
        """Whether a struct of this type string holds a sequence (replaced whole, never merged)."""
        return bag_type in self._sequence_bag_types

    def names(self) -> list[str]:
        return list(self._order)


def _builtin_registry() -> TypeRegistry:
    registry = TypeRegistry()
    registry.register(IntType("int", int, "long"), aliases=("int32",))
    registry.register(IntType("uint", int, "ulong", lo=0, hi=2**32 - 1), annotations=(UInt,))
    registry.register(IntType("short", int, "short", lo=-(2**15), hi=2**15 - 1), annotations=(Short,))
    registry.register(IntType("ushort", int, "ushort", lo=0, hi=2**16 - 1), annotations=(UShort,))
    registry.register(IntType("llong", int, "llong", lo=-(2**63), hi=2**63 - 1), annotations=(LLong,))
    registry.register(IntType("ullong", int, "ullong", lo=0, hi=2**64 - 1), annotations=(ULLong,))
    registry.register(_DOUBLE)
    registry.register(FloatType("float", float, "float", limit=_FLOAT32_MAX), annotations=(Float32,))
    registry.register(BoolType("bool", bool, "boolean"))
    registry.register(StringType("string", str, "string"))  # before char: plain str means string
    registry.register(CharType("char", str, "char"), annotations=(Char,))
    registry.register(OctetType("octet", int, "octet"), aliases=("uchar",), annotations=(Octet,))
    registry.register(
        SequenceType("array", list, "array", element=_DOUBLE, aliases=("std::vector<double>",)),
        annotations=(list[float],),
    )
    return registry


types: TypeRegistry = _builtin_registry()

# The bag type and Property live in properties.py, which imports this module; importing it here
# (after everything above exists) registers 'PropertyBag' whichever of the two is imported first.
from deployer.interface import properties as _properties  # noqa: E402
