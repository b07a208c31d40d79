"""rtt-deployer: the Orocos RTT 1.6 component model and the OCL deployer, in Python.

This module is the public API that components import from.  Names are resolved lazily so that
``import deployer`` stays cheap (a deployment of one component should not pay for lxml, click or
the deployment layer) and so that each layer is only loaded when used.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # a static view of the lazy interface exports, for type checkers only
    from deployer.interface import *  # noqa: F403

__version__ = "0.1.0"

_EXPORTS: dict[str, str] = {
    # core
    "TaskState": "deployer.core.states",
    "TaskCore": "deployer.core.task_core",
    "ExecutionEngine": "deployer.core.engine",
    "Activity": "deployer.core.activity",
    "SlaveActivity": "deployer.core.activity",
    "NonPeriodicActivity": "deployer.core.activity",
    "PeriodicActivity": "deployer.core.periodic",
    "ManualClock": "deployer.core.clock",
    "ORO_SCHED_RT": "deployer.core.osrt",
    "ORO_SCHED_OTHER": "deployer.core.osrt",
    "get_logger": "deployer.core.logger",
    "setup_logging": "deployer.core.logger",
    "LogLevel": "deployer.core.logger",
    # errors
    "ConfigError": "deployer.errors",
    "TypeMismatchError": "deployer.errors",
    "NameNotFoundError": "deployer.errors",
    "DuplicateNameError": "deployer.errors",
    # interface
    "TaskContext": "deployer.interface.task_context",
    "PropertyBag": "deployer.interface.properties",
    "types": "deployer.interface.types",
    "UInt": "deployer.interface.types",
    "Char": "deployer.interface.types",
    "Float32": "deployer.interface.types",
}


def __getattr__(name: str) -> Any:
    module_name = _EXPORTS.get(name)
    if module_name is None:
        interface = importlib.import_module("deployer.interface")
        if name in getattr(interface, "__all__", ()):
            value = getattr(interface, name)
            globals()[name] = value
            return value
        raise AttributeError(f"module 'deployer' has no attribute {name!r}")
    value = getattr(importlib.import_module(module_name), name)
    globals()[name] = value
    return value
