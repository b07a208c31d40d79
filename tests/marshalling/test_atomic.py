"""Atomic writes: old or new content, never anything in between, even under SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from deployer.errors import ConfigError
from deployer.marshalling.atomic import atomic_write_text

OLD = "old content\n" * 200_000
NEW = "the new, longer content\n" * 200_000

WRITER = """
import sys
from deployer.marshalling.atomic import atomic_write_text
path, old, new = sys.argv[1], sys.argv[2], sys.argv[3]
texts = [open(new).read(), open(old).read()]
print("ready", flush=True)
n = 0
while True:
    atomic_write_text(path, texts[n % 2])
    n += 1
"""


def test_writes_and_replaces(tmp_path: Path) -> None:
    path = tmp_path / "f.txt"
    atomic_write_text(path, "one\r\n")
    atomic_write_text(path, "two\n")
    assert path.read_bytes() == b"two\n"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


def test_keeps_permissions_of_an_existing_file(tmp_path: Path) -> None:
    path = tmp_path / "f.txt"
    path.write_text("x")
    path.chmod(0o600)
    atomic_write_text(path, "y")
    assert path.stat().st_mode & 0o777 == 0o600


def test_a_read_only_file_is_not_replaced_even_by_root(tmp_path: Path) -> None:
    path = tmp_path / "tuned.cpf"
    path.write_text("keep me")
    path.chmod(0o444)
    with pytest.raises(ConfigError, match=r"tuned\.cpf: refusing to replace a read-only file") as info:
        atomic_write_text(path, "overwritten")
    assert "chmod u+w" in str(info.value)
    assert path.read_text() == "keep me"
    assert [p.name for p in tmp_path.iterdir()] == ["tuned.cpf"]


def test_new_file_gets_the_umask_default(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        atomic_write_text(tmp_path / "f.txt", "y")
    finally:
        os.umask(old)
    assert (tmp_path / "f.txt").stat().st_mode & 0o777 == 0o640


def test_a_symlink_is_followed(tmp_path: Path) -> None:
    real = tmp_path / "real.txt"
    real.write_text("x")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    atomic_write_text(link, "y")
    assert link.is_symlink() and real.read_text() == "y"


def test_missing_folder_is_a_located_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as caught:
        atomic_write_text(tmp_path / "no" / "f.txt", "y")
    assert (
        caught.value.first_line()
        == f"{tmp_path / 'no' / 'f.txt'}: cannot write file: No such file or directory"
    )


def test_a_failed_write_leaves_no_temporary_file(tmp_path: Path) -> None:
    path = tmp_path / "f.txt"
    path.write_text("x")
    with pytest.raises(UnicodeEncodeError):
        atomic_write_text(path, "\udcff")
    assert path.read_text() == "x"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_a_writer_killed_mid_write_leaves_old_or_new_content(tmp_path: Path) -> None:
    path = tmp_path / "target.cpf"
    old_file, new_file = tmp_path / "old.src", tmp_path / "new.src"
    old_file.write_text(OLD)
    new_file.write_text(NEW)
    path.write_text(OLD)
    seen = set()
    for delay_ms in (0, 1, 2, 3, 5, 8, 13, 21, 34, 55):
        child = subprocess.Popen(
            [sys.executable, "-c", WRITER, str(path), str(old_file), str(new_file)],
            stdout=subprocess.PIPE,
            cwd=Path(__file__).resolve().parents[2],
        )
        assert child.stdout is not None and child.stdout.readline() == b"ready\n"
        time.sleep(delay_ms / 1000)
        child.send_signal(signal.SIGKILL)
        child.wait()
        content = path.read_text()
        assert content in (OLD, NEW), f"torn file after a kill at {delay_ms} ms ({len(content)} chars)"
        seen.add(content)
        for stray in tmp_path.glob(".target.cpf.*.tmp"):
            stray.unlink()  # what a killed writer leaves behind; never the target itself
    assert seen  # at least one content observed; usually both
