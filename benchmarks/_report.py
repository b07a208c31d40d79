"""One way to print a figure: value, baseline from the same run, ratio, target verdict.

Benchmarks never assert; they print.  A reader compares the ratio column with the target the issue
set, so every row carries both numbers and says which is which.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence


def header(title: str) -> None:
    print()
    print(f"== {title}")
    print(f"   {'figure':<46} {'ours':>12} {'baseline':>12} {'ratio':>7}  baseline is / target")


def row(
    figure: str,
    ours: float,
    baseline: float | None,
    unit: str,
    baseline_name: str = "",
    target: str = "",
) -> None:
    ratio = f"{ours / baseline:7.2f}" if baseline not in (None, 0) else "      -"
    base = f"{baseline:>10.3f}{unit:<2}" if baseline is not None else f"{'-':>12}"
    note = " / ".join(x for x in (baseline_name, target) if x)
    print(f"   {figure:<46} {ours:>10.3f}{unit:<2} {base} {ratio}  {note}")


def percentile(values: Sequence[float], q: float) -> float:
    """Nearest-rank percentile; q in [0, 100]."""
    if not values:
        return float("nan")
    ordered = sorted(values)
    k = max(0, min(len(ordered) - 1, round(q / 100.0 * (len(ordered) - 1))))
    return ordered[k]


def median(values: Sequence[float]) -> float:
    return statistics.median(values) if values else float("nan")
