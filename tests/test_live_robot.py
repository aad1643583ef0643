"""The torso following a live stream (`primimit.LiveImitation`) against the batch imitation.

The batch reference is ``primimit imitate``'s pipeline on the decoder: each hand classified
whole, reconstructed (scaled, blended over `IMITATE_BLEND` frames, NaN where the tracker
lost the hand), retargeted and actuated in one rollout.
"""

from __future__ import annotations

import numpy as np
import pytest

import primimit
from primimit import LiveImitation, PrimitiveSet, Stream, StreamConfig, synth
from primimit.reconstruction import IMITATE_BLEND
from primimit.robot.retarget import PerformerProportions, RobotProportions

ARMS = ("left", "right")


def _extent(hands: dict[str, np.ndarray]) -> float:
    ranges = []
    for x in hands.values():
        finite = x[np.isfinite(x).all(axis=1)]
        hi, lo = np.percentile(finite, [98.0, 2.0], axis=0)
        ranges.append(float(np.max(hi - lo)))
    return max(ranges)


@pytest.fixture(scope="module")
def motion() -> synth.Motion:
    return synth.test_motion("roof_circular", seed=0)


def _hands(motion: synth.Motion) -> dict[str, np.ndarray]:
    return {arm: np.asarray(motion.endpoints[arm]) for arm in ARMS}


def _batch(motion: synth.Motion) -> primimit.Imitation:
    hands, ps = _hands(motion), PrimitiveSet.default()
    extent = _extent(hands)
    paths = {}
    for arm in ARMS:
        c = primimit.classify(hands[arm], ps, mode="decoder", extent=extent, arm=arm, nan="split")
        path = primimit.reconstruct(
            hands[arm], c, ps, mode="scaled", step_length=1.0, blend=IMITATE_BLEND
        )
        path[~np.isfinite(hands[arm]).all(axis=1)] = np.nan
        paths[arm] = path
    torso = primimit.Torso(engine="articulated")
    via = primimit.retarget(
        paths, PerformerProportions.from_motion(motion), RobotProportions.from_torso(torso)
    )
    return primimit.actuate(via, fps=motion.fps, torso=torso)


def _live(
    motion: synth.Motion, *, max_lag_s: float, delay_s: float, chunk: int
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], list[int]]:
    hands, ps = _hands(motion), PrimitiveSet.default()
    extent, fps = _extent(hands), float(motion.fps)
    config = StreamConfig(max_lag_s=max_lag_s)
    streams = {arm: Stream(ps, config=config, fps=fps, extent=extent, arm=arm) for arm in ARMS}
    robot = LiveImitation(
        PerformerProportions.from_motion(motion),
        fps=fps,
        delay_s=delay_s,
        torso=primimit.Torso(engine="articulated"),
    )
    played = []
    for a in range(0, len(hands["left"]), chunk):
        rows = {arm: hands[arm][a : a + chunk] for arm in ARMS}
        decisions = [d for arm in ARMS for d in streams[arm].push_decisions(rows[arm])]
        played.append(robot.push(rows, decisions))
    decisions = [d for arm in ARMS for d in streams[arm].flush_decisions()]
    played.append(robot.push({arm: np.zeros((0, 2)) for arm in ARMS}, decisions))
    played.append(robot.flush())
    done = [p for p in played if p is not None]
    out = {arm: np.concatenate([p.imitation.hand_positions[arm] for p in done]) for arm in ARMS}
    used = {arm: np.concatenate([p.reconstructed[arm] for p in done]) for arm in ARMS}
    return out, used, [p.first_frame for p in done]


def _rms_cm(a: np.ndarray, b: np.ndarray) -> float:
    return float(100 * np.sqrt(np.nanmean(np.sum((a - b) ** 2, axis=1))))


def test_with_a_lag_past_the_recording_the_live_robot_is_the_batch_imitation(
    motion: synth.Motion,
) -> None:
    batch = _batch(motion)
    hands, used, firsts = _live(motion, max_lag_s=1e4, delay_s=1e4, chunk=50)
    assert firsts == [0]  # everything played at the end, in one rollout
    for arm in ARMS:
        assert hands[arm].shape == batch.hand_positions[arm].shape
        assert _rms_cm(hands[arm], batch.hand_positions[arm]) < 0.01
        assert used[arm].mean() > 0.5  # most frames came from final segments


def test_one_frame_at_a_time_the_robot_plays_late_and_continuously(
    motion: synth.Motion,
) -> None:
    batch = _batch(motion)
    delay_s = 2.0
    hands, used, firsts = _live(motion, max_lag_s=1.0, delay_s=delay_s, chunk=1)
    n = len(batch.hand_positions["left"])
    lag = int(np.ceil(delay_s * motion.fps))
    assert firsts[0] == 0 and firsts[1] == 1 and len(firsts) == n - lag + 1
    for arm in ARMS:
        assert hands[arm].shape == batch.hand_positions[arm].shape
        # what the segments not yet final when played cost (docs/live.md measures it)
        assert _rms_cm(hands[arm], batch.hand_positions[arm]) < 3.0
        # no jump between rollouts or where a segment's reconstruction takes over
        steps = np.linalg.norm(np.diff(hands[arm], axis=0), axis=1)
        batch_steps = np.linalg.norm(np.diff(batch.hand_positions[arm], axis=0), axis=1)
        assert steps.max() < batch_steps.max() + 0.01
        assert 0.2 < used[arm].mean() < 1.0


def test_a_rollout_of_a_streams_next_frames_goes_on_from_the_last_one() -> None:
    # the spline the targets follow is the whole rollout's when the frames come with one
    # before and two after: chunks of 1, 5 and 30 frames against one rollout
    torso = primimit.Torso(engine="articulated")
    t = np.linspace(0, 3, 91)[:, None]
    sh = torso.shoulder_positions()
    wave = 0.08 * np.hstack([0 * t, np.sin(4 * t), np.cos(4 * t)])
    via = {arm: sh[arm] + [0.35, 0.0, -0.1] + wave for arm in ARMS}
    whole = primimit.actuate(via, fps=30.0, torso=torso)
    n = len(t)
    for chunk in (1, 5, 30):
        robot, rows = primimit.Torso(engine="articulated"), []
        for a in range(0, n, chunk):
            b, lo = min(n, a + chunk), max(0, a - 1)
            part = {arm: v[lo : min(n, b + 2)] for arm, v in via.items()}
            out = primimit.actuate(
                part, fps=30.0, torso=robot, from_current=a > 0, start_frame=a - lo, frames=b - a
            )
            assert out.joint_angles.shape == (b - a, 20)
            rows.append(out.hand_positions["left"])
        hands = np.concatenate(rows)
        assert _rms_cm(hands, whole.hand_positions["left"]) < 0.3, chunk


def test_bad_input_is_refused_naming_what(motion: synth.Motion) -> None:
    performer = PerformerProportions.from_motion(motion)
    robot = LiveImitation(
        performer, fps=30.0, delay_s=1.0, torso=primimit.Torso(engine="articulated")
    )
    with pytest.raises(primimit.ParameterError, match="hands"):
        robot.push({"left": np.zeros((1, 2))})
    with pytest.raises(primimit.ShapeError, match="hands"):
        robot.push({"left": np.zeros((2, 2)), "right": np.zeros((1, 2))})
    with pytest.raises(primimit.ParameterError, match="decisions"):
        robot.push({arm: np.zeros((1, 2)) for arm in ARMS}, ["not a decision"])  # type: ignore[list-item]
    with pytest.raises(primimit.ParameterError, match="delay_s"):
        LiveImitation(performer, fps=30.0, delay_s=-1.0)
    with pytest.raises(primimit.ParameterError, match="start_frame"):
        primimit.actuate({arm: np.zeros((3, 3)) for arm in ARMS}, fps=30.0, start_frame=3)
    with pytest.raises(primimit.ParameterError, match="frames"):
        primimit.actuate(
            {arm: np.zeros((3, 3)) for arm in ARMS}, fps=30.0, start_frame=1, frames=3
        )


def test_the_kept_rows_stay_bounded(motion: synth.Motion) -> None:
    performer = PerformerProportions.from_motion(motion)
    robot = LiveImitation(
        performer,
        fps=30.0,
        delay_s=0.5,
        history_s=1.0,
        torso=primimit.Torso(engine="articulated"),
    )
    rest = performer.shoulders["left"] + np.array([20.0, 40.0])
    for _ in range(300):
        robot.push({arm: rest[None, :] for arm in ARMS})
    assert robot.received == 300 and robot.played == 300 - 15
    assert robot._tracked["left"].shape[0] <= 15 + 30 + 1


def test_targets_out_of_reach_warn_once_and_are_counted(motion: synth.Motion) -> None:
    performer = PerformerProportions.from_motion(motion)
    robot = LiveImitation(
        performer, fps=30.0, delay_s=0.1, torso=primimit.Torso(engine="articulated")
    )
    far = performer.shoulders["left"] + 10 * performer.arm_length["left"] * np.array([1.0, 0.0])
    near = performer.shoulders["left"] + np.array([20.0, 40.0])

    def play() -> None:
        for k in range(40):
            hands = far if 10 <= k < 20 else near
            robot.push({arm: hands[None, :] for arm in ARMS})
        robot.flush()

    with pytest.warns(primimit.PrimimitWarning, match="unreachable_frames") as caught:
        play()
    assert len([w for w in caught if "reach" in str(w.message)]) == 1
    assert robot.unreachable_frames["left"] == 10 and robot.unreachable_frames["right"] == 10
