from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.service.notify_socket import NotifyListener


@pytest.fixture
def listener() -> Iterator[NotifyListener]:
    sock = NotifyListener()
    yield sock
    sock.close()


@pytest.fixture
def abstract_listener() -> Iterator[NotifyListener]:
    sock = NotifyListener(abstract=True)
    yield sock
    sock.close()
