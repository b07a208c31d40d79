"""The one error hierarchy a user sees.

Every problem caused by input (a file, a command-line flag, a name typed at the console) is a
``ConfigError`` that knows where it came from, so the CLI can print ``path:line:col: message`` as
its first line and exit non-zero without a traceback.  Anything else escaping to the CLI is a bug
and keeps its traceback in the log file.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SourceLocation:
    """Where a value was read from; kept on properties so later stages can blame the right line."""

    path: str
    line: int | None = None
    column: int | None = None

    def __str__(self) -> str:
        parts = [self.path]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)


class RttError(Exception):
    """Base of every error this package raises on purpose."""


class ConfigError(RttError):
    """Bad input: names the place, says what was expected, and what to do about it."""

    def __init__(
        self,
        message: str,
        *,
        location: SourceLocation | None = None,
        hint: str | None = None,
    ) -> None:
        self.message = message
        self.location = location
        self.hint = hint
        super().__init__(self.render())

    def render(self) -> str:
        head = f"{self.location}: {self.message}" if self.location else self.message
        return f"{head}\n  hint: {self.hint}" if self.hint else head

    def first_line(self) -> str:
        return self.render().splitlines()[0]


class TypeMismatchError(ConfigError):
    """A value, argument or connection whose type does not fit."""


class NameNotFoundError(ConfigError, KeyError):
    """A member, peer, component or type looked up by a name that does not exist."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return self.render()


class DuplicateNameError(ConfigError):
    """A second member or component registered under a name already taken."""
