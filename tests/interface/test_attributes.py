"""Attributes, constants and declared properties: typed values, mirrors, refused assignments."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from deployer.errors import ConfigError, TypeMismatchError
from deployer.interface import Attribute, Constant, ConstantError, Property, TaskContext
from deployer.interface.types import UInt, types


@dataclass
class PiGains:
    p: float = 1.0
    i: float = 0.0


types.register_struct(PiGains)


class Tuned(TaskContext):
    param = Property("The String", "Param Description")
    value = Property(1.23, "Value Description")
    limit = Property(5, "A limit", type_info=UInt)
    gains = Property(PiGains(), "PI gains")
    samples = Property([1.0, 2.0], "A list")
    aflag = Attribute(False)
    max = Attribute(5)
    pi = Constant(3.14)


def test_declared_values_read_and_write_through_the_component():
    t = Tuned("t")
    assert (t.param, t.value, t.aflag, t.max, t.pi) == ("The String", 1.23, False, 5, 3.14)
    t.param = "New String"
    t.max = 10
    param = t.properties().find("param")
    assert param is not None and param.get() == "New String"
    assert t.attributes().get("max").get() == 10


def test_assignments_are_converted_and_checked():
    t = Tuned("t")
    t.value = 2  # an int is a fine double
    assert t.value == 2.0 and type(t.value) is float
    with pytest.raises(TypeMismatchError, match="expected a value of type double"):
        t.value = "x"
    with pytest.raises(TypeMismatchError, match=r"attribute t\.max"):
        t.max = "ten"
    with pytest.raises(TypeMismatchError, match="out of range for uint"):
        t.limit = -1
    assert t.value == 2.0 and t.max == 5  # failed assignments change nothing


def test_constant_assignment_is_refused_everywhere():
    t = Tuned("t")
    with pytest.raises(ConstantError, match="cannot assign to 'pi' of component 't': it is a constant"):
        t.pi = 3.0  # type: ignore[assignment]  # the point: a constant refuses assignment
    with pytest.raises(ConstantError):
        t.attributes().get("pi").set(3.0)
    with pytest.raises(ConstantError):
        t.add_constant("e", 2.71).value = 3.0
    assert t.pi == 3.14 and t.attributes().get("pi").kind == "constant"


def test_a_mirror_reads_and_writes_the_original():
    t = Tuned("t")
    other = TaskContext("other")
    other.add_peer(t)
    the_max = other.get_peer("t").attributes().get("max")
    assert the_max.get() == 5
    the_max.set(10)
    assert t.max == 10
    t.max = 11
    assert the_max.get() == 11


def test_struct_properties_hold_dataclasses():
    t = Tuned("t")
    gains = t.properties().find("gains")
    assert gains is not None and gains.type_name == "PiGains"
    t.gains = PiGains(2.0, 0.5)
    assert t.gains == PiGains(2.0, 0.5)
    with pytest.raises(TypeMismatchError):
        t.gains = 3.0  # type: ignore[assignment]  # the point: a wrong type is refused


def test_each_instance_gets_its_own_copy_of_a_mutable_default():
    a, b = Tuned("a"), Tuned("b")
    a.samples.append(3.0)
    assert b.samples == [1.0, 2.0]


def test_properties_in_the_root_bag_keep_declaration_order():
    t = Tuned("t")
    assert t.properties().names() == ["param", "value", "limit", "gains", "samples"]
    param = t.properties().find("param")
    assert param is not None and param.description == "Param Description"


def test_dynamic_attributes_and_properties():
    t = TaskContext("t")
    attr = t.add_attribute("temperature", 20.5, "Measured temperature")
    prop = t.add_property("K", 1.0, "Gain")
    attr.set(21)
    assert attr.get() == 21.0 and attr.type_name == "double"
    assert t.properties().find("K") is prop
    assert [m.kind for m in t.members() if m.name in ("temperature", "K")] == ["property", "attribute"]


def test_declaration_mistakes_fail_when_the_class_is_created():
    with pytest.raises(ConfigError, match=r"Bad\.thing"):

        class Bad(TaskContext):
            thing = Attribute(object())

    with pytest.raises(ConfigError, match="declares a member in a class body"):
        Property("name", "value", "description")


def test_setting_a_declared_attribute_before_init_is_a_clear_error():
    class Early(TaskContext):
        x = Attribute(1)

        def __init__(self) -> None:
            self.x = 2
            super().__init__("early")

    with pytest.raises(ConfigError, match=r"before TaskContext\.__init__ ran"):
        Early()
