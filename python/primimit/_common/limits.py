"""The limits every input is held to, in one place (docs/io.md, "Limits", lists them).

Every file primimit reads and every count, length or rate a caller passes is untrusted.
Before any work that allocates in proportion to such a number, the size it will take is
computed and compared with a limit here, and a size past it is refused with the size and
the limit in the message. The limits are far above any real recording (a 10-minute
MSRC-12 Kinect take is 1.1 million values, 1.4 MB of text) and far below what would
exhaust a laptop.

Callers read these names through the module (``_limits.VALUES``), not by importing them,
so that a test may lower one with ``monkeypatch``.
"""

from __future__ import annotations

__all__ = [
    "COLUMNS",
    "DEPTH",
    "DTW_CELLS",
    "FILE_BYTES",
    "FRAMES",
    "JOINTS",
    "JSON_VALUES",
    "LINES",
    "LINE_BYTES",
    "MEMBERS",
    "NOISE",
    "SEEDS",
    "SHORTEST_S",
    "STEPS",
    "STEP_LENGTH",
    "TEXT_BYTES",
    "THREADS",
    "TURNS",
    "VALUES",
    "WINDOW",
    "too_large",
]

DTW_CELLS = 5_000_000
"""Most cells of one :func:`primimit.match` call's DTW tables, every description together
(filled one by one in Python: about 10 s on the development machine)."""

FILE_BYTES = 2 * 1024**3
"""Largest binary file read (NPZ, C3D, video): 2 GiB, checked before opening."""

TEXT_BYTES = 256 * 1024**2
"""Largest text file read whole (CSV, JSON, BVH, Kinect, primitive sets, results): 256 MiB."""

LINES = 5_000_000
"""Most lines in a line-based text file (CSV, BVH, Kinect): counted before splitting."""

LINE_BYTES = 2**20
"""Longest line of a line-based text file (CSV, BVH, Kinect): 1 MiB, measured before the
file is decoded and split (a header of `COLUMNS` names of 100 characters fits)."""

COLUMNS = 10_000
"""Most columns in a table's header (a joint takes 2 to 5): counted before splitting."""

VALUES = 50_000_000
"""Most float64 values in one array built from one input (400 MB): a recording's positions,
an NPZ member (its declared shape, before decompressing), a resampled recording, a
whole-segment match's alignment table."""

FRAMES = 10_000_000
"""Most frames the synthetic performer renders in one motion (3.9 days at 30 fps)."""

JSON_VALUES = 10_000_000
"""Most values in one JSON file (tracking, motion, primitive set, results), counted by its
commas before parsing: each value becomes a Python object (some 32 bytes), so a JSON file
costs far more than its text (a 60 MB motion file of 20 million numbers took 40 s and
1.5 GB before its shape was refused). An hour of one-file OpenPose at 30 fps is 8.1
million."""

JOINTS = 1_000
"""Most joints (or landmarks, markers, table joint columns) in one recording."""

DEPTH = 500
"""Deepest nesting of a file's structure (a BVH hierarchy, JSON)."""

MEMBERS = 1_000
"""Most members of an NPZ archive (primimit's have at most a dozen), read from its end
record before its directory is parsed."""

NOISE = 1e6
"""Largest size of a synthetic performer's variability or tracker-noise field, in the
field's own unit (pixels, metres, seconds), and of a distortion level (pixels): far past
any performer or tracker (the default image is 320 px wide), while 1e308 overflowed the
noise, or a sweep's RMS, to infinity."""

SEEDS = 10_000
"""Most seeds of one noise sweep (each a distortion and a classification at every level)."""

SHORTEST_S = 1e-6
"""Shortest ``duration_s`` of a synthetic action (a microsecond; a frame at 30 fps is
33,000 of them): 5e-324 s overflowed the stroke's time scale to infinity."""

STEPS = 10_000_000
"""Most physics steps in one :func:`primimit.actuate` rollout (2.8 hours at 1 ms)."""

STEP_LENGTH = 1e9
"""Largest ``step_length`` of :func:`primimit.reconstruct` (data units per frame): a
million kilometres a frame in metres, far past any movement, while a path of
`VALUES` such steps stays below 1e17 (its squares, for an RMS, below 1e34) instead of
overflowing to infinity as ``step_length=1e308`` did."""

THREADS = 1024
"""Largest ``threads=`` accepted (0 means one per core)."""

TURNS = 10_000
"""Most turns of one synthetic ``Circle`` (each turn is a ground-truth segment; 2**31 turns
asked for their labels before any frame was drawn)."""

WINDOW = 1000
"""Largest filter window in frames (``clean``'s ``glitch_window`` and ``smooth_window``)."""


def too_large(what: str, size: int, limit: int, unit: str = "values") -> str:
    """The message for a size past its limit: ``<what>: <size> <unit> exceed the limit of ...``.

    Examples
    --------
    >>> too_large("resampled recording", 10**10, VALUES)
    'resampled recording: 10000000000 values exceed the limit of 50000000'
    """
    return f"{what}: {size} {unit} exceed the limit of {limit}"
