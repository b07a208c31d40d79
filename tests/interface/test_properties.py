"""Properties, bags, and the Orocos merge semantics (refresh, update, copy), all transactional."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pytest

from deployer.errors import ConfigError, NameNotFoundError, SourceLocation, TypeMismatchError
from deployer.interface.properties import (
    Property,
    PropertyBag,
    copy_properties,
    decompose_bag,
    refresh_properties,
    refresh_property,
    update_properties,
    update_property,
)
from deployer.interface.types import UInt, types


def bag(*props: Property[Any], type: str = "PropertyBag") -> PropertyBag:
    return PropertyBag(type, props)


def values(b: PropertyBag) -> list[tuple[str, Any]]:
    return [(p.name, values(p.value) if isinstance(p.value, PropertyBag) else p.value) for p in b]


class TestProperty:
    def test_type_inferred_from_value(self) -> None:
        assert Property("p", 1.5).type_name == "double"
        assert Property("p", 1).type_name == "int"
        assert Property("p", True).type_name == "bool"

    def test_explicit_type_by_name_or_info(self) -> None:
        assert Property("p", 3, type_info="double").value == 3.0
        assert Property("p", 3, type_info=types.for_python(UInt)).type_name == "uint"

    def test_setter_checks_the_type_and_names_the_property(self) -> None:
        prop = Property("gain", 1.0, "controller gain", source=SourceLocation("a.cpf", 3))
        prop.set(2)
        assert prop.get() == 2.0
        with pytest.raises(TypeMismatchError) as caught:
            prop.value = "fast"  # type: ignore[assignment]
        assert (
            caught.value.first_line()
            == "a.cpf:3: property 'gain': expected a value of type double, got str 'fast'"
        )
        assert prop.value == 2.0

    def test_bad_initial_value(self) -> None:
        with pytest.raises(TypeMismatchError, match="property 'n'"):
            Property("n", -1, type_info="uint")

    def test_name_is_read_only(self) -> None:
        prop = Property("a", 1)
        with pytest.raises(AttributeError):
            prop.name = "b"  # type: ignore[misc]

    def test_copy_is_deep_for_bags(self) -> None:
        inner = bag(Property("x", 1.0))
        prop = Property("b", inner, "d", source=SourceLocation("f", 1))
        clone = prop.copy()
        clone.value.find("x").set(5.0)  # type: ignore[union-attr]
        assert inner.find("x").value == 1.0  # type: ignore[union-attr]
        assert clone.description == "d" and clone.source == SourceLocation("f", 1)

    def test_copy_of_list_is_independent(self) -> None:
        prop = Property("a", [1.0, 2.0])
        clone = prop.copy()
        clone.value.append(3.0)
        assert prop.value == [1.0, 2.0]

    def test_refresh_takes_fitting_values_only(self) -> None:
        prop = Property("a", 1.0)
        assert prop.refresh(Property("other", 4))
        assert prop.value == 4.0
        assert not prop.refresh(Property("other", "x"))
        assert prop.value == 4.0

    def test_refresh_of_bags_is_recursive_and_all_or_nothing(self) -> None:
        prop = Property("b", bag(Property("x", 1.0), Property("s", "a")))
        good = Property("b", bag(Property("x", 2.0)))
        bad = Property("b", bag(Property("x", 3.0), Property("s", 7)))
        assert prop.refresh(good)
        assert not prop.refresh(bad)
        assert values(prop.value) == [("x", 2.0), ("s", "a")]


class TestBag:
    def test_keeps_order_duplicates_and_unnamed_entries(self) -> None:
        b = bag(Property("Import", "a"), Property("", "peer"), Property("Import", "b"))
        assert b.names() == ["Import", "", "Import"]
        assert b.find("Import").value == "a"  # type: ignore[union-attr]
        assert [p.value for p in b.find_all("Import")] == ["a", "b"]
        assert "Import" in b and "Missing" not in b
        assert len(b) == 3

    def test_remove_updates_the_index(self) -> None:
        first, second = Property("A", 1), Property("A", 2)
        b = bag(first, Property("B", 3), second)
        assert b.remove("A")
        assert b.find("A") is second
        assert b.remove(second)
        assert b.find("A") is None and "A" not in b
        assert not b.remove("A")
        assert not b.remove(first)

    def test_get_path(self) -> None:
        b = bag(Property("outer", bag(Property("inner", bag(Property("leaf", 1.0))))), Property("a.b", 2))
        assert b.get_path("outer.inner.leaf").value == 1.0  # type: ignore[union-attr]
        assert b.get_path("a.b").value == 2  # type: ignore[union-attr]
        assert b.get_path("outer.missing") is None
        assert b.get_path("a.b.c") is None
        assert b.get_path("outer/inner", sep="/").name == "inner"  # type: ignore[union-attr]

    def test_find_in_a_large_bag(self) -> None:
        b = PropertyBag()
        b.extend(Property(f"p{i}", float(i)) for i in range(10_000))
        assert all(b.find(f"p{i}").value == i for i in range(0, 10_000, 7))  # type: ignore[union-attr]

    def test_only_properties_go_in(self) -> None:
        with pytest.raises(TypeError):
            PropertyBag().add(3)  # type: ignore[arg-type]

    def test_copy_is_deep_and_equal(self) -> None:
        b = bag(Property("x", 1.0), Property("sub", bag(Property("y", 2), type="T")))
        clone = b.copy()
        assert clone == b
        clone.get_path("sub.y").set(5)  # type: ignore[union-attr]
        assert clone != b
        assert b.get_path("sub.y").value == 2  # type: ignore[union-attr]

    def test_equality_compares_type_names_and_values(self) -> None:
        assert bag(Property("x", 1.0)) == bag(Property("x", 1.0, "other description"))
        assert bag(Property("x", 1.0)) != bag(Property("x", 1.0), type="T")
        assert bag(Property("x", 1)) != bag(Property("x", 1, type_info="uint"))

    def test_clear(self) -> None:
        b = bag(Property("x", 1.0))
        b.clear()
        assert len(b) == 0 and b.find("x") is None


class TestRefresh:
    def test_never_creates(self) -> None:
        target = bag(Property("a", 1.0))
        assert refresh_properties(target, bag(Property("a", 2.0), Property("extra", 3.0)))
        assert values(target) == [("a", 2.0)]

    def test_strict_missing_fails_and_changes_nothing(self) -> None:
        target = bag(Property("a", 1.0), Property("b", 1.0))
        source = bag(Property("a", 2.0))
        assert refresh_properties(target, source)  # non-strict: fine
        target.find("a").set(1.0)  # type: ignore[union-attr]
        assert not refresh_properties(target, source, strict=True)
        assert values(target) == [("a", 1.0), ("b", 1.0)]
        with pytest.raises(NameNotFoundError, match="property 'b' is missing"):
            refresh_properties(target, source, strict=True, raise_errors=True)

    def test_type_mismatch_late_in_the_bag_changes_nothing(self) -> None:
        target = bag(Property("a", 1.0), Property("n", bag(Property("deep", 1))), Property("z", "s"))
        source = bag(
            Property("a", 9.0),
            Property("n", bag(Property("deep", 9))),
            Property("z", 5, source=SourceLocation("f.cpf", 12)),
        )
        with pytest.raises(TypeMismatchError) as caught:
            refresh_properties(target, source, raise_errors=True)
        assert caught.value.first_line() == (
            "f.cpf:12: 'z' has type string, got int: expected a value of type string, got int 5"
        )
        assert values(target) == [("a", 1.0), ("n", [("deep", 1)]), ("z", "s")]

    def test_nested_paths_in_messages(self) -> None:
        target = bag(Property("outer", bag(Property("x", 1.0))))
        source = bag(Property("outer", bag(Property("x", "no"))))
        with pytest.raises(TypeMismatchError, match=r"'outer\.x' has type double"):
            refresh_properties(target, source, raise_errors=True)

    def test_duplicates_pair_in_order_and_unnamed_by_position(self) -> None:
        target = bag(Property("I", "a"), Property("", 1), Property("I", "b"), Property("", 2))
        source = bag(Property("", 10), Property("I", "x"), Property("I", "y"), Property("", 20))
        assert refresh_properties(target, source)
        assert values(target) == [("I", "x"), ("", 10), ("I", "y"), ("", 20)]

    def test_strict_is_recursive(self) -> None:
        target = bag(Property("b", bag(Property("x", 1.0), Property("y", 1.0))))
        source = bag(Property("b", bag(Property("x", 2.0))))
        assert not refresh_properties(target, source, strict=True)
        assert refresh_properties(target, source)
        assert values(target) == [("b", [("x", 2.0), ("y", 1.0)])]

    def test_simple_where_a_struct_is_expected(self) -> None:
        target = bag(Property("b", bag()))
        with pytest.raises(TypeMismatchError, match="'b' is a struct, got a simple double"):
            refresh_properties(target, bag(Property("b", 1.0)), raise_errors=True)

    def test_sequences_are_replaced_whole(self) -> None:
        long = types.by_name("array").to_bag([1.0, 2.0, 3.0])
        short = types.by_name("array").to_bag([7.0])
        target = bag(Property("v", long))
        assert refresh_properties(target, bag(Property("v", short)))
        assert [p.value for p in target.find("v").value] == [7.0]  # type: ignore[union-attr]

    def test_list_property_from_a_bag(self) -> None:
        target = bag(Property("v", [1.0]))
        source = bag(Property("v", PropertyBag("array", [Property("", 2.0), Property("", 3)])))
        assert refresh_properties(target, source)
        assert target.find("v").value == [2.0, 3.0]  # type: ignore[union-attr]


@dataclass
class MergeGains:
    p: float = 1.0
    i: float = 0.0


class TestStructProperties:
    def test_partial_struct_keeps_other_members(self) -> None:
        types.register_struct(MergeGains)
        target = bag(Property("g", MergeGains(2.0, 3.0)))
        source = bag(Property("g", PropertyBag("MergeGains", [Property("i", 5.0)])))
        assert refresh_properties(target, source)
        assert target.find("g").value == MergeGains(2.0, 5.0)  # type: ignore[union-attr]

    def test_strict_struct_needs_all_members(self) -> None:
        types.register_struct(MergeGains)
        target = bag(Property("g", MergeGains()))
        source = bag(Property("g", PropertyBag("MergeGains", [Property("i", 5.0)])))
        with pytest.raises(NameNotFoundError, match=r"'g\.p' is missing"):
            refresh_properties(target, source, strict=True, raise_errors=True)

    def test_struct_type_string_must_match(self) -> None:
        types.register_struct(MergeGains)
        target = bag(Property("g", MergeGains()))
        source = bag(Property("g", PropertyBag("PropertyBag", [Property("i", 5.0)])))
        with pytest.raises(
            TypeMismatchError, match="has struct type 'MergeGains', got a struct of type 'PropertyBag'"
        ):
            refresh_properties(target, source, raise_errors=True)

    def test_decompose_turns_structs_and_lists_into_bags(self) -> None:
        types.register_struct(MergeGains)
        flat = decompose_bag(bag(Property("g", MergeGains(1.0, 2.0)), Property("v", [1.0]), Property("n", 3)))
        assert [p.type_name for p in flat] == ["PropertyBag", "PropertyBag", "int"]
        assert flat.find("g").value.type == "MergeGains"  # type: ignore[union-attr]
        assert values(flat) == [("g", [("p", 1.0), ("i", 2.0)]), ("v", [("", 1.0)]), ("n", 3)]


class TestUpdate:
    def test_updates_and_creates(self) -> None:
        target = bag(Property("a", 1.0))
        source = bag(Property("a", 2.0), Property("b", "new", "doc"), Property("s", bag(Property("x", 1))))
        assert update_properties(target, source)
        assert values(target) == [("a", 2.0), ("b", "new"), ("s", [("x", 1)])]
        assert target.find("b").description == "doc"  # type: ignore[union-attr]
        source.get_path("s.x").set(7)  # type: ignore[union-attr]
        assert target.get_path("s.x").value == 1  # type: ignore[union-attr]

    def test_extra_duplicates_are_added(self) -> None:
        target = bag(Property("Import", "a"))
        assert update_properties(target, bag(Property("Import", "x"), Property("Import", "y")))
        assert values(target) == [("Import", "x"), ("Import", "y")]

    def test_failure_changes_nothing(self) -> None:
        target = bag(Property("a", 1.0))
        source = bag(Property("new", 1), Property("a", "text"))
        assert not update_properties(target, source)
        assert values(target) == [("a", 1.0)]

    def test_typed_bag_with_other_type_is_rebuilt(self) -> None:
        target = bag(
            Property("act", bag(Property("Period", 1.0), Property("Old", 1), type="PeriodicActivity"))
        )
        source = bag(Property("act", bag(Property("Period", 2.0), type="Activity")))
        assert update_properties(target, source)
        act = target.find("act").value  # type: ignore[union-attr]
        assert act.type == "Activity" and values(act) == [("Period", 2.0)]

    def test_plain_bag_takes_the_source_type(self) -> None:
        target = bag(Property("act", bag(Property("Old", 1))))
        assert update_properties(target, bag(Property("act", bag(Property("New", 2), type="Activity"))))
        act = target.find("act").value  # type: ignore[union-attr]
        assert act.type == "Activity" and values(act) == [("Old", 1), ("New", 2)]


class TestCopyAndPaths:
    def test_copy_properties_duplicates(self) -> None:
        target = bag(Property("a", 1))
        source = bag(Property("a", 2))
        copy_properties(target, source)
        assert values(target) == [("a", 1), ("a", 2)]
        assert target.find_all("a")[1] is not source.find("a")

    def test_refresh_property_by_path(self) -> None:
        target = bag(Property("s", bag(Property("x", 1.0), Property("y", 1.0))))
        source = bag(Property("s", bag(Property("x", 5.0), Property("y", 6.0))))
        assert refresh_property(target, source, "s.x")
        assert values(target) == [("s", [("x", 5.0), ("y", 1.0)])]
        assert not refresh_property(target, source, "s.z")
        with pytest.raises(NameNotFoundError, match=r"no property 's\.z'"):
            refresh_property(target, source, "s.z", raise_errors=True)

    def test_update_property_creates_parents(self) -> None:
        target = bag(Property("other", 1))
        source = bag(Property("s", bag(Property("t", bag(Property("x", 5.0)), "t doc"), type="S")))
        assert update_property(target, source, "s.t.x")
        created = target.find("s")
        assert created is not None and created.value.type == "S"
        assert target.get_path("s.t").description == "t doc"  # type: ignore[union-attr]
        assert values(target) == [("other", 1), ("s", [("t", [("x", 5.0)])])]

    def test_update_property_updates_existing(self) -> None:
        target = bag(Property("s", bag(Property("x", 1.0), Property("y", 1.0))))
        source = bag(Property("s", bag(Property("x", 5.0))))
        assert update_property(target, source, "s.x")
        assert values(target) == [("s", [("x", 5.0), ("y", 1.0)])]

    def test_update_property_through_a_simple_fails(self) -> None:
        target = bag(Property("s", 1))
        source = bag(Property("s", bag(Property("x", 5.0))))
        with pytest.raises(ConfigError, match="'s' is not a struct"):
            update_property(target, source, "s.x", raise_errors=True)
