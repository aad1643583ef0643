"""Primitive sets: the paper's perceptual descriptions ``P_i`` (Sec. 5.3, Eq. 4).

A :class:`PrimitiveSet` is data: N descriptions, each a name, a kind (``"line"``,
``"circle"``, ``"arc"``, ``"idle"`` or any other label), an arm (``"left"``, ``"right"`` or
``"any"``) and a ``(l_i, n_dims)`` array of unit gradients, plus where they came from.

File format (``.json``, version 1)::

    {
      "format": "primimit-primitive-set",
      "version": 1,
      "n_dims": 2,
      "provenance": {"source": "...", ...},          # free-form, JSON scalars
      "primitives": [
        {"name": "left_up", "kind": "line", "arm": "left",
         "gradients": [[0.0, -1.0], [0.6, -0.8], ...]},     # l_i unit (or zero) rows
        ...
      ]
    }

Floats are written with Python's shortest round-trip ``repr``, so a save/load cycle is
exact and the same set always gives the same bytes. Reading is strict (a file is untrusted
input): a gradient must be a JSON number, not ``"0.5"`` or ``true``, and a wrong value is
named by its key path, ``primitives[3].gradients[2][0]``, as in a results file. Reading and
writing live in :mod:`primimit.primitives._files`.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from .._common import limits as _limits
from .._common.arrays import ArrayLike, FloatArray
from .._common.fileio import write_atomic
from .._common.validate import (
    as_float_array,
    as_trajectory,
    check_choice,
    first_nonfinite_frame,
    shown,
)
from ..errors import ParameterError, ShapeError
from ..primitives.encoding import encode
from . import _files as _primitive_files
from ._files import FORMAT, FORMAT_VERSION
from ._segment_table import SegmentRow
from ._segment_table import read_segment_rows as _read_table

__all__ = ["ARMS", "FORMAT", "FORMAT_VERSION", "Primitive", "PrimitiveSet", "SegmentRow"]

ARMS = ("left", "right", "any")
"""Arms a description can belong to; ``"any"`` competes for both end-points."""

_DEFAULT_RESOURCE = "default_primitives.json"

Scalar = str | int | float | bool | None
_T = TypeVar("_T")
_CACHE_SIZE = 16
"""The most native forms (banks, decoder models) a set keeps; past it the cache starts again."""


class _Cache(dict[Hashable, Any]):
    """A set's native forms by key; it pickles and copies empty (the forms are rebuilt)."""

    def __reduce__(self) -> tuple[type[_Cache], tuple[()]]:
        return (_Cache, ())


@dataclass(frozen=True, slots=True)
class Primitive:
    """One description: a name, a kind, an arm and its ``(l, n_dims)`` unit gradients.

    Each row of ``gradients`` has unit length (within 1e-6) or is zero ("no motion", as
    `primimit.encode` gives for a still step; a description of zero rows only holds still,
    an idle description). The response (Eq. 5) and the reconstructions rest on it: a
    description of steps of length 5, or 1e308, used to load and make reconstruction
    return NaN.

    Raises
    ------
    ParameterError
        An empty name or kind, an unknown arm, non-finite gradients, or a row that is
        neither unit nor zero.
    ShapeError
        Gradients not of shape ``(l, n_dims)`` with ``l >= 1`` and ``n_dims`` 2 or 3.
    """

    name: str
    kind: str
    arm: str
    gradients: FloatArray

    def __post_init__(self) -> None:
        where = f"primitive {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"name: expected a non-empty string, got {self.name!r}")
        if not isinstance(self.kind, str) or not self.kind:
            raise ParameterError(f"{where}: kind: expected a non-empty string, got {self.kind!r}")
        check_choice(self.arm, f"{where}: arm", ARMS)
        gradients = as_float_array(self.gradients, f"{where}: gradients")
        if gradients.ndim != 2 or gradients.shape[0] < 1 or gradients.shape[1] not in (2, 3):
            raise ShapeError(
                f"{where}: gradients: expected shape (l, n_dims) with l >= 1 and n_dims 2 or 3,"
                f" got shape {gradients.shape}"
            )
        bad = first_nonfinite_frame(gradients)
        if bad is not None:
            raise ParameterError(
                f"{where}: gradients: expected finite values, got {gradients[bad].tolist()}"
                f" at row {bad}"
            )
        _check_unit_rows(gradients, where)
        gradients.setflags(write=False)
        object.__setattr__(self, "gradients", gradients)

    @property
    def length(self) -> int:
        """Number of gradients ``l``."""
        return int(self.gradients.shape[0])

    def path(self) -> FloatArray:
        """The description unravelled to ``l + 1`` positions from the origin (unit steps)."""
        return np.vstack([np.zeros((1, self.gradients.shape[1])), np.cumsum(self.gradients, 0)])


def _check_geometric_size(
    n_dims: int,
    line_frames: Sequence[int],
    circle_frames: Sequence[int],
    arc_frames: Sequence[int],
    n_degrees: int,
) -> None:
    """Refuse durations whose paths together pass `primimit._common.limits.VALUES` values."""
    from ._geometric import _DIRECTIONS, _STARTS

    # Per duration: a line per direction, a circle per sense, an arc per start, sense and
    # sweep; each (frames + 1) points of 2 values, or in 3D drawn in 3 planes of 3 values.
    points = (
        len(_DIRECTIONS) * sum(int(f) + 1 for f in line_frames)
        + 2 * sum(int(f) + 1 for f in circle_frames)
        + 2 * len(_STARTS) * n_degrees * sum(int(f) + 1 for f in arc_frames)
    )
    values = points * (2 if n_dims == 2 else 9)
    if values > _limits.VALUES:
        raise ParameterError(
            _limits.too_large(
                "line_frames, circle_frames, arc_frames: the shapes' paths", values, _limits.VALUES
            )
        )


def _check_unit_rows(gradients: FloatArray, where: str) -> None:
    # A component past 2 cannot be in a unit row; checking it first keeps the norms below
    # from overflowing (1e308 squared).
    large = np.flatnonzero(np.abs(gradients).max(axis=1) > 2.0)
    norms = np.linalg.norm(gradients, axis=1) if not large.size else None
    off = large if norms is None else np.flatnonzero((norms != 0.0) & (abs(norms - 1.0) > 1e-6))
    if off.size:
        row = int(off[0])
        raise ParameterError(
            f"{where}: gradients: expected rows of unit length or zero, got "
            f"{gradients[row].tolist()} at row {row}"
        )


@dataclass(frozen=True, slots=True, eq=False)
class PrimitiveSet:
    """An ordered set of descriptions; index ``i`` is the paper's ``P_i``.

    Parameters
    ----------
    primitives : sequence of Primitive
        At least one; all of the same ``n_dims``; names unique.
    provenance : mapping of str to JSON scalars, optional
        Where the set came from (source, seed, version, ...); saved with it.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet
    >>> ps = PrimitiveSet.from_arrays([np.tile([0.0, -1.0], (5, 1))], names=["up"],
    ...                               kinds=["line"])
    >>> len(ps), ps.names, ps.lengths
    (1, ('up',), (5,))
    """

    primitives: tuple[Primitive, ...]
    provenance: Mapping[str, Scalar] = field(default_factory=dict)
    _native: _Cache = field(default_factory=_Cache, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        items = tuple(self.primitives)
        if not items:
            raise ShapeError("primitives: expected at least one description, got an empty set")
        for item in items:
            if not isinstance(item, Primitive):
                raise ParameterError(f"primitives: expected Primitive items, got {type(item)}")
        dims = {p.gradients.shape[1] for p in items}
        if len(dims) != 1:
            raise ShapeError(f"primitives: expected one n_dims for all descriptions, got {dims}")
        seen: set[str] = set()
        for p in items:
            if p.name in seen:
                raise ParameterError(f"primitives: expected unique names, got {p.name!r} twice")
            seen.add(p.name)
        provenance = dict(self.provenance)
        for key, value in provenance.items():
            # JSON has no NaN or infinity: `save` wrote a bare NaN, a file no parser reads.
            scalar = isinstance(value, str | int | bool | None) or (
                isinstance(value, float) and math.isfinite(value)
            )
            if not isinstance(key, str) or not scalar:
                raise ParameterError(
                    "provenance: expected str keys and JSON scalar values (finite numbers), "
                    f"got {shown(key)}: {shown(value)}"
                )
        object.__setattr__(self, "primitives", items)
        object.__setattr__(self, "provenance", provenance)

    # -- container protocol -------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.primitives)

    def __iter__(self) -> Iterator[Primitive]:
        return iter(self.primitives)

    def __getitem__(self, key: int | str) -> Primitive:
        """Description by index or by name."""
        if isinstance(key, str):
            for p in self.primitives:
                if p.name == key:
                    return p
            raise KeyError(key)
        return self.primitives[key]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PrimitiveSet):
            return NotImplemented
        return (
            self.provenance == other.provenance
            and len(self) == len(other)
            and all(
                a.name == b.name
                and a.kind == b.kind
                and a.arm == b.arm
                and np.array_equal(a.gradients, b.gradients)
                for a, b in zip(self.primitives, other.primitives, strict=True)
            )
        )

    __hash__ = None  # type: ignore[assignment]  # mutable-looking arrays: not hashable

    def __repr__(self) -> str:
        kinds = ", ".join(f"{k}: {self.kinds.count(k)}" for k in dict.fromkeys(self.kinds))
        return f"PrimitiveSet({len(self)} descriptions, n_dims={self.n_dims}, {kinds})"

    # -- views --------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Description names, in index order."""
        return tuple(p.name for p in self.primitives)

    @property
    def kinds(self) -> tuple[str, ...]:
        """Description kinds, in index order."""
        return tuple(p.kind for p in self.primitives)

    @property
    def arms(self) -> tuple[str, ...]:
        """Description arms, in index order."""
        return tuple(p.arm for p in self.primitives)

    @property
    def gradients(self) -> list[FloatArray]:
        """The ``(l_i, n_dims)`` gradient arrays (read-only), in index order."""
        return [p.gradients for p in self.primitives]

    @property
    def lengths(self) -> tuple[int, ...]:
        """Description lengths ``l_i`` in gradients."""
        return tuple(p.length for p in self.primitives)

    @property
    def n_dims(self) -> int:
        """The dimension shared by all descriptions (2 or 3)."""
        return int(self.primitives[0].gradients.shape[1])

    def _cached(self, key: Hashable, build: Callable[[], _T]) -> _T:
        """The value kept under ``key``, built by ``build()`` on first use.

        For the set's native forms (``primimit.classification._bank``): a set never changes,
        so a form built from it never goes stale. Two threads may both build one; either is kept.
        """
        cache = self._native
        if key not in cache:
            if len(cache) >= _CACHE_SIZE:
                cache.clear()
            cache[key] = build()
        value: _T = cache[key]
        return value

    def indices_for_arm(self, arm: str) -> list[int]:
        """Indices of the descriptions that compete for ``arm``'s stream (its own and "any")."""
        check_choice(arm, "arm", ARMS)
        if arm == "any":
            return list(range(len(self)))
        return [i for i, p in enumerate(self.primitives) if p.arm in (arm, "any")]

    # -- constructors -------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        gradients: Sequence[ArrayLike],
        *,
        names: Sequence[str] | None = None,
        kinds: Sequence[str] | None = None,
        arms: Sequence[str] | None = None,
        provenance: Mapping[str, Scalar] | None = None,
    ) -> PrimitiveSet:
        """Build a set from gradient arrays.

        Names default to ``p0, p1, ...``, kinds to ``"unknown"``, arms to ``"any"``.

        Raises
        ------
        ShapeError, ParameterError
            Empty set or description, mixed ``n_dims``, lengths of the label lists that
            differ from the number of arrays, non-finite gradients.
        """
        if isinstance(gradients, np.ndarray) and gradients.ndim == 2:
            gradients = [gradients]
        arrays = list(gradients)
        n = len(arrays)

        def labels(values: Sequence[str] | None, name: str, default: list[str]) -> list[str]:
            if values is None:
                return default
            out = list(values)
            if len(out) != n:
                raise ShapeError(f"{name}: expected {n} labels, got {len(out)}")
            return out

        names_ = labels(names, "names", [f"p{i}" for i in range(n)])
        kinds_ = labels(kinds, "kinds", ["unknown"] * n)
        arms_ = labels(arms, "arms", ["any"] * n)
        items = tuple(
            Primitive(name, kind, arm, np.asarray(g))
            for name, kind, arm, g in zip(names_, kinds_, arms_, arrays, strict=True)
        )
        return cls(items, dict(provenance or {"source": "from_arrays"}))

    @classmethod
    def from_segments(
        cls,
        trajectory: ArrayLike | Mapping[str, ArrayLike],
        table: str | os.PathLike[str] | Iterable[Any],
        *,
        min_step: float = 0.0,
        provenance: Mapping[str, Scalar] | None = None,
    ) -> PrimitiveSet:
        """Derive descriptions from a training recording and its segment table (Eq. 4).

        Each row ``(arm, start_frame, end_frame, name, kind)`` becomes the unit gradients of
        positions ``start_frame ..= end_frame`` of that arm's stream: ``end_frame -
        start_frame`` gradients.

        Parameters
        ----------
        trajectory : array_like of shape (n_frames, n_dims), or mapping of arm to such arrays
            One stream for every row, or ``{"left": ..., "right": ...}`` (e.g. a Motion's
            ``endpoints``), picked by each row's ``arm``.
        table : path or iterable of rows
            A CSV file with header ``arm,start_frame,end_frame,name,kind``, or rows as
            :class:`SegmentRow`, tuples in that column order, mappings with those keys, or
            objects with those attributes
            (such as the synthetic performer's ground-truth segments).
        min_step : float, default 0.0
            As in :func:`primimit.encode`.
        provenance : mapping, optional
            Stored with the set; defaults to the table's source.

        Returns
        -------
        PrimitiveSet
            One description per row, in table order. A name used for more than one arm is
            prefixed with the arm (``"up"`` -> ``"left_up"``, ``"right_up"``).

        Raises
        ------
        TrackingFormatError
            A malformed CSV (the message names file and line).
        ParameterError, ShapeError
            An interval outside the stream, shorter than one step or crossing NaN frames;
            an unknown arm; duplicate names within one arm.
        """
        rows = list(_read_table(table))
        if not rows:
            raise ShapeError("table: expected at least one segment row, got none")
        streams = _streams_by_arm(trajectory)
        arms_of_name: dict[str, set[str]] = {}
        for row in rows:
            arms_of_name.setdefault(row.name, set()).add(row.arm)
        items = []
        for number, row in enumerate(rows, start=1):
            where = f"table row {number} ({row.name!r})"
            stream = streams.get(row.arm, streams.get("any"))
            if stream is None:
                raise ParameterError(
                    f"{where}: arm: expected one of {sorted(streams)}, got {row.arm!r}"
                )
            if not 0 <= row.start_frame < row.end_frame < stream.shape[0]:
                raise ParameterError(
                    f"{where}: expected 0 <= start_frame < end_frame < {stream.shape[0]},"
                    f" got {row.start_frame}..{row.end_frame}"
                )
            piece = stream[row.start_frame : row.end_frame + 1]
            bad = first_nonfinite_frame(piece)
            if bad is not None:
                raise ParameterError(
                    f"{where}: expected finite positions, got NaN at frame {row.start_frame + bad}"
                )
            prefixed = len(arms_of_name[row.name]) > 1
            name = f"{row.arm}_{row.name}" if prefixed else row.name
            arm = row.arm if row.arm in ARMS else "any"
            items.append(Primitive(name, row.kind, arm, encode(piece, min_step=min_step)))
        source = os.fspath(table) if isinstance(table, str | os.PathLike) else "segment rows"
        return cls(tuple(items), dict(provenance or {"source": f"from_segments: {source}"}))

    @classmethod
    def geometric(
        cls,
        *,
        n_dims: int = 2,
        line_frames: Sequence[int] = (20, 40),
        circle_frames: Sequence[int] = (60,),
        arc_frames: Sequence[int] = (30,),
        arc_degrees: Sequence[float] = (180.0,),
        arm: str = "any",
        timing: str = "minimum_jerk",
    ) -> PrimitiveSet:
        """A purely geometric set, for users with no training recording.

        Lines in 8 directions, full circles of both senses, and arcs of both senses starting
        at the four compass points, each at every duration given. Unit gradients carry no
        size, so the shapes' parameters are their durations (frames) and, for arcs, their
        angular extent. Image convention (y down): ``"up"`` is ``(0, -1)``.

        For ``n_dims=3`` every planar shape is drawn in each of the three coordinate planes
        (duplicate axis lines removed): 18 line directions, 6 circles and 24 arcs per
        duration.

        Parameters
        ----------
        n_dims : {2, 3}
            Dimension of the set.
        line_frames, circle_frames, arc_frames : sequence of int
            Durations in frames (each >= 2): ``f`` frames give ``f`` gradients from
            ``f + 1`` positions.
        arc_degrees : sequence of float
            Angular extents of the arcs, in (0, 360).
        arm : {"any", "left", "right"}
            The arm of every description.
        timing : {"minimum_jerk", "constant"}
            Speed profile along each shape: minimum jerk (Flash and Hogan 1985, smooth start
            and stop, as human reaches) or constant speed.

        Examples
        --------
        >>> from primimit import PrimitiveSet
        >>> ps = PrimitiveSet.geometric()
        >>> len(ps), ps.kinds.count("line"), ps.kinds.count("circle"), ps.kinds.count("arc")
        (26, 16, 2, 8)
        """
        from ._geometric import geometric_shapes

        check_choice(timing, "timing", ("minimum_jerk", "constant"))
        check_choice(arm, "arm", ARMS)
        if n_dims not in (2, 3):
            raise ParameterError(f"n_dims: expected 2 or 3, got {n_dims!r}")
        for name, values in (
            ("line_frames", line_frames),
            ("circle_frames", circle_frames),
            ("arc_frames", arc_frames),
        ):
            for v in values:
                if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 2:
                    raise ParameterError(f"{name}: expected integers >= 2, got {shown(v)}")
        for deg in arc_degrees:
            if not (isinstance(deg, int | float) and 0.0 < float(deg) < 360.0):
                raise ParameterError(f"arc_degrees: expected values in (0, 360), got {shown(deg)}")
        _check_geometric_size(n_dims, line_frames, circle_frames, arc_frames, len(arc_degrees))
        items = []
        for name, kind, path in geometric_shapes(
            n_dims=n_dims,
            line_frames=[int(v) for v in line_frames],
            circle_frames=[int(v) for v in circle_frames],
            arc_frames=[int(v) for v in arc_frames],
            arc_degrees=[float(v) for v in arc_degrees],
            minimum_jerk=timing == "minimum_jerk",
        ):
            items.append(Primitive(name, kind, arm, encode(path)))
        return cls(
            tuple(items),
            {"source": "geometric", "n_dims": n_dims, "timing": timing},
        )

    @classmethod
    def default(cls) -> PrimitiveSet:
        """Load the shipped set of 24 descriptions.

        12 per arm (6 lines, 2 circles, 4 arcs), derived by Eq. 4 from the synthetic
        performer's training motion (Table 1 of the paper).

        ``primimit.synth.derive_default_primitives()`` re-derives it byte for byte.
        """
        resource = resources.files("primimit") / "data" / _DEFAULT_RESOURCE
        text = resource.read_text(encoding="utf-8")
        return cls.from_dict(json.loads(text), source=f"primimit/data/{_DEFAULT_RESOURCE}")

    # -- files (read and written by primimit.primitives._files) ---------------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON document of the file format (plain lists and scalars)."""
        return _primitive_files.to_dict(self)

    def to_json(self) -> str:
        """The file's text: deterministic, one description per line."""
        return _primitive_files.to_json(self)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the set to ``path`` (JSON, see the module docs), atomically."""
        return write_atomic(path, self.to_json())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> PrimitiveSet:
        """Read a set written by :meth:`save`, validating every field.

        Raises
        ------
        TrackingFormatError
            Unreadable, too large or not JSON (the message names the file and the line).
        PrimitiveSetError
            Wrong format or version, or a malformed description (the message names the
            file and the description or the key path: a gradient that is not a JSON
            number, ``"0.5"`` or ``true``, is named as ``primitives[3].gradients[2][0]``).
        """
        return _primitive_files.load(path, (Primitive, cls))

    @classmethod
    def from_dict(cls, doc: Any, *, source: str = "<dict>") -> PrimitiveSet:
        """Validate and build a set from the JSON document of the file format.

        Raises
        ------
        PrimitiveSetError
            As :meth:`load`, naming ``source``.
        """
        return _primitive_files.from_dict(doc, (Primitive, cls), source=source)


def _streams_by_arm(trajectory: ArrayLike | Mapping[str, ArrayLike]) -> dict[str, FloatArray]:
    if isinstance(trajectory, Mapping):
        return {
            str(arm): as_trajectory(values, f"trajectory[{arm!r}]", allow_nan=True)
            for arm, values in trajectory.items()
        }
    return {"any": as_trajectory(trajectory, allow_nan=True)}
