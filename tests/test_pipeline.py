"""primimit.pipeline: the glue from inputs to end-point streams."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from primimit import ParameterError, read_tracking
from primimit.pipeline import motion_streams, streams_from_file, tracking_streams


def test_motion_streams_refuses_a_recording_and_names_the_way_in(tmp_path: Path) -> None:
    # The README's quickstart said `motion = ... # or primimit.read_tracking(path)`; a
    # Tracking then failed inside with "AttributeError: 'Tracking' object has no attribute
    # 'figure'".
    from primimit import synth

    motion = synth.test_motion("arm_waves", seed=0)
    table = tmp_path / "take.npz"
    np.savez(
        table,
        positions=motion.figure,
        joint_names=np.array(motion.joint_names),
        units="px",
        fps=30.0,
    )
    recording = read_tracking(table)
    with pytest.raises(ParameterError, match=r"motion: expected a synthetic Motion, got Tracking"):
        motion_streams(recording)
    via_tracking = tracking_streams(recording)
    via_file = streams_from_file(table)
    for arm in ("left", "right"):
        np.testing.assert_array_equal(via_tracking.endpoints[arm], via_file.endpoints[arm])
    assert via_file.units == "shoulder_width" and via_file.truth == ()
