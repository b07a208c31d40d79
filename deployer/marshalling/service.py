"""The ``marshalling`` object of a component: its properties to and from files.

Two spellings of one API, for two kinds of caller:

* Python code uses the snake_case methods (``load_properties(file)``...).  They raise a
  :class:`~deployer.errors.ConfigError` that names file:line and what to do, and return None.
* Scripts and the console use the Orocos names (``loadProperties(file)``...).  As in Orocos they
  return True or False; a failure is logged (logger ``rtt.marshalling``) with the same
  message the exception would carry, and nothing is raised.

Either way a failed operation changes nothing: no property value, no file.  The Orocos names are
declared once, below, with the method they wrap; :data:`OROCOS_NAMES` is read off the class.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Concatenate, ParamSpec, Protocol

from deployer.errors import ConfigError
from deployer.interface.properties import PropertyBag
from deployer.marshalling import operations
from deployer.marshalling.reading import LOG

P = ParamSpec("P")
PathLike = str | os.PathLike[str]


class PropertyOwner(Protocol):
    """What a Marshalling needs of a component: its name (for messages) and its properties."""

    @property
    def name(self) -> str: ...

    def properties(self) -> PropertyBag: ...


_WRAPS: dict[object, str] = {}  # each Orocos-named function -> the method it wraps


def _reporting(
    method: Callable[Concatenate[Marshalling, P], None],
) -> Callable[Concatenate[Marshalling, P], bool]:
    """The Orocos-style twin of a method: True on success, False and a logged error on failure."""

    def orocos(self: Marshalling, /, *args: P.args, **kwargs: P.kwargs) -> bool:
        try:
            method(self, *args, **kwargs)
        except ConfigError as exc:
            LOG.error("%s: %s", self.owner.name, exc.render())
            return False
        return True

    orocos.__doc__ = f"Orocos spelling of :meth:`{method.__name__}`: returns False and logs on failure."
    _WRAPS[orocos] = method.__name__
    return orocos


class Marshalling:
    """Property file operations bound to one component (see :mod:`deployer.marshalling.operations`)."""

    def __init__(self, owner: PropertyOwner) -> None:
        self.owner = owner

    def load_properties(self, file: PathLike) -> None:
        """Read the file, updating our properties and creating the ones we lack."""
        operations.load_properties(self.owner.properties(), file)

    def read_properties(self, file: PathLike) -> None:
        """Read all our properties; every one must be in the file with a fitting type."""
        operations.read_properties(self.owner.properties(), file)

    def update_properties(self, file: PathLike) -> None:
        """Read those of our properties that the file has."""
        operations.update_properties(self.owner.properties(), file)

    def read_property(self, name: str, file: PathLike) -> None:
        """Read one property (``name`` may be a dotted path into a struct)."""
        operations.read_property(self.owner.properties(), name, file)

    def write_properties(self, file: PathLike) -> None:
        """Write all our properties into the file, keeping the entries in it that are not ours."""
        operations.write_properties(self.owner.properties(), file)

    def update_file(self, file: PathLike) -> None:
        """Write only those of our properties the file already has."""
        operations.update_file(self.owner.properties(), file)

    def write_property(self, name: str, file: PathLike) -> None:
        """Write one property into the file, keeping everything else in it."""
        operations.write_property(self.owner.properties(), name, file)

    def store_properties(self, file: PathLike) -> None:
        """Replace the file's content with exactly our properties."""
        operations.store_properties(self.owner.properties(), file)

    # The Orocos names: the one table mapping them to the Python API.
    loadProperties = _reporting(load_properties)
    readProperties = _reporting(read_properties)
    updateProperties = _reporting(update_properties)
    readProperty = _reporting(read_property)
    writeProperties = _reporting(write_properties)
    updateFile = _reporting(update_file)
    writeProperty = _reporting(write_property)
    storeProperties = _reporting(store_properties)


#: Orocos operation name -> Python method name, e.g. ``"loadProperties": "load_properties"``.
OROCOS_NAMES: dict[str, str] = {
    name: _WRAPS[member] for name, member in vars(Marshalling).items() if member in _WRAPS
}
