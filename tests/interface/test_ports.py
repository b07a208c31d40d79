"""Ports: the RTT 1.x data and buffer ports, the 2.x input/output ports, their connections."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import pytest

from deployer.core.activity import NonPeriodicActivity
from deployer.errors import ConfigError, TypeMismatchError
from deployer.interface import (
    BUFFER,
    CIRCULAR_BUFFER,
    BufferPort,
    Connection,
    ConnPolicy,
    DataPort,
    InputPort,
    NewData,
    NoData,
    OldData,
    OutputPort,
    ReadBufferPort,
    ReadDataPort,
    TaskContext,
    WriteBufferPort,
    WriteDataPort,
    WriteStatus,
    connect,
)
from deployer.interface.attributes import Attribute
from deployer.interface.ports import Port
from deployer.interface.types import types


@dataclass(frozen=True)
class PortTestPose:
    x: float = 0.0
    y: float = 0.0


types.register_struct(PortTestPose)


# -- RTT 1.x data ports -----------------------------------------------------------------------


def test_unconnected_data_ports_follow_rtt_1x():
    reader = ReadDataPort(float, "Data_R")
    writer = WriteDataPort(float, "Data_W", initial=1.0)
    both = DataPort(float, "Data_RW", initial=1.0)
    assert reader.get() == 0.0  # the type's default
    assert both.get() == 1.0  # the initial value
    both.set(2.0)
    assert both.get() == 2.0  # unconnected, Set changes the initial value
    writer.set(3.0)
    assert writer.initial == 3.0
    assert not (reader.connected() or writer.connected() or both.connected())


def test_a_data_connection_starts_with_the_writers_initial_value():
    writer = WriteDataPort(float, "p", initial=1.5)
    reader = ReadDataPort(float, "p")
    conn = writer.connect_to(reader)
    assert reader.connected() and writer.connected() and conn is reader.connection
    assert reader.get() == 1.5
    writer.set(2.5)
    assert reader.get() == 2.5 and reader.get() == 2.5  # Get returns the current value, not consumed


def test_several_readers_and_writers_share_one_data_connection():
    w1, w2 = WriteDataPort(int, "a"), WriteDataPort(int, "b")
    r1, r2 = ReadDataPort(int, "c"), ReadDataPort(int, "d")
    conn = Connection.between([w1, r1, w2, r2], name="C")
    w1.set(1)
    assert (r1.get(), r2.get()) == (1, 1)
    w2.set(2)
    assert (r1.get(), r2.get()) == (2, 2)
    assert conn.writers() == (w1, w2) and conn.readers() == (r1, r2)


def test_port_writes_are_type_checked_at_the_writer():
    tc = TaskContext("tc")
    port = DataPort(float, "speed")
    assert tc.add_port(port) is port
    port.set(3)  # int to double is fine
    assert port.get() == 3.0 and type(port.get()) is float
    with pytest.raises(TypeMismatchError, match=r"port tc\.speed: expected a value of type double"):
        port.set("fast")


@pytest.mark.parametrize(
    ("cls", "spellings"),
    [
        (ReadDataPort, {"Get": "get"}),
        (WriteDataPort, {"Set": "set"}),
        (DataPort, {"Get": "get", "Set": "set"}),
        (ReadBufferPort, {"Pop": "pop"}),
        (WriteBufferPort, {"Push": "push"}),
        (BufferPort, {"Push": "push", "Pop": "pop"}),
    ],
)
def test_the_orocos_spelling_is_the_python_method(cls: type[Port], spellings: dict[str, str]) -> None:
    """Tests call the Python spelling; the manual's ``Get``/``Set``/``Push``/``Pop`` are the same methods."""
    for orocos, python in spellings.items():
        assert getattr(cls, orocos) is getattr(cls, python)


# -- RTT 1.x buffer ports ---------------------------------------------------------------------


def test_unconnected_buffer_ports_refuse():
    reader = ReadBufferPort(float, "SetPoint_X")
    writer = WriteBufferPort(float, "Packet_1", size=15)
    assert writer.push(1.0) is False
    assert reader.pop() == (False, None)
    assert (writer.size(), writer.capacity(), reader.empty()) == (0, 0, True)


def test_buffer_push_and_pop_in_order_and_refuse_when_full():
    writer = WriteBufferPort(int, "out", size=3)
    reader = ReadBufferPort(int, "in")
    conn = writer.connect_to(reader)
    assert conn.policy.type == BUFFER and conn.policy.size == 3
    assert [writer.push(i) for i in range(4)] == [True, True, True, False]
    assert writer.full() and reader.size() == 3 and reader.capacity() == 3
    assert reader.front() == 0
    assert [reader.pop() for _ in range(4)] == [(True, 0), (True, 1), (True, 2), (False, None)]
    assert conn.dropped == 1


def test_a_1x_buffer_is_shared_by_its_readers():
    writer = WriteBufferPort(int, "out", size=10)
    r1, r2 = ReadBufferPort(int, "a"), ReadBufferPort(int, "b")
    conn = Connection.between([writer, r1, r2], ConnPolicy(BUFFER, 10, buffer_policy=4))
    for i in range(4):
        writer.push(i)
    assert [r1.pop()[1], r2.pop()[1], r1.pop()[1], r2.pop()[1]] == [0, 1, 2, 3]
    assert conn.readers() == (r1, r2)


def test_set_buffer_size_before_connecting():
    port = BufferPort(str, "b", size=2)
    port.set_buffer_size(13)
    other = BufferPort(str, "b", size=1)
    conn = port.connect_to(other)
    assert conn.policy.size == 13
    assert other.push("x") and port.pop() == (True, "x")  # both read and write one buffer


# -- connection policies ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("policy", "pushed", "accepted", "popped"),
    [
        (ConnPolicy.buffer(2), [1, 2, 3], [True, True, False], [1, 2]),  # drops the new sample
        (ConnPolicy.circular_buffer(2), [1, 2, 3], [True, True, True], [2, 3]),  # drops the oldest
    ],
)
def test_buffer_policies_when_full(policy, pushed, accepted, popped):
    out, inp = OutputPort(int, "o"), InputPort(int, "i")
    connect(out, inp, policy)
    statuses = [out.write(v) for v in pushed]
    assert [s is WriteStatus.WriteSuccess for s in statuses] == accepted
    got = []
    while True:
        status, value = inp.read()
        if status is not NewData:
            break
        got.append(value)
    assert got == popped
    assert inp.read() == (OldData, popped[-1])  # an empty buffer gives the last sample again


def test_data_policy_flow_status():
    out, inp = OutputPort(float, "o"), InputPort(float, "i")
    assert inp.read() == (NoData, None)
    connect(out, inp)  # default policy: DATA
    assert inp.read() == (NoData, None)
    assert out.write(1.0) is WriteStatus.WriteSuccess
    assert inp.read() == (NewData, 1.0)
    assert inp.read() == (OldData, 1.0)
    assert not NoData and OldData and NewData  # `if status:` reads "got a sample"


def test_init_policy_seeds_a_new_data_connection_with_the_last_written_value():
    out = OutputPort(float, "o")
    assert out.write(7.0) is WriteStatus.NotConnected  # discarded, but remembered
    late = InputPort(float, "late")
    connect(out, late, ConnPolicy.data(init=True))
    assert late.read() == (NewData, 7.0)
    plain = InputPort(float, "plain")
    connect(out, plain, ConnPolicy.buffer(3))
    assert plain.read() == (NoData, None)


def test_every_input_to_every_output_2x_style():
    o1, o2 = OutputPort(int, "o1"), OutputPort(int, "o2")
    i1, i2 = InputPort(int, "i1"), InputPort(int, "i2")
    policy = ConnPolicy.buffer(10)
    for out in (o1, o2):
        for inp in (i1, i2):
            connect(out, inp, policy)
    o1.write(1)
    o2.write(2)

    def read(port: InputPort) -> list[object]:
        return [port.read()[1] for _ in range(2)]

    assert read(i1) == [1, 2] and read(i2) == [1, 2]  # each input gets every sample
    assert connect(o1, i1, policy) in o1.connections()  # connecting again changes nothing


def test_a_sample_read_once_stays_read_when_the_connections_change():
    a, b = OutputPort(int, "a"), OutputPort(int, "b")
    inp = InputPort(int, "i")
    connect(a, inp)
    a.write(1)
    assert inp.read() == (NewData, 1)
    second = connect(b, inp, ConnPolicy.data(init=True))  # one connection -> several
    assert inp.read() == (OldData, 1)
    a.write(3)
    assert inp.read() == (NewData, 3)
    second.leave(inp)  # several -> one
    assert inp.read() == (OldData, 3)
    inp.disconnect()  # one -> none: a sample did arrive, so it is not NoData
    assert inp.read() == (OldData, 3)


def test_an_output_can_feed_connections_of_different_policies():
    out = OutputPort(float, "o")
    latest, log = InputPort(float, "latest"), InputPort(float, "log")
    connect(out, latest, ConnPolicy.data())
    connect(out, log, ConnPolicy.buffer(5))
    for v in (1.0, 2.0, 3.0):
        out.write(v)
    assert latest.read() == (NewData, 3.0)
    assert [log.read()[1] for _ in range(3)] == [1.0, 2.0, 3.0]
    assert len(out.connections()) == 2


def test_an_input_reads_the_newest_of_several_data_connections():
    a, b = OutputPort(int, "a"), OutputPort(int, "b")
    inp = InputPort(int, "i")
    connect(a, inp, ConnPolicy.data())
    connect(b, inp, ConnPolicy.data(init=True))
    b.write(1)
    a.write(2)
    assert inp.read() == (NewData, 2)
    b.write(3)
    assert inp.read() == (NewData, 3)
    assert inp.read() == (OldData, 3)


def test_a_buffer_with_several_writers_never_overfills():
    w = [OutputPort(int, f"w{i}") for i in range(4)]
    inp = InputPort(int, "i")
    conn = Connection.between([*w, inp], ConnPolicy.buffer(100))

    def pump(port: OutputPort) -> None:
        for v in range(1000):
            port.write(v)

    threads = [threading.Thread(target=pump, args=(p,)) for p in w]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    queue = conn.queue_for(inp)
    assert queue is not None and len(queue) == 100
    assert conn.dropped > 0  # a statistic: racing writers may drop the oldest instead


# -- type checks and errors ------------------------------------------------------------------------


def test_a_type_mismatch_names_both_ports_and_types():
    a, b = TaskContext("A"), TaskContext("B")
    out = a.add_port(OutputPort(float, "position"))
    inp = b.add_port(InputPort(str, "position"))
    with pytest.raises(TypeMismatchError) as err:
        connect(out, inp)
    assert str(err.value).splitlines()[0] == (
        "cannot connect A.position (double) to B.position (string): the port types differ"
    )
    conn = Connection(types.by_name("double"), name="C")
    with pytest.raises(
        TypeMismatchError, match=r"cannot connect port B.position \(string\) to connection 'C'"
    ):
        conn.join(inp)


def test_connection_model_and_direction_errors():
    with pytest.raises(ConfigError, match="cannot connect data port"):
        Connection(types.by_name("int"), ConnPolicy.buffer(3)).join(DataPort(int, "d"))
    with pytest.raises(ConfigError, match="both are write-only ports"):
        WriteDataPort(int, "a").connect_to(WriteDataPort(int, "b"))
    with pytest.raises(ConfigError, match="it is a read-only port"):
        connect(ReadDataPort(int, "a"), ReadDataPort(int, "b"))


def test_a_1x_port_joins_only_one_connection():
    writer = WriteDataPort(int, "w")
    writer.connect_to(ReadDataPort(int, "r"))
    other = Connection(types.by_name("int"), ConnPolicy.data(), name="other")
    with pytest.raises(ConfigError, match="already connected"):
        other.join(writer)


def test_unknown_port_types_fail_clearly():
    with pytest.raises(ConfigError, match="ports take the type first"):
        DataPort("Data_RW", 1.0)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="no property type for Python type"):
        DataPort(complex, "c")


def test_struct_values_travel_over_ports():
    out, inp = OutputPort(PortTestPose, "pose"), InputPort(PortTestPose, "pose")
    connect(out, inp)
    out.write(PortTestPose(1.0, 2.0))
    assert inp.read() == (NewData, PortTestPose(1.0, 2.0))
    assert out.type_name == "PortTestPose"
    with pytest.raises(TypeMismatchError):
        out.write((1.0, 2.0))


def test_disconnect_leaves_the_connection():
    writer, reader = WriteDataPort(int, "w", initial=4), ReadDataPort(int, "r")
    conn = writer.connect_to(reader)
    reader.disconnect()
    assert not reader.connected() and conn.ports == (writer,)
    writer.set(5)
    assert reader.get() == 0


# -- port objects, event ports, component integration -------------------------------------------------


def test_port_objects_offer_the_orocos_operations():
    port = DataPort(str, "the_data_port", initial="World")
    ops = {m.name: m for m in port.operations()}
    assert list(ops) == ["ready", "Get", "Set"]
    assert ops["Get"].description == "Get the current value of this Data Port"
    assert ops["Set"].signature_text() == "void Set( string Value )"
    assert ops["Set"].arguments[0].description == "The new value."
    ops["Set"]("Hello")
    assert ops["Get"]() == "Hello"
    buffer = BufferPort(int, "b", size=2)
    names = [m.name for m in buffer.operations()]
    assert names == ["ready", "Push", "Pop", "front", "size", "capacity", "empty", "full", "clear"]


def test_the_script_form_of_pop_fills_a_variable():
    writer, reader = WriteBufferPort(int, "w", size=2), ReadBufferPort(int, "r")
    writer.connect_to(reader)
    writer.push(5)
    var = Attribute("v", 0)
    pop = {m.name: m for m in reader.operations()}["Pop"]
    assert pop.signature_text() == "bool Pop( int Val )"
    assert pop(var) is True and var.get() == 5
    assert pop(var) is False and var.get() == 5


def test_an_event_port_wakes_its_non_periodic_component():
    got = threading.Event()
    values: list[float] = []

    class Reactor(TaskContext):
        inp: InputPort

        def update_hook(self) -> None:
            status, value = self.inp.read()
            if status is NewData:
                values.append(value)
                got.set()

    reactor = Reactor("reactor")
    reactor.inp = InputPort(float, "inp")
    assert reactor.add_event_port(reactor.inp) is reactor.inp
    out = OutputPort(float, "out")
    connect(out, reactor.inp)
    reactor.set_activity(NonPeriodicActivity())
    assert reactor.start()
    try:
        got.clear()
        out.write(4.0)
        assert got.wait(5.0)
    finally:
        reactor.stop()
    assert values[-1] == 4.0


def test_add_event_port_changes_the_port_only_when_it_is_added():
    tc = TaskContext("tc")
    tc.add_port(InputPort(float, "inp"))
    taken = InputPort(float, "inp")
    with pytest.raises(ConfigError, match="already has a port named 'inp'"):
        tc.add_event_port(taken)
    assert not taken.event  # refused: left as it was
    port = tc.add_event_port(InputPort(float, "other"))
    assert port.event and port.clone().event


def test_declared_ports_are_per_component_clones():
    class Node(TaskContext):
        out = OutputPort(int, description="Out")
        inp = InputPort(int, event=True)

    a, b = Node("a"), Node("b")
    assert a.out is not b.out and a.out.owner is a and a.out.full_name == "a.out"
    assert a.ports().get("inp").event and a.ports().get("out").description == "Out"
    assert a.ports().names() == ["out", "inp"]


def test_peek_and_anti_clone_for_consoles():
    port = DataPort(str, "p", initial="World")
    assert port.peek() == "World"
    twin = port.anti_clone()
    assert type(twin) is DataPort and twin.name == "p"
    assert type(ReadDataPort(int, "r").anti_clone()) is WriteDataPort
    assert type(ReadBufferPort(int, "r").anti_clone()) is WriteBufferPort
    assert type(InputPort(int, "i").anti_clone()) is OutputPort


def test_circular_buffer_type_constant():
    assert ConnPolicy.circular_buffer(3).type == CIRCULAR_BUFFER


def test_data_ports_in_a_running_component(make_running):
    class Doubler(TaskContext):
        inp = ReadDataPort(float)
        out = WriteDataPort(float)

        def update_hook(self) -> None:
            self.out.set(self.inp.get() * 2.0)

    d = Doubler("d")
    source, sink = WriteDataPort(float, "inp", initial=1.0), ReadDataPort(float, "out")
    source.connect_to(d.inp)
    d.out.connect_to(sink)
    act = make_running(d)
    act.execute()
    assert sink.get() == 2.0
    source.set(4.0)
    act.execute()
    assert sink.get() == 8.0


def test_orocos_spellings_are_visible_to_type_checkers() -> None:
    """Users type-check their components: Get/Set/Push/Pop must be declared, not only set at run time."""
    import ast
    import inspect

    import deployer.interface.ports as ports_module

    tree = ast.parse(inspect.getsource(ports_module))
    declared = {
        target.id
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"
        for stmt in node.body
        if isinstance(stmt, ast.Assign)
        for target in stmt.targets
        if isinstance(target, ast.Name)
    }
    assert {"Get", "Set", "Push", "Pop"} <= declared
