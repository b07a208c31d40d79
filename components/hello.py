"""The manual's HelloWorld: one member of each kind, with the walkthrough's names and behaviour.

* ``the_method()`` returns ``"Hello World"``;
* ``the_command(the_arg)`` is valid only for ``"World"`` ("Belgium" fails); its completion
  condition always holds;
* ``the_event(the_data)`` is handled asynchronously by the component itself ("Receiving Event");
* ``the_data_port`` starts at ``"World"``; ``the_buffer_port`` buffers 13 strings.

:class:`OCLHelloWorld` adds OCL 2's output port ``the_results``, so that OCL 2's own
``helloworld.xml`` (``the_results`` -> ``the_buffer_port`` over a BUFFER connection) deploys
unchanged next to the 1.x files that use ``the_data_port``.
"""

from __future__ import annotations

from deployer import (
    Attribute,
    BufferPort,
    Constant,
    DataPort,
    Event,
    OutputPort,
    Property,
    TaskContext,
    command,
    method,
)


class HelloWorld(TaskContext):
    """``HelloWorld(name)``: the component OCL's helloworld and ``loadComponent("Hello", ...)`` create."""

    the_property = Property("Hello World", "Hello World Description")
    the_attribute = Attribute("Hello World")
    the_constant = Constant("Hello World")
    the_data_port = DataPort(str, initial="World")
    the_buffer_port = BufferPort(str, size=13)
    the_event = Event(str, "Hello Event Description", the_data="The data of this event.")

    def __init__(self, name: str = "Hello") -> None:
        super().__init__(name)
        self.log.info("Creating Asyn connection to the_event.")
        self.the_event.connect(self.receive_event, self)

    @method("Hello Method Description")
    def the_method(self) -> str:
        return "Hello World"

    @command(
        "Hello Command Description",
        condition="the_command_done",
        the_arg="Use 'World' as argument to make the command succeed.",
    )
    def the_command(self, the_arg: str) -> bool:
        self.log.info("Hello Command: %s", the_arg)
        return the_arg == "World"

    def the_command_done(self, the_arg: str) -> bool:
        self.log.info("Checking Command: %s", the_arg)
        return True

    def receive_event(self, the_data: str) -> None:
        self.log.info("Receiving Event: %s", the_data)


class OCLHelloWorld(HelloWorld):
    """``OCL::HelloWorld``: the manual's HelloWorld plus OCL 2's ``the_results`` output port."""

    the_results = OutputPort(str, description="OCL 2's output: connect it to another's the_buffer_port.")
