"""Declaring a component's interface in its class body.

::

    class HelloWorld(TaskContext):
        the_property = Property("Hello World", "Hello World Description")
        the_attribute = Attribute("Hello World")
        the_constant = Constant("Hello World")
        the_data_port = DataPort(str, initial="World")
        the_event = Event(str, "Hello Event Description", the_data="The data of this event.")

        @method("Hello Method Description")
        def the_method(self) -> str: ...

        @command("Hello Command Description", the_arg="Use 'World' ...")
        def the_command(self, the_arg: str) -> bool: ...

The attribute name is the member's name.  Types come from the default value or the annotations
and are resolved when the class is created, so a bad declaration fails at import, naming the
class.  Each component instance then gets its own members:

* ``Property`` / ``Attribute`` / ``Constant`` here are *declarations*; each makes a runtime
  :class:`~deployer.interface.properties.Property` (in ``properties()``) or
  :class:`~deployer.interface.attributes.Attribute` (in ``attributes()``) per instance.
  ``self.the_property`` reads the Property's value through a C-level getter (``operator.
  attrgetter``); ``self.the_attribute`` is a plain instance-dict read (the class keeps only a
  checking ``__set__``); assigning either converts and checks the value; assigning a constant
  raises :class:`~deployer.interface.attributes.ConstantError`.
* Ports and events are declared with their runtime classes; each instance gets a clone, stored in
  its ``__dict__`` (a plain attribute read in ``update_hook``).
* ``@method`` / ``@command`` mark functions and return them unchanged, so ``self.the_method()`` is a
  plain call; the members in ``methods()`` / ``commands()`` call the instance's (possibly
  overridden) function.  A command's completion condition is ``condition=`` a function or the
  name of a method, taking the command's arguments, only the first, or none.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Generic, NoReturn, Self, TypeVar, overload

from deployer.errors import ConfigError
from deployer.interface import attributes as _attributes
from deployer.interface import properties as _properties
from deployer.interface.commands import Command, check_command_signature, condition_adapter
from deployer.interface.events import Event
from deployer.interface.members import Signature, convert_value, exact_type, read_signature, resolve_type
from deployer.interface.methods import Method
from deployer.interface.ports import Port
from deployer.interface.types import TypeInfo

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

T = TypeVar("T")
F = TypeVar("F", bound=Callable[..., Any])

_MARK = "__rtt_member__"


class Declaration:
    """A class-level declaration: resolved once per class, instantiated once per component."""

    name: str = ""

    def bind(self, owner: type, name: str) -> Declaration:
        """Resolve types for ``owner.name``; returns the declaration to keep (maybe a new one)."""
        raise NotImplementedError

    def accessor(self) -> object | None:
        """What the class attribute becomes (None: leave it as declared)."""
        return None

    def instantiate(self, component: TaskContext) -> None:
        raise NotImplementedError


class _ValueDeclaration(Declaration, Generic[T]):
    kind = ""

    def __init__(self, default: T, description: str = "", *extra: object, type_info: object = None) -> None:
        if extra:
            kind = type(self).__name__.removesuffix("Declaration")
            raise ConfigError(
                f"{kind}(default, description) declares a member in a class body; "
                f"got {2 + len(extra)} positional arguments",
                hint="for a member made at run time use component.add_property(name, value, description) "
                "(or add_attribute / add_constant), or deployer.interface.properties.Property",
            )
        self.default = default
        self.description = description
        self.type_spec = type_info
        self.info: TypeInfo | None = None

    def bind(self, owner: type, name: str) -> Declaration:
        what = f"{self.kind} {owner.__name__}.{name}"
        info = resolve_type(self.type_spec, self.default, what)
        self.default = convert_value(info, self.default, what)
        self.info = info
        self.name = name
        return self

    def _initial(self) -> Any:
        assert self.info is not None
        return self.info.copy_value(self.default)

    if TYPE_CHECKING:  # what the installed accessor does, as type checkers should see it

        @overload
        def __get__(self, component: None, owner: type | None = None) -> Self: ...
        @overload
        def __get__(self, component: object, owner: type | None = None) -> T: ...
        def __get__(self, component: object, owner: type | None = None) -> Any: ...
        def __set__(self, component: object, value: T) -> None: ...


class PropertyDeclaration(_ValueDeclaration[T]):
    """``Property(default, description="", type_info=None)`` in a component class body."""

    kind = "property"

    def accessor(self) -> object:
        key = _property_key(self.name)

        def set_value(component: Any, value: Any) -> None:
            component.__dict__[key].set(value)

        return property(operator.attrgetter(f"{key}._value"), set_value, doc=self.description or None)

    def instantiate(self, component: TaskContext) -> None:
        prop: _properties.Property[Any] = _properties.Property(
            self.name, self._initial(), self.description, type_info=self.info
        )
        component._add_property_object(prop)
        component.__dict__[_property_key(self.name)] = prop


def _property_key(name: str) -> str:
    return f"_rtt_property_{name}"


class _ValueSlot:
    """The class attribute of a declared attribute: checks assignments; reads go to the instance dict."""

    __slots__ = ("_convert", "_exact", "_info", "_name")

    def __init__(self, name: str, info: TypeInfo) -> None:
        self._name = name
        self._info = info
        self._exact = exact_type(info)
        self._convert = info.convert

    def __set__(self, component: Any, value: Any) -> None:
        store = component.__dict__
        if self._name not in store:
            raise ConfigError(
                f"cannot set {self._name!r} of {type(component).__name__} before TaskContext.__init__ ran",
                hint="call super().__init__(name) first in your __init__",
            )
        if type(value) is not self._exact:
            value = convert_value(self._info, value, f"attribute {component.name}.{self._name}")
        store[self._name] = value


class _ConstantSlot(_ValueSlot):
    __slots__ = ()

    def __set__(self, component: Any, value: Any) -> None:
        raise _attributes.constant_error(getattr(component, "name", None), self._name)


class AttributeDeclaration(_ValueDeclaration[T]):
    """``Attribute(default, description="", type_info=None)`` in a component class body."""

    kind = "attribute"
    _member = _attributes.Attribute
    _slot = _ValueSlot

    def accessor(self) -> object:
        assert self.info is not None
        return self._slot(self.name, self.info)

    def instantiate(self, component: TaskContext) -> None:
        member = self._member(
            self.name, self._initial(), self.description, type_info=self.info, store=component.__dict__
        )
        component.attributes().add(member)


class ConstantDeclaration(AttributeDeclaration[T]):
    """``Constant(value, description="")``: readable by scripts and the console, never assignable."""

    kind = "constant"
    _member = _attributes.Constant
    _slot = _ConstantSlot

    if TYPE_CHECKING:

        def __set__(self, component: object, value: NoReturn) -> None: ...  # type: ignore[override]


#: The names component classes use.  The classes are called ``...Declaration`` so that an error
#: about one used where a runtime Property belongs (``bag.add(...)``) says which is which.
Property = PropertyDeclaration
Attribute = AttributeDeclaration
Constant = ConstantDeclaration


# ---------------------------------------------------------------------------------------------
# Ports and events: declared with their runtime objects, cloned per component


class _TemplateDeclaration(Declaration):
    def __init__(self, template: Port | Event) -> None:
        self.template = template

    def bind(self, owner: type, name: str) -> Declaration:
        self.name = name
        if not self.template.name:
            self.template.name = name
        return self

    def instantiate(self, component: TaskContext) -> None:
        member = self.template.clone(self.name)
        component.__dict__[self.name] = member
        if isinstance(member, Port):
            component.ports().add(member)
        else:
            component.events().add(member)


# ---------------------------------------------------------------------------------------------
# Methods and commands


@dataclass(frozen=True)
class _CallableSpec:
    kind: str  # "method" | "command"
    description: str
    arg_docs: dict[str, str] = field(default_factory=dict)
    condition: Callable[..., Any] | str | None = None


class _CallableDeclaration(Declaration):
    def __init__(self, spec: _CallableSpec) -> None:
        self.spec = spec
        self.signature: Signature | None = None
        self.condition_name: str | None = None
        self.condition_params = 0

    def bind(self, owner: type, name: str) -> Declaration:
        bound = _CallableDeclaration(self.spec)  # one per class: an override re-reads its signature
        bound.name = name
        what = f"{self.spec.kind} {owner.__name__}.{name}"
        bound.signature = read_signature(getattr(owner, name), what, skip_self=True)
        unknown = set(self.spec.arg_docs) - {p.name for p in bound.signature.parameters}
        if unknown:
            raise ConfigError(f"{what}: describes unknown argument(s) {', '.join(sorted(unknown))}")
        if self.spec.kind == "command":
            check_command_signature(bound.signature, what)
            bound._bind_condition(owner, what)
        return bound

    def _bind_condition(self, owner: type, what: str) -> None:
        cond = self.spec.condition
        if cond is None:
            return
        if isinstance(cond, str):
            fn = getattr(owner, cond, None)
            if fn is None:
                raise ConfigError(
                    f"{what}: completion condition {cond!r} is not a method of {owner.__name__}"
                )
            self.condition_name = cond
        else:
            fn = cond
            self.condition_name = cond.__name__
            if getattr(owner, cond.__name__, None) is not cond:
                raise ConfigError(
                    f"{what}: the completion condition {cond.__name__!r} must be a method of "
                    f"{owner.__name__}",
                    hint="define it in the class body, or pass its name as a string",
                )
        self.condition_params = len(
            read_signature(fn, f"{what}, completion condition", skip_self=True).parameters
        )
        assert self.signature is not None
        condition_adapter(fn, len(self.signature.parameters), what, self.condition_params)  # checks the form

    def instantiate(self, component: TaskContext) -> None:
        assert self.signature is not None
        fn = getattr(component, self.name)
        spec = self.spec
        if spec.kind == "method":
            component.methods().add(
                Method(self.name, fn, spec.description, arg_docs=spec.arg_docs, signature=self.signature)
            )
            return
        condition = getattr(component, self.condition_name) if self.condition_name else None
        component.commands().add(
            Command(
                self.name,
                fn,
                condition,
                spec.description,
                arg_docs=spec.arg_docs,
                signature=self.signature,
                condition_params=self.condition_params,
            )
        )


@overload
def method(description: F, /) -> F: ...
@overload
def method(description: str = "", /, **arg_docs: str) -> Callable[[F], F]: ...
def method(description: Any = "", /, **arg_docs: str) -> Any:
    """Mark a component function as a method: ``@method("Reset the system.", x="The new x.")``."""
    if callable(description):
        return _mark(description, _CallableSpec("method", ""))
    spec = _CallableSpec("method", description, dict(arg_docs))
    return lambda fn: _mark(fn, spec)


def command(
    description: str = "", /, *, condition: Callable[..., Any] | str | None = None, **arg_docs: str
) -> Callable[[F], F]:
    """Mark a component function (returning bool) as a command run in the component's engine."""
    spec = _CallableSpec("command", description, dict(arg_docs), condition)
    return lambda fn: _mark(fn, spec)


def _mark(fn: F, spec: _CallableSpec) -> F:
    if not callable(fn):
        raise ConfigError(f"@{spec.kind} decorates a function, not {fn!r}")
    setattr(fn, _MARK, spec)
    return fn


# ---------------------------------------------------------------------------------------------
# Collecting a class's declarations


def collect(cls: type, inherited: dict[str, Declaration]) -> dict[str, Declaration]:
    """The ordered declarations of ``cls``: its bases' ones, then its own (overrides in place)."""
    result = dict(inherited)
    for name, value in list(vars(cls).items()):
        decl = _declaration_of(value, name, result)
        if decl is None:
            result.pop(name, None)  # a plain attribute shadows the inherited member
            continue
        bound = decl.bind(cls, name)
        result[name] = bound
        accessor = bound.accessor()
        if accessor is not None:
            setattr(cls, name, accessor)
    return result


def _declaration_of(value: object, name: str, inherited: dict[str, Declaration]) -> Declaration | None:
    if isinstance(value, Declaration):
        return value
    if isinstance(value, (Port, Event)):
        return _TemplateDeclaration(value)
    spec = getattr(value, _MARK, None)
    if isinstance(spec, _CallableSpec):
        return _CallableDeclaration(spec)
    known = inherited.get(name)
    if isinstance(known, _CallableDeclaration) and callable(value):
        return _CallableDeclaration(known.spec)  # an undecorated override keeps the member
    return None
