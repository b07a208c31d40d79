"""Meaning checks on a parsed deployment that need no component instance.

Types resolve, each name has one type, peers and masters exist, activities can be built, AutoSave
has a file, and what is not supported yet says so.  Every problem is returned (with its place),
none is raised, so ``check`` lists them all and ``kick_start`` refuses before creating anything.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Mapping

from deployer.core.logger import get_logger
from deployer.core.osrt import pinned_cpus
from deployer.deployment.model import ActivityKind, ComponentSpec, DeploymentSpec, ScriptKind
from deployer.deployment.plugins import ComponentRegistry
from deployer.errors import ConfigError, NameNotFoundError, SourceLocation
from deployer.interface.services import service_names
from deployer.marshalling.reading import with_location

_log = get_logger("Deployer")


def _did_you_mean(name: str, choices: list[str]) -> str | None:
    close = difflib.get_close_matches(name, choices, n=1)
    return f"did you mean '{close[0]}'?" if close else None


def validate_spec(
    spec: DeploymentSpec,
    registry: ComponentRegistry,
    existing: Mapping[str, type | None],
    existing_activity: Mapping[str, bool] | None = None,
) -> list[ConfigError]:
    """Problems of ``spec``; ``existing`` maps names of components that already exist to their class."""
    errors: list[ConfigError] = []
    has_activity = dict(existing_activity or {})
    names = sorted(set(spec.components) | set(existing))
    available = service_names()
    for comp in spec.components.values():
        _check_type(comp, registry, existing, errors)
        for peer in comp.peers:
            if peer.name not in spec.components and peer.name not in existing:
                errors.append(
                    NameNotFoundError(
                        f"peer '{peer.name}' of '{comp.name}' is not a component of this deployment",
                        location=peer.location,
                        hint=_did_you_mean(peer.name, names) or f"components: {', '.join(names)}",
                    )
                )
            elif peer.name == comp.name:
                errors.append(ConfigError(f"'{comp.name}' lists itself as a peer", location=peer.location))
        _check_activity(comp, spec, existing, has_activity, names, errors)
        for script in comp.scripts:
            errors.append(
                ConfigError(
                    f"{script.kind.value} is not supported yet: rtt-deployer has no scripting language "
                    f"(component '{comp.name}', script {script.written})",
                    location=script.location,
                    hint="remove the entry for now and drive the component from its hooks"
                    + (" or from Python" if script.kind is ScriptKind.RUN else ""),
                )
            )
        for service, where in comp.services:
            if service not in available:
                errors.append(
                    ConfigError(
                        f"service '{service}' of '{comp.name}' is not available (not supported yet); "
                        f"registered services: {', '.join(available) or '(none)'}",
                        location=where,
                        hint="remove the entry; the layers that provide services register them when imported",
                    )
                )
        if comp.auto_save and comp.save_file is None:
            errors.append(
                ConfigError(
                    f"AutoSave set but no property file specified for '{comp.name}'",
                    location=comp.auto_save_location,
                    hint="Specify one using the UpdateProperties simple element.",
                )
            )
        if comp.server:
            _log.info(
                "%s: 'Server' of '%s' is ignored: there is no CORBA in rtt-deployer", comp.location, comp.name
            )
    _check_policies(spec)
    return errors


def _check_type(
    comp: ComponentSpec,
    registry: ComponentRegistry,
    existing: Mapping[str, type | None],
    errors: list[ConfigError],
) -> None:
    if comp.name in existing:
        cls = existing[comp.name]
        for type_name, where in comp.type_locations:
            asked = registry.find(type_name)
            if cls is not None and asked is not None and asked is not cls:
                errors.append(
                    ConfigError(
                        f"component '{comp.name}' already exists with type {cls.__name__}; "
                        f"this entry asks for type '{type_name}'",
                        location=where,
                        hint='use another name, or type="PropertyBag" to configure the existing one',
                    )
                )
        return
    if comp.type is None:
        errors.append(
            NameNotFoundError(
                f"there is no component '{comp.name}' to configure: type \"PropertyBag\" means an existing "
                "component",
                location=comp.location,
                hint='give the component type (type="MyType") to create it',
            )
        )
        return
    first: tuple[str, SourceLocation | None, type] | None = None
    for type_name, where in comp.type_locations:
        try:
            cls = registry.resolve(type_name)
        except ConfigError as exc:
            errors.append(with_location(exc, where))
            continue
        if first is None:
            first = (type_name, where, cls)
        elif cls is not first[2]:
            errors.append(
                ConfigError(
                    f"component '{comp.name}' is given two different types: '{first[0]}' "
                    f"(at {first[1]}) and '{type_name}'",
                    location=where,
                    hint="one name is one component; rename one of them or give both the same type",
                )
            )


def _check_activity(
    comp: ComponentSpec,
    spec: DeploymentSpec,
    existing: Mapping[str, type | None],
    has_activity: Mapping[str, bool],
    names: list[str],
    errors: list[ConfigError],
) -> None:
    act = comp.activity
    if act is None:
        return
    if act.kind is ActivityKind.FILE_DESCRIPTOR:
        errors.append(
            ConfigError(
                f"FileDescriptorActivity (of '{comp.name}') is not supported yet",
                location=act.location,
                hint="use a NonPeriodicActivity and trigger the component when its file is readable",
            )
        )
        return
    mask = act.cpu_affinity
    if mask is not None and pinned_cpus(mask) == frozenset():
        count = os.cpu_count() or 1
        errors.append(
            ConfigError(
                f"CpuAffinity {mask:#x} of the activity of '{comp.name}' names no CPU of this machine "
                f"(it has {count}: CPUs 0-{count - 1}, mask {(1 << count) - 1:#x})",
                location=act.location,
                hint="CpuAffinity is a bit mask, bit n = CPU n (3 = CPUs 0 and 1); leave it out to use "
                "every CPU",
            )
        )
    if act.kind is not ActivityKind.SLAVE or act.master is None:
        return
    master = act.master
    if master == comp.name:
        errors.append(ConfigError(f"'{comp.name}' cannot be its own Master", location=act.location))
        return
    if master not in spec.components and master not in existing:
        errors.append(
            NameNotFoundError(
                f"Master '{master}' of the SlaveActivity of '{comp.name}' "
                "is not a component of this deployment",
                location=act.location,
                hint=_did_you_mean(master, names) or f"components: {', '.join(names)}",
            )
        )
        return
    seen = [comp.name]
    current = master
    while True:
        other = spec.components.get(current)
        other_act = other.activity if other is not None else None
        if other_act is None:
            if not has_activity.get(current, False):
                errors.append(
                    ConfigError(
                        f"Master '{current}' of the SlaveActivity of '{seen[-1]}' has no activity",
                        location=act.location,
                        hint=f"give '{current}' an Activity struct; a master's activity drives its slaves",
                    )
                )
            return
        if other_act.kind is not ActivityKind.SLAVE or other_act.master is None:
            return
        seen.append(current)
        current = other_act.master
        if current in seen:
            errors.append(
                ConfigError(
                    f"SlaveActivity masters form a loop: {' -> '.join([*seen, current])}",
                    location=act.location,
                    hint="one component in the chain needs an activity of its own",
                )
            )
            return


def _check_policies(spec: DeploymentSpec) -> None:
    used = spec.connections()
    for name, policy in spec.policies.items():
        if name not in used:
            _log.warning("%s: ConnPolicy '%s' is not used by any port", policy.location, name)
