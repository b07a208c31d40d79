"""``deployer props show|validate|convert`` and the validator behind it."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from deployer.cli.props import props_group
from deployer.marshalling import read_property_file, validate_file

HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'
GOOD = (
    HEAD
    + '  <simple name="Period" type="double"><description>cycle</description><value>0.5</value></simple>\n'
    '  <struct name="Peers" type="PropertyBag">\n'
    '     <simple type="string"><value>B "quoted"</value></simple>\n'
    "  </struct>\n"
    "</properties>\n"
)
BAD = (
    HEAD + '  <simple name="a" type="double"><value>fast</value></simple>\n'
    '  <simple name="b" type="real"><value>1</value></simple>\n'
    "  <extra/>\n"
    '  <simple name="c" type="long"><value>1</value><description>late</description></simple>\n'
    '  <simple name="d" type="ulong"><value>-4</value></simple>\n'
    "</properties>\n"
)


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(props_group, list(args))
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result.exit_code, result.stdout, result.stderr


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_show_prints_a_tree(tmp_path: Path) -> None:
    path = write(tmp_path, "p.cpf", GOOD)
    code, out, err = run("show", str(path))
    assert (code, err) == (0, "")
    assert out == (
        f"{path} (cpf, 2 entries)\n"
        "  double Period = 0.5  # cycle\n"
        "  struct Peers (type PropertyBag, 1 entry)\n"
        '     string (unnamed) = "B \\"quoted\\""\n'
    )


def test_show_error_is_one_located_line_and_a_hint(tmp_path: Path) -> None:
    path = write(tmp_path, "p.cpf", BAD)
    code, out, err = run("show", str(path))
    assert code == 1 and out == ""
    lines = err.splitlines()
    assert lines[0] == f"{path}:4: property 'a' of type double: expected a double number, got 'fast'"
    assert lines[1].startswith("  hint: ")
    assert "Traceback" not in err


def test_show_missing_file(tmp_path: Path) -> None:
    code, _, err = run("show", str(tmp_path / "none.cpf"))
    assert code == 1
    assert err.startswith(f"{tmp_path / 'none.cpf'}: cannot read property file")


def test_validate_good_file(tmp_path: Path) -> None:
    path = write(tmp_path, "p.cpf", GOOD)
    assert run("validate", str(path)) == (0, f"{path}: valid\n", "")


def test_validate_reports_every_problem(tmp_path: Path) -> None:
    path = write(tmp_path, "p.cpf", BAD)
    code, out, err = run("validate", str(path))
    assert code == 1 and out == ""
    heads = [line for line in err.splitlines() if not line.startswith("  hint:")]
    assert heads == [
        f"{path}:4:3: property 'a' of type double: expected a double number, got 'fast'",
        f"{path}:5:3: property 'b' has unknown type 'real'; expected one of boolean, char, octet, double, "
        "float, short, long, ushort, ulong, llong, ullong, string",
        f"{path}:6:3: unrecognised XML tag <extra> in <properties>; readers skip it",
        f"{path}:7:48: Element 'description': This element is not expected. Expected is one of "
        "( choices, defaultvalue ).",
        f"{path}:8:3: property 'd' of type ulong: -4 is out of range for uint (0..4294967295)",
    ]


def test_validate_malformed_xml(tmp_path: Path) -> None:
    path = write(tmp_path, "p.cpf", HEAD + "  <simple>\n</properties>\n")
    code, _, err = run("validate", str(path))
    assert code == 1
    assert err.startswith(f"{path}:5:") and "malformed XML" in err


def test_validate_yaml(tmp_path: Path) -> None:
    good = write(tmp_path, "p.yaml", "properties:\n  - {name: a, type: double, value: 1.0}\n")
    assert run("validate", str(good))[0] == 0
    bad = write(
        tmp_path,
        "q.yaml",
        "properties:\n  - {name: a, type: double, value: x}\n  - {name: b, type: long, value: 1.5}\n",
    )
    problems = validate_file(bad)
    assert [str(p.location) for p in problems] == [f"{bad}:2:36", f"{bad}:3:34"]


def test_validate_reference_files(reference: Path) -> None:
    for path in sorted(reference.glob("*/*.cpf")) + sorted(reference.glob("*/*.xml")):
        assert validate_file(path) == [], path


def test_convert_both_ways(tmp_path: Path) -> None:
    source = write(tmp_path, "p.cpf", GOOD)
    yaml_path = tmp_path / "p.yaml"
    back = tmp_path / "back.cpf"
    assert run("convert", str(source), str(yaml_path)) == (0, f"wrote {yaml_path} (yaml)\n", "")
    assert "type: double" in yaml_path.read_text()
    assert run("convert", str(yaml_path), str(back))[0] == 0
    assert back.read_text() == GOOD
    assert read_property_file(back) == read_property_file(source)


def test_convert_error_leaves_no_output(tmp_path: Path) -> None:
    source = write(tmp_path, "p.cpf", BAD)
    out = tmp_path / "p.yaml"
    code, _, err = run("convert", str(source), str(out))
    assert code == 1 and not out.exists()
    assert err.startswith(f"{source}:4:")


def test_usage_errors_exit_2() -> None:
    assert run("show")[0] == 2
    assert run("convert", "only-one")[0] == 2
    assert run("frobnicate")[0] == 2
