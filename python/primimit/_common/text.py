"""Reading untrusted text files: size and line limits, UTF-8, JSON, errors naming the line.

Every file is untrusted input: its size is checked before it is read, lines are counted and
bounded in the raw bytes before they are split, and every problem is a `TrackingFormatError`
naming the file and the line (``message at line N: path``). The tracking readers
(`primimit.io`), the primitive-set files and the segment tables read through these.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np

from ..errors import TrackingFormatError
from . import limits as _limits
from .fileio import parse_json, read_bytes

__all__ = [
    "check_size",
    "check_values",
    "fail",
    "load_json",
    "read_lines",
    "read_text",
]

# The characters str.splitlines breaks a line at, as UTF-8: one byte, or several.
_SINGLE_BYTE_BREAKS = b"\n\r\x0b\x0c\x1c\x1d\x1e"
_MULTI_BYTE_BREAKS = tuple(mark.encode("utf-8") for mark in "\x85\u2028\u2029")
_SCAN_BYTES = 4 * 2**20  # bytes scanned for line breaks at a time


def fail(
    message: str, path: str | os.PathLike[str], where: str | None = None
) -> TrackingFormatError:
    """Build the error for a malformed file: ``message at <where>: <path>``."""
    location = f" at {where}" if where else ""
    return TrackingFormatError(f"{message}{location}: {os.fspath(path)}")


def check_size(path: Path, max_bytes: int | None = None) -> int:
    """Return the size of ``path`` in bytes, refusing missing, special or oversized files.

    ``max_bytes`` defaults to `primimit._common.limits.FILE_BYTES`. For a reader that hands the
    path to another library (OpenCV); the others open it with `open_regular`.
    """
    limit = _limits.FILE_BYTES if max_bytes is None else max_bytes
    try:
        info = path.stat()  # stat never blocks, even on a FIFO
    except OSError as exc:
        raise fail(f"cannot open the file ({exc.strerror})", path) from None
    if not stat.S_ISREG(info.st_mode):
        raise fail("expected a regular file", path)
    if info.st_size > limit:
        raise fail(f"file too large: expected at most {limit} bytes, got {info.st_size}", path)
    return int(info.st_size)


def check_values(n_values: int, path: Path, where: str | None = None) -> None:
    """Refuse to allocate more than `primimit._common.limits.VALUES` numbers for one recording."""
    if n_values > _limits.VALUES:
        raise fail(_limits.too_large("recording too large", n_values, _limits.VALUES), path, where)


def read_text(path: Path) -> str:
    """Read a whole text file as UTF-8 (a BOM is dropped), refusing it past the text limit."""
    return _decode(_read_text_bytes(path), path)


def _read_text_bytes(path: Path) -> bytes:
    data = read_bytes(path, max_bytes=_limits.TEXT_BYTES, stop_at=b"\x00")
    if b"\x00" in data:
        offset = data.index(b"\x00")
        line = data.count(b"\n", 0, offset) + 1
        raise fail("expected a text file, got a NUL byte", path, f"line {line}")
    return data


def _decode(data: bytes, path: Path) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise fail("expected UTF-8 text, got undecodable bytes", path, f"line {line}") from None


def _count_lines(data: bytes) -> int:
    """How many lines ``str.splitlines`` gives for ``data`` (UTF-8), in a few fast scans."""
    if len(data) < _limits.LINES:  # every break takes a byte: no need to count
        return 0
    # counted one break at a time: `translate` would copy the whole text
    single = sum(
        data.count(_SINGLE_BYTE_BREAKS[k : k + 1]) for k in range(len(_SINGLE_BYTE_BREAKS))
    )
    if b"\r" in data:
        single -= data.count(b"\r\n")
    if not data.isascii():
        single += sum(data.count(mark) for mark in _MULTI_BYTE_BREAKS)
    return single + 1


def _check_line_bytes(data: bytes, path: Path) -> None:
    """Refuse a line of more than `primimit._common.limits.LINE_BYTES` bytes, before decoding.

    A reader splits each line into cells: one line of 128 MB (a 10-million-column header)
    cost three copies of itself and its cells before any check on them. The breaks are
    found with NumPy in slices of the bytes (newlines and carriage returns), so no copy of
    the text is made and the breaks found at a time are bounded by the slice.
    """
    limit = _limits.LINE_BYTES
    if len(data) <= limit:
        return
    view = np.frombuffer(data, dtype=np.uint8)
    previous = -1  # the last break seen
    for start in range(0, len(view) + 1, _SCAN_BYTES):
        piece = view[start : start + _SCAN_BYTES]
        breaks = np.flatnonzero((piece == 0x0A) | (piece == 0x0D)) + start
        if start + len(piece) >= len(view):
            breaks = np.append(breaks, len(view))  # the end closes the last line
        lengths = np.diff(breaks, prepend=previous) - 1
        if lengths.size and lengths.max() > limit:
            at = int(np.argmax(lengths > limit))
            first = int(breaks[at] - lengths[at])  # the long line's first byte
            # its number as `str.splitlines` counts (CR LF is one break)
            line = 1 + sum(data.count(mark, 0, first) for mark in (b"\n", b"\r"))
            line -= data.count(b"\r\n", 0, first)
            raise fail(
                _limits.too_large("line too long", int(lengths[at]), limit, "bytes"),
                path,
                f"line {line}",
            )
        if breaks.size:
            previous = int(breaks[-1])


def read_lines(path: Path) -> list[str]:
    """Read a text file as in `read_text` and split it into lines, counting them first.

    Lines break where ``str.splitlines`` breaks them; more than `primimit._common.limits.LINES`
    are refused before the list is built (each line costs a Python string), and so is a
    line longer than `primimit._common.limits.LINE_BYTES`. Both are measured in the UTF-8 bytes,
    where a count is a fast scan.
    """
    data = _read_text_bytes(path)
    _check_line_bytes(data, path)
    n_lines = _count_lines(data)
    if n_lines > _limits.LINES:
        raise fail(_limits.too_large("file too long", n_lines, _limits.LINES, "lines"), path)
    return _decode(data, path).splitlines()


def load_json(path: Path) -> object:
    """Parse a JSON file; syntax errors name the line."""
    text = read_text(path)
    try:
        return parse_json(text)
    except json.JSONDecodeError as exc:
        raise fail(f"invalid JSON ({exc.msg})", path, f"line {exc.lineno}") from None
    except RecursionError:
        raise fail("invalid JSON (nested too deeply)", path) from None
