"""Connection policies and connections: the storage ports share.

A :class:`Connection` is one storage object that any number of writer and reader ports join.

* DATA: one :class:`DataSlot`.  A writer publishes a new one-element tuple ``(value,)`` in a single
  attribute store; readers load it in a single attribute load.  Each write makes a new tuple, so a
  reader tells a new sample from one it has seen by identity (``FlowStatus``): it keeps a reference
  to the last tuple it read, so that tuple cannot be freed and its identity cannot be reused.
* BUFFER / CIRCULAR_BUFFER: ``collections.deque(maxlen=size)`` queues.  BUFFER refuses a new sample
  when full (``Push`` returns False); CIRCULAR_BUFFER lets the deque drop the oldest.
  With ``buffer_policy`` SHARED (the RTT 1.x model, used for 1.x ports) all readers pop from one
  queue; otherwise each reader has its own queue and every writer feeds all of them (RTT 2.x).

Memory model.  Under CPython's GIL a reference store or load, ``deque.append`` and
``deque.popleft`` are each atomic, and a published sample tuple is never changed, so the hot paths
(write, read, push, pop) take no lock: a reader sees the previous or the next sample, never a torn
one.  A BUFFER's "full?" test and its append are two steps: two writers racing at the last free
place both append, and the deque's ``maxlen`` then drops the oldest sample instead of refusing the
newer one; the buffer never exceeds its size.  ``dropped`` counters are statistics and may miss a
count under such races.  Only changes of a connection's topology (join/leave), which rebuild the
ports' write paths, take a lock.  Values travel by
reference: a writer must not mutate an object after writing it (write a new one, or a copy); the
immutable types (numbers, strings, tuples, frozen dataclasses) are always safe.  A free-threaded
(no-GIL) interpreter would need locks on these paths.

Two ways to build connections, matching the two deployment dialects:

* RTT 1.x: a named connection that ports join: ``c = Connection(type_info, policy, name="C")``
  then ``c.join(port)`` for each port, or ``port_a.connect_to(port_b)`` (joins an existing one);
* RTT 2.x: :func:`connect` ``(out, in, policy)`` for each output/input pair.  Pairs that share a
  writer (or a reader) and a policy share one connection, so "every input to every output" gives
  one connection per output, as RTT 2.x's per-connection channels behave.

``lock_policy`` and ``pull`` are accepted and kept (files carry them); locally they change nothing.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import typing
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from deployer.core.logger import get_logger
from deployer.errors import ConfigError, SourceLocation, TypeMismatchError
from deployer.interface.properties import Property, PropertyBag
from deployer.interface.types import StructType, TypeInfo, types

if TYPE_CHECKING:
    from deployer.interface.ports import Port

_log = get_logger("Connection")

# Connection types, lock policies, push/pull and buffer policies: the script constants of RTT 2.x.
DATA = 0
BUFFER = 1
CIRCULAR_BUFFER = 2
UNBUFFERED = -1
UNSYNC = 0
LOCKED = 1
LOCK_FREE = 2
PUSH = False
PULL = True
UNSPECIFIED_BUFFER_POLICY = 0
PER_CONNECTION = 1
PER_INPUT_PORT = 2
PER_OUTPUT_PORT = 3
SHARED = 4

_TYPE_NAMES = {DATA: "DATA", BUFFER: "BUFFER", CIRCULAR_BUFFER: "CIRCULAR_BUFFER", UNBUFFERED: "UNBUFFERED"}
_LOCK_NAMES = {UNSYNC: "UNSYNC", LOCKED: "LOCKED", LOCK_FREE: "LOCK_FREE"}


@dataclass(frozen=True)
class ConnPolicy:
    """How a connection stores samples; the fields and defaults of the 2.x ``ConnPolicy`` struct."""

    type: int = DATA
    size: int = 0
    lock_policy: int = LOCK_FREE
    init: bool = False
    pull: bool = False
    transport: int = 0
    data_size: int = 0
    name_id: str = ""
    buffer_policy: int = UNSPECIFIED_BUFFER_POLICY
    mandatory: bool = False

    # -- the 2.x factory functions ----------------------------------------------------------
    @classmethod
    def data(cls, *, init: bool = False, lock_policy: int = LOCK_FREE) -> ConnPolicy:
        return cls(DATA, 0, lock_policy, init)

    @classmethod
    def buffer(cls, size: int, *, init: bool = False, lock_policy: int = LOCK_FREE) -> ConnPolicy:
        return cls(BUFFER, size, lock_policy, init).validate()

    @classmethod
    def circular_buffer(cls, size: int, *, init: bool = False, lock_policy: int = LOCK_FREE) -> ConnPolicy:
        return cls(CIRCULAR_BUFFER, size, lock_policy, init).validate()

    @property
    def buffered(self) -> bool:
        return self.type in (BUFFER, CIRCULAR_BUFFER)

    @property
    def shared(self) -> bool:
        return self.buffer_policy == SHARED

    def validate(self, location: SourceLocation | None = None) -> ConnPolicy:
        """Return self, or raise a ConfigError naming the bad field."""
        if self.type not in _TYPE_NAMES:
            raise ConfigError(
                f"ConnPolicy type {self.type} is not one of DATA (0), BUFFER (1), CIRCULAR_BUFFER (2), "
                "UNBUFFERED (-1)",
                location=location,
            )
        if self.buffered and self.size < 1:
            raise ConfigError(
                f"a {_TYPE_NAMES[self.type]} connection needs a size of at least 1, got {self.size}",
                location=location,
                hint="set the ConnPolicy's size field",
            )
        if self.size < 0:
            raise ConfigError(f"ConnPolicy size must not be negative, got {self.size}", location=location)
        if self.lock_policy not in _LOCK_NAMES:
            raise ConfigError(
                f"ConnPolicy lock_policy {self.lock_policy} is not one of UNSYNC (0), LOCKED (1), "
                "LOCK_FREE (2)",
                location=location,
            )
        if not 0 <= self.buffer_policy <= SHARED:
            raise ConfigError(
                f"ConnPolicy buffer_policy {self.buffer_policy} is not one of UnspecifiedBufferPolicy (0), "
                "PerConnection (1), PerInputPort (2), PerOutputPort (3), Shared (4)",
                location=location,
            )
        return self

    def describe(self) -> str:
        text = _TYPE_NAMES.get(self.type, str(self.type))
        if self.buffered:
            text += f"(size={self.size})"
        return text + (" init" if self.init else "")

    # -- property bags (deployment files) ---------------------------------------------------
    def to_bag(self) -> PropertyBag:
        """A ``ConnPolicy`` struct, fields in the order RTT 2.x writes them."""
        props: list[Property[Any]] = [Property(f.name, getattr(self, f.name)) for f in _FIELD_ORDER]
        return PropertyBag("ConnPolicy", props)

    @classmethod
    def from_bag(
        cls, bag: PropertyBag, *, strict: bool = True, location: SourceLocation | None = None
    ) -> ConnPolicy:
        """Compose from a ``ConnPolicy`` struct; missing fields keep their defaults.

        Integer fields take any integer type files use (``short``, ``long``...); boolean fields
        also take 0/1.  An unknown field is an error when ``strict`` (the default): a typo such
        as ``sise`` would otherwise silently give an unbuffered connection.
        """
        values: dict[str, Any] = {}
        for prop in bag:
            where = prop.source or location
            field = _FIELDS.get(prop.name)
            if field is None:
                if strict:
                    raise ConfigError(
                        f"ConnPolicy has no field {prop.name!r}",
                        location=where,
                        hint=f"the fields are: {', '.join(_FIELDS)}",
                    )
                continue
            values[prop.name] = _field_value(field, prop.value, where)
        return cls(**values).validate(location)


_FIELDS: dict[str, dataclasses.Field[Any]] = {f.name: f for f in dataclasses.fields(ConnPolicy)}
_ORDER = (
    "type",
    "init",
    "lock_policy",
    "pull",
    "size",
    "transport",
    "data_size",
    "name_id",
    "buffer_policy",
    "mandatory",
)
_FIELD_ORDER = tuple(_FIELDS[n] for n in _ORDER)


def _field_value(field: dataclasses.Field[Any], value: object, where: SourceLocation | None) -> Any:
    kind = field.type
    if kind == "int":
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif kind == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
    elif isinstance(value, str):
        return value
    raise TypeMismatchError(
        f"ConnPolicy field {field.name!r} takes a {kind} value, got {value!r}", location=where
    )


@dataclass(frozen=True, eq=False)
class ConnPolicyType(StructType):
    """``ConnPolicy`` as a registered struct type, so console and script members can take one.

    Bags compose through :meth:`ConnPolicy.from_bag` (its lenient integer fields, its refusal of
    unknown fields, its validation) and decompose in the 2.x field order.
    """

    immutable: ClassVar[bool] = True

    def convert(self, value: object) -> ConnPolicy:
        if isinstance(value, ConnPolicy):
            return value
        if isinstance(value, PropertyBag):
            return self.from_bag(value)
        raise self.mismatch(value)

    def default(self) -> ConnPolicy:
        return ConnPolicy()

    def to_bag(self, value: Any) -> PropertyBag:
        return typing.cast(ConnPolicy, value).to_bag()

    def from_bag(self, bag: PropertyBag) -> ConnPolicy:
        if bag.type != self.name:
            raise TypeMismatchError(
                f"expected a struct of type {self.name!r}, got one of type {bag.type!r}",
                hint=f'set type="{self.name}" on the struct',
            )
        return ConnPolicy.from_bag(bag)


def _register_conn_policy() -> TypeInfo:
    hints = typing.get_type_hints(ConnPolicy)
    members = tuple((f.name, types.for_python(hints[f.name])) for f in _FIELD_ORDER)
    return types.register(ConnPolicyType("ConnPolicy", ConnPolicy, "ConnPolicy", members=members))


CONN_POLICY_TYPE: TypeInfo = _register_conn_policy()


def legacy_policy(writer: Port | None) -> ConnPolicy:
    """The policy an RTT 1.x connection gets: a shared buffer sized by the writer, initialised."""
    if writer is not None and writer.model == "buffer":
        return ConnPolicy(BUFFER, max(1, writer.buffer_size), init=True, buffer_policy=SHARED)
    return ConnPolicy(DATA, init=True, buffer_policy=SHARED)


class DataSlot:
    """The storage of a data connection: ``sample`` is None or a fresh ``(value,)`` tuple per write."""

    __slots__ = ("sample",)

    def __init__(self, sample: tuple[Any] | None = None) -> None:
        self.sample = sample


Writer = Callable[[Any], bool]
_topology_lock = threading.RLock()


class Connection:
    """Storage shared by writer and reader ports.  See the module docstring for both dialects."""

    __slots__ = ("_queues", "_slot", "dropped", "name", "policy", "ports", "type_info")

    def __init__(self, type_info: TypeInfo, policy: ConnPolicy | None = None, *, name: str = "") -> None:
        policy = (policy or ConnPolicy()).validate()
        if policy.type == UNBUFFERED:
            raise ConfigError(
                f"connection {name or '(unnamed)'}: UNBUFFERED connections are streams to a transport, "
                "not local port connections",
                hint="use DATA, BUFFER or CIRCULAR_BUFFER",
            )
        self.type_info = type_info
        self.policy = policy
        self.name = name
        #: every member port, in joining order
        self.ports: tuple[Port, ...] = ()
        #: samples refused because a BUFFER was full
        self.dropped = 0
        self._slot = DataSlot()
        self._queues: dict[int, deque[Any]] = {}  # reader id -> queue (one shared queue: key 0)
        if policy.buffered and policy.shared:  # a 1.x buffer exists before any reader joins
            self._add_queue(None)

    @classmethod
    def between(
        cls, ports: Iterable[Port], policy: ConnPolicy | None = None, *, name: str = ""
    ) -> Connection:
        """One connection joining all ``ports``; its type is the first port's."""
        members = list(ports)
        if not members:
            raise ConfigError(f"connection {name or '(unnamed)'} needs at least one port")
        conn = cls(members[0].type_info, policy, name=name)
        try:
            for port in members:
                conn.join(port)
        except ConfigError:
            conn.disconnect()
            raise
        return conn

    # -- membership ----------------------------------------------------------------------------
    @property
    def buffered(self) -> bool:
        return self.policy.buffered

    def writers(self) -> tuple[Port, ...]:
        return tuple(p for p in self.ports if p.can_write)

    def readers(self) -> tuple[Port, ...]:
        return tuple(p for p in self.ports if p.can_read)

    def join(self, port: Port) -> Connection:
        """Add ``port``; raises TypeMismatchError or ConfigError (and changes nothing) if it cannot."""
        with _topology_lock:
            if port in self.ports:
                return self
            self._check_joinable(port)
            if port.can_write and self.policy.type == DATA and self._slot.sample is None and self.policy.init:
                has_value, value = port._initial_sample()
                if has_value:
                    self._slot.sample = (value,)
            if port.can_read and self.buffered:
                self._add_queue(port)
            self.ports = (*self.ports, port)
            port._connections = (*port._connections, self)
            self._refresh()
        return self

    def leave(self, port: Port) -> bool:
        with _topology_lock:
            if port not in self.ports:
                return False
            self.ports = tuple(p for p in self.ports if p is not port)
            port._connections = tuple(c for c in port._connections if c is not self)
            if not self.policy.shared:
                self._queues.pop(id(port), None)
            port._refresh()
            self._refresh()
        return True

    def disconnect(self) -> None:
        """Every port leaves; the connection is then empty and may be dropped."""
        for port in self.ports:
            self.leave(port)

    def _check_joinable(self, port: Port) -> None:
        label = self.label()
        if port.type_info != self.type_info:
            others = ", ".join(p.full_name for p in self.ports) or "no ports yet"
            raise TypeMismatchError(
                f"cannot connect port {port.full_name} ({port.type_info.name}) to connection {label} "
                f"of type {self.type_info.name} ({others})",
                hint="ports of one connection carry the same type",
            )
        if port.model is not None and (port.model == "buffer") != self.buffered:
            kind = "buffer" if port.model == "buffer" else "data"
            raise ConfigError(
                f"cannot connect {kind} port {port.full_name} to {self.policy.describe()} connection {label}",
                hint="RTT 1.x data ports take DATA connections, buffer ports BUFFER or CIRCULAR_BUFFER ones",
            )
        if not port.multi and port._connections:
            raise ConfigError(
                f"could not connect port {port.full_name} to connection {label}: it is already connected",
                hint="disconnect it first, or connect the other ports to its connection",
            )

    def _add_queue(self, port: Port | None) -> None:
        maxlen = self.policy.size  # BUFFER: a bound even when two writers race past the test
        if self.policy.shared:
            if 0 not in self._queues:
                self._queues[0] = deque(maxlen=maxlen)
        else:
            self._queues[id(port)] = deque(maxlen=maxlen)

    def queue_for(self, port: Port) -> deque[Any] | None:
        return self._queues.get(0 if self.policy.shared else id(port))

    def _refresh(self) -> None:
        for port in self.ports:
            port._refresh()

    # -- the write path ------------------------------------------------------------------------
    def wakers(self) -> tuple[Callable[[], None], ...]:
        """``engine.wake`` of each distinct engine owning an event reader of this connection."""
        engines = []
        for port in self.ports:
            if port.can_read and port.event and port.owner is not None:
                engine = port.owner.engine
                if engine not in engines:
                    engines.append(engine)
        return tuple(e.wake for e in engines)

    def fast_queue(self) -> tuple[deque[Any], int] | None:
        """``(queue, limit)`` when a writer may append directly: one queue and no event readers."""
        if not self.buffered or len(self._queues) != 1 or self.wakers():
            return None
        return next(iter(self._queues.values())), self._limit()

    def writer_function(self) -> Writer:
        """``write(value) -> bool`` for a writer of this connection, specialised to its topology."""
        wakers = self.wakers()
        if not self.buffered:
            return _data_writer(self._slot, wakers)
        return _buffer_writer(self, tuple(self._queues.values()), self._limit(), wakers)

    def _limit(self) -> int:
        """The length at which a writer refuses: the size for BUFFER; never for CIRCULAR_BUFFER."""
        return self.policy.size if self.policy.type == BUFFER else sys.maxsize

    # -- inspection ----------------------------------------------------------------------------
    def label(self) -> str:
        return repr(self.name) if self.name else f"({self.policy.describe()})"

    def value(self) -> Any:
        """The current data sample (None if none), or the next value to pop; for consoles."""
        if not self.buffered:
            sample = self._slot.sample
            return None if sample is None else sample[0]
        for queue in self._queues.values():
            if queue:
                try:
                    return queue[0]
                except IndexError:
                    return None
        return None

    def __repr__(self) -> str:
        names = ", ".join(p.full_name for p in self.ports)
        return f"<Connection {self.label()} {self.policy.describe()} {self.type_info.name}: {names}>"


def _data_writer(slot: DataSlot, wakers: tuple[Callable[[], None], ...]) -> Writer:
    if not wakers:

        def write(value: Any) -> bool:
            slot.sample = (value,)
            return True

        return write

    def write_and_wake(value: Any) -> bool:
        slot.sample = (value,)
        for wake in wakers:
            wake()
        return True

    return write_and_wake


def _buffer_writer(
    conn: Connection,
    queues: tuple[deque[Any], ...],
    limit: int,
    wakers: tuple[Callable[[], None], ...],
) -> Writer:
    if len(queues) == 1 and not wakers:
        queue = queues[0]

        def push(value: Any) -> bool:
            if len(queue) >= limit:
                conn.dropped += 1
                return False
            queue.append(value)
            return True

        return push

    def push_all(value: Any) -> bool:
        delivered = True
        for queue in queues:
            if len(queue) >= limit:
                conn.dropped += 1
                delivered = False
            else:
                queue.append(value)
        for wake in wakers:
            wake()
        return delivered

    return push_all


def _roles(a: Port, b: Port) -> tuple[Port, Port]:
    if a.can_write and b.can_read:
        return a, b
    if b.can_write and a.can_read:
        return b, a
    what = "write" if a.can_write else "read"
    raise ConfigError(
        f"cannot connect {a.full_name} to {b.full_name}: both are {what}-only ports",
        hint="a connection needs a port that writes and one that reads",
    )


def connect(out_port: Port, in_port: Port, policy: ConnPolicy | None = None, *, name: str = "") -> Connection:
    """Connect a writer to a reader (RTT 2.x ``out.connectTo(in, policy)``); returns the connection.

    Without a policy, RTT 1.x ports get the 1.x connection their writer asks for (its buffer
    size, its initial value) and other ports a DATA connection.  An already-connected 1.x port
    brings its connection: the other port joins it.  A buffer read by a 1.x port is shared by all
    its readers (the 1.x model) unless the policy names another ``buffer_policy``.
    """
    if not out_port.can_write:
        raise ConfigError(f"cannot connect {out_port.full_name} as the writer: it is a read-only port")
    if not in_port.can_read:
        raise ConfigError(f"cannot connect {in_port.full_name} as the reader: it is a write-only port")
    if out_port.type_info != in_port.type_info:
        raise TypeMismatchError(
            f"cannot connect {out_port.full_name} ({out_port.type_info.name}) to {in_port.full_name} "
            f"({in_port.type_info.name}): the port types differ",
            hint="connect ports that carry the same type",
        )
    with _topology_lock:
        for conn in out_port._connections:
            if in_port in conn.ports:
                return conn
        if not out_port.multi and out_port._connections:
            return out_port._connections[0].join(in_port)
        if not in_port.multi and in_port._connections:
            return in_port._connections[0].join(out_port)
        if policy is None:
            policy = legacy_policy(out_port) if not (out_port.multi and in_port.multi) else ConnPolicy()
        elif policy.buffered and policy.buffer_policy == UNSPECIFIED_BUFFER_POLICY and not in_port.multi:
            policy = dataclasses.replace(policy, buffer_policy=SHARED)  # 1.x readers share one buffer
        for conn in out_port._connections:
            if conn.policy == policy and conn.writers() == (out_port,):
                return conn.join(in_port)
        for conn in in_port._connections:
            if conn.policy == policy and conn.readers() == (in_port,):
                return conn.join(out_port)
        conn = Connection.between((out_port, in_port), policy, name=name)
    _log_created(conn, out_port, in_port)
    return conn


def connect_pair(a: Port, b: Port, policy: ConnPolicy | None = None) -> Connection:
    """RTT 1.x ``a.connectTo(b)``: whichever can write is the writer."""
    writer, reader = _roles(a, b)
    return connect(writer, reader, policy)


def _log_created(conn: Connection, writer: Port, reader: Port) -> None:
    log = writer.owner.log if writer.owner is not None else _log
    if conn.buffered:
        log.info(
            "Creating a BufferConnection from %s to %s with size %d",
            writer.name,
            reader.name,
            conn.policy.size,
        )
    else:
        log.info("Creating a DataConnection from %s to %s", writer.name, reader.name)
