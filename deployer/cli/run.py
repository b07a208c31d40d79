"""``deployer run FILE...``: deploy and serve until a signal, ``--duration``, or a supervisor says stop."""

from __future__ import annotations

import click

from deployer.cli.deploy import run_files
from deployer.cli.options import common_options, dialect_option, serving_options, settings_of


@click.command("run")
@common_options
@dialect_option
@click.argument("files", nargs=-1, type=click.Path(exists=True, dir_okay=False))
@serving_options(
    duration_help="Shut down by itself after this many seconds (exit 0). Default: run until SIGINT/SIGTERM.",
    shutdown_timeout_help="Give up on an ordered shutdown after this long and exit 1 naming what hung.",
)
@click.pass_context
def run_command(
    ctx: click.Context, files: tuple[str, ...], duration: float | None, shutdown_timeout: float
) -> None:
    """Kick-start each deployment FILE in order (load, configure, start), then run.

    The site file (<DeployerName>-site.cpf in the current directory, or --site-file) is
    kick-started first.  Ctrl-C or SIGTERM shuts everything down in order (a second Ctrl-C
    exits at once); SIGHUP re-reads the components' property files.  Under systemd
    (Type=notify) it reports READY/STATUS/STOPPING and feeds the watchdog while healthy.
    """
    ctx.exit(run_files(settings_of(ctx), files, duration=duration, shutdown_timeout=shutdown_timeout))
