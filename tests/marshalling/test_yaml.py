"""YAML property files: layout, lossless CPF <-> YAML, hand-written conveniences, located errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from deployer.errors import ConfigError
from deployer.interface.properties import Property, PropertyBag
from deployer.marshalling import (
    cpf_to_string,
    read_cpf,
    read_cpf_string,
    read_yaml,
    read_yaml_string,
    write_yaml,
    yaml_to_string,
)
from deployer.marshalling.yaml_format import scalar
from tests.marshalling.test_cpf_writer import every_type


def test_layout() -> None:
    bag = PropertyBag(
        "PropertyBag",
        [
            Property("Period", 0.01, "Cycle time"),
            Property("", "ComponentB"),
            Property("Limits", PropertyBag("array", [Property("", 1.5)]), "Joint limits"),
            Property("Empty", PropertyBag("T")),
        ],
    )
    assert yaml_to_string(bag) == (
        "# Orocos properties in YAML form (see docs/property-files.md)\n"
        "properties:\n"
        "  - {name: Period, type: double, value: 0.01, description: Cycle time}\n"
        "  - {type: string, value: ComponentB}\n"
        "  - name: Limits\n"
        "    type: array\n"
        "    description: Joint limits\n"
        "    properties:\n"
        "      - {type: double, value: 1.5}\n"
        "  - name: Empty\n"
        "    type: T\n"
        "    properties: []\n"
    )


def test_every_type_is_lossless() -> None:
    bag = every_type()
    back = read_yaml_string(yaml_to_string(bag))
    assert [(p.name, p.type_name, p.value, p.description) for p in back] == [
        (p.name, p.type_name, p.value, p.description) for p in bag
    ]


def test_cpf_yaml_cpf_is_lossless(reference: Path) -> None:
    for path in sorted(reference.glob("*/*.cpf")):
        bag = read_cpf(path)
        again = read_yaml_string(yaml_to_string(bag))
        assert again == bag, path
        assert cpf_to_string(again) == cpf_to_string(bag)


@pytest.mark.parametrize(
    "text",
    [
        "yes",
        "No",
        "null",
        "~",
        "",
        "3",
        "1.5",
        "0x10",
        "1e5",
        "a: b",
        "#x",
        "- x",
        "[1]",
        "{a}",
        "two  spaces",
        "trailing ",
        " leading",
        'q"uote',
        "back\\slash",
        "tab\there",
        "new\nline",
        "\0\x07\x1b\x7f\x85\u2028\ufeff\ufffe",
        "é ✓ 𝄞",
        "std::vector<double>",
        "!tag",
        "&anchor",
        "*alias",
        "%percent",
        "@at",
        "`tick",
        "'single'",
        "|",
        ">",
    ],
)
def test_any_string_round_trips(text: str) -> None:
    bag = PropertyBag("PropertyBag", [Property(text, text, text), Property("s", PropertyBag(text or "T"))])
    back = read_yaml_string(yaml_to_string(bag))
    prop = next(iter(back))
    assert (prop.name, prop.value, prop.description) == (text, text, text)
    assert back.find("s").value.type == (text or "T")  # type: ignore[union-attr]


def test_plain_scalars_stay_plain() -> None:
    assert scalar("Hello World") == "Hello World"
    assert scalar("ORO_SCHED_RT") == "ORO_SCHED_RT"
    assert scalar("yes") == '"yes"'


def test_special_doubles_and_exponents() -> None:
    bag = PropertyBag("PropertyBag", [Property("a", math.inf), Property("b", -math.inf), Property("c", 1e-5)])
    text = yaml_to_string(bag)
    assert "value: .inf" in text and "value: -.inf" in text and "value: 1.0e-05" in text
    back = read_yaml_string(text)
    assert [p.value for p in back] == [math.inf, -math.inf, 1e-5]
    nan = read_yaml_string("properties:\n  - {name: n, type: double, value: .nan}\n").find("n")
    assert nan is not None and math.isnan(nan.value)


def test_values_are_read_as_their_type_says() -> None:
    bag = read_yaml_string(
        "properties:\n"
        "  - {name: s, type: string, value: 1.10}\n"
        "  - {name: b, type: boolean, value: 1}\n"
        "  - {name: f, type: boolean, value: false}\n"
        "  - {name: d, type: double, value: 3}\n"
        "  - {name: e, type: double, value: 1e5}\n"
        "  - {name: q, type: long, value: '12'}\n"
        "  - {name: c, type: char, value: 7}\n"
        "  - {name: o, type: octet, value: A}\n"
    )
    assert [(p.type_name, p.value) for p in bag] == [
        ("string", "1.10"),
        ("bool", True),
        ("bool", False),
        ("double", 3.0),
        ("double", 100000.0),
        ("int", 12),
        ("char", "7"),
        ("octet", 65),
    ]


def test_types_may_be_left_out_by_hand() -> None:
    bag = read_yaml_string(
        "properties:\n"
        "  - {name: a, value: true}\n"
        "  - {name: b, value: 3}\n"
        "  - {name: c, value: 3.5}\n"
        "  - {name: d, value: text}\n"
        "  - {name: e, value: 99999999999}\n"
        "  - name: s\n"
        "    properties:\n"
        "      - {value: x}\n"
    )
    assert [p.type_name for p in bag] == ["bool", "int", "double", "string", "llong", "PropertyBag"]
    assert bag.find("s").value.type == "PropertyBag"  # type: ignore[union-attr]


def test_sources_carry_line_and_column() -> None:
    bag = read_yaml_string(
        "properties:\n  - {name: a, type: long, value: 1}\n  - name: s\n    properties: []\n", "f.yaml"
    )
    assert [str(p.source) for p in bag] == ["f.yaml:2:5", "f.yaml:3:5"]


def first_line(text: str) -> str:
    with pytest.raises(ConfigError) as caught:
        read_yaml_string(text, "f.yaml")
    return caught.value.first_line()


class TestErrors:
    def test_bad_value_names_line_and_column(self) -> None:
        assert first_line("properties:\n  - {name: a, type: double, value: fast}\n") == (
            "f.yaml:2:36: property 'a' of type double: expected a double number, got 'fast'"
        )

    def test_unknown_type(self) -> None:
        assert first_line("properties:\n  - {name: a, type: real, value: 1}\n").startswith(
            "f.yaml:2:21: property 'a' has unknown type 'real'; expected one of boolean"
        )

    def test_out_of_range(self) -> None:
        assert "out of range for ushort" in first_line(
            "properties:\n  - {name: a, type: ushort, value: -1}\n"
        )

    def test_malformed_yaml(self) -> None:
        assert first_line("properties:\n  - {name: a, type: double\n").startswith(
            "f.yaml:3:1: malformed YAML:"
        )

    def test_missing_properties_key(self) -> None:
        assert (
            first_line("props: []\n")
            == "f.yaml:1:1: expected a mapping with a 'properties' list at the top of the file"
        )

    def test_empty_file(self) -> None:
        assert (
            first_line("") == "f.yaml:1:1: empty property file; expected a mapping with a 'properties' list"
        )

    def test_missing_value(self) -> None:
        assert first_line("properties:\n  - {name: a, type: double}\n") == (
            "f.yaml:2:5: property 'a' has no 'value' (nor 'properties' for a struct)"
        )

    def test_value_and_properties(self) -> None:
        assert "has both 'value' and 'properties'" in first_line(
            "properties:\n  - {name: a, value: 1, properties: []}\n"
        )

    def test_duplicate_key(self) -> None:
        assert (
            first_line("properties:\n  - {name: a, name: b, value: 1}\n")
            == "f.yaml:2:15: duplicate key 'name' in entry"
        )

    def test_list_value(self) -> None:
        assert first_line("properties:\n  - {name: a, value: [1, 2]}\n").startswith(
            "f.yaml:2:22: property 'a': expected a single value"
        )

    def test_entry_not_a_mapping(self) -> None:
        assert first_line("properties:\n  - just text\n").startswith("f.yaml:2:5: expected an entry mapping")


def test_file_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "p.yml"
    write_yaml(every_type(), path)
    assert read_yaml(path) == every_type()


def test_cpf_string_equivalence() -> None:
    text = (
        '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
        '  <simple name="x" type="llong"><value>-5</value></simple>\n</properties>\n'
    )
    assert read_yaml_string(yaml_to_string(read_cpf_string(text))) == read_cpf_string(text)
