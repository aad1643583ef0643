"""`clean`'s constant-rate grid as samples arrive: a tracker's irregular clock resampled live.

A tracker delivers samples at irregular times (a Kinect: median 33.2 ms, 1 % of the steps
over 50 ms). `clean` puts them on the grid ``t0 + k / rate`` (``t0`` the first sample's
time) by linear interpolation between each joint's valid samples, bridging a gap whose
bracketing valid samples are at most ``max_gap_s`` apart and leaving a longer one NaN.
`Resampler` does the same one sample at a time: a grid row goes out once every stream's
value at its time is known, that is once each stream has a valid sample after it, or has
been without one for longer than ``max_gap_s`` (the row is then in a long gap, NaN). The
look-ahead, and so the delay, is bounded by ``max_gap_s`` plus a sample.

The values are `clean`'s (``numpy.interp`` between the same two samples, its exact-node
case included) on a recording `clean` resamples (an irregular clock), bit for bit for any
chunking, with two measured-zero exceptions the docstring of `Resampler` names.
"""

from __future__ import annotations

import math

import numpy as np

from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import check_count, check_nonnegative, check_positive
from ..errors import ParameterError, ShapeError

__all__ = ["Resampler"]


class _Joint:
    """One stream's state: its last valid samples and its first grid row not yet valued."""

    __slots__ = ("next", "times", "values")

    def __init__(self) -> None:
        self.times: list[float] = []  # the last three valid samples' times
        self.values: list[FloatArray] = []
        self.next = 0  # the first grid row whose value is not yet known


class Resampler:
    """Put samples at irregular times on `clean`'s grid of ``fps`` rows a second, as they come.

    Parameters
    ----------
    fps : float
        The grid's rate (`clean`'s ``rate_hz``, by default the tracker's nominal rate).
    max_gap_s : float
        Longest gap bridged, seconds (`clean`'s, default 0.2 s): a stream's gap whose
        bracketing valid samples are at most this far apart is interpolated across.
    n_streams : int
        How many streams (joints) each sample holds, each ``n_dims`` coordinates; a NaN row
        is that stream untracked. Grid rows go out whole.

    Notes
    -----
    The grid starts at the first sample's time and ends at the last one's (`flush`). Its
    values equal `clean`'s on the same samples except (1) where a sample lies within `clean`'s
    tolerance of a grid time (1e-9 of the largest time) after a grid row, and the stream's
    next valid sample is more than ``max_gap_s`` later, and (2) where that tolerance, taken
    here over the times seen so far, differs from `clean`'s over the whole recording: both
    need a sample within about 1e-9 relative of a grid time. On a clock `clean` keeps as it
    is (every step within 1 % of ``1 / fps``) `clean` does not resample: there the rows equal
    its own where the clock is exactly ``t0 + k / fps`` (a generated recording) and are
    interpolated between the samples otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> r = Resampler(10.0, max_gap_s=0.2, n_streams=1)
    >>> r.push([0.0, 0.07], [[[0.0, 0.0]], [[7.0, 7.0]]])[:, 0, 0].tolist()  # t = 0 only
    [0.0]
    >>> r.push([0.21], [[[21.0, 21.0]]])[:, 0, 0].tolist()  # t = 0.1 and 0.2, interpolated
    [10.0, 20.0]
    """

    def __init__(self, fps: float, max_gap_s: float = 0.2, *, n_streams: int = 2) -> None:
        self._rate = check_positive(fps, "fps")
        self._gap = check_nonnegative(max_gap_s, "max_gap_s")
        self._streams = [_Joint() for _ in range(check_count(n_streams, "n_streams", minimum=1))]
        self._t0: float | None = None
        self._latest = -math.inf  # the newest sample's time
        self._largest = 0.0  # the largest |time| seen, for clean's tolerance
        self._rows: list[list[FloatArray | None]] = []  # grid rows not yet out, per stream
        self._first = 0  # the grid index of self._rows[0]
        self._n_dims: int | None = None

    @property
    def start_s(self) -> float | None:
        """The grid's first time (the first sample's), None before any sample."""
        return self._t0

    def push(self, times: ArrayLike, samples: ArrayLike) -> FloatArray:
        """Take samples at strictly increasing ``times`` (seconds); the grid rows now known.

        Parameters
        ----------
        times : array of shape (n,)
            Each sample's time, after the previous sample's.
        samples : array of shape (n, n_streams, n_dims)
            The streams' positions (NaN rows untracked).

        Returns
        -------
        ndarray of shape (m, n_streams, n_dims)
            The grid rows every stream's value is now known for, in order.
        """
        t, rows = self._checked(times, samples)
        for k in range(len(t)):
            self._take(float(t[k]), rows[k])
        return self._out(self._ready())

    def flush(self) -> FloatArray:
        """The rest of the grid, up to the last sample's time, open gaps left NaN."""
        if self._t0 is None:
            return np.zeros((0, len(self._streams), self._n_dims or 2))
        n = self._n_grid(self._latest)
        for s, joint in enumerate(self._streams):
            # after the stream's last valid sample: numpy's right value within the
            # tolerance, else outside its valid samples (NaN)
            while joint.next < n:
                g, tol = self._grid(joint.next), self._tol()
                if joint.times and g <= joint.times[-1] + tol:
                    self._put(s, joint.next, self._interp(joint, g))
                else:
                    self._put(s, joint.next, None)
                joint.next += 1
        return self._out(n - self._first)

    def _take(self, t: float, row: FloatArray) -> None:
        if self._t0 is None:
            self._t0 = t
        self._latest = t
        self._largest = max(self._largest, abs(t), abs(self._t0))
        n = self._n_grid(t)
        tol = self._tol()
        for s, joint in enumerate(self._streams):
            if np.isfinite(row[s]).all():
                joint.times = [*joint.times[-2:], t]
                joint.values = [*joint.values[-2:], row[s].copy()]
                self._value(s, joint, n, tol)
            elif not joint.times or t - joint.times[-1] > self._gap + tol:
                # a long gap (or none valid yet): rows before the newest sample are NaN, no
                # later sample can bridge them or fall within the tolerance of them
                while joint.next < n and self._grid(joint.next) < t - tol:
                    exact = joint.times and self._grid(joint.next) <= joint.times[-1] + tol
                    value = self._interp(joint, self._grid(joint.next)) if exact else None
                    self._put(s, joint.next, value)
                    joint.next += 1

    def _value(self, s: int, joint: _Joint, n: int, tol: float) -> None:
        """Value the stream's rows up to its newest valid sample (clean's `_fill`)."""
        t_new = joint.times[-1]
        while joint.next < n and self._grid(joint.next) <= t_new:
            g = self._grid(joint.next)
            # clean's left sample: the last valid one at or before g + tol
            left = max(i for i in range(len(joint.times)) if joint.times[i] <= g + tol or i == 0)
            if joint.times[left] > g + tol:
                value = None  # before the stream's first valid sample
            elif abs(g - joint.times[left]) <= tol:
                value = self._interp(joint, g)
            elif left + 1 < len(joint.times):
                span = joint.times[left + 1] - joint.times[left]
                value = self._interp(joint, g) if span <= self._gap + tol else None
            else:
                value = None
            self._put(s, joint.next, value)
            joint.next += 1

    def _interp(self, joint: _Joint, g: float) -> FloatArray:
        """numpy.interp at ``g`` over the stream's kept samples (the two around ``g``)."""
        times = np.asarray(joint.times)
        values = np.stack(joint.values)
        return np.array([np.interp(g, times, values[:, d]) for d in range(values.shape[1])])

    def _put(self, s: int, k: int, value: FloatArray | None) -> None:
        while len(self._rows) <= k - self._first:
            self._rows.append([None] * len(self._streams))
        cell = value if value is not None else np.full(self._n_dims or 2, np.nan)
        self._rows[k - self._first][s] = cell

    def _ready(self) -> int:
        return min(joint.next for joint in self._streams) - self._first

    def _out(self, n: int) -> FloatArray:
        d = self._n_dims or 2
        out = np.full((n, len(self._streams), d), np.nan)
        for k in range(n):
            for s, cell in enumerate(self._rows[k]):
                if cell is not None:
                    out[k, s] = cell
        del self._rows[:n]
        self._first += n
        return out

    def _grid(self, k: int) -> float:
        assert self._t0 is not None
        return float(np.float64(self._t0) + np.float64(k) / np.float64(self._rate))

    def _n_grid(self, t: float) -> int:
        """How many grid rows a recording ending at ``t`` has (clean's `_output_grid`)."""
        assert self._t0 is not None
        return math.floor(float(t - self._t0) * self._rate + 1e-6) + 1

    def _tol(self) -> float:
        return 1e-9 * max(1.0, self._largest)

    def _checked(self, times: ArrayLike, samples: ArrayLike) -> tuple[FloatArray, FloatArray]:
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        rows = np.asarray(samples, dtype=np.float64)
        if rows.ndim != 3 or rows.shape[0] != t.shape[0] or rows.shape[1] != len(self._streams):
            raise ShapeError(
                f"samples: expected ({t.shape[0]}, {len(self._streams)}, n_dims) rows for "
                f"{t.shape[0]} times, got shape {rows.shape}"
            )
        if self._n_dims is not None and rows.shape[2] != self._n_dims:
            raise ShapeError(
                f"samples: expected {self._n_dims} coordinates as before, got {rows.shape[2]}"
            )
        if not np.isfinite(t).all():
            raise ParameterError("times: expected finite seconds, got a NaN or inf")
        before = np.concatenate([[self._latest], t[:-1]])
        if (t <= before).any():
            k = int(np.argmax(t <= before))
            raise ParameterError(
                f"times: expected each after the one before, got {t[k]!r} after {before[k]!r}"
            )
        if np.isinf(rows).any():
            raise ParameterError("samples: expected finite positions or NaN, got inf")
        self._n_dims = rows.shape[2]
        return t, rows
