"""Output files: complete or untouched, FIFOs and devices written into, modes from the umask."""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import pytest

from linerr.fileio import (
    OutputError,
    OutputWriteError,
    atomic_open,
    check_figure_path,
    check_output_file,
    save_figure,
    write_json,
    write_text,
)
from tests.environment import needs


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_new_file_mode_follows_umask(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        write_text(tmp_path / "a.txt", "x")
        os.umask(0o077)
        write_text(tmp_path / "b.txt", "x")
    finally:
        os.umask(old)
    assert _mode(tmp_path / "a.txt") == 0o644
    assert _mode(tmp_path / "b.txt") == 0o600


def test_overwrite_keeps_the_mode(tmp_path: Path) -> None:
    target = tmp_path / "a.json"
    target.write_text("{}")
    target.chmod(0o640)
    write_json(target, {"x": 1})
    assert _mode(target) == 0o640
    assert json.loads(target.read_text()) == {"x": 1}


def test_fifo_is_written_into_not_replaced(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    write_json(fifo, {"cep": 0.5})
    reader.join(timeout=10)
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert json.loads(received[0]) == {"cep": 0.5}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]  # no temporary left


def test_dev_null_stays_a_device() -> None:
    write_text("/dev/null", "discarded")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_failed_write_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    target.write_text("old")

    def write_half() -> None:
        with atomic_open(target) as handle:
            handle.write("half")
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        write_half()
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_unencodable_json_writes_nothing(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="Out of range float"):
        write_json(tmp_path / "a.json", {"x": float("nan")})
    assert list(tmp_path.iterdir()) == []


def test_disk_full_is_a_failure_naming_the_file(tmp_path: Path) -> None:
    needs(Path("/dev/full").exists(), "/dev/full")
    # /dev/full is a device: written into, and every write fails with ENOSPC
    with pytest.raises(OutputWriteError, match=r"--json /dev/full: cannot write: No space"):
        write_json("/dev/full", {"x": 1}, field="--json")


@pytest.mark.parametrize(
    ("make", "pattern"),
    [
        (lambda d: d / "folder", r"is a folder; give a file name"),
        (lambda d: d / "file.txt" / "x.json", r"file\.txt is a file, not a folder"),
        (lambda d: d / "file.txt" / "deeper" / "x.json", r"file\.txt is a file, not a folder"),
        (lambda d: Path("/proc/x.json"), r"cannot create files under /proc"),
        (lambda d: Path("/proc/self/x.json"), r"cannot create files under /proc"),
        (lambda d: Path("/sys/x.json"), r"cannot create files under /sys"),
    ],
)
def test_bad_output_paths_are_refused_before_work(tmp_path: Path, make, pattern: str) -> None:
    (tmp_path / "folder").mkdir()
    (tmp_path / "file.txt").write_text("mine")
    path = make(tmp_path)
    with pytest.raises(OutputError, match=r"^--json .*" + pattern):
        check_output_file(path, field="--json")
    with pytest.raises(OutputError, match=pattern):
        write_json(path, {}, field="--json")
    assert (tmp_path / "file.txt").read_text() == "mine"


def test_read_only_folder_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    real_access = os.access
    # root (CI) writes anywhere, so the folder is made unwritable to the check itself
    monkeypatch.setattr(
        os, "access", lambda p, mode: False if Path(p) == folder else real_access(p, mode)
    )
    with pytest.raises(OutputError, match=r"^--json .*: the folder .*ro is not writable"):
        check_output_file(folder / "x.json", field="--json")
    with pytest.raises(OutputError, match="not writable"):
        write_json(folder / "x.json", {}, field="--json")
    assert list(folder.iterdir()) == []


@pytest.mark.parametrize("name", ["p.txt", "p", "p.jpeg2"])
def test_figure_suffix_checked(tmp_path: Path, name: str) -> None:
    with pytest.raises(OutputError, match=r"--plot .*unknown figure format .*allowed: \.png"):
        check_figure_path(tmp_path / name, field="--plot")


def test_save_figure_writes_png_and_svg(tmp_path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure()
    fig.add_subplot().plot([0, 1], [1, 0])
    save_figure(fig, tmp_path / "f.png", dpi=50)
    save_figure(fig, tmp_path / "f.svg")
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "f.svg").read_bytes()[:400]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "f.svg"]
