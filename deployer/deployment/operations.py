"""The deployer's operations as scripts, the console and OCL users know them.

One table maps each Orocos name (``loadComponent``) to the Python method (``load_component``), with
the argument names, types and descriptions the console shows.  The Python methods raise
:class:`~deployer.errors.ConfigError` (or return a bool where the contract says so); the Orocos
names, built from this table, behave as OCL's: they log the error, record it in
``DeploymentComponent.errors`` and return False.  Both the Python attribute (``dc.kickStart``) and
the console member (``dc.methods().get("kickStart")``) come from this table.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from deployer.errors import ConfigError
from deployer.interface.members import Argument, Parameter, Signature
from deployer.interface.methods import Method
from deployer.interface.types import types

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext


@dataclass(frozen=True)
class Arg:
    name: str
    type_name: str
    description: str


@dataclass(frozen=True)
class DeployerOperation:
    orocos_name: str
    python_name: str
    description: str
    args: tuple[Arg, ...] = ()
    #: the console type of the result; "bool" means "success flag"
    returns: str = "bool"

    @property
    def returns_value(self) -> bool:
        return self.returns != "bool"


def _op(orocos: str, python: str, description: str, *args: Arg, returns: str = "bool") -> DeployerOperation:
    return DeployerOperation(orocos, python, description, tuple(args), returns)


_NAME = Arg("Name", "string", "The name of the component.")
_COMP = Arg("CompName", "string", "The name of the component.")
_FILE = Arg("File", "string", "The deployment file (XML/CPF).")
_PERIOD = Arg("Period", "double", "The period of the activity in seconds (0: not periodic).")
_PRIO = Arg("Priority", "int", "The priority of the activity.")
_SCHED = Arg("SchedType", "int", "The scheduler: ORO_SCHED_RT (1) or ORO_SCHED_OTHER (0).")
_ONE = Arg("One", "string", "The first component.")
_TWO = Arg("Two", "string", "The second component.")

#: The one table.  Order = the order the console lists them.
DEPLOYER_OPERATIONS: tuple[DeployerOperation, ...] = (
    _op(
        "import",
        "import_",
        "Import a Python module, package or .py file of component types.",
        Arg("Path", "string", "Module name, package folder or .py file."),
    ),
    _op(
        "path",
        "path",
        "Add folders (':' separated) to the component search path.",
        Arg("Paths", "string", "The folders to add."),
    ),
    _op(
        "loadLibrary",
        "load_library",
        "Import the Python equivalent of an OCL library.",
        Arg("Name", "string", "The library or module name."),
    ),
    _op(
        "loadComponent",
        "load_component",
        "Create a component of a type and make it a peer of the deployer.",
        _NAME,
        Arg("Type", "string", "The component type."),
    ),
    _op(
        "unloadComponent", "unload_component", "Disconnect and remove a component that is not running.", _NAME
    ),
    _op(
        "displayComponentTypes",
        "display_component_types",
        "Print the component types this deployer can create.",
    ),
    _op(
        "getComponentTypes",
        "get_component_types",
        "The component types this deployer can create.",
        returns="strings",
    ),
    _op("kickStart", "kick_start", "Load, configure and start the components of a file.", _FILE),
    _op(
        "loadComponents",
        "load_components",
        "Load the components of a file (create them, read their options).",
        _FILE,
    ),
    _op(
        "configureComponents",
        "configure_components",
        "Configure the loaded components (peers, ports, properties, activities, AutoConf).",
    ),
    _op("startComponents", "start_components", "Start the components that have AutoStart set."),
    _op("stopComponents", "stop_components", "Stop all components, in reverse load order."),
    _op("cleanupComponents", "cleanup_components", "Clean up all stopped components (AutoSave first)."),
    _op("unloadComponents", "unload_components", "Disconnect and remove all components."),
    _op("kickOutAll", "kick_out_all", "Stop, clean up and unload all components."),
    _op("kickOutComponent", "kick_out_component", "Stop, clean up and unload one component.", _COMP),
    _op("kickOut", "kick_out", "Stop, clean up and unload the components a file names.", _FILE),
    _op("configureComponent", "configure_component", "Configure one component as its file says.", _NAME),
    _op("startComponent", "start_component", "Start one component.", _NAME),
    _op("stopComponent", "stop_component", "Stop one component.", _NAME),
    _op(
        "connectPeers",
        "connect_peers",
        "Make two components peers of each other.",
        _ONE,
        _TWO,
    ),
    _op(
        "addPeer",
        "add_peer",
        "Make To a peer of From (one direction).",
        Arg("From", "string", "The component that gets the peer."),
        Arg("To", "string", "The component that becomes its peer."),
    ),
    _op(
        "connectPorts",
        "connect_ports",
        "Connect the same-named ports of two components.",
        _ONE,
        _TWO,
    ),
    _op(
        "connect",
        "connect",
        "Connect two ports given as 'component.port' with a policy.",
        Arg("PortOne", "string", "component.port"),
        Arg("PortTwo", "string", "component.port"),
        Arg("Policy", "ConnPolicy", "The connection policy."),
    ),
    _op(
        "setActivity",
        "set_activity_of",
        "Give a component a thread (period 0: non-periodic).",
        _COMP,
        _PERIOD,
        _PRIO,
        _SCHED,
    ),
    _op(
        "setPeriodicActivity",
        "set_periodic_activity",
        "Give a component a periodic thread.",
        _COMP,
        _PERIOD,
        _PRIO,
        _SCHED,
    ),
    _op(
        "setNonPeriodicActivity",
        "set_non_periodic_activity",
        "Give a component a thread run when triggered.",
        _COMP,
        _PRIO,
        _SCHED,
    ),
    _op(
        "setSlaveActivity",
        "set_slave_activity",
        "Give a component a slave activity (no thread).",
        _COMP,
        _PERIOD,
    ),
    _op(
        "setSequentialActivity",
        "set_sequential_activity",
        "Run a component in the thread that triggers it.",
        _COMP,
    ),
    _op(
        "setMasterSlaveActivity",
        "set_master_slave_activity",
        "Make Slave run as a slave of Master's activity.",
        Arg("Master", "string", "The component whose activity drives the slave."),
        Arg("Slave", "string", "The component that follows."),
    ),
    _op("reload", "reload", "Re-read every component's property files (updateProperties)."),
)

OROCOS_NAMES: dict[str, DeployerOperation] = {op.orocos_name: op for op in DEPLOYER_OPERATIONS}


def orocos_callable(owner: Any, op: DeployerOperation) -> Callable[..., Any]:
    """The Orocos-named form of ``op`` bound to ``owner``: errors are logged, the answer a bool."""
    method = getattr(owner, op.python_name)

    @functools.wraps(method)
    def call(*args: Any) -> Any:
        owner.errors = []
        try:
            result = method(*args)
        except ConfigError as exc:
            owner._report(exc)
            return [] if op.returns_value else False
        if op.returns_value:
            return result
        return result if isinstance(result, bool) else True

    call.__name__ = op.orocos_name
    call.__doc__ = op.description
    return call


def install_orocos_names(cls: type) -> None:
    """Give ``cls`` an attribute per Orocos name, returning the bound Orocos form.

    Where both spellings are the same word (``path``, ``connect``, ``reload``) the Python method
    keeps the name; scripts and the console still get the Orocos form through ``methods()``.
    """
    for op in DEPLOYER_OPERATIONS:
        if not hasattr(cls, op.python_name):
            raise AttributeError(f"{cls.__name__} lacks {op.python_name}, needed for {op.orocos_name}")
        if op.orocos_name == op.python_name:
            continue

        def getter(self: Any, _op: DeployerOperation = op) -> Callable[..., Any]:
            return orocos_callable(self, _op)

        setattr(cls, op.orocos_name, property(getter, doc=op.description))


def console_methods(owner: TaskContext) -> list[Method]:
    """The table as console/script members of ``owner``; an operation whose argument types the
    type registry does not know is left out rather than offered with untyped arguments."""
    result = []
    for op in DEPLOYER_OPERATIONS:
        infos = [types.find(a.type_name) for a in op.args]
        ret = (
            types.sequence_of(types.by_name("string")) if op.returns == "strings" else types.find(op.returns)
        )
        if any(info is None for info in infos) or ret is None:
            continue
        params = tuple(
            Parameter(a.name, info) for a, info in zip(op.args, infos, strict=True) if info is not None
        )
        signature = Signature(params, ret)
        arguments = tuple(Argument(a.name, a.type_name, a.description) for a in op.args)
        result.append(
            Method(
                op.orocos_name,
                orocos_callable(owner, op),
                op.description,
                signature=signature,
                arguments=arguments,
            )
        )
    return result
