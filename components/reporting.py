"""FileReporting: OCL's reporter, writing the ports and properties of its peers to a CSV file.

What to report is OCL's ``ReportData`` bag, so OCL's ``reporting.cpf`` files load unchanged
(``LoadProperties``): each entry is a string named

``Component``  ``Plant``: every port of that peer that writes (its outputs, and 1.x data ports)
``Port``       ``Plant.Position``: one port (an input port reports the value it currently sees)
``Data``       ``Controller.Gain``: a property or attribute

Each update (with ``AutoTrigger``) samples every item into one row.  The file is a CSV with a
header row: ``TimeStamp`` (seconds since start, or Unix time with ``Synchronize``) then one column
per item, or per element with ``Decompose`` for sequences and structs (``Port.0``, ``Port.x``).

The file is only ever appended to: a new (or empty) file gets the header first; an existing file
with the same header gets more rows; one with a different header is refused at start, naming both,
rather than mixed.  Rows are flushed at least every half second and on stop, so a crash loses at
most that much, and a torn last line left by a crash is ended before new rows follow.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from deployer import Property, PropertyBag, TaskContext, method

# The runtime property type (``deployer.Property`` declares a member in a class body); needed to add
# entries to the ReportData bag.  Not re-exported by ``deployer`` yet: see the hand-over notes.
from deployer.interface.properties import Property as BagEntry

#: rows are flushed to the file at least this often (seconds)
FLUSH_INTERVAL = 0.5
TIME_COLUMN = "TimeStamp"

Sampler = Callable[[], Any]


@dataclasses.dataclass(frozen=True)
class _Item:
    """One reported thing: its column name and how to read its current value."""

    column: str
    read: Sampler
    #: a port (changes are "new data"); properties and attributes are context, not triggers
    tracked: bool


def _flatten(name: str, value: Any, decompose: bool) -> list[tuple[str, Any]]:
    """(column, cell) pairs of one value; sequences and structs split when ``decompose``."""
    parts = _parts(value) if decompose else None
    if parts is None:
        return [(name, _cell(value))]
    return [pair for key, item in parts for pair in _flatten(f"{name}.{key}", item, decompose)]


def _parts(value: Any) -> Iterable[tuple[object, Any]] | None:
    """(key, member) pairs of a struct, mapping or sequence; None for a value that is one cell."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return ((f.name, getattr(value, f.name)) for f in dataclasses.fields(value))
    if isinstance(value, Mapping):
        return value.items()
    if isinstance(value, Sequence) and not isinstance(value, (str, bytes)):
        return enumerate(value)
    return None


def _cell(value: Any) -> Any:
    if isinstance(value, bool):
        return int(value)  # 1/0 as Orocos writes booleans, and what plotting tools read
    if value is None:
        return ""
    if isinstance(value, (int, float, str)):
        return value
    return str(value)


class FileReporting(TaskContext):
    """Reports ports, properties and attributes of its peers to a CSV file, one row per update."""

    ReportFile = Property("reports.dat", "Location on disc to store the reports (CSV, appended to).")
    WriteHeader = Property(True, "Set to true to start each report with a header.")
    Decompose = Property(True, "Set to true to report sequences and structs one column per element.")
    AutoTrigger = Property(
        True, "When set to 1, the data is taken upon each update(); otherwise only on snapshot()."
    )
    Snapshot = Property(False, "Set to true to report only upon snapshot(), whatever the activity.")
    Synchronize = Property(False, "Set to true for Unix time stamps instead of seconds since start.")
    ReportOnlyNewData = Property(False, "Set to true to write a row only when a reported port changed.")
    ReportData = Property(
        PropertyBag(),
        "Which ports or components to report: string entries named Component (a peer), "
        "Port (Peer.Port) or Data (Peer.PropertyOrAttribute).",
    )

    def __init__(self, name: str = "Reporter") -> None:
        super().__init__(name)
        self._items: list[_Item] = []
        self._columns: list[str] = []
        self._file: IO[str] | None = None
        self._writer: Any = None
        self._start = 0.0
        self._last_flush = 0.0
        self._last_tracked: list[Any] | None = None
        self._snapshot_requested = False
        self._shape_warned = False
        self.rows_written = 0

    # -- what to report ------------------------------------------------------------------------
    def _entries(self) -> list[tuple[str, str]]:
        return [(p.name, p.value) for p in self.ReportData if isinstance(p.value, str)]

    def _resolve(self) -> list[_Item] | None:
        bag = self.ReportData
        if len(bag) == 0:
            self.log.error(
                "%s: nothing to report: ReportData is empty; give it Component, Port or Data entries "
                "(LoadProperties of a reporting .cpf file, or reportComponent()/reportPort()/reportData())",
                self.name,
            )
            return None
        items: list[_Item] = []
        ok = True
        for prop in bag:
            if not isinstance(prop.value, str):
                self.log.error(
                    "%s: ReportData entry '%s' must be a string, not %s", self.name, prop.name, prop.type_name
                )
                ok = False
                continue
            found = self._resolve_entry(prop.name, prop.value)
            if found is None:
                ok = False
            else:
                items.extend(i for i in found if i.column not in {x.column for x in items})
        return items if ok else None

    def _peer(self, name: str, entry: str) -> TaskContext | None:
        if self.has_peer(name):
            return self.get_peer(name)
        known = ", ".join(self.peers()) or "(none)"
        self.log.error(
            "%s: ReportData %s: '%s' is not a peer of %s (peers: %s); list it under Peers in the deployment",
            self.name,
            entry,
            name,
            self.name,
            known,
        )
        return None

    def _resolve_entry(self, kind: str, value: str) -> list[_Item] | None:
        entry = f"{kind} '{value}'"
        if kind == "Component":
            peer = self._peer(value, entry)
            if peer is None:
                return None
            ports = [p for p in peer.ports() if p.can_write]
            if not ports:
                self.log.warning("%s: %s has no port that writes; nothing reported for it", self.name, entry)
            return [_Item(f"{value}.{p.name}", p.peek, True) for p in ports]
        if kind in ("Port", "Data"):
            comp_name, dot, member = value.partition(".")
            if not dot or not comp_name or not member:
                self.log.error(
                    "%s: ReportData %s must be Component.%s",
                    self.name,
                    entry,
                    "Port" if kind == "Port" else "PropertyOrAttribute",
                )
                return None
            peer = self._peer(comp_name, entry)
            if peer is None:
                return None
            if kind == "Port":
                port = peer.ports().find(member)
                if port is None:
                    self.log.error(
                        "%s: ReportData %s: %s has no port '%s' (ports: %s)",
                        self.name,
                        entry,
                        comp_name,
                        member,
                        ", ".join(peer.ports().names()) or "(none)",
                    )
                    return None
                return [_Item(value, port.peek, True)]
            prop = peer.properties().find(member)
            if prop is not None:
                return [_Item(value, prop.get, False)]
            attribute = peer.attributes().find(member)
            if attribute is not None:
                return [_Item(value, attribute.get, False)]
            self.log.error(
                "%s: ReportData %s: %s has no property or attribute '%s'", self.name, entry, comp_name, member
            )
            return None
        self.log.error("%s: ReportData entry '%s': expected Component, Port or Data", self.name, kind)
        return None

    # -- OCL's operations --------------------------------------------------------------------------
    def _add_entry(self, kind: str, value: str) -> bool:
        if (kind, value) in self._entries():
            return True
        if self._resolve_entry(kind, value) is None:
            return False
        self.ReportData.add(BagEntry(kind, value))
        if self.is_running():
            self.log.info("%s: %s '%s' is reported from the next start on", self.name, kind, value)
        return True

    def _remove_entry(self, kind: str, value: str) -> bool:
        for prop in self.ReportData.find_all(kind):
            if prop.value == value:
                return self.ReportData.remove(prop)
        return False

    @method("Add a peer Component and report all its data ports.", component="Name of the Component")
    def reportComponent(self, component: str) -> bool:
        return self._add_entry("Component", component)

    @method("Remove all Component's data ports from reporting.", component="Name of the Component")
    def unreportComponent(self, component: str) -> bool:
        return self._remove_entry("Component", component)

    @method(
        "Add a Component's Port for reporting.", component="Name of the Component", port="Name of the Port"
    )
    def reportPort(self, component: str, port: str) -> bool:
        return self._add_entry("Port", f"{component}.{port}")

    @method("Remove a Port from reporting.", component="Name of the Component", port="Name of the Port")
    def unreportPort(self, component: str, port: str) -> bool:
        return self._remove_entry("Port", f"{component}.{port}")

    @method(
        "Add a Component's Property or attribute for reporting.",
        component="Name of the Component",
        data="Name of the property or attribute",
    )
    def reportData(self, component: str, data: str) -> bool:
        return self._add_entry("Data", f"{component}.{data}")

    @method(
        "Remove a Data object from reporting.",
        component="Name of the Component",
        data="Name of the property or attribute",
    )
    def unreportData(self, component: str, data: str) -> bool:
        return self._remove_entry("Data", f"{component}.{data}")

    @method("Take a new snapshot of all data and cause them to be written out.")
    def snapshot(self) -> None:
        self._snapshot_requested = True
        self.trigger()

    # -- lifecycle ---------------------------------------------------------------------------------
    def configure_hook(self) -> bool:
        items = self._resolve()
        if items is None:
            return False
        self._items = items
        return True

    def _now(self) -> float:
        """The activity's clock when it has one (a ManualClock in tests), else the monotonic clock."""
        clock = getattr(self.activity, "clock", None)
        return float(clock.now()) if clock is not None else time.monotonic()

    def start_hook(self) -> bool:
        self._start = self._now()
        self._last_tracked = None
        self._snapshot_requested = False
        self._shape_warned = False
        first = self._sample_cells()
        self._columns = [TIME_COLUMN] + [column for column, _ in first]
        try:
            self._open()
        except OSError as exc:
            self.log.error("%s: cannot write the report file '%s': %s", self.name, self.ReportFile, exc)
            return False
        return self._file is not None

    def update_hook(self) -> None:
        if self._file is None:
            return
        wanted = self._snapshot_requested or (self.AutoTrigger and not self.Snapshot)
        self._snapshot_requested = False
        if wanted:
            self._write_row()
        now = time.monotonic()
        if now - self._last_flush >= FLUSH_INTERVAL:
            self._file.flush()
            self._last_flush = now

    def stop_hook(self) -> None:
        self._close()

    def cleanup_hook(self) -> None:
        self._items = []

    # -- the file ----------------------------------------------------------------------------------
    def _header_line(self) -> str:
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerow(self._columns)
        return buffer.getvalue().rstrip("\n")

    def _open(self) -> None:
        path = Path(self.ReportFile)
        header = self._header_line()
        existing = path.is_file() and path.stat().st_size > 0
        needs_newline = False
        if existing:
            with path.open("rb") as old:
                first = old.readline().decode("utf-8", "replace").rstrip("\r\n")
                old.seek(-1, os.SEEK_END)
                needs_newline = old.read(1) != b"\n"
            if self.WriteHeader and first != header:
                self.log.error(
                    "%s: %s already holds a report with other columns (%s); not mixing in rows of %s. "
                    "Move the old file away or choose another ReportFile",
                    self.name,
                    path,
                    first,
                    header,
                )
                return
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
        handle = path.open("a", encoding="utf-8", newline="")
        if needs_newline:
            handle.write("\n")  # end a line torn by a crash before adding rows
        if not existing and self.WriteHeader:
            handle.write(header + "\n")
        handle.flush()
        self._file = handle
        self._writer = csv.writer(handle, lineterminator="\n")
        self._last_flush = time.monotonic()
        self.log.info("%s: reporting %d columns to %s", self.name, len(self._columns) - 1, path)

    def _close(self) -> None:
        handle = self._file
        if handle is None:
            return
        self._file = None
        try:
            handle.flush()
            os.fsync(handle.fileno())
        except OSError as exc:
            self.log.warning("%s: could not flush %s: %s", self.name, self.ReportFile, exc)
        finally:
            handle.close()

    # -- sampling ----------------------------------------------------------------------------------
    def _sample_cells(self) -> list[tuple[str, Any]]:
        cells: list[tuple[str, Any]] = []
        for item in self._items:
            cells.extend(_flatten(item.column, item.read(), self.Decompose))
        return cells

    def _write_row(self) -> None:
        raw = [item.read() for item in self._items]
        if self.ReportOnlyNewData:
            tracked = [value for item, value in zip(self._items, raw, strict=True) if item.tracked]
            if tracked == self._last_tracked:
                return
            self._last_tracked = tracked
        cells: list[Any] = []
        for item, value in zip(self._items, raw, strict=True):
            cells.extend(cell for _, cell in _flatten(item.column, value, self.Decompose))
        width = len(self._columns) - 1
        if len(cells) != width:
            if not self._shape_warned:
                self._shape_warned = True
                self.log.warning(
                    "%s: the reported data changed shape (%d values for %d columns); rows are padded or "
                    "cut to the header written at start",
                    self.name,
                    len(cells),
                    width,
                )
            cells = (cells + [""] * width)[:width]
        stamp = time.time() if self.Synchronize else self._now() - self._start
        assert self._writer is not None
        self._writer.writerow([f"{stamp:.6f}", *cells])
        self.rows_written += 1
