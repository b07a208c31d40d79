"""A component that records every hook call, and can be told to fail or raise in any hook."""

from __future__ import annotations

from collections.abc import Callable

from deployer.core.engine import ExecutionEngine
from deployer.core.states import TaskState
from deployer.core.task_core import TaskCore

HOOKS = ("configure", "activate", "start", "update", "error", "stop", "cleanup", "reset")


class HookError(RuntimeError):
    """The exception a hook raises when told to."""


class Recorder(TaskCore):
    def __init__(
        self,
        name: str = "rec",
        initial_state: TaskState = TaskState.Stopped,
        *,
        engine: ExecutionEngine | None = None,
        journal: list[str] | None = None,
    ) -> None:
        super().__init__(name, initial_state, engine=engine)
        #: hook names in call order; share one list between tasks to see the order across them
        self.journal: list[str] = journal if journal is not None else []
        self.calls: list[str] = []
        self.refuse: set[str] = set()
        self.raise_in: set[str] = set()
        self.on_update: Callable[[Recorder], object] | None = None

    def _hook(self, hook: str) -> bool:
        self.calls.append(hook)
        self.journal.append(f"{self.name}.{hook}")
        if hook in self.raise_in:
            raise HookError(f"{self.name}.{hook} told to raise")
        return hook not in self.refuse

    def configure_hook(self) -> bool:
        return self._hook("configure")

    def activate_hook(self) -> bool:
        return self._hook("activate")

    def start_hook(self) -> bool:
        return self._hook("start")

    def update_hook(self) -> None:
        self._hook("update")
        if self.on_update is not None:
            self.on_update(self)

    def error_hook(self) -> None:
        self._hook("error")

    def stop_hook(self) -> None:
        self._hook("stop")

    def cleanup_hook(self) -> None:
        self._hook("cleanup")

    def reset_hook(self) -> bool:
        return self._hook("reset")
