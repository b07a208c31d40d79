"""``deployer-gnulinux``: OCL's deployer command line, for scripts and unit files written for OCL.

Accepted as OCL 2.x does: ``-s/--start FILE`` (repeatable, in order), ``-l/--log-level``,
``--no-consolelog``, ``--DeployerName NAME``, ``--site-file``, ``--check``, ``--version``,
``-d/--daemon`` (accepted; there is no console to leave out yet), ``--minNumberCPU N``; positional
arguments ending in ``.xml .cpf .ops .osd .lua`` are started after the ``-s`` files, arguments
starting with ``_`` (ROS remappings) are ignored, any other positional is the deployer name;
everything after ``--`` (ORB options) is passed over.

Exit codes are this deployer's (0, 1 deployment error, 2 usage) rather than OCL's -1 (255).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click

from deployer import __version__
from deployer.cli.deploy import check_files, run_files
from deployer.cli.files import deployment_files, is_startable_name
from deployer.cli.options import common_options, dialect_option, serving_options, settings_of
from deployer.core.logger import get_logger
from deployer.errors import ConfigError

_log = get_logger("deployer")


def split_passthrough(argv: list[str] | None) -> tuple[list[str], list[str]]:
    """Our arguments, and those after the first ``--`` that belong to someone else."""
    args = list(sys.argv[1:] if argv is None else argv)
    if "--" in args:
        cut = args.index("--")
        return args[:cut], args[cut + 1 :]
    return args, []


def _classify_positionals(ctx: click.Context, args: tuple[str, ...]) -> list[str]:
    """OCL's rule for positional arguments; returns the files, sets the deployer name."""
    settings = settings_of(ctx)
    files: list[str] = []
    for arg in args:
        if arg.startswith("_"):
            continue
        if Path(arg).suffix and Path(arg).is_file() and not is_startable_name(arg):
            deployment_files([arg])  # a file, but not one we can start: say so instead of naming the deployer
        if is_startable_name(arg):
            if not Path(arg).is_file():
                raise click.BadParameter(f"file '{arg}' does not exist", ctx=ctx, param_hint="FILE")
            files.append(arg)
        else:
            settings.deployer_name = arg
    return files


def ocl_command(command_class: type[click.Command]) -> click.Command:
    @click.command(
        "deployer-gnulinux",
        cls=command_class,
        context_settings={"help_option_names": ["-h", "--help"]},
    )
    @common_options
    @dialect_option
    @click.option(
        "-s",
        "--start",
        "start",
        multiple=True,
        type=click.Path(exists=True, dir_okay=False),
        metavar="FILE",
        help="Deployment file to kick-start; repeat for more, processed in order.",
    )
    @click.option("--check", is_flag=True, help="Only check the files (nothing starts); exit 0 when valid.")
    @click.option("-d", "--daemon", is_flag=True, help="Accepted for OCL compatibility: no console.")
    @click.option(
        "--minNumberCPU",
        "min_cpus",
        type=click.IntRange(min=0),
        metavar="N",
        help="Refuse to start on a machine with fewer than N CPUs.",
    )
    @serving_options(
        duration_help="(not in OCL) Shut down by itself after this many seconds.",
        shutdown_timeout_help="(not in OCL) Bound for the ordered shutdown.",
    )
    @click.version_option(__version__, "--version", prog_name="rtt-deployer (deployer-gnulinux)")
    @click.argument("args", nargs=-1, metavar="[FILE.xml|FILE.cpf|DEPLOYER_NAME]...")
    @click.pass_context
    def command(
        ctx: click.Context,
        start: tuple[str, ...],
        check: bool,
        daemon: bool,
        min_cpus: int | None,
        duration: float | None,
        shutdown_timeout: float,
        args: tuple[str, ...],
    ) -> None:
        """The OCL deployer command line: kick-start the files, then run until a signal."""
        settings = settings_of(ctx)
        files = [*start, *_classify_positionals(ctx, args)]
        if min_cpus is not None:
            have = os.cpu_count() or 1
            if have < min_cpus:
                cpus = f"{have} CPU{'s' if have != 1 else ''}"
                raise ConfigError(
                    f"this machine has {cpus}, fewer than --minNumberCPU {min_cpus}",
                    hint="run on a machine with more CPUs or lower --minNumberCPU",
                )
        if daemon:
            _log.debug("--daemon: running without a console, in the foreground (systemd handles daemons)")
        if check:
            ctx.exit(check_files(settings, files))
        ctx.exit(run_files(settings, files, duration=duration, shutdown_timeout=shutdown_timeout))

    return command
