import numpy as np
import numpy.typing as npt

__all__ = ["__version__", "best_response", "encode", "responses", "segment"]

__version__: str

def encode(trajectory: npt.NDArray[np.float64], min_step: float) -> npt.NDArray[np.float64]: ...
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
def decode(
    trajectory: npt.NDArray[np.float64],
    descriptions: list[npt.NDArray[np.float64]],
    chance: npt.NDArray[np.float64],
    kappa: float,
    penalty: float,
    min_step: float,
    kernel: str,
    threads: int,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...
