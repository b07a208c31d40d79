from __future__ import annotations

from collections.abc import Iterator

import pytest

from deployer.core.osrt import reset_refusal_warnings
from deployer.core.periodic import timer_threads


@pytest.fixture(autouse=True)
def no_timer_left_behind() -> Iterator[None]:
    """Every test ends with no timer thread running, even when it failed half-way."""
    reset_refusal_warnings()
    yield
    left = timer_threads()
    for timer in left:
        for member in timer.members:
            member.stop()
    reset_refusal_warnings()
    assert left == [], f"test left timers running: {left}"
