"""Options every deployer command shares, and the settings object they fill in.

The same options are accepted before the command name (``deployer -l debug run x.xml``) and after
it (``deployer run -l debug x.xml``): each option is declared once here and applied to the group
and to every command, writing into one :class:`Settings` found on the click context.  A value
given after the command wins over one given before it.

Nothing here imports the deployment or service layers at module level: ``deployer --help`` and
``deployer props`` load this module and should not pay for what only ``run`` and ``check`` use.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import click

from deployer.cli.console import quiet_tracebacks
from deployer.core.logger import LogLevel, parse_level, setup_logging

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
    #: ``--dialect``: the name of a :mod:`deployer.deployment.dialects` dialect, None for the default
    dialect: str | None = None
    #: OCL command lines: what followed ``--`` (ORB options and the like), kept only to be logged
    passthrough: list[str] = field(default_factory=list)

    def site_file_path(self) -> str | None:
        """The site file to kick-start first: the one given, else ``<DeployerName>-site.cpf`` in CWD."""
        if self.site_file is not None:
            return self.site_file
        default = Path.cwd() / f"{self.deployer_name}-site.cpf"
        return str(default.name) if default.is_file() else None

    def use_journald(self) -> bool:
        from deployer.service.journald import stderr_is_journal

        return stderr_is_journal() if self.journald is None else self.journald

    def setup_logging(self, *, file_logging: bool = True) -> None:
        from deployer.service.journald import JournaldPriorityHandler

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


class LazyChoice(click.Choice[str]):
    """A :class:`click.Choice` whose names are asked for only when a value or ``--help`` needs them.

    The dialect names live in the deployment layer, whose import is most of a deployment's
    start-up; reading them while the CLI is being built would make every command pay for it.
    """

    def __init__(self, names: Callable[[], Iterable[str]]) -> None:
        self._names = names
        self._choices: tuple[str, ...] | None = None
        super().__init__((), case_sensitive=True)

    @property  # type: ignore[override]
    def choices(self) -> tuple[str, ...]:
        if self._choices is None:
            self._choices = tuple(self._names())
        return self._choices

    @choices.setter
    def choices(self, value: Iterable[str]) -> None:
        """``Choice.__init__`` assigns the (empty) names; they are read lazily instead."""


def _dialect_names() -> Iterable[str]:
    from deployer.deployment.dialects import DIALECTS

    return DIALECTS


class _ListingChoicesOption(click.Option):
    """Names its choices at the end of its help text, so the metavar can stay a short ``NAME``."""

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        record = super().get_help_record(ctx)
        if record is None or not isinstance(self.type, click.Choice):
            return record
        names = ", ".join(str(choice) for choice in self.type.choices)
        return record[0], f"{record[1]}  [one of: {names}]"


def dialect_option(func: F) -> F:
    """``--dialect NAME``, for the commands that read deployment files (``run``, ``check``)."""
    return click.option(
        "--dialect",
        cls=_ListingChoicesOption,
        metavar="NAME",
        type=LazyChoice(_dialect_names),
        callback=_store("dialect"),
        expose_value=False,
        help="Accept the deployment-file elements of this dialect only: ocl-* is exactly what that "
        "OCL version accepts; the default, rtt-deployer, is every OCL element plus Supervision. "
        "An element the dialect does not know is an error naming the valid ones.",
    )(func)
