"""Deployment: component types (plugins), the deployment file model, parser and checks, the
DeploymentComponent that acts on them, and the supervisor that follows components at run time.

See docs/deployment.md for the file format, our extensions and the order of operations.
"""

from deployer.deployment.deployment_component import DeploymentComponent
from deployer.deployment.dialects import DEFAULT_DIALECT, DIALECTS, Dialect, dialect_named
from deployer.deployment.model import (
    Action,
    ActivityKind,
    ActivitySpec,
    ComponentSpec,
    ConnectionSpec,
    DeploymentSpec,
    PeerSpec,
    PortSpec,
    PropertyFileMode,
    PropertyFileSpec,
    SupervisionPolicy,
)
from deployer.deployment.operations import DEPLOYER_OPERATIONS, DeployerOperation
from deployer.deployment.parser import parse_deployment
from deployer.deployment.plugins import ENTRY_POINT_GROUP, ComponentRegistry, component_type
from deployer.deployment.supervisor import EXIT_FATAL_ERROR, EXIT_RUN_TIME_ERROR, Health, Supervisor

__all__ = [
    "DEFAULT_DIALECT",
    "DEPLOYER_OPERATIONS",
    "DIALECTS",
    "ENTRY_POINT_GROUP",
    "EXIT_FATAL_ERROR",
    "EXIT_RUN_TIME_ERROR",
    "Action",
    "ActivityKind",
    "ActivitySpec",
    "ComponentRegistry",
    "ComponentSpec",
    "ConnectionSpec",
    "DeployerOperation",
    "DeploymentComponent",
    "DeploymentSpec",
    "Dialect",
    "Health",
    "PeerSpec",
    "PortSpec",
    "PropertyFileMode",
    "PropertyFileSpec",
    "SupervisionPolicy",
    "Supervisor",
    "component_type",
    "dialect_named",
    "parse_deployment",
]
