"""The public names of ``berkeley`` resolve, lazily, to what they say."""

from __future__ import annotations

import importlib

import pytest

import berkeley


@pytest.mark.parametrize("name", berkeley.__all__)
def test_every_public_name_resolves(name: str) -> None:
    assert getattr(berkeley, name) is not None


def test_chimerge_is_callable_even_after_its_module_is_imported() -> None:
    importlib.import_module("berkeley.chimerge")
    result = berkeley.chimerge([1.0, 2.0, 3.0, 4.0], [1, 1, 2, 2], threshold=0.5)
    assert list(result.bounds) == [1.0, 3.0]


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'chimerg'"):
        berkeley.chimerg  # noqa: B018
