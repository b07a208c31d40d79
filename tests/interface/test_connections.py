"""ConnPolicy as deployment files carry it, and building connections the 1.x and 2.x ways."""

from __future__ import annotations

import pytest

from deployer.errors import ConfigError, SourceLocation, TypeMismatchError
from deployer.interface import (
    BUFFER,
    CIRCULAR_BUFFER,
    DATA,
    LOCK_FREE,
    LOCKED,
    UNBUFFERED,
    BufferPort,
    Connection,
    ConnPolicy,
    DataPort,
    Method,
    ReadBufferPort,
    ReadDataPort,
    WriteBufferPort,
    WriteDataPort,
)
from deployer.interface.connections import SHARED, legacy_policy
from deployer.interface.ports import Port
from deployer.interface.properties import Property, PropertyBag
from deployer.interface.types import types


def bag(**fields: object) -> PropertyBag:
    return PropertyBag("ConnPolicy", [Property(name, value) for name, value in fields.items()])


def test_defaults_are_the_2x_ones():
    p = ConnPolicy()
    assert (p.type, p.size, p.lock_policy, p.init, p.pull) == (DATA, 0, LOCK_FREE, False, False)
    assert (p.transport, p.data_size, p.name_id, p.buffer_policy, p.mandatory) == (0, 0, "", 0, False)


@pytest.mark.parametrize(
    ("fields", "expected"),
    [
        ({}, ConnPolicy()),
        ({"type": 1, "size": 12}, ConnPolicy(BUFFER, 12)),
        (
            {"type": 2, "size": 3, "init": True, "lock_policy": 1},
            ConnPolicy(CIRCULAR_BUFFER, 3, LOCKED, True),
        ),
        ({"init": 1, "pull": 0}, ConnPolicy(init=True, pull=False)),  # 0/1 for booleans
        (
            {"type": -1, "name_id": "/topic", "transport": 3},
            ConnPolicy(UNBUFFERED, name_id="/topic", transport=3),
        ),
    ],
)
def test_from_bag(fields, expected):
    assert ConnPolicy.from_bag(bag(**fields)) == expected


def test_from_bag_takes_the_integer_widths_files_use():
    short = PropertyBag(
        "ConnPolicy",
        [Property("type", 1, type_info="short"), Property("size", 12, type_info="short")],
    )
    assert ConnPolicy.from_bag(short) == ConnPolicy(BUFFER, 12)


def test_to_bag_round_trips_in_the_2x_order():
    policy = ConnPolicy(BUFFER, 13, init=True)
    out = policy.to_bag()
    assert out.type == "ConnPolicy"
    assert out.names() == [
        "type",
        "init",
        "lock_policy",
        "pull",
        "size",
        "transport",
        "data_size",
        "name_id",
        "buffer_policy",
        "mandatory",
    ]
    assert [p.type_name for p in out][:2] == ["int", "bool"]
    assert ConnPolicy.from_bag(out) == policy


def test_bad_fields_name_the_place():
    where = SourceLocation("app.xml", 12, 5)
    typo = PropertyBag("ConnPolicy", [Property("sise", 3, source=where)])
    with pytest.raises(ConfigError) as err:
        ConnPolicy.from_bag(typo)
    assert str(err.value).startswith("app.xml:12:5: ConnPolicy has no field 'sise'")
    assert ConnPolicy.from_bag(typo, strict=False) == ConnPolicy()
    wrong = PropertyBag("ConnPolicy", [Property("init", "yes", source=where)])
    with pytest.raises(TypeMismatchError, match=r"app\.xml:12:5: ConnPolicy field 'init' takes a bool value"):
        ConnPolicy.from_bag(wrong)


@pytest.mark.parametrize(
    ("policy", "message"),
    [
        (ConnPolicy(type=7), "ConnPolicy type 7 is not one of"),
        (ConnPolicy(type=BUFFER, size=0), "needs a size of at least 1"),
        (ConnPolicy(lock_policy=9), "lock_policy 9"),
        (ConnPolicy(buffer_policy=5), "buffer_policy 5"),
    ],
)
def test_validate(policy, message):
    with pytest.raises(ConfigError, match=message):
        policy.validate()


def test_unbuffered_is_for_streams_only():
    with pytest.raises(ConfigError, match="UNBUFFERED connections are streams"):
        Connection(types.by_name("int"), ConnPolicy(UNBUFFERED))


def test_the_1x_way_find_a_writer_then_join_every_other_port():
    """What the deployer does for ``<simple name="p" type="string"><value>Conn</value></simple>``."""
    reader, both = ReadDataPort(float, "a"), DataPort(float, "c")
    ports: list[Port] = [reader, WriteDataPort(float, "b", initial=2.0), both]
    writer = next(p for p in ports if p.can_write and not p.can_read)
    conn = Connection(writer.type_info, legacy_policy(writer), name="Conn")
    conn.join(writer)
    for port in ports:
        conn.join(port)  # joining twice is harmless
    assert conn.ports == (ports[1], ports[0], ports[2])
    assert reader.get() == 2.0 and both.get() == 2.0
    both.set(3.0)
    assert reader.get() == 3.0


def test_legacy_policy_comes_from_the_writer():
    assert legacy_policy(WriteBufferPort(int, "w", size=15)) == ConnPolicy(
        BUFFER, 15, init=True, buffer_policy=SHARED
    )
    assert legacy_policy(WriteDataPort(int, "w")) == ConnPolicy(DATA, init=True, buffer_policy=SHARED)


def test_a_write_port_joining_an_existing_connection_keeps_its_settings():
    first = WriteBufferPort(int, "a", size=5)
    reader = ReadBufferPort(int, "r")
    conn = first.connect_to(reader)
    late = WriteBufferPort(int, "b", size=99)
    late.connect_to(reader)  # joins the reader's connection
    assert late.connection is conn and conn.policy.size == 5


def test_only_writers_in_a_connection_still_works():
    a, b = WriteBufferPort(int, "a", size=2), BufferPort(int, "b", size=2)
    conn = Connection.between([a], legacy_policy(a), name="lonely")
    assert a.push(1)
    conn.join(b)
    assert b.pop() == (True, 1)  # a shared 1.x buffer keeps samples for a reader that joins later


def test_between_rolls_back_when_a_port_cannot_join():
    good, bad = WriteDataPort(int, "good"), ReadDataPort(str, "bad")
    with pytest.raises(TypeMismatchError):
        Connection.between([good, bad])
    assert not good.connected()


def test_an_explicit_buffer_between_1x_ports_is_shared_by_its_readers():
    from deployer.interface import connect

    writer, first, second = (
        WriteBufferPort(int, "w", size=1),
        ReadBufferPort(int, "a"),
        ReadBufferPort(int, "b"),
    )
    conn = connect(writer, first, ConnPolicy.buffer(100))  # ConnectionFactory::createBuffer(..., 100)
    conn.join(second)
    assert conn.policy.size == 100 and conn.policy.shared
    writer.push(1)
    writer.push(2)
    assert [first.pop(), second.pop(), first.pop()] == [(True, 1), (True, 2), (False, None)]


def test_conn_policy_is_a_registered_struct_type_members_can_take():
    info = types.by_name("ConnPolicy")
    policy = ConnPolicy.circular_buffer(8, init=True)
    assert types.for_value(policy) is info and info.is_struct
    assert info.from_bag(info.to_bag(policy)) == policy
    taken: list[ConnPolicy] = []

    def use(policy: ConnPolicy) -> None:
        taken.append(policy)

    m = Method("use", use)
    assert m.signature_text() == "void use( ConnPolicy policy )"
    m.invoke([PropertyBag("ConnPolicy", [Property("type", 1), Property("size", 4)])])
    assert taken == [ConnPolicy.buffer(4)]
    with pytest.raises(ConfigError, match="ConnPolicy has no field 'sise'"):
        m.invoke([PropertyBag("ConnPolicy", [Property("sise", 4)])])
    with pytest.raises(TypeMismatchError, match="argument 'policy': expected a value of type ConnPolicy"):
        m("BUFFER")
