"""``check``: validate deployment files without configuring or starting anything.

Beyond the structural checks of the parser and :mod:`~deployer.deployment.validate`, the things
only an instance can tell are checked on throw-away instances that never become peers of the
deployer and are never configured: ports exist and connected ports carry one type; property files
parse and fit the component (applied to a *copy* of its properties).  Components that already
exist (the deployer itself, or components of an earlier kick-start) are only read, never changed.

Several files are checked as one deployment, in order: a later file may refer to components of an
earlier one, as with ``deployer run a.xml b.xml``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from deployer.deployment.files import apply_property_file, in_context
from deployer.deployment.model import ComponentSpec, ConnectionSpec, PortSpec
from deployer.deployment.parser import parse_deployment
from deployer.deployment.validate import validate_spec
from deployer.deployment.wiring import plan_connection
from deployer.errors import ConfigError
from deployer.interface.properties import PropertyBag, update_properties
from deployer.marshalling.reading import with_location

if TYPE_CHECKING:
    from deployer.deployment.deployment_component import DeploymentComponent
    from deployer.interface.task_context import TaskContext


def check_files(deployer: DeploymentComponent, paths: list[str]) -> list[ConfigError]:
    errors: list[ConfigError] = []
    known = deployer._existing()
    has_activity = deployer._existing_activity()
    instances: dict[str, TaskContext] = {}
    specs: dict[str, ComponentSpec] = {}
    policies: dict[str, ConnectionSpec] = {}
    connections: dict[str, list[PortSpec]] = {}
    for path in paths:
        spec, parse_errors = parse_deployment(path, dialect=deployer.dialect)
        errors.extend(parse_errors)
        errors.extend(deployer._run_directives(spec.directives))
        errors.extend(validate_spec(spec, deployer.registry, known, has_activity))
        policies.update(spec.policies)
        for comp in spec.components.values():
            instance = _instance(deployer, comp, instances, errors)
            if instance is not None:
                instances[comp.name] = instance
                known.setdefault(comp.name, type(instance))
            else:
                known.setdefault(comp.name, None)
            has_activity[comp.name] = comp.activity is not None or has_activity.get(comp.name, False)
            specs[comp.name] = comp
            for entry in comp.ports:
                connections.setdefault(entry.connection, []).append(entry)
    for comp in specs.values():
        instance = instances.get(comp.name)
        if instance is not None:
            errors.extend(_check_properties(comp, instance))

    def lookup(entry: PortSpec) -> Any:
        instance = instances.get(entry.component)
        return instance.ports().find(entry.port) if instance is not None else None

    def port_names(name: str) -> list[str]:
        instance = instances.get(name)
        return instance.ports().names() if instance is not None else []

    for name, entries in connections.items():
        usable = [e for e in entries if e.component in instances]
        if len(usable) < len(entries):
            continue  # a component that could not be created was reported already
        plan = plan_connection(name, usable, lookup, port_names, policies.get(name), final=True)
        if plan is not None:
            errors.extend(_port_hint(e) for e in plan[1])
    return _in_reading_order(_unique(errors))


def _instance(
    deployer: DeploymentComponent,
    comp: ComponentSpec,
    instances: dict[str, TaskContext],
    errors: list[ConfigError],
) -> TaskContext | None:
    if comp.name in instances:
        return instances[comp.name]
    existing = deployer._lookup(comp.name)
    if existing is not None:
        return existing
    if comp.type is None:
        return None
    cls = deployer.registry.find(comp.type)
    if cls is None:
        return None  # reported by validate_spec
    try:
        return deployer.registry.create(comp.type, comp.name)
    except ConfigError as exc:
        errors.append(with_location(exc, comp.location))
        return None


def _check_properties(comp: ComponentSpec, instance: TaskContext) -> list[ConfigError]:
    """Apply inline Properties and property files, in order, to a copy of the properties."""
    bag: PropertyBag = instance.properties().copy()
    errors: list[ConfigError] = []
    if comp.properties is not None:
        try:
            update_properties(bag, comp.properties, raise_errors=True)
        except ConfigError as exc:
            errors.append(with_location(exc, comp.location))
    for file in comp.property_files:
        try:
            apply_property_file(bag, file)
        except ConfigError as exc:
            errors.append(in_context(exc, file, comp.name))
    return errors


def _port_hint(error: ConfigError) -> ConfigError:
    if "does not have a Port" not in error.message:
        return error
    hint = (error.hint or "") + "; ports a component creates in configure_hook cannot be seen by check"
    return type(error)(error.message, location=error.location, hint=hint)


def _in_reading_order(errors: list[ConfigError]) -> list[ConfigError]:
    """Files in the order given, and inside a file by line, so the list reads top to bottom."""
    files: dict[str, int] = {}
    for error in errors:
        files.setdefault(error.location.path if error.location else "", len(files))

    def key(error: ConfigError) -> tuple[int, int]:
        loc = error.location
        return (files[loc.path if loc else ""], (loc.line or 0) if loc else 0)

    return sorted(errors, key=key)


def _unique(errors: list[ConfigError]) -> list[ConfigError]:
    seen: set[str] = set()
    result = []
    for error in errors:
        key = error.render()
        if key not in seen:
            seen.add(key)
            result.append(error)
    return result
