"""`attend`, frame by frame: live frames' hands in one body frame, measured once."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .._common.arrays import FloatArray
from .._common.validate import check_choice, check_positive
from ..errors import ParameterError
from ._model import Tracking
from .attention import BodyFrame, attend

__all__ = ["LIVE_ROLES", "LiveAttention"]

LIVE_ROLES = ("left_shoulder", "right_shoulder", "left_wrist", "right_wrist")
"""The roles every live frame has (NaN rows where untracked): the shoulders, and the hands
under the wrist's role whichever joint ends the arm."""

UP_ROLES = ("hip_centre", "left_hip", "right_hip", "head")
"""The roles a 3D warm-up may also have, for `attend` to find the body's up direction."""

MAX_WARMUP_S = 60.0
"""The longest the frames are held for a warm-up that cannot measure the body (a hand or the
trunk never tracked): a bound on memory, then a `ParameterError` says why."""


class LiveAttention:
    """Each frame's hands in a body frame, as `primimit.attend` puts a recording's.

    A frame's hands go to ``((hand - c) @ matrix.T) / scale`` with ``c`` the frame's own
    shoulder centre (`BodyFrame`), so a frame whose shoulders are missing gives NaN hands,
    as in the batch. The frame (axes, scale, a fixed origin) is ``body``, measured on a
    recording of the same performer and camera (`Attention.body_frame`); with it the hands
    are `attend`'s bit for bit, for any chunking. Without it, `attend` measures it on the
    first ``warmup_s`` of frames from the first one in which both shoulders are tracked
    (with ``normalize``, ``projection`` and ``origin`` as there), and those frames wait for
    it; frames before that one have no body frame yet and come out as NaN at once.

    Parameters
    ----------
    body : BodyFrame, optional
        The body frame; None to measure it on the warm-up.
    fps : float
        The frames' rate, frames per second.
    warmup_s : float, default 3.0
        How much of the stream the body frame is measured on, in seconds (without ``body``).
        If it cannot be measured there (a hand, or in 3D the trunk, not yet tracked), the
        frames wait another ``warmup_s``, up to 60 s, then `push` raises.
    normalize, projection, origin : str
        `attend`'s options, for the warm-up's measurement.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit.io import BodyFrame, LiveAttention
    >>> body = BodyFrame("image", None, 40.0, "shoulder_width", "px")
    >>> live = LiveAttention(body, fps=30.0)
    >>> frame = {"left_shoulder": [[120.0, 100.0]], "right_shoulder": [[80.0, 100.0]],
    ...          "left_wrist": [[140.0, 60.0]], "right_wrist": [[60.0, 140.0]]}
    >>> live.push(frame).tolist()   # (frames, arms, dims), in shoulder widths
    [[[1.0, -1.0], [-1.0, 1.0]]]
    """

    def __init__(
        self,
        body: BodyFrame | None = None,
        *,
        fps: float,
        warmup_s: float = 3.0,
        normalize: str | None = "shoulder_width",
        projection: str = "frontal",
        origin: str = "per_frame",
    ) -> None:
        check_positive(fps, "fps")
        check_positive(warmup_s, "warmup_s")
        if normalize is not None:
            check_choice(normalize, "normalize", ("shoulder_width", "arm_length"))
        check_choice(projection, "projection", ("frontal", "3d"))
        check_choice(origin, "origin", ("per_frame", "mean"))
        if body is not None and not isinstance(body, BodyFrame):
            raise ParameterError(f"body: expected a BodyFrame, got {type(body).__name__}")
        self._body = body
        self._fps = float(fps)
        self._warmup = max(1, math.ceil(warmup_s * fps))
        self._normalize, self._projection, self._origin = normalize, projection, origin
        self._held: list[dict[str, FloatArray]] = []  # chunks waiting for the body frame
        self._n_held = 0
        self._next_try = self._warmup

    @property
    def body_frame(self) -> BodyFrame | None:
        """The body frame in use; None while the warm-up measures it."""
        return self._body

    @property
    def n_dims(self) -> int | None:
        """The hands' dimensions out (2 in the image or frontal frame); None before known."""
        return None if self._body is None else self._body.n_dims_out

    def _dims_out(self, n_dims_in: int) -> int:
        """The dimensions out for frames of ``n_dims_in`` (before the body frame is known)."""
        if self._body is not None:
            return self._body.n_dims_out
        return 3 if n_dims_in == 3 and self._projection == "3d" else 2

    def push(self, frames: Mapping[str, object]) -> FloatArray:
        """The ``(n, 2, n_dims)`` left and right hands of the frames now in the body frame.

        Parameters
        ----------
        frames : mapping of str to array of shape (n, n_dims_in)
            Per role, its positions in the ``n`` new frames (NaN where untracked): every
            role of ``LIVE_ROLES``, and for a 3D warm-up any of ``hip_centre``,
            ``left_hip``, ``right_hip``, ``head``. Every array has the same shape.

        Returns
        -------
        ndarray of shape (m, 2, n_dims)
            The frames now mapped, in order: ``m = n`` once the body frame is known; during
            the warm-up fewer (none while held), then all the held ones at once.

        Raises
        ------
        ParameterError
            A role missing or of the wrong shape (named), or the warm-up could not measure
            the body in 60 s of frames (why).
        """
        chunk = _checked(frames, self._body)
        if self._body is not None:
            return self._apply(chunk)
        return self._warm(chunk)

    def flush(self) -> FloatArray:
        """The frames still held for the warm-up: measured on what there is, or NaN.

        The end of the stream ends the warm-up early: the body frame is measured on the
        frames held; if it cannot be, they come out as NaN (no body frame to put them in).
        The stream can go on after a flush; a body frame measured stays.
        """
        if self._body is not None or not self._held:
            return np.zeros((0, 2, self.n_dims or 2))
        held = self._take_held()
        try:
            self._body = self._measure(held)
        except ParameterError:
            shape = held["left_shoulder"].shape
            return np.full((shape[0], 2, self._dims_out(shape[1])), np.nan)
        return self._apply(held)

    def _apply(self, chunk: Mapping[str, FloatArray]) -> FloatArray:
        body = self._body
        assert body is not None
        origin = body.origin(chunk["left_shoulder"], chunk["right_shoulder"])
        hands = [body.apply(chunk[f"{arm}_wrist"], origin) for arm in ("left", "right")]
        return np.stack(hands, axis=1)

    def _warm(self, chunk: dict[str, FloatArray]) -> FloatArray:
        n, n_dims_in = chunk["left_shoulder"].shape
        before = np.zeros((0, 2, self._dims_out(n_dims_in)))
        if not self._held:
            # frames before the first with both shoulders have no body frame: NaN now
            seen = np.isfinite(chunk["left_shoulder"] + chunk["right_shoulder"]).all(axis=1)
            first = int(np.argmax(seen)) if seen.any() else n
            before = np.full((first, 2, self._dims_out(n_dims_in)), np.nan)
            chunk = {role: v[first:] for role, v in chunk.items()}
            if first == n:
                return before
        self._held.append(chunk)
        self._n_held += len(chunk["left_shoulder"])
        if self._n_held < self._next_try:
            return before
        held = self._take_held()
        # measured on the first `_next_try` frames held, whatever the chunks: the same
        # body frame for any chunking
        while self._body is None and len(held["left_shoulder"]) >= self._next_try:
            try:
                self._body = self._measure({r: v[: self._next_try] for r, v in held.items()})
            except ParameterError as exc:
                if self._next_try >= MAX_WARMUP_S * self._fps:
                    raise ParameterError(
                        f"frames: could not measure the body on the first {MAX_WARMUP_S:.0f} "
                        f"s of frames with shoulders: {exc}"
                    ) from None
                self._next_try += self._warmup
        if self._body is None:
            self._held, self._n_held = [held], len(held["left_shoulder"])
            return before
        return np.concatenate([before, self._apply(held)])

    def _take_held(self) -> dict[str, FloatArray]:
        roles = self._held[0].keys()
        held = {role: np.concatenate([c[role] for c in self._held]) for role in roles}
        self._held, self._n_held = [], 0
        return held

    def _measure(self, held: Mapping[str, FloatArray]) -> BodyFrame:
        roles = tuple(held)
        positions = np.stack([held[role] for role in roles], axis=1)
        n = positions.shape[0]
        units = "px" if positions.shape[2] == 2 else "m"
        times = np.arange(n) / self._fps
        tracking = Tracking(positions, times, self._fps, roles, units, "live warm-up", "live")
        attention = attend(
            tracking,
            endpoint="wrist",
            normalize=self._normalize,
            projection=self._projection,
            origin=self._origin,
        )
        assert attention.body_frame is not None
        return attention.body_frame


def _checked(frames: Mapping[str, object], body: BodyFrame | None) -> dict[str, FloatArray]:
    """The frames' roles as float arrays of one ``(n, d)`` shape, checked."""
    if not isinstance(frames, Mapping):
        raise ParameterError(
            f"frames: expected a mapping of role to array, got {type(frames).__name__}"
        )
    missing = [role for role in LIVE_ROLES if role not in frames]
    if missing:
        raise ParameterError(f"frames: expected the roles {list(LIVE_ROLES)}, got no {missing[0]}")
    unknown = [role for role in frames if role not in LIVE_ROLES + UP_ROLES]
    if unknown:
        raise ParameterError(
            f"frames: expected roles among {list(LIVE_ROLES + UP_ROLES)}, got {unknown[0]!r}"
        )
    chunk = {role: np.asarray(frames[role], dtype=np.float64) for role in frames}
    shape = chunk["left_shoulder"].shape
    for role, value in chunk.items():
        if value.ndim != 2 or value.shape != shape or shape[1] not in (2, 3):
            raise ParameterError(
                f"frames[{role!r}]: expected an (n, 2) or (n, 3) array like the left "
                f"shoulder's {shape}, got shape {value.shape}"
            )
        if np.isinf(value).any():
            raise ParameterError(f"frames[{role!r}]: expected finite positions or NaN, got inf")
    if body is not None and shape[1] != body.n_dims_in:
        raise ParameterError(
            f"frames: expected {body.n_dims_in}-D positions for this body frame, got {shape[1]}-D"
        )
    return chunk
