"""Registries and introspection: what the console, scripts and proxies read."""

from __future__ import annotations

import pytest

from deployer.core.task_core import LIFECYCLE_OPERATIONS
from deployer.errors import DuplicateNameError, NameNotFoundError
from deployer.interface import Attribute, DataPort, Event, Property, TaskContext, command, method
from deployer.interface.attributes import Attribute as RuntimeAttribute
from deployer.interface.members import Argument, MemberInfo


class Widget(TaskContext):
    gain = Property(2.5, "Controller gain")
    count = Attribute(0)
    out = DataPort(float, description="The output")
    moved = Event(float, float, "Moved somewhere.", x="X position", y="Y position")

    @method("Scale a value.", value="The value to scale.")
    def scale(self, value: float) -> float:
        return value * self.gain

    @command("Go somewhere.", target="Where to go.")
    def go(self, target: float) -> bool:
        return True


def test_registry_add_get_remove_and_names():
    w = Widget("w")
    extra = RuntimeAttribute("extra", 1)
    assert w.attributes().add(extra) is extra
    assert w.attributes().get("extra") is extra
    assert "extra" in w.attributes()
    assert w.attributes().names() == ["count", "extra"]
    assert len(w.attributes()) == 2
    assert [a.name for a in w.attributes()] == ["count", "extra"]
    assert w.attributes().remove("extra") is True
    assert w.attributes().remove("extra") is False
    assert "extra" not in w.attributes()


def test_missing_member_lists_what_exists_and_suggests():
    w = Widget("w")
    with pytest.raises(NameNotFoundError) as err:
        w.methods().get("scal")
    text = str(err.value)
    assert "component 'w' has no method 'scal'" in text
    assert "scale" in text and "isRunning" in text
    assert "did you mean 'scale'" in text


@pytest.mark.parametrize(
    "add",
    [
        lambda w: w.add_attribute("gain", 1.0),  # a property's name
        lambda w: w.add_property("count", 1),  # an attribute's name
        lambda w: w.add_attribute("start", 1),  # a lifecycle operation's name
        lambda w: w.add_port(DataPort(int, "scale")),  # a method's name
    ],
)
def test_duplicate_names_are_refused_across_kinds(add):
    w = Widget("w")
    with pytest.raises(DuplicateNameError, match="already has a"):
        add(w)


def test_members_describe_themselves_as_data():
    w = Widget("w")
    infos = {m.name: m.describe() for m in w.members()}
    assert infos["gain"] == MemberInfo("gain", "property", "double", "Controller gain")
    assert infos["count"].kind == "attribute"
    assert infos["scale"] == MemberInfo(
        "scale",
        "method",
        "double",
        "Scale a value.",
        (Argument("value", "double", "The value to scale."),),
        "double",
    )
    assert infos["go"].kind == "command" and infos["go"].return_type == "bool"
    assert infos["moved"].arguments == (
        Argument("x", "double", "X position"),
        Argument("y", "double", "Y position"),
    )
    assert infos["moved"].signature() == "void moved( double x, double y )"
    assert infos["out"].direction == "inout" and infos["out"].description == "The output"


def test_lifecycle_operations_come_from_the_core_table():
    w = Widget("w")
    ops = [m for m in w.methods() if m.kind == "operation"]
    assert [m.name for m in ops] == [op.orocos_name for op in LIFECYCLE_OPERATIONS]
    assert w.methods().get("isRunning")() is False
    assert w.methods().get("getErrorCount").return_type == "int"
    assert w.methods().get("getPeriod")() == -1.0
    assert w.methods().get("getState")() == "Stopped"


def test_get_member_finds_every_kind():
    w = Widget("w")
    kinds = {
        name: w.get_member(name).kind for name in ("gain", "count", "scale", "go", "moved", "out", "start")
    }
    assert kinds == {
        "gain": "property",
        "count": "attribute",
        "scale": "method",
        "go": "command",
        "moved": "event",
        "out": "port",
        "start": "operation",
    }
    with pytest.raises(NameNotFoundError, match="did you mean 'gain'"):
        w.get_member("gian")
