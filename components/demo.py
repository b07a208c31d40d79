"""The control demo: a first-order plant and a PI controller closing the loop over ports.

``configs/demo.xml`` deploys both with a FileReporting that writes the step response to a CSV
file.  The plant is ``tau * dx/dt = K * u - x``: after a setpoint step the position rises with
time constant ``tau`` and the integral action removes the remaining offset.

Both use their activity's period as the sample time, so they need a periodic activity (or a
SlaveActivity with a ``Period``), and they refuse to start without one rather than guess.
"""

from __future__ import annotations

import math

from deployer import InputPort, OutputPort, Property, TaskContext, method


class _Sampled(TaskContext):
    """What Plant and Controller share: their activity's period is their sample time ``_dt``."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._dt = 0.0

    def start_hook(self) -> bool:
        period = self.get_period()
        if period > 0:
            self._dt = period
            return True
        self.log.error(
            "%s needs a periodic activity: its period is the sample time of its difference equation "
            "(give it a PeriodicActivity, or a SlaveActivity with a Period)",
            self.name,
        )
        return False


class Plant(_Sampled):
    """A first-order system: Position follows StaticGain * Command with time constant TimeConstant."""

    TimeConstant = Property(0.5, "Time constant tau of the plant, in seconds (> 0).")
    StaticGain = Property(1.0, "Steady-state Position per unit of Command.")
    InitialPosition = Property(0.0, "Position at configure().")

    Position = OutputPort(float, description="Plant output (the measured position).")
    Command = InputPort(float, description="Plant input (the actuator command).")

    def __init__(self, name: str = "Plant") -> None:
        super().__init__(name)
        self.position = 0.0

    def configure_hook(self) -> bool:
        if not self.TimeConstant > 0:
            self.log.error("%s.TimeConstant must be > 0 seconds, got %g", self.name, self.TimeConstant)
            return False
        self.position = self.InitialPosition
        self.Position.write(self.position)  # readers see the initial state before the first cycle
        return True

    def update_hook(self) -> None:
        status, command = self.Command.read()
        u = command if status else 0.0
        # exact discretisation of the first-order lag for a command held over one period
        alpha = 1.0 - math.exp(-self._dt / self.TimeConstant)
        self.position += alpha * (self.StaticGain * u - self.position)
        self.Position.write(self.position)


class Controller(_Sampled):
    """A PI controller: Command = Gain * e + IntegralGain * integral(e), e = Setpoint - Position."""

    Gain = Property(2.0, "Proportional gain.")
    IntegralGain = Property(4.0, "Integral gain (per second); 0 makes it a P controller.")
    Setpoint = Property(1.0, "Desired Position.")
    CommandLimit = Property(10.0, "Largest |Command| sent (actuator saturation); 0 means no limit.")

    Position = InputPort(float, description="Measured position (connect to Plant.Position).")
    Command = OutputPort(float, description="Actuator command (connect to Plant.Command).")

    def __init__(self, name: str = "Controller") -> None:
        super().__init__(name)
        self.integral = 0.0
        self.error_value = 0.0

    def configure_hook(self) -> bool:
        if self.CommandLimit < 0:
            self.log.error("%s.CommandLimit must be >= 0, got %g", self.name, self.CommandLimit)
            return False
        return True

    def start_hook(self) -> bool:
        if not super().start_hook():
            return False
        self.integral = 0.0
        return True

    def update_hook(self) -> None:
        status, position = self.Position.read()
        if not status:
            return  # nothing measured yet: send nothing rather than act on a made-up value
        error = self.Setpoint - position
        self.error_value = error
        integral = self.integral + error * self._dt
        command = self.Gain * error + self.IntegralGain * integral
        limit = self.CommandLimit
        if limit and abs(command) > limit:
            command = limit if command > 0 else -limit
        else:
            self.integral = integral  # anti-windup: integrate only while not saturated
        self.Command.write(command)

    @method("The last control error (Setpoint - Position).")
    def trackingError(self) -> float:
        return self.error_value

    @method("Forget the accumulated integral action.")
    def resetIntegrator(self) -> None:
        self.integral = 0.0
