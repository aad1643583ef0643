"""Docs are tests: the doctests of every module of the installed package."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import primimit

MODULES = sorted(
    name
    for _, name, _ in pkgutil.walk_packages(primimit.__path__, "primimit.")
    if not name.endswith("__main__")
)


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name: str) -> None:
    try:
        module = importlib.import_module(name)
    except ImportError as exc:  # an optional extra (matplotlib, mediapipe) is missing
        pytest.skip(f"{name}: {exc}")
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"
