"""The whole experiment's results (:class:`ExperimentResults`) and their JSON file.

The result types of the paper's experiment (:mod:`primimit.experiment`) are split by what
they hold: per stream and per motion in :mod:`primimit._motion_results`, the noise sweep in
:mod:`primimit._sweep_results`, the JSON helpers they share in :mod:`primimit._results_json`.
This module holds what ties them together and re-exports them all, so
``primimit._results`` stays the one place to import a result type from.

Every type is a frozen dataclass with ``to_dict`` (plain JSON data) and ``from_dict``;
:class:`ExperimentResults` adds ``save``/``load``. Loading treats the file as untrusted:
the format name and version are checked, the size is bounded, and any malformed field
raises ``TrackingFormatError`` naming the file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ._fileio import write_atomic
from ._motion_results import (
    MotionResult,
    RobotResult,
    SegmentPath,
    StreamResult,
    StreamTrace,
    pool,
)
from ._results_json import _finite
from ._sweep_results import SWEEP_METRICS, NoiseSweep, SweepLevel
from .errors import TrackingFormatError
from .primitives import PrimitiveSet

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
_MAX_FILE_BYTES = 512 * 2**20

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
            Not experiment results, another format version, or a malformed field.
        """
        if not isinstance(doc, Mapping) or doc.get("format") != FORMAT:
            raise TrackingFormatError(f"results: expected format {FORMAT!r}: {source}")
        if doc.get("format_version") != _FORMAT_VERSION:
            raise TrackingFormatError(
                f"format_version: expected {_FORMAT_VERSION}, got {doc.get('format_version')!r}:"
                f" {source}"
            )
        try:
            return cls(
                version=str(doc["version"]),
                parameters=dict(doc["parameters"]),
                primitives=PrimitiveSet.from_dict(doc["primitives"], source=source),
                training=MotionResult.from_dict(doc["training"]),
                tests=tuple(MotionResult.from_dict(m) for m in doc["tests"]),
                sweep=NoiseSweep.from_dict(doc["sweep"]),
                notes={str(k): str(v) for k, v in doc["notes"].items()},
                elapsed_s=float(doc["elapsed_s"]),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise TrackingFormatError(
                f"results: malformed field ({type(exc).__name__}: {exc}): {source}"
            ) from None

    def save(self, path: str | os.PathLike[str], *, traces: bool = True) -> Path:
        """Write strict JSON (to a temporary name, then renamed); return the path.

        NaN values (metrics that could not be measured) are written as ``null``.
        """
        # Strict JSON (browsers and other languages read it): NaN, "not measured", is null.
        text = json.dumps(_finite(self.to_dict(traces=traces)), allow_nan=False)
        return write_atomic(path, text)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ExperimentResults:
        """Read results written by :meth:`save`.

        Raises
        ------
        TrackingFormatError
            Missing, oversized or malformed file.
        """
        source = Path(path)
        try:
            size = source.stat().st_size
            if size > _MAX_FILE_BYTES:
                raise TrackingFormatError(
                    f"results: expected at most {_MAX_FILE_BYTES} bytes, got {size}: {source}"
                )
            doc = json.loads(source.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise TrackingFormatError(f"results: cannot read ({exc}): {source}") from None
        return cls.from_dict(doc, source=os.fspath(source))
