"""File access shared by the package: bounded reads of regular files, atomic writes.

Reading. A path is opened without blocking (``O_NONBLOCK``: a FIFO would otherwise wait
for a writer forever) and checked on the open descriptor, so that what is checked is what
is read: anything but a regular file (a FIFO, a device such as ``/dev/zero``, a socket, a
folder), or a file larger than the caller's limit, is refused before a byte is read, and
no read goes past the limit even if the file grows meanwhile. A symbolic link to a regular
file is read as that file.

Writing (docs/io.md, "What the writers promise"). Every file is written to a temporary
file created exclusively (``O_CREAT | O_EXCL``, which never follows a link planted at its
name) under a random name ``.<name>.<random>.tmp`` in the target's folder, flushed to disk
and renamed over the target. A reader sees the old file or the new one, never a half file;
concurrent writers of one path each write their own temporary file and the last rename
wins; a symbolic link at the target is replaced, never followed. The new file gets the
mode a plain ``open`` would give it (``0o666`` less the umask). A failed write removes its
temporary file; a process killed mid-write (``kill -9``) can leave one behind, under its
hidden ``.tmp`` name and never the target's.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import tempfile
import threading
import zipfile
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from ..errors import TrackingFormatError
from . import limits as _limits

__all__ = [
    "atomic_output",
    "load_npz",
    "open_regular",
    "parse_json",
    "read_bytes",
    "write_atomic",
    "zip_directory",
    "zip_too_large",
]

_CHUNK = 1 << 20
_ZIP_TAIL = 22 + 0xFFFF + 20  # the end record, its longest comment, a ZIP64 locator
_UMASK_LOCK = threading.Lock()


def _kind(mode: int) -> str:
    kinds = (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    )
    return next((name for test, name in kinds if test(mode)), "a special file")


def open_regular(path: str | os.PathLike[str], *, max_bytes: int) -> BinaryIO:
    """Open ``path`` for binary reading if it is a regular file of at most ``max_bytes``.

    Raises
    ------
    TrackingFormatError
        The path cannot be opened, is not a regular file, or is larger than ``max_bytes``;
        the message ends with the path.
    """
    where = os.fspath(path)
    flags = os.O_RDONLY
    for name in ("O_NONBLOCK", "O_NOCTTY", "O_CLOEXEC", "O_BINARY"):
        flags |= getattr(os, name, 0)
    try:
        descriptor = os.open(where, flags)
    except OSError as exc:
        raise TrackingFormatError(f"cannot open the file ({exc.strerror}): {where}") from None
    try:
        info = os.fstat(descriptor)
        if not stat.S_ISREG(info.st_mode):
            raise TrackingFormatError(
                f"expected a regular file, got {_kind(info.st_mode)}: {where}"
            )
        if info.st_size > max_bytes:
            raise TrackingFormatError(
                f"file too large: expected at most {max_bytes} bytes, got {info.st_size}: {where}"
            )
        if hasattr(os, "set_blocking"):
            os.set_blocking(descriptor, True)
        return os.fdopen(descriptor, "rb")
    except BaseException:
        os.close(descriptor)
        raise


def read_bytes(
    path: str | os.PathLike[str], *, max_bytes: int, stop_at: bytes | None = None
) -> bytes:
    """Read a regular file whole, refusing it past ``max_bytes``.

    With ``stop_at``, a first chunk holding that byte string is returned alone (the caller
    is about to refuse the file, so the rest need not be read: a sparse file of NUL bytes
    is refused after its first megabyte, not after its last). Otherwise the file is read
    in one piece of its own size, so that reading costs the file's size once (chunks
    joined at the end cost it twice: a 128 MB file took 260 MB to read).

    Raises
    ------
    TrackingFormatError
        As `open_regular`, and when the file grows past ``max_bytes`` while it is read.
    """
    with open_regular(path, max_bytes=max_bytes) as handle:
        try:
            if stop_at is not None:
                first = handle.read(_CHUNK)
                if stop_at in first:
                    return first
                handle.seek(0)
            size = os.fstat(handle.fileno()).st_size
            data = handle.read(min(size, max_bytes) + 1)
            if len(data) <= size:
                return data
            chunks = [data]  # the file grew since it was opened: read on, in chunks
            total = len(data)
            while total <= max_bytes:
                chunk = handle.read(min(_CHUNK, max_bytes + 1 - total))
                if not chunk:
                    return b"".join(chunks)
                chunks.append(chunk)
                total += len(chunk)
        except OSError as exc:
            raise TrackingFormatError(
                f"cannot read the file ({exc.strerror}): {os.fspath(path)}"
            ) from None
    raise TrackingFormatError(
        f"file too large: expected at most {max_bytes} bytes, got more as it was read: "
        f"{os.fspath(path)}"
    )


def _json_int(digits: str) -> int | float:
    # Python refuses to convert more than 4,300 digits (ValueError), and an integer past
    # 1e308 cannot become a float (OverflowError, wherever a reader converts it): such
    # integers are read as floats, infinite past the double range, which every reader's
    # own finiteness and type checks then refuse, naming the field.
    return int(digits) if len(digits) < 300 else float(digits)


def parse_json(text: str | bytes, **options: Any) -> Any:
    """``json.loads`` for untrusted text: integers of 300 digits or more are read as floats.

    A text of more than `primimit._common.limits.JSON_VALUES` values (counted by its commas,
    before parsing: each becomes a Python object of some 32 bytes) is refused as a
    ``json.JSONDecodeError`` saying so, which each reader turns into its own error naming
    the file. ``options`` go to ``json.loads`` (``parse_constant=``, ...). Raises what
    ``json.loads`` raises: ``json.JSONDecodeError`` (a ``ValueError``),
    ``RecursionError``, ``UnicodeDecodeError`` for bytes that are not UTF-8.

    Examples
    --------
    >>> parse_json("[1, 1" + "0" * 400 + "]")
    [1, inf]
    """
    n_values = (text.count(b",") if isinstance(text, bytes) else text.count(",")) + 1
    if n_values > _limits.JSON_VALUES:
        # (a 60 MB motion file of 20 million numbers took 40 s and 1.5 GB to be refused)
        raise json.JSONDecodeError(
            _limits.too_large("values", n_values, _limits.JSON_VALUES), "", 0
        )
    return json.loads(text, parse_int=_json_int, **options)


def zip_directory(handle: BinaryIO) -> tuple[int, int]:
    """The members and the directory bytes a zip archive's end record declares.

    Read from the archive's last 64 KiB, as ``zipfile`` reads them, before it parses the
    directory: that builds an object per member, and 300,000 empty members (a 25 MB file)
    took 15 s and 320 MB. ``(0, 0)`` when there is no end record (``zipfile`` then says
    the file is not an archive). The stream is left at its start.
    """
    handle.seek(0, os.SEEK_END)
    size = handle.tell()
    handle.seek(max(0, size - _ZIP_TAIL))
    tail = handle.read(_ZIP_TAIL)
    end = tail.rfind(b"PK\x05\x06")
    members, directory = 0, 0
    if end >= 0 and end + 16 <= len(tail):
        members = int.from_bytes(tail[end + 10 : end + 12], "little")
        directory = int.from_bytes(tail[end + 12 : end + 16], "little")
        if end >= 20 and tail[end - 20 : end - 16] == b"PK\x06\x07":  # a ZIP64 locator
            handle.seek(int.from_bytes(tail[end - 12 : end - 4], "little"))
            record = handle.read(56)
            if len(record) == 56 and record[:4] == b"PK\x06\x06":
                members = int.from_bytes(record[32:40], "little")
                directory = int.from_bytes(record[40:48], "little")
    handle.seek(0)
    return members, directory


def zip_too_large(handle: BinaryIO) -> str | None:
    """Why the archive's directory is past `primimit._common.limits.MEMBERS`, or None.

    The directory's bytes are bounded too (a member takes at least 46 of them, and a
    name of 1,000 characters fits), since ``zipfile`` parses the bytes the end record
    gives and never counts its members.
    """
    members, directory = zip_directory(handle)
    if members > _limits.MEMBERS:
        return _limits.too_large("archive too large", members, _limits.MEMBERS, "members")
    if directory > 1024 * _limits.MEMBERS:
        return _limits.too_large(
            "archive too large: its directory", directory, 1024 * _limits.MEMBERS, "bytes"
        )
    return None


def _npy_header(member: Any) -> tuple[tuple[int, ...], np.dtype[Any]]:
    version = np.lib.format.read_magic(member)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(member)
    else:
        shape, _, dtype = np.lib.format.read_array_header_2_0(member)
    return shape, dtype


def load_npz(
    path: str | os.PathLike[str], *, max_bytes: int, max_values: int
) -> dict[str, np.ndarray]:
    """Load the arrays of an ``.npz`` archive without pickle, after checking every size.

    An archive declaring more than `primimit._common.limits.MEMBERS` members is refused before
    its directory is parsed. Each ``.npy`` member's header is read first; an array
    holding Python objects, or arrays declaring more than ``8 * max_values`` bytes
    together (the decompressed size, whatever the archive's compressed size), are refused
    before anything is decompressed.
    Members that are not ``.npy`` arrays are ignored, never read.

    Raises
    ------
    TrackingFormatError
        As `open_regular`; a damaged archive (bad CRC, truncated, not a zip) or member; an
        object array; arrays past the limit. The message ends with the path.
    """
    where = os.fspath(path)
    with open_regular(path, max_bytes=max_bytes) as handle:
        reason = zip_too_large(handle)
        if reason is not None:
            raise TrackingFormatError(f"{reason}: {where}")
        try:
            with zipfile.ZipFile(handle) as archive:
                names = []
                total = 0
                for info in archive.infolist():
                    if not info.filename.endswith(".npy"):
                        continue
                    with archive.open(info) as member:
                        shape, dtype = _npy_header(member)
                    name = info.filename[:-4]
                    if dtype.hasobject:
                        raise TrackingFormatError(f"array {name!r} holds Python objects: {where}")
                    total += int(np.prod(shape, dtype=object)) * max(dtype.itemsize, 1)
                    if total > 8 * max_values:
                        raise TrackingFormatError(
                            f"arrays too large: {total} bytes declared (array {name!r}, shape "
                            f"{shape}) exceed the limit of {8 * max_values}: {where}"
                        )
                    names.append(name)
            handle.seek(0)
            with np.load(handle, allow_pickle=False) as npz:
                return {name: np.asarray(npz[name]) for name in names}
        except TrackingFormatError:
            raise
        except (
            ValueError,
            OSError,
            EOFError,
            KeyError,
            RuntimeError,
            NotImplementedError,
            OverflowError,
            zipfile.BadZipFile,
            zlib.error,
        ) as exc:
            raise TrackingFormatError(
                f"expected an .npz archive, got an unreadable file ({exc}): {where}"
            ) from None


def _umask() -> int:
    # /proc gives the umask without changing it; elsewhere it is set and put back, under a
    # lock so that two writers in one process do not interleave.
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    with _UMASK_LOCK:
        mask = os.umask(0o077)
        os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """Yield a binary stream whose content replaces ``path`` atomically when the block ends.

    If the block raises, the target is left as it was and the temporary file is removed.
    """
    target = Path(path)
    descriptor, temporary = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=".tmp", dir=target.parent
    )
    handle = os.fdopen(descriptor, "wb")
    try:
        with handle:
            if hasattr(os, "fchmod"):
                os.fchmod(descriptor, 0o666 & ~_umask())
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        Path(temporary).replace(target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def write_atomic(path: str | os.PathLike[str], data: bytes | str) -> Path:
    """Write ``data`` (text is UTF-8 encoded) to ``path`` atomically; return the path."""
    target = Path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    with atomic_output(target) as handle:
        handle.write(payload)
    return target
