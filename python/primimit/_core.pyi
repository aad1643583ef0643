from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "MATCH_MAX_LENGTH",
    "DecoderModel",
    "DecoderStream",
    "Gains",
    "PrimitiveBank",
    "RolloutOptions",
    "TorsoSim",
    "__version__",
    "best_response",
    "decoder_defaults",
    "encode",
    "instruction_sets",
    "match_distances",
    "responses",
    "segment",
    "stream_defaults",
    "stream_steps",
]

__version__: str

def encode(trajectory: npt.NDArray[np.float64], min_step: float) -> npt.NDArray[np.float64]: ...
def instruction_sets() -> list[str]: ...

@final
class PrimitiveBank:
    def __new__(cls, descriptions: list[npt.NDArray[np.float64]]) -> PrimitiveBank: ...
    def with_scales(self, scales: npt.NDArray[np.float64]) -> PrimitiveBank: ...
    def __len__(self) -> int: ...

def best_response(
    trajectory: npt.NDArray[np.float64],
    bank: PrimitiveBank,
    min_step: float,
    kernel: str,
    threads: int,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...
def responses(
    trajectory: npt.NDArray[np.float64],
    bank: PrimitiveBank,
    min_step: float,
    kernel: str,
    threads: int,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...
def segment(
    best: npt.NDArray[np.int64],
    response: npt.NDArray[np.float64],
    threshold: float,
) -> tuple[
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
]: ...
def decoder_defaults() -> tuple[
    float, float, float, int, int, float, tuple[float, float], float, float, float, float
]: ...

_F = npt.NDArray[np.float64]
_I = npt.NDArray[np.int64]
_Edge = tuple[int, int, float]

@final
class DecoderModel:
    def __new__(
        cls,
        bank: PrimitiveBank,
        groups: list[int],
        kappa: float,
        segment_cost: float,
        warp_cost: float,
        max_stays: int,
        max_skip: int,
        sample_step: float,
        tempo_range: tuple[float, float],
        lap: float,
        smoothing_frames: float,
        floor_sigmas: float,
        rest_radius: float,
        *,
        kernel: str = "fast",
    ) -> DecoderModel: ...
    def descriptions(self) -> tuple[list[int], list[float], list[bool], list[int]]: ...
    def n_states(self) -> int: ...
    def prepared(
        self, trajectory: _F, extent: float | None = None
    ) -> tuple[_F, _F, _I, _F, float]: ...
    def graph(
        self,
    ) -> tuple[_F, _F, _F, _F, list[int], list[int], list[int], list[_Edge], list[_Edge]]: ...
    def decode(
        self, trajectory: _F, threads: int, extent: float | None = None
    ) -> tuple[
        tuple[_I, _I, _I, _F, _F, _F],
        list[_F],
        _I,
        npt.NDArray[np.bool_],
        tuple[_I, _I, _F, _F],
    ]: ...

def stream_steps(
    trajectory: _F, smoothing_frames: float, floor_sigmas: float
) -> tuple[_F, float, float]: ...

MATCH_MAX_LENGTH: int

def match_distances(
    segments: list[npt.NDArray[np.float64]],
    descriptions: PrimitiveBank | list[npt.NDArray[np.float64]],
    length: int,
    band: int | None,
    threads: int,
) -> npt.NDArray[np.float64]: ...

@final
class Gains:
    def __new__(
        cls,
        *,
        hand_stiffness: float = ...,
        hand_damping: float = ...,
        shoulder_stiffness: float = ...,
        shoulder_damping: float = ...,
        wrist_stiffness: float = ...,
        wrist_damping: float = ...,
        waist_stiffness: float = ...,
        waist_damping: float = ...,
        neck_stiffness: float = ...,
        neck_damping: float = ...,
        joint_damping: float = ...,
        torque_limit_scale: float = ...,
        max_target_speed: float = ...,
        damping_mode: str = "track_velocity",
        gravity_compensation: bool = ...,
    ) -> Gains: ...
    @property
    def hand_stiffness(self) -> float: ...
    @property
    def hand_damping(self) -> float: ...
    @property
    def shoulder_stiffness(self) -> float: ...
    @property
    def shoulder_damping(self) -> float: ...
    @property
    def wrist_stiffness(self) -> float: ...
    @property
    def wrist_damping(self) -> float: ...
    @property
    def waist_stiffness(self) -> float: ...
    @property
    def waist_damping(self) -> float: ...
    @property
    def neck_stiffness(self) -> float: ...
    @property
    def neck_damping(self) -> float: ...
    @property
    def joint_damping(self) -> float: ...
    @property
    def torque_limit_scale(self) -> float: ...
    @property
    def max_target_speed(self) -> float: ...
    @property
    def damping_mode(self) -> str: ...
    @property
    def gravity_compensation(self) -> bool: ...

@final
class RolloutOptions:
    def __new__(
        cls,
        *,
        fps: float,
        dt_s: float,
        record: str = "frame",
        every: int = 1,
        rms_after_s: float = 0.0,
        start_at_first_target: bool = True,
        start_frame: int = 0,
        frames: int | None = None,
    ) -> RolloutOptions: ...
    @property
    def fps(self) -> float: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def record(self) -> str: ...

@final
class TorsoSim:
    def __new__(cls, stature_m: float, mass_kg: float, gravity: bool, engine: str) -> TorsoSim: ...
    def engine(self) -> str: ...
    def joint_names(self) -> list[str]: ...
    def shoulder_positions(self) -> list[list[float]]: ...
    def skeleton(self) -> dict[str, Any]: ...
    def arm_length(self) -> float: ...
    def reach(self) -> float: ...
    def joint_limits(self) -> list[list[float]]: ...
    def torque_limits(self) -> list[float]: ...
    @staticmethod
    def home_pose() -> list[float]: ...
    def reset(self) -> None: ...
    def set_state(self, joint_angles: list[float], joint_velocities: list[float]) -> None: ...
    def set_gains(self, gains: Gains) -> None: ...
    def set_dt(self, dt_s: float) -> None: ...
    def state(self) -> dict[str, Any]: ...
    def step(
        self, positions: list[list[float]], velocities: list[list[float]]
    ) -> dict[str, Any]: ...
    def rollout(
        self,
        via_left: npt.NDArray[np.float64],
        via_right: npt.NDArray[np.float64],
        gains: Gains,
        options: RolloutOptions,
        elbow_left: npt.NDArray[np.float64] | None = None,
        elbow_right: npt.NDArray[np.float64] | None = None,
    ) -> dict[str, Any]: ...

_StreamOutput = tuple[
    tuple[_I, _I, _I, _F, _F, _F],
    list[_F],
    list[_I],
    _I,
    list[tuple[int, int]],
]

@final
class DecoderStream:
    def __new__(
        cls,
        model: DecoderModel,
        max_lag_s: float,
        warmup_s: float,
        beam: float,
        fps: float,
        floor: float | None = None,
        extent: float | None = None,
    ) -> DecoderStream: ...
    def push(self, frames: _F) -> _StreamOutput: ...
    def flush(self) -> _StreamOutput: ...
    def partial(self) -> list[tuple[int, int, int, float]]: ...
    def received(self) -> int: ...
    def levels(self) -> tuple[float, float] | None: ...

def stream_defaults() -> tuple[float, float, float]: ...
