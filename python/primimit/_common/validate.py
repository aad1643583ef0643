"""Coercion and checks shared by the public functions.

Every public function passes its array arguments through here first, so the messages
follow one pattern, ``param: expected X, got Y``, and name the public parameter.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from ..errors import ParameterError, ShapeError
from .arrays import ArrayLike, FloatArray

__all__ = [
    "as_float_array",
    "as_trajectory",
    "check_choice",
    "check_count",
    "check_fraction",
    "check_nonnegative",
    "check_positive",
    "check_seed",
    "first_nonfinite_frame",
    "shown",
]


def as_float_array(value: ArrayLike, name: str, *, copy: bool = True) -> FloatArray:
    """Return ``value`` as a C-contiguous float64 array, owned by the caller.

    With ``copy=False`` an input that already is C-contiguous float64 is returned as it
    is (for read-only consumers, such as the Rust kernels, which copy what they keep).

    Booleans, strings, objects and complex numbers are refused: silently turning them
    into floats would hide a mistake.
    """
    try:
        array = np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise ShapeError(f"{name}: expected a rectangular numeric array, got {exc}") from None
    if array.dtype == object:
        try:
            array = array.astype(np.float64)
        except (ValueError, TypeError):
            raise ParameterError(
                f"{name}: expected a numeric array, got dtype object with non-numeric items"
            ) from None
    if array.dtype.kind not in "iuf":
        raise ParameterError(f"{name}: expected a numeric array, got dtype {array.dtype}")
    if not copy and array.dtype == np.float64 and array.flags.c_contiguous:
        return array
    return np.array(array, dtype=np.float64, order="C", copy=True)


def first_nonfinite_frame(array: FloatArray) -> int | None:
    """Index along axis 0 of the first row holding NaN or infinity, or None."""
    if np.isfinite(array).all():  # the common case, one pass without temporaries per row
        return None
    bad = ~np.isfinite(array.reshape(array.shape[0], -1)).all(axis=1)
    hits = np.flatnonzero(bad)
    return int(hits[0]) if hits.size else None


def as_trajectory(
    value: ArrayLike,
    name: str = "trajectory",
    *,
    dims: Iterable[int] = (2, 3),
    min_frames: int = 2,
    allow_nan: bool = False,
    copy: bool = True,
) -> FloatArray:
    """Coerce a ``(n_frames, n_dims)`` trajectory to float64 and check it.

    Parameters
    ----------
    value : array_like of shape (n_frames, n_dims)
        The trajectory.
    name : str
        The public parameter name used in messages.
    dims : iterable of int
        Accepted values of ``n_dims``.
    min_frames : int
        Fewest frames accepted.
    allow_nan : bool
        Accept NaN rows (dropped tracker frames); infinities are always refused.
    copy : bool
        As in :func:`as_float_array`.

    Raises
    ------
    ShapeError
        Wrong number of dimensions, wrong ``n_dims`` or too few frames.
    ParameterError
        Non-numeric data, or non-finite values (the message names the first bad frame).
    """
    array = as_float_array(value, name, copy=copy)
    allowed = tuple(dims)
    if array.ndim != 2:
        raise ShapeError(
            f"{name}: expected a 2-d array of shape (n_frames, n_dims), got shape {array.shape}"
        )
    if array.shape[1] not in allowed:
        choices = " or ".join(str(d) for d in allowed)
        raise ShapeError(f"{name}: expected n_dims {choices}, got shape {array.shape}")
    if array.shape[0] < min_frames:
        raise ShapeError(f"{name}: expected at least {min_frames} frames, got shape {array.shape}")
    checked = np.where(np.isnan(array), 0.0, array) if allow_nan else array
    frame = first_nonfinite_frame(checked)
    if frame is not None:
        raise ParameterError(
            f"{name}: expected finite values, got {array[frame].tolist()} at frame {frame}"
        )
    return array


def shown(value: object) -> str:
    """``repr(value)`` for a message, short even for an integer of thousands of digits.

    ``repr`` of an integer past 4,300 digits raises ``ValueError``; one of hundreds of
    digits would fill the terminal.

    Examples
    --------
    >>> shown(2**64), shown(10**400), shown("x" * 100)[-5:]
    ('18446744073709551616', 'an integer of about 401 digits', 'xx...')
    """
    if isinstance(value, int | np.integer) and abs(int(value)).bit_length() > 100:
        digits = int(abs(int(value)).bit_length() * math.log10(2)) + 1
        return f"an integer of about {digits} digits"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def check_positive(value: float, name: str, *, maximum: float | None = None) -> float:
    """Return ``value`` as float if it is finite, > 0 and at most ``maximum``, else raise.

    Examples
    --------
    >>> check_positive(1e308, "step_length", maximum=1e9)
    Traceback (most recent call last):
    ...
    primimit.errors.ParameterError: step_length: expected a number in (0, 1e+09], got 1e+308
    """
    number = _as_real(value, name)
    if maximum is not None and not 0.0 < number <= maximum:
        raise ParameterError(f"{name}: expected a number in (0, {maximum:g}], got {shown(value)}")
    if not number > 0.0:
        raise ParameterError(f"{name}: expected a finite number > 0, got {shown(value)}")
    return number


def check_nonnegative(value: float, name: str, *, maximum: float | None = None) -> float:
    """Return ``value`` as float if it is finite, >= 0 and at most ``maximum``, else raise."""
    number = _as_real(value, name)
    if maximum is not None and not 0.0 <= number <= maximum:
        raise ParameterError(f"{name}: expected a number in [0, {maximum:g}], got {shown(value)}")
    if not number >= 0.0:
        raise ParameterError(f"{name}: expected a finite number >= 0, got {shown(value)}")
    return number


def check_fraction(value: float, name: str) -> float:
    """Return ``value`` as float if it lies in (0, 1], else raise ParameterError."""
    number = _as_real(value, name)
    if not 0.0 < number <= 1.0:
        raise ParameterError(f"{name}: expected a number in (0, 1], got {shown(value)}")
    return number


def check_seed(seed: int | None, name: str = "seed") -> int | None:
    """Return ``seed`` if it is None or an integer >= 0, else raise ParameterError.

    NumPy's own refusal of a negative seed is a bare ``ValueError`` from deep inside
    ``default_rng``/``SeedSequence``, naming no parameter.
    """
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"{name}: expected None or an integer >= 0, got {shown(seed)}")
    return int(seed)


def check_count(value: int, name: str, *, minimum: int = 0, maximum: int | None = None) -> int:
    """Return ``value`` as int if it is an integer in ``[minimum, maximum]``, else raise.

    Booleans and floats are refused (``2.0`` frames is a mistake, not 2), and so is any
    integer past ``maximum``, before it reaches NumPy or Rust: ``threads=2**64`` or
    ``length=2**63`` would otherwise surface as ``OverflowError`` or ``IndexError``.

    Raises
    ------
    ParameterError
        ``name: expected an integer in [minimum, maximum], got value``.

    Examples
    --------
    >>> check_count(3, "glitch_window", minimum=1, maximum=1000)
    3
    >>> check_count(2**40, "threads", maximum=1024)
    Traceback (most recent call last):
    ...
    primimit.errors.ParameterError: threads: expected an integer in [0, 1024], got 1099511627776
    """
    integer = not isinstance(value, bool) and isinstance(value, int | np.integer)
    if not (integer and minimum <= value and (maximum is None or value <= maximum)):
        expected = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ParameterError(f"{name}: expected an integer {expected}, got {shown(value)}")
    return int(value)


def check_choice(value: str, name: str, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise ParameterError."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        listed = ", ".join(repr(c) for c in options)
        raise ParameterError(f"{name}: expected one of {listed}, got {shown(value)}")
    return value


def _as_real(value: float, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(f"{name}: expected a real number, got {shown(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer past the double range
        number = np.inf
    if not np.isfinite(number):
        raise ParameterError(f"{name}: expected a finite number, got {shown(value)}")
    return number
