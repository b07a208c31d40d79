"""Applying the property files a deployment names, in the mode the element name gives, and
naming the deployment entry in what goes wrong with one."""

from __future__ import annotations

from deployer.deployment.model import PropertyFileMode, PropertyFileSpec
from deployer.errors import ConfigError, SourceLocation
from deployer.interface.properties import PropertyBag
from deployer.marshalling import operations


def apply_property_file(bag: PropertyBag, file: PropertyFileSpec) -> None:
    """``PropertyFile`` strict, ``UpdateProperties`` only what the file has, ``LoadProperties``
    also creating what the bag lacks; raises a located ConfigError and then changes nothing."""
    if file.mode is PropertyFileMode.READ:
        operations.read_properties(bag, file.path)
    elif file.mode is PropertyFileMode.UPDATE:
        operations.update_properties(bag, file.path)
    else:
        operations.load_properties(bag, file.path)


def in_context(exc: ConfigError, file: PropertyFileSpec, component: str, what: str = "") -> ConfigError:
    """A property-file error that also names the deployment entry that named the file."""
    where = (
        f" ({file.mode.value} '{file.written}' of '{component}' at {file.location})" if file.location else ""
    )
    prefix = f"{what} {component}: " if what else ""
    return type(exc)(
        f"{prefix}{exc.message}{where}", location=exc.location or SourceLocation(file.path), hint=exc.hint
    )
