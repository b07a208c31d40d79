"""The deployment, as plain data: what a file asked for, with the place each thing was asked.

A deployment file is a CPF property file.  The parser turns its :class:`PropertyBag` into these
dataclasses and nothing else touches XML or bags afterwards: checking and acting read only this
model, so every problem found later still knows the file and line to blame.

Nothing here imports the interface layer beyond the bag type used for inline ``Properties``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING

from deployer.core.osrt import ORO_SCHED_RT
from deployer.errors import SourceLocation

if TYPE_CHECKING:
    from deployer.interface.properties import PropertyBag

#: ``type=`` values meaning "no new component: configure the one that already exists".
EXISTING_COMPONENT_TYPES = frozenset({"PropertyBag", "RTT::PropertyBag"})


class Directive(Enum):
    """Top-level statements acted on in file order, before any component is created."""

    IMPORT = "Import"
    LOAD_LIBRARY = "LoadLibrary"
    PATH = "Path"


@dataclass(frozen=True)
class DirectiveSpec:
    kind: Directive
    value: str
    #: folder of the file the statement is in; relative paths start there
    base_dir: str
    location: SourceLocation | None = None


class ActivityKind(Enum):
    PERIODIC = "PeriodicActivity"
    NON_PERIODIC = "NonPeriodicActivity"
    ACTIVITY = "Activity"
    SLAVE = "SlaveActivity"
    SEQUENTIAL = "SequentialActivity"
    FILE_DESCRIPTOR = "FileDescriptorActivity"


@dataclass(frozen=True)
class ActivitySpec:
    kind: ActivityKind
    period: float = 0.0
    priority: int = 0
    #: an ``ORO_SCHED_*`` constant of :mod:`deployer.core.osrt`; OCL's default is real-time
    scheduler: int = ORO_SCHED_RT
    cpu_affinity: int | None = None
    #: SlaveActivity only: the component whose activity drives this one
    master: str | None = None
    location: SourceLocation | None = None

    @property
    def is_periodic(self) -> bool:
        """Whether the activity has its own clock (a slave follows its master instead)."""
        return self.kind in (ActivityKind.PERIODIC, ActivityKind.ACTIVITY) and self.period > 0


class PropertyFileMode(Enum):
    """How a property file is applied; the values are the XML element names."""

    #: strict: the file must give every property of the component (``readProperties``)
    READ = "PropertyFile"
    #: only the properties the file lists are changed (``updateProperties``)
    UPDATE = "UpdateProperties"
    #: like UPDATE, and properties the component lacks are created (``loadProperties``)
    LOAD = "LoadProperties"


@dataclass(frozen=True)
class PropertyFileSpec:
    mode: PropertyFileMode
    #: absolute path, resolved with the relative-path rule (see docs/deployment.md)
    path: str
    #: the path as written in the file, for messages
    written: str
    location: SourceLocation | None = None


class ScriptKind(Enum):
    PROGRAM = "ProgramScript"
    STATE_MACHINE = "StateMachineScript"
    RUN = "RunScript"


@dataclass(frozen=True)
class ScriptSpec:
    kind: ScriptKind
    path: str
    written: str
    location: SourceLocation | None = None


@dataclass(frozen=True)
class PeerSpec:
    name: str
    location: SourceLocation | None = None


@dataclass(frozen=True)
class PortSpec:
    component: str
    port: str
    connection: str
    location: SourceLocation | None = None


class Action(Enum):
    """What the supervisor does when a component enters an error state."""

    IGNORE = "ignore"
    RESTART = "restart"
    SHUTDOWN = "shutdown"


@dataclass(frozen=True)
class SupervisionPolicy:
    """Per-component reaction to run-time failures (our extension; see docs/deployment.md).

    Defaults: a FatalError shuts the deployment down with a non-zero exit so systemd (or any
    process supervisor) restarts the whole, known-good configuration; a RunTimeError is the
    component saying "I am degraded but handling it" (its ``error_hook`` runs), so it is logged
    and left alone.
    """

    on_fatal_error: Action = Action.SHUTDOWN
    on_run_time_error: Action = Action.IGNORE
    max_restarts: int = 3
    #: seconds before the first restart; doubled for each further one
    restart_backoff: float = 1.0
    #: upper bound of the doubled delay
    max_backoff: float = 60.0
    #: seconds; restarts older than this no longer count towards ``max_restarts`` (0: never forget)
    restart_window: float = 0.0
    location: SourceLocation | None = None


DEFAULT_POLICY = SupervisionPolicy()


@dataclass
class ComponentSpec:
    """One component as all the structs of that name, merged in file order, describe it."""

    name: str
    #: component type; None when every struct said ``PropertyBag`` (configure an existing one)
    type: str | None
    location: SourceLocation | None
    #: every ``type=`` given for this name, to report conflicts with both places
    type_locations: list[tuple[str, SourceLocation | None]] = field(default_factory=list)
    auto_conf: bool = False
    auto_start: bool = False
    auto_connect: bool = False
    auto_save: bool = False
    server: bool = False
    use_naming_service: bool = True
    #: where AutoSave was switched on, to blame it when there is no file to save to
    auto_save_location: SourceLocation | None = None
    activity: ActivitySpec | None = None
    peers: list[PeerSpec] = field(default_factory=list)
    ports: list[PortSpec] = field(default_factory=list)
    properties: PropertyBag | None = None
    property_files: list[PropertyFileSpec] = field(default_factory=list)
    scripts: list[ScriptSpec] = field(default_factory=list)
    services: list[tuple[str, SourceLocation | None]] = field(default_factory=list)
    supervision: SupervisionPolicy | None = None

    @property
    def policy(self) -> SupervisionPolicy:
        return self.supervision or DEFAULT_POLICY

    @property
    def save_file(self) -> PropertyFileSpec | None:
        """The file AutoSave writes back: the last property file named (as OCL does)."""
        return self.property_files[-1] if self.property_files else None


@dataclass(frozen=True)
class ConnectionSpec:
    """A named connection: the policy struct of that name, if one was given."""

    name: str
    #: ConnPolicy field name -> value, exactly the fields the struct gave (others keep defaults)
    fields: dict[str, int | bool | str]
    location: SourceLocation | None = None


@dataclass
class DeploymentSpec:
    """Everything one deployment file (with its includes) asks for, in file order."""

    path: str
    directives: list[DirectiveSpec] = field(default_factory=list)
    components: dict[str, ComponentSpec] = field(default_factory=dict)
    policies: dict[str, ConnectionSpec] = field(default_factory=dict)
    #: every file read, the main one first, for messages and for ``reload``
    files: list[str] = field(default_factory=list)

    def connections(self) -> dict[str, list[PortSpec]]:
        """Connection name -> the ports joining it, in file order."""
        result: dict[str, list[PortSpec]] = {}
        for comp in self.components.values():
            for port in comp.ports:
                result.setdefault(port.connection, []).append(port)
        return result
