"""``deployer types``: the component types this deployer can create, with their interfaces.

Interfaces are read from a throw-away instance of each type (``TaskContext.members()``), never
configured or started, because members may be added in a constructor and only an instance can
tell.  The lifecycle operations every component has (``start``, ``isRunning``...) are left out
unless ``--all`` asks for them.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import click

from deployer.cli.options import common_options, settings_of
from deployer.errors import ConfigError, NameNotFoundError

if TYPE_CHECKING:
    from deployer.deployment.plugins import ComponentRegistry
    from deployer.interface.members import MemberInfo
    from deployer.interface.task_context import TaskContext

#: (kind, heading) in the order they are listed
SECTIONS = (
    ("property", "Properties"),
    ("attribute", "Attributes"),
    ("constant", "Constants"),
    ("method", "Methods"),
    ("command", "Commands"),
    ("event", "Events"),
    ("port", "Ports"),
    ("operation", "Operations"),
)
_CALLABLE_KINDS = frozenset({"method", "command", "event", "operation"})


def _group_aliases(types: dict[str, type]) -> list[tuple[str, list[str], type]]:
    """(main name, aliases, class) per class, main name = the first name without ``::``."""
    by_class: dict[type, list[str]] = {}
    for name, cls in types.items():
        by_class.setdefault(cls, []).append(name)
    groups = []
    for cls, names in by_class.items():
        plain = [n for n in names if "::" not in n]
        main = plain[0] if plain else names[0]
        groups.append((main, [n for n in names if n != main], cls))
    return sorted(groups, key=lambda g: g[0].lower())


def _value_text(value: object) -> str:
    text = repr(value) if isinstance(value, str) else str(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _member_line(info: MemberInfo, component: TaskContext) -> tuple[str, str]:
    """(declaration, description) of one member."""
    if info.kind in _CALLABLE_KINDS:
        decl = info.signature()
    elif info.kind == "port":
        decl = f"{info.direction or '?':<5} {info.type_name} {info.name}"
    else:
        decl = f"{info.type_name} {info.name}"
        value = _current_value(info, component)
        if value is not None:
            decl += f" = {value}"
    return decl, info.description


def _current_value(info: MemberInfo, component: TaskContext) -> str | None:
    try:
        if info.kind == "property":
            prop = component.properties().find(info.name)
            return None if prop is None else _value_text(prop.value)
        attribute = component.attributes().find(info.name)
        return None if attribute is None else _value_text(attribute.get())
    except Exception:  # a value that cannot be shown does not hide the member
        return None


def describe_type(
    name: str, aliases: Sequence[str], cls: type, registry: ComponentRegistry, *, show_all: bool
) -> list[str]:
    import inspect  # only `types` needs it, and it is one of the slower stdlib imports

    also = f"  (also {', '.join(aliases)})" if aliases else ""
    lines = [f"{name}{also}  [{cls.__module__}.{cls.__qualname__}]"]
    doc = inspect.cleandoc(cls.__doc__) if "__doc__" in vars(cls) and cls.__doc__ else ""
    if doc:  # the class's own docstring; an undocumented class does not show TaskContext's
        lines.append(f"  {doc.splitlines()[0]}")
    try:
        component = registry.create(name, f"{name.replace('::', '_')}_types")
    except ConfigError as exc:
        lines.append(f"  (could not create one to list its interface: {exc.first_line()})")
        return lines
    infos = [member.describe() for member in component.members()]
    for kind, heading in SECTIONS:
        if kind == "operation" and not show_all:
            continue
        rows = [_member_line(info, component) for info in infos if info.kind == kind]
        if not rows:
            continue
        lines.append(f"  {heading}:")
        width = min(max(len(decl) for decl, _ in rows), 48)
        for decl, description in rows:
            lines.append(f"    {decl:<{width}}  {description}".rstrip())
    return lines


def list_types(
    registry: ComponentRegistry, wanted: Iterable[str], *, show_all: bool, names_only: bool
) -> list[str]:
    types = registry.types()
    wanted = list(wanted)
    if wanted:
        chosen: dict[str, Any] = {}
        for name in wanted:
            cls = registry.find(name)
            if cls is None:
                from deployer.interface.members import did_you_mean

                raise NameNotFoundError(
                    f"unknown component type '{name}'; known types: {', '.join(types) or '(none)'}",
                    hint=did_you_mean(name, list(types)) or "use --import to load a module of your own",
                )
            chosen[name] = cls
        types = chosen
    if names_only:
        names = list(types)
        return ["I can create the following component types:", *(f"   {n}" for n in names or ["(none)"])]
    groups = _group_aliases(types)
    if not groups:
        return ["No component types are known.", "Install a package with components or use --import MODULE."]
    out: list[str] = []
    for name, aliases, cls in groups:
        if out:
            out.append("")
        out.extend(describe_type(name, aliases, cls, registry, show_all=show_all))
    return out


@click.command("types")
@common_options
@click.argument("type_names", nargs=-1, metavar="[TYPE]...")
@click.option(
    "--import",
    "imports",
    multiple=True,
    metavar="MODULE|FILE|DIR",
    help="Also import this module, .py file or folder (as the deployment statement Import does).",
)
@click.option(
    "--all", "show_all", is_flag=True, help="Also list the lifecycle operations every component has."
)
@click.option(
    "--names", "names_only", is_flag=True, help="Only the type names (OCL's displayComponentTypes)."
)
@click.pass_context
def types_command(
    ctx: click.Context,
    type_names: tuple[str, ...],
    imports: tuple[str, ...],
    show_all: bool,
    names_only: bool,
) -> None:
    """List the component types that deployment files can name, with their interfaces.

    Give TYPE names to show only those.  Types come from installed packages (entry points
    rtt_deployer.components), RTT_COMPONENT_PATH and --import.
    """
    from deployer.deployment.plugins import ComponentRegistry

    settings_of(ctx).setup_logging(file_logging=False)
    registry = ComponentRegistry()
    for target in imports:
        registry.import_(target, base_dir=os.getcwd())  # `--import my_components` finds ./my_components.py
    for line in list_types(registry, type_names, show_all=show_all, names_only=names_only):
        click.echo(line)
