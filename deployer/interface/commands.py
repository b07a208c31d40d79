"""Commands: asynchronous requests executed in the receiver's engine thread.

Sending a command creates a :class:`CommandDispatch`, the caller's view of that one request.  Its
status follows RTT 1.6's ``DispatchInterface`` order, so the queries are comparisons:

    NotReady < Ready < Sent < NotAccepted < Accepted < Executed < NotValid < Valid < Done

* ``Sent``: being handed to the receiver.  ``NotAccepted``: the receiver is not Active/Running, its
  engine is not running, or its queue (``queue_size``) is full; also given to queued requests
  discarded because the receiver's engine stopped.
* ``Accepted``: queued in the receiver's :class:`CommandProcessor` (engine slot COMMANDS).
* ``Executed``: the command function is running; it returns ``NotValid`` (False, or it raised:
  logged, never fatal) or ``Valid`` (True).
* ``Done``: the completion condition returned True.  Done is final.

The completion condition takes the command's arguments, only the first, or none.  It is evaluated
in the receiver's engine thread right after the command ran and again at every later step while
pending, and also on demand in the caller's thread by :meth:`CommandDispatch.done` (RTT 1.6
evaluates it there only), so a non-periodic receiver that stops stepping still completes.  It must
therefore only read state.

Waiting uses a per-dispatch lock released when the request reaches a final state (NotAccepted,
NotValid, Done): a lock hand-off is the cheapest cross-thread wake-up CPython has.  A ``notify``
callable given to :meth:`Command.send` is called at that moment too, in the thread that made it
final; pass ``engine.wake`` to have a non-periodic sender stepped when its command finishes.
"""

from __future__ import annotations

import threading
import time
import weakref
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from enum import IntEnum
from typing import TYPE_CHECKING, Any, ClassVar

from deployer.core.engine import COMMANDS, ExecutionEngine
from deployer.core.logger import get_logger
from deployer.core.states import TaskState
from deployer.errors import ConfigError
from deployer.interface.members import (
    Label,
    Signature,
    SignedMember,
    checked_caller,
    convert_arguments,
    read_signature,
)
from deployer.interface.methods import signature_text

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

_log = get_logger("CommandProcessor")

#: Default number of requests a receiver queues before refusing (RTT 1.6 used a small fixed queue).
DEFAULT_QUEUE_SIZE = 64

#: How often a waiter re-evaluates a pending completion condition itself, for receivers that
#: stopped stepping (seconds).
_CONDITION_POLL = 0.01


class CommandStatus(IntEnum):
    def __str__(self) -> str:  # the status name, as the TaskBrowser shows it, not the number
        return self.name

    NotReady = 0
    Ready = 1
    Sent = 2
    NotAccepted = 3
    Accepted = 4
    Executed = 5
    NotValid = 6
    Valid = 7
    Done = 8


_S = CommandStatus
_FINAL = (_S.NotAccepted, _S.NotValid, _S.Done)


class CommandDispatch:
    """One request: its status, and waiting for it.  Made by :meth:`Command.send`."""

    __slots__ = ("__weakref__", "_done_lock", "_notify", "args", "command", "error", "status")

    def __init__(self, command: Command, args: tuple[Any, ...], notify: Callable[[], object] | None) -> None:
        self.command = command
        self.args = args
        self.status = _S.Sent
        #: the exception the command function or condition raised, if any
        self.error: BaseException | None = None
        self._notify = notify
        self._done_lock = threading.Lock()
        self._done_lock.acquire()

    # -- RTT 1.6 queries --------------------------------------------------------------------
    def sent(self) -> bool:
        return self.status >= _S.Sent

    def accepted(self) -> bool:
        return self.status >= _S.Accepted

    def executed(self) -> bool:
        return self.status >= _S.Executed

    def valid(self) -> bool:
        return self.status >= _S.Valid

    def done(self) -> bool:
        """True once the completion condition held; evaluates it here if it is still pending."""
        status = self.status
        if status is _S.Valid:
            self._check_condition()
            status = self.status
        return status is _S.Done

    def finished(self) -> bool:
        """No further change will come: NotAccepted, NotValid or Done."""
        return self.status in _FINAL or self.done()

    def __bool__(self) -> bool:
        """Like RTT 1.6's ``bool result = mycom(args)``: was the command accepted?"""
        return self.status >= _S.Accepted

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the request is finished; True when Done.  False on timeout or failure.

        Do not wait from the receiver's own engine thread: nothing would execute the command.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        lock = self._done_lock
        while True:
            if self.status is _S.Valid:
                self._check_condition()
            if self.status in _FINAL:
                return self.status is _S.Done
            # A condition may come to hold without another receiver step; poll it from the moment
            # the command is Valid, which may happen while this thread sleeps (hence not only when
            # Valid now).  Without a condition, Valid is Done at once and the release wakes us.
            wait_for = -1.0 if self.command._condition is _always else _CONDITION_POLL  # -1: no timeout
            if deadline is not None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                wait_for = remaining if wait_for < 0 else min(wait_for, remaining)
            if lock.acquire(timeout=wait_for):
                lock.release()  # let any other waiter through too

    # -- receiver side ------------------------------------------------------------------------
    def _execute(self) -> None:
        command = self.command
        self.status = _S.Executed
        try:
            valid = bool(command._function(*self.args))
        except Exception as exc:
            self.error = exc
            command._log_failure("raised; the command is NotValid", exc)
            valid = False
        if not valid:
            self._finish(_S.NotValid)
            return
        self.status = _S.Valid
        self._check_condition()

    def _check_condition(self) -> bool:
        """Evaluate the completion condition; True if it held (the dispatch is then Done)."""
        try:
            held = bool(self.command._condition(self.args))
        except Exception as exc:
            if self.error is None:
                self.error = exc
                self.command._log_failure("completion condition raised; it counts as not done", exc)
            return False
        if held:
            self._finish(_S.Done)
        return held

    def _finish(self, status: CommandStatus) -> None:
        with _FINISH_LOCK:
            if self.status in _FINAL:
                return
            self.status = status
        self._done_lock.release()
        notify = self._notify
        if notify is not None:
            try:
                notify()
            except Exception:
                _log.exception("notify callback of command %s raised", self.command._label.text)

    def __repr__(self) -> str:
        return f"<dispatch of {self.command._label.text}{self.args!r}: {self.status.name}>"


_FINISH_LOCK = threading.Lock()


class CommandProcessor:
    """The queue of accepted requests of one engine; executes them at slot COMMANDS.

    All requests queued when a step begins are executed in that step (later ones wait for the
    next), then pending completion conditions are re-evaluated.
    """

    slot = COMMANDS

    def __init__(self, engine: ExecutionEngine, queue_size: int = DEFAULT_QUEUE_SIZE) -> None:
        if queue_size < 1:
            raise ConfigError(f"a command queue holds at least 1 request, not {queue_size}")
        self.engine = engine
        self.queue_size = queue_size
        self._queue: deque[CommandDispatch] = deque()
        self._pending: list[weakref.ref[CommandDispatch]] = []
        self._lock = threading.Lock()
        self._accepting = False
        #: requests refused because the queue was full (a figure for supervision)
        self.rejected = 0

    @classmethod
    def of(cls, engine: ExecutionEngine) -> CommandProcessor:
        """The engine's command processor, added on first use (tasks sharing an engine share it)."""
        return engine.processor_of(cls, lambda: cls(engine))

    def submit(self, dispatch: CommandDispatch) -> bool:
        """Queue ``dispatch`` (status Accepted) and wake the engine; False if refused (status unchanged)."""
        with self._lock:
            if not self._accepting or len(self._queue) >= self.queue_size:
                if self._accepting:
                    self.rejected += 1
                accepted = False
            else:
                dispatch.status = _S.Accepted  # before it is visible to the engine thread
                self._queue.append(dispatch)
                accepted = True
        if accepted:
            self.engine.wake()
        return accepted

    def queued(self) -> int:
        return len(self._queue)

    def step(self) -> None:
        pending = self._pending
        if pending:
            self._pending = [ref for ref in pending if _still_pending(ref)]
        queue = self._queue
        for _ in range(len(queue)):
            try:
                dispatch = queue.popleft()
            except IndexError:  # cleared by a concurrent stop
                break
            dispatch._execute()
            if dispatch.status is _S.Valid:
                self._pending.append(weakref.ref(dispatch))

    def on_engine_start(self) -> None:
        with self._lock:
            self._accepting = True

    def on_engine_stop(self) -> None:
        with self._lock:
            self._accepting = False
            discarded = list(self._queue)
            self._queue.clear()
        self._pending = []
        if discarded:
            _log.info("engine stopped: %d queued command(s) discarded", len(discarded))
        for dispatch in discarded:
            dispatch._finish(_S.NotAccepted)


def _still_pending(ref: weakref.ref[CommandDispatch]) -> bool:
    dispatch = ref()
    if dispatch is None or dispatch.status is not _S.Valid:
        return False
    return not dispatch._check_condition()


ConditionForm = Callable[[tuple[Any, ...]], bool]


def condition_adapter(
    condition: Callable[..., Any] | None, arity: int, what: str, n_params: int
) -> ConditionForm:
    """Adapt a condition taking all arguments, only the first, or none to ``f(args_tuple)``."""
    if condition is None:
        return _always
    cond = condition
    if n_params == 0:
        return lambda args: cond()  # type: ignore[no-any-return]
    if n_params == arity:
        return lambda args: cond(*args)  # type: ignore[no-any-return]
    if n_params == 1 and arity >= 1:
        return lambda args: cond(args[0])  # type: ignore[no-any-return]
    raise ConfigError(
        f"{what}: the completion condition takes {n_params} argument(s); the command takes {arity}",
        hint="a completion condition takes the command's arguments, only its first one, or none",
    )


def check_command_signature(signature: Signature, what: str) -> None:
    if signature.return_type is None or signature.return_type.name != "bool":
        raise ConfigError(
            f"{what} must return bool (True: valid, False: rejected), not {signature.return_name}",
            hint="annotate the command function with -> bool",
        )


def _always(args: tuple[Any, ...]) -> bool:
    return True


class Command(SignedMember):
    """``Command("gotoPosition", self.goto, self.reached, "Goto a position.", arg_docs={"p": "..."})``.

    Added to a component's ``commands()``, it runs in that component's engine.  Calling the
    member, or :meth:`send`, returns a :class:`CommandDispatch` at once.
    """

    kind: ClassVar[str] = "command"
    __slots__ = (
        "_arguments",
        "_condition",
        "_function",
        "_label",
        "_processor",
        "_send_checked",
        "_task",
        "description",
        "name",
        "signature",
    )

    def __init__(
        self,
        name: str,
        function: Callable[..., Any],
        condition: Callable[..., Any] | None = None,
        description: str = "",
        *,
        arg_docs: Mapping[str, str] | None = None,
        signature: Signature | None = None,
        condition_params: int | None = None,
    ) -> None:
        what = f"command {name!r}"
        sig = signature if signature is not None else read_signature(function, what, skip_self=False)
        check_command_signature(sig, what)
        if condition_params is None and condition is not None:
            condition_params = len(
                read_signature(condition, f"{what}, completion condition", skip_self=False).parameters
            )
        self.name = name
        self.description = description
        self.signature = sig
        self._function = function
        self._condition = condition_adapter(condition, len(sig.parameters), what, condition_params or 0)
        self._arguments = sig.arguments(dict(arg_docs or {}))
        self._label = Label(name)
        self._task: TaskContext | None = None
        self._processor: CommandProcessor | None = None
        self._send_checked = checked_caller(
            self._label, sig.parameters, self._dispatch_args, self.signature_text()
        )

    def signature_text(self) -> str:
        return signature_text(self.name, self.signature, self._arguments)

    def ready(self) -> bool:
        return self._processor is not None

    def send(self, *args: Any, notify: Callable[[], object] | None = None) -> CommandDispatch:
        """Queue the command in the receiver; arguments are checked here, in the caller's thread."""
        checked: tuple[Any, ...] = self._send_checked(*args)
        return self._submit(checked, notify)

    __call__ = send

    def invoke(
        self, args: Sequence[object] = (), notify: Callable[[], object] | None = None
    ) -> CommandDispatch:
        """The script/console path: converts every argument (an ``int`` for a ``double``...)."""
        return self._submit(
            tuple(convert_arguments(self._label.text, self.signature.parameters, args)), notify
        )

    def _dispatch_args(self, *args: Any) -> tuple[Any, ...]:
        return args

    def _submit(self, args: tuple[Any, ...], notify: Callable[[], object] | None) -> CommandDispatch:
        dispatch = CommandDispatch(self, args, notify)
        task = self._task
        processor = self._processor
        if task is None or processor is None:
            raise ConfigError(
                f"command {self.name!r} belongs to no component",
                hint="add it to a component with component.commands().add(command) before sending it",
            )
        if task._state < TaskState.Active or not processor.submit(dispatch):
            dispatch._finish(_S.NotAccepted)
        return dispatch

    def _attach(self, owner: TaskContext) -> None:
        self._task = owner
        self._processor = CommandProcessor.of(owner.engine)
        self._label.set(f"{owner.name}.{self.name}")

    def _log_failure(self, what: str, exc: BaseException) -> None:
        log = self._task.log if self._task is not None else _log
        log.error("command %s %s: %s: %s", self._label.text, what, type(exc).__name__, exc, exc_info=exc)

    def __repr__(self) -> str:
        return f"<command {self._label.text}: {self.signature_text()}>"
