"""Strict reading of untrusted JSON documents, value by value, by key path.

A :class:`Field` is one value of a document and the key path that leads to it
(``results.tests[2].streams.left.n_frames``, ``primitives[3].gradients[2][0]``). It checks
the JSON type before converting (no ``str()`` or ``float()`` of whatever is there: ``"0.5"``
or ``true`` where a number belongs is refused), and a wrong value raises :class:`Malformed`,
which the public loaders turn into ``TrackingFormatError`` naming the key path and the
file. Used by the results files (:mod:`primimit.evaluation._results_json`) and the primitive-set
files (:mod:`primimit.primitives._files`); it imports nothing else of the package but its
errors, so both can use it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from typing import Any, TypeVar

import numpy as np

from ..errors import TrackingFormatError
from .arrays import FloatArray, IntArray

__all__ = [
    "Field",
    "Malformed",
    "finite_or_none",
    "read",
]

T = TypeVar("T")


class Malformed(Exception):
    """A value of a results document has the wrong type; ``str()`` names its key path."""


def _describe(value: Any) -> str:
    if isinstance(value, Mapping):
        return "an object"
    if isinstance(value, list):
        return "a list"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _is_number(value: Any) -> bool:
    return type(value) is int or type(value) is float


class Field:
    """One value of a JSON document and the key path that leads to it."""

    __slots__ = ("path", "value")

    def __init__(self, value: Any, path: str) -> None:
        self.value = value
        self.path = path

    def fail(self, expected: str) -> Malformed:
        """The error for this value: ``<path>: expected <expected>, got <value>``."""
        return Malformed(f"{self.path}: expected {expected}, got {_describe(self.value)}")

    def _child(self, key: str) -> str:
        if key.isidentifier():
            return f"{self.path}.{key}" if self.path else key  # a document's root: no path
        return f"{self.path}[{key!r}]"

    def as_object(self) -> Mapping[str, Any]:
        """The value as a JSON object."""
        if not isinstance(self.value, Mapping):
            raise self.fail("an object")
        return self.value

    def __getitem__(self, key: str) -> Field:
        doc = self.as_object()
        if key not in doc:
            raise Malformed(f"{self._child(key)}: expected a value, got none (missing key)")
        return Field(doc[key], self._child(key))

    def get(self, key: str) -> Field | None:
        """The field at ``key``, or None when it is missing (a key older files lack)."""
        doc = self.as_object()
        return Field(doc[key], self._child(key)) if key in doc else None

    def optional(self, key: str) -> Field | None:
        """The field at ``key``, or None when it is missing or null."""
        field = self.get(key)
        return None if field is None or field.value is None else field

    def nullable(self, key: str) -> Field | None:
        """The field at ``key``, which must be there, or None when it is null."""
        field = self[key]
        return None if field.value is None else field

    def items(self) -> Iterator[tuple[str, Field]]:
        """The members of a JSON object."""
        for key, value in self.as_object().items():
            yield str(key), Field(value, self._child(str(key)))

    def mapping(self, read: Callable[[Field], T]) -> dict[str, T]:
        """A JSON object whose members are each read by ``read``."""
        return {key: read(value) for key, value in self.items()}

    def as_list(self) -> list[Field]:
        """The items of a JSON list."""
        if not isinstance(self.value, list):
            raise self.fail("a list")
        return [Field(v, f"{self.path}[{i}]") for i, v in enumerate(self.value)]

    def each(self, read: Callable[[Field], T]) -> tuple[T, ...]:
        """A JSON list whose items are each read by ``read``."""
        return tuple(read(item) for item in self.as_list())

    def as_str(self) -> str:
        """A string."""
        if not isinstance(self.value, str):
            raise self.fail("a string")
        return self.value

    def as_bool(self) -> bool:
        """``true`` or ``false``."""
        if not isinstance(self.value, bool):
            raise self.fail("true or false")
        return self.value

    def as_int(self, *, minimum: int | None = 0) -> int:
        """An integer (not a boolean), at least ``minimum`` unless that is None."""
        value = self.value
        if type(value) is not int or (minimum is not None and value < minimum):
            raise self.fail("an integer" + (f" >= {minimum}" if minimum is not None else ""))
        return value

    def as_float(self, *, nan: bool = True, minimum: float | None = None) -> float:
        """A number; ``null`` and ``NaN`` read as NaN when ``nan``, infinities never."""
        value = self.value
        if value is None and nan:
            return float("nan")
        ok = _is_number(value) and not math.isinf(value)
        if ok and math.isnan(value):
            ok = nan
        if ok and minimum is not None and not math.isnan(value):
            ok = value >= minimum
        if not ok:
            bound = f" >= {minimum:g}" if minimum is not None else ""
            raise self.fail(
                f"a finite number{bound} or null" if nan else f"a finite number{bound}"
            )
        return float(value)

    def as_array(self, ndim: int) -> FloatArray:
        """A rectangular nested list of numbers or nulls (NaN), ``ndim`` deep.

        An empty list reads as an empty array of any ``ndim``.
        """
        if isinstance(self.value, list) and not self.value:
            return np.zeros(0)
        shape: list[int] = []
        _check_numbers(self.value, self.path, ndim, shape, 0)
        array = np.array(self.value, dtype=np.float64)
        if np.isinf(array).any():
            raise Malformed(f"{self.path}: expected finite numbers or null, got infinity")
        return array

    def as_int_array(self) -> IntArray:
        """A flat list of integers."""
        values = self.as_list()
        for item in values:
            # An int64 array holds less than 2**63; past it NumPy raised OverflowError.
            if not -(2**63) <= item.as_int(minimum=None) < 2**63:
                raise item.fail("an integer of at most 63 bits")
        return np.array([item.value for item in values], dtype=np.int64)


def _check_numbers(value: Any, path: str, ndim: int, shape: list[int], depth: int) -> None:
    if not isinstance(value, list):
        raise Malformed(
            f"{path}: expected a list ({ndim - depth} levels deep), got {_describe(value)}"
        )
    if len(shape) == depth:
        shape.append(len(value))
    elif shape[depth] != len(value):
        raise Malformed(
            f"{path}: expected {shape[depth]} items as in the first row, got {len(value)}"
        )
    if depth == ndim - 1:
        if all(type(v) is float or type(v) is int or v is None for v in value):
            return
        for i, v in enumerate(value):
            if not (_is_number(v) or v is None):
                raise Malformed(f"{path}[{i}]: expected a number or null, got {_describe(v)}")
    for i, row in enumerate(value):
        _check_numbers(row, f"{path}[{i}]", ndim, shape, depth + 1)


def read(read_field: Callable[[Field], T], doc: Any, path: str) -> T:
    """Read ``doc`` with ``read_field``, turning `Malformed` into `TrackingFormatError`."""
    try:
        return read_field(Field(doc, path))
    except Malformed as exc:
        raise TrackingFormatError(str(exc)) from None


def finite_or_none(doc: Any) -> Any:
    """``doc`` with every non-finite float, at any depth of dicts and lists, as None."""
    if isinstance(doc, float):
        return doc if np.isfinite(doc) else None
    if isinstance(doc, dict):
        return {k: finite_or_none(v) for k, v in doc.items()}
    if isinstance(doc, list | tuple):
        return [finite_or_none(v) for v in doc]
    return doc
