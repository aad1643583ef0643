"""The commands' errors and warnings name their flags, not the library's parameters.

The library's messages name Python parameters (``fps:``, ``pass length_unit=``,
``joints={role: name}``) for API users; inside ``primimit <command>`` the user typed
``--fps``, ``--length-unit`` or ``--joints``, and the message must say so. A file's own
entries (its ``fps`` header) are not flags and keep their names.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as FX

from primimit.cli import main

LAB = {
    "LSHO": "ShL", "RSHO": "ShR", "LELB": "ElL", "RELB": "ElR", "LWRA": "WrL", "RWRA": "WrR",
    "LFIN": "FiL", "RFIN": "FiR", "C7": "Nk", "LASI": "HpL", "RASI": "HpR",
}  # fmt: skip


def _table(path: Path, *, fps: float | None = 30.0) -> Path:
    from primimit import synth

    path = path.with_suffix(".npz")
    motion = synth.test_motion("arm_waves", seed=0)
    extra = {} if fps is None else {"fps": fps}
    np.savez(
        path,
        positions=motion.figure,
        joint_names=np.array(motion.joint_names),
        units="px",
        **extra,  # type: ignore[arg-type]
    )
    return path


def _normalized_mediapipe(path: Path) -> Path:
    """MediaPipe's normalized landmarks as its Python API gives them: no image size."""
    FX.write_mediapipe_csv(path)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(line for line in lines if not line.startswith("#")))
    return path


def _positions_only_bvh(path: Path) -> Path:
    """A BVH whose joints have position channels only, in a unit its arms do not tell."""
    positions = "CHANNELS 3 Xposition Yposition Zposition"
    text = re.sub(r"CHANNELS \d+ [^\n]*", positions, FX.bvh_text())
    text = re.sub(
        r"OFFSET (\S+) (\S+) (\S+)",
        lambda m: "OFFSET " + " ".join(f"{3 * float(v):.4f}" for v in m.groups()),
        text,
    )
    head, _, _ = text.partition("MOTION")
    n_channels = 3 * head.count("CHANNELS")
    path.write_text(
        head + "MOTION\nFrames: 40\nFrame Time: 0.0333333\n" + ("0 " * n_channels + "\n") * 40
    )
    return path


def _lab_c3d(path: Path) -> Path:
    pytest.importorskip("c3d")
    written: Path = FX.write_c3d(path.with_suffix(".c3d"), rename=LAB)
    return written


def _unknown(path: Path) -> Path:
    path.write_text("hello\n")
    return path


Make = Callable[[Path], Path]
# (command, input, options, exit status, what stderr says, what it must not say)
CASES: dict[str, tuple[str, Make, list[str], int, str, str]] = {
    "normalized mediapipe": (
        "classify", _normalized_mediapipe, [], 1,
        "error: --frame-size: expected WIDTHxHEIGHT in pixels", "frame_size",
    ),
    "openpose folder": (
        "classify", lambda p: FX.write_openpose_folder(p), [], 0,
        "warning: --fps: OpenPose JSON stores no frame rate, assuming 30; pass --fps to set it",
        "fps=",
    ),
    "table without fps": (
        "classify", lambda p: _table(p, fps=None), [], 0,
        "warning: --fps: the table has no time column and no fps entry, assuming 30; pass "
        "--fps to set it", "fps=",
    ),
    "bvh of position channels": (
        "classify", _positions_only_bvh, [], 0,
        "warning: --length-unit: cannot tell the BVH's unit", "length_unit",
    ),
    "c3d of lab names": (
        "classify", _lab_c3d, [], 1,
        "(names primimit does not know: map them with --joints ROLE=NAME,...)", "require_hands",
    ),
    "c3d of lab names, joints missing": (
        "classify", _lab_c3d, ["--joints", "left_wrist=WrL,right_wrist=WrR"], 1,
        "error: --joints: expected a joint for ['left_shoulder', 'right_shoulder']", "{role",
    ),
    "unknown format": (
        "classify", _unknown, [], 1,
        "error: cannot tell the tracking format from the file; pass --format one of", "format=",
    ),
    "bad --format": (
        "classify", _table, ["--format", "bogus"], 1,
        "error: --format: expected one of", " format:",
    ),
    "bad --fps": ("classify", _table, ["--fps", "0"], 1, "error: --fps: expected", " fps:"),
    "bad --length-unit": (
        "classify", FX.write_bvh, ["--length-unit", "0"], 1,
        "error: --length-unit: expected a finite number > 0", "length_unit",
    ),
    "bad --frame-size": (
        "classify", _normalized_mediapipe, ["--frame-size", "0x480"], 1,
        "error: --frame-size: expected WIDTHxHEIGHT, two integers > 0", "frame_size",
    ),
    "bad --threshold": (
        "classify", _table, ["--threshold", "2"], 1, "error: --threshold: expected", " threshold:",
    ),
    "bad --joints role": (
        "classify", _table, ["--joints", "foo=bar"], 1,
        "error: --joints: expected roles", " joints:",
    ),
    "bad --joints name": (
        "evaluate", _table, ["--joints", "left_wrist=bar"], 1,
        "error: --joints: expected joint names", " joints:",
    ),
    "bad --depth-m": (
        "imitate", _table, ["--depth-m", "-1", "--engine", "articulated"], 1,
        "error: --depth-m: expected a finite number >= 0", "depth_m",
    ),
    "bad --blend": (
        "imitate", _table, ["--blend", "-1", "--engine", "articulated"], 1,
        "error: --blend: expected an integer >= 0", " blend:",
    ),
    "bad --length": (
        "match", _table, ["--length", "0"], 1, "error: --length: expected", " length:",
    ),
    # a file's own entry is no flag: the message keeps the file's name for it
    "a file's fps": (
        "classify", lambda p: _table(p, fps=0.0), [], 1,
        "error: expected a positive fps, got '0.0' at the header", "--fps",
    ),
}  # fmt: skip


@pytest.mark.filterwarnings("always::primimit.errors.PrimimitWarning")
@pytest.mark.parametrize("case", CASES)
def test_messages_name_the_commands_flags(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    command, make, options, status, says, not_says = CASES[case]
    path = make(tmp_path / "input")
    argv = [command, str(path), *options]
    if command == "imitate":
        argv += ["--out", str(tmp_path / "robot")]
    assert main(argv) == status
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if says in line]
    assert lines, err
    line = lines[0]
    assert line.startswith(f"primimit {command}: {'error' if status else 'warning'}: "), err
    assert not_says not in line, line
    if status:
        assert err.count("\n") == 1, err


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--threshold", "0"], "--threshold: expected a number in (0, 1], got 0.0"),
        # NumPy's bare ValueError escaped as a traceback
        (["--seed", "-1"], "--seed: expected None or an integer >= 0, got -1"),
    ],
)
def test_demo_options_are_the_flags(
    option: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert main(["demo", *option, "--quiet", "--out", str(tmp_path)]) == 1
    assert capsys.readouterr().err == f"primimit demo: error: {message}\n"
