"""Methods: synchronous calls, run in the caller's thread, with introspectable signatures.

A :class:`Method` is a :class:`functools.partial` over a checked caller (see
:func:`~deployer.interface.members.checked_caller`), so ``m(x)`` from Python costs one C-level
hop plus the argument checks before the component's own function runs: no ``__call__`` frame of
ours.  A method without arguments has nothing to check and calls the function directly.  For a
hot loop, bind ``m.call`` once: the checked function itself, within 2x of a bare bound-method
call, because CPython 3.11 calls an instance of a Python class (the partial) through a slow
generic path.  Arguments of exactly the declared class (an ``int`` within the range of its
integer type) go straight through; anything else is converted or refused with the member's
signature.  Scripts and the console use :meth:`Method.invoke`, which always converts (so an
``int`` reaches a ``double`` parameter as a ``float``).

The lifecycle operations of the 1.6 TaskContext (``isRunning``, ``start``, ...) are methods too,
of kind ``operation``, generated from ``LIFECYCLE_OPERATIONS`` in :mod:`deployer.core.task_core`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

from deployer.interface.members import (
    VOID,
    Argument,
    Label,
    Signature,
    SignedMember,
    checked_caller,
    convert_arguments,
    read_signature,
    signature_line,
)

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext


def signature_text(name: str, signature: Signature, arguments: Sequence[Argument] | None = None) -> str:
    args = arguments if arguments is not None else signature.arguments({})
    return signature_line(signature.return_name, name, args)


class Method(functools.partial[Any], SignedMember):
    """``Method("changeP", self.change_parameter, "Change a parameter.", arg_docs={"f": "New value"})``.

    ``fn`` is called as given (pass a bound method).  Its annotations give the argument and
    return types unless ``signature`` is passed (as declarations and generated members do).
    """

    kind: ClassVar[str] = "method"

    name: str
    description: str
    signature: Signature
    call: Callable[..., Any]
    owner: TaskContext | None
    _label: Label
    _arguments: tuple[Argument, ...]
    _target: Callable[..., Any]

    def __new__(
        cls,
        name: str,
        fn: Callable[..., Any],
        description: str = "",
        *,
        arg_docs: Mapping[str, str] | None = None,
        signature: Signature | None = None,
        arguments: Sequence[Argument] | None = None,
    ) -> Method:
        sig = (
            signature
            if signature is not None
            else read_signature(fn, f"{cls.kind} {name!r}", skip_self=False)
        )
        args = tuple(arguments) if arguments is not None else sig.arguments(dict(arg_docs or {}))
        label = Label(name)
        if sig.parameters:
            call = checked_caller(label, sig.parameters, fn, signature_text(name, sig, args))
        else:
            call = fn  # nothing to check: Python's own arity error names the function
        self = super().__new__(cls, call)
        self.name = name
        self.description = description
        self.signature = sig
        self.call = call
        self.owner = None
        self._label = label
        self._arguments = args
        self._target = fn
        return self

    def __init__(self, *args: object, **kwargs: object) -> None:  # everything is done in __new__
        pass

    def invoke(self, args: Sequence[object] = ()) -> Any:
        """Call with converted arguments: the path scripts, the console and proxies take."""
        return self._target(*convert_arguments(self._label.text, self.signature.parameters, args))

    def ready(self) -> bool:
        return True

    def signature_text(self) -> str:
        return signature_text(self.name, self.signature, self._arguments)

    def _attach(self, owner: TaskContext) -> None:
        self.owner = owner
        self._label.set(f"{owner.name}.{self.name}")

    def __repr__(self) -> str:
        return f"<{self.kind} {self._label.text}: {self.signature_text()}>"

    def __reduce__(self) -> Any:  # partial would pickle the caller; a member is not picklable
        raise TypeError(f"{self.kind} members cannot be pickled; describe() gives their data")


class Operation(Method):
    """A lifecycle call of the component (``start``, ``isRunning``...) exposed under its Orocos name."""

    kind: ClassVar[str] = "operation"


def lifecycle_operations(task: TaskContext) -> list[Operation]:
    """One :class:`Operation` per row of the core's ``LIFECYCLE_OPERATIONS`` table, bound to ``task``."""
    from deployer.core.task_core import LIFECYCLE_OPERATIONS

    result = []
    for op in LIFECYCLE_OPERATIONS:
        fn = getattr(task, op.python_name)
        result.append(Operation(op.orocos_name, fn, op.description, signature=_op_signature(op.python_name)))
    return result


@functools.cache
def _op_signature(python_name: str) -> Signature:
    from deployer.core.task_core import TaskCore

    fn = getattr(TaskCore, python_name)
    return read_signature(fn, f"operation {python_name!r}", skip_self=True)


__all__ = ["VOID", "Method", "Operation", "lifecycle_operations", "signature_text"]
