"""``deployer check FILE...``: validate deployment files without starting anything."""

from __future__ import annotations

import click

from deployer.cli.deploy import check_files
from deployer.cli.options import common_options, dialect_option, settings_of


@click.command("check")
@common_options
@dialect_option
@click.argument("files", nargs=-1, type=click.Path(exists=True, dir_okay=False))
@click.pass_context
def check_command(ctx: click.Context, files: tuple[str, ...]) -> None:
    """Check deployment FILEs: every problem is listed as file:line: message.

    Exit status 0 when all files are valid, 1 otherwise.  Nothing is started and no
    component stays loaded.  The site file, when present, is checked first.
    """
    ctx.exit(check_files(settings_of(ctx), files))
