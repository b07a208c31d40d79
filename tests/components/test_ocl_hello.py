"""OCL 2's helloworld deployment (the_results -> the_buffer_port over a BUFFER connection) runs."""

from __future__ import annotations

from pathlib import Path

from components.hello import HelloWorld, OCLHelloWorld
from deployer.deployment import ComponentRegistry, DeploymentComponent
from deployer.interface import BufferPort, OutputPort

# The shape of OCL 2's helloworld.xml: two HelloWorlds, peers of each other, one BUFFER connection.
OCL2_HELLO = """<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE properties SYSTEM "cpf.dtd">
<properties>
<simple name="Import" type="string"><value>ocl</value></simple>
<struct name="Hello" type="OCL::HelloWorld">
  <simple name="Server" type="boolean"><value>1</value></simple>
  <simple name="AutoConf" type="boolean"><value>1</value></simple>
  <struct name="Peers" type="PropertyBag"><simple type="string"><value>World</value></simple></struct>
  <struct name="Ports" type="PropertyBag">
    <simple name="the_results" type="string"><value>Link</value></simple>
  </struct>
</struct>
<struct name="World" type="OCL::HelloWorld">
  <simple name="AutoConf" type="boolean"><value>1</value></simple>
  <struct name="Peers" type="PropertyBag"><simple type="string"><value>Hello</value></simple></struct>
  <struct name="Ports" type="PropertyBag">
    <simple name="the_buffer_port" type="string"><value>Link</value></simple>
  </struct>
</struct>
<struct name="Link" type="ConnPolicy">
  <simple name="type" type="long"><value>1</value></simple>
  <simple name="size" type="long"><value>12</value></simple>
</struct>
</properties>
"""


def test_the_ocl_hello_world_keeps_the_manuals_interface_and_adds_ocl_2s_port() -> None:
    hello = OCLHelloWorld("Hello")
    assert isinstance(hello, HelloWorld)
    assert hello.ports().names() == ["the_data_port", "the_buffer_port", "the_results"]


def test_ocl_2s_helloworld_deployment_connects_the_results_to_the_buffer(tmp_path: Path) -> None:
    path = tmp_path / "helloworld.xml"
    path.write_text(OCL2_HELLO)
    registry = ComponentRegistry()
    registry.register("OCL::HelloWorld", OCLHelloWorld)
    dc = DeploymentComponent("Deployer", registry=registry, prepare_realtime=False)
    try:
        assert dc.check([str(path)]) == []
        assert dc.kick_start(str(path)), [e.render() for e in dc.errors]
        hello, world = dc.get_component("Hello"), dc.get_component("World")
        results, buffer = hello.ports().get("the_results"), world.ports().get("the_buffer_port")
        assert isinstance(results, OutputPort) and isinstance(buffer, BufferPort)
        results.write("Hello World")
        assert buffer.pop() == (True, "Hello World")
    finally:
        dc.shutdown(timeout=5.0)
