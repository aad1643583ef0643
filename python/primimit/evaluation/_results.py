"""The whole experiment's results (:class:`ExperimentResults`) and their JSON file.

The result types of the paper's experiment (:mod:`primimit.experiment`) are split by what
they hold: per stream and per motion in ``_motion_results``, the noise sweep in
``_sweep_results``, the JSON helpers they share in ``_results_json`` (all in
``primimit.evaluation``). This module holds what ties them together and re-exports them
all, so ``primimit.evaluation._results`` stays the one place to import a result type from.

Every type is a frozen dataclass with ``to_dict`` (plain JSON data) and ``from_dict``;
:class:`ExperimentResults` adds ``save``/``load``. Loading treats the file as untrusted:
the format name and version are checked, the size is bounded, and every value's JSON type
is checked before it is used (:mod:`primimit.evaluation._results_json`), so a malformed field (a
missing key, a string where a number belongs, a list where an object belongs, NaN where a
count belongs...) raises ``TrackingFormatError`` naming its key path and the file, e.g.
``results.tests[2].streams.left.n_frames: expected an integer >= 0, got 'ten':
results.json``. Nothing loads into an object that fails later.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._common import limits as _limits
from .._common.fileio import parse_json, read_bytes, write_atomic
from .._common.json_fields import Field, Malformed, finite_or_none
from .._common.reprs import summary
from ..errors import PrimitiveSetError, TrackingFormatError
from ..primitives import PrimitiveSet, check_gradients
from ._motion_results import (
    MotionResult,
    RobotResult,
    SegmentPath,
    StreamResult,
    StreamTrace,
    pool,
)
from ._sweep_results import SWEEP_METRICS, NoiseSweep, SweepLevel

__all__ = [
    "FORMAT",
    "RECONSTRUCTION_MODES",
    "SWEEP_METRICS",
    "ExperimentResults",
    "MotionResult",
    "NoiseSweep",
    "RobotResult",
    "SegmentPath",
    "StreamResult",
    "StreamTrace",
    "SweepLevel",
    "pool",
]

FORMAT = "primimit-experiment"
"""The ``format`` field of a saved :class:`ExperimentResults`."""
_FORMAT_VERSION = 1

RECONSTRUCTION_MODES = ("basic", "scaled")
"""Reconstruction procedures: Sec. 5.5 basic, and positioned and scaled (Eq. 7)."""


@dataclass(frozen=True, slots=True, eq=False)
class ExperimentResults:
    """Everything :func:`paper_experiment` measured, with its parameters.

    Attributes
    ----------
    version : str
        ``primimit.__version__`` that ran it.
    parameters : dict
        Seed, threshold, arms, levels, seeds and the other options, as passed.
    primitives : PrimitiveSet
        The set classified against.
    training : MotionResult
        The training motion.
    tests : tuple of MotionResult
        The test motions, in the order run.
    sweep : NoiseSweep
        The noise sweep on the training motion.
    notes : dict of str to str
        Per component (``"reconstruction"``, ``"robot"``), what ran or why it did not.
    elapsed_s : float
        Wall time of the experiment.
    """

    version: str
    parameters: dict[str, Any]
    primitives: PrimitiveSet
    training: MotionResult
    tests: tuple[MotionResult, ...]
    sweep: NoiseSweep
    notes: dict[str, str]
    elapsed_s: float

    def __repr__(self) -> str:
        """A summary: mode, seed, the motions and their pooled validity; no arrays."""
        return summary(
            "ExperimentResults",
            mode=self.parameters.get("mode", "paper"),
            seed=self.parameters.get("seed"),
            motions=", ".join(m.name for m in self.motions),
            primitives=self.primitives,
            sweep_levels=len(self.sweep.levels),
            elapsed_s=self.elapsed_s,
        )

    @property
    def motions(self) -> tuple[MotionResult, ...]:
        """The training motion, then the test motions."""
        return (self.training, *self.tests)

    @property
    def modes(self) -> tuple[str, ...]:
        """Reconstruction modes that produced numbers (empty when not available)."""
        arms = self.training.streams.values()
        return tuple(
            m for m in RECONSTRUCTION_MODES if any(m in s.reconstruction_rms for s in arms)
        )

    def to_dict(self, *, traces: bool = True) -> dict[str, Any]:
        """Plain data for JSON; ``traces=False`` drops the per-frame signals."""
        return {
            "format": FORMAT,
            "format_version": _FORMAT_VERSION,
            "version": self.version,
            "parameters": self.parameters,
            "notes": dict(self.notes),
            "elapsed_s": self.elapsed_s,
            "primitives": self.primitives.to_dict(),
            "training": self.training.to_dict(traces=traces),
            "tests": [m.to_dict(traces=traces) for m in self.tests],
            "sweep": self.sweep.to_dict(),
        }

    @classmethod
    def from_dict(cls, doc: Any, *, source: str = "<dict>") -> ExperimentResults:
        """Rebuild from :meth:`to_dict` output, checking the format.

        Raises
        ------
        TrackingFormatError
            Not experiment results, another format version, or a malformed field (the
            message names its key path, ``results.<key>...``, and ``source``).
        """
        if not isinstance(doc, Mapping) or doc.get("format") != FORMAT:
            raise TrackingFormatError(f"results: expected format {FORMAT!r}: {source}")
        format_version = doc.get("format_version")
        if type(format_version) is not int or format_version != _FORMAT_VERSION:
            raise TrackingFormatError(
                f"results.format_version: expected {_FORMAT_VERSION}, got {format_version!r}:"
                f" {source}"
            )
        root = Field(doc, "results")
        try:
            version = root["version"].as_str()
            primitives = root["primitives"]
            check_gradients(primitives)  # the key path in the results file
            try:
                primitive_set = PrimitiveSet.from_dict(primitives.value, source="")
            except PrimitiveSetError as exc:  # "<what>: <source>", with an empty source
                raise Malformed(f"{primitives.path}: {str(exc).removesuffix(': ')}") from None
            return cls(
                version=version,
                parameters=_parameters(root["parameters"]),
                primitives=primitive_set,
                training=MotionResult._read(root["training"]),
                tests=root["tests"].each(MotionResult._read),
                sweep=NoiseSweep._read(root["sweep"]),
                notes=root["notes"].mapping(Field.as_str),
                elapsed_s=root["elapsed_s"].as_float(nan=False, minimum=0.0),
            )
        except Malformed as exc:
            raise TrackingFormatError(f"{exc}: {source}") from None

    def save(self, path: str | os.PathLike[str], *, traces: bool = True) -> Path:
        """Write strict JSON (to a temporary name, then renamed); return the path.

        NaN values (metrics that could not be measured) are written as ``null``.
        """
        # Strict JSON (browsers and other languages read it): NaN, "not measured", is null.
        text = json.dumps(finite_or_none(self.to_dict(traces=traces)), allow_nan=False)
        return write_atomic(path, text)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ExperimentResults:
        """Read results written by :meth:`save`.

        Raises
        ------
        TrackingFormatError
            Missing, oversized or malformed file; a malformed field is named by its key
            path, as in :meth:`from_dict`.
        """
        source = Path(path)
        data = read_bytes(source, max_bytes=_limits.TEXT_BYTES)  # a regular file, bounded
        try:
            doc = parse_json(data.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise TrackingFormatError(f"results: cannot read ({exc}): {source}") from None
        except RecursionError:
            raise TrackingFormatError(
                f"results: invalid JSON (nested too deeply): {source}"
            ) from None
        return cls.from_dict(doc, source=os.fspath(source))


# The parameters paper_experiment records, and how each is read; report and the CLI use
# them. Other keys (a newer writer's, a user's) are kept as they are.
_PARAMETERS: dict[str, Any] = {
    "seed": lambda f: None if f.value is None else f.as_int(minimum=None),
    "mode": Field.as_str,
    "threshold": lambda f: f.as_float(nan=False),
    "arms": Field.as_str,
    "min_overlap": lambda f: f.as_float(nan=False),
    "distortion_levels": lambda f: list(f.each(lambda g: g.as_float(nan=False))),
    "distortion_kind": Field.as_str,
    "sweep_levels": lambda f: list(f.each(lambda g: g.as_float(nan=False))),
    "sweep_seeds": lambda f: list(f.each(lambda g: g.as_int(minimum=None))),
    "motions": lambda f: list(f.each(Field.as_str)),
    "primitives": Field.as_str,
    "gap_filling": Field.as_str,
    "training_motion": Field.as_str,
}


def _parameters(field: Field) -> dict[str, Any]:
    return {
        key: _PARAMETERS[key](value) if key in _PARAMETERS else value.value
        for key, value in field.items()
    }
