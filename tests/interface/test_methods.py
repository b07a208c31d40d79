"""Methods: called in the caller's thread, with checked arguments and clear errors."""

from __future__ import annotations

import threading

import pytest

from deployer.errors import ConfigError, TypeMismatchError
from deployer.interface import Method, TaskContext, method
from deployer.interface.members import Argument
from deployer.interface.types import Short


class Calculator(TaskContext):
    @method("Change a parameter, return the old value.", value="The new value for the parameter.")
    def change_parameter(self, value: float) -> float:
        old, self.p = getattr(self, "p", 0.0), value
        return old

    @method("Read out the name of the system.")
    def get_name(self) -> str:
        return self.name

    @method("Concatenate.")
    def join(self, a: str, b: str, times: int) -> str:
        return (a + b) * times

    @method("Reset the system.")
    def reset(self) -> None:
        self.p = 0.0

    @method("Which thread runs me?")
    def thread(self) -> str:
        return threading.current_thread().name


def test_a_method_runs_synchronously_in_the_callers_thread():
    c = Calculator("calc")
    m = c.methods().get("thread")
    assert m() == threading.current_thread().name
    assert c.methods().get("get_name")() == "calc"
    assert c.methods().get("change_parameter")(1.0) == 0.0
    assert c.methods().get("change_parameter")(2) == 1.0  # an int is converted for a double


def test_signature_and_descriptions_are_introspectable():
    c = Calculator("calc")
    m = c.methods().get("change_parameter")
    assert m.kind == "method"
    assert m.description == "Change a parameter, return the old value."
    assert m.arguments == (Argument("value", "double", "The new value for the parameter."),)
    assert m.return_type == "double"
    assert m.signature_text() == "double change_parameter( double value )"
    assert c.methods().get("reset").return_type == "void"
    assert c.methods().get("join").signature_text() == "string join( string a, string b, int times )"


@pytest.mark.parametrize(
    ("args", "error", "message"),
    [
        ((), TypeError, r"calc\.join\(\) missing 3 required positional arguments"),
        (("a", "b", 1, 2), TypeError, r"calc\.join\(\) takes 3 positional arguments but 4 were given"),
        (
            (1, "b", 2),
            TypeMismatchError,
            "calc.join: argument 'a': expected a value of type string, got int 1",
        ),
        (("a", "b", 1.5), TypeMismatchError, "calc.join: argument 'times': expected a value of type int"),
    ],
)
def test_wrong_arity_or_types_name_the_method(args, error, message):
    c = Calculator("calc")
    with pytest.raises(error, match=message):
        c.methods().get("join")(*args)


def test_type_errors_show_the_expected_signature():
    c = Calculator("calc")
    with pytest.raises(TypeMismatchError) as err:
        c.methods().get("join")(1, "b", 2)
    assert "the signature is string join( string a, string b, int times )" in str(err.value)


def test_invoke_is_the_script_path_and_checks_the_count():
    c = Calculator("calc")
    m = c.methods().get("join")
    assert m.invoke(["a", "b", 2]) == "abab"
    with pytest.raises(TypeMismatchError, match=r"takes 3 arguments, got 1"):
        m.invoke(["a"])


def test_component_code_calls_its_own_functions_directly():
    c = Calculator("calc")
    assert c.get_name() == "calc"  # the decorator left the function as it was
    assert type(c).get_name.__name__ == "get_name"


def test_dynamic_method_from_a_bound_function():
    c = TaskContext("c")
    values: list[float] = []

    def record(x: float, label: str) -> None:
        values.append(x)

    m = c.methods().add(Method("record", record, "Record a value.", arg_docs={"x": "The value."}))
    m(1, "a")
    assert values == [1.0]
    assert m.arguments[0] == Argument("x", "double", "The value.")


def test_annotations_are_required():
    def untyped(x):  # type: ignore[no-untyped-def]
        return x

    with pytest.raises(ConfigError, match="parameter 'x' has no type annotation"):
        Method("untyped", untyped)

    def unknown(x: complex) -> None: ...

    with pytest.raises(ConfigError, match="method 'unknown', parameter 'x'"):
        Method("unknown", unknown)


def test_an_override_without_decorator_stays_a_method():
    class Named(Calculator):
        def get_name(self) -> str:
            return "overridden"

    n = Named("n")
    assert n.methods().get("get_name")() == "overridden"
    assert n.methods().get("get_name").description == "Read out the name of the system."


class Ranged(TaskContext):
    @method("Take a short and a double.")
    def take(self, s: Short, x: float) -> float:
        return s + x


def test_the_python_fast_path_still_checks_ranges_and_converts():
    call = Ranged("r").methods().get("take").call
    assert call(3, 0.5) == 3.5
    result = call(3, 2)  # an int for a double goes through the converting path
    assert result == 5.0 and type(result) is float
    with pytest.raises(TypeMismatchError, match=r"r\.take: argument 's': 40000 is out of range for short"):
        call(40000, 0.5)
    with pytest.raises(TypeMismatchError, match=r"r\.take: argument 's': expected a value of type short"):
        call(True, 0.5)  # a bool is not an integer here
    with pytest.raises(TypeMismatchError, match=r"argument 'x': expected a value of type double, got str"):
        call(1, "0.5")
