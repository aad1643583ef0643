"""A primitive set's file: the JSON document of :class:`~primimit.primitives.PrimitiveSet`.

Writing (``to_dict``, ``to_json``) and strict reading (``from_dict``, ``load``); the
format is described in :mod:`primimit.primitives`. Reading checks every field: gradients
must be JSON numbers (``"0.5"`` or ``true`` is refused, naming its key path such as
``primitives[3].gradients[2][0]``, with the same :class:`~primimit._common.json_fields.Field`
check as a results file's embedded set), then :class:`Primitive` checks shape, finiteness
and unit length.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np

from .._common.arrays import FloatArray
from .._common.json_fields import Field, Malformed
from .._common.text import load_json
from ..errors import ParameterError, PrimitiveSetError, ShapeError

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "check_gradients",
    "from_dict",
    "load",
    "to_dict",
    "to_json",
]

FORMAT = "primimit-primitive-set"
"""The ``format`` field of a primitive-set file."""
FORMAT_VERSION = 1
"""The ``version`` field of the files this version writes and reads."""


# What the file format reads of a set and its descriptions. The classes are
# `primimit.primitives.Primitive` and `PrimitiveSet`, which build themselves through this
# module (their constructors are passed in), so it names them only by these shapes.
class _Description(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def arm(self) -> str: ...
    @property
    def gradients(self) -> FloatArray: ...


class _Set(Protocol):
    @property
    def n_dims(self) -> int: ...
    @property
    def provenance(self) -> Mapping[str, Any]: ...
    @property
    def primitives(self) -> Sequence[_Description]: ...


_D = TypeVar("_D", bound=_Description)
_S = TypeVar("_S")
Kinds = tuple[
    Callable[[str, str, str, FloatArray], _D], Callable[[tuple[_D, ...], dict[str, Any]], _S]
]


def to_dict(primitives: _Set) -> dict[str, Any]:
    """The JSON document of the file format (plain lists and scalars)."""
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "n_dims": primitives.n_dims,
        "provenance": dict(primitives.provenance),
        "primitives": [
            dict(name=p.name, kind=p.kind, arm=p.arm, gradients=p.gradients.tolist())
            for p in primitives.primitives
        ],
    }


def to_json(primitives: _Set) -> str:
    """The file's text: deterministic, one description per line."""
    doc = to_dict(primitives)
    items = doc.pop("primitives")
    head = json.dumps(doc, sort_keys=True, allow_nan=False)[:-1]
    body = ",\n".join(json.dumps(item, sort_keys=True, allow_nan=False) for item in items)
    return f'{head}, "primitives": [\n{body}\n]}}\n'


def check_gradients(doc: Field) -> None:
    """Refuse gradients that are not JSON numbers; `from_dict` checks the rest.

    ``np.array(..., dtype=float)`` would take ``"0.5"`` and ``true`` as numbers. ``doc``
    is the set's document: the file's root, or a results file's ``results.primitives``.

    Raises
    ------
    Malformed
        Naming the key path, e.g. ``primitives[3].gradients[2][0]``.
    """
    items = doc.get("primitives") if isinstance(doc.value, Mapping) else None
    for item in items.as_list() if items is not None and isinstance(items.value, list) else []:
        gradients = item.get("gradients") if isinstance(item.value, Mapping) else None
        if gradients is not None:
            gradients.as_array(2)


def from_dict(doc: Any, kinds: Kinds[_D, _S], *, source: str = "<dict>") -> _S:
    """Validate and build a set from the JSON document of the file format.

    ``kinds`` are the description and set classes to build with.
    """
    primitive, primitive_set = kinds

    def fail(what: str) -> PrimitiveSetError:
        return PrimitiveSetError(f"{what}: {source}")

    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise fail(f'expected "format": "{FORMAT}"')
    if type(doc.get("version")) is not int or doc.get("version") != FORMAT_VERSION:  # not true
        raise fail(f"expected version {FORMAT_VERSION}, got {doc.get('version')!r}")
    items = doc.get("primitives")
    if not isinstance(items, list) or not items:
        raise fail('expected a non-empty "primitives" list')
    n_dims = doc.get("n_dims")
    if type(n_dims) is not int or n_dims not in (2, 3):
        raise fail(f'expected "n_dims" 2 or 3, got {n_dims!r}')
    provenance = doc.get("provenance", {})
    if not isinstance(provenance, dict):
        raise fail('expected "provenance" to be an object')
    try:
        check_gradients(Field(doc, ""))
    except Malformed as exc:
        raise fail(str(exc)) from None
    primitives = []
    for number, item in enumerate(items):
        where = f"primitive {number}"
        if not isinstance(item, dict):
            raise fail(f"{where}: expected an object")
        try:
            gradients = np.array(item["gradients"], dtype=np.float64)
            p = primitive(item["name"], item["kind"], item["arm"], gradients)
        except KeyError as exc:
            raise fail(f"{where}: missing field {exc}") from None
        except (ParameterError, ShapeError) as exc:
            raise fail(f"{where}: {exc}") from None
        except (ValueError, TypeError):
            raise fail(f"{where}: gradients: expected rows of {n_dims} numbers") from None
        if p.gradients.shape[1] != n_dims:
            raise fail(f"{where}: expected n_dims {n_dims!r}, got {p.gradients.shape[1]}")
        primitives.append(p)
    try:
        return primitive_set(tuple(primitives), provenance)
    except (ParameterError, ShapeError) as exc:
        raise fail(str(exc)) from None


def load(path: str | os.PathLike[str], kinds: Kinds[_D, _S]) -> _S:
    """Read a set file written by ``PrimitiveSet.save``, validating every field."""
    return from_dict(load_json(Path(path)), kinds, source=os.fspath(path))
