"""Safe expressions: what they compute, what they refuse, and what they check at load."""

from __future__ import annotations

import pytest
from pydantic import BaseModel

from planexec.errors import PlanError
from planexec.plan.expressions import ExpressionSyntaxError, compile_expression, embedded
from planexec.world import Pose, WorldModel, WorldState


class Err(BaseModel):
    max_abs: float
    dx: float = 0.0


class Nested(BaseModel):
    err: Err
    errs: list[Err] = []


SCOPE = {"err": Err, "threshold": None, "n": None, "world": WorldState, "attempt": None,
         "res": Nested}


@pytest.mark.parametrize(("text", "expected"), [
    ("err.max_abs < threshold", True),
    ("abs(err.dx) * 2 + 1", 1.5),
    ("max(err.max_abs, threshold, 0.5)", 0.5),
    ("min(1, 2) == 1 and not (n > 3)", True),
    ("len([1, 2, 3]) - n // 2", 2),
    ("n % 2 == 1 or attempt >= 5", True),
    ("'big' if err.max_abs > threshold else 'small'", "small"),
    ("res.err.dx + res.errs[0].max_abs", 0.25),
    ("n ** 2", 9),
], ids=lambda v: str(v))
def test_expressions_compute(text: str, expected: object) -> None:
    expr = compile_expression(text, SCOPE)
    names = {"err": Err(max_abs=0.001, dx=-0.25), "threshold": 0.00254, "n": 3, "attempt": 1,
             "res": Nested(err=Err(max_abs=0, dx=0.25), errs=[Err(max_abs=0.0)])}
    assert expr.evaluate(names) == expected


@pytest.mark.parametrize(("text", "fragment"), [
    ("lambda: 1", "lambdas are not allowed"),
    ("[x for x in range(3)]", "comprehensions are not allowed"),
    ("err.__class__", "attribute '__class__' is not allowed"),
    ("err._private", "attribute '_private' is not allowed"),
    ("'a'.upper()", "only abs, max, min and len may be called"),
    ("open('/etc/passwd')", "only abs, max, min and len may be called"),
    ("f'{n}'", "f-strings are not allowed"),
    ("(y := 3)", "assignments are not allowed"),
    ("max(*[1, 2])", "* arguments are not allowed"),
    ("abs(x=1)", "keyword arguments are not allowed"),
    ("n +", "invalid expression"),
    ("", "non-empty"),
], ids=lambda v: str(v)[:20])
def test_unsafe_or_malformed_expressions_are_refused(text: str, fragment: str) -> None:
    with pytest.raises(ExpressionSyntaxError, match=fragment.replace("*", r"\*")
                       .replace("(", r"\(").replace(")", r"\)")):
        compile_expression(text, SCOPE)


def test_undefined_name_suggests_the_close_one() -> None:
    with pytest.raises(ExpressionSyntaxError) as info:
        compile_expression("err.max_abs < treshold", SCOPE)
    assert "undefined name 'treshold' (did you mean 'threshold'?)" in str(info.value)
    assert info.value.column == 15
    assert info.value.name == "treshold"


@pytest.mark.parametrize(("text", "fragment"), [
    ("err.maxabs", "Err has no attribute 'maxabs'"),
    ("res.err.dy", "Err has no attribute 'dy'"),
    ("res.errs[0].mx", "Err has no attribute 'mx'"),
    ("world.hold", "WorldState has no attribute 'hold'"),
    ("world.objects['A'].stabel", "ObjectState has no attribute 'stabel'"),
    ("world.objects['A'].ctc.q", "Pose has no attribute 'q'"),
    ("world.squares['5,5'].knwon", "SquareCorrection has no attribute 'knwon'"),
])
def test_attribute_names_are_checked_against_the_models(text: str, fragment: str) -> None:
    with pytest.raises(ExpressionSyntaxError, match=fragment):
        compile_expression(text, SCOPE)


def test_world_facts_are_readable_in_expressions() -> None:
    wm = WorldModel.from_objects([{"name": "A", "size": 0.03}])
    with wm.transaction("s", "after_success"):
        wm.set_ctc("A", Pose(x=0.1, y=-0.2))
        wm.set_square_correction(5, 5, 1.5, -2.0)
    expr = compile_expression(
        "world.objects['A'].ctc.x > 0 and world.objects['A'].ctc_status == 'fresh' "
        "and world.squares['5,5'].known and world.held is None and len(world.objects) == 1",
        SCOPE)
    assert expr.evaluate({"world": wm.facts()}) is True


def test_run_time_failure_is_a_plan_error_naming_the_expression() -> None:
    expr = compile_expression("err.max_abs / n", SCOPE, where="p.yaml:3:9")
    with pytest.raises(PlanError, match=r"p.yaml:3:9: evaluating 'err.max_abs / n' failed: "
                       "ZeroDivisionError"):
        expr.evaluate({"err": Err(max_abs=1.0), "n": 0})


def test_names_lists_what_the_expression_reads() -> None:
    expr = compile_expression("abs(err.dx) < threshold or attempt > 2", SCOPE)
    assert expr.names == {"err", "threshold", "attempt"}


@pytest.mark.parametrize(("value", "inner"), [
    ("${cube}", "cube"), (" ${ a + 1 } ", " a + 1 "), ("cube", None), ("$cube", None),
    ("${a} and ${b}x", None), (3, None),
])
def test_embedded_expression_is_the_whole_string(value: object, inner: str | None) -> None:
    assert embedded(value) == inner
