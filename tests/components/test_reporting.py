"""FileReporting: which columns, which rows, and that the file is only ever appended to."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import pytest

from components.reporting import FileReporting
from deployer import Attribute, ManualClock, PeriodicActivity, Property, SlaveActivity, TaskContext
from deployer.interface import DataPort, InputPort, OutputPort
from deployer.interface.properties import Property as BagEntry


@dataclass
class Pose:
    x: float
    y: float


class Source(TaskContext):
    Out = OutputPort(float)
    Samples = OutputPort(list)
    In = InputPort(float)
    Shared = DataPort(float, initial=0.5)
    Gain = Property(1.5, "A gain.")
    Count = Attribute(0)

    def __init__(self, name: str = "Source") -> None:
        super().__init__(name)
        self.k = 0

    def update_hook(self) -> None:
        self.k += 1
        self.Out.write(float(self.k))
        self.Samples.write([self.k, self.k * 10])


def _rig(
    tmp_path: Path, *entries: tuple[str, str], **props: object
) -> tuple[Source, FileReporting, SlaveActivity]:
    source = Source()
    source.set_activity(SlaveActivity(period=0.01))
    reporter = FileReporting("Reporter")
    activity = SlaveActivity(period=0.01)
    reporter.set_activity(activity)
    reporter.add_peer(source)
    reporter.ReportFile = str(tmp_path / "report.csv")
    for kind, value in entries:
        reporter.ReportData.add(BagEntry(kind, value))
    for name, setting in props.items():
        setattr(reporter, name, setting)
    assert source.configure() and source.start()
    source.update()  # a first sample: the reporter fixes its columns from the data present at start
    return source, reporter, activity


def _rows(path: Path) -> list[list[str]]:
    with open(path, newline="") as handle:
        return list(csv.reader(handle))


def _cycle(source: Source, reporter_activity: SlaveActivity, n: int) -> None:
    for _ in range(n):
        source.update()
        reporter_activity.execute()


def test_component_port_and_data_entries_become_columns_and_rows(tmp_path: Path) -> None:
    source, reporter, act = _rig(
        tmp_path,
        ("Component", "Source"),
        ("Port", "Source.In"),
        ("Data", "Source.Gain"),
        ("Data", "Source.Count"),
    )
    assert reporter.configure() and reporter.start()
    _cycle(source, act, 3)
    assert reporter.stop()
    rows = _rows(tmp_path / "report.csv")
    assert rows[0] == [
        "TimeStamp",
        "Source.Out",
        "Source.Samples.0",
        "Source.Samples.1",
        "Source.Shared",
        "Source.In",
        "Source.Gain",
        "Source.Count",
    ]
    assert [r[1:] for r in rows[1:]] == [
        ["2.0", "2.0", "20.0", "0.5", "", "1.5", "0"],
        ["3.0", "3.0", "30.0", "0.5", "", "1.5", "0"],
        ["4.0", "4.0", "40.0", "0.5", "", "1.5", "0"],
    ]


def test_without_decompose_a_sequence_is_one_cell(tmp_path: Path) -> None:
    source, reporter, act = _rig(tmp_path, ("Port", "Source.Samples"), Decompose=False)
    assert reporter.configure() and reporter.start()
    _cycle(source, act, 1)
    reporter.stop()
    assert _rows(tmp_path / "report.csv")[0] == ["TimeStamp", "Source.Samples"]
    assert _rows(tmp_path / "report.csv")[1][1] == "[2.0, 20.0]"


def test_rows_are_appended_under_one_header_across_runs(tmp_path: Path) -> None:
    source, reporter, act = _rig(tmp_path, ("Port", "Source.Out"))
    for _ in range(2):
        assert reporter.configure() and reporter.start()
        _cycle(source, act, 2)
        assert reporter.stop()
    rows = _rows(tmp_path / "report.csv")
    assert rows[0] == ["TimeStamp", "Source.Out"]
    assert [r[1] for r in rows[1:]] == ["2.0", "3.0", "4.0", "5.0"]


def test_a_file_with_other_columns_is_refused_not_mixed(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    (tmp_path / "report.csv").write_text("TimeStamp,Something.Else\n0.0,1\n")
    _, reporter, _ = _rig(tmp_path, ("Port", "Source.Out"))
    assert reporter.configure()
    assert not reporter.start()
    assert "already holds a report with other columns" in caplog.text
    assert (tmp_path / "report.csv").read_text() == "TimeStamp,Something.Else\n0.0,1\n"


def test_a_torn_last_line_is_ended_before_new_rows(tmp_path: Path) -> None:
    (tmp_path / "report.csv").write_text("TimeStamp,Source.Out\n0.0,1.0\n0.01,2.")
    source, reporter, act = _rig(tmp_path, ("Port", "Source.Out"))
    assert reporter.configure() and reporter.start()
    _cycle(source, act, 1)
    reporter.stop()
    assert _rows(tmp_path / "report.csv")[-1][1] == "2.0"
    assert _rows(tmp_path / "report.csv")[-2] == ["0.01", "2."]


def test_only_new_data_skips_rows_without_a_change(tmp_path: Path) -> None:
    source, reporter, act = _rig(
        tmp_path, ("Port", "Source.Out"), ("Data", "Source.Gain"), ReportOnlyNewData=True
    )
    assert reporter.configure() and reporter.start()
    _cycle(source, act, 2)
    act.execute()  # the source did not step: nothing new
    act.execute()
    source.Gain = 2.0  # a property change alone is not new data
    act.execute()
    _cycle(source, act, 1)
    reporter.stop()
    assert [r[1:] for r in _rows(tmp_path / "report.csv")[1:]] == [
        ["2.0", "1.5"],
        ["3.0", "1.5"],
        ["4.0", "2.0"],
    ]


def test_snapshot_mode_reports_only_on_request(tmp_path: Path) -> None:
    source, reporter, act = _rig(tmp_path, ("Port", "Source.Out"), AutoTrigger=False)
    assert reporter.configure() and reporter.start()
    _cycle(source, act, 3)
    reporter.snapshot()
    act.execute()
    reporter.stop()
    assert [r[1] for r in _rows(tmp_path / "report.csv")[1:]] == ["4.0"]


def test_time_stamps_follow_the_activity_clock(tmp_path: Path) -> None:
    clock = ManualClock()
    source = Source()
    source.set_activity(PeriodicActivity(0, 0.1, clock=clock))
    reporter = FileReporting("Reporter")
    reporter.set_activity(PeriodicActivity(0, 0.1, clock=clock))
    reporter.add_peer(source)
    reporter.ReportFile = str(tmp_path / "timed.csv")
    reporter.ReportData.add(BagEntry("Port", "Source.Out"))
    assert source.configure() and source.start() and reporter.configure() and reporter.start()
    clock.advance(0.35)
    reporter.stop()
    source.stop()
    stamps = [float(r[0]) for r in _rows(tmp_path / "timed.csv")[1:]]
    assert stamps == pytest.approx([0.0, 0.1, 0.2, 0.3])


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (("Component", "Nobody"), "'Nobody' is not a peer of Reporter"),
        (("Port", "Source.Nope"), "Source has no port 'Nope'"),
        (("Port", "NoDot"), "must be Component.Port"),
        (("Data", "Source.Nope"), "no property or attribute 'Nope'"),
        (("Thing", "Source"), "expected Component, Port or Data"),
    ],
)
def test_bad_report_data_fails_configure_naming_the_entry(
    tmp_path: Path, caplog: pytest.LogCaptureFixture, entry: tuple[str, str], message: str
) -> None:
    _, reporter, _ = _rig(tmp_path, entry)
    assert not reporter.configure()
    assert message in caplog.text


def test_empty_report_data_fails_configure(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    _, reporter, _ = _rig(tmp_path)
    assert not reporter.configure()
    assert "nothing to report" in caplog.text


def test_ocl_operations_edit_report_data(tmp_path: Path) -> None:
    _, reporter, _ = _rig(tmp_path)
    assert reporter.reportPort("Source", "Out")
    assert reporter.reportData("Source", "Gain")
    assert not reporter.reportComponent("Nobody")
    assert [(p.name, p.value) for p in reporter.ReportData] == [
        ("Port", "Source.Out"),
        ("Data", "Source.Gain"),
    ]
    assert reporter.unreportPort("Source", "Out")
    assert [(p.name, p.value) for p in reporter.ReportData] == [("Data", "Source.Gain")]
