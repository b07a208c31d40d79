"""The layering of docs/architecture.md, enforced: each layer imports only the layers below it.

A layer may import a higher one lazily inside a function only where a module says why; the check
looks at module-level imports, which are what decide import order and start-up cost.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: layer -> the project layers it may import at module level (besides itself)
_ORDER = [
    "deployer.errors",
    "deployer.core",
    "deployer.interface",
    "deployer.marshalling",
    "deployer.deployment",
    "deployer.service",
]
ALLOWED: dict[str, set[str]] = {layer: set(_ORDER[:i]) for i, layer in enumerate(_ORDER)}
THIRD_PARTY: dict[str, set[str]] = {
    "deployer.core": set(),
    "deployer.interface": set(),
}


def _layer(module: str) -> str | None:
    for layer in sorted(ALLOWED, key=len, reverse=True):
        if module == layer or module.startswith(layer + "."):
            return layer
    return None


def _module_level_imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: list[tuple[int, str]] = []
    for node in tree.body:
        if isinstance(node, ast.If):  # `if TYPE_CHECKING:` blocks do not run
            continue
        if isinstance(node, ast.Import):
            found.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
    return found


def _sources() -> list[Path]:
    return sorted(p for p in (ROOT / "deployer").rglob("*.py") if "cli" not in p.parts)


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_module_imports_only_lower_layers(path: Path) -> None:
    module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    own = _layer(module)
    if own is None:
        return
    for line, imported in _module_level_imports(path):
        target = _layer(imported)
        if imported.startswith("deployer") and imported != "deployer":
            assert target is not None, f"{path}:{line}: imports {imported}, which is in no known layer"
            assert target == own or target in ALLOWED[own], (
                f"{path}:{line}: layer {own} imports {imported} (layer {target}); "
                f"it may import only {sorted(ALLOWED[own])}"
            )
        elif own in THIRD_PARTY:
            top = imported.split(".")[0]
            assert top in _stdlib() or top in THIRD_PARTY[own], (
                f"{path}:{line}: layer {own} must stay stdlib-only but imports {imported}"
            )


def _stdlib() -> frozenset[str]:
    import sys

    return frozenset(sys.stdlib_module_names) | {"__future__"}
