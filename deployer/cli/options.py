"""Options every deployer command shares, and the settings object they fill in.

The same options are accepted before the command name (``deployer -l debug run x.xml``) and after
it (``deployer run -l debug x.xml``): each option is declared once here and applied to the group
and to every command, writing into one :class:`Settings` found on the click context.  A value
given after the command wins over one given before it.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import click

from deployer.cli.console import quiet_tracebacks
from deployer.core.logger import LogLevel, parse_level, setup_logging
from deployer.service.journald import JournaldPriorityHandler, stderr_is_journal

DEFAULT_DEPLOYER_NAME = "Deployer"
DEFAULT_SHUTDOWN_TIMEOUT = 10.0
F = TypeVar("F", bound=Callable[..., Any])


@dataclass
class Settings:
    log_level: LogLevel | None = None
    console_log: bool = True
    deployer_name: str = DEFAULT_DEPLOYER_NAME
    site_file: str | None = None
    journald: bool | None = None
    #: OCL command lines: what followed ``--`` (ORB options and the like), kept only to be logged
    passthrough: list[str] = field(default_factory=list)

    def site_file_path(self) -> str | None:
        """The site file to kick-start first: the one given, else ``<DeployerName>-site.cpf`` in CWD."""
        if self.site_file is not None:
            return self.site_file
        default = Path.cwd() / f"{self.deployer_name}-site.cpf"
        return str(default.name) if default.is_file() else None

    def use_journald(self) -> bool:
        return stderr_is_journal() if self.journald is None else self.journald

    def setup_logging(self, *, file_logging: bool = True) -> None:
        journald = self.use_journald()
        handler = JournaldPriorityHandler(sys.stderr) if journald else None
        setup_logging(
            self.log_level,
            console=self.console_log,
            console_handler=handler,
            file_logging=file_logging,
            environ=dict(os.environ),
        )
        if not journald:  # the journal is a log store: it keeps whole tracebacks
            quiet_tracebacks()


def settings_of(ctx: click.Context) -> Settings:
    return ctx.ensure_object(Settings)


def _log_level(ctx: click.Context, param: click.Parameter, value: str | None) -> None:
    if value is None:
        return
    try:
        settings_of(ctx).log_level = parse_level(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc), ctx=ctx, param=param) from None


def _store(field: str) -> Callable[[click.Context, click.Parameter, Any], None]:
    def callback(ctx: click.Context, param: click.Parameter, value: Any) -> None:
        if value is not None:
            setattr(settings_of(ctx), field, value)

    return callback


def _no_console(ctx: click.Context, param: click.Parameter, value: bool | None) -> None:
    if value:
        settings_of(ctx).console_log = False


def common_options(func: F) -> F:
    """Apply the shared options; their values land in :class:`Settings`, not in parameters."""
    options = [
        click.option(
            "-l",
            "--log-level",
            metavar="LEVEL",
            callback=_log_level,
            expose_value=False,
            help="Console log level: Never, Fatal, Critical, Error, Warning, Info, Debug, RealTime "
            "(any case) or 0-7. Overrides ORO_LOGLEVEL (default Warning).",
        ),
        click.option(
            "--no-consolelog",
            is_flag=True,
            default=None,
            callback=_no_console,
            expose_value=False,
            help="No log lines on the console (the log file, ORO_LOGFILE or orocos.log, still gets them).",
        ),
        click.option(
            "--DeployerName",
            "deployer_name",
            metavar="NAME",
            callback=_store("deployer_name"),
            expose_value=False,
            help=f"Name of the deployer component (default {DEFAULT_DEPLOYER_NAME}); also picks the "
            "site file NAME-site.cpf.",
        ),
        click.option(
            "--site-file",
            type=click.Path(exists=True, dir_okay=False),
            callback=_store("site_file"),
            expose_value=False,
            help="Deployment file kick-started before all others "
            "(default: <DeployerName>-site.cpf in the current directory, if there is one).",
        ),
        click.option(
            "--journald/--no-journald",
            default=None,
            callback=_store("journald"),
            expose_value=False,
            help="Prefix log lines with journald priorities (<3>...). "
            "Default: on when stderr is systemd's journal stream (JOURNAL_STREAM).",
        ),
    ]
    for option in reversed(options):
        func = option(func)
    return func


def serving_options(*, duration_help: str, shutdown_timeout_help: str) -> Callable[[F], F]:
    """``--duration`` and ``--shutdown-timeout``, for the commands that deploy and then serve."""
    duration = click.option(
        "--duration",
        type=click.FloatRange(min=0, min_open=True),
        metavar="SECONDS",
        help=duration_help,
    )
    shutdown_timeout = click.option(
        "--shutdown-timeout",
        type=click.FloatRange(min=0, min_open=True),
        default=DEFAULT_SHUTDOWN_TIMEOUT,
        show_default=True,
        metavar="SECONDS",
        help=shutdown_timeout_help,
    )

    def apply(func: F) -> F:
        return duration(shutdown_timeout(func))

    return apply
