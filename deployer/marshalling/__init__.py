"""Property files: CPF (Orocos XML) and YAML, and the Orocos load/read/update/write operations.

``read_cpf``/``write_cpf`` and ``read_yaml``/``write_yaml`` convert files to and from
PropertyBags; ``read_property_file``/``write_property_file`` pick the format by extension;
:mod:`~deployer.marshalling.operations` and :class:`Marshalling` apply files to a component's
properties with Orocos semantics.  Files are always written atomically.
"""

from deployer.interface.services import register_service
from deployer.marshalling.atomic import atomic_write_bytes, atomic_write_text
from deployer.marshalling.cpf_reader import read_cpf, read_cpf_bytes, read_cpf_string
from deployer.marshalling.cpf_writer import cpf_to_string, write_cpf
from deployer.marshalling.files import file_format, read_property_file, to_text, write_property_file
from deployer.marshalling.service import OROCOS_NAMES, Marshalling, PropertyOwner
from deployer.marshalling.validate import validate_file
from deployer.marshalling.yaml_format import read_yaml, read_yaml_string, write_yaml, yaml_to_string

# Every component gets ``component.marshalling`` (RTT 1.x: a task object present in every TaskContext)
# once this layer is loaded.
register_service("marshalling", Marshalling)

__all__ = [
    "OROCOS_NAMES",
    "Marshalling",
    "PropertyOwner",
    "atomic_write_bytes",
    "atomic_write_text",
    "cpf_to_string",
    "file_format",
    "read_cpf",
    "read_cpf_bytes",
    "read_cpf_string",
    "read_property_file",
    "read_yaml",
    "read_yaml_string",
    "to_text",
    "validate_file",
    "write_cpf",
    "write_property_file",
    "write_yaml",
    "yaml_to_string",
]
