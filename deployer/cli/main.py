"""``deployer``: run, check and inspect deployments from the shell.

Exit codes: 0 success, 1 a deployment error (bad file, failed start, failed or hung shutdown,
a supervisor's shutdown request may choose another non-zero code), 2 a usage error (bad flag,
unknown file extension).  130 after a second Ctrl-C that cut a shutdown short.

``deployer-gnulinux`` (:func:`ocl_main`) is the same program behind OCL's flags, for scripts and
unit files written for OCL's ``deployer-gnulinux``.
"""

from __future__ import annotations

import contextlib
import os
import sys
from typing import Any

import click

from deployer import __version__
from deployer.cli.check import check_command
from deployer.cli.ocl import ocl_command, split_passthrough
from deployer.cli.options import Settings, common_options
from deployer.cli.report import EXIT_DEPLOYMENT_ERROR, EXIT_OK, print_errors, report_bug
from deployer.cli.run import run_command
from deployer.cli.types_cmd import types_command
from deployer.errors import ConfigError


class GuardedGroup(click.Group):
    """Turns input errors into ``file:line: message`` + exit 1 and anything else into a bug line."""

    def invoke(self, ctx: click.Context) -> Any:
        return guarded(super().invoke, ctx)


def guarded(call: Any, ctx: click.Context) -> Any:
    try:
        return call(ctx)
    except (click.exceptions.ClickException, click.exceptions.Exit, click.exceptions.Abort):
        raise
    except ConfigError as error:
        print_errors([error])
        ctx.exit(EXIT_DEPLOYMENT_ERROR)
    except BrokenPipeError:
        # `deployer types | head`: the reader left; not an error, and nothing more can be printed.
        # so that the interpreter's final flush of stdout does not fail again (tests: no real file)
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        ctx.exit(EXIT_OK)
    except KeyboardInterrupt:
        click.echo("deployer: interrupted", err=True)
        ctx.exit(128 + 2)
    except Exception as exc:
        report_bug(exc)
        ctx.exit(EXIT_DEPLOYMENT_ERROR)


@click.group(cls=GuardedGroup, context_settings={"help_option_names": ["-h", "--help"]})
@common_options
@click.version_option(__version__, "--version", prog_name="rtt-deployer")
def cli() -> None:
    """Deploy Orocos-style components from XML deployment files.

    \b
    deployer run configs/demo.xml          deploy, run until Ctrl-C or SIGTERM
    deployer run --duration 5 demo.xml     ... or for 5 seconds
    deployer check demo.xml other.cpf      validate without starting anything
    deployer types                         component types and their interfaces
    deployer props --help                  read, convert and edit property files
    """


cli.add_command(run_command)
cli.add_command(check_command)
cli.add_command(types_command)


def _mount_props() -> None:
    try:
        from deployer.cli.props import props_group
    except ImportError:  # the props commands are optional while they are being built
        return
    cli.add_command(props_group, "props")


_mount_props()


class GuardedCommand(click.Command):
    def invoke(self, ctx: click.Context) -> Any:
        return guarded(super().invoke, ctx)


ocl_cli = ocl_command(GuardedCommand)


def main(argv: list[str] | None = None) -> None:
    """Entry point of ``deployer``."""
    cli.main(args=argv, prog_name="deployer")


def ocl_main(argv: list[str] | None = None) -> None:
    """Entry point of ``deployer-gnulinux`` (OCL's command line)."""
    own, passthrough = split_passthrough(argv)
    ocl_cli.main(args=own, prog_name="deployer-gnulinux", obj=Settings(passthrough=passthrough))


if __name__ == "__main__":  # pragma: no cover
    main()
