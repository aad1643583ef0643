"""Issue 22, item 10: the smaller cases, each a wrong message or a wrong result.

A 1e-320-scaled input failed with "min_step: ... got NaN" (``min_step`` was not passed) and
``match`` with "got [inf, inf]"; a BVH ``Frame Time: 1e308`` and an fps of 5e-324 were
refused without naming the file; a NaN in a set's provenance was saved as a bare ``NaN``
(not JSON); ``"version": true`` read as version 1; and the long MediaPipe CSV renumbered
its frames, so that frames 0 and 1e15 became neighbours.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as fx

import primimit as pm
from primimit import ParameterError, PrimitiveSet, TrackingFormatError, synth
from primimit.errors import PrimitiveSetError

CIRCLE = 100 * np.column_stack([np.cos(np.linspace(0, 6.3, 60)), np.sin(np.linspace(0, 6.3, 60))])


@pytest.mark.parametrize("scale", [1e-320, 5e-324 * 50, 1e-300])
def test_a_subnormal_input_reads_as_any_other_scale(scale: float) -> None:
    ps = PrimitiveSet.default()
    pm.classify(CIRCLE * scale, ps, mode="decoder")
    for mode in ("paper", "dtw", "calibrated"):
        assert pm.match(CIRCLE * scale, ps, mode=mode).name == pm.match(CIRCLE, ps, mode=mode).name


@pytest.mark.parametrize("frame_time", ["1e308", "5e-324"])
def test_a_bvh_clock_out_of_range_names_the_file_and_line(tmp_path: Path, frame_time: str) -> None:
    path = fx.write_bvh(tmp_path / "rig.bvh")
    lines = path.read_text().splitlines()
    at = next(k for k, line in enumerate(lines) if line.startswith("Frame Time"))
    lines[at] = f"Frame Time: {frame_time}"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TrackingFormatError, match=f"line {at + 1}: {path}$"):
        pm.read_tracking(path)


def test_a_rate_whose_clock_overflows_names_the_file(tmp_path: Path) -> None:
    table = tmp_path / "t.csv"
    table.write_text(
        "# units: px\n# fps: 5e-324\nLWrist_x,LWrist_y,RWrist_x,RWrist_y\n1,1,2,2\n1,2,2,2\n"
    )
    openpose = fx.write_openpose_file(tmp_path / "o.json")
    doc = json.loads(openpose.read_text())
    openpose.write_text(json.dumps({**doc, "fps": 5e-324}))
    for path in (table, openpose):
        with pytest.raises(TrackingFormatError, match=f"fps: .*{path}$"):
            pm.read_tracking(path)


def test_provenance_must_be_json(tmp_path: Path) -> None:
    ps = PrimitiveSet.geometric()
    for value in (math.nan, math.inf):
        with pytest.raises(ParameterError, match="provenance"):
            PrimitiveSet(ps.primitives, {"threshold": value})
    doc = ps.to_dict()
    path = tmp_path / "p.json"
    path.write_text(json.dumps({**doc, "provenance": {"x": math.nan}}))  # a bare NaN
    with pytest.raises(PrimitiveSetError, match="provenance"):
        PrimitiveSet.load(path)


def test_version_true_is_not_version_1(tmp_path: Path) -> None:
    ps = tmp_path / "p.json"
    ps.write_text(json.dumps({**PrimitiveSet.geometric().to_dict(), "version": True}))
    with pytest.raises(PrimitiveSetError, match="version"):
        PrimitiveSet.load(ps)
    motion = synth.test_motion("arm_waves", seed=0).save(tmp_path / "m.json")
    motion.write_text(json.dumps({**json.loads(motion.read_text()), "version": True}))
    with pytest.raises(TrackingFormatError, match="version"):
        synth.Motion.load(motion)


def _long_csv(path: Path, frames: list[int]) -> Path:
    full = fx.write_mediapipe_csv(path, 3, layout="long").read_text().splitlines()
    rows = [line.split(",") for line in full[3:] if line.split(",")[0] == "0"]
    lines = [*full[:2], "frame,landmark,x,y,z,visibility"]
    for frame in frames:
        lines += [",".join([str(frame), *row[2:]]) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_long_mediapipe_frame_numbers_are_the_clock(tmp_path: Path) -> None:
    rec = pm.read_tracking(_long_csv(tmp_path / "gap.csv", [0, 1, 5]), fps=10.0)
    assert rec.n_frames == 6
    tracked = np.asarray(np.isfinite(rec.positions).all(axis=2)).any(axis=1)
    assert tracked.tolist() == [True, True, False, False, False, True]
    with pytest.raises(TrackingFormatError, match="exceed the limit"):
        pm.read_tracking(_long_csv(tmp_path / "far.csv", [0, 10**15]), fps=10.0)
