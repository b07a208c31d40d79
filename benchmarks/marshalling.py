"""Property files: load and store of N double properties, against bare lxml in the same run.

Figures (best of several runs, in-memory unless said otherwise):

* store: bag -> CPF text, against ``lxml.etree.tostring`` of the parsed file;
* read into existing properties (``readProperties``) and load-and-create (``loadProperties``
  into an empty bag), file -> bag, against ``lxml.etree.fromstring`` of the same bytes;
* load + store together against parse + serialize: the issue's target is at most 2x;
* at 10,000 properties, the same operations beside the C++ RTT 2.9 figures from the issue;
* per-property time at each size, which should stay flat (linear growth).
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from lxml import etree

from benchmarks._report import header, row
from deployer.interface.properties import Property, PropertyBag
from deployer.marshalling import cpf_to_string, operations, read_cpf_string, read_yaml_string, yaml_to_string

# C++ RTT 2.9 on this kind of machine, 10,000 doubles (from the issue), in ms
RTT_STORE_MS = 43.0
RTT_READ_MS = 288.0
RTT_LOAD_MS = 609.0


def _best(action: Callable[[], object], repeat: int) -> float:
    """Best wall time of ``repeat`` runs, in ms."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        best = min(best, time.perf_counter() - start)
    return best * 1000.0


def _bag(n: int) -> PropertyBag:
    bag = PropertyBag()
    bag.extend(Property(f"p{i}", i * 0.001 + 0.1) for i in range(n))
    return bag


def _figures(n: int, folder: Path, repeat: int) -> dict[str, float]:
    bag = _bag(n)
    text = cpf_to_string(bag)
    data = text.encode()
    path = folder / f"doubles-{n}.cpf"
    path.write_bytes(data)
    tree = etree.fromstring(data)
    existing = _bag(n)
    return {
        "parse": _best(lambda: etree.fromstring(data), repeat),
        "serialize": _best(lambda: etree.tostring(tree, xml_declaration=True, encoding="UTF-8"), repeat),
        "store": _best(lambda: cpf_to_string(bag), repeat),
        "read": _best(lambda: operations.read_properties(existing, path), repeat),
        "load": _best(lambda: operations.load_properties(PropertyBag(), path), repeat),
        "store_file": _best(lambda: operations.store_properties(bag, folder / "stored.cpf"), repeat),
    }


def run(quick: bool = False) -> None:
    sizes = [1_000] if quick else [1_000, 10_000, 100_000]
    header("marshalling: CPF load/store of N doubles vs bare lxml parse/serialize (same file, same run)")
    per_property: dict[int, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="bench-marsh-") as name:
        folder = Path(name)
        for n in sizes:
            repeat = 3 if n >= 100_000 else 7
            f = _figures(n, folder, repeat)
            per_property[n] = {k: v * 1000.0 / n for k, v in f.items()}
            row(f"store n={n} (bag -> CPF text)", f["store"], f["serialize"], "ms", "lxml tostring")
            row(f"read into existing n={n}", f["read"], f["parse"], "ms", "lxml fromstring")
            row(f"load and create n={n}", f["load"], f["parse"], "ms", "lxml fromstring")
            row(
                f"load+store n={n}",
                f["load"] + f["store"],
                f["parse"] + f["serialize"],
                "ms",
                "lxml parse+serialize",
                "<= 2x",
            )
            if n == 10_000:
                row(
                    "store to file n=10000 (atomic, fsync)",
                    f["store_file"],
                    RTT_STORE_MS,
                    "ms",
                    "C++ RTT 2.9",
                    "< 1x",
                )
                row("readProperties n=10000", f["read"], RTT_READ_MS, "ms", "C++ RTT 2.9", "< 1x")
                row("loadProperties (create) n=10000", f["load"], RTT_LOAD_MS, "ms", "C++ RTT 2.9", "< 1x")
        smallest = sizes[0]
        for n in sizes[1:]:
            for key, label in (("load", "load"), ("read", "read"), ("store", "store")):
                row(
                    f"{label} per property n={n} vs n={smallest}",
                    per_property[n][key],
                    per_property[smallest][key],
                    "us",
                    f"per property at n={smallest}",
                    "~1x (linear)",
                )
        n = 1_000 if quick else 10_000
        bag = _bag(n)
        yaml_text = yaml_to_string(bag)
        cpf_text = cpf_to_string(bag)
        yaml_vs_cpf: tuple[tuple[str, Callable[[], object], Callable[[], object], int], ...] = (
            ("store", lambda: yaml_to_string(bag), lambda: cpf_to_string(bag), 5),
            ("read", lambda: read_yaml_string(yaml_text), lambda: read_cpf_string(cpf_text), 3),
        )
        for what, yaml_op, cpf_op, repeats in yaml_vs_cpf:
            row(f"YAML {what} n={n}", _best(yaml_op, repeats), _best(cpf_op, repeats), "ms", f"CPF {what}")
