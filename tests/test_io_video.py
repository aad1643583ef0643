"""Video input: MediaPipe Pose over the frames of a real clip, against the shipped landmarks.

Tests that run MediaPipe skip when it is not importable (the ``video`` extra is optional and
CI does not install it); the error a missing extra gives, the format guess and the option
checks run everywhere. The clips live in ``../shared/data/video/`` (see its README for their
licenses) and are never copied into the repository.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from conftest import SHARED_DATA
from primimit import Tracking, attend, classify_body, clean, read_tracking, read_video
from primimit.errors import ParameterError, TrackingFormatError
from primimit.io import guess_format, read_mediapipe
from primimit.io._mediapipe import LANDMARKS
from primimit.io._video import UPPER_BODY, VIDEO_SUFFIXES
from primimit.primitives import PrimitiveSet

VIDEO = SHARED_DATA / "video"
CLIPS = {"tfjs_pose_1.mp4": (120, (576, 576)), "intel_asl_book.mkv": (109, (640, 480))}
HAS_MEDIAPIPE = importlib.util.find_spec("mediapipe") is not None

needs_mediapipe = pytest.mark.skipif(
    not HAS_MEDIAPIPE,
    reason="mediapipe is not installed (the optional 'video' extra: pip install "
    "'primimit[video]')",
)


def _clip(name: str) -> Path:
    path = VIDEO / name
    if not path.exists():
        pytest.skip(f"shared video clip not found at {path}")
    return path


@pytest.fixture(scope="module", params=sorted(CLIPS))
def tracked(request: pytest.FixtureRequest) -> tuple[str, Tracking]:
    """Each real clip run once through MediaPipe, all 33 landmarks."""
    if not HAS_MEDIAPIPE:
        pytest.skip("mediapipe is not installed (the optional 'video' extra)")
    name = str(request.param)
    return name, read_tracking(_clip(name), landmarks="all")


# ---------------------------------------------------------------- everywhere


def test_missing_extra_names_the_install_command(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "mediapipe", None)  # makes "import mediapipe" fail
    path = tmp_path / "clip.mp4"
    path.write_bytes(b"\x00\x00\x00\x18ftypmp42" + b"\x00" * 64)
    with pytest.raises(ImportError, match=r"pip install 'primimit\[video\]'"):
        read_tracking(path)
    with pytest.raises(ImportError, match=r"'video' extra"):
        read_video(path)


def test_missing_opencv_names_the_install_command(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    if HAS_MEDIAPIPE:
        # load mediapipe whole first: blocking cv2 under its import would leave it half
        # imported for the tests that follow
        importlib.import_module("mediapipe")
    monkeypatch.setitem(sys.modules, "cv2", None)
    with pytest.raises(ImportError, match=r"pip install 'primimit\[video\]'"):
        read_video(tmp_path / "clip.mkv")


@pytest.mark.parametrize("suffix", [*VIDEO_SUFFIXES, ".MP4"])
def test_video_suffixes_guess_video(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"clip{suffix}"
    path.write_bytes(b"\x00" * 16)
    assert guess_format(path) == "video"


@pytest.mark.parametrize(
    ("options", "name"),
    [
        ({"landmarks": "legs"}, "landmarks"),
        ({"model_complexity": 3}, "model_complexity"),
        ({"model_complexity": True}, "model_complexity"),
        ({"min_detection_confidence": 1.5}, "min_detection_confidence"),
        ({"min_tracking_confidence": -0.1}, "min_tracking_confidence"),
        ({"max_frames": 0}, "max_frames"),
        ({"fps": -30.0}, "fps"),
    ],
)
def test_options_are_checked_before_any_decoding(
    tmp_path: Path, options: dict[str, Any], name: str
) -> None:
    with pytest.raises(ParameterError, match=name):
        read_video(tmp_path / "absent.mp4", **options)


def test_upper_body_is_mediapipe_landmarks_0_to_24() -> None:
    assert LANDMARKS[:25] == UPPER_BODY
    assert UPPER_BODY[-2:] == ("LEFT_HIP", "RIGHT_HIP")
    assert {"LEFT_WRIST", "RIGHT_WRIST", "LEFT_SHOULDER", "RIGHT_SHOULDER"} <= set(UPPER_BODY)


# ---------------------------------------------------------------- with MediaPipe


def _reference(name: str) -> Tracking:
    return read_mediapipe(VIDEO / (Path(name).stem + ".mediapipe-pose.npz"))


@needs_mediapipe
def test_real_clip_wrists_match_the_shipped_landmarks(tracked: tuple[str, Tracking]) -> None:
    name, rec = tracked
    reference = _reference(name)
    n_frames, size = CLIPS[name]
    assert rec.format == "video"
    assert rec.units == "px"
    assert rec.positions.shape == (n_frames, 33, 2)
    assert rec.frame_size == size
    assert rec.fps == 30.0
    np.testing.assert_allclose(rec.timestamps_s, np.arange(n_frames) / 30.0)
    assert rec.joint_names == LANDMARKS
    for wrist in ("LEFT_WRIST", "RIGHT_WRIST"):
        error = np.linalg.norm(rec.joint(wrist) - reference.joint(wrist), axis=1)
        # measured 0.0 px mean and max on both clips (the run is deterministic); a few
        # pixels is the bar the issue sets
        assert error.mean() < 1.0, (name, wrist, error.mean())
        assert error.max() < 3.0, (name, wrist, error.max())
    confidence = rec.confidence
    assert confidence is not None
    assert ((confidence >= 0) & (confidence <= 1)).all()
    assert reference.confidence is not None
    # the shipped landmarks come from an AVX-512 host; on an AVX2 host (AMD EPYC) 110 of
    # 3960 confidences of tfjs_pose_1.mp4 differ by up to 0.004 (MediaPipe's XNNPACK
    # kernels differ per instruction set), the wrists by under the bars above
    np.testing.assert_allclose(confidence, reference.confidence, atol=1e-2)


@needs_mediapipe
def test_upper_body_default_is_the_first_25_landmarks(tracked: tuple[str, Tracking]) -> None:
    name, rec = tracked
    head = read_video(_clip(name), max_frames=12)
    assert head.joint_names == UPPER_BODY
    assert head.positions.shape == (12, 25, 2)
    # MediaPipe's landmark filter is causal, so the first frames do not depend on the rest
    np.testing.assert_allclose(head.positions, rec.positions[:12, :25], atol=1e-6)


@needs_mediapipe
def test_real_clip_cleans_attends_and_classifies(tracked: tuple[str, Tracking]) -> None:
    rec = tracked[1]
    cleaned, report = clean(rec)
    assert report.untracked_frames == 0
    attention = attend(cleaned)
    for side in ("left", "right"):
        path = attention.endpoints[side]
        assert path.shape[1] == 2
        assert np.isfinite(path).all()
    results = classify_body(attention, PrimitiveSet.default(), nan="split")
    assert sum(len(result.segments) for result in results.values()) > 0


@needs_mediapipe
def test_a_video_without_a_person_is_refused(tmp_path: Path) -> None:
    cv2 = importlib.import_module("cv2")
    path = tmp_path / "empty.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 25.0, (96, 96))
    for value in range(0, 200, 20):
        writer.write(np.full((96, 96, 3), value, dtype=np.uint8))
    writer.release()
    with pytest.raises(TrackingFormatError, match=r"missing in every frame.*empty\.avi"):
        read_video(path)


@needs_mediapipe
@pytest.mark.parametrize("content", [b"", b"not a video at all\n" * 50])
def test_a_file_that_is_not_video_is_refused(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "fake.mp4"
    path.write_bytes(content)
    with pytest.raises(TrackingFormatError, match=r"fake\.mp4"):
        read_video(path)


@needs_mediapipe
def test_a_missing_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(TrackingFormatError, match=r"absent\.mkv"):
        read_video(tmp_path / "absent.mkv")


@needs_mediapipe
@pytest.mark.filterwarnings("ignore:.*out of reach:primimit.errors.PrimimitWarning")
def test_cli_imitates_a_real_clip(tmp_path: Path) -> None:
    from primimit.cli import main

    clip = _clip("tfjs_pose_1.mp4")
    assert main(["imitate", str(clip), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "imitation.json").read_text())
    assert summary["frames"] == 120
    for side in ("left", "right"):
        assert summary["valid_segments"][side] > 0
        # measured 2.1 cm (left) and 1.5 cm (right)
        assert 0.0 < summary["tracking_rms_m"][side] < 0.05
