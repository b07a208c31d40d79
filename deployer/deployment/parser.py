"""Deployment file -> :class:`~deployer.deployment.model.DeploymentSpec`.

The file is read as a CPF property file (the marshalling layer keeps order, duplicates and lines),
and each top-level entry is then interpreted in file order, as OCL's ``loadComponents`` does.
Every problem is collected, not raised, so ``check`` can list them all; a caller that acts on the
spec refuses to act when the list is not empty.

Repeated component structs merge into one :class:`ComponentSpec` (OCL's ``updateProperty`` on the
deployer's root bag): flags, the activity, the type and the supervision fields take the last value
given; ports are merged by port name; peers are a union; inline properties are merged member by
member; the n-th property file (or script) of a kind replaces the n-th one of that kind given
earlier, further ones are appended.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from typing import Any

from deployer.core.logger import get_logger
from deployer.core.osrt import HIGHEST_PRIORITY, LOWEST_PRIORITY, ORO_SCHED_RT, parse_scheduler
from deployer.deployment.dialects import (
    CONN_POLICY_FIELDS,
    CONN_POLICY_SYMBOLS,
    DEFAULT_DIALECT,
    SUPERVISION_FIELDS,
    Dialect,
)
from deployer.deployment.model import (
    EXISTING_COMPONENT_TYPES,
    Action,
    ActivityKind,
    ActivitySpec,
    ComponentSpec,
    ConnectionSpec,
    DeploymentSpec,
    Directive,
    DirectiveSpec,
    PeerSpec,
    PortSpec,
    PropertyFileMode,
    PropertyFileSpec,
    ScriptKind,
    ScriptSpec,
    SupervisionPolicy,
)
from deployer.deployment.paths import resolve
from deployer.errors import ConfigError, SourceLocation, TypeMismatchError
from deployer.interface.properties import Property, PropertyBag, update_properties
from deployer.marshalling.cpf_reader import read_bytes, read_cpf_bytes
from deployer.marshalling.reading import Problems

_log = get_logger("Deployer")

_FLAGS = {
    "AutoConf": "auto_conf",
    "AutoStart": "auto_start",
    "AutoConnect": "auto_connect",
    "AutoSave": "auto_save",
    "Server": "server",
    "UseNamingService": "use_naming_service",
    "AutoUnload": None,  # whitelisted by OCL, read only as a deployer property
}
_FILE_MODES = {mode.value: mode for mode in PropertyFileMode}
_SCRIPT_KINDS = {kind.value: kind for kind in ScriptKind}
_ACTIVITY_KINDS = {kind.value: kind for kind in ActivityKind}
_INT_TYPES = frozenset({"int", "uint", "short", "ushort", "llong", "ullong"})
_NUMBER_TYPES = _INT_TYPES | {"double", "float"}

#: fields each activity kind reads (besides those, a field is an error naming these)
_ACTIVITY_FIELDS: dict[ActivityKind, frozenset[str]] = {
    ActivityKind.PERIODIC: frozenset({"Period", "Priority", "Scheduler", "CpuAffinity"}),
    ActivityKind.NON_PERIODIC: frozenset({"Period", "Priority", "Scheduler", "CpuAffinity"}),
    ActivityKind.ACTIVITY: frozenset({"Period", "Priority", "Scheduler", "CpuAffinity"}),
    ActivityKind.FILE_DESCRIPTOR: frozenset({"Period", "Priority", "Scheduler", "CpuAffinity"}),
    ActivityKind.SLAVE: frozenset({"Master", "Period"}),
    ActivityKind.SEQUENTIAL: frozenset(),
}

_FLAG_EXAMPLE = '<simple name="{0}" type="boolean"><value>1</value></simple>'


def _cpf_type(prop: Property[Any]) -> str:
    if isinstance(prop.value, PropertyBag):
        return f"struct {prop.value.type}"
    return prop.type_info.cpf_type


def _value_text(prop: Property[Any]) -> str:
    if isinstance(prop.value, PropertyBag):
        return ""
    text = repr(prop.value)
    return f" (value {text[:40]})"


class _Parser:
    def __init__(self, dialect: Dialect, errors: list[ConfigError]) -> None:
        self.dialect = dialect
        self.errors = errors

    # -- reporting ------------------------------------------------------------------------
    def error(self, message: str, location: SourceLocation | None, hint: str | None = None) -> None:
        self.errors.append(ConfigError(message, location=location, hint=hint))

    def type_error(self, message: str, location: SourceLocation | None, hint: str | None = None) -> None:
        self.errors.append(TypeMismatchError(message, location=location, hint=hint))

    # -- typed values -----------------------------------------------------------------------
    def flag(self, prop: Property[Any], what: str) -> bool | None:
        if prop.type_name == "bool":
            return bool(prop.value)
        self.type_error(
            f"{what} must be of type boolean, got type {_cpf_type(prop)}{_value_text(prop)}",
            prop.source,
            "write it as " + _FLAG_EXAMPLE.format(prop.name) + " (1 or 0)",
        )
        return None

    def string(self, prop: Property[Any], what: str) -> str | None:
        if prop.type_name == "string":
            return str(prop.value)
        self.type_error(
            f"{what} must be of type string, got type {_cpf_type(prop)}{_value_text(prop)}",
            prop.source,
            f'write it as <simple name="{prop.name}" type="string"><value>...</value></simple>',
        )
        return None

    def number(self, prop: Property[Any], what: str) -> float | None:
        if prop.type_name in _NUMBER_TYPES and not isinstance(prop.value, bool):
            return float(prop.value)
        self.type_error(
            f"{what} must be a number (type double), got type {_cpf_type(prop)}{_value_text(prop)}",
            prop.source,
            f'write it as <simple name="{prop.name}" type="double"><value>0.01</value></simple>',
        )
        return None

    def integer(self, prop: Property[Any], what: str) -> int | None:
        if prop.type_name in _INT_TYPES:
            return int(prop.value)
        self.type_error(
            f"{what} must be an integer (type short, long, ushort or ulong), "
            f"got type {_cpf_type(prop)}{_value_text(prop)}",
            prop.source,
            f'write it as <simple name="{prop.name}" type="long"><value>0</value></simple>',
        )
        return None

    def bag(self, prop: Property[Any], what: str, example_type: str = "PropertyBag") -> PropertyBag | None:
        if isinstance(prop.value, PropertyBag):
            return prop.value
        self.type_error(
            f"{what} must be a struct, got a simple of type {_cpf_type(prop)}",
            prop.source,
            f'write it as <struct name="{prop.name}" type="{example_type}">...</struct>',
        )
        return None

    # -- files ------------------------------------------------------------------------------
    def parse_file(
        self,
        path: str,
        spec: DeploymentSpec,
        stack: list[str],
        included_from: SourceLocation | None,
    ) -> None:
        real = os.path.realpath(path)
        if real in stack:
            chain = " -> ".join([*stack[stack.index(real) :], real])
            self.error(
                f"Include loop: {chain}",
                included_from,
                "remove the Include that leads back to a file already being read",
            )
            return
        try:
            data = read_bytes(path)
        except ConfigError as exc:
            if included_from is not None:
                self.error(
                    f"cannot read included file {path}: {exc.message}",
                    included_from,
                    "Include paths are relative to the folder of the file that holds the Include",
                )
            else:
                self.error(f"cannot read deployment file: {exc.message}", exc.location, exc.hint)
            return
        problems = Problems(collect=True)
        try:
            bag = read_cpf_bytes(data, path, problems)
        except ConfigError as exc:
            self.errors.append(exc)
            return
        self.errors.extend(problems.items)
        spec.files.append(path)
        if len(bag) == 0 and not problems.items:
            if included_from is None:
                self.error(
                    'the deployment file is empty (OCL: "Configuration was empty !")',
                    SourceLocation(path, 1),
                    "add component structs inside <properties>",
                )
            else:
                _log.warning("%s: included file %s defines nothing", included_from, path)
            return
        base_dir = os.path.dirname(os.path.abspath(path))
        stack.append(real)
        try:
            for prop in bag:
                self.top_level(prop, spec, base_dir, stack)
        finally:
            stack.pop()

    def top_level(self, prop: Property[Any], spec: DeploymentSpec, base_dir: str, stack: list[str]) -> None:
        name = prop.name
        value = prop.value
        if isinstance(value, PropertyBag):
            if value.type == "ConnPolicy":
                self.conn_policy(prop, value, spec)
            elif name == "GlobalsRepository":
                self.error(
                    "GlobalsRepository is not supported yet",
                    prop.source,
                    "set the values as properties of a component instead",
                )
            else:
                self.component(prop, value, spec, base_dir)
            return
        statements = ("Import", "Include", "LoadLibrary", "Path")
        if name not in statements:
            valid = ", ".join(s for s in statements if s in self.dialect.top_level)
            self.error(
                f"'{name or '<unnamed>'}' should be a struct (a component or a ConnPolicy) "
                f"or one of the statements {valid}",
                prop.source,
                "top-level <simple> entries are statements; "
                "describe a component with <struct name=... type=...>",
            )
            return
        if name not in self.dialect.top_level:
            self.error(
                f"the {name} statement does not exist in dialect {self.dialect.name} "
                f"(valid: {', '.join(sorted(self.dialect.top_level))})",
                prop.source,
                "choose a newer dialect or remove the statement",
            )
            return
        text = self.string(prop, f"the {name} statement")
        if text is None:
            return
        text = text.strip()
        if not text:
            self.error(f"the {name} statement is empty", prop.source, f"give the {name} a value")
            return
        if name == "Include":
            target = resolve(text, base_dir, prop.source)
            self.parse_file(target, spec, stack, prop.source)
            return
        spec.directives.append(DirectiveSpec(Directive(name), text, base_dir, prop.source))

    # -- connection policies ----------------------------------------------------------------
    def conn_policy(self, prop: Property[Any], bag: PropertyBag, spec: DeploymentSpec) -> None:
        name = prop.name
        if not self.dialect.conn_policies:
            self.error(
                f"ConnPolicy struct '{name}' does not exist in dialect {self.dialect.name}",
                prop.source,
                "connection policies came with OCL 2; choose dialect ocl-2 or rtt-deployer",
            )
            return
        if not name:
            self.error("a ConnPolicy struct needs a name (the connection it configures)", prop.source)
            return
        old = spec.policies.get(name)
        fields: dict[str, int | bool | str] = dict(old.fields) if old is not None else {}
        for item in bag:
            kind = CONN_POLICY_FIELDS.get(item.name)
            what = f"field '{item.name}' of ConnPolicy '{name}'"
            if kind is None:
                self.error(
                    f"unknown field '{item.name or '<unnamed>'}' in ConnPolicy '{name}'; "
                    f"valid fields: {', '.join(CONN_POLICY_FIELDS)}",
                    item.source,
                )
                continue
            value: int | bool | str | None
            if kind == "bool":
                if item.type_name in _INT_TYPES and item.value in (0, 1):
                    value = bool(item.value)
                else:
                    value = self.flag(item, what)
            elif kind == "string":
                value = self.string(item, what)
            else:
                value = self.policy_int(item, what)
            if value is not None:
                fields[item.name] = value
        spec.policies[name] = ConnectionSpec(name, fields, prop.source if old is None else old.location)

    def policy_int(self, item: Property[Any], what: str) -> int | None:
        symbols = CONN_POLICY_SYMBOLS.get(item.name, {})
        if item.type_name == "string" and symbols:
            text = str(item.value).strip()
            if text in symbols:
                return symbols[text]
            self.error(
                f"{what}: unknown value {text!r}; expected an integer or one of {', '.join(symbols)}",
                item.source,
            )
            return None
        return self.integer(item, what)

    # -- components -------------------------------------------------------------------------
    def component(self, prop: Property[Any], bag: PropertyBag, spec: DeploymentSpec, base_dir: str) -> None:
        name = prop.name
        if not name:
            self.error(
                "a component struct needs a name (the instance name)",
                prop.source,
                'write <struct name="MyComponent" type="MyType">',
            )
            return
        type_name: str | None = bag.type.strip() or None
        if type_name in EXISTING_COMPONENT_TYPES:
            type_name = None
        comp = spec.components.get(name)
        if comp is None:
            comp = ComponentSpec(name, type_name, prop.source)
            spec.components[name] = comp
        elif type_name is not None:
            comp.type = type_name
        if type_name is not None:
            comp.type_locations.append((type_name, prop.source))
        files: list[PropertyFileSpec] = []
        scripts: list[ScriptSpec] = []
        for item in bag:
            self.component_element(comp, item, base_dir, files, scripts)
        comp.property_files = _merge_by_kind(comp.property_files, files, lambda f: f.mode)
        comp.scripts = _merge_by_kind(comp.scripts, scripts, lambda s: s.kind)

    def component_element(
        self,
        comp: ComponentSpec,
        item: Property[Any],
        base_dir: str,
        files: list[PropertyFileSpec],
        scripts: list[ScriptSpec],
    ) -> None:
        key = item.name
        where = f"'{key}' in component '{comp.name}'"
        if key not in self.dialect.component_elements:
            self.error(
                f"unknown element '{key or '<unnamed>'}' in component struct '{comp.name}' "
                f'(OCL: "Unknown type syntax"); valid names in dialect {self.dialect.name}: '
                f"{self.dialect.sorted_elements()}",
                item.source,
                "check the spelling; element names are case-sensitive",
            )
            return
        if key in _FLAGS:
            flag = self.flag(item, where)
            attr = _FLAGS[key]
            if flag is not None and attr is not None:
                setattr(comp, attr, flag)
                if key == "AutoSave":
                    comp.auto_save_location = item.source
        elif key in _FILE_MODES:
            text = self.string(item, where)
            if text is not None:
                path = resolve(text.strip(), base_dir, item.source)
                files.append(PropertyFileSpec(_FILE_MODES[key], path, text.strip(), item.source))
        elif key in _SCRIPT_KINDS:
            text = self.string(item, where)
            if text is not None:
                path = resolve(text.strip(), base_dir, item.source)
                scripts.append(ScriptSpec(_SCRIPT_KINDS[key], path, text.strip(), item.source))
        elif key == "Peers":
            self.peers(comp, item)
        elif key == "Ports":
            self.ports(comp, item)
        elif key == "Activity":
            activity = self.activity(comp, item)
            if activity is not None:
                comp.activity = activity
        elif key == "Properties":
            props = self.bag(item, where)
            if props is not None:
                if comp.properties is None:
                    comp.properties = props.copy()
                elif not update_properties(comp.properties, props):
                    self.type_error(
                        f"inline Properties of '{comp.name}' conflict with earlier ones", item.source
                    )
        elif key in ("Service", "Plugin", "Provides"):
            text = self.string(item, where)
            if text is not None:
                comp.services.append((text.strip(), item.source))
        elif key == "Master":
            _log.warning(
                "%s: 'Master' belongs inside the Activity struct of '%s' (a SlaveActivity); ignoring it",
                item.source,
                comp.name,
            )
        elif key == "Supervision":
            policy = self.supervision(comp, item)
            if policy is not None:
                comp.supervision = policy

    def peers(self, comp: ComponentSpec, item: Property[Any]) -> None:
        bag = self.bag(item, f"'Peers' in component '{comp.name}'")
        if bag is None:
            return
        known = {p.name for p in comp.peers}
        for entry in bag:
            name = self.string(entry, f"an entry of the Peers of '{comp.name}'")
            if name is None:
                continue
            name = name.strip()
            if not name:
                self.error(f"an entry of the Peers of '{comp.name}' is empty", entry.source)
            elif name not in known:
                known.add(name)
                comp.peers.append(PeerSpec(name, entry.source))

    def ports(self, comp: ComponentSpec, item: Property[Any]) -> None:
        bag = self.bag(item, f"'Ports' in component '{comp.name}'")
        if bag is None:
            return
        for entry in bag:
            if not entry.name:
                self.error(
                    f"an entry of the Ports of '{comp.name}' has no name (the port name)",
                    entry.source,
                    '<simple name="PortName" type="string"><value>ConnectionName</value></simple>',
                )
                continue
            conn = self.string(entry, f"port '{entry.name}' in the Ports of '{comp.name}'")
            if conn is None:
                continue
            conn = conn.strip()
            if not conn:
                self.error(f"port '{entry.name}' of '{comp.name}' names an empty connection", entry.source)
                continue
            new = PortSpec(comp.name, entry.name, conn, entry.source)
            comp.ports = [p for p in comp.ports if p.port != entry.name]
            comp.ports.append(new)

    def activity(self, comp: ComponentSpec, item: Property[Any]) -> ActivitySpec | None:
        bag = self.bag(item, f"'Activity' in component '{comp.name}'", "PeriodicActivity")
        if bag is None:
            return None
        kind = _ACTIVITY_KINDS.get(bag.type)
        if kind is None or kind not in self.dialect.activity_kinds:
            valid = ", ".join(k.value for k in ActivityKind if k in self.dialect.activity_kinds)
            self.error(
                f"Unknown activity type: '{bag.type}' for component '{comp.name}'; valid types: {valid}",
                item.source,
                'write e.g. <struct name="Activity" type="PeriodicActivity">',
            )
            return None
        allowed = _ACTIVITY_FIELDS[kind]
        if not self.dialect.cpu_affinity:
            allowed = allowed - {"CpuAffinity"}
        owner = f"the {kind.value} of '{comp.name}'"
        values: dict[str, Any] = {}
        ok = True
        for entry in bag:
            if entry.name not in allowed:
                valid_text = ", ".join(sorted(allowed)) or "none"
                self.error(
                    f"unknown field '{entry.name or '<unnamed>'}' in {owner}; valid fields: {valid_text}",
                    entry.source,
                )
                ok = False
                continue
            what = f"'{entry.name}' of {owner}"
            value: Any
            if entry.name == "Period":
                value = self.number(entry, what)
            elif entry.name in ("Priority", "CpuAffinity"):
                value = self.integer(entry, what)
            else:  # Scheduler, Master
                value = self.string(entry, what)
            if value is None:
                ok = False
            else:
                values[entry.name] = (value, entry.source)
        if not ok:
            return None
        return self.build_activity(kind, values, owner, item.source)

    def build_activity(
        self,
        kind: ActivityKind,
        values: dict[str, tuple[Any, SourceLocation | None]],
        owner: str,
        location: SourceLocation | None,
    ) -> ActivitySpec | None:
        period, period_at = values.get("Period", (0.0, location))
        priority, priority_at = values.get("Priority", (0, location))
        if not LOWEST_PRIORITY <= priority <= HIGHEST_PRIORITY:
            self.error(
                f"'Priority' of {owner} must be {LOWEST_PRIORITY}..{HIGHEST_PRIORITY}, got {priority}",
                priority_at,
                f"ORO_SCHED_RT priorities run from 1 (lowest) to {HIGHEST_PRIORITY} (highest); "
                "ORO_SCHED_OTHER ignores the priority (write 0)",
            )
            return None
        scheduler = ORO_SCHED_RT
        if "Scheduler" in values:
            text, at = values["Scheduler"]
            try:
                scheduler = parse_scheduler(text)
            except ValueError as exc:
                self.error(f"{owner}: {exc}", at)
                return None
        affinity: int | None = values["CpuAffinity"][0] if "CpuAffinity" in values else None
        master: str | None = None
        if "Master" in values:
            master = str(values["Master"][0]).strip() or None
        if period < 0 or not math.isfinite(period):
            self.error(
                f"'Period' of {owner} must be a finite number of seconds >= 0, got {period}",
                period_at,
                '<simple name="Period" type="double"><value>0.01</value></simple> (0: not periodic)',
            )
            return None
        if kind is ActivityKind.PERIODIC and not period > 0:
            self.error(
                f"{owner} needs a Period > 0 seconds" + ("" if "Period" in values else " (no Period given)"),
                period_at,
                '<simple name="Period" type="double"><value>0.01</value></simple>',
            )
            return None
        if kind is ActivityKind.NON_PERIODIC and period != 0:
            self.error(
                f"'Period' of {owner} must be 0 (it runs when triggered), got {period}",
                period_at,
                "use PeriodicActivity, or Activity with a Period, for a periodic one",
            )
            return None
        if kind is ActivityKind.SLAVE and master is not None and "Period" in values:
            self.error(
                f"{owner} has both a Master and a Period; a slave of a master runs at its master's rate",
                period_at,
                "remove the Period or the Master",
            )
            return None
        return ActivitySpec(kind, float(period), priority, scheduler, affinity, master, location)

    def supervision(self, comp: ComponentSpec, item: Property[Any]) -> SupervisionPolicy | None:
        bag = self.bag(item, f"'Supervision' in component '{comp.name}'")
        if bag is None:
            return None
        policy = comp.supervision or SupervisionPolicy(location=item.source)
        changes: dict[str, Any] = {}
        owner = f"the Supervision of '{comp.name}'"
        for entry in bag:
            what = f"'{entry.name}' of {owner}"
            if entry.name not in SUPERVISION_FIELDS:
                self.error(
                    f"unknown field '{entry.name or '<unnamed>'}' in {owner}; "
                    f"valid fields: {', '.join(sorted(SUPERVISION_FIELDS))}",
                    entry.source,
                )
            elif entry.name in ("OnFatalError", "OnRunTimeError"):
                text = self.string(entry, what)
                if text is None:
                    continue
                try:
                    action = Action(text.strip().lower())
                except ValueError:
                    self.error(
                        f"{what} must be one of {', '.join(a.value for a in Action)}, got {text!r}",
                        entry.source,
                    )
                    continue
                changes["on_fatal_error" if entry.name == "OnFatalError" else "on_run_time_error"] = action
            elif entry.name == "MaxRestarts":
                count = self.integer(entry, what)
                if count is not None and count < 0:
                    self.error(f"{what} must be >= 0, got {count}", entry.source)
                elif count is not None:
                    changes["max_restarts"] = count
            else:
                seconds = self.number(entry, what)
                attr = {"RestartBackoff": "restart_backoff", "MaxBackoff": "max_backoff"}.get(
                    entry.name, "restart_window"
                )
                if seconds is not None and seconds < 0:
                    self.error(f"{what} must be >= 0 seconds, got {seconds}", entry.source)
                elif seconds is not None:
                    changes[attr] = seconds
        return dataclasses.replace(policy, **changes)


def _merge_by_kind(old: list[Any], new: list[Any], kind: Callable[[Any], object]) -> list[Any]:
    """OCL's update of repeated names: the n-th new entry of a kind replaces the n-th old one."""
    if not new:
        return old
    result = list(old)
    seen: dict[object, int] = {}
    for entry in new:
        k = kind(entry)
        n = seen.get(k, 0)
        seen[k] = n + 1
        positions = [i for i, e in enumerate(result) if kind(e) == k]
        if n < len(positions):
            result[positions[n]] = entry
        else:
            result.append(entry)
    return result


def parse_deployment(
    path: str | os.PathLike[str], *, dialect: Dialect = DEFAULT_DIALECT
) -> tuple[DeploymentSpec, list[ConfigError]]:
    """Read a deployment file and its includes; returns the spec and every problem found."""
    name = os.path.abspath(os.fspath(path))
    spec = DeploymentSpec(name)
    errors: list[ConfigError] = []
    _Parser(dialect, errors).parse_file(name, spec, [], None)
    return spec, errors
