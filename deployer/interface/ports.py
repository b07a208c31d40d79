"""Data-flow ports: the RTT 1.x data and buffer ports, and the RTT 2.x input and output ports.

RTT 1.x semantics (seed manual, "Data Flow"):

========================  ==========================================================================
``WriteDataPort.Set(v)``  writes to the connection; unconnected it sets the initial value the
                          connection will be created with
``ReadDataPort.Get()``    the connection's current value; unconnected the type's default
``DataPort``              both; unconnected ``Get`` returns the initial value (or the last ``Set``)
``WriteBufferPort``       ``Push(v) -> bool`` (False when full or unconnected); ``Set(v)`` sets
                          the initial value; the buffer size is used when it creates a connection
``ReadBufferPort``        ``Pop() -> (ok, value)``: ``(False, None)`` when empty or unconnected
``BufferPort``            both
========================  ==========================================================================

Python spells them ``set`` / ``get`` / ``push`` / ``pop`` too (one table, :data:`_OPERATIONS`, gives
both names).  ``Pop`` returns a tuple because Python has no out-arguments; scripts see the Orocos
``bool Pop(T& Val)`` through :meth:`Port.operations`, whose ``Pop`` fills a holder (anything with
``set(value)``) and returns the bool.

RTT 2.x: :class:`OutputPort` ``write(v) -> WriteStatus``; :class:`InputPort` ``read() ->
(FlowStatus, value)`` with ``NoData`` (nothing ever arrived), ``OldData`` (the last value again)
or ``NewData``.  ``FlowStatus`` is an IntEnum whose NoData is 0, so ``if status:`` means "got a
sample".  A readable port declared with ``event=True`` wakes its component's engine whenever a
sample arrives, so a component on a NonPeriodicActivity runs ``update_hook`` per sample.

Every write converts the value to the port's type first (a cheap identity test for floats,
strings, booleans and structs), so a wrong value fails at the writer with the port's name.
See :mod:`deployer.interface.connections` for the memory model of the hot paths.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, TypeVar

from deployer.errors import ConfigError, TypeMismatchError
from deployer.interface.connections import (
    Connection,
    ConnPolicy,
    DataSlot,
    Writer,
    connect,
    connect_pair,
)
from deployer.interface.members import Argument, Parameter, Signature, TypedMember, type_for
from deployer.interface.methods import Method
from deployer.interface.types import TypeInfo, types

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

P = TypeVar("P", bound="Port")


class FlowStatus(IntEnum):
    NoData = 0
    OldData = 1
    NewData = 2


class WriteStatus(IntEnum):
    WriteSuccess = 0
    WriteFailure = 1
    NotConnected = 2


NoData, OldData, NewData = FlowStatus.NoData, FlowStatus.OldData, FlowStatus.NewData
WriteSuccess, WriteFailure, NotConnected = (
    WriteStatus.WriteSuccess,
    WriteStatus.WriteFailure,
    WriteStatus.NotConnected,
)

_NO_DATA: tuple[FlowStatus, Any] = (NoData, None)
_POP_FAILED: tuple[bool, Any] = (False, None)
_EMPTY_SLOT = DataSlot()  # what an unconnected reader reads; nobody ever writes it
_EMPTY_QUEUE: deque[Any] = deque()  # likewise for buffers
_NOT_SEEN = (object(),)  # what an input port "has seen" before its first read


class _Unset:
    def __repr__(self) -> str:
        return "<unset>"


_UNSET: Any = _Unset()


class Holder(Protocol):
    """What a script passes for an out-argument: a variable with ``set``."""

    def set(self, value: Any) -> None: ...


@dataclass(frozen=True)
class PortOp:
    """One operation of a port object, as scripts and the console see it.

    ``returns`` and the argument type use ``"T"`` for the port's type and ``"T&"`` for an
    out-argument of that type.
    """

    orocos: str
    python: str
    description: str
    returns: str | None = None
    arg: tuple[str, str, str] | None = None  # (name, description, "T" | "T&")
    script: str | None = None  # attribute implementing the script form, if not ``python``


_READY = PortOp("ready", "ready", "Check if this port is connected and ready for use.", "bool")
_BUFFER_INFO = (
    PortOp("size", "size", "Get the used size of the buffer.", "int"),
    PortOp("capacity", "capacity", "Get the capacity of the buffer.", "int"),
    PortOp("empty", "empty", "Inspect if the buffer is empty.", "bool"),
    PortOp("full", "full", "Inspect if the buffer is full.", "bool"),
    PortOp("clear", "clear", "Clear the contents of the buffer."),
)
_POP = PortOp(
    "Pop",
    "pop",
    "Pop a single value from the Buffer. Returns false if empty.",
    "bool",
    ("Val", "The value returned by argument.", "T&"),
    script="_pop_into",
)
_PUSH = PortOp(
    "Push",
    "push",
    "Push a single value in the Buffer. Returns false if full().",
    "bool",
    ("Val", "The value.", "T"),
)
_FRONT = PortOp(
    "front",
    "front",
    "Get the next to be popped value from the buffer. Returns default value if buffer is empty.",
    "T",
)


def _set_op(kind: str) -> PortOp:
    return PortOp(
        "Set", "set", f"Set the current value of this {kind}", None, ("Value", "The new value.", "T")
    )


def _get_op(kind: str) -> PortOp:
    return PortOp("Get", "get", f"Get the current value of this {kind}", "T")


#: Port class name -> the operations of its port object, in the order RTT 1.6 lists them.
_OPERATIONS: dict[str, tuple[PortOp, ...]] = {
    "ReadDataPort": (_READY, _get_op("Read Data Port")),
    "WriteDataPort": (_READY, _set_op("Write Data Port")),
    "DataPort": (_READY, _get_op("Data Port"), _set_op("Data Port")),
    "ReadBufferPort": (_READY, _POP, _FRONT, *_BUFFER_INFO),
    "WriteBufferPort": (_READY, _PUSH, *_BUFFER_INFO),
    "BufferPort": (_READY, _PUSH, _POP, _FRONT, *_BUFFER_INFO),
    "InputPort": (
        PortOp("connected", "connected", "Check if this port is connected.", "bool"),
        PortOp(
            "read",
            "read",
            "Reads a sample from the port.",
            "int",
            ("sample", "The sample read.", "T&"),
            script="_read_into",
        ),
    ),
    "OutputPort": (
        PortOp("connected", "connected", "Check if this port is connected.", "bool"),
        PortOp(
            "write", "write", "Writes a sample on the port.", "int", ("sample", "The sample to write.", "T")
        ),
    ),
}


@dataclass(frozen=True)
class _ReferenceType(TypeInfo):
    """An out-argument: accepts a holder (anything with ``set``) in place of a value."""

    def convert(self, value: object) -> Any:
        if callable(getattr(value, "set", None)):
            return value
        raise TypeMismatchError(f"expected a variable to store a {self.name} in, got {value!r}")


def port_type(spec: object, name: str | None) -> TypeInfo:
    what = f"port {name!r}" if name else "port"
    if isinstance(spec, str) and not isinstance(spec, TypeInfo):
        info = types.find(spec)
        if info is None:
            raise ConfigError(
                f"{what}: unknown type {spec!r}",
                hint="ports take the type first, e.g. DataPort(float, 'position', initial=1.0)",
            )
        return info
    return type_for(spec, what)


class Port(TypedMember):
    """Common part of every port: name, type, owner, connections.

    ``model`` is ``"data"`` or ``"buffer"`` for the 1.x ports (which join only connections of
    their model, and only one) and None for the 2.x ports (any policy, any number).
    """

    kind: ClassVar[str] = "port"
    direction: ClassVar[str]
    can_read: ClassVar[bool] = False
    can_write: ClassVar[bool] = False
    model: ClassVar[str | None] = None
    multi: ClassVar[bool] = False

    __slots__ = (
        "_cap",
        "_connections",
        "_last",
        "_local",
        "_ops",
        "_queue",
        "_reader",
        "_seen",
        "_seen_by",
        "_settings",
        "_sink",
        "_source",
        "_source_or_none",
        "_wakers",
        "_wconn",
        "_wq",
        "_write",
        "buffer_size",
        "description",
        "event",
        "name",
        "owner",
    )

    _write: Writer

    def __init__(
        self, type_spec: object, name: str | None = None, *, description: str = "", event: bool = False
    ):
        if event and not self.can_read:
            raise ConfigError(f"port {name!r}: only a port that reads can be an event port")
        info = port_type(type_spec, name)
        self.name = name or ""
        self.description = description
        self.event = event
        self.owner: TaskContext | None = None
        self._set_type(info)
        self._connections: tuple[Connection, ...] = ()
        self._ops: tuple[Method, ...] | None = None
        self._settings: dict[str, Any] = {"event": event} if self.can_read else {}
        self._local = DataSlot()
        self._source = _EMPTY_SLOT
        self._source_or_none: DataSlot | None = None
        self._queue = _EMPTY_QUEUE
        self._last: Any = _UNSET
        self._seen: tuple[Any] = _NOT_SEEN
        self._seen_by: dict[DataSlot, tuple[Any]] = {}  # the general read path's _seen, per slot
        self.buffer_size = 0
        # writer fast paths (see _refresh): a data slot to store into, or a queue to append to
        self._sink: DataSlot | None = None
        self._wq: deque[Any] | None = None
        self._cap = 0
        self._wconn: Connection | None = None
        self._wakers: tuple[Callable[[], None], ...] = ()

    # -- introspection ---------------------------------------------------------------------
    @property
    def full_name(self) -> str:
        return f"{self.owner.name}.{self.name}" if self.owner is not None else (self.name or "<unnamed port>")

    def operations(self) -> tuple[Method, ...]:
        """The port object's methods (``Get``, ``Set``, ``Push``, ``Pop``...), for scripts and the console."""
        if self._ops is None:
            self._ops = tuple(self._make_op(op) for op in _OPERATIONS[type(self)._op_table()])
        return self._ops

    @classmethod
    def _op_table(cls) -> str:
        for klass in cls.__mro__:
            if klass.__name__ in _OPERATIONS:
                return klass.__name__
        raise LookupError(cls.__name__)

    def _make_op(self, op: PortOp) -> Method:
        info = self._info
        named = {"T": info, "bool": types.by_name("bool"), "int": types.by_name("int")}
        params: tuple[Parameter, ...] = ()
        arguments: tuple[Argument, ...] = ()
        if op.arg is not None:
            arg_name, arg_doc, arg_type = op.arg
            arg_info = info if arg_type == "T" else _ReferenceType(info.name, object, info.cpf_type)
            params = (Parameter(arg_name, arg_info),)
            arguments = (Argument(arg_name, info.name, arg_doc),)
        signature = Signature(params, named[op.returns] if op.returns is not None else None)
        method = Method(
            op.orocos,
            getattr(self, op.script or op.python),
            op.description,
            signature=signature,
            arguments=arguments,
        )
        method._label.set(f"{self.full_name}.{op.orocos}")
        return method

    # -- connections ---------------------------------------------------------------------------
    def connected(self) -> bool:
        return bool(self._connections)

    def ready(self) -> bool:
        return bool(self._connections)

    @property
    def connection(self) -> Connection | None:
        conns = self._connections
        return conns[0] if conns else None

    def connections(self) -> tuple[Connection, ...]:
        return self._connections

    def connect_to(self, other: Port, policy: ConnPolicy | None = None) -> Connection:
        """RTT 1.x ``connectTo``: join ``other``'s connection, bring ours, or create one."""
        return connect_pair(self, other, policy)

    def disconnect(self) -> None:
        for conn in self._connections:
            conn.leave(self)

    def peek(self) -> Any:
        """What a reader would see now, without consuming it (consoles print it); None if nothing."""
        conn = self.connection
        if conn is not None:
            return conn.value()
        sample = self._local.sample
        return None if sample is None else sample[0]

    # -- copies ----------------------------------------------------------------------------------
    def clone(self: P, name: str | None = None) -> P:
        """An unconnected port like this one (each component gets a clone of a declared port)."""
        return type(self)(
            self._info,
            name if name is not None else self.name,
            description=self.description,
            **self._settings,
        )

    def anti_clone(self, name: str | None = None) -> Port:
        """The complementary port, as the TaskBrowser's ``.connect`` creates in itself."""
        kind, settings = self._anti()
        return kind(
            self._info, name if name is not None else self.name, description=self.description, **settings
        )

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        raise NotImplementedError

    # -- internals -------------------------------------------------------------------------------
    def _checked(self, value: object) -> Any:
        try:
            return self._convert(value)
        except TypeMismatchError as exc:
            raise TypeMismatchError(f"port {self.full_name}: {exc.message}", hint=exc.hint) from None

    def _initial_sample(self) -> tuple[bool, Any]:
        """The value a new data connection starts with when this port writes it."""
        return False, None

    def _refresh(self) -> None:
        """Re-derive the hot-path fields after a connection changed."""
        conns = self._connections
        if self.can_write:
            self._sink, self._wq, self._cap, self._wconn, self._wakers = None, None, 0, None, ()
            if not conns:
                self._write = self._write_unconnected
                if self.model == "data":
                    self._sink = self._local  # 1.x: an unconnected Set sets the initial value
            elif len(conns) == 1:
                conn = conns[0]
                self._write = conn.writer_function()
                self._wconn = conn
                if conn.buffered:
                    fast = conn.fast_queue()
                    if fast is not None:
                        self._wq, self._cap = fast
                else:
                    self._sink = conn._slot
                    self._wakers = conn.wakers()
            else:
                self._write = _fan_out(tuple(c.writer_function() for c in conns))
        if self.can_read:
            self._refresh_reader(conns)

    def _refresh_reader(self, conns: tuple[Connection, ...]) -> None:
        pass

    def _write_unconnected(self, value: Any) -> bool:
        return False

    def _wake(self) -> None:
        for wake in self._wakers:
            wake()

    def _refused(self) -> bool:
        """A BUFFER was full: count the dropped sample."""
        conn = self._wconn
        if conn is not None:
            conn.dropped += 1
        return False

    def _attach(self, owner: TaskContext) -> None:
        if self.owner is not None and self.owner is not owner:
            raise ConfigError(f"port {self.full_name} already belongs to component {self.owner.name!r}")
        self.owner = owner
        for conn in self._connections:  # event ports: the wakers depend on the owner
            conn._refresh()

    def describe_state(self) -> str:
        return "C" if self._connections else "U"

    def __repr__(self) -> str:
        state = "connected" if self._connections else "unconnected"
        return f"<{type(self).__name__} {self.full_name} {self._info.name} ({state})>"


def _fan_out(writers: tuple[Writer, ...]) -> Writer:
    def write_all(value: Any) -> bool:
        ok = True
        for write in writers:
            if not write(value):
                ok = False
        return ok

    return write_all


def _orocos_names(cls: type[P]) -> type[P]:
    """Give the class the Orocos spelling (``Get``, ``Push``...) of each operation in its table."""
    for op in _OPERATIONS.get(cls.__name__, ()):
        if op.orocos != op.python and hasattr(cls, op.python):
            setattr(cls, op.orocos, getattr(cls, op.python))
    return cls


# ---------------------------------------------------------------------------------------------
# RTT 1.x data ports


class _DataReading(Port):
    __slots__ = ()
    model: ClassVar[str | None] = "data"
    can_read: ClassVar[bool] = True

    def get(self) -> Any:
        sample = self._source.sample
        return self._info.default() if sample is None else sample[0]

    if TYPE_CHECKING:  # the Orocos spelling, set at class creation by _orocos_names
        Get = get

    def _refresh_reader(self, conns: tuple[Connection, ...]) -> None:
        if conns:
            self._source = conns[0]._slot
        else:
            self._source = self._local if self.can_write else _EMPTY_SLOT


class _DataWriting(Port):
    __slots__ = ()
    model: ClassVar[str | None] = "data"
    can_write: ClassVar[bool] = True

    def _init_writer(self, initial: Any) -> None:
        value = self._info.default() if initial is _UNSET else self._checked(initial)
        self._local.sample = (value,)
        self._settings["initial"] = value

    def set(self, value: Any) -> None:
        if type(value) is not self._exact:
            value = self._checked(value)
        sink = self._sink
        if sink is not None:
            sink.sample = (value,)
            if self._wakers:
                self._wake()
        else:
            self._write(value)

    if TYPE_CHECKING:  # the Orocos spelling, set at class creation by _orocos_names
        Set = set

    @property
    def initial(self) -> Any:
        sample = self._local.sample
        return None if sample is None else sample[0]

    def _write_unconnected(self, value: Any) -> bool:
        self._local.sample = (value,)
        return True

    def _initial_sample(self) -> tuple[bool, Any]:
        sample = self._local.sample
        return (False, None) if sample is None else (True, sample[0])


@_orocos_names
class ReadDataPort(_DataReading):
    """``ReadDataPort(float, "Data_R")``: reads the current value of a data connection."""

    __slots__ = ()
    direction: ClassVar[str] = "in"

    def __init__(
        self, type_spec: object, name: str | None = None, *, description: str = "", event: bool = False
    ):
        super().__init__(type_spec, name, description=description, event=event)
        self._refresh()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return WriteDataPort, {}


@_orocos_names
class WriteDataPort(_DataWriting):
    """``WriteDataPort(float, "Data_W", initial=1.0)``."""

    __slots__ = ()
    direction: ClassVar[str] = "out"

    def __init__(
        self, type_spec: object, name: str | None = None, *, initial: Any = _UNSET, description: str = ""
    ):
        super().__init__(type_spec, name, description=description)
        self._init_writer(initial)
        self._refresh()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return ReadDataPort, {}


@_orocos_names
class DataPort(_DataReading, _DataWriting):
    """``DataPort(float, "Data_RW", initial=1.0)``: reads and writes one data connection."""

    __slots__ = ()
    direction: ClassVar[str] = "inout"

    def __init__(
        self,
        type_spec: object,
        name: str | None = None,
        *,
        initial: Any = _UNSET,
        description: str = "",
        event: bool = False,
    ):
        super().__init__(type_spec, name, description=description, event=event)
        self._init_writer(initial)
        self._refresh()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return DataPort, {"initial": self._settings["initial"]}


# ---------------------------------------------------------------------------------------------
# RTT 1.x buffer ports


class _BufferCommon(Port):
    __slots__ = ()
    model: ClassVar[str | None] = "buffer"

    def _queue_now(self) -> deque[Any]:
        conn = self.connection
        if conn is None:
            return _EMPTY_QUEUE
        queue = conn.queue_for(self) if self.can_read else next(iter(conn._queues.values()), None)
        return queue if queue is not None else _EMPTY_QUEUE

    def size(self) -> int:
        return len(self._queue_now())

    def capacity(self) -> int:
        conn = self.connection
        return conn.policy.size if conn is not None else 0

    def empty(self) -> bool:
        return not self._queue_now()

    def full(self) -> bool:
        conn = self.connection
        return conn is not None and len(self._queue_now()) >= conn.policy.size

    def clear(self) -> None:
        self._queue_now().clear()


class _BufferReading(_BufferCommon):
    __slots__ = ()
    can_read: ClassVar[bool] = True

    def pop(self) -> tuple[bool, Any]:
        queue = self._queue
        if queue:
            try:
                return True, queue.popleft()
            except IndexError:  # another reader of a shared buffer took it
                pass
        return _POP_FAILED

    if TYPE_CHECKING:  # the Orocos spelling, set at class creation by _orocos_names
        Pop = pop

    def front(self) -> Any:
        queue = self._queue
        try:
            return queue[0]
        except IndexError:
            return self._info.default()

    def _pop_into(self, holder: Holder) -> bool:
        ok, value = self.pop()
        if ok:
            holder.set(value)
        return ok

    def _refresh_reader(self, conns: tuple[Connection, ...]) -> None:
        queue = conns[0].queue_for(self) if conns else None
        self._queue = queue if queue is not None else _EMPTY_QUEUE


class _BufferWriting(_BufferCommon):
    __slots__ = ()
    can_write: ClassVar[bool] = True

    def _init_writer(self, size: int, initial: Any) -> None:
        self._take_size(size, repr(self.name))
        if initial is not _UNSET:
            self._local.sample = (self._checked(initial),)
            self._settings["initial"] = self._local.sample[0]

    def push(self, value: Any) -> bool:
        if type(value) is not self._exact:
            value = self._checked(value)
        queue = self._wq
        if queue is not None:
            if len(queue) < self._cap:
                queue.append(value)
                return True
            return self._refused()
        return self._write(value)

    if TYPE_CHECKING:  # the Orocos spelling, set at class creation by _orocos_names
        Push = push

    def set(self, value: Any) -> None:
        """Set the initial value a connection created by this port starts with."""
        self._local.sample = (self._checked(value),)

    def set_buffer_size(self, size: int) -> None:
        """The size of the buffer this port will create; no effect on an existing connection."""
        self._take_size(size, self.full_name)

    def _take_size(self, size: int, port: str) -> None:
        if size < 1:
            raise ConfigError(f"buffer port {port}: the buffer size must be at least 1, got {size}")
        self.buffer_size = size
        self._settings["size"] = size


@_orocos_names
class ReadBufferPort(_BufferReading):
    """``ReadBufferPort(float, "SetPoint_X")``."""

    __slots__ = ()
    direction: ClassVar[str] = "in"

    def __init__(
        self, type_spec: object, name: str | None = None, *, description: str = "", event: bool = False
    ):
        super().__init__(type_spec, name, description=description, event=event)
        self._refresh()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return WriteBufferPort, {"size": 1}


@_orocos_names
class WriteBufferPort(_BufferWriting):
    """``WriteBufferPort(float, "Packet_1", size=15)``."""

    __slots__ = ()
    direction: ClassVar[str] = "out"

    def __init__(
        self,
        type_spec: object,
        name: str | None = None,
        *,
        size: int,
        initial: Any = _UNSET,
        description: str = "",
    ):
        super().__init__(type_spec, name, description=description)
        self._init_writer(size, initial)
        self._refresh()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return ReadBufferPort, {}


@_orocos_names
class BufferPort(_BufferReading, _BufferWriting):
    """``BufferPort(float, "Packet_2", size=30)``: pushes to and pops from one buffer."""

    __slots__ = ()
    direction: ClassVar[str] = "inout"

    def __init__(
        self,
        type_spec: object,
        name: str | None = None,
        *,
        size: int,
        initial: Any = _UNSET,
        description: str = "",
        event: bool = False,
    ):
        super().__init__(type_spec, name, description=description, event=event)
        self._init_writer(size, initial)
        self._refresh()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return BufferPort, {"size": self.buffer_size}


# ---------------------------------------------------------------------------------------------
# RTT 2.x ports


@_orocos_names
class OutputPort(Port):
    """``OutputPort(float, "position")``: ``write(v)`` to every connection, whatever its policy."""

    __slots__ = ()
    direction: ClassVar[str] = "out"
    can_write: ClassVar[bool] = True
    multi: ClassVar[bool] = True

    def __init__(self, type_spec: object, name: str | None = None, *, description: str = ""):
        super().__init__(type_spec, name, description=description)
        self._refresh()

    def write(self, value: Any) -> WriteStatus:
        if type(value) is not self._exact:
            value = self._checked(value)
        self._last = value
        sink = self._sink
        if sink is not None:
            sink.sample = (value,)
            if self._wakers:
                self._wake()
            return WriteSuccess
        queue = self._wq
        if queue is not None:
            if len(queue) < self._cap:
                queue.append(value)
                return WriteSuccess
            self._refused()
            return WriteFailure
        if not self._connections:
            return NotConnected
        return WriteSuccess if self._write(value) else WriteFailure

    def last_written(self) -> tuple[bool, Any]:
        last = self._last
        return (False, None) if last is _UNSET else (True, last)

    def connect_to(self, other: Port, policy: ConnPolicy | None = None) -> Connection:
        return connect(self, other, policy)

    def peek(self) -> Any:
        return None if self._last is _UNSET else self._last

    def _initial_sample(self) -> tuple[bool, Any]:
        return self.last_written()

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return InputPort, {}


@_orocos_names
class InputPort(Port):
    """``InputPort(float, "setpoint", event=True)``: ``status, value = port.read()``.

    One data connection (the common case) is read inline; the other topologies (none, a buffer,
    several) go through a reader chosen when the connections change.
    """

    __slots__ = ()
    direction: ClassVar[str] = "in"
    can_read: ClassVar[bool] = True
    multi: ClassVar[bool] = True

    _reader: Callable[[], tuple[FlowStatus, Any]]

    def __init__(
        self, type_spec: object, name: str | None = None, *, description: str = "", event: bool = False
    ):
        super().__init__(type_spec, name, description=description, event=event)
        self._refresh()

    def read(self) -> tuple[FlowStatus, Any]:
        """``(NewData, v)``, ``(OldData, v)`` (the last value again) or ``(NoData, None)``."""
        source = self._source_or_none
        if source is not None:
            sample = source.sample
            if sample is self._seen:
                return OldData, sample[0]
            if sample is not None:
                self._seen = sample
                return NewData, sample[0]
            return _NO_DATA
        return self._reader()

    def connect_to(self, other: Port, policy: ConnPolicy | None = None) -> Connection:
        return connect(other, self, policy)

    def _refresh_reader(self, conns: tuple[Connection, ...]) -> None:
        # What was read survives the change: the inline path's sample joins the per-slot record
        # (read again through any path it is OldData) and becomes the last value read.
        seen_by = self._seen_by
        inline = self._source_or_none
        if inline is not None and self._seen is not seen_by.get(inline, _NOT_SEEN):
            seen_by[inline] = self._seen
            self._last = self._seen[0]
        slots = {c._slot for c in conns if not c.buffered}
        self._seen_by = seen_by = {slot: seen for slot, seen in seen_by.items() if slot in slots}
        self._source_or_none = None
        if not conns:
            self._reader = self._read_nothing
        elif len(conns) > 1:
            self._reader = self._read_many
        elif conns[0].buffered:
            queue = conns[0].queue_for(self)
            self._queue = queue if queue is not None else _EMPTY_QUEUE
            self._reader = self._read_buffer
        else:
            slot = conns[0]._slot
            self._seen = seen_by.get(slot, _NOT_SEEN)
            self._source_or_none = slot

    def _read_nothing(self) -> tuple[FlowStatus, Any]:
        last = self._last
        return _NO_DATA if last is _UNSET else (OldData, last)

    def _read_buffer(self) -> tuple[FlowStatus, Any]:
        queue = self._queue
        if queue:
            try:
                value = queue.popleft()
            except IndexError:
                pass
            else:
                self._last = value
                return NewData, value
        return self._read_nothing()

    def _read_many(self) -> tuple[FlowStatus, Any]:
        """The first connection, in connecting order, with a sample not read yet (as RTT 2.x)."""
        seen_by = self._seen_by
        for conn in self._connections:
            if conn.buffered:
                queue = conn.queue_for(self)
                if queue:
                    try:
                        value = queue.popleft()
                    except IndexError:
                        continue
                    self._last = value
                    return NewData, value
            else:
                slot = conn._slot
                sample = slot.sample
                if sample is not None and sample is not seen_by.get(slot):
                    seen_by[slot] = sample
                    self._last = sample[0]
                    return NewData, sample[0]
        return self._read_nothing()

    def _read_into(self, holder: Holder) -> int:
        status, value = self.read()
        if status:
            holder.set(value)
        return int(status)

    def _anti(self) -> tuple[type[Port], dict[str, Any]]:
        return OutputPort, {}


PORT_CLASSES: tuple[type[Port], ...] = (
    ReadDataPort,
    WriteDataPort,
    DataPort,
    ReadBufferPort,
    WriteBufferPort,
    BufferPort,
    InputPort,
    OutputPort,
)
