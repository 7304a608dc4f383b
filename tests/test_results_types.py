"""One run's results are assembled by name, from typed stages, with the types they declare.

Independent facts used: the source of berkeley/reproduce.py read with :mod:`ast` (how
``Results`` is built), and the annotations of the functions that make each part
(:func:`typing.get_type_hints`), against the annotations of the results' fields.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import typing

from berkeley import reaching, reproduce
from berkeley.qlearning import Evaluation
from berkeley.results import Analysis, Behaviour, Results

STAGES = (Analysis, Behaviour)


def _calls(name: str) -> list[ast.Call]:
    tree = ast.parse(inspect.getsource(reproduce))
    return [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == name
    ]


def test_results_and_stages_are_built_by_name_only() -> None:
    for name in ("Results", "Analysis", "Behaviour"):
        calls = _calls(name)
        assert calls, name
        for call in calls:
            assert not call.args, f"{name}(...) takes arguments by position"
            assert all(k.arg is not None for k in call.keywords), f"{name}(**...) splats"
    (build,) = _calls("Results")
    fields = {f.name for f in dataclasses.fields(Results)}
    assert {k.arg for k in build.keywords} == fields


def test_each_stage_field_is_a_results_field_of_the_same_type() -> None:
    results = typing.get_type_hints(Results)
    for stage in STAGES:
        for name, kind in typing.get_type_hints(stage).items():
            assert results[name] == kind, (stage.__name__, name)


def test_the_random_run_is_declared_what_random_baseline_returns() -> None:
    returned = typing.get_type_hints(reaching.random_baseline)["return"]
    assert returned is Evaluation
    assert typing.get_type_hints(Results)["random_run"] is Evaluation
    assert typing.get_type_hints(Behaviour)["random_run"] is Evaluation
