"""The Orocos file operations on a component's properties, in both formats and both API styles."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from deployer.errors import ConfigError, NameNotFoundError, TypeMismatchError
from deployer.interface.properties import Property, PropertyBag
from deployer.interface.types import types
from deployer.marshalling import (
    OROCOS_NAMES,
    Marshalling,
    cpf_to_string,
    read_property_file,
    write_property_file,
)

HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n<properties>\n'


@dataclass
class PidGains:
    p: float = 1.0
    d: float = 0.0


class Component:
    def __init__(self, *props: Property[Any]) -> None:
        self.name = "Ctrl"
        self._bag = PropertyBag("PropertyBag", props)

    def properties(self) -> PropertyBag:
        return self._bag


def values(bag: PropertyBag) -> list[tuple[str, Any]]:
    return [(p.name, values(p.value) if isinstance(p.value, PropertyBag) else p.value) for p in bag]


def component() -> Component:
    types.register_struct(PidGains)
    return Component(
        Property("period", 0.01, "cycle time"),
        Property("name", "ctrl"),
        Property("gains", PidGains(2.0, 0.5)),
        Property("limits", [1.0, 2.0]),
        Property("opts", PropertyBag("PropertyBag", [Property("verbose", False)])),
    )


@pytest.fixture(params=["cpf", "yaml"])
def ext(request: pytest.FixtureRequest) -> str:
    return str(request.param)


def file_with(tmp_path: Path, ext: str, *props: Property[Any]) -> Path:
    path = tmp_path / f"props.{ext}"
    write_property_file(PropertyBag("PropertyBag", props), path)
    return path


def gains_bag(**members: float) -> PropertyBag:
    return PropertyBag("PidGains", [Property(k, v) for k, v in members.items()])


def test_store_then_read_round_trips_every_kind(tmp_path: Path, ext: str) -> None:
    source = component()
    path = tmp_path / f"all.{ext}"
    Marshalling(source).store_properties(path)
    target = component()
    for prop in target.properties():
        if prop.name == "period":
            prop.set(0.5)
        if prop.name == "gains":
            prop.set(PidGains())
        if prop.name == "limits":
            prop.set([])
    Marshalling(target).read_properties(path)
    assert values(target.properties()) == values(source.properties())


class TestRead:
    def test_strict_read_with_a_missing_entry_fails_and_changes_nothing(
        self, tmp_path: Path, ext: str
    ) -> None:
        path = file_with(tmp_path, ext, Property("period", 0.5), Property("name", "other"))
        comp = component()
        before = values(comp.properties())
        with pytest.raises(NameNotFoundError) as caught:
            Marshalling(comp).read_properties(path)
        assert caught.value.first_line() == f"{path}: property 'gains' is missing"
        assert values(comp.properties()) == before

    def test_wrong_type_fails_with_the_file_line(self, tmp_path: Path) -> None:
        path = tmp_path / "bad.cpf"
        path.write_text(
            HEAD + '  <simple name="period" type="double"><value>0.5</value></simple>\n'
            '  <simple name="name" type="long"><value>3</value></simple>\n</properties>\n'
        )
        comp = component()
        with pytest.raises(TypeMismatchError) as caught:
            Marshalling(comp).update_properties(path)
        assert caught.value.first_line().startswith(f"{path}:5: 'name' has type string, got int")
        assert comp.properties().find("period").value == 0.01  # type: ignore[union-attr]

    def test_update_reads_only_what_the_file_has(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("period", 0.5), Property("unknown", 1))
        comp = component()
        Marshalling(comp).update_properties(path)
        assert comp.properties().find("period").value == 0.5  # type: ignore[union-attr]
        assert "unknown" not in comp.properties()

    def test_load_creates_missing_ones(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("period", 0.5), Property("extra", 3, "new one"))
        comp = component()
        Marshalling(comp).load_properties(path)
        extra = comp.properties().find("extra")
        assert comp.properties().find("period").value == 0.5  # type: ignore[union-attr]
        assert extra is not None and (extra.value, extra.description) == (3, "new one")
        assert extra.source is not None and extra.source.path == str(path)

    def test_load_failure_creates_nothing(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("extra", 3), Property("period", "slow"))
        comp = component()
        with pytest.raises(TypeMismatchError):
            Marshalling(comp).load_properties(path)
        assert "extra" not in comp.properties()

    def test_struct_members_read_partially(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("gains", gains_bag(d=9.0)))
        comp = component()
        Marshalling(comp).update_properties(path)
        assert comp.properties().find("gains").value == PidGains(2.0, 9.0)  # type: ignore[union-attr]

    def test_read_property_by_dotted_path(self, tmp_path: Path, ext: str) -> None:
        path = file_with(
            tmp_path,
            ext,
            Property("period", 0.5),
            Property("opts", PropertyBag("PropertyBag", [Property("verbose", True)])),
        )
        comp = component()
        Marshalling(comp).read_property("opts.verbose", path)
        assert comp.properties().get_path("opts.verbose").value is True  # type: ignore[union-attr]
        assert comp.properties().find("period").value == 0.01  # type: ignore[union-attr]

    def test_read_property_missing(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("period", 0.5))
        with pytest.raises(NameNotFoundError, match="no property 'name' in the file"):
            Marshalling(component()).read_property("name", path)
        with pytest.raises(NameNotFoundError, match="no property 'nope' in the component"):
            Marshalling(component()).read_property("nope", path)

    def test_a_broken_file_changes_nothing(self, tmp_path: Path) -> None:
        path = tmp_path / "broken.cpf"
        path.write_text(HEAD + '  <simple name="period" type="double"><value>0.5</value></simple>\n')
        comp = component()
        with pytest.raises(ConfigError, match="malformed XML"):
            Marshalling(comp).load_properties(path)
        assert comp.properties().find("period").value == 0.01  # type: ignore[union-attr]


class TestWrite:
    def test_write_properties_keeps_foreign_entries(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("foreign", "keep me"), Property("period", 9.0, "old doc"))
        Marshalling(component()).write_properties(path)
        bag = read_property_file(path)
        assert bag.names() == ["foreign", "period", "name", "gains", "limits", "opts"]
        assert bag.find("foreign").value == "keep me"  # type: ignore[union-attr]
        assert bag.find("period").value == 0.01  # type: ignore[union-attr]
        assert bag.find("gains").value.type == "PidGains"  # type: ignore[union-attr]

    def test_write_properties_creates_the_file(self, tmp_path: Path, ext: str) -> None:
        path = tmp_path / f"new.{ext}"
        Marshalling(component()).write_properties(path)
        assert read_property_file(path).names() == ["period", "name", "gains", "limits", "opts"]

    def test_update_file_touches_only_existing_entries(self, tmp_path: Path, ext: str) -> None:
        path = file_with(
            tmp_path,
            ext,
            Property("foreign", 1),
            Property("period", 9.0),
            Property("gains", gains_bag(p=0.0)),
        )
        Marshalling(component()).update_file(path)
        bag = read_property_file(path)
        assert values(bag) == [("foreign", 1), ("period", 0.01), ("gains", [("p", 2.0)])]

    def test_update_file_needs_a_file(self, tmp_path: Path) -> None:
        with pytest.raises(ConfigError, match="cannot update the file: it does not exist"):
            Marshalling(component()).update_file(tmp_path / "none.cpf")

    def test_update_file_type_mismatch_leaves_the_file(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("period", "text"), Property("name", "x"))
        before = path.read_bytes()
        with pytest.raises(TypeMismatchError):
            Marshalling(component()).update_file(path)
        assert path.read_bytes() == before

    def test_write_property_merges_one(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("foreign", 1), Property("period", 9.0))
        Marshalling(component()).write_property("opts.verbose", path)
        Marshalling(component()).write_property("period", path)
        assert values(read_property_file(path)) == [
            ("foreign", 1),
            ("period", 0.01),
            ("opts", [("verbose", False)]),
        ]

    def test_write_property_unknown(self, tmp_path: Path) -> None:
        with pytest.raises(NameNotFoundError, match="no property 'nope' in the component"):
            Marshalling(component()).write_property("nope", tmp_path / "x.cpf")

    def test_store_overwrites(self, tmp_path: Path, ext: str) -> None:
        path = file_with(tmp_path, ext, Property("foreign", 1))
        Marshalling(component()).store_properties(path)
        assert "foreign" not in read_property_file(path)

    def test_store_keeps_permissions(self, tmp_path: Path) -> None:
        path = file_with(tmp_path, "cpf", Property("foreign", 1))
        path.chmod(0o640)
        Marshalling(component()).store_properties(path)
        assert path.stat().st_mode & 0o777 == 0o640

    def test_stored_cpf_is_the_canonical_text(self, tmp_path: Path) -> None:
        path = tmp_path / "c.cpf"
        Marshalling(component()).store_properties(path)
        assert path.read_text() == cpf_to_string(read_property_file(path))


class TestOrocosNames:
    def test_table(self) -> None:
        assert OROCOS_NAMES == {
            "loadProperties": "load_properties",
            "readProperties": "read_properties",
            "updateProperties": "update_properties",
            "readProperty": "read_property",
            "writeProperties": "write_properties",
            "updateFile": "update_file",
            "writeProperty": "write_property",
            "storeProperties": "store_properties",
        }
        for orocos, python in OROCOS_NAMES.items():
            assert callable(getattr(Marshalling, orocos)) and callable(getattr(Marshalling, python))

    def test_true_on_success(self, tmp_path: Path) -> None:
        path = tmp_path / "p.cpf"
        m = Marshalling(component())
        assert m.storeProperties(str(path)) is True
        assert m.readProperties(str(path)) is True
        assert m.readProperty("period", str(path)) is True

    def test_false_and_a_log_line_on_failure(self, tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
        path = file_with(tmp_path, "cpf", Property("period", 0.5))
        comp = component()
        with caplog.at_level(logging.ERROR, logger="rtt.marshalling"):
            assert Marshalling(comp).readProperties(str(path)) is False
        assert comp.properties().find("period").value == 0.01  # type: ignore[union-attr]
        assert f"Ctrl: {path}: property 'name' is missing" in caplog.text
