"""Component types: entry points, OCL aliases, Import of modules/packages/files, broken plugins."""

from __future__ import annotations

import logging
import textwrap
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from deployer.deployment import ComponentRegistry
from deployer.errors import ConfigError
from tests.deployment import sample_components

COMPONENT_MODULE = """
from deployer import TaskContext
from deployer.deployment import component_type
from tests.deployment.sample_components import Sensor  # imported, not defined here: not registered

class {name}(TaskContext):
    pass

@component_type("Demo::{name}Plus", "{name}Plus")
class _Hidden(TaskContext):
    pass

class _Private(TaskContext):
    pass
"""


def write_module(folder: Path, filename: str, name: str) -> Path:
    path = folder / filename
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(COMPONENT_MODULE.format(name=name)))
    return path


def test_entry_points_give_the_built_in_types_and_their_ocl_names() -> None:
    registry = ComponentRegistry()
    hello = registry.resolve("HelloWorld")
    ocl_hello = registry.resolve("OCL::HelloWorld")
    # OCL 2's HelloWorld is the manual's plus its 'the_results' port, so OCL's own files deploy
    assert issubclass(ocl_hello, hello) and ocl_hello is not hello
    component = registry.create("OCL::HelloWorld", "Hello")
    assert type(component) is ocl_hello and component.name == "Hello"
    assert "the_results" in component.ports()


def test_ocl_prefix_is_stripped_when_no_exact_name_exists() -> None:
    registry = ComponentRegistry(entry_points_group=None)
    registry.register("Sensor", sample_components.Sensor)
    assert registry.resolve("OCL::Sensor") is sample_components.Sensor


def test_an_unknown_type_lists_the_known_ones_and_says_what_to_do() -> None:
    registry = ComponentRegistry(entry_points_group=None)
    registry.register("Sensor", sample_components.Sensor, aliases=["Demo::Sensor"])
    with pytest.raises(ConfigError) as info:
        registry.resolve("Sensr")
    assert info.value.message == "unknown component type 'Sensr'; known types: Demo::Sensor, Sensor"
    assert "Import" in (info.value.hint or "") and "rtt_deployer.components" in (info.value.hint or "")


def test_a_broken_plugin_is_a_warning_naming_it_not_a_crash(caplog: pytest.LogCaptureFixture) -> None:
    registry = ComponentRegistry(entry_points_group=None)
    registry._pending["Broken::Thing"] = EntryPoint("Broken::Thing", "no_such_module_xyz:Thing", "g")
    registry._pending["NotAComponent"] = EntryPoint("NotAComponent", "os.path:join", "g")
    registry.register("Sensor", sample_components.Sensor)
    with caplog.at_level(logging.WARNING, logger="rtt"):
        names = registry.type_names()
    assert names == ["Sensor"]
    assert "component plugin 'Broken::Thing' (no_such_module_xyz:Thing) failed to load" in caplog.text
    assert "'NotAComponent' (os.path:join) is not a TaskContext subclass" in caplog.text
    with pytest.raises(
        ConfigError, match="component type 'Broken::Thing' is not available: component plugin"
    ):
        registry.resolve("Broken::Thing")


def test_import_of_a_py_file_relative_to_the_deployment_folder(tmp_path: Path) -> None:
    write_module(tmp_path / "deploy", "my_parts.py", "Motor")
    registry = ComponentRegistry(entry_points_group=None)
    registry.import_("my_parts.py", base_dir=str(tmp_path / "deploy"))
    names = registry.type_names()
    assert names == ["Demo::MotorPlus", "Motor", "MotorPlus"]  # not Sensor (imported), not _Private


def test_import_of_a_bare_name_searches_the_path_folders(tmp_path: Path) -> None:
    write_module(tmp_path / "plugins", "wheel_parts.py", "Wheel")
    registry = ComponentRegistry(entry_points_group=None, path="")
    with pytest.raises(ConfigError, match="cannot import 'wheel_parts'"):
        registry.import_("wheel_parts")
    registry.add_path(str(tmp_path / "plugins"))
    registry.import_("wheel_parts")
    assert "Wheel" in registry.type_names()


def test_import_of_a_package_registers_classes_of_its_submodules(tmp_path: Path) -> None:
    package = tmp_path / "robot_pkg"
    write_module(package, "arm.py", "Arm")
    (package / "__init__.py").write_text("from .arm import Arm\n")
    registry = ComponentRegistry(entry_points_group=None)
    registry.import_(str(package))
    assert "Arm" in registry.type_names()


def test_a_components_table_names_exactly_what_is_registered(tmp_path: Path) -> None:
    (tmp_path / "listed.py").write_text(
        "from tests.deployment.sample_components import Sensor, Sink\n"
        "COMPONENTS = {'Acme::Sensor': Sensor, 'Acme::Sink': Sink}\n"
    )
    registry = ComponentRegistry(entry_points_group=None)
    registry.import_("listed.py", base_dir=str(tmp_path))
    assert registry.type_names() == ["Acme::Sensor", "Acme::Sink"]


def test_a_subclass_of_a_named_type_keeps_its_own_name_and_leaves_the_base_its_names(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    (tmp_path / "family.py").write_text(
        "from deployer import TaskContext\n"
        "from deployer.deployment import component_type\n"
        "@component_type('Acme::Gripper')\n"
        "class Gripper(TaskContext):\n"
        "    pass\n"
        "class SoftGripper(Gripper):\n"
        "    pass\n"
    )
    registry = ComponentRegistry(entry_points_group=None)
    with caplog.at_level(logging.WARNING, logger="rtt.ComponentLoader"):
        registry.import_("family.py", base_dir=str(tmp_path))
    types = registry.types()
    assert list(types) == ["Acme::Gripper", "SoftGripper"]
    assert types["Acme::Gripper"].__name__ == "Gripper"
    assert "now means" not in caplog.text


def test_a_module_that_fails_to_import_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "bad_parts.py").write_text("raise RuntimeError('no such robot')\n")
    registry = ComponentRegistry(entry_points_group=None)
    with pytest.raises(ConfigError, match=r"importing 'bad_parts\.py' failed: RuntimeError: no such robot"):
        registry.import_("bad_parts.py", base_dir=str(tmp_path))


def test_ocl_library_names_are_accepted(caplog: pytest.LogCaptureFixture) -> None:
    registry = ComponentRegistry()
    with caplog.at_level(logging.INFO, logger="rtt"):
        registry.import_("ocl")
        registry.import_("liborocos-reporting")
        registry.load_library("liborocos-taskbrowser-gnulinux.so")
    assert "names an OCL C++ library; its components are built in" in caplog.text
    assert "OCL::HelloWorld" in caplog.text


def test_load_library_maps_to_the_python_module(tmp_path: Path) -> None:
    write_module(tmp_path, "my_lib.py", "Gripper")
    registry = ComponentRegistry(entry_points_group=None)
    registry.load_library("libmy-lib-gnulinux.so", base_dir=str(tmp_path))
    assert "Gripper" in registry.type_names()


def test_a_constructor_that_raises_is_a_config_error(tmp_path: Path) -> None:
    (tmp_path / "explode.py").write_text(
        "from deployer import TaskContext\n"
        "class Bomb(TaskContext):\n"
        "    def __init__(self, name):\n"
        "        raise OSError('no device')\n"
    )
    registry = ComponentRegistry(entry_points_group=None)
    registry.import_("explode.py", base_dir=str(tmp_path))
    with pytest.raises(ConfigError, match="creating component 'B' of type 'Bomb' failed: OSError: no device"):
        registry.create("Bomb", "B")
