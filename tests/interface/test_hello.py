"""The seed manual's HelloWorld walkthrough, replayed through the Python API."""

from __future__ import annotations

import logging

import pytest

from components.hello import HelloWorld
from deployer.interface import BufferPort, CommandStatus, ConstantError, DataPort, TaskContext
from deployer.interface.members import Argument

from .conftest import running


@pytest.fixture
def hello():
    h = HelloWorld("Hello")
    act = running(h)
    yield h, act
    h.stop()


def test_creating_and_using_the_component(hello, caplog):
    h, act = hello
    caplog.set_level(logging.INFO, logger="rtt")
    assert h.properties().find("the_property").get() == "Hello World"
    d = h.commands().get("the_command")("World")
    assert d.accepted()
    act.execute()
    assert d.done()
    assert "Hello Command: World" in caplog.text and "Checking Command: World" in caplog.text
    assert h.methods().get("the_method")() == "Hello World"
    h.events().get("the_event")("Hello World")
    act.execute()
    assert "Receiving Event: Hello World" in caplog.text


def test_ls_lists_the_interface(hello):
    h, _ = hello
    by_kind: dict[str, list[str]] = {}
    for member in h.members():
        by_kind.setdefault(member.kind, []).append(member.name)
    assert by_kind["property"] == ["the_property"]
    assert by_kind["attribute"] == ["the_attribute"] and by_kind["constant"] == ["the_constant"]
    assert by_kind["method"] == ["the_method"]
    assert {"isRunning", "start", "stop", "trigger", "update"} <= set(by_kind["operation"])
    assert by_kind["command"] == ["the_command"] and by_kind["event"] == ["the_event"]
    assert by_kind["port"] == ["the_data_port", "the_buffer_port"]
    prop = h.get_member("the_property").describe()
    assert (prop.type_name, prop.description) == ("string", "Hello World Description")
    assert h.get_member("the_constant").get() == "Hello World"


def test_this_prints_the_signatures(hello):
    h, _ = hello
    cmd = h.commands().get("the_command").describe()
    assert cmd.signature() == "bool the_command( string the_arg )"
    assert cmd.description == "Hello Command Description"
    assert cmd.arguments == (
        Argument("the_arg", "string", "Use 'World' as argument to make the command succeed."),
    )
    meth = h.methods().get("the_method").describe()
    assert (meth.signature(), meth.description) == ("string the_method(  )", "Hello Method Description")
    ev = h.events().get("the_event").describe()
    assert ev.signature() == "void the_event( string the_data )"
    assert ev.description == "Hello Event Description"
    assert ev.arguments[0].description == "The data of this event."


def test_a_command_with_the_wrong_argument_fails(hello):
    h, act = hello
    d = h.commands().get("the_command")("Belgium")
    assert d.status is CommandStatus.Accepted  # "queued"
    act.execute()
    assert d.executed() and not d.valid()  # "fail"


def test_changing_attributes_and_emitting_them(hello, caplog):
    h, act = hello
    caplog.set_level(logging.INFO, logger="rtt")
    attr = h.attributes().get("the_attribute")
    assert attr.get() == "Hello World"
    attr.set("Veni Vidi Vici !")
    assert attr.get() == "Veni Vidi Vici !" and h.the_attribute == "Veni Vidi Vici !"
    with pytest.raises(ConstantError):
        h.attributes().get("the_constant").set("x")
    h.events().get("the_event")(attr.get())
    act.execute()
    assert "Receiving Event: Veni Vidi Vici !" in caplog.text


def test_connecting_the_ports_like_the_browser_does(hello, caplog):
    h, _ = hello
    caplog.set_level(logging.INFO, logger="rtt")
    browser = TaskContext("TaskBrowser")
    for port in h.ports():  # '.connect': complementary ports in the browser
        browser.add_port(port.anti_clone())
    browser.connect_peers(h)
    assert browser.connect_ports(h)
    assert "Creating a BufferConnection from the_buffer_port to the_buffer_port with size 13" in caplog.text
    data = {m.name: m for m in h.ports().get("the_data_port").operations()}
    assert data["Get"].description == "Get the current value of this Data Port"
    assert data["Set"].arguments == (Argument("Value", "string", "The new value."),)
    assert data["Get"]() == "World"  # the initial value
    data["Set"]("World!")
    browser_data = browser.ports().get("the_data_port")
    assert isinstance(browser_data, DataPort)
    assert data["Get"]() == "World!" and browser_data.get() == "World!"
    mine, theirs = browser.ports().get("the_buffer_port"), h.ports().get("the_buffer_port")
    assert isinstance(mine, BufferPort) and isinstance(theirs, BufferPort)
    assert theirs.capacity() == 13
    assert mine.push("one") and theirs.pop() == (True, "one")
    assert theirs.pop() == (False, None)
