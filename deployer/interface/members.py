"""What every member of a component's interface says about itself, and the registries holding them.

A member (property, attribute, constant, method, command, event, port, lifecycle operation) is
described by plain data, :class:`MemberInfo`: name, kind, type name, description, arguments and
return type.  The console, the scripting language, the deployer and remote proxies read only that
data, so a member living in another process can be reproduced from it.

Calls coming from Python are checked here too: :func:`checked_caller` builds, once per signature
shape, a small function with the member's own parameter names that converts each argument to its
declared type and then calls the target.  Python reports a wrong arity naming that function (whose
qualified name is ``Component.member``); a wrong type raises a :class:`TypeMismatchError` that
shows the expected signature.  An argument whose class is exactly the declared one (an ``int``
within its integer type's range) skips the conversion, which keeps a checked call within 2x of a
bare call.
"""

from __future__ import annotations

import builtins
import difflib
import inspect
import keyword
import threading
import types as types_
import typing
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Generic, TypeVar

from deployer.errors import ConfigError, DuplicateNameError, NameNotFoundError, TypeMismatchError
from deployer.interface.properties import BagType
from deployer.interface.types import BoolType, FloatType, IntType, StringType, StructType, TypeInfo, types

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

#: The type name scripts and the console show for "returns nothing".
VOID = "void"

#: Member kinds, as the console groups them.
KINDS = ("property", "attribute", "constant", "method", "operation", "command", "event", "port")


@dataclass(frozen=True)
class Argument:
    """One argument of a method, command or event: what the console prints after the signature."""

    name: str
    type_name: str
    description: str = ""


@dataclass(frozen=True)
class MemberInfo:
    """A member as data: enough for a console, a script compiler or a remote proxy."""

    name: str
    kind: str
    type_name: str
    description: str = ""
    arguments: tuple[Argument, ...] = ()
    return_type: str | None = None
    #: ports only: 'in', 'out' or 'inout'
    direction: str | None = None

    def signature(self) -> str:
        return signature_line(self.return_type or self.type_name, self.name, self.arguments)


def signature_line(return_name: str, name: str, arguments: Iterable[Argument]) -> str:
    """``bool the_command( string the_arg )``: the 1.6 console's spelling, for every kind of member."""
    inner = ", ".join(f"{a.type_name} {a.name}" for a in arguments)
    return f"{return_name} {name}( {inner} )"


class Member:
    """Base of every member object.  Subclasses set ``name``, ``kind`` and ``description``."""

    __slots__ = ()

    name: str
    kind: ClassVar[str]
    description: str

    @property
    def type_name(self) -> str:
        raise NotImplementedError

    @property
    def arguments(self) -> tuple[Argument, ...]:
        return ()

    @property
    def return_type(self) -> str | None:
        return None

    def describe(self) -> MemberInfo:
        return MemberInfo(
            self.name,
            self.kind,
            self.type_name,
            self.description,
            self.arguments,
            self.return_type,
            getattr(self, "direction", None),
        )

    def _attach(self, owner: TaskContext) -> None:
        """Called by the registry the member is added to; members needing their component override it."""


class SignedMember(Member):
    """A member called with arguments (methods, commands): it describes itself by its signature."""

    __slots__ = ()

    signature: Signature
    _arguments: tuple[Argument, ...]

    @property
    def type_name(self) -> str:
        return self.signature.return_name

    @property
    def arguments(self) -> tuple[Argument, ...]:
        return self._arguments

    @property
    def return_type(self) -> str:
        return self.signature.return_name


class TypedMember(Member):
    """A member holding values of one type (attributes, ports): the type and its fast-path check."""

    __slots__ = ("_convert", "_exact", "_info")

    _info: TypeInfo
    _exact: type
    _convert: Callable[[object], Any]

    def _set_type(self, info: TypeInfo) -> None:
        self._info = info
        self._exact = exact_type(info)
        self._convert = info.convert

    @property
    def type_info(self) -> TypeInfo:
        return self._info

    @property
    def type_name(self) -> str:
        return self._info.name


M = TypeVar("M", bound=Member)


def did_you_mean(name: str, candidates: Sequence[str]) -> str | None:
    close = difflib.get_close_matches(name, list(candidates), n=3)
    return f"did you mean {' or '.join(repr(c) for c in close)}?" if close else None


class MemberRegistry(Generic[M]):
    """The members of one kind of a component: ``add`` / ``get`` / ``remove`` by name.

    Writers replace the whole mapping (copy on write), so readers in other threads iterate a
    consistent snapshot without a lock.  Names are unique across all registries of a component;
    the component's ``claim`` callback enforces that.
    """

    __slots__ = ("_claim", "_items", "_label", "_lock", "_owner")

    def __init__(
        self, label: str, owner: TaskContext | None = None, claim: Callable[[str], None] | None = None
    ):
        self._label = label
        self._owner = owner
        self._claim = claim
        self._items: dict[str, M] = {}
        self._lock = threading.Lock()

    def add(self, member: M) -> M:
        name = member.name
        if not name:
            raise ConfigError(
                f"cannot add an unnamed {self._label} to {self._owner_name()}", hint="give it a name"
            )
        with self._lock:
            return self._add(name, member)

    def _add(self, name: str, member: M) -> M:
        if name in self._items:
            raise DuplicateNameError(
                f"{self._owner_name()} already has a {self._label} named {name!r}",
                hint="member names are unique within a component; choose another name",
            )
        if self._claim is not None:
            self._claim(name)
        if self._owner is not None:
            member._attach(self._owner)
        items = dict(self._items)
        items[name] = member
        self._items = items
        return member

    def get(self, name: str) -> M:
        member = self._items.get(name)
        if member is None:
            known = ", ".join(self._items) or "(none)"
            raise NameNotFoundError(
                f"{self._owner_name()} has no {self._label} {name!r}; its {self._label}s are: {known}",
                hint=did_you_mean(name, list(self._items)),
            )
        return member

    def find(self, name: str) -> M | None:
        return self._items.get(name)

    def remove(self, name: str) -> bool:
        with self._lock:
            if name not in self._items:
                return False
            items = dict(self._items)
            del items[name]
            self._items = items
            return True

    def names(self) -> list[str]:
        return list(self._items)

    def __iter__(self) -> Iterator[M]:
        return iter(tuple(self._items.values()))

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"<{self._label}s of {self._owner_name()}: {', '.join(self._items)}>"

    def _owner_name(self) -> str:
        return f"component {self._owner.name!r}" if self._owner is not None else "this registry"


# ---------------------------------------------------------------------------------------------
# Types of Python-declared signatures


class _Never:
    """A class no value has, so ``type(v) is _Never`` always sends ``v`` through the conversion."""


def exact_type(info: TypeInfo) -> type:
    """The class whose exact instances ``info.convert`` returns unchanged, or :class:`_Never`.

    Integers (ranges), chars (length) and sequences (elements) always convert; floats, strings,
    booleans, structs and bags pass as they are.
    """
    if isinstance(info, (StringType, BoolType, StructType, BagType)):
        return info.py_type
    if isinstance(info, FloatType) and info.limit is None:
        return info.py_type
    return _Never


def type_for(annotation: object, what: str) -> TypeInfo:
    """The registered type of an annotation, or a ConfigError saying which member needs it."""
    if isinstance(annotation, TypeInfo):
        return annotation
    try:
        return types.for_python(annotation)
    except ConfigError as exc:
        raise ConfigError(f"{what}: {exc.message}", hint=exc.hint) from None


@dataclass(frozen=True)
class Parameter:
    """A parameter of a Python-declared callable member, its type resolved."""

    name: str
    type_info: TypeInfo
    default: Any = inspect.Parameter.empty


@dataclass(frozen=True)
class Signature:
    """Parameters and return type of a member function, read once from its annotations."""

    parameters: tuple[Parameter, ...]
    return_type: TypeInfo | None  # None: returns nothing ("void")

    @property
    def return_name(self) -> str:
        return self.return_type.name if self.return_type is not None else VOID

    def arguments(self, docs: dict[str, str]) -> tuple[Argument, ...]:
        return tuple(Argument(p.name, p.type_info.name, docs.get(p.name, "")) for p in self.parameters)


def read_signature(fn: Callable[..., Any], what: str, *, skip_self: bool) -> Signature:
    """Resolve ``fn``'s parameters and return annotation to registered types.

    Every parameter and the return value must be annotated (``-> None`` for "returns nothing"),
    because scripts and the console need the types.
    """
    try:
        hints = typing.get_type_hints(fn)
    except Exception as exc:
        raise ConfigError(f"{what}: cannot resolve its type annotations: {exc}") from None
    params = list(inspect.signature(fn).parameters.values())
    if skip_self:
        if not params:
            raise ConfigError(f"{what} must take 'self'")
        params = params[1:]
    result: list[Parameter] = []
    for param in params:
        if param.kind not in (param.POSITIONAL_ONLY, param.POSITIONAL_OR_KEYWORD):
            raise ConfigError(
                f"{what}: parameter {param.name!r} is {param.kind.description}; members take plain "
                "positional parameters only",
                hint="declare each argument as a named parameter",
            )
        if param.name not in hints:
            raise ConfigError(
                f"{what}: parameter {param.name!r} has no type annotation",
                hint=f"annotate it, e.g. {param.name}: float",
            )
        info = type_for(hints[param.name], f"{what}, parameter {param.name!r}")
        result.append(Parameter(param.name, info, param.default))
    if "return" not in hints:
        raise ConfigError(f"{what} has no return annotation", hint="annotate it, e.g. -> bool, or -> None")
    ret = hints["return"]
    ret_info = None if ret is type(None) else type_for(ret, f"{what}, return value")
    return Signature(tuple(result), ret_info)


# ---------------------------------------------------------------------------------------------
# Checked callers
#
# A caller is a real function with the member's own parameter names, generated once per shape
# (as ``dataclasses`` does) because only a real function is both cheap to call and reports a wrong
# arity with the parameter names.  Its body is one test of every argument's exact class (and an
# integer's range) followed by the call of the target; anything else goes to ``_slow``, which
# converts every argument (an ``int`` for a ``double`` becomes a float) or raises the member's
# TypeMismatchError.  The values it needs are globals of the function, read with the interpreter's
# cheapest lookup: each caller gets its own small globals dict over the shared code object.

_CODES: dict[tuple[tuple[str, str], ...], types_.CodeType] = {}


def _fast_test(kind: str, name: str, i: int) -> str:
    """The fast-path condition of one argument; ``__class__`` is cheaper than ``type()`` here."""
    if kind == "int":
        return f"{name}.__class__ is int and _lo{i} <= {name} <= _hi{i}"
    return f"{name}.__class__ is _t{i}"


def _caller_code(shape: tuple[tuple[str, str], ...]) -> types_.CodeType:
    """The code of ``call(<names>)`` for ``shape`` = ((name, kind), ...), kinds 'exact' or 'int'."""
    code = _CODES.get(shape)
    if code is not None:
        return code
    names = ", ".join(name for name, _ in shape)
    test = " and ".join(f"({_fast_test(kind, name, i)})" for i, (name, kind) in enumerate(shape))
    source = f"def call({names}):\n"
    if test:
        source += f"    if {test}:\n        return _target({names})\n    return _slow({names})\n"
    else:
        source += "    return _target()\n"
    namespace: dict[str, Any] = {}
    exec(compile(source, f"<checked caller {names}>", "exec"), namespace)
    code = typing.cast("types_.FunctionType", namespace["call"]).__code__
    _CODES[shape] = code
    return code


def _python_names(parameters: Sequence[Parameter]) -> tuple[str, ...]:
    names = []
    for i, p in enumerate(parameters):
        ok = p.name.isidentifier() and not keyword.iskeyword(p.name) and not p.name.startswith("_")
        names.append(p.name if ok else f"arg{i}")
    return tuple(names)


class Label:
    """The ``Component.member`` text errors show; mutable because a member learns its component late."""

    __slots__ = ("caller", "text")

    def __init__(self, text: str) -> None:
        self.text = text
        self.caller: Callable[..., Any] | None = None

    def set(self, text: str) -> None:
        self.text = text
        if self.caller is not None:
            self.caller.__qualname__ = text
            self.caller.__name__ = text.rpartition(".")[2]


def checked_caller(
    label: Label,
    parameters: Sequence[Parameter],
    target: Callable[..., Any],
    signature_text: str,
) -> Callable[..., Any]:
    """A function that checks (or converts) each argument to its parameter's type and calls ``target``.

    The label (``Component.member``) is the function's qualified name, so Python's own arity
    error reads ``Hello.the_command() takes 1 positional argument but 2 were given``.
    """
    names = _python_names(parameters)
    glob: dict[str, Any] = {"__builtins__": builtins, "_target": target}
    shape: list[tuple[str, str]] = []
    converters: list[Callable[[object], Any]] = []
    defaults: list[Any] = []
    for i, (name, param) in enumerate(zip(names, parameters, strict=True)):
        info = param.type_info
        if isinstance(info, IntType):
            shape.append((name, "int"))
            glob[f"_lo{i}"], glob[f"_hi{i}"] = info.lo, info.hi
        else:
            shape.append((name, "exact"))
            glob[f"_t{i}"] = exact_type(info)
        converters.append(_converter(label, name, info, signature_text))
        if param.default is not inspect.Parameter.empty:
            defaults.append(param.default)
        elif defaults:
            raise ConfigError(
                f"{label.text}: parameter {name!r} without a default follows one with a default"
            )
    glob["_slow"] = _converting(target, tuple(converters))
    call = types_.FunctionType(_caller_code(tuple(shape)), glob, "call", tuple(defaults) or None)
    label.caller = call
    label.set(label.text)
    return call


def _converting(
    target: Callable[..., Any], converters: tuple[Callable[[object], Any], ...]
) -> Callable[..., Any]:
    """The slow path of a checked caller: convert every argument, then call."""

    def slow(*args: object) -> Any:
        return target(*[conv(arg) for conv, arg in zip(converters, args, strict=True)])

    return slow


def _converter(label: Label, arg: str, info: TypeInfo, signature_text: str) -> Callable[[object], Any]:
    convert = info.convert

    def conv(value: object) -> Any:
        try:
            return convert(value)
        except TypeMismatchError as exc:
            raise TypeMismatchError(
                f"{label.text}: argument {arg!r}: {exc.message}",
                hint=exc.hint or f"the signature is {signature_text}",
            ) from None

    return conv


def convert_arguments(label: str, parameters: Sequence[Parameter], args: Sequence[object]) -> list[Any]:
    """The script/console path: check the count, convert every argument (ints included)."""
    if len(args) != len(parameters):
        expected = ", ".join(f"{p.type_info.name} {p.name}" for p in parameters)
        plural = "s" if len(parameters) != 1 else ""
        raise TypeMismatchError(
            f"{label}( {expected} ) takes {len(parameters)} argument{plural}, got {len(args)}"
        )
    result = []
    for param, value in zip(parameters, args, strict=True):
        try:
            result.append(param.type_info.convert(value))
        except TypeMismatchError as exc:
            raise TypeMismatchError(
                f"{label}: argument {param.name!r}: {exc.message}", hint=exc.hint
            ) from None
    return result


def resolve_type(spec: object, example: object, what: str) -> TypeInfo:
    """A member's type from an explicit spec (TypeInfo, type name, annotation) or its initial value."""
    try:
        if spec is None:
            return types.for_value(example)
        if isinstance(spec, TypeInfo):
            return spec
        if isinstance(spec, str):
            return types.by_name(spec)
        return types.for_python(spec)
    except ConfigError as exc:
        raise type(exc)(f"{what}: {exc.message}", hint=exc.hint) from None


def convert_value(info: TypeInfo, value: object, what: str) -> Any:
    try:
        return info.convert(value)
    except TypeMismatchError as exc:
        raise TypeMismatchError(f"{what}: {exc.message}", hint=exc.hint) from None
