"""Properties and property bags: the configuration values of a component and of files.

A :class:`PropertyBag` keeps insertion order and allows duplicate and empty names, because
deployment files (which are CPF files) rely on both: several ``Import`` entries, unnamed ``Peers``
items, a second struct with the same component name that overrides the first.

The merge functions follow the Orocos ``PropertyBag`` semantics (refresh never creates, update
creates, copy duplicates), with one addition Orocos lacks: they are transactional.  Each first
builds a plan of every assignment and insertion, converting and checking all values, and only
then applies it, so a type mismatch found in the last entry leaves the first one untouched.

Same-named entries pair up by occurrence: the k-th ``A`` of the target with the k-th ``A`` of the
source, which for unnamed entries means "by position", as Orocos does for unnamed items.
Sequences (``array`` and friends) are replaced whole, never merged element by element, so a
shorter new list never leaves stale tail elements behind.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from operator import attrgetter
from typing import Any, ClassVar, Generic, TypeVar, cast

from deployer.errors import ConfigError, NameNotFoundError, SourceLocation, TypeMismatchError
from deployer.interface.types import TypeInfo, types

T = TypeVar("T")


class Property(Generic[T]):
    """A named, typed, described value.

    The name and type are fixed at construction (a bag indexes its properties by name); the
    value is checked by the type on every ``set``.
    """

    __slots__ = ("_convert", "_name", "_source", "_type_info", "_value", "description")

    _name: str
    _type_info: TypeInfo
    _value: T
    _convert: Callable[[object], Any]
    _source: SourceLocation | tuple[str, int] | None
    description: str

    def __init__(
        self,
        name: str,
        value: T,
        description: str = "",
        *,
        type_info: TypeInfo | str | None = None,
        source: SourceLocation | None = None,
    ) -> None:
        if type_info is None:
            info = types.for_value(value)
        elif isinstance(type_info, str):
            info = types.by_name(type_info)
        else:
            info = type_info
        self._name = name
        self._type_info = info
        self._convert = info.convert
        self.description = description
        self._source = source
        self._value = self._checked(value)

    @classmethod
    def trusted(
        cls,
        name: str,
        value: Any,
        type_info: TypeInfo,
        description: str = "",
        source: SourceLocation | tuple[str, int] | None = None,
    ) -> Property[Any]:
        """Build without converting ``value``: for readers whose values the type itself produced.

        ``source`` may be a ``(path, line)`` pair, made a SourceLocation only when first asked
        for: most properties read from a file are never blamed for anything.
        (``cpf_scanner`` inlines this for doubles: a new slot must be set there too.)
        """
        prop: Property[Any] = cls.__new__(cls)
        prop._name = name
        prop._type_info = type_info
        prop._convert = type_info.convert
        prop._value = value
        prop.description = description
        prop._source = source
        return prop

    def _checked(self, value: object) -> T:
        try:
            return cast(T, self._convert(value))
        except TypeMismatchError as exc:
            raise self._named(exc) from None

    def _named(self, exc: TypeMismatchError) -> TypeMismatchError:
        """The conversion error, saying which property refused the value and where it came from."""
        message = f"property {self._name!r}: {exc.message}"
        return TypeMismatchError(message, location=exc.location or self.source, hint=exc.hint)

    @property
    def name(self) -> str:
        return self._name

    @property
    def source(self) -> SourceLocation | None:
        where = self._source
        if type(where) is tuple:
            where = self._source = SourceLocation(where[0], where[1])
        return where  # type: ignore[return-value]

    @source.setter
    def source(self, where: SourceLocation | None) -> None:
        self._source = where

    @property
    def type_info(self) -> TypeInfo:
        return self._type_info

    @property
    def type_name(self) -> str:
        return self._type_info.name

    @property
    def value(self) -> T:
        return self._value

    @value.setter
    def value(self, value: T) -> None:
        self.set(value)

    def get(self) -> T:
        return self._value

    def set(self, value: T) -> None:
        # inlined rather than calling _checked: set() is on every component's hot path
        try:
            self._value = self._convert(value)
        except TypeMismatchError as exc:
            raise self._named(exc) from None

    def copy(self) -> Property[T]:
        info = self._type_info
        value = self._value if info.immutable else info.copy_value(self._value)
        return cast("Property[T]", Property.trusted(self._name, value, info, self.description, self._source))

    def refresh(self, other: Property[Any]) -> bool:
        """Take ``other``'s value if it fits this type (bags: member by member); else change nothing."""
        return _run(lambda plan: _plan_value(self, other, "", False, plan, update=False), raise_errors=False)

    def __repr__(self) -> str:
        return f"Property({self._name!r}, {self._value!r}, type={self._type_info.name})"


class PropertyBag:
    """An ordered collection of properties with a type string (``PropertyBag``, a struct name...).

    Lookup by name goes through an index of first occurrences, so loading a file into a bag of
    many thousands of properties stays linear.
    """

    __slots__ = ("_index", "_items", "type")

    __hash__: ClassVar[None] = None  # type: ignore[assignment]

    def __init__(self, type: str = "PropertyBag", properties: Iterable[Property[Any]] = ()) -> None:
        self.type = type
        self._items: list[Property[Any]] = []
        self._index: dict[str, Property[Any]] = {}
        for prop in properties:
            self.add(prop)

    def add(self, prop: Property[T]) -> Property[T]:
        if not isinstance(prop, Property):
            raise TypeError(f"a PropertyBag holds Property objects, not {type(prop).__name__}")
        self._items.append(prop)
        self._index.setdefault(prop._name, prop)
        return prop

    def remove(self, prop: Property[Any] | str) -> bool:
        """Remove one property (by identity, or the first with that name); False if absent."""
        target = self._index.get(prop) if isinstance(prop, str) else prop
        if target is None:
            return False
        for position, item in enumerate(self._items):
            if item is target:
                del self._items[position]
                break
        else:
            return False
        name = target._name
        if self._index.get(name) is target:
            del self._index[name]
            for item in self._items:
                if item._name == name:
                    self._index[name] = item
                    break
        return True

    def extend(self, props: Iterable[Property[Any]]) -> None:
        """Add many at once; cheaper per property than :meth:`add` for readers of large files."""
        new = list(props)
        if not set(map(type, new)) <= {Property}:  # the quick check; subclasses take the long way
            for prop in new:
                if not isinstance(prop, Property):
                    raise TypeError(f"a PropertyBag holds Property objects, not {type(prop).__name__}")
        self._items.extend(new)
        first = {prop._name: prop for prop in reversed(new)}  # reversed: the first occurrence wins
        if not self._index:
            self._index = first
            return
        index = self._index
        for name, prop in first.items():
            index.setdefault(name, prop)

    def find(self, name: str) -> Property[Any] | None:
        return self._index.get(name)

    def find_all(self, name: str) -> list[Property[Any]]:
        if name not in self._index:
            return []
        return [p for p in self._items if p._name == name]

    def get_path(self, path: str, sep: str = ".") -> Property[Any] | None:
        """Follow ``a.b.c`` through nested bags; a name that itself contains ``sep`` matches first."""
        chain = _walk(self, path, sep)
        return chain[-1] if chain else None

    def names(self) -> list[str]:
        return [p._name for p in self._items]

    def clear(self) -> None:
        self._items.clear()
        self._index.clear()

    def copy(self) -> PropertyBag:
        return PropertyBag(self.type, [p.copy() for p in self._items])

    def _refill(self, type_string: str, items: list[Property[Any]]) -> None:
        self.clear()
        self.type = type_string
        for prop in items:
            self.add(prop)

    def __iter__(self) -> Iterator[Property[Any]]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __eq__(self, other: object) -> bool:
        """Same type string, and pairwise the same names, type names and values (not descriptions)."""
        if not isinstance(other, PropertyBag):
            return NotImplemented
        if self.type != other.type or len(self._items) != len(other._items):
            return False
        return all(
            a._name == b._name and a._type_info.name == b._type_info.name and a._value == b._value
            for a, b in zip(self._items, other._items, strict=True)
        )

    def __repr__(self) -> str:
        return f"PropertyBag({self.type!r}, {self._items!r})"


@dataclass(frozen=True, eq=False)
class BagType(TypeInfo):
    """The type of a property whose value is itself a bag (a nested ``<struct>`` in a file)."""

    is_bag: ClassVar[bool] = True
    is_composite: ClassVar[bool] = True

    def convert(self, value: object) -> PropertyBag:
        if isinstance(value, PropertyBag):
            return value
        raise self.mismatch(value)

    def to_string(self, value: Any) -> str:
        return f"<{len(value)} properties of type {value.type}>"

    def default(self) -> PropertyBag:
        return PropertyBag()

    def copy_value(self, value: Any) -> Any:
        return cast(PropertyBag, value).copy()

    def to_bag(self, value: Any) -> PropertyBag:
        return cast(PropertyBag, value)

    def from_bag(self, bag: PropertyBag) -> Any:
        return bag


BAG_TYPE: TypeInfo = types.register(BagType("PropertyBag", PropertyBag, "PropertyBag"))


def decompose(prop: Property[Any]) -> Property[Any]:
    """The property as files see it: struct and sequence values become bags, recursively.

    Plain values are shared with ``prop`` (they are immutable); bags are new.
    """
    info = prop._type_info
    if not info.is_composite:
        return prop
    bag = info.to_bag(prop._value)
    flat = PropertyBag(bag.type, [decompose(p) for p in bag])
    return Property.trusted(prop._name, flat, BAG_TYPE, prop.description, prop.source)


def decompose_bag(bag: PropertyBag) -> PropertyBag:
    """A bag of plain values and nested bags only, ready to merge into or write as a file."""
    return PropertyBag(bag.type, [decompose(p) for p in bag])


# ---------------------------------------------------------------------------------------------
# Transactional merging


def _copy(prop: Property[Any]) -> Property[Any]:
    return prop.copy()


def _same(prop: Property[Any]) -> Property[Any]:
    return prop


class _Plan:
    """Everything a merge will change, collected while checking, applied only if all is well.

    ``take`` is how a source property enters the target: a copy, or (when the caller gives the
    source bag away, as a file just read) the property itself.
    """

    __slots__ = ("additions", "assigns", "refills", "retypes", "take")

    def __init__(self, take: Callable[[Property[Any]], Property[Any]] = _copy) -> None:
        self.take = take
        self.assigns: list[tuple[Property[Any], Any]] = []
        self.refills: list[tuple[PropertyBag, str, list[Property[Any]]]] = []
        self.additions: dict[int, tuple[PropertyBag, list[Property[Any]]]] = {}
        self.retypes: list[tuple[PropertyBag, str]] = []

    def added_to(self, bag: PropertyBag) -> list[Property[Any]]:
        """The list of properties to append to ``bag`` on commit."""
        entry = self.additions.get(id(bag))
        if entry is None:
            entry = self.additions[id(bag)] = (bag, [])
        return entry[1]

    def commit(self) -> None:
        for prop, value in self.assigns:
            prop._value = value
        for bag, type_string, items in self.refills:
            bag._refill(type_string, items)
        for bag, props in self.additions.values():
            bag.extend(props)
        for bag, type_string in self.retypes:
            bag.type = type_string


def _run(
    build: Callable[[_Plan], None], raise_errors: bool, take: Callable[[Property[Any]], Property[Any]] = _copy
) -> bool:
    plan = _Plan(take)
    try:
        build(plan)
    except ConfigError:
        if raise_errors:
            raise
        return False
    plan.commit()
    return True


_NAME = attrgetter("_name")


def _label(prefix: str, name: str) -> str:
    return prefix + (name or "<unnamed>")


class _Occurrences:
    """Finds the k-th property of a name in a bag; groups the bag only if a duplicate is asked for."""

    __slots__ = ("_bag", "_groups")

    def __init__(self, bag: PropertyBag) -> None:
        self._bag = bag
        self._groups: dict[str, list[Property[Any]]] | None = None

    def nth(self, name: str, k: int) -> Property[Any] | None:
        if k == 0:
            return self._bag._index.get(name)
        if self._groups is None:
            groups: dict[str, list[Property[Any]]] = {}
            for prop in self._bag._items:
                groups.setdefault(prop._name, []).append(prop)
            self._groups = groups
        same = self._groups.get(name)
        return same[k] if same is not None and len(same) > k else None


def _partners(bag: PropertyBag, other: PropertyBag) -> list[Property[Any] | None]:
    """For each property of ``bag``, the same-named one of ``other`` it pairs with, or None.

    Occurrences need counting only if ``bag`` repeats a name; most bags do not, and then one
    lookup per name, made in C, is all it takes.
    """
    if len(bag._index) == len(bag._items):
        return list(map(other._index.get, map(_NAME, bag._items)))
    found = _Occurrences(other)
    seen: dict[str, int] = {}
    partners: list[Property[Any] | None] = []
    for prop in bag._items:
        name = prop._name
        k = seen.get(name, 0)
        seen[name] = k + 1
        partners.append(found.nth(name, k))
    return partners


def _plan_refresh(
    target: PropertyBag,
    source: PropertyBag,
    strict: bool,
    plan: _Plan,
    prefix: str,
    where: SourceLocation | None,
) -> None:
    assigns = plan.assigns
    for tgt, src in zip(target._items, _partners(target, source), strict=True):
        if src is None:
            if strict:
                raise NameNotFoundError(
                    f"property {_label(prefix, tgt._name)!r} is missing",
                    location=where,
                    hint="add the entry, or use a non-strict read (updateProperties) that skips missing ones",
                )
            continue
        info = tgt._type_info
        if src._type_info is info and info.immutable:  # the common case, kept inline for speed
            assigns.append((tgt, src._value))
        else:
            _plan_value(tgt, src, prefix, strict, plan, update=False)


def _plan_update(target: PropertyBag, source: PropertyBag, plan: _Plan, prefix: str) -> None:
    take = plan.take
    if target.type != source.type:
        if target.type != "PropertyBag":
            plan.refills.append((target, source.type, [take(p) for p in source._items]))
            return
        plan.retypes.append((target, source.type))
    if not target._items:  # nothing to pair with (loading into a fresh bag): every entry is new
        if source._items:
            plan.added_to(target).extend(source._items if take is _same else map(take, source._items))
        return
    added: list[Property[Any]] | None = None
    for src, tgt in zip(source._items, _partners(source, target), strict=True):
        if tgt is None:
            if added is None:
                added = plan.added_to(target)
            added.append(take(src))
        else:
            _plan_value(tgt, src, prefix, False, plan, update=True)


def _plan_value(
    tgt: Property[Any], src: Property[Any], prefix: str, strict: bool, plan: _Plan, *, update: bool
) -> None:
    """Plan giving ``tgt`` the value of ``src``: recurse into bags, compose structs, check types."""
    info = tgt._type_info
    value = src._value
    label = _label(prefix, tgt._name)
    if info.is_bag:
        if not isinstance(value, PropertyBag):
            raise TypeMismatchError(
                f"{label!r} is a struct, got a simple {src.type_name} value",
                location=src.source,
                hint="write it as a <struct> with its members",
            )
        mine = cast(PropertyBag, tgt._value)
        if types.is_sequence_bag(value.type) or types.is_sequence_bag(mine.type):
            plan.refills.append((mine, value.type, [plan.take(p) for p in value._items]))
        elif update:
            _plan_update(mine, value, plan, label + ".")
        else:
            _plan_refresh(mine, value, strict, plan, label + ".", src.source)
        return
    if info.is_struct and isinstance(value, PropertyBag):
        plan.assigns.append((tgt, _compose_struct(tgt, value, label, strict, src.source)))
        return
    if src._type_info is info:
        plan.assigns.append((tgt, value if info.immutable else info.copy_value(value)))
        return
    try:
        if info.is_composite and isinstance(value, PropertyBag):
            new = info.from_bag(value)
        else:
            new = info.convert(value)
    except TypeMismatchError as exc:
        raise TypeMismatchError(
            f"{label!r} has type {info.name}, got {src.type_name}: {exc.message}",
            location=exc.location or src.source,
            hint=exc.hint or f"give the entry type {info.cpf_type} or a value that fits it",
        ) from None
    if new is value and not info.immutable:
        new = info.copy_value(new)
    plan.assigns.append((tgt, new))


def _compose_struct(
    tgt: Property[Any], bag: PropertyBag, label: str, strict: bool, where: SourceLocation | None
) -> Any:
    """A new struct value: the current one with the members ``bag`` has (all of them if strict)."""
    info = tgt._type_info
    if bag.type != info.name:
        raise TypeMismatchError(
            f"{label!r} has struct type {info.name!r}, got a struct of type {bag.type!r}",
            location=where,
            hint=f'set type="{info.name}" on the struct',
        )
    current = decompose(tgt).value
    sub = _Plan()
    _plan_refresh(current, bag, strict, sub, label + ".", where)
    sub.commit()
    try:
        return info.from_bag(current)
    except TypeMismatchError as exc:
        location = exc.location or where
        raise TypeMismatchError(f"{label!r}: {exc.message}", location=location, hint=exc.hint) from None


def _walk(bag: PropertyBag, path: str, sep: str) -> list[Property[Any]] | None:
    """The chain of properties from ``bag`` down to ``path``, or None if any link is missing."""
    direct = bag._index.get(path)
    if direct is not None or sep not in path:
        return [direct] if direct is not None else None
    chain: list[Property[Any]] = []
    current = bag
    parts = path.split(sep)
    for position, part in enumerate(parts):
        prop = current._index.get(part)
        if prop is None:
            return None
        chain.append(prop)
        if position < len(parts) - 1:
            if not isinstance(prop._value, PropertyBag):
                return None
            current = prop._value
    return chain


def refresh_properties(
    target: PropertyBag, source: PropertyBag, strict: bool = False, *, raise_errors: bool = False
) -> bool:
    """Give target's properties the values of same-named source ones; never creates any.

    Extra source entries are ignored; with ``strict`` a target property missing from ``source``
    fails the whole refresh.  Returns False (or raises a located ConfigError with
    ``raise_errors``) and changes nothing on failure.
    """
    return _run(lambda plan: _plan_refresh(target, source, strict, plan, "", None), raise_errors)


def update_properties(
    target: PropertyBag, source: PropertyBag, *, raise_errors: bool = False, consume: bool = False
) -> bool:
    """Update same-named target properties from source and add copies of the ones target lacks.

    As in Orocos, a target bag whose type string differs from the source's (and is not plain
    ``PropertyBag``) is rebuilt from the source; the target takes the source's type string.
    With ``consume`` the source's own properties move into the target instead of copies (for a
    source bag nobody uses afterwards, such as a file just read: it saves copying it).
    """
    return _run(
        lambda plan: _plan_update(target, source, plan, ""), raise_errors, _same if consume else _copy
    )


def copy_properties(target: PropertyBag, source: PropertyBag) -> None:
    """Append deep copies of all source properties to target, duplicates included."""
    copies = [p.copy() for p in source._items]
    for prop in copies:
        target.add(prop)


def _missing(path: str) -> NameNotFoundError:
    return NameNotFoundError(f"no property {path!r}", hint="check the name; nested members are written a.b.c")


def refresh_property(
    target: PropertyBag, source: PropertyBag, path: str, sep: str = ".", *, raise_errors: bool = False
) -> bool:
    """Refresh the single property at ``path`` (dotted) of target from the one at ``path`` in source."""

    def build(plan: _Plan) -> None:
        src = source.get_path(path, sep)
        tgt = target.get_path(path, sep)
        if src is None or tgt is None:
            raise _missing(path)
        prefix = path[: len(path) - len(tgt._name)]
        _plan_value(tgt, src, prefix, False, plan, update=False)

    return _run(build, raise_errors)


def update_property(
    target: PropertyBag, source: PropertyBag, path: str, sep: str = ".", *, raise_errors: bool = False
) -> bool:
    """Update the property at ``path`` in target from source, creating it and its parent bags."""

    def build(plan: _Plan) -> None:
        chain = _walk(source, path, sep)
        if chain is None:
            raise _missing(path)
        bag = target
        prefix = ""
        for position, link in enumerate(chain):
            mine = bag._index.get(link._name)
            if mine is None:
                plan.added_to(bag).append(_spine(chain[position:]))
                return
            if position == len(chain) - 1:
                _plan_value(mine, link, prefix, False, plan, update=True)
                return
            if not isinstance(mine._value, PropertyBag):
                message = f"{_label(prefix, mine._name)!r} is not a struct"
                raise TypeMismatchError(message, location=mine.source)
            bag = mine._value
            prefix += mine._name + sep

    return _run(build, raise_errors)


def _spine(chain: list[Property[Any]]) -> Property[Any]:
    """A copy of the last link of ``chain`` wrapped in fresh, otherwise empty, copies of its parents."""
    inner = chain[-1].copy()
    for parent in reversed(chain[:-1]):
        bag = PropertyBag(cast(PropertyBag, parent._value).type, [inner])
        inner = Property.trusted(parent._name, bag, BAG_TYPE, parent.description, parent.source)
    return inner
