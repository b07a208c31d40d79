"""The README's examples are what a newcomer copies first: they must keep working."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from deployer import ConnPolicy, InputPort, NewData, OutputPort, SlaveActivity, TaskContext, connect

README = Path(__file__).resolve().parents[2] / "README.md"


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_first_lines_are_the_two_newcomer_commands() -> None:
    shell = _blocks("sh")
    assert "deployer run" in shell[0] and "configs/demo.xml" in shell[0]
    assert "pip install -e '.[test]' && python -m pytest" in shell[1]
    assert (Path(__file__).resolve().parents[2] / "configs" / "demo.xml").is_file()


def test_component_example_runs_and_its_command_completes() -> None:
    namespace: dict[str, Any] = {}
    exec(compile(_blocks("python")[0], str(README), "exec"), namespace)
    controller: Any = namespace["Controller"]("Controller")

    class Plant(TaskContext):
        Position = OutputPort(float)
        Command = InputPort(float)

    sensor = Plant("Plant")
    connect(sensor.Position, controller.Position, ConnPolicy())
    connect(controller.Command, sensor.Command, ConnPolicy())
    activity = SlaveActivity()
    controller.set_activity(activity)
    assert controller.configure() and controller.start()

    sensor.Position.write(0.25)
    activity.execute()
    assert sensor.Command.read() == (NewData, 2.0 * (1.0 - 0.25))
    assert controller.methods().get("error_now")() == 0.75

    dispatch = controller.commands().get("move_to")(0.25)
    activity.execute()
    assert dispatch.done()
    assert controller.Setpoint == 0.25
    assert controller.stop() and controller.cleanup()
