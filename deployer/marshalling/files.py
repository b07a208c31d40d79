"""One entry point for property files of either format; the file name's extension decides.

``.yaml`` and ``.yml`` are YAML; everything else is CPF XML, as Orocos reads any file name
(deployment files are usually ``.xml``, property files ``.cpf``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from deployer.interface.properties import PropertyBag
from deployer.marshalling.atomic import atomic_write_text
from deployer.marshalling.cpf_reader import read_bytes, read_cpf_bytes
from deployer.marshalling.cpf_writer import cpf_to_string
from deployer.marshalling.reading import Problems
from deployer.marshalling.yaml_format import read_yaml, yaml_to_string

Format = Literal["cpf", "yaml"]

YAML_SUFFIXES = (".yaml", ".yml")


def file_format(path: str | os.PathLike[str]) -> Format:
    return "yaml" if Path(path).suffix.lower() in YAML_SUFFIXES else "cpf"


def read_property_file(path: str | os.PathLike[str], problems: Problems | None = None) -> PropertyBag:
    """The bag in the file; every property carries its file:line (and column for YAML)."""
    name = os.fspath(path)
    if file_format(name) == "yaml":
        return read_yaml(name, problems)
    return read_cpf_bytes(read_bytes(name), name, problems)


def to_text(bag: PropertyBag, fmt: Format) -> str:
    return yaml_to_string(bag) if fmt == "yaml" else cpf_to_string(bag)


def write_property_file(bag: PropertyBag, path: str | os.PathLike[str]) -> None:
    """Write atomically in the format the extension names."""
    atomic_write_text(path, to_text(bag, file_format(path)))
