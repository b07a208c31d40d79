"""Attributes and constants: typed run-time values of a component; and properties seen as members.

An attribute keeps its value in a *store* (a dict) under a key.  For an attribute declared on a
component class the store is the component's own ``__dict__``, so ``self.the_attribute`` in
``update_hook`` is a plain instance-attribute read; the class-level slot only checks assignments
(see :mod:`deployer.interface.descriptors`).  The :class:`Attribute` object in the component's
``attributes()`` registry reads and writes the same entry, which makes it the "mirror" another
component holds: there is one value and any number of handles to it.

A value is replaced, never mutated in place, by :meth:`Attribute.set`; one dict store is atomic
under the GIL, so readers in other threads see the old or the new value, never a mix.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar, Generic, TypeVar

from deployer.errors import ConfigError
from deployer.interface.members import Member, TypedMember, convert_value, resolve_type
from deployer.interface.properties import Property
from deployer.interface.types import TypeInfo

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

T = TypeVar("T")


class ConstantError(ConfigError):
    """An assignment to a constant (from Python, a script or the console)."""


class Attribute(TypedMember, Generic[T]):
    """A named, typed value: ``Attribute("max", 5)``; the type comes from the value or ``type_info``."""

    kind: ClassVar[str] = "attribute"
    __slots__ = ("_key", "_store", "description", "name", "owner")

    def __init__(
        self,
        name: str,
        value: T,
        description: str = "",
        *,
        type_info: object = None,
        store: dict[str, Any] | None = None,
    ) -> None:
        self.name = name
        self.description = description
        self.owner: TaskContext | None = None
        info = resolve_type(type_info, value, f"{self.kind} {name!r}")
        self._set_type(info)
        self._store: dict[str, Any] = store if store is not None else {}
        self._key = name if store is not None else "value"
        self._store[self._key] = convert_value(info, value, f"{self.kind} {name!r}")

    def get(self) -> T:
        return self._store[self._key]  # type: ignore[no-any-return]

    def set(self, value: T) -> None:
        if type(value) is not self._exact:
            value = convert_value(self._info, value, self._label())
        self._store[self._key] = value

    @property
    def value(self) -> T:
        return self._store[self._key]  # type: ignore[no-any-return]

    @value.setter
    def value(self, value: T) -> None:
        self.set(value)

    def _attach(self, owner: TaskContext) -> None:
        self.owner = owner

    def _label(self) -> str:
        where = f"{self.owner.name}." if self.owner is not None else ""
        return f"{self.kind} {where}{self.name}"

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.get()!r}, type={self._info.name})"


class Constant(Attribute[T]):
    """An attribute that refuses assignment: scripts and the console may read it, never set it."""

    kind: ClassVar[str] = "constant"
    __slots__ = ()

    def set(self, value: T) -> None:
        raise constant_error(self.owner.name if self.owner is not None else None, self.name)


def constant_error(component: str | None, name: str) -> ConstantError:
    where = f" of component {component!r}" if component else ""
    return ConstantError(
        f"cannot assign to {name!r}{where}: it is a constant",
        hint="declare it as an Attribute if it must change at run time",
    )


class PropertyMember(Member):
    """A :class:`~deployer.interface.properties.Property` of the component's bag, seen as a member."""

    kind: ClassVar[str] = "property"
    __slots__ = ("property",)

    def __init__(self, prop: Property[Any]) -> None:
        self.property = prop

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.property.name

    @property
    def description(self) -> str:  # type: ignore[override]
        return self.property.description

    @property
    def type_name(self) -> str:
        return self.property.type_name

    @property
    def type_info(self) -> TypeInfo:
        return self.property.type_info

    def get(self) -> Any:
        return self.property.get()

    def set(self, value: Any) -> None:
        self.property.set(value)

    @property
    def value(self) -> Any:
        return self.property.get()

    def __repr__(self) -> str:
        return f"PropertyMember({self.property!r})"
