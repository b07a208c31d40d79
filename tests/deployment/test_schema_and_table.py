"""schemas/deployment.xsd describes the files we accept; the operation table matches the class."""

from __future__ import annotations

from pathlib import Path

import pytest
from lxml import etree

from deployer.deployment import DEPLOYER_OPERATIONS, DeploymentComponent

from .conftest import Writer, component, flags, periodic, ports

SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "deployment.xsd"
REFERENCE = Path("/work/shared/reference/orocos")


@pytest.fixture(scope="module")
def schema() -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(SCHEMA)))


def test_our_files_validate(schema: etree.XMLSchema, write: Writer) -> None:
    path = write(
        "app.xml",
        '<struct name="C" type="ConnPolicy">'
        '<simple name="type" type="short"><value>1</value></simple></struct>\n'
        + component(
            "S",
            "Sensor",
            periodic(),
            flags(),
            ports(out="C"),
            '<struct name="Supervision" type="PropertyBag"><simple name="OnFatalError" type="string">'
            "<value>restart</value></simple></struct>",
        ),
    )
    assert schema.validate(etree.parse(str(path))), schema.error_log


@pytest.mark.parametrize(
    "name",
    [
        "ocl/deployment-tests-2.x.cpf",
        "ocl/helloworld-2.x.xml",
        "rtt-examples-1.x/deployment-example.cpf",
        "rtt-examples-2.x/hello-7-solution.xml",
        "rtt-examples-2.x/Deployer-site.cpf",
    ],
)
def test_the_orocos_files_validate(schema: etree.XMLSchema, name: str) -> None:
    if not (REFERENCE / name).exists():
        pytest.skip("reference files not available")
    assert schema.validate(etree.parse(str(REFERENCE / name))), schema.error_log


def test_a_bad_statement_or_value_type_is_rejected(schema: etree.XMLSchema, write: Writer) -> None:
    bad_type = write(
        "a.xml",
        '<struct name="S" type="Sensor"><simple name="AutoStart" type="bool">'
        "<value>1</value></simple></struct>",
    )
    assert not schema.validate(etree.parse(str(bad_type)))
    bad_statement = write("b.xml", '<simple name="Imprt" type="string"><value>x</value></simple>')
    assert not schema.validate(etree.parse(str(bad_statement)))


def test_every_operation_in_the_table_exists_under_both_names() -> None:
    for op in DEPLOYER_OPERATIONS:
        assert callable(getattr(DeploymentComponent, op.python_name, None)), op.python_name
        assert hasattr(DeploymentComponent, op.orocos_name), op.orocos_name
    names = [op.orocos_name for op in DEPLOYER_OPERATIONS]
    assert len(names) == len(set(names))
