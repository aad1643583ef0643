from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "MATCH_MAX_LENGTH",
    "DecoderModel",
    "DecoderStream",
    "TorsoSim",
    "__version__",
    "best_response",
    "decoder_defaults",
    "default_gains",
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
def best_response(
    trajectory: npt.NDArray[np.float64],
    descriptions: list[npt.NDArray[np.float64]],
    min_step: float,
    kernel: str,
    threads: int,
    scales: npt.NDArray[np.float64] | None = None,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...
def responses(
    trajectory: npt.NDArray[np.float64],
    descriptions: list[npt.NDArray[np.float64]],
    min_step: float,
    kernel: str,
    threads: int,
    scales: npt.NDArray[np.float64] | None = None,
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
def default_gains() -> dict[str, float]: ...
def decoder_defaults() -> tuple[
    float, float, float, int, int, float, tuple[float, float], float, float, float
]: ...

_F = npt.NDArray[np.float64]
_I = npt.NDArray[np.int64]
_Edge = tuple[int, int, float]

@final
class DecoderModel:
    def __new__(
        cls,
        descriptions: list[_F],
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
    ) -> DecoderModel: ...
    def descriptions(self) -> tuple[list[int], list[float], list[bool], list[int]]: ...
    def n_states(self) -> int: ...
    def prepared(self, trajectory: _F, extent: float | None = None) -> tuple[_F, _F, _I]: ...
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
    descriptions: list[npt.NDArray[np.float64]],
    length: int,
    band: int | None,
    threads: int,
) -> npt.NDArray[np.float64]: ...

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
    def set_gains(
        self, gains: dict[str, float], damping_mode: str, gravity_compensation: bool
    ) -> None: ...
    def set_dt(self, dt_s: float) -> None: ...
    def state(self) -> dict[str, Any]: ...
    def step(
        self, positions: list[list[float]], velocities: list[list[float]]
    ) -> dict[str, Any]: ...
    def rollout(
        self,
        via_left: npt.NDArray[np.float64],
        via_right: npt.NDArray[np.float64],
        fps: float,
        gains: dict[str, float],
        damping_mode: str,
        gravity_compensation: bool,
        dt_s: float,
        record: str,
        every: int,
        rms_after_s: float,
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
