"""Writing CPF: the exact Orocos layout, escaping, struct and list values, lossless round trips."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pytest

from deployer.errors import ConfigError
from deployer.interface.properties import Property, PropertyBag
from deployer.interface.types import Char, Float32, LLong, Octet, Short, UInt, ULLong, UShort, types
from deployer.marshalling import cpf_to_string, read_cpf, read_cpf_string, write_cpf
from tests.marshalling.conftest import read_with_lxml, tree


def every_type() -> PropertyBag:
    typed = types.for_python
    return PropertyBag(
        "PropertyBag",
        [
            Property("b", True, "a boolean"),
            Property("c", "x", type_info=typed(Char)),
            Property("nul", "\0", type_info=typed(Char)),
            Property("o", 200, type_info=typed(Octet)),
            Property("d", 0.1),
            Property("f", 1.5, type_info=typed(Float32)),
            Property("s16", -3, type_info=typed(Short)),
            Property("i", -2),
            Property("u16", 4, type_info=typed(UShort)),
            Property("u", 4294967295, type_info=typed(UInt)),
            Property("ll", -(2**63), type_info=typed(LLong)),
            Property("ull", 2**64 - 1, type_info=typed(ULLong)),
            Property("str", "Hello World"),
            Property("empty", ""),
        ],
    )


def test_exact_layout() -> None:
    bag = PropertyBag(
        "PropertyBag",
        [
            Property("load1", 3.0),
            Property(
                "bag1",
                PropertyBag(
                    "PropertyBag",
                    [
                        Property("bagload1", 3, "Dimension of the Vector", type_info="short"),
                        Property("deeper", PropertyBag("T", [Property("", "x")])),
                    ],
                ),
                "Bag1",
            ),
            Property("", True),
        ],
    )
    assert cpf_to_string(bag) == (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<!DOCTYPE properties SYSTEM "cpf.dtd">\n'
        "<properties>\n"
        '  <simple name="load1" type="double"><value>3.0</value></simple>\n'
        '  <struct name="bag1" type="PropertyBag">\n'
        "     <description>Bag1</description>\n"
        '     <simple name="bagload1" type="short"><description>Dimension of the Vector</description>'
        "<value>3</value></simple>\n"
        '     <struct name="deeper" type="T">\n'
        '        <simple type="string"><value>x</value></simple>\n'
        "     </struct>\n"
        "  </struct>\n"
        '  <simple type="boolean"><value>1</value></simple>\n'
        "</properties>\n"
    )


def test_empty_bag() -> None:
    assert cpf_to_string(PropertyBag()).endswith("<properties>\n</properties>\n")


def test_every_type_round_trips() -> None:
    bag = every_type()
    text = cpf_to_string(bag)
    assert '<simple name="nul" type="char"><value></value></simple>' in text
    assert '<simple name="o" type="octet"><value>\xc8</value></simple>' in text
    back = read_cpf_string(text)
    assert [(p.name, p.type_name, p.value) for p in back] == [(p.name, p.type_name, p.value) for p in bag]
    assert back.find("b").description == "a boolean"  # type: ignore[union-attr]
    assert cpf_to_string(back) == text


@pytest.mark.parametrize("value", [0.1, 1 / 3, -1e-300, 1e300, 2.0**-1074, 123456789.0])
def test_doubles_are_exact(value: float) -> None:
    bag = read_cpf_string(cpf_to_string(PropertyBag("PropertyBag", [Property("d", value)])))
    assert bag.find("d").value == value  # type: ignore[union-attr]


def test_special_doubles() -> None:
    bag = PropertyBag(
        "PropertyBag", [Property("a", math.inf), Property("b", -math.inf), Property("c", math.nan)]
    )
    back = read_cpf_string(cpf_to_string(bag))
    assert [p.value for p in back][:2] == [math.inf, -math.inf]
    assert math.isnan(back.find("c").value)  # type: ignore[union-attr]


def test_escaping_round_trips() -> None:
    nasty = "a & b < c > d \"quoted\" 'single' \t tab\r\ncrlf\n  spaced  é ✓ 𝄞"
    bag = PropertyBag(
        "PropertyBag",
        [
            Property(nasty, nasty, nasty),
            Property("s", PropertyBag("std::vector<double>", [Property("", 1.0)]), "<desc>"),
        ],
    )
    text = cpf_to_string(bag)
    assert "&amp; b &lt; c &gt; d" in text
    assert 'type="std::vector&lt;double&gt;"' in text
    for reader in (read_cpf_string, lambda t: read_with_lxml(t.encode())):
        back = reader(text)
        first = next(iter(back))
        assert (first.name, first.value, first.description) == (nasty, nasty, nasty)
        assert back.find("s").value.type == "std::vector<double>"  # type: ignore[union-attr]
        assert back.find("s").description == "<desc>"  # type: ignore[union-attr]


def test_characters_xml_cannot_hold_are_refused() -> None:
    bag = PropertyBag("PropertyBag", [Property("bell", "ding\x07")])
    with pytest.raises(ConfigError, match="property 'bell' contains character U\\+0007"):
        cpf_to_string(bag)


@dataclass
class WriterFrame:
    x: float = 0.0
    label: str = ""


def test_struct_and_list_values_are_written_as_structs() -> None:
    types.register_struct(WriterFrame)
    bag = PropertyBag(
        "PropertyBag", [Property("f", WriterFrame(1.0, "a")), Property("v", [1.0, 2.0], "limits")]
    )
    text = cpf_to_string(bag)
    assert '  <struct name="f" type="WriterFrame">\n     <simple name="x" type="double"><value>1.0<' in text
    assert '  <struct name="v" type="array">\n     <description>limits</description>\n' in text
    assert '     <simple type="double"><value>2.0</value></simple>\n' in text
    back = read_cpf_string(text)
    assert types.by_name("WriterFrame").from_bag(back.find("f").value) == WriterFrame(1.0, "a")  # type: ignore[union-attr]
    assert types.by_name("array").from_bag(back.find("v").value) == [1.0, 2.0]  # type: ignore[union-attr]


def test_write_is_atomic_and_reads_back(tmp_path: Path) -> None:
    path = tmp_path / "out.cpf"
    write_cpf(every_type(), path)
    assert tree(read_cpf(path))[0][:3] == ("b", "bool", True)
    assert list(tmp_path.iterdir()) == [path]


def test_reference_files_survive_a_round_trip(reference: Path) -> None:
    for path in sorted(reference.glob("*/*.cpf")):
        first = read_cpf(path)
        text = cpf_to_string(first)
        again = read_cpf_string(text)
        assert first == again, path
        assert cpf_to_string(again) == text


def test_canonical_reference_file_is_reproduced(reference: Path) -> None:
    original = (reference / "rtt" / "property_loading.cpf").read_text()
    written = cpf_to_string(read_cpf(reference / "rtt" / "property_loading.cpf"))
    # Orocos writes the double 3 as "3"; we write the shortest exact form "3.0".
    assert written == original.replace(
        '<value>3</value></simple>\n  <simple name="load2"',
        '<value>3.0</value></simple>\n  <simple name="load2"',
    )
