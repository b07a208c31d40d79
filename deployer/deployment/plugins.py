"""Component types: where the deployer finds the classes a deployment file names.

Three sources, all ending in one name -> class table:

* **Entry points** of the group ``rtt_deployer.components`` in any installed distribution
  (``"OCL::HelloWorld" = "components.hello:HelloWorld"``).  They are loaded lazily, when a type is
  first needed, so a deployment does not pay for plugins it does not use; a plugin that fails to
  load is a warning naming it, and only a deployment that asks for its type fails.
* **Import** of a Python module, package or ``.py`` file (deployment statement ``Import``,
  operation ``import``).  The module's types are registered by this rule:

  1. if it defines ``COMPONENTS`` (a dict of type name -> class, or a list of classes), exactly
     those;
  2. otherwise every public ``TaskContext`` subclass *defined* in it (for a package: in it or its
     submodules), under its class name, or under the names given with :func:`component_type`.

  Classes a module merely imports from elsewhere are not registered again.
* :meth:`ComponentRegistry.register` from Python.

Type names written for OCL keep working: a name that is not known exactly is retried without a
leading ``OCL::``.  ``LoadLibrary`` is an ``Import`` of the library's base name
(``liborocos-foo-gnulinux.so`` -> ``orocos-foo``); a name that only an OCL C++ library could
satisfy (``ocl``, ``liborocos-*``, ``*.so``) is accepted with an info message, because the
components those libraries provide come built in through entry points.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
import os
import re
import sys
from collections.abc import Callable, Iterable
from importlib.metadata import EntryPoint, entry_points
from types import ModuleType
from typing import TYPE_CHECKING, Any, TypeVar

from deployer.core.logger import get_logger
from deployer.deployment.failures import exception_line
from deployer.errors import ConfigError

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

ENTRY_POINT_GROUP = "rtt_deployer.components"
OCL_PREFIX = "OCL::"
_TYPES_ATTR = "__rtt_component_types__"
_LIBRARY_SUFFIX = re.compile(r"(\.so(\.[0-9.]+)?|\.dylib|\.dll)$")
_TARGET_SUFFIX = re.compile(r"-(gnulinux|xenomai|lxrt|macosx|win32)$")
_OCL_LIBRARY = re.compile(r"^(ocl|OCL|lib.*|orocos-.*|ocl-.*|.*\.so(\.[0-9.]+)?)$")

C = TypeVar("C", bound=type)

_log = get_logger("ComponentLoader")


def component_type(*names: str) -> Callable[[C], C]:
    """Class decorator: register the class under these type names when its module is imported.

    ``@component_type("Demo::Plant", "Plant")``.  Without names the class name is used.
    """

    def mark(cls: C) -> C:
        setattr(cls, _TYPES_ATTR, tuple(names) or (cls.__name__,))
        return cls

    return mark


def _task_context_class() -> type[TaskContext]:
    from deployer.interface.task_context import TaskContext

    return TaskContext


def _type_names(cls: type) -> tuple[str, ...]:
    """The names ``cls`` itself was declared under; a subclass does not inherit its base's names."""
    names: tuple[str, ...] | None = vars(cls).get(_TYPES_ATTR)
    return names or (cls.__name__,)


def _is_component_class(obj: object) -> bool:
    base = _task_context_class()
    return isinstance(obj, type) and issubclass(obj, base) and obj is not base


def _split_dirs(dirs: str) -> list[str]:
    return [d for d in re.split(r"[:;]", dirs) if d.strip()]


class ComponentRegistry:
    """Name -> component class, filled from entry points, imports and :meth:`register`."""

    def __init__(
        self, *, entry_points_group: str | None = ENTRY_POINT_GROUP, path: str | None = None
    ) -> None:
        self._types: dict[str, type[TaskContext]] = {}
        self._pending: dict[str, EntryPoint] = {}
        self._broken: dict[str, str] = {}
        #: folders searched by Import/LoadLibrary of a bare name, in order
        self.path: list[str] = []
        #: every module imported on behalf of a deployment, by the target given
        self.imported: dict[str, ModuleType] = {}
        self._imported_files: dict[str, ModuleType] = {}
        if entry_points_group:
            self._discover(entry_points_group)
        env_path = os.environ.get("RTT_COMPONENT_PATH", "") if path is None else path
        if env_path:
            self.add_path(env_path)

    # -- entry points -------------------------------------------------------------------------
    def _discover(self, group: str) -> None:
        try:
            found = entry_points(group=group)
        except Exception as exc:  # a broken distribution's metadata must not stop the deployer
            _log.warning("could not list the '%s' entry points: %s", group, exc)
            return
        for ep in found:
            self._pending.setdefault(ep.name, ep)

    def _load_entry_point(self, name: str) -> type[TaskContext] | None:
        ep = self._pending.pop(name, None)
        if ep is None:
            return None
        dist = getattr(getattr(ep, "dist", None), "name", None)
        origin = f"'{ep.value}'" + (f" of distribution '{dist}'" if dist else "")
        try:
            obj = ep.load()
        except Exception as exc:
            reason = f"{type(exc).__name__}: {exc}"
            self._broken[name] = f"component plugin {origin} failed to load: {reason}"
            _log.warning(
                "component plugin '%s' (%s) failed to load: %s; type '%s' is not available",
                name,
                ep.value,
                reason,
                name,
            )
            return None
        if not _is_component_class(obj):
            self._broken[name] = f"component plugin {origin} is not a TaskContext subclass ({obj!r})"
            _log.warning(
                "component plugin '%s' (%s) is not a TaskContext subclass; ignoring it", name, ep.value
            )
            return None
        cls: type[TaskContext] = obj
        self._types[name] = cls
        return cls

    # -- the table -----------------------------------------------------------------------------
    def register(self, name: str, cls: type[TaskContext], *, aliases: Iterable[str] = ()) -> None:
        if not _is_component_class(cls):
            raise ConfigError(
                f"cannot register {cls!r} as component type '{name}': it is not a TaskContext subclass",
                hint="derive the class from deployer.TaskContext",
            )
        for type_name in (name, *aliases):
            old = self._types.get(type_name)
            if old is not None and old is not cls:
                _log.warning(
                    "component type '%s' now means %s (was %s)", type_name, _qualname(cls), _qualname(old)
                )
            self._types[type_name] = cls
            self._pending.pop(type_name, None)
            self._broken.pop(type_name, None)

    def types(self) -> dict[str, type]:
        """Every known type name (aliases included) -> class; loads every pending plugin."""
        for name in list(self._pending):
            self._load_entry_point(name)
        return dict(sorted(self._types.items()))

    def type_names(self) -> list[str]:
        return list(self.types())

    def find(self, type_name: str) -> type[TaskContext] | None:
        """The class for a name, trying it as written and then without ``OCL::``."""
        for candidate in _candidates(type_name):
            cls = self._types.get(candidate) or self._load_entry_point(candidate)
            if cls is not None:
                return cls
        return None

    def resolve(self, type_name: str) -> type[TaskContext]:
        cls = self.find(type_name)
        if cls is not None:
            return cls
        for candidate in _candidates(type_name):
            if candidate in self._broken:
                raise ConfigError(
                    f"component type '{type_name}' is not available: {self._broken[candidate]}",
                    hint="fix or reinstall the plugin; `deployer types` lists the types that load",
                )
        names = list(self.types())
        close = difflib.get_close_matches(type_name, names, n=1)
        raise ConfigError(
            f"unknown component type '{type_name}'; known types: {', '.join(names) or '(none)'}",
            hint=(f"did you mean '{close[0]}'? " if close else "")
            + "Import the Python module, package or .py file that defines it "
            '(<simple name="Import" type="string"><value>my_components</value></simple>), '
            f"or declare it in the '{ENTRY_POINT_GROUP}' entry point group of its package",
        )

    def create(self, type_name: str, instance_name: str) -> TaskContext:
        cls = self.resolve(type_name)
        try:
            component = cls(instance_name)
        except Exception as exc:
            _log.exception("creating component '%s' of type '%s' raised", instance_name, type_name)
            raise ConfigError(
                f"creating component '{instance_name}' of type '{type_name}' failed: "
                f"{type(exc).__name__}: {exc}",
                hint="the traceback is in the log; the component's __init__ must not fail",
            ) from None
        return component

    # -- Import / Path / LoadLibrary -----------------------------------------------------------
    def add_path(self, dirs: str, base_dir: str | None = None) -> None:
        """Append colon/semicolon separated folders to the Import search path."""
        for entry in _split_dirs(dirs):
            folder = os.path.expanduser(entry.strip())
            if not os.path.isabs(folder):
                folder = os.path.join(base_dir or os.getcwd(), folder)
            folder = os.path.normpath(folder)
            if not os.path.isdir(folder):
                _log.warning("component path '%s' is not a folder; keeping it in the path anyway", folder)
            if folder not in self.path:
                self.path.append(folder)

    def import_(self, target: str, base_dir: str | None = None) -> None:
        """Import a Python module, package or ``.py`` file and register its component types.

        A path is looked up relative to ``base_dir`` (the deployment file's folder), then the
        working directory, then the Path folders; a bare module name in ``base_dir`` and the Path
        folders first, then on ``sys.path``.
        """
        name = target.strip()
        if not name:
            raise ConfigError("Import of an empty name", hint="give a module, package or .py file")
        self._import_first([name], name, base_dir)

    def load_library(self, name: str, base_dir: str | None = None) -> None:
        """OCL's LoadLibrary: an Import of the library's base name (see the module docstring)."""
        written = name.strip()
        stem = _TARGET_SUFFIX.sub("", _LIBRARY_SUFFIX.sub("", os.path.basename(written)))
        if stem.startswith("lib"):
            stem = stem[3:]
        self._import_first(list(dict.fromkeys([written, stem, stem.replace("-", "_")])), written, base_dir)

    def _import_first(self, candidates: list[str], written: str, base_dir: str | None) -> None:
        for candidate in candidates:
            module = self._import(candidate, base_dir, written)
            if module is None:
                continue
            self.imported[written] = module
            registered = self._register_module(module)
            if registered:
                _log.info("imported '%s': component types %s", written, ", ".join(registered))
            else:
                _log.info("imported '%s' (it defines no component types)", written)
            return
        if _OCL_LIBRARY.match(os.path.basename(written)):
            _log.info(
                "'%s' names an OCL C++ library; its components are built in (%s)",
                written,
                ", ".join(n for n in self.type_names() if n.startswith(OCL_PREFIX)) or "none installed",
            )
            return
        looked = [d for d in (base_dir, os.getcwd(), *self.path) if d]
        raise ConfigError(
            f"cannot import '{written}': no Python module, package or .py file of that name "
            f"(looked in {', '.join(dict.fromkeys(looked))} and on sys.path)",
            hint="write a module name, a package folder or a .py file; relative paths start at the "
            "folder of the deployment file; add folders with Path",
        )

    def _import(self, name: str, base_dir: str | None, written: str) -> ModuleType | None:
        looks_like_path = name.endswith(".py") or "/" in name or os.sep in name or name.startswith((".", "~"))
        dirs = [d for d in (base_dir, os.getcwd(), *self.path) if d]
        if looks_like_path:
            for folder in dirs:
                candidate = os.path.normpath(os.path.join(folder, os.path.expanduser(name)))
                if os.path.exists(candidate):
                    return self._import_path(candidate, written)
            return None
        relative = name.replace(".", os.sep)
        for folder in [d for d in (base_dir, *self.path) if d]:
            for candidate in (os.path.join(folder, relative + ".py"), os.path.join(folder, relative)):
                if os.path.isfile(candidate) or os.path.isfile(os.path.join(candidate, "__init__.py")):
                    return self._import_path(candidate, written, module_name=name)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", name):
            return None
        try:
            return importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and (exc.name == name or name.startswith(exc.name + ".")):
                return None
            raise _import_failed(written, exc) from None
        except Exception as exc:
            raise _import_failed(written, exc) from None

    def _import_path(self, path: str, written: str, module_name: str | None = None) -> ModuleType | None:
        real = os.path.realpath(path)
        known = self._imported_files.get(real)
        if known is not None:
            return known
        if os.path.isdir(real):
            init = os.path.join(real, "__init__.py")
            if not os.path.isfile(init):
                self.add_path(real)
                _log.info("'%s' is a folder, not a package: added it to the component path", path)
                return ModuleType(os.path.basename(real) or "folder")
            name = module_name or os.path.basename(real)
            spec = importlib.util.spec_from_file_location(name, init, submodule_search_locations=[real])
        else:
            name = module_name or os.path.splitext(os.path.basename(real))[0]
            spec = importlib.util.spec_from_file_location(name, real)
        parent = os.path.dirname(real)
        if spec is None or spec.origin is None:
            return None
        existing = sys.modules.get(name)
        if existing is not None and os.path.realpath(getattr(existing, "__file__", "") or "") == spec.origin:
            self._imported_files[real] = existing
            return existing
        if existing is not None:  # another module has that name: keep it, load ours under a unique one
            name = f"_rtt_import_{abs(hash(real)):x}_{name.replace('.', '_')}"
            spec = importlib.util.spec_from_file_location(
                name, spec.origin, submodule_search_locations=spec.submodule_search_locations
            )
        loader = spec.loader if spec is not None else None
        if spec is None or loader is None:
            return None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        if parent not in sys.path:
            sys.path.append(parent)  # so the file can import its neighbours
        try:
            loader.exec_module(module)
        except Exception as exc:
            del sys.modules[name]
            raise _import_failed(written, exc) from None
        self._imported_files[real] = module
        return module

    def _register_module(self, module: ModuleType) -> list[str]:
        listed: Any = getattr(module, "COMPONENTS", None)
        pairs: list[tuple[str, type[TaskContext]]] = []
        if listed is not None:
            items = listed.items() if isinstance(listed, dict) else ((None, c) for c in listed)
            for key, cls in items:
                if not _is_component_class(cls):
                    raise ConfigError(
                        f"COMPONENTS of module '{module.__name__}' lists {cls!r}, "
                        "which is not a TaskContext subclass"
                    )
                names = (key,) if key is not None else _type_names(cls)
                pairs.extend((n, cls) for n in names)
        else:
            prefix = module.__name__ + "."
            is_package = hasattr(module, "__path__")
            for attr, obj in vars(module).items():
                if not _is_component_class(obj) or (attr.startswith("_") and _TYPES_ATTR not in vars(obj)):
                    continue
                owner = obj.__module__
                if owner != module.__name__ and not (is_package and owner.startswith(prefix)):
                    continue
                pairs.extend((n, obj) for n in _type_names(obj))
        for name, cls in pairs:
            self.register(name, cls)
        return [name for name, _ in pairs]


def _candidates(type_name: str) -> list[str]:
    name = type_name.strip()
    if name.startswith(OCL_PREFIX):
        return [name, name[len(OCL_PREFIX) :]]
    return [name]


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def _import_failed(name: str, exc: BaseException) -> ConfigError:
    # The error below says what and where; the traceback is for the log file, not the console.
    _log.info("importing '%s' raised", name, exc_info=(type(exc), exc, exc.__traceback__))
    return ConfigError(
        f"importing '{name}' failed: {exception_line(exc)}",
        hint="fix the module so that importing it succeeds (the traceback is in the log file)",
    )
