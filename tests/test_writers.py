"""`writers.write` writes to what a path names: regular files atomically (through symlinks),
FIFOs, terminals and stdout in place. No real device file is touched: a pty stands in."""

from __future__ import annotations

import io
import os
import stat
import sys
import tempfile
import threading
import tty
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from trajc import writers

CHUNKS = st.lists(st.binary(max_size=300), max_size=8)


class _Stdout:
    """sys.stdout replaced by a text wrapper over a byte buffer, as the writer sees it."""

    value = b""

    def __enter__(self) -> _Stdout:
        self.saved, self.raw = sys.stdout, io.BytesIO()
        sys.stdout = io.TextIOWrapper(self.raw, write_through=True)
        return self

    def __exit__(self, *_exc) -> None:
        sys.stdout.flush()
        self.value = self.raw.getvalue()
        sys.stdout = self.saved


def _through_fifo(path: Path, chunks: list[bytes]) -> bytes:
    os.mkfifo(path)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(path.read_bytes()))
    reader.start()
    writers.write(path, iter(chunks))
    reader.join(10)
    return got[0]


@given(CHUNKS)
def test_every_kind_of_target_gets_the_same_bytes(chunks):
    expected = b"".join(chunks)
    with tempfile.TemporaryDirectory() as folder:
        d = Path(folder)
        writers.write(d / "plain.csv", iter(chunks))
        (d / "target.csv").write_bytes(b"stale")
        (d / "link.csv").symlink_to("target.csv")
        writers.write(d / "link.csv", iter(chunks))
        assert (d / "link.csv").is_symlink()
        fifo = _through_fifo(d / "fifo", chunks)
        with _Stdout() as out:
            writers.write("-", iter(chunks))
        with _Stdout() as dev_stdout:
            writers.write("/dev/stdout", iter(chunks))
        got = [
            (d / "plain.csv").read_bytes(),
            (d / "target.csv").read_bytes(),
            fifo,
            out.value,
            dev_stdout.value,
        ]
        assert got == [expected] * 5
        names = sorted(p.name for p in d.iterdir())
        assert names == ["fifo", "link.csv", "plain.csv", "target.csv"]  # no temp file left


def test_a_symlink_keeps_being_a_link_and_its_target_is_replaced(tmp_path):
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "out.csv"
    target.write_text("stale\n")
    link = tmp_path / "out.csv"
    link.symlink_to("real/../real/out.csv")
    writers.write(link, iter([b"new\n"]))
    assert link.is_symlink() and os.readlink(link) == "real/../real/out.csv"
    assert target.read_bytes() == b"new\n"
    assert sorted(p.name for p in (tmp_path / "real").iterdir()) == ["out.csv"]  # no temp left


def test_a_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "out.csv"
    link.symlink_to("made.csv")
    writers.write(link, iter([b"x\n"]))
    assert link.is_symlink() and (tmp_path / "made.csv").read_bytes() == b"x\n"


def test_a_symlink_loop_is_an_os_error(tmp_path):
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("a")
    with pytest.raises(OSError, match="symbolic links"):
        writers.write(tmp_path / "a", iter([b"x"]))


def test_permissions_of_an_existing_file_are_kept(tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    out.chmod(0o600)
    writers.write(out, iter([b"new\n"]))
    assert stat.S_IMODE(out.stat().st_mode) == 0o600 and out.read_bytes() == b"new\n"


def test_a_new_file_gets_the_umask(tmp_path):
    saved = os.umask(0o027)
    try:
        writers.write(tmp_path / "new.csv", iter([b"x\n"]))
    finally:
        os.umask(saved)
    assert stat.S_IMODE((tmp_path / "new.csv").stat().st_mode) == 0o640


def test_a_terminal_is_written_in_place():
    master, slave = os.openpty()
    try:
        tty.setraw(slave)  # no "\n" → "\r\n" on the way through
        name = os.ttyname(slave)
        writers.write(name, iter([b"time,j1\n", b"0.0,1.5\n"]))
        got = b""
        while len(got) < 16:
            got += os.read(master, 1024)
        assert got == b"time,j1\n0.0,1.5\n"
        assert stat.S_ISCHR(os.stat(name).st_mode)  # still the terminal, not a file
    finally:
        os.close(slave)
        os.close(master)


def test_a_failed_write_leaves_the_old_file_and_no_temp(tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("old\n")

    def chunks():
        yield b"half"
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError):
        writers.write(out, chunks())
    assert out.read_text() == "old\n" and list(tmp_path.iterdir()) == [out]
