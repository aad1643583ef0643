"""Issue 22, item 4: small inputs whose derived sizes are huge are refused before any work.

Each case once asked for gigabytes (a 60-line Kinect file with one 3-year timestamp jump:
22.4 GiB in ``clean``) or ran for a minute (a 10-million-column table header). Every size
an allocation will take is now computed first and compared with a limit of
`primimit._common.limits`; each call here runs in a child process under 200 MB more address space
and must be refused within a second (tests/bounded.py).
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as fx

from bounded import assert_refused, run_bounded

CLEAN = "import primimit as pm; pm.io.clean(pm.read_tracking(path), **options)"
READ = "import primimit as pm; pm.read_tracking(path, **options)"


def _read_refused(path: Path, match: str, **options: object) -> None:
    assert_refused(READ, match, path=str(path), options=options)


def _kinect_with_a_jump(path: Path, jump_s: float) -> Path:
    lines = fx.kinect_text(60).splitlines()
    for k in range(30, 60):
        stamp, rest = lines[k].split(" ", 1)
        lines[k] = f"{int(stamp) + int(jump_s * 1e6)} {rest}"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_three_year_timestamp_jump_is_refused_before_resampling(tmp_path: Path) -> None:
    path = _kinect_with_a_jump(tmp_path / "jump.csv", 3 * 365 * 86400.0)
    assert_refused(CLEAN, "rate_hz: resampling", path=str(path), options={})
    done = run_bounded(
        "from primimit.cli import main\nresult = main(['classify', path])", path=str(path)
    )
    assert done.kind == "ok" and done.result == 1, done.describe()


def test_a_huge_rate_is_refused_before_resampling(tmp_path: Path) -> None:
    path = fx.write_kinect(tmp_path, tags=False)
    assert_refused(CLEAN, "exceed the limit", path=str(path), options={"rate_hz": 1e6})
    assert_refused(CLEAN, "exceed the limit", path=str(path), options={"rate_hz": 1e300})


def test_windows_past_the_limit_are_refused(tmp_path: Path) -> None:
    path = fx.write_kinect(tmp_path, tags=False)
    for options in ({"glitch_window": 10**12}, {"smooth": "savgol", "smooth_window": 10**9 + 1}):
        assert_refused(CLEAN, "expected an integer in", path=str(path), options=options)


def _bvh(n_joints: int, n_frames: int) -> str:
    # A root with channels and many joints without: the channel count stays 3, so only a
    # check on joints x frames sees the forward kinematics' size.
    joints = "".join(
        f" JOINT j{k}\n {{\n  OFFSET 0 1 0\n  CHANNELS 0\n }}\n" for k in range(n_joints)
    )
    rows = "0 0 0\n" * n_frames
    return (
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        f"{joints}}}\nMOTION\nFrames: {n_frames}\nFrame Time: 0.01\n{rows}"
    )


def test_bvh_joints_without_channels_count_towards_the_limit(tmp_path: Path) -> None:
    many = tmp_path / "many.bvh"
    many.write_text(_bvh(10_000, 6_000))
    _read_refused(many, "hierarchy too deep or too large", length_unit="m")
    under = tmp_path / "under.bvh"  # under the joint limit, over the values limit
    under.write_text(_bvh(900, 6_000))
    _read_refused(under, "exceed the limit", length_unit="m")


def _npz_declaring(path: Path, arrays: dict[str, tuple[tuple[int, ...], str]]) -> Path:
    """An archive whose members' headers declare ``shape`` but hold 1 MB of zeros."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, (shape, dtype) in arrays.items():
            header = io.BytesIO()
            np.lib.format.write_array_header_1_0(
                header, {"descr": dtype, "fortran_order": False, "shape": shape}
            )
            archive.writestr(f"{name}.npy", header.getvalue() + bytes(2**20))
    return path


def test_npz_headers_are_checked_before_decompressing(tmp_path: Path) -> None:
    huge = (200_000_000, 10, 2)
    motion = _npz_declaring(tmp_path / "m.npz", {"figure": (huge, "<f8"), "meta": ((), "<U2")})
    assert_refused(
        "import primimit as pm; pm.synth.Motion.load(path)", "exceed the limit", path=str(motion)
    )
    table = _npz_declaring(
        tmp_path / "t.npz", {"positions": ((20_000_000, 20, 3), "<f8"), "fps": ((), "<f8")}
    )
    mediapipe = _npz_declaring(tmp_path / "p.npz", {"landmarks": ((20_000_000, 33, 4), "<f4")})
    for path in (table, mediapipe):
        _read_refused(path, "exceed the limit")


def test_arrays_are_counted_together(tmp_path: Path) -> None:
    # Each member under the limit, together over it.
    arrays = {f"a{k}": ((4_000_000,), "<f8") for k in range(20)}
    path = _npz_declaring(tmp_path / "t.npz", {"positions": ((1, 2, 2), "<f8"), **arrays})
    _read_refused(path, "exceed the limit", format="table")


def test_a_ten_million_column_header_is_refused_before_decoding(tmp_path: Path) -> None:
    # The 128 MB header: refused in 65 s at first, then at the header's column
    # count, but only after three copies of the line (370 MB); now at its length in bytes.
    path = tmp_path / "wide.csv"
    path.write_text("# units: px\n" + ",".join(["abcdefghij_x"] * 10_000_000) + "\n")
    # 0.25 s on an idle machine, most of it reading and scanning the 130 MB; the margin is
    # for a CI machine running the suite on every core
    assert_refused(
        READ,
        "line too long: 129999999 bytes exceed the limit of 1048576 at line 2",
        path=str(path),
        options={},
        timeout_s=2.0,
    )


def test_a_header_of_too_many_short_columns_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "wide.csv"
    path.write_text("# units: px\n" + ",".join(["a_x"] * 20_000) + "\n")
    _read_refused(path, "header too wide: 20000 columns", format="table")


def _one_long_line(path: Path, name: str) -> Path:
    if name == "bvh":
        lines = fx.bvh_text(3).rstrip("\n").split("\n")
        lines[-1] = " ".join(["0"] * 30_000_000)  # 60 MB of channel values in one frame
        path.write_text("\n".join(lines) + "\n")
    elif name == "kinect":
        path.write_text(fx.kinect_text(3) + " ".join(["0"] * 30_000_000) + "\n")
    else:
        path.write_text("# units: px\nLWrist_x,LWrist_y\n" + ",".join(["0"] * 30_000_000) + "\n")
    return path


@pytest.mark.parametrize("name", ["bvh", "kinect", "table"])
def test_a_line_past_the_limit_is_refused_before_splitting(tmp_path: Path, name: str) -> None:
    # A BVH frame of 30 million values took 2.5 s and 740 MB to be refused for its count.
    path = _one_long_line(tmp_path / f"long.{'bvh' if name == 'bvh' else 'csv'}", name)
    _read_refused(path, "line too long: 59999999 bytes", format=name)


def test_a_table_implying_too_many_values_is_refused_at_the_header(tmp_path: Path) -> None:
    path = tmp_path / "tall.csv"
    header = ",".join(f"j{k}_x,j{k}_y" for k in range(2000))
    path.write_text("# units: px\n" + header + "\n" + "1\n" * 30_000)
    _read_refused(path, "exceed the limit", format="table")


def test_files_past_the_text_limit_are_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "sparse.csv"
    with path.open("wb") as handle:
        handle.truncate(2 * 2**30)  # sparse: no disk space used
    _read_refused(path, "file too large", format="kinect")


def test_too_many_lines_are_refused_before_splitting(tmp_path: Path) -> None:
    path = tmp_path / "lines.csv"
    path.write_bytes(b"\n" * 6_000_000)
    _read_refused(path, "lines exceed the limit", format="kinect")


def test_a_huge_match_length_is_refused_before_the_table() -> None:
    code = (
        "import numpy as np, primimit as pm\n"
        "ps = pm.PrimitiveSet.default()\n"
        "x = np.column_stack([np.arange(40.0), np.zeros(40)])\n"
        "pm.match(x, ps, mode=mode, length=length)"
    )
    # every mode resamples to at most _core.MATCH_MAX_LENGTH gradients, checked first
    limit = "length: expected an integer from 1 to 4096"
    for mode in ("dtw", "calibrated"):
        assert_refused(code, limit, mode=mode, length=10**6)
    assert_refused(code, limit, mode="paper", length=10**9)
    assert_refused(code, limit, mode="paper", length=2**63)
    assert_refused(code, limit, mode="paper", length=2.0)


JSON_READERS = {
    "openpose": "pm.read_tracking(path, format='openpose')",
    "mediapipe": "pm.read_tracking(path, format='mediapipe')",
    "motion": "pm.synth.Motion.load(path)",
    "primitive set": "pm.PrimitiveSet.load(path)",
    "results": "from primimit.experiment import ExperimentResults; ExperimentResults.load(path)",
}


@pytest.mark.parametrize("reader", sorted(JSON_READERS))
def test_a_json_file_of_too_many_values_is_refused_before_parsing(
    tmp_path: Path, reader: str
) -> None:
    # 22 MB of text, 11 million values: parsed, each was a Python object (a 60 MB motion
    # file of 20 million numbers took 40 s and 1.5 GB before its shape was refused)
    path = tmp_path / "many.json"
    path.write_text("[" + "0," * 11_000_000 + "0]")
    assert_refused(
        "import primimit as pm\n" + JSON_READERS[reader],
        "11000001 values exceed the limit of 10000000",
        path=str(path),
    )


def _archive_of(path: Path, n_members: int, *, declared: int | None = None) -> Path:
    with zipfile.ZipFile(path, "w") as archive:
        for k in range(n_members):
            archive.writestr(f"{k}.npy", b"")
    if declared is not None:  # the end record lies about the count; zipfile never counts
        data = bytearray(path.read_bytes())
        end = data.rfind(b"PK\x05\x06")
        data[end + 8 : end + 12] = declared.to_bytes(2, "little") * 2
        path.write_bytes(bytes(data))
    return path


def test_an_archive_of_many_members_is_refused_before_its_directory_is_parsed(
    tmp_path: Path,
) -> None:
    # 300,000 empty members (25 MB) took 15 s and 320 MB in zipfile's directory
    many = _archive_of(tmp_path / "many.npz", 100_000)
    lie = _archive_of(tmp_path / "lie.npz", 30_000, declared=3)
    for path, match in ((many, "100000 members exceed"), (lie, "its directory: ")):
        _read_refused(path, match)
        assert_refused("import primimit as pm; pm.synth.Motion.load(path)", match, path=str(path))
