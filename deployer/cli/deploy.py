"""What ``run`` and ``check`` do, shared by the ``deployer`` and the OCL-style command lines.

The deployment layer is imported when a command needs it, not when the CLI loads, so ``--help``
and ``props`` stay quick.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

import click

from deployer.cli.files import deployment_files
from deployer.cli.options import Settings
from deployer.cli.report import EXIT_DEPLOYMENT_ERROR, EXIT_OK, print_errors
from deployer.core.logger import ROOT, get_logger, shutdown_logging

if TYPE_CHECKING:
    from deployer.deployment.deployment_component import DeploymentComponent

_log = get_logger("deployer")


class _AlreadyPrinted(logging.Filter):
    """Keeps the deployer's error log lines off the console when the CLI prints them itself.

    The deployer logs each problem as it records it; the CLI prints the same problems as plain
    ``file:line: message`` lines.  The log file still gets every line.
    """

    def __init__(self, deployer: DeploymentComponent) -> None:
        super().__init__()
        self.deployer = deployer

    def filter(self, record: logging.LogRecord) -> bool:
        if record.name != self.deployer.log.name or record.levelno < logging.ERROR:
            return True
        message = record.getMessage()
        return not any(message == error.render() for error in self.deployer.errors)


def make_deployer(settings: Settings) -> DeploymentComponent:
    from deployer.deployment.deployment_component import DeploymentComponent
    from deployer.deployment.dialects import DEFAULT_DIALECT, dialect_named
    from deployer.deployment.plugins import ComponentRegistry

    dialect = DEFAULT_DIALECT if settings.dialect is None else dialect_named(settings.dialect)
    deployer = DeploymentComponent(settings.deployer_name, registry=ComponentRegistry(), dialect=dialect)
    quiet = _AlreadyPrinted(deployer)
    for handler in logging.getLogger(ROOT).handlers:
        if not isinstance(handler, logging.FileHandler):
            handler.addFilter(quiet)
    return deployer


def files_to_start(settings: Settings, files: Sequence[str]) -> list[str]:
    """The site file (if any) then the given files, each checked to be startable."""
    site = settings.site_file_path()
    ordered = deployment_files(([site] if site else []) + list(files))
    if not ordered:
        raise click.UsageError(
            f"nothing to deploy: give a deployment file (.xml or .cpf), or put a "
            f"{settings.deployer_name}-site.cpf in the current directory"
        )
    if settings.passthrough:
        _log.info("ignoring the arguments after '--' (no CORBA here): %s", " ".join(settings.passthrough))
    return ordered


def run_files(
    settings: Settings,
    files: Sequence[str],
    *,
    duration: float | None,
    shutdown_timeout: float,
) -> int:
    """Kick-start ``files`` and serve until a signal (or ``duration``); the exit code."""
    from deployer.service.runner import Runner, RunSettings

    ordered = files_to_start(settings, files)
    settings.setup_logging()
    deployer = make_deployer(settings)
    runner = Runner(
        deployer,
        settings=RunSettings(duration=duration, shutdown_timeout=shutdown_timeout),
        report_errors=print_errors,
    )

    def announce() -> None:
        if not settings.console_log or settings.use_journald():
            return
        how_long = (
            f"running for {duration:g} s" if duration is not None else "running until Ctrl-C or SIGTERM"
        )
        click.echo(f"deployer: {deployer.status_line()}; {how_long}", err=True)

    code = runner.run(ordered, on_ready=announce)
    if runner.hung:
        # A thread is stuck in a hook: do not wait for it at interpreter exit.
        shutdown_logging()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def check_files(settings: Settings, files: Sequence[str]) -> int:
    """Load and configure nothing for real: list every problem as ``file:line: message``."""
    ordered = files_to_start(settings, files)
    settings.setup_logging(file_logging=False)
    deployer = make_deployer(settings)
    problems = deployer.check(ordered)
    for problem in problems:
        click.echo(problem.render())
    if problems:
        count = len(problems)
        click.echo(f"{count} problem{'s' if count != 1 else ''} found in {_files_text(ordered)}")
        return EXIT_DEPLOYMENT_ERROR
    click.echo(f"{_files_text(ordered)}: OK")
    return EXIT_OK


def _files_text(files: Sequence[str]) -> str:
    return ", ".join(files) if len(files) <= 3 else f"{len(files)} files"
