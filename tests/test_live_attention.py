"""LiveAttention: `attend` frame by frame, bit for bit, for any chunking; its warm-up."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tracking_fixtures as FX
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit.attention import Attention, attend
from primimit.errors import ParameterError
from primimit.io import LIVE_ROLES, BodyFrame, LiveAttention, Tracking, clean, read_tracking

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"


def _kinect(n: int = 150, seed: int = 0) -> Tracking:
    skeleton = FX.kinect_skeleton(n, seed)
    # the performer steps sideways and sways: a per-frame origin matters
    t = np.arange(n) / 30.0
    skeleton[:, :, 0] += 0.2 * np.sin(t)[:, None]
    names = tuple(FX.KINECT_JOINTS)
    return Tracking(skeleton, t, 30.0, names, "m", "kinect fixture", "kinect")


def _image(n: int = 120) -> Tracking:
    joints = FX.image_pose(n)
    names = ("left_shoulder", "right_shoulder", "left_wrist", "right_wrist", "left_hip")
    positions = np.stack([joints[k] for k in names], axis=1)
    positions[:, :, 0] += np.linspace(0.0, 40.0, n)[:, None]  # walks across the image
    positions[[7, 30, 31], 0] = np.nan  # the left shoulder lost: NaN hands there
    return Tracking(positions, np.arange(n) / 30.0, 30.0, names, "px", "image fixture", "table")


def _frames(rec: Tracking, att: Attention) -> dict[str, np.ndarray]:
    """The recording's frames as LiveAttention reads them: shoulders and chosen hands."""
    roles = att.joints
    frames = {r: rec.joint(roles[r]) for r in ("left_shoulder", "right_shoulder")}
    for arm in ("left", "right"):
        frames[f"{arm}_wrist"] = rec.joint(roles[f"{arm}_{att.endpoint_joints[arm]}"])
    for role in ("hip_centre", "head"):
        if role in roles:
            frames[role] = rec.joint(roles[role])
    return frames


def _live(live: LiveAttention, frames: dict[str, np.ndarray], cuts: list[int]) -> np.ndarray:
    n = len(frames["left_shoulder"])
    edges = [0, *sorted({c % (n + 1) for c in cuts}), n]
    pairs = itertools.pairwise(edges)
    parts = [live.push({r: v[a:b] for r, v in frames.items()}) for a, b in pairs]
    return np.concatenate([*parts, live.flush()])


def _batch(att: Attention) -> np.ndarray:
    return np.stack([att.endpoints["left"], att.endpoints["right"]], axis=1)


@pytest.mark.parametrize("options", [{}, {"projection": "3d"}, {"origin": "mean"}])
@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(0, 200), max_size=8))
def test_known_body_frame_gives_attends_bits_for_any_chunking(
    options: dict[str, Any], cuts: list[int]
) -> None:
    rec = _kinect()
    att = attend(rec, **options)
    assert att.body_frame is not None
    out = _live(LiveAttention(att.body_frame, fps=30.0), _frames(rec, att), cuts)
    assert np.array_equal(out, _batch(att), equal_nan=True)


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(0, 200), max_size=8))
def test_image_frames_with_lost_shoulders_are_nan_as_in_attend(cuts: list[int]) -> None:
    rec = _image()
    att = attend(rec)
    assert att.body_frame is not None
    out = _live(LiveAttention(att.body_frame, fps=30.0), _frames(rec, att), cuts)
    assert np.isnan(out[[7, 30, 31]]).all()
    assert np.array_equal(out, _batch(att), equal_nan=True)


def test_body_frame_rebuilds_the_endpoints() -> None:
    rec = _kinect()
    att = attend(rec)
    body = att.body_frame
    assert body is not None
    assert (body.frame, body.units, body.scale) == (att.frame, att.units, att.scale)
    assert (body.n_dims_in, body.n_dims_out) == (3, 2)
    origin = body.origin(_frames(rec, att)["left_shoulder"], _frames(rec, att)["right_shoulder"])
    assert np.array_equal(origin, att.shoulder_centre)


@settings(max_examples=15, deadline=None)
@given(cuts=st.lists(st.integers(0, 200), max_size=6))
def test_warm_up_measures_the_body_on_its_first_frames(cuts: list[int]) -> None:
    rec = _kinect(150)
    att = attend(rec)
    frames = _frames(rec, att)
    for role in LIVE_ROLES[:2]:
        frames[role][:10] = np.nan  # no shoulders at first: NaN out, not held
    live = LiveAttention(fps=30.0, warmup_s=1.0)
    out = _live(live, frames, cuts)
    body = live.body_frame
    assert body is not None
    assert out.shape == (150, 2, 2)
    assert np.isnan(out[:10]).all()
    # measured on frames 10..39 alone, the 3D body axes and the scale are the whole
    # recording's within the fixture's tracker noise
    assert body.frame == "frontal"
    assert body.scale == pytest.approx(att.scale, rel=0.02)
    assert att.body_frame is not None and att.body_frame.matrix is not None
    assert body.matrix is not None
    assert np.allclose(body.matrix, att.body_frame.matrix, atol=0.02)
    origin = body.origin(frames["left_shoulder"], frames["right_shoulder"])
    expected = np.stack([body.apply(frames[f"{a}_wrist"], origin) for a in ("left", "right")], 1)
    assert np.array_equal(out, expected, equal_nan=True)


def test_warm_up_holds_frames_until_measured_then_releases_them_in_order() -> None:
    rec = _image(120)
    att = attend(rec)
    frames = _frames(rec, att)
    live = LiveAttention(fps=30.0, warmup_s=1.0)
    sizes = [len(live.push({r: v[k : k + 1] for r, v in frames.items()})) for k in range(120)]
    assert sizes[:29] == [0] * 29  # held for the 30-frame warm-up
    assert sizes[29] == 30
    assert sizes[30:] == [1] * 90
    assert len(live.flush()) == 0


def test_warm_up_that_cannot_measure_waits_then_says_why() -> None:
    rec = _image(120)
    frames = _frames(rec, attend(rec))
    frames["right_wrist"][:] = np.nan  # a hand never tracked: attend cannot pick it
    live = LiveAttention(fps=10.0, warmup_s=5.0)
    assert len(live.push({r: v[:100] for r, v in frames.items()})) == 0
    assert live.body_frame is None
    long = {r: np.repeat(v[:1], 600, axis=0) for r, v in frames.items()}
    with pytest.raises(ParameterError, match="could not measure the body on the first 60 s"):
        live.push(long)


def test_flush_ends_the_warm_up_early_or_gives_nan() -> None:
    rec = _image(120)
    frames = _frames(rec, attend(rec))
    live = LiveAttention(fps=30.0, warmup_s=10.0)
    assert len(live.push({r: v[:50] for r, v in frames.items()})) == 0
    out = live.flush()
    assert out.shape == (50, 2, 2)
    assert live.body_frame is not None and np.isfinite(out[8:30]).all()
    frames["left_wrist"][:] = np.nan
    never = LiveAttention(fps=30.0, warmup_s=10.0)
    never.push({r: v[:50] for r, v in frames.items()})
    assert np.isnan(never.flush()).all()


def test_bad_frames_are_typed_errors_naming_the_role() -> None:
    body = BodyFrame("image", None, 40.0, "shoulder_width", "px")
    live = LiveAttention(body, fps=30.0)
    ok = {role: np.zeros((2, 2)) for role in LIVE_ROLES}
    with pytest.raises(ParameterError, match="got no right_wrist"):
        live.push({r: v for r, v in ok.items() if r != "right_wrist"})
    with pytest.raises(ParameterError, match=r"frames\['left_wrist'\]: expected an \(n, 2\)"):
        live.push({**ok, "left_wrist": np.zeros((3, 2))})
    with pytest.raises(ParameterError, match="expected 2-D positions for this body frame"):
        live.push({role: np.zeros((2, 3)) for role in LIVE_ROLES})
    with pytest.raises(ParameterError, match="got 'nose'"):
        live.push({**ok, "nose": np.zeros((2, 2))})
    with pytest.raises(ParameterError, match="got inf"):
        live.push({**ok, "left_shoulder": np.full((2, 2), np.inf)})
    with pytest.raises(ParameterError, match="fps"):
        LiveAttention(body, fps=0.0)
    with pytest.raises(ParameterError, match="body: expected a BodyFrame"):
        LiveAttention("image", fps=30.0)  # type: ignore[arg-type]


def test_real_kinect_recording_frame_by_frame() -> None:
    files = sorted(DATA.glob("*.csv"))
    if not files:
        pytest.skip(f"MSRC-12 data not found at {DATA}")
    rec, _ = clean(read_tracking(files[0]))
    att = attend(rec)
    assert att.body_frame is not None
    frames = _frames(rec, att)
    out = _live(LiveAttention(att.body_frame, fps=rec.fps), frames, list(range(0, 2000, 37)))
    assert np.array_equal(out, _batch(att), equal_nan=True)
