"""Per-component services that higher layers plug in, looked up by name.

The interface layer cannot import marshalling or scripting (they sit above it), yet
``component.marshalling`` should work once they are loaded.  A higher layer registers a factory
under a name at import time; ``component.provides(name)`` makes that component's instance on first
use and keeps it.  What is registered is a name -> factory map, explicit and inspectable
(:func:`service_names`); nothing is discovered behind the caller's back.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING

from deployer.errors import DuplicateNameError, NameNotFoundError

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

ServiceFactory = Callable[["TaskContext"], object]

_factories: dict[str, ServiceFactory] = {}
_lock = threading.Lock()

#: Which module registers a well-known service, for the error message when it is missing.
PROVIDERS = {"marshalling": "deployer.marshalling", "scripting": "deployer.scripting"}


def register_service(name: str, factory: ServiceFactory, *, replace: bool = False) -> None:
    """Make ``component.provides(name)`` return ``factory(component)`` (made once per component).

    Registering the same factory again is a no-op, so a module may register at import.
    """
    with _lock:
        known = _factories.get(name)
        if known is not None and known is not factory and not replace:
            raise DuplicateNameError(
                f"a different factory is already registered for service {name!r}",
                hint="pass replace=True to override it",
            )
        _factories[name] = factory


def unregister_service(name: str) -> bool:
    with _lock:
        return _factories.pop(name, None) is not None


def service_names() -> list[str]:
    return sorted(_factories)


def make_service(name: str, component: TaskContext) -> object:
    factory = _factories.get(name)
    if factory is None:
        provider = PROVIDERS.get(name)
        known = ", ".join(service_names()) or "(none)"
        hint = (
            f"import {provider} (it registers the {name!r} service)"
            if provider
            else f"load the layer that provides it; registered services: {known}"
        )
        raise NameNotFoundError(f"component {component.name!r} has no service {name!r}", hint=hint)
    return factory(component)
