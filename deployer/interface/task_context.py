"""TaskContext: a TaskCore with an interface (members in registries), peers and services.

Registries (``attributes()``, ``methods()``, ``commands()``, ``events()``, ``ports()``) hold
members by name; ``properties()`` is the component's root
:class:`~deployer.interface.properties.PropertyBag`.  Member names are unique across all of them
(scripts and the console address members by bare name), lifecycle operations included.
``members()`` lists everything as :class:`~deployer.interface.members.Member` objects whose
``describe()`` is plain data.

Declared members (class body, see :mod:`deployer.interface.descriptors`) are created in
``TaskContext.__init__``; a subclass must call ``super().__init__(name)`` before touching them.

Peers are the components this one knows by name (``add_peer`` one way, ``connect_peers`` both).
They are plain references: nothing here assumes a peer lives in this process beyond what its
members describe.
"""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

from deployer.core.engine import ExecutionEngine
from deployer.core.states import TaskState
from deployer.core.task_core import TaskCore
from deployer.errors import ConfigError, DuplicateNameError, NameNotFoundError
from deployer.interface import descriptors, services
from deployer.interface.attributes import Attribute, Constant, PropertyMember
from deployer.interface.commands import Command, CommandProcessor
from deployer.interface.connections import Connection, ConnPolicy
from deployer.interface.events import Event, EventProcessor
from deployer.interface.members import Member, MemberRegistry, did_you_mean
from deployer.interface.methods import Method, lifecycle_operations
from deployer.interface.ports import Port
from deployer.interface.properties import Property, PropertyBag

_P = TypeVar("_P", bound=Port)


class TaskContext(TaskCore):
    """A component: lifecycle (TaskCore), interface, peers.  Subclass it and declare members."""

    _rtt_declarations: ClassVar[dict[str, descriptors.Declaration]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        inherited: dict[str, descriptors.Declaration] = {}
        for base in reversed(cls.__mro__[1:]):
            inherited.update(base.__dict__.get("_rtt_declarations", {}))
        cls._rtt_declarations = descriptors.collect(cls, inherited)

    def __init__(
        self,
        name: str,
        initial_state: TaskState = TaskState.Stopped,
        *,
        engine: ExecutionEngine | None = None,
    ) -> None:
        super().__init__(name, initial_state, engine=engine)
        self._properties = PropertyBag()
        self._attributes: MemberRegistry[Attribute[Any]] = MemberRegistry("attribute", self, self._claim)
        self._methods: MemberRegistry[Method] = MemberRegistry("method", self, self._claim)
        self._commands: MemberRegistry[Command] = MemberRegistry("command", self, self._claim)
        self._events: MemberRegistry[Event] = MemberRegistry("event", self, self._claim)
        self._ports: MemberRegistry[Port] = MemberRegistry("port", self, self._claim)
        self._peers: dict[str, TaskContext] = {}
        self._services: dict[str, object] = {}
        CommandProcessor.of(self.engine)
        EventProcessor.of(self.engine)
        for operation in lifecycle_operations(self):
            self._methods.add(operation)
        for declaration in type(self)._rtt_declarations.values():
            declaration.instantiate(self)

    # -- registries -------------------------------------------------------------------------
    def properties(self) -> PropertyBag:
        return self._properties

    def attributes(self) -> MemberRegistry[Attribute[Any]]:
        return self._attributes

    def methods(self) -> MemberRegistry[Method]:
        return self._methods

    def commands(self) -> MemberRegistry[Command]:
        return self._commands

    def events(self) -> MemberRegistry[Event]:
        return self._events

    def ports(self) -> MemberRegistry[Port]:
        return self._ports

    def _registries(self) -> tuple[MemberRegistry[Any], ...]:
        return (self._attributes, self._methods, self._commands, self._events, self._ports)

    def _claim(self, name: str) -> None:
        """Refuse a name another member already has (registries call this before adding)."""
        if self._properties.find(name) is not None:
            taken = "property"
        else:
            found = next((r for r in self._registries() if name in r), None)
            if found is None:
                return
            taken = found.get(name).kind
        raise DuplicateNameError(
            f"component {self.name!r} already has a {taken} named {name!r}",
            hint="member names are unique within a component; choose another name",
        )

    # -- adding members at run time ---------------------------------------------------------------
    def add_property(
        self, name: str, value: Any, description: str = "", *, type_info: object = None
    ) -> Property[Any]:
        prop: Property[Any] = Property(name, value, description, type_info=type_info)  # type: ignore[arg-type]
        return self._add_property_object(prop)

    def _add_property_object(self, prop: Property[Any]) -> Property[Any]:
        self._claim(prop.name)
        return self._properties.add(prop)

    def add_attribute(
        self, name: str, value: Any, description: str = "", *, type_info: object = None
    ) -> Attribute[Any]:
        return self._attributes.add(Attribute(name, value, description, type_info=type_info))

    def add_constant(
        self, name: str, value: Any, description: str = "", *, type_info: object = None
    ) -> Constant[Any]:
        constant = Constant(name, value, description, type_info=type_info)
        self._attributes.add(constant)
        return constant

    def add_port(self, port: _P, description: str | None = None) -> _P:
        if description is not None:
            port.description = description
        self._ports.add(port)
        return port

    def add_event_port(self, port: _P, description: str | None = None) -> _P:
        """Add a reading port whose new samples wake this component's engine."""
        if not port.can_read:
            raise ConfigError(f"port {port.full_name}: only a port that reads can be an event port")
        self.add_port(port, description)
        # Only once added: a refused port is left as it was.  Clones are event ports too.
        port.event = port._settings["event"] = True
        for conn in port.connections():  # its connections' writers now wake this engine
            conn._refresh()
        return port

    # -- introspection ---------------------------------------------------------------------------
    def members(self) -> list[Member]:
        """Every member: properties, attributes and constants, methods and operations, commands,
        events, ports."""
        result: list[Member] = [PropertyMember(p) for p in self._properties]
        for registry in self._registries():
            result.extend(registry)
        return result

    def get_member(self, name: str) -> Member:
        prop = self._properties.find(name)
        if prop is not None:
            return PropertyMember(prop)
        for registry in self._registries():
            member = registry.find(name)
            if member is not None:
                return member  # type: ignore[no-any-return]
        names = [m.name for m in self.members()]
        raise NameNotFoundError(
            f"component {self.name!r} has no member {name!r}",
            hint=did_you_mean(name, names) or "list its members with members()",
        )

    # -- peers -----------------------------------------------------------------------------------
    def add_peer(self, peer: TaskContext, alias: str | None = None) -> bool:
        """Know ``peer`` by ``alias`` (default: its name); one way.  False if the name is taken."""
        key = alias or peer.name
        if peer is self or key in self._peers:
            return False
        self._peers = {**self._peers, key: peer}
        return True

    def connect_peers(self, peer: TaskContext) -> bool:
        """Make both components peers of each other; False (nothing changed) if either already is."""
        if peer is self or self.has_peer(peer.name) or peer.has_peer(self.name):
            return False
        self.add_peer(peer)
        peer.add_peer(self)
        return True

    def get_peer(self, name: str) -> TaskContext:
        peer = self._peers.get(name)
        if peer is None:
            known = ", ".join(self._peers) or "(none)"
            raise NameNotFoundError(
                f"component {self.name!r} has no peer {name!r}; its peers are: {known}",
                hint=did_you_mean(name, list(self._peers)),
            )
        return peer

    def has_peer(self, name: str) -> bool:
        return name in self._peers

    def remove_peer(self, name: str) -> bool:
        if name not in self._peers:
            return False
        peers = dict(self._peers)
        del peers[name]
        self._peers = peers
        return True

    def disconnect_peers(self, name: str) -> bool:
        """Remove ``name`` as a peer, and this component from its peers."""
        peer = self._peers.get(name)
        if peer is None:
            return False
        self.remove_peer(name)
        for alias, other in list(peer._peers.items()):
            if other is self:
                peer.remove_peer(alias)
        return True

    def peers(self) -> list[str]:
        return list(self._peers)

    # -- data flow between peers -----------------------------------------------------------------
    def connect_ports(self, peer: TaskContext) -> bool:
        """Connect each port to ``peer``'s port of the same name (RTT 1.x ``connectPorts``).

        Ports already connected to each other are left alone.  A pair that cannot be connected
        (types, directions, already connected elsewhere) is logged and makes the result False;
        the other pairs are still connected.
        """
        ok = True
        for port in self._ports:
            other = peer.ports().find(port.name)
            if other is None:
                continue
            try:
                port.connect_to(other)
            except ConfigError as exc:
                self.log.error(
                    "could not connect port %s to peer %s: %s", port.full_name, peer.name, exc.message
                )
                ok = False
                continue
            self.log.info("Connected Port %s to peer Task %s.", port.name, peer.name)
        return ok

    def connect_port(
        self,
        port_name: str,
        peer: TaskContext,
        peer_port: str | None = None,
        policy: ConnPolicy | None = None,
    ) -> Connection:
        """Connect one port to a peer's port (of the same name unless ``peer_port`` says otherwise)."""
        mine = self._ports.get(port_name)
        other = peer.ports().get(peer_port or port_name)
        return mine.connect_to(other, policy)

    # -- commands ------------------------------------------------------------------------------
    @property
    def command_queue_size(self) -> int:
        """How many commands this component's engine queues before refusing (NotAccepted)."""
        return CommandProcessor.of(self.engine).queue_size

    @command_queue_size.setter
    def command_queue_size(self, size: int) -> None:
        if size < 1:
            raise ConfigError(
                f"component {self.name!r}: a command queue holds at least 1 command, not {size}"
            )
        CommandProcessor.of(self.engine).queue_size = size

    # -- services --------------------------------------------------------------------------------
    def provides(self, service_name: str) -> object:
        """This component's instance of a service a higher layer registered (made on first use)."""
        service = self._services.get(service_name)
        if service is None:
            service = services.make_service(service_name, self)
            self._services = {**self._services, service_name: service}
        return service

    @property
    def marshalling(self) -> Any:
        """The marshalling service (read/write property files); needs ``import deployer.marshalling``."""
        return self.provides("marshalling")
