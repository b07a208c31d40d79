"""The relative-path rule for every file a deployment file names.

A relative path (an ``Include``, a property file, a script, an ``Import`` of a ``.py`` file) is
resolved against the folder of the file that contains it.  A deployment then works from any
working directory and an included file can name its neighbours the way it would be written
standing alone.

OCL resolved such paths against the *process's* working directory, even inside an included file
from another folder.  To keep OCL files working, a path that does not exist next to the file but
does exist relative to the working directory is still used, with a warning that says how to write
it so that it no longer depends on where the deployer was started.
"""

from __future__ import annotations

import os

from deployer.core.logger import get_logger
from deployer.errors import SourceLocation

_log = get_logger("Deployer")


def resolve(written: str, base_dir: str, location: SourceLocation | None = None) -> str:
    """Absolute path for ``written``: next to the naming file first, then (OCL rule) the CWD."""
    expanded = os.path.expanduser(written)
    if os.path.isabs(expanded):
        return os.path.normpath(expanded)
    beside = os.path.normpath(os.path.join(base_dir, expanded))
    if os.path.exists(beside):
        return beside
    from_cwd = os.path.abspath(expanded)
    if os.path.exists(from_cwd) and from_cwd != beside:
        where = f"{location}: " if location is not None else ""
        _log.warning(
            "%s'%s' is not in %s but was found relative to the current directory (the OCL rule): using %s; "
            "write it relative to the folder of the file that names it so it works from any directory",
            where,
            written,
            base_dir,
            from_cwd,
        )
        return from_cwd
    return beside
