"""Reading CPF: every type, structs and both array dialects, tolerance, and every error's message."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import pytest

from deployer.errors import ConfigError
from deployer.interface.properties import Property, PropertyBag
from deployer.marshalling import read_cpf, read_cpf_string
from deployer.marshalling.cpf_scanner import scan_bytes
from deployer.marshalling.cpf_writer import cpf_to_string
from tests.marshalling.conftest import read_with_lxml, reference_files, tree

HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
TAIL = "</properties>\n"


def cpf(*lines: str) -> str:
    return HEAD + "".join(f"  {line}\n" for line in lines) + TAIL


def simple(type_string: str, value: str, name: str = "p") -> str:
    return f'<simple name="{name}" type="{type_string}"><value>{value}</value></simple>'


def read_both(text: str, *, fast_path: bool | None = None) -> list[Any]:
    """Read with the fast scanner and with lxml; they must agree on everything.

    ``fast_path`` says, when given, whether the scanner must read the text itself.
    """
    if fast_path is not None:
        assert (scan_bytes(text.encode(), "t.cpf") is not None) == fast_path
    fast = read_cpf_string(text, "t.cpf")
    slow = read_with_lxml(text.encode(), "t.cpf")
    assert tree(fast) == tree(slow)
    return tree(fast)


UNKNOWN_ENTITY = (
    "t.cpf:4: XML entity &unknown; in <value> is not expanded; "
    "a CPF file may use only the XML built-in entities"
)


def error_both(text: str) -> str:
    """The first line of the error both readers give; the scanner must leave the text to lxml."""
    assert scan_bytes(text.encode(), "t.cpf") is None
    with pytest.raises(ConfigError) as slow:
        read_with_lxml(text.encode(), "t.cpf")
    assert first_line(text) == slow.value.first_line()
    return slow.value.first_line()


@pytest.mark.parametrize(
    ("type_string", "text", "type_name", "value"),
    [
        ("boolean", "1", "bool", True),
        ("boolean", "0", "bool", False),
        ("boolean", "true", "bool", True),
        ("boolean", "false", "bool", False),
        ("char", "c", "char", "c"),
        ("char", "", "char", "\0"),
        ("octet", "A", "octet", 65),
        ("uchar", "A", "octet", 65),
        ("double", "3", "double", 3.0),
        ("double", "-1.5e-3", "double", -0.0015),
        ("float", "15.0", "float", 15.0),
        ("short", "-2", "short", -2),
        ("long", "-2", "int", -2),
        ("ushort", "4", "ushort", 4),
        ("ulong", "4294967295", "uint", 4294967295),
        ("llong", "9223372036854775807", "llong", 9223372036854775807),
        ("ullong", "18446744073709551615", "ullong", 18446744073709551615),
        ("string", "Hello World", "string", "Hello World"),
        ("string", "  3 3 3 ", "string", "  3 3 3 "),
        ("string", "", "string", ""),
    ],
)
def test_every_type(type_string: str, text: str, type_name: str, value: object) -> None:
    ((name, got_type, got_value, _, where),) = read_both(cpf(simple(type_string, text)))
    assert (name, got_type, got_value) == ("p", type_name, value)
    assert where == ("t.cpf", 4, None)


def test_structs_keep_their_type_description_and_order() -> None:
    text = cpf(
        '<struct name="Activity" type="PeriodicActivity">',
        "   <description>runs it</description>",
        '   <simple name="Period" type="double"><description>s</description><value>0.1</value></simple>',
        '   <struct name="Peers" type="PropertyBag">',
        '      <simple type="string"><value>B</value></simple>',
        '      <simple type="string"><value>C</value></simple>',
        "   </struct>",
        "</struct>",
        '<simple name="Import" type="string"><value>one</value></simple>',
        '<simple name="Import" type="string"><value>two</value></simple>',
    )
    assert read_both(text) == [
        (
            "Activity",
            "PropertyBag",
            "PeriodicActivity",
            [
                ("Period", "double", 0.1, "s", ("t.cpf", 6, None)),
                (
                    "Peers",
                    "PropertyBag",
                    "PropertyBag",
                    [
                        ("", "string", "B", "", ("t.cpf", 8, None)),
                        ("", "string", "C", "", ("t.cpf", 9, None)),
                    ],
                    "",
                    ("t.cpf", 7, None),
                ),
            ],
            "runs it",
            ("t.cpf", 4, None),
        ),
        ("Import", "string", "one", "", ("t.cpf", 12, None)),
        ("Import", "string", "two", "", ("t.cpf", 13, None)),
    ]


def test_sequence_element_reads_as_struct_of_type_sequence() -> None:
    bag = read_cpf_string(
        cpf('<sequence name="s" type="whatever">', simple("long", "1", "Element0"), "</sequence>")
    )
    assert bag.find("s").value.type == "Sequence"  # type: ignore[union-attr]


def test_1x_legacy_vector_file(reference: Path) -> None:
    from deployer.interface.types import types

    bag = read_cpf(reference / "rtt" / "property_test_vect-1.6.cpf")
    limits = bag.find("driveLimits")
    assert limits is not None and limits.description == "velocity limits of the axes, (rad/s)"
    assert limits.value.type == "std::vector<double>"
    assert types.by_name("array").from_bag(limits.value) == [1.0] * 6


def test_every_reference_file_reads_the_same_both_ways(reference: Path) -> None:
    for path in reference_files():
        data = path.read_bytes()
        fast = scan_bytes(data, str(path))
        slow = read_with_lxml(data, str(path))
        assert fast is None or tree(fast) == tree(slow), path
        assert tree(read_cpf(path)) == tree(slow)


def test_our_own_output_takes_the_fast_path() -> None:
    bag = read_cpf_string(
        cpf(simple("double", "1"), '<struct name="s" type="T">', simple("string", "x"), "</struct>")
    )
    assert scan_bytes(cpf_to_string(bag).encode(), "x") is not None


def test_layouts_the_fast_path_leaves_to_lxml_read_the_same() -> None:
    variants = [
        cpf('<simple type="double" name="p"><value>1</value></simple>'),  # attribute order
        cpf('<simple name="p" type="double"><value>1</value><description>d</description></simple>'),
        cpf('<simple name="p" type="string"><value><![CDATA[<x>]]></value></simple>'),
        cpf("<simple name='p' type='long'><value>3</value></simple>"),
        cpf('<simple name="p" type="string"><value/></simple>'),
        cpf('<struct name="e" type="T"/>'),
        cpf('<simple name="p" type="string"><value>two\r\nlines</value></simple>'),
        cpf("<!-- a\n multi-line comment -->", simple("long", "1")),
        HEAD.replace("UTF-8", "ISO-8859-1") + "  " + simple("string", "x") + "\n" + TAIL,
    ]
    for text in variants:
        read_both(text)


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("a &amp; b", "a & b"),
        ("&lt;x&gt; &quot;q&quot; &apos;a&apos;", "<x> \"q\" 'a'"),
        ("&#65;&#x42;&#x0043;&#0068;&#xe9;&#x1F600;", "ABCD\xe9\U0001f600"),
        ("tab&#9;lf&#10;cr&#13;", "tab\tlf\ncr\r"),  # references are not normalised away
        ("&amp;amp; &amp;#38;", "&amp; &#38;"),  # resolved once, not twice
        ("]]&gt;", "]]>"),
        ("&#x3c;![CDATA[x]]&#x3e;", "<![CDATA[x]]>"),
    ],
)
def test_references_in_values_read_the_same_on_the_fast_path(text: str, value: str) -> None:
    ((_, _, got, _, _),) = read_both(cpf(simple("string", text)), fast_path=True)
    assert got == value


def test_references_in_names_descriptions_and_types_read_the_same_on_the_fast_path() -> None:
    text = cpf(
        '<struct name="a&amp;b" type="T&lt;1&gt;">',
        "   <description>x &gt; 0 &amp;&amp; y &lt; 1</description>",
        '   <simple name="&quot;q&quot;&#9;" type="doub&#108;e"><description>&apos;s&apos;</description>'
        "<value>&#49;.5</value></simple>",
        "</struct>",
    )
    ((name, _, bag_type, ((inner, type_name, value, doc, _),), description, _),) = read_both(
        text, fast_path=True
    )
    assert (name, bag_type, description) == ("a&b", "T<1>", "x > 0 && y < 1")
    assert (inner, type_name, value, doc) == ('"q"\t', "double", 1.5, "'s'")


def test_a_reference_to_a_non_ascii_digit_is_no_number_either_way() -> None:
    # float() would take U+0661 (ARABIC-INDIC DIGIT ONE); a CPF double is ASCII on either path
    error_both(cpf(simple("double", "&#x661;")))


@pytest.mark.parametrize(
    "value",
    [
        "&#X41;",  # the x of a hexadecimal reference is lower case
        "&#0;",
        "&#;",
        "&#x;",
        "&#xD800;",
        "&#xFFFE;",
        "&#x110000;",
        "&#99999999999999999999;",
        "&amp",
        "a & b",
        "]]>",
    ],
)
def test_malformed_references_are_reported_by_lxml_with_line_and_column(value: str) -> None:
    line = error_both(cpf(simple("string", value)))
    assert line.startswith("t.cpf:4:") and line.split(":")[2].isdigit()
    assert "malformed XML" in line


def test_an_undefined_entity_is_left_to_lxml() -> None:
    text = cpf(simple("string", "a&unknown;b"))
    assert scan_bytes(text.encode(), "t.cpf") is None
    # the DOCTYPE names an external DTD lxml does not load, so lxml alone would read "a"
    assert error_both(text) == UNKNOWN_ENTITY
    no_doctype = '<?xml version="1.0"?>\n<properties>\n  ' + simple("string", "&unknown;") + "\n" + TAIL
    assert error_both(no_doctype).startswith("t.cpf:3:")
    assert "Entity 'unknown' not defined" in error_both(no_doctype)


def test_cdata_is_still_left_to_lxml() -> None:
    read_both(
        cpf('<simple name="p" type="string"><value><![CDATA[a & <b>]]></value></simple>'), fast_path=False
    )


def test_what_our_writer_escapes_takes_the_fast_path() -> None:
    awkward = "a & b < c > d \"e\" 'f' ]]> &amp; &#65;\t\r\n"
    bag = PropertyBag()
    bag.add(Property(awkward, awkward, awkward))
    inner = PropertyBag(awkward)
    inner.add(Property("c", "x", awkward))
    bag.add(Property(awkward, inner, awkward))
    text = cpf_to_string(bag)
    assert "&amp;" in text and "&lt;" in text and "&gt;" in text
    fast = scan_bytes(text.encode(), "t.cpf")
    assert fast is not None
    assert tree(fast) == tree(read_with_lxml(text.encode(), "t.cpf"))
    prop = fast.find(awkward)
    assert prop is not None and (prop.value, prop.description) == (awkward, awkward)


def test_the_shipped_plant_configuration_takes_the_fast_path() -> None:
    data = (Path(__file__).resolve().parents[2] / "configs" / "plant.cpf").read_bytes()
    assert b"&gt;" in data
    fast = scan_bytes(data, "plant.cpf")
    assert fast is not None
    assert tree(fast) == tree(read_with_lxml(data, "plant.cpf"))


def test_unknown_tags_are_skipped_with_a_warning(caplog: pytest.LogCaptureFixture) -> None:
    text = cpf(
        '<simple name="p" type="long"><value>1</value><choices><choice>1</choice></choices></simple>',
        "<comment>what</comment>",
        simple("long", "2", "q"),
    )
    with caplog.at_level(logging.WARNING, logger="rtt.marshalling"):
        assert [p.name for p in read_cpf_string(text, "t.cpf")] == ["p", "q"]
    messages = [r.getMessage() for r in caplog.records]
    assert "t.cpf:4: unrecognised XML tag <choices> in simple 'p': ignoring it" in messages
    assert "t.cpf:5: unrecognised XML tag <comment> in <properties>: ignoring it" in messages


def test_wide_short_is_read_as_long_with_a_warning(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger="rtt.marshalling"):
        prop = read_cpf_string(cpf(simple("short", "100000")), "t.cpf").find("p")
    assert prop is not None and (prop.type_name, prop.value) == ("int", 100000)
    assert "reading it as type long" in caplog.text


def test_an_encoding_declaration_is_honoured_for_bytes(tmp_path: Path) -> None:
    path = tmp_path / "latin.cpf"
    path.write_bytes(
        (HEAD.replace("UTF-8", "ISO-8859-1") + "  " + simple("string", "caf\xe9") + "\n" + TAIL).encode(
            "latin-1"
        )
    )
    assert read_cpf(path).find("p").value == "caf\xe9"  # type: ignore[union-attr]


def first_line(text: str) -> str:
    with pytest.raises(ConfigError) as caught:
        read_cpf_string(text, "t.cpf")
    assert caught.value.hint
    return caught.value.first_line()


class TestErrors:
    def test_unknown_type(self) -> None:
        assert first_line(cpf(simple("quaternion", "1"))) == (
            "t.cpf:4: property 'p' has unknown type 'quaternion'; expected one of boolean, char, octet, "
            "double, float, short, long, ushort, ulong, llong, ullong, string"
        )

    def test_empty_type_is_an_unknown_type_not_a_silent_drop(self) -> None:
        text = cpf('<simple name="p" type=""><value>1</value></simple>')
        assert scan_bytes(text.encode(), "t.cpf") is None  # only the full reader reports it
        expected = "t.cpf:4: property 'p' has unknown type ''; expected one of boolean"
        assert first_line(text).startswith(expected)

    def test_an_undefined_entity_is_an_error_not_a_truncated_value(self) -> None:
        text = cpf('<simple name="p" type="string"><value>a&unknown;b</value></simple>')
        assert "<!DOCTYPE" in text  # with a DOCTYPE, lxml alone would read the value as "a"
        assert first_line(text) == UNKNOWN_ENTITY

    def test_missing_type(self) -> None:
        assert first_line(cpf('<simple name="p"><value>1</value></simple>')).startswith(
            "t.cpf:4: property 'p' has no type; expected one of boolean"
        )

    def test_unparseable_number(self) -> None:
        assert first_line(cpf("", simple("double", "1.5x"))) == (
            "t.cpf:5: property 'p' of type double: expected a double number, got '1.5x'"
        )

    def test_out_of_range_number(self) -> None:
        assert first_line(cpf(simple("ulong", "-1"))) == (
            "t.cpf:4: property 'p' of type ulong: -1 is out of range for uint (0..4294967295)"
        )

    def test_bad_boolean(self) -> None:
        assert first_line(cpf(simple("boolean", "yes", "AutoConf"))) == (
            "t.cpf:4: property 'AutoConf' of type boolean: "
            "expected a boolean (1, 0, true or false), got 'yes'"
        )

    def test_bad_char(self) -> None:
        assert "expected a single character for char, got 'ab'" in first_line(cpf(simple("char", "ab")))

    def test_missing_value(self) -> None:
        assert first_line(cpf('<simple name="p" type="long"></simple>')) == (
            "t.cpf:4: property 'p' of type long has no <value> element"
        )

    def test_struct_without_type(self) -> None:
        assert (
            first_line(cpf('<struct name="s"></struct>'))
            == "t.cpf:4: struct property 's' has no type attribute"
        )

    def test_malformed_xml_names_line_and_column(self) -> None:
        line = first_line(cpf(simple("long", "1"), '<simple name="q" type="long"><value>2</value></simpl>'))
        assert line.startswith("t.cpf:5:")
        assert line.split(":")[2].isdigit()
        assert "malformed XML" in line

    def test_empty_file(self) -> None:
        assert first_line("").startswith("t.cpf:1")

    def test_wrong_root(self) -> None:
        assert first_line('<?xml version="1.0"?>\n<props/>\n') == (
            "t.cpf:2: expected a <properties> root element, found <props>"
        )

    def test_missing_file(self, tmp_path: Path) -> None:
        with pytest.raises(ConfigError) as caught:
            read_cpf(tmp_path / "nope.cpf")
        assert (
            caught.value.first_line()
            == f"{tmp_path / 'nope.cpf'}: cannot read property file: No such file or directory"
        )

    def test_entities_are_not_expanded(self) -> None:
        text = (
            '<?xml version="1.0"?>\n<!DOCTYPE properties [<!ENTITY x SYSTEM "/etc/passwd">]>\n'
            '<properties><simple name="p" type="string"><value>&x;</value></simple></properties>\n'
        )
        with pytest.raises(ConfigError, match=r"XML entity &x; in <value> is not expanded"):
            read_cpf_string(text)  # never read from /etc/passwd: refused, not expanded
