"""Events: a component publishes, any number of subscribers react.

``event.emit(*args)`` (or ``event(*args)``) may be called from any thread.  Each subscription is a
:class:`Handle`, made by :meth:`Event.setup` (not yet connected) or :meth:`Event.connect`:

* synchronous (no ``task``): the callback runs in the emitter's thread, during ``emit``;
* asynchronous (``task=`` a component or an engine): the arguments are stored in the handle and
  the callback runs in that engine's thread, in its :class:`EventProcessor` (slot EVENTS).  If the
  event fires again before the callback ran, the storage policy decides: ``OnlyFirst`` (the
  default, as in RTT 1.6) keeps the first arguments and drops the new ones, ``OnlyLast`` keeps the
  newest.  Emissions are dropped while that engine is not running.

A callback that raises is logged with the event's and the callback's names; the other subscribers
and the emitter carry on.  Subscriptions are copy-on-write tuples, so a callback may connect or
disconnect handles (its own included) while the event is being emitted.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from enum import IntEnum
from typing import TYPE_CHECKING, Any, ClassVar

from deployer.core.engine import EVENTS, ExecutionEngine
from deployer.core.logger import get_logger
from deployer.core.task_core import TaskCore
from deployer.errors import ConfigError
from deployer.interface.members import (
    VOID,
    Argument,
    Label,
    Member,
    Parameter,
    checked_caller,
    convert_arguments,
    signature_line,
    type_for,
)

if TYPE_CHECKING:
    from deployer.interface.task_context import TaskContext

_log = get_logger("EventProcessor")


class StoragePolicy(IntEnum):
    """What an asynchronous subscription keeps when the event fires again before it was handled."""

    OnlyFirst = 0
    OnlyLast = 1


OnlyFirst = StoragePolicy.OnlyFirst
OnlyLast = StoragePolicy.OnlyLast

Callback = Callable[..., object]


class Event(Member):
    """``Event(float, float, "Move the axis.", x="X position", y="Y position")``.

    Positional arguments are the argument types, optionally followed by the description.
    Keyword arguments name the arguments in order and describe them (``name`` and
    ``description`` are reserved); unnamed ones are called ``arg1``, ``arg2``...  Declared in a
    component class body, the attribute name is the event's name and every component gets its
    own copy.
    """

    kind: ClassVar[str] = "event"
    __slots__ = (
        "_arguments",
        "_emit_checked",
        "_fires",
        "_label",
        "_lock",
        "_parameters",
        "description",
        "name",
        "owner",
    )

    def __init__(
        self, *signature: object, name: str | None = None, description: str = "", **arg_docs: str
    ) -> None:
        items = list(signature)
        if items and isinstance(items[-1], str):
            if description:
                raise ConfigError("an Event's description is given twice (positionally and by keyword)")
            description = str(items.pop())
        label_text = name or "<event>"
        docs = list(arg_docs.items())
        if len(docs) > len(items):
            extra = ", ".join(n for n, _ in docs[len(items) :])
            raise ConfigError(
                f"event {label_text!r} describes {len(docs)} arguments but has {len(items)} types "
                f"(extra: {extra})",
                hint="list one type per argument, e.g. Event(float, 'description', x='X position')",
            )
        params = []
        arguments = []
        for i, annotation in enumerate(items):
            arg_name, doc = docs[i] if i < len(docs) else (f"arg{i + 1}", "")
            info = type_for(annotation, f"event {label_text!r}, argument {arg_name!r}")
            params.append(Parameter(arg_name, info))
            arguments.append(Argument(arg_name, info.name, doc))
        self._setup(name or "", description, tuple(arguments), tuple(params))

    def _setup(
        self, name: str, description: str, arguments: tuple[Argument, ...], parameters: tuple[Parameter, ...]
    ) -> None:
        """The state of an event with a resolved signature and no subscribers (new, or a clone)."""
        self.name = name
        self.description = description
        self._arguments = arguments
        self.owner: TaskContext | None = None
        self._parameters = parameters
        self._label = Label(name)
        self._fires: tuple[Callback, ...] = ()
        self._lock = threading.Lock()
        self._emit_checked = checked_caller(self._label, parameters, self._fire, self.signature_text())

    # -- introspection ---------------------------------------------------------------------
    @property
    def type_name(self) -> str:
        return VOID

    @property
    def arguments(self) -> tuple[Argument, ...]:
        return self._arguments

    @property
    def return_type(self) -> str:
        return VOID

    def signature_text(self) -> str:
        return signature_line(VOID, self.name, self._arguments)

    def ready(self) -> bool:
        return True

    def clone(self, name: str | None = None) -> Event:
        """A new event with this one's signature and no subscribers (what each component gets)."""
        twin = Event.__new__(Event)
        twin_name = name if name is not None else self.name
        twin._setup(twin_name, self.description, self._arguments, self._parameters)
        return twin

    # -- emitting ----------------------------------------------------------------------------
    def emit(self, *args: Any) -> None:
        """Fire the event: arguments are checked, then every connected handle is served."""
        self._emit_checked(*args)

    __call__ = emit

    def invoke(self, args: tuple[Any, ...] | list[Any] = ()) -> None:
        """The script/console path: converts every argument."""
        self._fire(*convert_arguments(self._label.text, self._parameters, args))

    def _fire(self, *args: Any) -> None:
        for fire in self._fires:
            try:
                fire(*args)
            except Exception:
                _log.exception(
                    "callback %r of event %s raised; the others are served", fire, self._label.text
                )

    # -- subscribing -------------------------------------------------------------------------
    def setup(
        self,
        callback: Callback,
        task: TaskCore | ExecutionEngine | None = None,
        policy: StoragePolicy = OnlyFirst,
    ) -> Handle:
        """A handle for ``callback``, not yet connected; ``task`` makes it asynchronous."""
        if not callable(callback):
            raise ConfigError(f"event {self._label.text}: the callback {callback!r} is not callable")
        if task is None:
            return Handle(self, callback, None, policy)
        engine = task.engine if isinstance(task, TaskCore) else task
        return Handle(self, callback, EventProcessor.of(engine), policy)

    def connect(
        self,
        callback: Callback,
        task: TaskCore | ExecutionEngine | None = None,
        policy: StoragePolicy = OnlyFirst,
    ) -> Handle:
        handle = self.setup(callback, task, policy)
        handle.connect()
        return handle

    def subscribers(self) -> int:
        return len(self._fires)

    def _add(self, fire: Callback) -> None:
        with self._lock:
            self._fires = (*self._fires, fire)

    def _remove(self, fire: Callback) -> None:
        with self._lock:  # only one occurrence: two handles may share a callback
            fires = list(self._fires)
            for i, f in enumerate(fires):
                if f is fire:
                    del fires[i]
                    break
            self._fires = tuple(fires)

    def _attach(self, owner: TaskContext) -> None:
        self.owner = owner
        self._label.set(f"{owner.name}.{self.name}")

    def __repr__(self) -> str:
        return f"<event {self._label.text}: {self.signature_text()}>"


class Handle:
    """One subscription to an event; ``connect()`` / ``disconnect()`` may be called repeatedly."""

    __slots__ = (
        "_connected",
        "_fire",
        "_lock",
        "_pending",
        "_processor",
        "callback",
        "dropped",
        "event",
        "policy",
    )

    def __init__(
        self,
        event: Event,
        callback: Callback,
        processor: EventProcessor | None,
        policy: StoragePolicy,
    ) -> None:
        self.event = event
        self.callback = callback
        self.policy = StoragePolicy(policy)
        #: asynchronous emissions not delivered (policy, or the engine was not running)
        self.dropped = 0
        self._processor = processor
        self._connected = False
        self._pending: tuple[Any, ...] | None = None
        self._lock = threading.Lock()
        self._fire: Callback = callback if processor is None else self._post

    @property
    def synchronous(self) -> bool:
        return self._processor is None

    def ready(self) -> bool:
        return True

    def connected(self) -> bool:
        return self._connected

    def connect(self) -> bool:
        if self._connected:
            return False
        self._connected = True
        self.event._add(self._fire)
        return True

    def disconnect(self) -> bool:
        if not self._connected:
            return False
        self._connected = False
        self.event._remove(self._fire)
        with self._lock:
            self._pending = None
        return True

    # -- asynchronous path --------------------------------------------------------------------
    def _post(self, *args: Any) -> None:
        processor = self._processor
        assert processor is not None
        if not processor.accepting:
            self.dropped += 1
            return
        with self._lock:
            if self._pending is not None:
                if self.policy is OnlyFirst:
                    self.dropped += 1
                else:
                    self._pending = args
                return
            self._pending = args
        processor._enqueue(self)

    def _deliver(self) -> None:
        with self._lock:
            args = self._pending
            self._pending = None
        if args is None or not self._connected:
            return
        try:
            self.callback(*args)
        except Exception:
            _log.exception(
                "asynchronous callback %r of event %s raised", self.callback, self.event._label.text
            )

    def _drop_pending(self) -> None:
        with self._lock:
            if self._pending is not None:
                self._pending = None
                self.dropped += 1

    def __repr__(self) -> str:
        mode = "sync" if self._processor is None else f"async {self.policy.name}"
        state = "connected" if self._connected else "disconnected"
        return f"<handle {self.callback!r} on {self.event._label.text} ({mode}, {state})>"


class EventProcessor:
    """Runs the asynchronous callbacks queued for one engine, at slot EVENTS."""

    slot = EVENTS

    def __init__(self, engine: ExecutionEngine) -> None:
        self.engine = engine
        self.accepting = False
        self._queue: deque[Handle] = deque()

    @classmethod
    def of(cls, engine: ExecutionEngine) -> EventProcessor:
        """The engine's event processor, added on first use (tasks sharing an engine share it)."""
        return engine.processor_of(cls, lambda: cls(engine))

    def _enqueue(self, handle: Handle) -> None:
        self._queue.append(handle)
        self.engine.wake()

    def step(self) -> None:
        queue = self._queue
        for _ in range(len(queue)):
            try:
                handle = queue.popleft()
            except IndexError:
                break
            handle._deliver()

    def on_engine_start(self) -> None:
        self._drop_all()  # a post racing with the last stop may have left one behind
        self.accepting = True

    def on_engine_stop(self) -> None:
        self.accepting = False
        self._drop_all()

    def _drop_all(self) -> None:
        queue = self._queue
        while queue:
            try:
                queue.popleft()._drop_pending()
            except IndexError:
                break
