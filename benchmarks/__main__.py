"""``python -m benchmarks [core|interface|marshalling|deployer|all] [--quick]``."""

from __future__ import annotations

import importlib
import sys

SUITES = ("core", "interface", "marshalling", "deployer")


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    names = [a for a in argv if not a.startswith("-")] or ["all"]
    if names == ["all"]:
        names = list(SUITES)
    for name in names:
        if name not in SUITES:
            choices = ", ".join(SUITES)
            print(f"unknown benchmark suite {name!r}; choose from {choices} or all", file=sys.stderr)
            return 2
        module = importlib.import_module(f"benchmarks.{name}")
        module.run(quick=quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
