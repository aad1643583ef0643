"""primimit: primitive-based movement classification and humanoid imitation.

An implementation of Jenkins, Matarić and Weber (2000), "Primitive-Based Movement
Classification for Humanoid Imitation", with a Rust core. The pipeline::

    tracking -> attend -> encode -> classify (responses, segments) -> reconstruct
             -> retarget -> actuate (simulated torso) -> evaluate

See the README for a quickstart and DESIGN.md for how each equation is read.
"""

from . import evaluate, experiment, io, learning, pipeline, plot, report, synth
from .actuation import Imitation, ImpedanceGains, LiveImitation, Torso, actuate
from .attention import Attention, attend
from .classification import (
    DEFAULT_THRESHOLD,
    Classification,
    Decision,
    Responses,
    Segment,
    Stream,
    StreamConfig,
    classify,
    classify_body,
    respond,
)
from .decoder import DecoderConfig
from .encoding import encode
from .errors import (
    LearningError,
    NotFittedError,
    ParameterError,
    PrimimitError,
    PrimimitWarning,
    PrimitiveSetError,
    ShapeError,
    SimulationError,
    TrackingFormatError,
)
from .io import CleaningReport, Tracking, clean, read_tracking, read_video
from .learning import LearnConfig, learn
from .matching import Match, match
from .primitives import Primitive, PrimitiveSet, SegmentRow
from .reconstruction import (
    Reconstruction,
    SegmentReconstruction,
    reconstruct,
    reconstruct_segments,
)
from .retarget import PerformerProportions, RobotProportions, retarget


def _installed_version() -> str:
    # importlib's names imported here, not at the top: the namespace is exactly the package's
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("primimit")
    except PackageNotFoundError:  # running from a source tree without an install
        return "0.0.0"


__version__ = _installed_version()
del _installed_version

__all__ = [
    "DEFAULT_THRESHOLD",
    "Attention",
    "Classification",
    "CleaningReport",
    "Decision",
    "DecoderConfig",
    "Imitation",
    "ImpedanceGains",
    "LearnConfig",
    "LearningError",
    "LiveImitation",
    "Match",
    "NotFittedError",
    "ParameterError",
    "PerformerProportions",
    "PrimimitError",
    "PrimimitWarning",
    "Primitive",
    "PrimitiveSet",
    "PrimitiveSetError",
    "Reconstruction",
    "Responses",
    "RobotProportions",
    "Segment",
    "SegmentReconstruction",
    "SegmentRow",
    "ShapeError",
    "SimulationError",
    "Stream",
    "StreamConfig",
    "Torso",
    "Tracking",
    "TrackingFormatError",
    "__version__",
    "actuate",
    "attend",
    "classify",
    "classify_body",
    "clean",
    "encode",
    "evaluate",
    "experiment",
    "io",
    "learn",
    "learning",
    "match",
    "pipeline",
    "plot",
    "read_tracking",
    "read_video",
    "reconstruct",
    "reconstruct_segments",
    "report",
    "respond",
    "retarget",
    "synth",
]
