"""One frame numbering for the command line: the file's own rows.

The cleaning trims a recording's untracked leading and trailing rows and may put it on a
constant-rate grid (an MSRC-12 take, with irregular steps, becomes 786 frames from 775
rows), so the streams' frame ``i`` is not the file's row ``i``. The commands classify the
streams but print and take the file's rows, matched by time (the nearest row), and say
how the two relate; a synthetic motion file's frames are its rows.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._common.arrays import FloatArray
from ._streams import Streams

__all__ = ["FrameMap"]


def _nearest(times: FloatArray, targets: ArrayLike) -> np.ndarray:
    """Index of the nearest of the sorted ``times`` for each target (ties to the earlier)."""
    t = np.asarray(targets, dtype=np.float64)
    right = np.clip(np.searchsorted(times, t), 1, max(len(times) - 1, 1))
    left = right - 1
    if len(times) == 1:
        return np.zeros(t.shape, dtype=np.int64)
    earlier = t - times[left] <= times[right] - t
    return np.where(earlier, left, right).astype(np.int64)


class FrameMap:
    """The file's rows and the streams' frames of one recording, each to the other.

    Parameters
    ----------
    streams : Streams
        The recording's streams, with ``input_timestamps_s`` (the file's rows' times) and
        ``timestamps_s`` (the streams' frames' times); without them the two are the same.
    """

    def __init__(self, streams: Streams) -> None:
        self.n_frames = int(next(iter(streams.endpoints.values())).shape[0])
        before, after = streams.input_timestamps_s, streams.timestamps_s
        self.fps = streams.fps
        self.identity = (
            before is None or after is None or after.size == 0 or np.array_equal(before, after)
        )
        self._rows = before if before is not None else np.zeros(0)
        self._frames = after if after is not None else np.zeros(0)
        self.n_rows = self.n_frames if self.identity else len(self._rows)

    def to_rows(self, frames: ArrayLike) -> np.ndarray:
        """The file rows nearest in time to the streams' ``frames``."""
        frames = np.asarray(frames, dtype=np.int64)
        return frames if self.identity else _nearest(self._rows, self._frames[frames])

    def row(self, frame: int) -> int:
        """The file row of one stream frame."""
        return int(self.to_rows([frame])[0])

    def to_frames(self, rows: ArrayLike) -> np.ndarray:
        """The stream frames nearest in time to the file's ``rows``."""
        rows = np.asarray(rows, dtype=np.int64)
        return rows if self.identity else _nearest(self._frames, self._rows[rows])

    def row_of_time(self, time_s: float) -> int:
        """The file row nearest to a time on the recording's clock."""
        return int(_nearest(self._rows, [time_s])[0]) if not self.identity else -1

    def note(self) -> str:
        """How the rows and the frames relate, for a line under a table; "" when equal."""
        if self.identity:
            return ""
        first, last = self.row(0), self.row(self.n_frames - 1)
        return (
            f"note: frames are the file's rows (0..{self.n_rows - 1}); the cleaning kept rows "
            f"{first}..{last} ({first} leading and {self.n_rows - 1 - last} trailing rows "
            f"untracked) as {self.n_frames} frames at {self.fps:g} fps, matched to the rows "
            "by time"
        )
