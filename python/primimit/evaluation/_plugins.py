"""Plug-in points of the experiment: the reconstructor and the robot, found at run time.

Reconstruction (``primimit.reconstruction``) and actuation (``primimit.actuate``) are
written separately from the experiment. They are looked up when the experiment runs and
called if present; when absent the experiment records why (``ExperimentResults.notes``)
and reports no numbers for them. Tests pass stand-ins with the same signatures.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Mapping
from dataclasses import replace
from typing import Any, Literal, Protocol

import numpy as np

from .._common.arrays import FloatArray
from .._common.validate import as_trajectory
from ..classification import Classification
from ..errors import ParameterError, PrimimitWarning, ShapeError
from ..primitives import PrimitiveSet
from ._results import MotionResult, RobotResult, SegmentPath
from .metrics import rms

__all__ = [
    "Imitator",
    "Reconstructor",
    "as_reconstruction",
    "imitate",
    "resolve_imitator",
    "resolve_reconstructor",
    "segment_paths",
]


class Imitator(Protocol):
    """The signature of ``primimit.actuate`` as the experiment calls it.

    The result has ``hand_positions`` and ``targets`` (mappings of arm to ``(n, 3)``
    arrays, metres, robot frame) and optionally ``tracking_rms`` (arm to metres).
    """

    def __call__(self, via_points: Mapping[str, FloatArray], *, fps: float) -> Any:
        """Drive the torso along ``via_points`` (robot frame, one row per input frame)."""


class Reconstructor(Protocol):
    """The signature of ``primimit.reconstruct`` and ``reconstruct_segments``.

    The result is a ``(n_frames, n_dims)`` array, or an object whose ``trajectory``
    attribute is one; if that object also has ``segments``, each with ``frames`` and
    ``path`` (every valid segment's own reconstruction), they are used for the
    per-segment RMS and the paper's Fig. 10.
    """

    def __call__(
        self,
        trajectory: FloatArray,
        classification: Classification,
        primitives: PrimitiveSet,
        *,
        mode: str,
    ) -> Any:
        """Reconstruct one stream."""


def segment_paths(out: Any, shape: tuple[int, ...]) -> tuple[SegmentPath, ...] | None:
    segments = getattr(out, "segments", None)
    if segments is None:
        return None
    paths = []
    for k, seg in enumerate(segments):
        frames = np.asarray(seg.frames, dtype=np.int64)
        path = as_trajectory(seg.path, f"reconstruction.segments[{k}].path", allow_nan=True)
        if frames.ndim != 1 or len(frames) != len(path) or path.shape[1] != shape[1]:
            raise ShapeError(
                f"reconstruction.segments[{k}]: expected frames (n,) and path (n, {shape[1]}),"
                f" got {frames.shape} and {path.shape}"
            )
        # A path may run past the input's end (a description longer than what is left).
        keep = frames < shape[0]
        if keep.any():
            name = str(getattr(getattr(seg, "segment", None), "name", ""))
            paths.append(SegmentPath(int(frames[0]), path[keep], name))
    return tuple(paths)


def as_reconstruction(out: Any, shape: tuple[int, ...], mode: str) -> FloatArray:
    name = f"reconstruct(mode={mode!r})"
    result = as_trajectory(getattr(out, "trajectory", out), name, allow_nan=True)
    if result.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape} like the input, got {result.shape}")
    return result


def resolve_reconstructor(
    reconstructor: Reconstructor | Literal["auto"] | None,
) -> tuple[Reconstructor | None, str]:
    if reconstructor is None:
        return None, "not run: reconstructor=None"
    if not isinstance(reconstructor, str):
        name = getattr(reconstructor, "__qualname__", type(reconstructor).__name__)
        return reconstructor, f"ran: {getattr(reconstructor, '__module__', '?')}.{name}"
    if reconstructor != "auto":
        raise ParameterError(
            f"reconstructor: expected 'auto', None or a callable, got {reconstructor!r}"
        )
    for name in ("reconstruct_segments", "reconstruct"):
        found = _public(name, "primimit.reconstruction")
        if found is not None:
            return found, f"ran: primimit.reconstruction.{name}"
    return None, "not available: primimit.reconstruction cannot be imported in this build"


def _public(name: str, module: str) -> Any:
    # Parts written by other engineers plug in when they land: look for the package-level
    # name first, then the module, and report absence instead of failing.
    import primimit

    found = getattr(primimit, name, None)
    if callable(found):
        return found
    try:
        found = getattr(importlib.import_module(module), name, None)
    except ImportError:
        return None
    return found if callable(found) else None


def resolve_imitator(
    imitator: Imitator | Literal["auto"] | None, recon: Reconstructor | None
) -> tuple[Imitator | None, str]:
    if imitator is None:
        return None, "not run: imitator=None"
    found: Imitator | None
    if isinstance(imitator, str):
        if imitator != "auto":
            raise ParameterError(
                f"imitator: expected 'auto', None or a callable, got {imitator!r}"
            )
        found, name = _public("actuate", "primimit.actuate"), "primimit.actuate"
        if found is None:
            return None, "not available: primimit.actuate cannot be imported in this build"
    else:
        found = imitator
        name = f"{getattr(found, '__module__', '?')}.{getattr(found, '__qualname__', '?')}"
    if recon is None:
        return None, "not run: the robot follows a reconstruction, and none ran"
    return found, f"ran: {name}"


def _joint_positions(out: Any, stride: int) -> FloatArray | None:
    """The torso's joint centres over time, when the imitation is primimit's own."""
    from ..robot.actuation import Imitation
    from ..robot.export import joint_positions

    return joint_positions(out)[::stride] if isinstance(out, Imitation) else None


def imitate(result: MotionResult, motion: Any, imitator: Imitator | None) -> MotionResult:
    if imitator is None:
        return result
    from ..robot.actuation import Torso
    from ..robot.retarget import RobotProportions, retarget

    traces = [s.trace for s in result.streams.values()]
    modes = [
        m
        for m in ("scaled", "basic")
        if all(t is not None and m in t.reconstructions for t in traces)
    ]
    if not modes:
        return result
    via_px = {
        arm: s.trace.reconstructions[modes[0]]
        for arm, s in result.streams.items()
        if s.trace is not None
    }
    with warnings.catch_warnings():
        # the counts are kept in the result (unreachable_frames) and shown in the report
        warnings.simplefilter("ignore", PrimimitWarning)
        robot = RobotProportions.from_torso(Torso())
        out = imitator(retarget(via_px, motion, robot), fps=result.fps)
    hands = {
        str(k): as_trajectory(v, "hand_positions", dims=(3,), allow_nan=True)
        for k, v in out.hand_positions.items()
    }
    targets = {
        str(k): as_trajectory(v, "targets", dims=(3,), allow_nan=True)
        for k, v in out.targets.items()
    }
    given = getattr(out, "tracking_rms", None)
    tracking = (
        {str(k): float(v) for k, v in given.items()}
        if isinstance(given, Mapping)
        else {k: rms(targets[k], hands[k]) for k in hands if k in targets}
    )
    # Simulator output may come at the physics rate; keep about one sample per input frame.
    longest = max((len(v) for v in hands.values()), default=1)
    stride = max(1, longest // max(1, result.n_frames))
    outcome = RobotResult(
        source=modes[0],
        tracking_rms=tracking,
        hand_positions={k: v[::stride] for k, v in hands.items()},
        targets={k: v[::stride] for k, v in targets.items()},
        unreachable_frames={
            str(k): int(v) for k, v in getattr(out, "unreachable_frames", {}).items()
        },
        joint_positions=_joint_positions(out, stride),
        max_saturation_m={
            str(k): float(v) for k, v in getattr(out, "max_saturation_m", {}).items()
        },
    )
    return replace(result, robot=outcome)
