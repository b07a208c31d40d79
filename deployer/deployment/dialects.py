"""Which element names a deployment file may use, per OCL version.

OCL checks every sub-element of a component struct against a whitelist and refuses the file on an
unknown name; the lists grew from 1.6 to 2.x.  Keeping them as data lets ``check`` reject, say, a
``LoadProperties`` in a file meant for an OCL 1.6 deployer, and lets the error list the names that
*are* valid.  The default dialect, ``rtt-deployer``, accepts everything any OCL version accepts
plus our ``Supervision`` extension.
"""

from __future__ import annotations

from dataclasses import dataclass

from deployer.deployment.model import ActivityKind


@dataclass(frozen=True)
class Dialect:
    name: str
    description: str
    top_level: frozenset[str]
    component_elements: frozenset[str]
    activity_kinds: frozenset[ActivityKind]
    #: activity struct fields beyond Period/Priority/Scheduler/Master
    cpu_affinity: bool
    #: top-level ``<struct type="ConnPolicy">`` connection policies
    conn_policies: bool

    def sorted_elements(self) -> str:
        return ", ".join(sorted(self.component_elements))


_OCL_16_ELEMENTS = frozenset(
    {
        "AutoUnload",
        "UseNamingService",
        "Server",
        "AutoConf",
        "AutoStart",
        "AutoConnect",
        "PropertyFile",
        "UpdateProperties",
        "ProgramScript",
        "StateMachineScript",
        "Ports",
        "Peers",
        "Activity",
    }
)
_OCL_112_ELEMENTS = _OCL_16_ELEMENTS | {"AutoSave", "LoadProperties", "Master", "Properties"}
_OCL_2_ELEMENTS = _OCL_112_ELEMENTS | {"Service", "Plugin", "Provides", "RunScript"}

_K = ActivityKind
_OCL_16_ACTIVITIES = frozenset({_K.PERIODIC, _K.NON_PERIODIC, _K.SLAVE})
_OCL_112_ACTIVITIES = _OCL_16_ACTIVITIES | {_K.ACTIVITY, _K.SEQUENTIAL}
_OCL_2_ACTIVITIES = _OCL_112_ACTIVITIES | {_K.FILE_DESCRIPTOR}

OCL_1_6 = Dialect(
    "ocl-1.6",
    "OCL 1.6 (RTT 1.6): Import and Include only, no LoadProperties/AutoSave/Properties",
    frozenset({"Import", "Include"}),
    _OCL_16_ELEMENTS,
    _OCL_16_ACTIVITIES,
    cpu_affinity=False,
    conn_policies=False,
)
OCL_1_12 = Dialect(
    "ocl-1.12",
    "OCL 1.12, the last 1.x: adds LoadLibrary, AutoSave, LoadProperties, Properties, Activity",
    frozenset({"Import", "Include", "LoadLibrary"}),
    _OCL_112_ELEMENTS,
    _OCL_112_ACTIVITIES,
    cpu_affinity=False,
    conn_policies=False,
)
OCL_2 = Dialect(
    "ocl-2",
    "OCL 2.x: adds Path, ConnPolicy structs, CpuAffinity, Service/Plugin, RunScript",
    frozenset({"Import", "Include", "LoadLibrary", "Path"}),
    _OCL_2_ELEMENTS,
    _OCL_2_ACTIVITIES,
    cpu_affinity=True,
    conn_policies=True,
)
RTT_DEPLOYER = Dialect(
    "rtt-deployer",
    "everything OCL 1.6 to 2.x accepts, plus the Supervision struct (the default)",
    OCL_2.top_level,
    _OCL_2_ELEMENTS | {"Supervision"},
    _OCL_2_ACTIVITIES,
    cpu_affinity=True,
    conn_policies=True,
)

DIALECTS: dict[str, Dialect] = {d.name: d for d in (RTT_DEPLOYER, OCL_2, OCL_1_12, OCL_1_6)}
DEFAULT_DIALECT = RTT_DEPLOYER

#: Supervision struct members (our extension)
SUPERVISION_FIELDS = frozenset(
    {"OnFatalError", "OnRunTimeError", "MaxRestarts", "RestartBackoff", "MaxBackoff", "RestartWindow"}
)

#: ConnPolicy struct members (rtt@master ConnPolicyType) and the CPF types each accepts
CONN_POLICY_FIELDS: dict[str, str] = {
    "type": "int",
    "size": "int",
    "lock_policy": "int",
    "init": "bool",
    "pull": "bool",
    "transport": "int",
    "data_size": "int",
    "name_id": "string",
    "buffer_policy": "int",
    "mandatory": "bool",
}
#: symbolic values also accepted for the int fields (the script constants of RTT 2.x)
CONN_POLICY_SYMBOLS: dict[str, dict[str, int]] = {
    "type": {"UNBUFFERED": -1, "DATA": 0, "BUFFER": 1, "CIRCULAR_BUFFER": 2},
    "lock_policy": {"UNSYNC": 0, "LOCKED": 1, "LOCK_FREE": 2},
    "buffer_policy": {
        "UnspecifiedBufferPolicy": 0,
        "PerConnection": 1,
        "PerInputPort": 2,
        "PerOutputPort": 3,
        "Shared": 4,
    },
}


def dialect_named(name: str) -> Dialect:
    try:
        return DIALECTS[name]
    except KeyError:
        raise ValueError(
            f"unknown deployment dialect {name!r}; choose one of {', '.join(DIALECTS)}"
        ) from None
