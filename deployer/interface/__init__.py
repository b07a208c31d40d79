"""The interface layer: what a component offers (properties, attributes, methods, commands, events,
ports) and the TaskContext that holds it.

``__all__`` is the part of the public API that :mod:`deployer` re-exports.  ``Property``,
``Attribute`` and ``Constant`` here are the class-body *declarations*
(:mod:`deployer.interface.descriptors`); the runtime objects they create are
:class:`deployer.interface.properties.Property` and :class:`deployer.interface.attributes.Attribute`.
"""

from __future__ import annotations

from deployer.interface.attributes import ConstantError
from deployer.interface.commands import Command, CommandDispatch, CommandStatus
from deployer.interface.connections import (
    BUFFER,
    CIRCULAR_BUFFER,
    DATA,
    LOCK_FREE,
    LOCKED,
    UNBUFFERED,
    UNSYNC,
    Connection,
    ConnPolicy,
    connect,
)
from deployer.interface.descriptors import Attribute, Constant, Property, command, method
from deployer.interface.events import Event, Handle, OnlyFirst, OnlyLast, StoragePolicy
from deployer.interface.members import Argument, MemberInfo
from deployer.interface.methods import Method
from deployer.interface.ports import (
    BufferPort,
    DataPort,
    FlowStatus,
    InputPort,
    NewData,
    NoData,
    OldData,
    OutputPort,
    ReadBufferPort,
    ReadDataPort,
    WriteBufferPort,
    WriteDataPort,
    WriteStatus,
)
from deployer.interface.properties import PropertyBag
from deployer.interface.services import register_service
from deployer.interface.task_context import TaskContext

__all__ = [
    "BUFFER",
    "CIRCULAR_BUFFER",
    "DATA",
    "LOCKED",
    "LOCK_FREE",
    "UNBUFFERED",
    "UNSYNC",
    "Argument",
    "Attribute",
    "BufferPort",
    "Command",
    "CommandDispatch",
    "CommandStatus",
    "ConnPolicy",
    "Connection",
    "Constant",
    "ConstantError",
    "DataPort",
    "Event",
    "FlowStatus",
    "Handle",
    "InputPort",
    "MemberInfo",
    "Method",
    "NewData",
    "NoData",
    "OldData",
    "OnlyFirst",
    "OnlyLast",
    "OutputPort",
    "Property",
    "PropertyBag",
    "ReadBufferPort",
    "ReadDataPort",
    "StoragePolicy",
    "TaskContext",
    "WriteBufferPort",
    "WriteDataPort",
    "WriteStatus",
    "command",
    "connect",
    "method",
    "register_service",
]
