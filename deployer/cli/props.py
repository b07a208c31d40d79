"""``deployer props``: look at, check and convert property files (CPF XML or YAML).

Exit codes: 0 success, 1 a problem with a file (each printed as ``file:line:col: message`` with
a hint line, on stderr), 2 a usage error.  The group reports its own errors, so it behaves the
same mounted under ``deployer`` or run on its own.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import click

from deployer.cli.report import print_errors
from deployer.errors import ConfigError

if TYPE_CHECKING:  # the marshalling layer is imported by the command that runs, not by `deployer`
    from deployer.interface.properties import Property, PropertyBag

EXIT_PROBLEM = 1


def _guard(action: Callable[[], None]) -> None:
    try:
        action()
    except ConfigError as error:
        print_errors([error])
        raise click.exceptions.Exit(EXIT_PROBLEM) from None


def _value_text(prop: Property[Any]) -> str:
    value = prop.value
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    return prop.type_info.to_string(value)


def _entries(count: int) -> str:
    return "1 entry" if count == 1 else f"{count} entries"


def _tree(bag: PropertyBag, indent: str, out: list[str]) -> None:
    from deployer.interface.properties import PropertyBag

    for prop in bag:
        name = prop.name or "(unnamed)"
        note = f"  # {prop.description}" if prop.description else ""
        if isinstance(prop.value, PropertyBag):
            inner: PropertyBag = prop.value
            out.append(f"{indent}struct {name} (type {inner.type}, {_entries(len(inner))}){note}")
            _tree(inner, indent + "   ", out)
        else:
            out.append(f"{indent}{prop.type_info.cpf_type} {name} = {_value_text(prop)}{note}")


@click.group("props")
def props_group() -> None:
    """Read, check and convert property files (.cpf/.xml is CPF XML, .yaml/.yml is YAML)."""


@props_group.command("show")
@click.argument("file", type=click.Path(dir_okay=False))
def show_command(file: str) -> None:
    """Print FILE as a tree: type, name, value and description of every entry."""

    from deployer.marshalling.files import file_format, read_property_file

    def show() -> None:
        bag = read_property_file(file)
        lines = [f"{file} ({file_format(file)}, {_entries(len(bag))})"]
        _tree(bag, "  ", lines)
        click.echo("\n".join(lines))

    _guard(show)


@props_group.command("validate")
@click.argument("file", type=click.Path(dir_okay=False))
def validate_command(file: str) -> None:
    """Check FILE; print every problem as file:line:col: message, exit 1 if there is any."""
    from deployer.marshalling.validate import validate_file

    problems = validate_file(file)
    print_errors(problems)
    if problems:
        raise click.exceptions.Exit(EXIT_PROBLEM)
    click.echo(f"{file}: valid")


@props_group.command("convert")
@click.argument("source", metavar="IN", type=click.Path(dir_okay=False))
@click.argument("target", metavar="OUT", type=click.Path(dir_okay=False))
def convert_command(source: str, target: str) -> None:
    """Convert IN to OUT, CPF <-> YAML as the extensions say; OUT is replaced atomically."""

    from deployer.marshalling.files import file_format, read_property_file, write_property_file

    def convert() -> None:
        write_property_file(read_property_file(source), target)
        click.echo(f"wrote {target} ({file_format(target)})")

    _guard(convert)
