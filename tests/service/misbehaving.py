"""Components that fail on purpose, imported by test deployments with ``Import``."""

from __future__ import annotations

import time

from deployer import Property, TaskContext


class Failer(TaskContext):
    """Enters FatalError after FailAfter cycles (0: never)."""

    FailAfter = Property(0, "Cycles before the failure; 0 never fails.")

    def __init__(self, name: str = "Failer") -> None:
        super().__init__(name)
        self.cycles = 0

    def update_hook(self) -> None:
        self.cycles += 1
        if self.FailAfter and self.cycles >= self.FailAfter:
            raise RuntimeError(f"{self.name} fails on purpose after {self.cycles} cycles")


class Hanger(TaskContext):
    """Its stop_hook takes HangSeconds: a component that does not stop in time."""

    HangSeconds = Property(30.0, "How long stop_hook blocks.")

    def stop_hook(self) -> None:
        time.sleep(self.HangSeconds)


class Blocker(TaskContext):
    """Its update_hook blocks for BlockSeconds after BlockAfter cycles: a component that stops cycling."""

    BlockAfter = Property(20, "Cycles before update_hook blocks.")
    BlockSeconds = Property(30.0, "How long update_hook then blocks.")

    def __init__(self, name: str = "Blocker") -> None:
        super().__init__(name)
        self.cycles = 0

    def update_hook(self) -> None:
        self.cycles += 1
        if self.cycles == self.BlockAfter:
            time.sleep(self.BlockSeconds)


COMPONENTS = {"Failer": Failer, "Hanger": Hanger, "Blocker": Blocker}
