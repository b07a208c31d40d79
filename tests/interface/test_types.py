"""Value types: names in both name spaces, checking, text form, structs and sequences."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pytest

from deployer.errors import ConfigError, DuplicateNameError, NameNotFoundError, TypeMismatchError
from deployer.interface.properties import Property, PropertyBag
from deployer.interface.types import (
    Char,
    Float32,
    LLong,
    Octet,
    Short,
    TypeInfo,
    TypeRegistry,
    UInt,
    ULLong,
    UShort,
    types,
)


@pytest.mark.parametrize(
    ("name", "script_name", "py_type"),
    [
        ("int", "int", int),
        ("long", "int", int),
        ("uint", "uint", int),
        ("ulong", "uint", int),
        ("short", "short", int),
        ("ushort", "ushort", int),
        ("llong", "llong", int),
        ("ullong", "ullong", int),
        ("double", "double", float),
        ("float", "float", float),
        ("bool", "bool", bool),
        ("boolean", "bool", bool),
        ("char", "char", str),
        ("octet", "octet", int),
        ("string", "string", str),
        ("array", "array", list),
        ("std::vector<double>", "array", list),
        ("PropertyBag", "PropertyBag", PropertyBag),
    ],
)
def test_by_name_finds_script_and_cpf_names(name: str, script_name: str, py_type: type) -> None:
    info = types.by_name(name)
    assert info.name == script_name
    assert info.py_type is py_type


def test_cpf_names_used_for_writing() -> None:
    assert types.by_name("int").cpf_type == "long"
    assert types.by_name("uint").cpf_type == "ulong"
    assert types.by_name("bool").cpf_type == "boolean"
    assert types.by_name("array").cpf_type == "array"


def test_unknown_type_name_lists_known_names() -> None:
    with pytest.raises(NameNotFoundError) as caught:
        types.by_name("quaternion")
    message = str(caught.value)
    assert "'quaternion'" in message
    assert "double" in message and "PropertyBag" in message


def test_names_in_registration_order() -> None:
    names = types.names()
    assert names[:2] == ["int", "uint"]
    assert {"double", "string", "array", "PropertyBag"} <= set(names)


class TestConvert:
    def test_int_to_double_is_fine(self) -> None:
        assert types.by_name("double").convert(3) == 3.0
        assert type(types.by_name("double").convert(3)) is float

    def test_bool_is_not_a_number(self) -> None:
        for name in ("int", "double", "uint"):
            with pytest.raises(TypeMismatchError, match="got bool True"):
                types.by_name(name).convert(True)

    def test_int_is_not_a_bool(self) -> None:
        with pytest.raises(TypeMismatchError, match="integers are not booleans"):
            types.by_name("bool").convert(1)

    def test_float_is_not_an_int(self) -> None:
        with pytest.raises(TypeMismatchError, match="expected a value of type int"):
            types.by_name("int").convert(2.0)

    @pytest.mark.parametrize(
        ("name", "low", "high"),
        [
            ("int", -(2**31), 2**31 - 1),
            ("uint", 0, 2**32 - 1),
            ("short", -(2**15), 2**15 - 1),
            ("ushort", 0, 2**16 - 1),
            ("llong", -(2**63), 2**63 - 1),
            ("ullong", 0, 2**64 - 1),
        ],
    )
    def test_integer_ranges(self, name: str, low: int, high: int) -> None:
        info = types.by_name(name)
        assert info.convert(low) == low
        assert info.convert(high) == high
        for outside in (low - 1, high + 1):
            with pytest.raises(TypeMismatchError, match=f"out of range for {name}"):
                info.convert(outside)

    def test_float32_range(self) -> None:
        info = types.by_name("float")
        assert info.convert(3.5e38 / 2) == 1.75e38
        assert math.isinf(info.convert(math.inf))
        with pytest.raises(TypeMismatchError, match="out of range for float"):
            info.convert(1e39)

    def test_char_is_one_character(self) -> None:
        info = types.by_name("char")
        assert info.convert("x") == "x"
        for bad in ("", "xy", 7):
            with pytest.raises(TypeMismatchError):
                info.convert(bad)

    def test_octet_takes_byte_values(self) -> None:
        info = types.by_name("octet")
        assert info.convert(255) == 255
        assert info.convert("A") == 65
        with pytest.raises(TypeMismatchError):
            info.convert(256)

    def test_string_refuses_other_types(self) -> None:
        with pytest.raises(TypeMismatchError, match="expected a value of type string, got int 3"):
            types.by_name("string").convert(3)

    def test_array_converts_elements(self) -> None:
        assert types.by_name("array").convert((1, 2.5)) == [1.0, 2.5]
        with pytest.raises(TypeMismatchError, match="element 1"):
            types.by_name("array").convert([1.0, "x"])


class TestText:
    @pytest.mark.parametrize(("text", "value"), [("1", True), ("0", False), ("true", True), ("false", False)])
    def test_booleans(self, text: str, value: bool) -> None:
        assert types.by_name("bool").from_string(text) is value

    def test_bad_boolean(self) -> None:
        with pytest.raises(TypeMismatchError, match=r"expected a boolean \(1, 0, true or false\), got 'yes'"):
            types.by_name("bool").from_string("yes")

    def test_booleans_written_as_digits(self) -> None:
        assert types.by_name("bool").to_string(True) == "1"
        assert types.by_name("bool").to_string(False) == "0"

    @pytest.mark.parametrize("value", [0.1, 1 / 3, 1e-300, -2.5e300, 123456789.123456789, 5e-324])
    def test_double_round_trips_exactly(self, value: float) -> None:
        info = types.by_name("double")
        assert info.from_string(info.to_string(value)) == value

    def test_double_special_values(self) -> None:
        info = types.by_name("double")
        assert math.isinf(info.from_string(info.to_string(math.inf)))
        assert math.isnan(info.from_string(info.to_string(math.nan)))

    @pytest.mark.parametrize("text", ["1_000", "abc", "", "١٢", "3.5x"])
    def test_numbers_refuse_what_c_would_not_read(self, text: str) -> None:
        with pytest.raises(TypeMismatchError):
            types.by_name("double").from_string(text)
        with pytest.raises(TypeMismatchError):
            types.by_name("int").from_string(text)

    def test_integer_text_with_spaces_and_sign(self) -> None:
        assert types.by_name("int").from_string(" -2 ") == -2
        assert types.by_name("ullong").from_string("18446744073709551615") == 2**64 - 1

    def test_integer_text_out_of_range(self) -> None:
        with pytest.raises(TypeMismatchError, match="out of range for uint"):
            types.by_name("uint").from_string("-1")

    def test_char_text(self) -> None:
        info = types.by_name("char")
        assert info.from_string("") == "\0"
        assert info.to_string("\0") == ""
        with pytest.raises(TypeMismatchError, match="single character"):
            info.from_string("ab")

    def test_string_text_is_kept_verbatim(self) -> None:
        assert types.by_name("string").from_string("  3 3 3 \n") == "  3 3 3 \n"

    def test_defaults(self) -> None:
        assert types.by_name("double").default() == 0.0
        assert types.by_name("bool").default() is False
        assert types.by_name("char").default() == "\0"
        assert types.by_name("array").default() == []
        assert types.by_name("PropertyBag").default() == PropertyBag()


@dataclass
class TypesPoint:
    x: float = 0.0
    y: float = 0.0


@dataclass
class TypesSegment:
    start: TypesPoint
    end: TypesPoint
    label: str = ""
    weights: list[float] = field(default_factory=list)


class TestPythonAnnotations:
    @pytest.mark.parametrize(
        ("annotation", "name"),
        [
            (int, "int"),
            (float, "double"),
            (bool, "bool"),
            (str, "string"),
            (list[float], "array"),
            (list, "array"),
            (PropertyBag, "PropertyBag"),
            (UInt, "uint"),
            (Char, "char"),
            (Float32, "float"),
            (LLong, "llong"),
            (ULLong, "ullong"),
            (Short, "short"),
            (UShort, "ushort"),
            (Octet, "octet"),
        ],
    )
    def test_for_python(self, annotation: object, name: str) -> None:
        assert types.for_python(annotation).name == name

    def test_list_of_other_types_gets_a_plural_sequence(self) -> None:
        info = types.for_python(list[int])
        assert info.name == "ints" and info.is_sequence
        assert types.for_python(list[int]) is info

    def test_unknown_annotation_says_how_to_register(self) -> None:
        class Opaque:
            pass

        with pytest.raises(ConfigError) as caught:
            types.for_python(Opaque)
        assert "register_struct" in caught.value.render()

    @pytest.mark.parametrize(
        ("value", "name"),
        [
            (True, "bool"),
            (3, "int"),
            (3.0, "double"),
            ("x", "string"),
            ([1, 2.0], "array"),
            ([], "array"),
            (["a", "b"], "strings"),
            (PropertyBag(), "PropertyBag"),
        ],
    )
    def test_for_value(self, value: object, name: str) -> None:
        assert types.for_value(value).name == name

    def test_for_value_unknown(self) -> None:
        with pytest.raises(ConfigError, match="cannot infer a property type"):
            types.for_value(object())


class TestStructs:
    def test_register_struct_registers_nested_dataclasses(self) -> None:
        registry = TypeRegistry()
        registry.register(types.by_name("double"))
        registry.register(types.by_name("string"))
        registry.register(types.by_name("array"), annotations=(list[float],))
        info = registry.register_struct(TypesSegment)
        assert info.is_struct and info.name == "TypesSegment"
        assert registry.by_name("TypesPoint").is_struct
        assert registry.register_struct(TypesSegment) is info

    def test_round_trip_through_a_bag(self) -> None:
        info = types.register_struct(TypesSegment)
        value = TypesSegment(TypesPoint(1, 2), TypesPoint(3.5, 4), "s", [0.5])
        bag = info.to_bag(value)
        assert bag.type == "TypesSegment"
        assert bag.names() == ["start", "end", "label", "weights"]
        assert info.from_bag(bag) == value

    def test_from_bag_checks_the_type_string(self) -> None:
        info = types.register_struct(TypesPoint)
        with pytest.raises(
            TypeMismatchError, match="expected a struct of type 'TypesPoint', got one of type 'Other'"
        ):
            info.from_bag(PropertyBag("Other", [Property("x", 1.0)]))

    def test_from_bag_uses_defaults_and_requires_the_rest(self) -> None:
        info = types.register_struct(TypesSegment)
        start = types.register_struct(TypesPoint).to_bag(TypesPoint(1, 1))
        with pytest.raises(TypeMismatchError, match="lacks member 'end'"):
            info.from_bag(PropertyBag("TypesSegment", [Property("start", start)]))
        partial = types.register_struct(TypesPoint).from_bag(PropertyBag("TypesPoint", [Property("y", 2.0)]))
        assert partial == TypesPoint(0.0, 2.0)

    def test_convert_checks_members(self) -> None:
        info = types.register_struct(TypesPoint)
        assert info.convert(TypesPoint(1, 2)) == TypesPoint(1.0, 2.0)
        with pytest.raises(TypeMismatchError, match="member x"):
            info.convert(TypesPoint("a", 2))  # type: ignore[arg-type]

    def test_default_builds_members(self) -> None:
        assert types.register_struct(TypesSegment).default() == TypesSegment(TypesPoint(), TypesPoint())


class TestSequences:
    def test_array_bag_is_unnamed_doubles(self) -> None:
        bag = types.by_name("array").to_bag([1.0, 2.0])
        assert bag.type == "array"
        assert bag.names() == ["", ""]

    def test_legacy_size_element_is_skipped(self) -> None:
        bag = PropertyBag(
            "std::vector<double>",
            [Property("Size", 2), Property("0", 1.0), Property("1", 2.0)],
        )
        assert types.by_name("array").from_bag(bag) == [1.0, 2.0]

    def test_2x_element_names(self) -> None:
        bag = PropertyBag("array", [Property("Element0", 1.5), Property("Element1", 2)])
        assert types.by_name("array").from_bag(bag) == [1.5, 2.0]

    def test_wrong_bag_type(self) -> None:
        with pytest.raises(TypeMismatchError, match="expected a struct of type 'array'"):
            types.by_name("array").from_bag(PropertyBag("PropertyBag"))


class TestRegistry:
    def test_same_registration_twice_is_a_no_op(self) -> None:
        registry = TypeRegistry()
        first = registry.register(TypeInfo("thing", object, "thing"))
        assert registry.register(TypeInfo("thing", object, "thing")) is first

    def test_different_type_under_a_taken_name(self) -> None:
        registry = TypeRegistry()
        registry.register(TypeInfo("thing", object, "thing"))
        with pytest.raises(DuplicateNameError, match="already registered as 'thing'"):
            registry.register(TypeInfo("thing", int, "thing"))

    def test_opaque_type_has_no_text_form(self) -> None:
        info = TypeInfo("thing", object, "thing")
        with pytest.raises(TypeMismatchError, match="no text form"):
            info.from_string("x")
