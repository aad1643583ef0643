"""How the file commands (classify, imitate, evaluate, match) read their input.

The options they share (the primitive set, the recording's format and projection, the
classifier) and the end-point streams they classify, with errors in the command's terms.
"""

from __future__ import annotations

import argparse

from .classification import MODES, Classification, classify_body
from .errors import ParameterError
from .pipeline import Streams, streams_from_file
from .primitives import PrimitiveSet

__all__ = [
    "arms_option",
    "classifier_option",
    "classify_streams",
    "input_options",
    "load_primitives",
    "read_streams",
]


def input_options(p: argparse.ArgumentParser) -> None:
    """The options of a command that reads a recording: the set, the format, the projection."""
    p.add_argument("--primitives", help="primitive-set JSON (default: the shipped set)")
    p.add_argument("--format", help="override the guessed file format")
    p.add_argument(
        "--projection",
        choices=("frontal", "3d"),
        help="3D recordings: the front plane as a camera sees it (2D) or forward, left, up "
        "(3D); default: 3d for a 3D primitive set, else frontal",
    )


def arms_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--arms",
        choices=("all", "same"),
        default="all",
        help="compare each hand with all descriptions (paper) or its own arm's",
    )


def classifier_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--classifier",
        choices=MODES,
        default="paper",
        help="the paper's Eq. 5/6 (default) or the calibrated mode (docs/modes.md)",
    )


def classify_streams(
    streams: Streams, primitives: PrimitiveSet, args: argparse.Namespace
) -> dict[str, Classification]:
    return classify_body(
        streams.endpoints,
        primitives,
        threshold=args.threshold,
        arms=args.arms,
        mode=args.classifier,
        nan="split",
    )


def load_primitives(path: str | None) -> PrimitiveSet:
    return PrimitiveSet.default() if path is None else PrimitiveSet.load(path)


def read_streams(args: argparse.Namespace, primitives: PrimitiveSet) -> Streams:
    # a 3D recording is projected to the front plane unless the set itself is 3D
    projection = args.projection or ("3d" if primitives.n_dims == 3 else "frontal")
    streams = streams_from_file(args.trajectory, format=args.format, projection=projection)
    n_dims = next(iter(streams.endpoints.values())).shape[1]
    if n_dims != primitives.n_dims:
        # said in the command's terms: the library's message names its `trajectory`
        which = args.primitives or "the shipped set"
        need = "3d" if primitives.n_dims == 3 else "frontal"
        hint = f"--projection {need} or " if projection != need else ""
        raise ParameterError(
            f"--projection {projection}: expected {primitives.n_dims}D end-points to match "
            f"the {primitives.n_dims}D primitive set ({which}), got {n_dims}D; pass {hint}a "
            f"{n_dims}D set with --primitives: {streams.source}"
        )
    return streams
