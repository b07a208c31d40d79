"""TaskContext: peers, declared interfaces across inheritance, services."""

from __future__ import annotations

import pytest

from deployer.errors import NameNotFoundError
from deployer.interface import (
    Attribute,
    DataPort,
    Event,
    Property,
    ReadDataPort,
    TaskContext,
    WriteDataPort,
    method,
)
from deployer.interface.services import register_service, service_names, unregister_service


def test_add_peer_is_one_way_and_aliases_are_names():
    a, b = TaskContext("A"), TaskContext("B")
    assert a.add_peer(b)
    assert a.has_peer("B") and not b.has_peer("A")
    assert a.get_peer("B") is b
    assert not a.add_peer(b)  # the name is taken
    assert a.add_peer(b, "Bee") and a.peers() == ["B", "Bee"]
    assert not a.add_peer(a)


def test_connect_peers_is_both_ways():
    a, b = TaskContext("A"), TaskContext("B")
    assert a.connect_peers(b)
    assert a.get_peer("B") is b and b.get_peer("A") is a
    assert not a.connect_peers(b)
    assert a.disconnect_peers("B")
    assert a.peers() == [] and b.peers() == []


def test_remove_peer_and_missing_peers():
    a, b = TaskContext("A"), TaskContext("Browser")
    a.add_peer(b)
    with pytest.raises(NameNotFoundError, match="component 'A' has no peer 'Browse'; its peers are: Browser"):
        a.get_peer("Browse")
    assert a.remove_peer("Browser") and not a.remove_peer("Browser")
    assert a.peers() == []


def test_connect_ports_joins_same_named_ports():
    class Producer(TaskContext):
        value = WriteDataPort(float, initial=1.0)
        other = WriteDataPort(int)
        unmatched = WriteDataPort(int)

    class Consumer(TaskContext):
        value = ReadDataPort(float)
        other = ReadDataPort(str)  # wrong type: reported, the rest still connects

    p, c = Producer("p"), Consumer("c")
    assert p.connect_ports(c) is False
    assert c.value.connected() and c.value.get() == 1.0
    assert not c.other.connected() and not p.unmatched.connected()
    assert p.connect_ports(c) is False  # still the one bad pair; the good one is left alone
    assert c.value.connection is p.value.connection


def test_connect_ports_reports_success(caplog):
    class A(TaskContext):
        p = DataPort(str, initial="World")

    a, b = A("a"), A("b")
    with caplog.at_level("INFO", logger="rtt"):
        assert a.connect_ports(b)
    assert "Creating a DataConnection from p to p" in caplog.text
    assert "Connected Port p to peer Task b." in caplog.text
    assert b.p.get() == "World"


def test_declarations_are_inherited_and_extended():
    class Base(TaskContext):
        gain = Property(1.0, "Gain")
        count = Attribute(0)
        changed = Event(int, "Changed.")

        @method("Describe.")
        def describe_me(self) -> str:
            return "base"

    class Derived(Base):
        extra = Property("x", "Extra")

        def describe_me(self) -> str:
            return "derived"

    d = Derived("d")
    assert d.properties().names() == ["gain", "extra"]
    assert d.methods().get("describe_me")() == "derived"
    assert d.gain == 1.0 and d.count == 0
    b = Base("b")
    assert b.properties().names() == ["gain"] and b.methods().get("describe_me")() == "base"


def test_a_plain_attribute_shadows_an_inherited_member():
    class Base(TaskContext):
        gain = Property(1.0, "Gain")

    class Derived(Base):
        gain = 2.0  # type: ignore[assignment]

    assert Derived("d").properties().names() == []


def test_services_are_made_once_per_component():
    made: list[str] = []

    def factory(tc: TaskContext) -> object:
        made.append(tc.name)
        return {"owner": tc.name}

    register_service("test-service", factory)
    try:
        a = TaskContext("a")
        assert a.provides("test-service") == {"owner": "a"}
        assert a.provides("test-service") is a.provides("test-service")
        assert made == ["a"]
    finally:
        unregister_service("test-service")
    with pytest.raises(NameNotFoundError, match="has no service 'test-service'"):
        TaskContext("b").provides("test-service")


def test_marshalling_without_its_layer_says_what_to_import():
    if "marshalling" in service_names():
        pytest.skip("the marshalling layer is loaded in this process")
    with pytest.raises(NameNotFoundError, match=r"import deployer\.marshalling"):
        TaskContext("a").marshalling  # noqa: B018
