"""Replace a file so that readers, and a crash at any instant, see either the old or the new text.

The new text goes to a temporary file in the same folder (a rename is only atomic within one file
system), is flushed to disk, takes the old file's permission bits, and is renamed over the old
name; the folder is then synced so the rename itself survives a power cut.  A writer killed
before the rename leaves the old file intact (and at worst a stray ``.NAME.*.tmp`` file).
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from deployer.errors import ConfigError, SourceLocation


def _current_umask() -> int:
    """The process umask, read without changing it where the OS allows (``os.umask`` is racy)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _fsync_directory(directory: Path) -> None:
    flags = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0)
    try:
        fd = os.open(directory, flags)
    except OSError:  # e.g. Windows cannot open folders; the rename is still atomic
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically; a symlink is followed and its target replaced."""
    target = Path(os.path.realpath(path))
    directory = target.parent
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_current_umask()
    except OSError as exc:
        raise _io_error(path, exc) from None
    else:
        # A rename would replace a file its owner made read-only (even as root): honour the intent.
        if not mode & 0o222 or not os.access(target, os.W_OK):
            raise ConfigError(
                "refusing to replace a read-only file",
                location=SourceLocation(os.fspath(path)),
                hint=f"make it writable (chmod u+w {os.fspath(path)}) or write to another file",
            )
    try:
        fd, temp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise _io_error(path, exc) from None
    try:
        with os.fdopen(fd, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fchmod(stream.fileno(), mode)
            os.fsync(stream.fileno())
        os.replace(temp_name, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(temp_name)
        if isinstance(exc, OSError):
            raise _io_error(path, exc) from None
        raise
    _fsync_directory(directory)


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically, newlines exactly as given."""
    atomic_write_bytes(path, text.encode(encoding))


def _io_error(path: str | os.PathLike[str], exc: OSError) -> ConfigError:
    return ConfigError(
        f"cannot write file: {exc.strerror or exc}",
        location=SourceLocation(os.fspath(path)),
        hint="check that the folder exists and is writable",
    )
