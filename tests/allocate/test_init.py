"""The package's names load on first use (linerr/allocate/__init__.py)."""

from __future__ import annotations

import importlib

import pytest

import linerr.allocate as allocate


def test_every_public_name_resolves_to_its_module_object() -> None:
    for name in allocate.__all__:
        value = getattr(allocate, name)
        if name in allocate._LAZY:
            module = importlib.import_module(allocate._LAZY[name])
            assert value is getattr(module, name)
    assert set(allocate.__all__) - {"allocate"} <= set(allocate._LAZY)  # and Limit
    assert set(allocate.__all__) <= set(dir(allocate))


def test_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="has no attribute 'AllocationProblme'"):
        _ = allocate.AllocationProblme
