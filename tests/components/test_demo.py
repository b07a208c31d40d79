"""The shipped control demo: the loop converges, and ``deployer run`` leaves a CSV behind."""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
from pathlib import Path

from components.demo import Controller, Plant
from deployer import SlaveActivity
from deployer.interface import connect

REPO = Path(__file__).resolve().parents[2]


def _loop(**controller: float) -> tuple[Plant, Controller, SlaveActivity, SlaveActivity]:
    plant, ctrl = Plant(), Controller()
    for name, value in controller.items():
        setattr(ctrl, name, value)
    plant_act, ctrl_act = SlaveActivity(period=0.01), SlaveActivity(period=0.01)
    plant.set_activity(plant_act)
    ctrl.set_activity(ctrl_act)
    connect(plant.Position, ctrl.Position)
    connect(ctrl.Command, plant.Command)
    assert plant.configure() and ctrl.configure() and plant.start() and ctrl.start()
    return plant, ctrl, plant_act, ctrl_act


def test_the_pi_loop_reaches_the_setpoint() -> None:
    plant, ctrl, plant_act, ctrl_act = _loop(Setpoint=2.0)
    for _ in range(400):  # 4 s of plant time
        ctrl_act.execute()
        plant_act.execute()
    assert abs(plant.position - 2.0) < 0.01
    assert abs(ctrl.trackingError()) < 0.01


def test_a_p_controller_keeps_its_offset_and_saturation_limits_the_command() -> None:
    plant, ctrl, plant_act, ctrl_act = _loop(IntegralGain=0.0, CommandLimit=1.5)
    for _ in range(400):
        ctrl_act.execute()
        plant_act.execute()
        assert abs(ctrl.Command.last_written()[1]) <= 1.5
    assert abs(plant.position - 2.0 / 3.0) < 0.01  # Kp/(1+Kp) of the setpoint


def test_the_demo_components_refuse_to_start_without_a_period() -> None:
    plant = Plant()
    plant.set_activity(SlaveActivity())  # no period: no sample time
    assert plant.configure()
    assert not plant.start()


def test_deployer_run_of_the_demo_leaves_a_csv(tmp_path: Path) -> None:
    shutil.copytree(REPO / "configs", tmp_path / "configs")
    result = subprocess.run(
        [sys.executable, "-m", "deployer.cli.main", "run", "--duration", "1.5", "configs/demo.xml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 0, result.stderr
    with open(tmp_path / "demo-report.csv", newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["TimeStamp", "Plant.Position", "Controller.Command", "Controller.Setpoint"]
    assert len(rows) > 10  # 20 rows a second
    positions = [float(r[1]) for r in rows[1:]]
    assert positions[-1] > positions[0]
    assert 0.5 < positions[-1] < 1.2
