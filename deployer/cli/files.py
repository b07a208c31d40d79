"""Which files the deployer can start, told apart by extension as OCL's deployer does.

Everything is checked before anything is started, so a typo in the third file does not leave the
first two running.  OCL's message for an unknown extension ("Unknown extension of file: ... Must be
xml, cpf for XML files or, ops, osd or lua for script files.") is kept in spirit but says which
of those this deployer can actually run today.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import click

from deployer.errors import ConfigError, SourceLocation

DEPLOYMENT_EXTENSIONS = (".xml", ".cpf")
SCRIPT_EXTENSIONS = (".ops", ".osd")
LUA_EXTENSIONS = (".lua",)
#: Everything OCL's deployer would take as a file to start (positional arguments included).
STARTABLE_EXTENSIONS = DEPLOYMENT_EXTENSIONS + SCRIPT_EXTENSIONS + LUA_EXTENSIONS


def is_startable_name(arg: str) -> bool:
    return Path(arg).suffix.lower() in STARTABLE_EXTENSIONS


def deployment_files(paths: Iterable[str]) -> list[str]:
    """The paths, once each is known to be a deployment file we can start.

    Raises :class:`click.UsageError` (exit 2) for an extension nobody knows and
    :class:`ConfigError` (exit 1) for a script, which is a real file we cannot run yet.
    """
    out: list[str] = []
    for path in paths:
        suffix = Path(path).suffix.lower()
        if suffix in DEPLOYMENT_EXTENSIONS:
            out.append(path)
        elif suffix in SCRIPT_EXTENSIONS:
            kind = "program script" if suffix == ".ops" else "state machine script"
            raise ConfigError(
                f"scripting is not supported yet: cannot run the {kind} {Path(path).name}",
                location=SourceLocation(path),
                hint="deploy with an XML deployment file (.xml or .cpf); "
                "ProgramScript/StateMachineScript entries come with the scripting layer",
            )
        elif suffix in LUA_EXTENSIONS:
            raise ConfigError(
                "Lua deployment scripts are not supported",
                location=SourceLocation(path),
                hint="deploy with an XML deployment file (.xml or .cpf)",
            )
        else:
            what = f"extension '{suffix}'" if suffix else "no extension"
            raise click.UsageError(
                f"don't know how to start '{path}' ({what}): expected a deployment file ending in "
                ".xml or .cpf (scripts .ops/.osd are not supported yet)"
            )
    return out
