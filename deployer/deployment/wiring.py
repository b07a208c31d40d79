"""Named connections from the ``Ports`` structs: which port writes, which reads, with what policy.

The plan is made the same way for ``check`` (on throw-away instances) and for ``kick_start``, so a
file that checks clean connects clean.  Rules (OCL 2 ``createDataPortConnections``, with OCL 1's
messages where it had them):

* every reader of a connection is connected to every writer (several writers are allowed);
* a connection needs at least one writer ("No OutputPort listed that writes C");
* all its ports carry one type ("ports of different types in one connection" is an error naming
  both ports and both types);
* a connection with a single port is kept for a transport stream; without a transport that is a
  warning, as in OCL 1 ("Can not form connection C with only one Port from X");
* without a ``ConnPolicy`` struct of the connection's name, each port pair gets the connection its
  writer asks for (RTT 1.x ports: their buffer size and initial value; others: DATA).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from deployer.core.logger import get_logger
from deployer.deployment.model import ConnectionSpec, PortSpec
from deployer.errors import ConfigError, NameNotFoundError, TypeMismatchError
from deployer.interface.connections import ConnPolicy

if TYPE_CHECKING:
    from deployer.interface.ports import Port

_log = get_logger("Deployer")

PortLookup = Callable[[PortSpec], "Port | None"]
PortNames = Callable[[str], list[str]]


@dataclass(frozen=True)
class Link:
    writer: Port
    reader: Port
    policy: ConnPolicy | None
    connection: str
    entry: PortSpec


def policy_of(spec: ConnectionSpec | None) -> ConnPolicy | None:
    """The ConnPolicy a ``<struct type="ConnPolicy">`` describes (None: none was given)."""
    if spec is None:
        return None
    try:
        return ConnPolicy(**spec.fields).validate(spec.location)  # type: ignore[arg-type]
    except ConfigError as exc:
        raise ConfigError(
            f"ConnPolicy '{spec.name}': {exc.message}", location=exc.location or spec.location, hint=exc.hint
        ) from None


def plan_connection(
    name: str,
    entries: list[PortSpec],
    lookup: PortLookup,
    port_names: PortNames,
    policy_spec: ConnectionSpec | None,
    *,
    final: bool,
) -> tuple[list[Link], list[ConfigError]] | None:
    """Links to make for one connection, and its problems; None to retry after configure()."""
    found: list[tuple[PortSpec, Port]] = []
    missing: list[PortSpec] = []
    for entry in entries:
        port = lookup(entry)
        if port is None:
            missing.append(entry)
        else:
            found.append((entry, port))
    if missing and not final:
        return None  # the ports may be created by configure_hook (OCL 2 re-scans after configure)
    errors: list[ConfigError] = [
        NameNotFoundError(
            f"Component '{e.component}' does not have a Port '{e.port}' (connection '{name}'); "
            f"its ports are: {', '.join(port_names(e.component)) or '(none)'}",
            location=e.location,
            hint="check the port name in the Ports struct",
        )
        for e in missing
    ]
    try:
        policy = policy_of(policy_spec)
    except ConfigError as exc:
        return [], [*errors, exc]
    if errors:
        return [], errors
    if len(found) == 1:
        entry, port = found[0]
        if policy is not None and policy.transport != 0:
            return [], [
                ConfigError(
                    f"connection '{name}' has one port ({port.full_name}) and asks for transport "
                    f"{policy.transport}: streams to transports are not supported yet",
                    location=entry.location,
                    hint="connect the port to another component's port",
                )
            ]
        _log.warning(
            "%s: Can not form connection %s with only one Port from %s (%s)",
            entry.location,
            name,
            entry.component,
            port.full_name,
        )
        return [], []
    writers = [(e, p) for e, p in found if p.can_write and not p.can_read]
    if not writers:
        writers = [(e, p) for e, p in found if p.can_write][:1]
    if not writers:
        first = found[0][0]
        return [], [
            ConfigError(
                f"No OutputPort listed that writes {name}: "
                f"{', '.join(p.full_name for _, p in found)} only read",
                location=first.location,
                hint="add the port that writes the data to the connection",
            )
        ]
    reference_entry, reference = writers[0]
    for entry, port in found:
        if port.type_info != reference.type_info:
            errors.append(
                TypeMismatchError(
                    f"ports of different types in connection '{name}': {reference.full_name} "
                    f"({reference.type_info.name}, at {reference_entry.location}) and {port.full_name} "
                    f"({port.type_info.name})",
                    location=entry.location,
                    hint="ports of one connection carry the same type",
                )
            )
    if policy is not None:
        errors.extend(
            _model_mismatch(name, entry, port, policy) for entry, port in found if _misfits(port, policy)
        )
    if errors:
        return [], errors
    writer_ports = [p for _, p in writers]
    links = [
        Link(writer, port, policy, name, entry)
        for writer in writer_ports
        for entry, port in found
        if port is not writer and port.can_read and port not in writer_ports
    ]
    if not links:
        _log.warning("connection %s has writers only: %s", name, ", ".join(p.full_name for p in writer_ports))
    return links, []


def _misfits(port: Port, policy: ConnPolicy) -> bool:
    """An RTT 1.x port only joins connections of its own model (data or buffer)."""
    return port.model is not None and (port.model == "buffer") != policy.buffered


def _model_mismatch(name: str, entry: PortSpec, port: Port, policy: ConnPolicy) -> ConfigError:
    kind = "buffer" if port.model == "buffer" else "data"
    wanted = "BUFFER or CIRCULAR_BUFFER" if kind == "buffer" else "DATA"
    return ConfigError(
        f"{port.full_name} is an RTT 1.x {kind} port; connection '{name}' is {policy.describe()} "
        f"(a {kind} port takes {wanted} connections)",
        location=entry.location,
        hint=f"set 'type' of the ConnPolicy '{name}' to {wanted.split()[0]}, or put the port in another "
        "connection",
    )
