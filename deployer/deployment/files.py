"""Applying the property files a deployment names, in the mode the element name gives."""

from __future__ import annotations

from deployer.deployment.model import PropertyFileMode, PropertyFileSpec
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
