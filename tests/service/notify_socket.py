"""A stand-in for systemd's end of ``NOTIFY_SOCKET``: a datagram socket that records messages."""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import time
from collections.abc import Callable


class NotifyListener:
    """Bind a datagram socket (a short path, or an abstract ``@name``) and collect what arrives."""

    def __init__(self, abstract: bool = False) -> None:
        self._dir: str | None = None
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        if abstract:
            name = f"rtt-deployer-test-{os.getpid()}-{time.monotonic_ns()}"
            self.sock.bind(b"\0" + name.encode())
            self.address = "@" + name
        else:
            # sun_path is limited to ~108 bytes: pytest's tmp_path can be longer
            self._dir = tempfile.mkdtemp(prefix="sdn", dir="/tmp")
            self.address = os.path.join(self._dir, "notify")
            self.sock.bind(self.address)
        self.sock.settimeout(0.05)
        self.messages: list[dict[str, str]] = []
        self.raw: list[str] = []

    def drain(self) -> list[dict[str, str]]:
        new: list[dict[str, str]] = []
        while True:
            try:
                data = self.sock.recv(65536)
            except (TimeoutError, BlockingIOError):
                break
            text = data.decode()
            self.raw.append(text)
            fields = dict(line.split("=", 1) for line in text.split("\n") if "=" in line)
            new.append(fields)
        self.messages.extend(new)
        return new

    def wait_index(
        self, predicate: Callable[[dict[str, str]], bool], *, after: int = -1, timeout: float = 10.0
    ) -> int:
        """Index of the first message past ``after`` (seen or arriving within ``timeout``) matching."""
        seen = after + 1
        deadline = time.monotonic() + timeout
        while True:
            for index in range(seen, len(self.messages)):
                if predicate(self.messages[index]):
                    return index
            seen = max(seen, len(self.messages))
            if time.monotonic() > deadline:
                raise AssertionError(f"no matching notification within {timeout} s; got {self.raw}")
            self.drain()

    def wait_for(
        self, predicate: Callable[[dict[str, str]], bool], *, after: int = -1, timeout: float = 10.0
    ) -> dict[str, str]:
        return self.messages[self.wait_index(predicate, after=after, timeout=timeout)]

    def has(self, key: str, value: str | None = None) -> bool:
        self.drain()
        return any(key in m and (value is None or m[key] == value) for m in self.messages)

    def index_of(self, key: str, value: str | None = None) -> int:
        for i, m in enumerate(self.messages):
            if key in m and (value is None or m[key] == value):
                return i
        return -1

    def close(self) -> None:
        self.sock.close()
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
