"""The command line's paths, checked before any work starts.

Each command declares its paths with ``set_defaults(paths={name: kind})``, ``name`` the flag
(``"--json"``) or the positional argument (``"results"``): ``"file"`` (an
output file, written under a temporary name and renamed into place), ``"folder"`` (an
output folder, made with its parents if missing) or ``"input"`` (a file read). `check_paths`
refuses a path that could only fail after the work, as a `ParameterError` naming the flag:
a simulation of seconds must not end in ``FileExistsError``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..errors import ParameterError

__all__ = ["check_paths", "input_file", "output_file", "output_folder"]


def _writable(folder: Path, flag: str, target: str) -> None:
    # os.access is what the kernel answers: False on a read-only mount even for root
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(
            f"{flag}: expected a folder primimit can write in, got the read-only {folder}: "
            f"{target}"
        )


def output_file(value: str, flag: str) -> None:
    """Refuse an output file path that cannot be written; nothing is created.

    Raises
    ------
    ParameterError
        The path ends in a separator or is an existing folder, its folder is missing or
        is a file, or its folder is not writable.
    """
    if value.endswith(("/", os.sep)) or (os.altsep and value.endswith(os.altsep)):
        raise ParameterError(f"{flag}: expected a file name, got a folder name: {value}")
    path = Path(value)
    if path.is_dir():
        raise ParameterError(f"{flag}: expected a file, got an existing folder: {value}")
    folder = path.parent
    if not folder.exists():
        raise ParameterError(
            f"{flag}: expected a file in an existing folder, got the missing folder "
            f"{folder}: {value}"
        )
    if not folder.is_dir():
        raise ParameterError(f"{flag}: expected a file in a folder, got {folder}, a file: {value}")
    _writable(folder, flag, value)


def output_folder(value: str, flag: str) -> None:
    """Refuse an output folder that cannot be made or written in; nothing is created.

    Raises
    ------
    ParameterError
        The path is an existing file, passes through a file, or its nearest existing
        folder is not writable.
    """
    path = Path(value)
    if path.exists() and not path.is_dir():
        raise ParameterError(f"{flag}: expected a folder, got an existing file: {value}")
    existing = path
    while not existing.exists():  # the folder primimit would make the rest in
        existing = existing.parent
    if not existing.is_dir():
        raise ParameterError(
            f"{flag}: expected a folder, got a path through {existing}, a file: {value}"
        )
    _writable(existing, flag, value)


def input_file(value: str, flag: str) -> None:
    """Refuse an input file that does not exist or is a folder.

    Raises
    ------
    ParameterError
        The path is missing or a folder.
    """
    path = Path(value)
    if not path.exists():
        raise ParameterError(f"{flag}: expected an existing file, got none: {value}")
    if path.is_dir():
        raise ParameterError(f"{flag}: expected a file, got a folder: {value}")


_CHECKS = {"file": output_file, "folder": output_folder, "input": input_file}


def check_paths(args: argparse.Namespace) -> None:
    """Check every path the command declared (``args.paths``) that was given.

    Raises
    ------
    ParameterError
        The first bad path, naming its flag.
    """
    for name, kind in getattr(args, "paths", {}).items():
        value = getattr(args, name.lstrip("-").replace("-", "_"), None)
        if value is not None:
            _CHECKS[kind](os.fspath(value), name)
