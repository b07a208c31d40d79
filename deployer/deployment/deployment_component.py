"""The DeploymentComponent: creates, wires, configures, starts, supervises and tears down components.

Pipeline of :meth:`DeploymentComponent.kick_start`::

    CPF file --parser--> DeploymentSpec --validate--> (every problem, or go on)
      load:      Import/Path/LoadLibrary in file order; create each component, a peer of the deployer
      configure: Peers; connections (pass 1); AutoConnect; then per component in file order:
                 inline Properties, property files, activity, AutoConf -> configure();
                 connections whose ports appeared in configure() (pass 2); prepare for real time
      start:     AutoStart -> start(), in file order; then supervision begins

The first failure stops the kick-start and everything this call brought up is taken down again
(stopped, cleaned up, unloaded, its connections undone), without AutoSave, so nothing that ran or
was saved before is damaged.  Shutdown stops, cleans up (AutoSave first) and unloads in reverse
load order, the latest kick-start first (OCL 2), bounded in time.

The Orocos operation names (``kickStart``, ``loadComponent``...) come from one table in
:mod:`deployer.deployment.operations`: they log errors and return False, while the Python names
raise :class:`~deployer.errors.ConfigError` (or return a bool where the contract says so).
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import NoReturn

from deployer.core.activity import Activity, SlaveActivity
from deployer.core.clock import REAL_CLOCK, Clock
from deployer.core.osrt import ORO_SCHED_RT, SCHEDULER_NAMES
from deployer.core.states import TaskState
from deployer.deployment.activities import build_activity
from deployer.deployment.dialects import DEFAULT_DIALECT, Dialect
from deployer.deployment.failures import capture_failures
from deployer.deployment.files import apply_property_file, in_context
from deployer.deployment.model import (
    EXISTING_COMPONENT_TYPES,
    ActivityKind,
    ActivitySpec,
    ComponentSpec,
    ConnectionSpec,
    DeploymentSpec,
    Directive,
    DirectiveSpec,
    PortSpec,
)
from deployer.deployment.operations import console_methods, install_orocos_names
from deployer.deployment.parser import parse_deployment
from deployer.deployment.plugins import ComponentRegistry
from deployer.deployment.supervisor import Health, Supervisor
from deployer.deployment.validate import validate_spec
from deployer.deployment.wiring import Link, plan_connection
from deployer.errors import ConfigError, NameNotFoundError
from deployer.interface.connections import Connection, ConnPolicy, connect
from deployer.interface.ports import Port
from deployer.interface.properties import update_properties
from deployer.interface.task_context import TaskContext
from deployer.marshalling import operations as property_files
from deployer.marshalling.reading import with_location

#: names that mean "the deployer itself" in a component struct (OCL 2 also accepts ``this``)
_SELF_NAMES = frozenset({"this"})
_LOAD_FAILED = "Failed to load a component: aborting kick-start."
_CONFIGURE_FAILED = "Failed to configure a component: aborting kick-start."
_START_FAILED = "Failed to start a component: aborting kick-start."
_TROUBLE = frozenset(
    {TaskState.FatalError, TaskState.RunTimeError, TaskState.RunTimeWarning, TaskState.PreOperational}
)


@dataclass
class _Loaded:
    """What the deployer knows of one component it manages."""

    component: TaskContext
    spec: ComponentSpec
    #: created by this deployer (unloading drops it); False for components that existed before
    created: bool
    #: the kick-start (OCL 2 "group") that loaded it
    group: int
    properties_loaded: bool = False
    started_in_group: int | None = None


@dataclass(frozen=True)
class _Made:
    """A connection a kick-start made, so a failed kick-start can undo it."""

    connection: Connection
    writer: Port
    reader: Port


class _AbortError(Exception):
    """A kick-start step failed; the errors are already recorded."""


def _peer(component: TaskContext, name: str) -> TaskContext | None:
    return component.get_peer(name) if component.has_peer(name) else None


class DeploymentComponent(TaskContext):
    """The deployer.  See the module docstring for the order of operations."""

    def __init__(
        self,
        name: str = "Deployer",
        *,
        registry: ComponentRegistry | None = None,
        dialect: Dialect = DEFAULT_DIALECT,
        clock: Clock | None = None,
        supervisor: Supervisor | None = None,
        prepare_realtime: bool = True,
    ) -> None:
        super().__init__(name)
        self.registry = registry if registry is not None else ComponentRegistry()
        self.dialect = dialect
        #: the clock of the periodic activities the deployer creates (a ManualClock in tests)
        self.clock = clock
        #: call :func:`deployer.core.rt.prepare_for_realtime` after configuration (gc.freeze)
        self.prepare_realtime = prepare_realtime
        #: problems of the last operation, each with its location where there is one
        self.errors: list[ConfigError] = []
        #: follows the components at run time; the service layer sets ``on_shutdown_request``
        self.supervisor = supervisor or Supervisor(clock=clock or REAL_CLOCK, name=f"{name}.Supervisor")
        #: OCL's ``Valid`` attribute: the last load gave a valid configuration
        self.valid = True
        self._loaded: dict[str, _Loaded] = {}
        self._group = 0
        self._made: dict[int, list[_Made]] = {}
        self._policy_specs: dict[str, ConnectionSpec] = {}
        #: connection name -> the ports every kick-start so far put in it
        self._conn_entries: dict[str, list[PortSpec]] = {}
        self._lock = threading.RLock()
        self._shutdown_step = ""
        self._realtime_prepared = False
        self._add_own_interface()

    # -- own interface ---------------------------------------------------------------------------
    def _add_own_interface(self) -> None:
        self.add_property(
            "RTT_COMPONENT_PATH",
            os.pathsep.join(self.registry.path),
            "Folders searched by Import for component modules (':' separated).",
        )
        self.add_property("AutoUnload", True, "Unload all components when the deployer is shut down.")
        self.add_constant("ORO_SCHED_RT", SCHEDULER_NAMES["ORO_SCHED_RT"], "Real-time scheduler.")
        self.add_constant("ORO_SCHED_OTHER", SCHEDULER_NAMES["ORO_SCHED_OTHER"], "Time-sharing scheduler.")
        for method in console_methods(self):
            self.methods().add(method)

    def _sync_own_properties(self) -> None:
        """Apply the deployer's own properties after a file set them (as a site file does)."""
        path = self.properties().find("RTT_COMPONENT_PATH")
        if path is not None and isinstance(path.value, str) and path.value:
            self.registry.add_path(path.value)

    # -- reporting -------------------------------------------------------------------------------
    def _report(self, error: ConfigError) -> None:
        self.errors.append(error)
        self.log.error("%s", error.render())

    def _report_all(self, errors: Iterable[ConfigError]) -> None:
        for error in errors:
            self._report(error)

    def _fail(self, errors: Sequence[ConfigError], message: str) -> NoReturn:
        self._report_all(errors)
        self.log.error("%s", message)
        raise _AbortError

    # -- queries ---------------------------------------------------------------------------------
    def component_names(self) -> list[str]:
        """Names of the managed components, in load order."""
        return list(self._loaded)

    def get_component(self, name: str) -> TaskContext:
        component = self._lookup(name)
        if component is None:
            raise self._not_found(name)
        return component

    def _not_found(self, name: str) -> NameNotFoundError:
        return NameNotFoundError(
            f"no component '{name}' in this deployment",
            hint=f"components: {', '.join(self._loaded) or '(none)'}",
        )

    def _lookup(self, name: str) -> TaskContext | None:
        if name == self.name or name in _SELF_NAMES:
            return self
        record = self._loaded.get(name)
        if record is not None:
            return record.component
        return _peer(self, name)

    def _record(self, name: str) -> _Loaded:
        record = self._loaded.get(name)
        if record is None:
            raise self._not_found(name)
        return record

    def status_line(self) -> str:
        """One line: ``3 components: 2 Running, 1 FatalError (Plant)``; names for troubled states."""
        records = list(self._loaded.values())
        if not records:
            return "0 components"
        by_state: dict[TaskState, list[str]] = {}
        for record in records:
            by_state.setdefault(record.component.get_task_state(), []).append(record.component.name)
        parts = []
        for state in sorted(by_state, reverse=True):
            names = by_state[state]
            text = f"{len(names)} {state.name}"
            if state in _TROUBLE:
                shown = ", ".join(names[:3]) + (f", +{len(names) - 3} more" if len(names) > 3 else "")
                text += f" ({shown})"
            parts.append(text)
        noun = "component" if len(records) == 1 else "components"
        return f"{len(records)} {noun}: " + ", ".join(parts)

    def health(self) -> Health:
        return self.supervisor.health()

    # -- types and imports -----------------------------------------------------------------------
    def get_component_types(self) -> list[str]:
        return self.registry.type_names()

    def display_component_types(self) -> None:
        print("I can create the following component types:")
        for name in self.get_component_types() or ["(none)"]:
            print(f"   {name}")

    def import_(self, target: str, base_dir: str | None = None) -> None:
        self.registry.import_(target, base_dir)

    def path(self, dirs: str, base_dir: str | None = None) -> None:
        self.registry.add_path(dirs, base_dir)
        prop = self.properties().find("RTT_COMPONENT_PATH")
        if prop is not None:
            prop.value = os.pathsep.join(self.registry.path)

    def load_library(self, name: str, base_dir: str | None = None) -> None:
        self.registry.load_library(name, base_dir)

    def _run_directives(self, directives: Sequence[DirectiveSpec]) -> list[ConfigError]:
        errors: list[ConfigError] = []
        for directive in directives:
            try:
                if directive.kind is Directive.IMPORT:
                    self.import_(directive.value, directive.base_dir)
                elif directive.kind is Directive.PATH:
                    self.path(directive.value, directive.base_dir)
                else:
                    self.load_library(directive.value, directive.base_dir)
            except ConfigError as exc:
                errors.append(with_location(exc, directive.location))
        return errors

    # -- one component at a time -----------------------------------------------------------------
    def load_component(self, name: str, type_name: str) -> TaskContext:
        """Create a component and make it a peer of the deployer (OCL ``loadComponent``)."""
        if self._lookup(name) is not None:
            raise ConfigError(
                f"a component named '{name}' already exists", hint="choose another name, or unload it first"
            )
        if type_name in EXISTING_COMPONENT_TYPES:
            raise ConfigError(f"cannot create '{name}': {type_name} is not a component type")
        component = self.registry.create(type_name, name)
        self._adopt(component, ComponentSpec(name, type_name, None), created=True, group=self._group)
        return component

    def _adopt(self, component: TaskContext, spec: ComponentSpec, *, created: bool, group: int) -> _Loaded:
        record = _Loaded(component, spec, created, group)
        self._loaded[component.name] = record
        if not self.has_peer(component.name):
            self.add_peer(component)
            self.log.info("Adding %s as new peer:  OK.", component.name)
        return record

    def unload_component(self, name: str) -> None:
        record = self._record(name)
        if record.component.is_active():
            raise ConfigError(
                f"cannot unload '{name}': it is {record.component.get_state_name()}",
                hint="stop it first (stopComponent)",
            )
        self._unload(record)

    def _unload(self, record: _Loaded) -> None:
        component = record.component
        self.supervisor.unwatch(component)
        self._loaded.pop(component.name, None)
        for name, members in list(self._conn_entries.items()):
            members[:] = [e for e in members if e.component != component.name]
            if not members:
                del self._conn_entries[name]
        if not record.created:
            self.log.info("Keeping info on %s", component.name)
            return
        for port in component.ports():
            connections = port.connections()
            port.disconnect()
            for conn in connections:  # a connection left without writer or reader is dropped
                if not conn.readers() or not conn.writers():
                    conn.disconnect()
        for other in [*self._loaded.values()]:
            if _peer(other.component, component.name) is component:
                other.component.remove_peer(component.name)
        if _peer(self, component.name) is component:
            self.remove_peer(component.name)
        activity = component.activity
        if activity is not None and not activity.is_running():
            component.set_activity(None)
        self.log.info("Unloaded %s", component.name)

    def configure_component(self, name: str) -> bool:
        record = self._record(name)
        self.errors = []
        try:
            activities = self._activities([record])
            self._configure_one(record, activities.get(name))
        except _AbortError:
            return False
        return True

    def start_component(self, name: str) -> bool:
        return self._record(name).component.start()

    def stop_component(self, name: str) -> bool:
        return self._record(name).component.stop()

    # -- peers and ports by name (the Orocos operations; TaskContext forms still work) -----------
    def add_peer(self, peer: TaskContext | str, alias: str | None = None) -> bool:
        """``add_peer(component)`` as any TaskContext, or OCL's ``addPeer(From, To)`` by names."""
        if isinstance(peer, str):
            if alias is None:
                raise ConfigError("addPeer needs two component names (From, To)")
            return self.get_component(peer).add_peer(self.get_component(alias))
        return super().add_peer(peer, alias)

    def connect_peers(self, peer: TaskContext | str, other: str | None = None) -> bool:
        """``connect_peers(component)``, or OCL's ``connectPeers(One, Two)`` by names."""
        if isinstance(peer, str):
            if other is None:
                raise ConfigError("connectPeers needs two component names")
            one, two = self.get_component(peer), self.get_component(other)
            one.add_peer(two)
            two.add_peer(one)
            return True
        return super().connect_peers(peer)

    def connect_ports(self, peer: TaskContext | str, other: str | None = None) -> bool:
        """``connect_ports(component)``, or OCL's ``connectPorts(One, Two)`` by names."""
        if isinstance(peer, str):
            if other is None:
                raise ConfigError("connectPorts needs two component names")
            return self.get_component(peer).connect_ports(self.get_component(other))
        return super().connect_ports(peer)

    def connect(self, port_one: str, port_two: str, policy: ConnPolicy | None = None) -> None:
        """Connect ``comp.port`` to ``comp.port``; the writer is whichever of the two writes."""
        a, b = self._port_by_path(port_one), self._port_by_path(port_two)
        writer, reader = (a, b) if a.can_write and b.can_read else (b, a)
        connect(writer, reader, policy)

    def _port_by_path(self, path: str) -> Port:
        comp_name, _, port_name = path.rpartition(".")
        if not comp_name:
            raise ConfigError(f"'{path}' is not a port path", hint="write component.port")
        return self.get_component(comp_name).ports().get(port_name)

    # -- activities by operation -------------------------------------------------------------------
    def set_activity_of(self, name: str, period: float, priority: int, scheduler: int | str) -> None:
        spec = ActivitySpec(ActivityKind.ACTIVITY, float(period), int(priority), _sched(scheduler))
        self._set_activity(name, spec)

    def set_periodic_activity(self, name: str, period: float, priority: int, scheduler: int | str) -> None:
        if not float(period) > 0:
            raise ConfigError(f"a PeriodicActivity needs a period > 0 s, got {period}")
        spec = ActivitySpec(ActivityKind.PERIODIC, float(period), int(priority), _sched(scheduler))
        self._set_activity(name, spec)

    def set_non_periodic_activity(self, name: str, priority: int, scheduler: int | str) -> None:
        self._set_activity(
            name, ActivitySpec(ActivityKind.NON_PERIODIC, 0.0, int(priority), _sched(scheduler))
        )

    def set_slave_activity(self, name: str, period: float) -> None:
        self._set_activity(name, ActivitySpec(ActivityKind.SLAVE, float(period)))

    def set_sequential_activity(self, name: str) -> None:
        self._set_activity(name, ActivitySpec(ActivityKind.SEQUENTIAL))

    def set_master_slave_activity(self, master: str, slave: str) -> None:
        self._set_activity(slave, ActivitySpec(ActivityKind.SLAVE, master=master))

    def _set_activity(self, name: str, spec: ActivitySpec) -> None:
        component = self.get_component(name)
        if component.is_active():
            raise ConfigError(
                f"cannot change the activity of '{name}' while it is {component.get_state_name()}"
            )
        master = self.get_component(spec.master).activity if spec.master is not None else None
        activity = self._make_activity(component, spec, master)
        if not component.set_activity(activity):
            raise ConfigError(f"could not set the activity of '{name}'")

    def _make_activity(self, component: TaskContext, spec: ActivitySpec, master: Activity | None) -> Activity:
        if spec.master is not None:
            if master is None:
                raise ConfigError(
                    f"Master '{spec.master}' of the SlaveActivity of '{component.name}' has no activity",
                    location=spec.location,
                    hint=f"give '{spec.master}' an activity",
                )
            owner = self.get_component(spec.master)
            if not owner.has_peer(component.name):
                owner.add_peer(component)  # OCL: the slave becomes a peer of its master
        try:
            return build_activity(spec, clock=self.clock, master=master)
        except ValueError as exc:
            raise ConfigError(f"the activity of '{component.name}': {exc}", location=spec.location) from None

    # -- kick-start --------------------------------------------------------------------------------
    def kick_start(self, path: str) -> bool:
        """Load, configure and start the components of ``path``; on failure undo this call's work."""
        with self._lock:
            self.errors = []
            self._group += 1
            group = self._group
            try:
                records = self._load(path, group)
                if records:
                    self._configure(records, group)
                    self._start(records, group)
            except _AbortError:
                self._undo(group)
                return False
            except Exception as exc:  # a bug must not leave half a deployment running
                self.log.exception("kick-start of %s raised", path)
                self._report(
                    ConfigError(f"internal error while deploying {path}: {type(exc).__name__}: {exc}")
                )
                self._undo(group)
                return False
            self._supervise(records)
            self.log.info("Successfully loaded, configured and started components from %s", path)
            return True

    def _supervise(self, records: Iterable[_Loaded]) -> None:
        for record in records:
            if record.component is not self:
                self.supervisor.watch(record.component, record.spec.policy)
        self.supervisor.start()

    def load_components(self, path: str) -> bool:
        """OCL ``loadComponents``: parse, validate and create; nothing is configured yet."""
        with self._lock:
            self.errors = []
            self._group += 1
            try:
                self._load(path, self._group)
            except _AbortError:
                self._undo(self._group)
                return False
            return True

    def configure_components(self) -> bool:
        with self._lock:
            self.errors = []
            records = [r for r in self._loaded.values() if r.group == self._group]
            try:
                self._configure(records, self._group)
            except _AbortError:
                self.valid = False
                return False
            return True

    def start_components(self) -> bool:
        with self._lock:
            self.errors = []
            if not self.valid:
                self._report(ConfigError("Not starting components with invalid configuration."))
                return False
            records = [r for r in self._loaded.values() if r.group == self._group]
            try:
                self._start(records, self._group)
            except _AbortError:
                return False
            self._supervise(records)
            return True

    def _existing(self) -> dict[str, type | None]:
        """Components that exist now, by every name a file may use for them."""
        known: dict[str, type | None] = {self.name: type(self)}
        for name in _SELF_NAMES:
            known[name] = type(self)
        for name in self.peers():
            known[name] = type(self.get_peer(name))
        for name, record in self._loaded.items():
            known[name] = type(record.component)
        return known

    def _existing_activity(self) -> dict[str, bool]:
        result = {name: self.get_peer(name).activity is not None for name in self.peers()}
        result.update({name: r.component.activity is not None for name, r in self._loaded.items()})
        return result

    def _load(self, path: str, group: int) -> list[_Loaded]:
        """Parse, import, validate, create; the records the file names, in file order."""
        self.valid = False
        spec = self._parse(path)
        errors = self._run_directives(spec.directives)
        errors += validate_spec(spec, self.registry, self._existing(), self._existing_activity())
        if errors:
            self._fail(errors, _LOAD_FAILED)
        self._policy_specs.update(spec.policies)
        if not spec.components:
            self.log.warning("No components loaded by DeploymentComponent from %s", path)
        records = [self._load_one(comp, group) for comp in spec.components.values()]
        self.valid = True
        return records

    def _parse(self, path: str) -> DeploymentSpec:
        spec, errors = parse_deployment(path, dialect=self.dialect)
        if errors:
            self._fail(errors, _LOAD_FAILED)
        return spec

    def _load_one(self, comp: ComponentSpec, group: int) -> _Loaded:
        existing = self._lookup(comp.name)
        if existing is not None:
            record = self._loaded.get(existing.name)
            if record is None:
                record = _Loaded(existing, comp, created=False, group=group)
                if existing is not self:
                    self._loaded[existing.name] = record
            else:
                record.spec = comp  # a later file configures it again; it keeps its group
            return record
        if comp.type is None:  # validate_spec reports this; kept for load_components callers
            self._fail([ConfigError(f"no type for '{comp.name}'", location=comp.location)], _LOAD_FAILED)
        try:
            component = self.registry.create(comp.type, comp.name)
        except ConfigError as exc:
            self._fail([with_location(exc, comp.location)], _LOAD_FAILED)
        return self._adopt(component, comp, created=True, group=group)

    # -- configure ---------------------------------------------------------------------------------
    def _configure(self, records: list[_Loaded], group: int) -> None:
        for record in records:
            for peer in record.spec.peers:
                target = self._lookup(peer.name)
                if target is None:
                    self._fail(
                        [NameNotFoundError(f"Peer not found: {peer.name}", location=peer.location)],
                        _CONFIGURE_FAILED,
                    )
                if record.component.add_peer(target):
                    self.log.info("%s connects %s to %s", self.name, record.component.name, target.name)
        later = self._connect(self._connections_of(records), group, final=False)
        self._auto_connect(records)
        activities = self._activities(records)
        for record in records:
            self._configure_one(record, activities.get(record.spec.name))
        self._connect(later, group, final=True)
        self.log.info("Configuration successful.")
        if self.prepare_realtime:
            from deployer.core.rt import prepare_for_realtime

            prepare_for_realtime()
            self._realtime_prepared = True

    def _connections_of(self, records: list[_Loaded]) -> list[tuple[str, list[PortSpec]]]:
        """The connections these components join, with every port any kick-start put in them.

        Connection names are global to the deployer, as in OCL: a later file may add a reader to
        a connection an earlier file made (connecting an existing pair again changes nothing).
        """
        names: list[str] = []
        for record in records:
            for entry in record.spec.ports:
                members = self._conn_entries.setdefault(entry.connection, [])
                members[:] = [e for e in members if (e.component, e.port) != (entry.component, entry.port)]
                members.append(entry)
                if entry.connection not in names:
                    names.append(entry.connection)
        return [(name, list(self._conn_entries[name])) for name in names]

    def _find_port(self, entry: PortSpec) -> Port | None:
        component = self._lookup(entry.component)
        return component.ports().find(entry.port) if component is not None else None

    def _port_names(self, name: str) -> list[str]:
        component = self._lookup(name)
        return component.ports().names() if component is not None else []

    def _connect(
        self, connections: list[tuple[str, list[PortSpec]]], group: int, *, final: bool
    ) -> list[tuple[str, list[PortSpec]]]:
        """Make the connections whose ports all exist; returns the others, for after configure()."""
        later = []
        for name, entries in connections:
            plan = plan_connection(
                name, entries, self._find_port, self._port_names, self._policy_specs.get(name), final=final
            )
            if plan is None:
                later.append((name, entries))
                continue
            links, errors = plan
            if errors:
                self._fail(errors, _CONFIGURE_FAILED)
            for link in links:
                self._make_link(link, group)
        return later

    def _make_link(self, link: Link, group: int) -> None:
        try:
            conn = connect(link.writer, link.reader, link.policy, name=link.connection)
        except ConfigError as exc:
            error = ConfigError(
                f"Could not connect Port {link.reader.full_name} to connection {link.connection}: "
                f"{exc.message}",
                location=link.entry.location,
                hint=exc.hint,
            )
            self._fail([error], _CONFIGURE_FAILED)
        self._made.setdefault(group, []).append(_Made(conn, link.writer, link.reader))

    def _auto_connect(self, records: list[_Loaded]) -> None:
        auto = {r.spec.name: r for r in records if r.spec.auto_connect}
        for record in auto.values():
            for peer_name in record.component.peers():
                other = auto.get(peer_name)
                if other is not None and not record.component.connect_ports(other.component):
                    self.log.warning(
                        "AutoConnect of %s and %s left some ports unconnected", record.spec.name, peer_name
                    )

    def _activities(self, records: list[_Loaded]) -> dict[str, Activity]:
        """Build the activities, masters before their slaves, before any is attached."""
        pending = {r.spec.name: r for r in records if r.spec.activity is not None}
        built: dict[str, Activity] = {}
        while pending:
            progress = False
            for name, record in list(pending.items()):
                spec = record.spec.activity
                assert spec is not None
                if spec.master is not None and spec.master in pending:
                    continue  # its master's activity comes first
                master: Activity | None = None
                if spec.master is not None:
                    master = built.get(spec.master) or self.get_component(spec.master).activity
                try:
                    built[name] = self._make_activity(record.component, spec, master)
                except ConfigError as exc:
                    self._fail([with_location(exc, spec.location)], _CONFIGURE_FAILED)
                del pending[name]
                progress = True
            if not progress:
                self._fail(
                    [ConfigError(f"SlaveActivity masters form a loop among {', '.join(pending)}")],
                    _CONFIGURE_FAILED,
                )
        return built

    def _configure_one(self, record: _Loaded, activity: Activity | None) -> None:
        component = record.component
        spec = record.spec
        if component.get_task_state() > TaskState.Stopped:
            self.log.warning("Component %s doesn't need to be configured (already Running).", component.name)
            return
        if spec.properties is not None:
            try:
                update_properties(component.properties(), spec.properties, raise_errors=True)
            except ConfigError as exc:
                self._fail(
                    [with_location(exc, spec.location)],
                    f"Failed to configure properties from main configuration file for component {spec.name}",
                )
            self.log.info("Configured Properties of %s from main configuration file.", spec.name)
        for file in spec.property_files:
            try:
                apply_property_file(component.properties(), file)
            except ConfigError as exc:
                self._fail(
                    [in_context(exc, file, spec.name)],
                    f"Failed to configure properties for component {spec.name}",
                )
            record.properties_loaded = True
            self.log.info("Configured Properties of %s from %s", spec.name, file.path)
        if component is self:
            self._sync_own_properties()
            return
        for service, where in spec.services:
            try:
                component.provides(service)
            except ConfigError as exc:
                self._fail([with_location(exc, where)], _CONFIGURE_FAILED)
        if activity is not None:
            if component.activity is not None:
                self.log.info("Re-setting activity of %s", component.name)
            if not component.set_activity(activity):
                where = spec.activity.location if spec.activity is not None else spec.location
                self._fail(
                    [ConfigError(f"could not set the activity of {component.name}", location=where)],
                    _CONFIGURE_FAILED,
                )
        if spec.auto_conf:
            with capture_failures(component.log) as failures:
                configured = component.configure()
            if not configured:
                said = f": {failures.reason}" if failures.reason else ""
                error = ConfigError(
                    f"Component {component.name} returns false in configure(){said}",
                    location=spec.location,
                    hint="its configure_hook refused, or raised (tracebacks are in the log file)",
                )
                self._fail([error], _CONFIGURE_FAILED)

    # -- start -------------------------------------------------------------------------------------
    def _start(self, records: list[_Loaded], group: int) -> None:
        for record in _masters_first(records):
            component = record.component
            if not record.spec.auto_start or component is self or component.is_running():
                continue
            with capture_failures(component.log) as failures:
                started = component.start()
            if not started:
                if not component.is_configured():
                    reason = "it is not configured (set AutoConf, or configure it first)"
                elif component.activity is None:
                    reason = "it has no activity (give it an Activity struct)"
                elif isinstance(component.activity, SlaveActivity) and not _master_runs(component.activity):
                    reason = "the master of its SlaveActivity is not running (give the master AutoStart)"
                elif failures.reason:
                    reason = f"its start_hook refused or raised: {failures.reason}"
                else:
                    reason = "its start_hook refused, or raised (tracebacks are in the log file)"
                error = ConfigError(
                    f"Component {component.name} could not be started: {reason}",
                    location=record.spec.location,
                )
                self._fail([error], _START_FAILED)
            record.started_in_group = group
        self.log.info("Startup successful.")

    # -- undo and shutdown -------------------------------------------------------------------------
    def _undo(self, group: int) -> None:
        """Take down what kick-start ``group`` brought up, in reverse order, without AutoSave."""
        records = [
            r for r in reversed(self._loaded.values()) if r.group == group or r.started_in_group == group
        ]
        for record in records:
            if record.started_in_group == group and record.component.is_active():
                record.component.stop()
                record.started_in_group = None
        for made in reversed(self._made.pop(group, [])):
            made.connection.leave(made.reader)
            if not made.connection.readers():
                made.connection.disconnect()
        for record in records:
            if record.created and record.group == group:
                if record.component.get_task_state() is TaskState.Stopped:
                    record.component.cleanup()
                self._unload(record)
        if not self._loaded:  # others still run: keep their heap frozen (the failed part is small)
            self._leave_realtime()

    def _leave_realtime(self) -> None:
        if self._realtime_prepared:
            from deployer.core.rt import leave_realtime

            leave_realtime()
            self._realtime_prepared = False

    def shutdown(self, timeout: float = 5.0) -> bool:
        """Stop, clean up (AutoSave) and unload everything, latest first, within ``timeout`` seconds.

        The time the supervisor takes to finish a restart in progress counts towards ``timeout``.
        """
        self.errors = []
        deadline = time.monotonic() + timeout
        self._shutdown_step = "waiting for the supervisor to finish a restart"
        self.supervisor.stop(timeout)
        done = threading.Event()
        outcome: list[bool] = []

        def work() -> None:
            self._shutdown_step = ""
            try:
                with self._lock:
                    outcome.append(self.kick_out_all())
            except Exception as exc:
                self.log.exception("shutdown raised")
                self.errors.append(
                    ConfigError(f"internal error during shutdown: {type(exc).__name__}: {exc}")
                )
                outcome.append(False)
            finally:
                done.set()

        worker = threading.Thread(target=work, name=f"{self.name}-shutdown", daemon=True)
        worker.start()
        if not done.wait(max(0.0, deadline - time.monotonic())):
            self._report(
                ConfigError(
                    f"shutdown did not finish within {timeout:g} s: "
                    f"stuck {self._shutdown_step or 'starting'}",
                    hint="a hook does not return; fix it, or give the shutdown more time",
                )
            )
            return False
        self.log.info("%s", self.supervisor.summary())
        return bool(outcome and outcome[0])

    def _ordered(self) -> list[_Loaded]:
        """Latest kick-start first; inside one, reverse load order (OCL 2)."""
        records = list(self._loaded.values())
        position = {id(r): i for i, r in enumerate(records)}
        return sorted(records, key=lambda r: (-r.group, -position[id(r)]))

    def stop_components(self) -> bool:
        ok = True
        for record in self._ordered():
            component = record.component
            if not component.is_active():
                continue
            self._shutdown_step = f"stopping {component.name}"
            if component.stop() or not component.is_active():
                self.log.info("Stopped %s", component.name)
            else:
                self._report(
                    ConfigError(f"Could not stop {component.name}: it is {component.get_state_name()}")
                )
                ok = False
        return ok

    def cleanup_components(self) -> bool:
        ok = True
        for record in self._ordered():
            component = record.component
            state = component.get_task_state()
            if state in (TaskState.PreOperational, TaskState.Init):
                continue
            if state is TaskState.FatalError:
                self.log.warning("Not cleaning up %s: it is in FatalError", component.name)
                continue
            if state is not TaskState.Stopped:
                self._report(ConfigError(f"Could not cleanup Component {component.name} (not Stopped)"))
                ok = False
                continue
            self._shutdown_step = f"cleaning up {component.name}"
            ok = self._auto_save(record) and ok
            if component.cleanup():
                self.log.info("Cleaned up %s", component.name)
            else:
                self._report(ConfigError(f"Could not cleanup Component {component.name}"))
                ok = False
        return ok

    def _auto_save(self, record: _Loaded) -> bool:
        spec = record.spec
        if not spec.auto_save:
            return True
        file = spec.save_file
        if file is None:
            self._report(
                ConfigError(
                    f"AutoSave set but no property file specified for {spec.name}. "
                    "Specify one using the UpdateProperties simple element.",
                    location=spec.auto_save_location,
                )
            )
            return False
        if not record.properties_loaded:
            self.log.info("Refusing to save property file that was not loaded for %s", spec.name)
            return True
        try:
            property_files.write_properties(record.component.properties(), file.path)
        except ConfigError as exc:
            self._report(in_context(exc, file, spec.name, "Failed to save properties for component"))
            return False
        self.log.info("Saved Properties of %s to %s", spec.name, file.path)
        return True

    def unload_components(self) -> bool:
        ok = True
        for record in self._ordered():
            if record.component.is_active():
                self._report(ConfigError(f"Could not unload {record.component.name}: it is still running"))
                ok = False
                continue
            self._shutdown_step = f"unloading {record.component.name}"
            self._unload(record)
        self._made.clear()
        return ok

    def kick_out_all(self) -> bool:
        ok = self.stop_components()
        ok = self.cleanup_components() and ok
        ok = self.unload_components() and ok
        self._shutdown_step = ""
        self._leave_realtime()
        if ok:
            self.log.info("Kick-out successful.")
        else:
            self.log.critical("Kick-out failed: see the errors above")
        return ok

    def kick_out_component(self, name: str) -> bool:
        record = self._record(name)
        component = record.component
        if component.is_active() and not component.stop() and component.is_active():
            self._report(ConfigError(f"Could not stop {name}"))
            return False
        if component.get_task_state() is TaskState.Stopped:
            self._auto_save(record)
            component.cleanup()
        self._unload(record)
        return True

    def kick_out(self, path: str) -> bool:
        spec = self._parse_quiet(path)
        ok = True
        for name in reversed(list(spec.components)):
            if name in self._loaded:
                ok = self.kick_out_component(name) and ok
        return ok

    def _parse_quiet(self, path: str) -> DeploymentSpec:
        spec, errors = parse_deployment(path, dialect=self.dialect)
        if errors:
            raise errors[0]
        return spec

    # -- reload and check --------------------------------------------------------------------------
    def reload(self) -> bool:
        """Re-read every component's property files non-strictly (``updateProperties``).

        Each file is applied transactionally: a file that fails changes nothing, and the others
        are still applied.
        """
        self.errors = []
        ok = True
        for record in list(self._loaded.values()):
            for file in record.spec.property_files:
                try:
                    property_files.update_properties(record.component.properties(), file.path)
                except ConfigError as exc:
                    self._report(in_context(exc, file, record.spec.name))
                    ok = False
                else:
                    self.log.info("Reloaded properties of %s from %s", record.spec.name, file.path)
        return ok

    def check(self, paths: list[str]) -> list[ConfigError]:
        """Every problem of these files, with file and line; nothing is configured or started."""
        from deployer.deployment.checking import check_files

        with self._lock:
            self.errors = check_files(self, list(paths))
            return list(self.errors)


def _masters_first(records: list[_Loaded]) -> list[_Loaded]:
    """File order, except that a SlaveActivity's master starts before its slave (as it must)."""
    by_name = {r.spec.name: r for r in records}
    order: list[_Loaded] = []
    placed: set[str] = set()

    def place(record: _Loaded, chain: frozenset[str]) -> None:
        name = record.spec.name
        if name in placed:
            return
        master = record.spec.activity.master if record.spec.activity is not None else None
        if master is not None and master in by_name and master not in chain:
            place(by_name[master], chain | {name})
        placed.add(name)
        order.append(record)

    for record in records:
        place(record, frozenset())
    return order


def _master_runs(activity: SlaveActivity) -> bool:
    return activity.master is None or activity.master.is_active()


def _sched(value: int | str) -> int:
    if isinstance(value, str):
        try:
            return SCHEDULER_NAMES[value.strip()]
        except KeyError:
            raise ConfigError(
                f"Unknown scheduler type: {value!r}; expected ORO_SCHED_RT or ORO_SCHED_OTHER"
            ) from None
    return int(value) if value in (0, 1) else ORO_SCHED_RT


install_orocos_names(DeploymentComponent)
