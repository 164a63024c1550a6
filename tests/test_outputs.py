"""Safe outputs (sadsl/support/outputs.py): nothing at the target is destroyed, nothing is left
half-written, and every failure names the path.

Real symlinks (absolute, relative, chains, dangling), FIFOs with a reader thread, /dev/null,
/dev/full, sockets, block devices, read-only directories (as an unprivileged user when the
tests run as root, as in CI), a real full file system (a small tmpfs, when mounting is
allowed) and simulated failures (ENOSPC, EIO, KeyboardInterrupt) mid-write.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import pickle
import shutil
import socket
import stat
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from paths import ROOT

from sadsl.cli import main
from sadsl.errors import OutputError, SadslError
from sadsl.support import outputs
from sadsl.support.outputs import atomic_write_bytes, atomic_write_text

SEQ = str(ROOT / "specs" / "sequential.sa")
ROOT_USER = os.geteuid() == 0


def device(tmp_path: Path, name: str) -> Path:
    """``/dev/NAME``, or, when we are root, a private node of the same device in tmp_path:
    a regression that replaced the device by a file must not break the machine's own."""
    real = Path("/dev") / name
    if not real.exists():
        pytest.skip(f"no {real}")
    if not ROOT_USER:
        return real  # an unprivileged user cannot replace it, whatever the code does
    node = tmp_path / name
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.stat(real).st_rdev)
    except OSError:
        pytest.skip("cannot make a device node here (and the real one is not risked)")
    return node


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


# -- symbolic links ------------------------------------------------------------------------


def test_writes_through_an_absolute_link(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    real.chmod(0o640)
    link = tmp_path / "link.json"
    link.symlink_to(real)
    assert atomic_write_text(link, "new") == real
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new"
    assert stat.S_IMODE(real.stat().st_mode) == 0o640  # the mode is kept
    assert leftovers(tmp_path) == []


def test_writes_through_a_relative_link_chain_across_directories(tmp_path: Path) -> None:
    (tmp_path / "data").mkdir()
    (tmp_path / "out").mkdir()
    real = tmp_path / "data" / "real.json"
    real.write_text("old")
    (tmp_path / "out" / "a.json").symlink_to("../data/real.json")  # relative to its directory
    (tmp_path / "b.json").symlink_to("out/a.json")  # a chain: b -> out/a -> data/real
    atomic_write_text(tmp_path / "b.json", "new")
    assert real.read_text() == "new"
    assert (tmp_path / "b.json").is_symlink() and (tmp_path / "out" / "a.json").is_symlink()
    assert leftovers(tmp_path / "data") == [] and leftovers(tmp_path) == []


def test_a_dangling_link_creates_its_target(tmp_path: Path) -> None:
    link = tmp_path / "link.json"
    link.symlink_to("made.json")
    atomic_write_text(link, "new")
    assert link.is_symlink() and (tmp_path / "made.json").read_text() == "new"


def test_a_dangling_link_into_a_missing_directory_is_refused(tmp_path: Path) -> None:
    link = tmp_path / "link.json"
    link.symlink_to("nowhere/made.json")
    with pytest.raises(OutputError) as info:
        atomic_write_text(link, "new")
    assert info.value.diagnostics[0].code == "O005" and str(link) in str(info.value)
    assert not (tmp_path / "nowhere").exists() and link.is_symlink()


def test_a_link_loop_is_refused(tmp_path: Path) -> None:
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("a")
    with pytest.raises(OutputError) as info:
        atomic_write_text(tmp_path / "a", "x")
    assert info.value.diagnostics[0].code == "O006"
    assert (tmp_path / "a").is_symlink() and (tmp_path / "b").is_symlink()


def test_fmt_w_on_a_symlinked_spec_formats_the_real_file(tmp_path: Path) -> None:
    real = tmp_path / "real.sa"
    real.write_text("var   x:int[0,3]\nregion A=(x>=1)\nformula F A\n")
    link = tmp_path / "link.sa"
    link.symlink_to(real.name)
    assert main(["fmt", "-w", str(link)]) == 0
    assert link.is_symlink()
    assert real.read_text() == "var x : int [0, 3]\n\nregion A = x >= 1\n\nformula F A\n"
    assert main(["fmt", "--check", str(link)]) == 0


def test_compile_through_a_link(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("{}")
    (tmp_path / "link.json").symlink_to(real)
    assert main(["compile", SEQ, "-o", str(tmp_path / "link.json")]) == 0
    assert (tmp_path / "link.json").is_symlink() and '"sadsl-compiled/1"' in real.read_text()


# -- devices, FIFOs, other special files ---------------------------------------------------


def test_dev_null_stays_a_device(tmp_path: Path) -> None:
    null = device(tmp_path, "null")
    before = os.stat(null)
    assert atomic_write_text(null, "x" * 10_000) == null
    assert main(["compile", SEQ, "-o", str(null)]) == 0
    after = os.stat(null)
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev
    assert leftovers(tmp_path) == []


def test_dev_full_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    full = device(tmp_path, "full")
    with pytest.raises(OutputError) as info:
        atomic_write_text(full, "x")
    assert info.value.errno == errno.ENOSPC and info.value.path == str(full)
    assert main(["compile", SEQ, "-o", str(full)]) == 2
    text = capsys.readouterr().err
    assert f"error: cannot write {full}: no space left on device [O003]" in text
    assert "Traceback" not in text
    assert stat.S_ISCHR(os.stat(full).st_mode)


def test_dev_full_in_a_subprocess_exits_2_without_traceback(tmp_path: Path) -> None:
    full = device(tmp_path, "full")
    done = subprocess.run(
        [sys.executable, "-m", "sadsl", "compile", SEQ, "-o", str(full)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert str(full) in done.stderr and "[O003]" in done.stderr
    assert "Traceback" not in done.stderr
    assert stat.S_ISCHR(os.stat(full).st_mode)


def test_dev_stdout_appends_where_the_shell_says(tmp_path: Path) -> None:
    log = tmp_path / "log.txt"
    log.write_text("keep\n")
    with open(log, "ab") as out:
        done = subprocess.run(
            [sys.executable, "-m", "sadsl", "compile", SEQ, "-o", "/dev/stdout"],
            stdout=out,
            stderr=subprocess.PIPE,
            timeout=120,
        )
    assert done.returncode == 0, done.stderr
    text = log.read_text()
    assert text.startswith("keep\n{\n") and '"sadsl-compiled/1"' in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.txt"]


def test_a_fifo_is_written_directly(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []

    def reader() -> None:
        with open(fifo, "rb") as fh:
            got.append(fh.read())

    thread = threading.Thread(target=reader)
    thread.start()
    atomic_write_bytes(fifo, b"through the pipe" * 10_000)  # more than a pipe buffer
    thread.join(timeout=30)
    assert got == [b"through the pipe" * 10_000]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert leftovers(tmp_path) == []


def test_a_link_to_a_fifo_writes_to_the_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    (tmp_path / "link").symlink_to(fifo)
    got: list[bytes] = []
    thread = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    thread.start()
    atomic_write_text(tmp_path / "link", "hello")
    thread.join(timeout=30)
    assert got == [b"hello"] and (tmp_path / "link").is_symlink()


def test_a_directory_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(OutputError) as info:
        atomic_write_text(tmp_path, "x")
    assert info.value.diagnostics[0].code == "O001"
    assert main(["compile", SEQ, "-o", str(tmp_path)]) == 2
    assert f"cannot write {tmp_path}: it is a directory [O001]" in capsys.readouterr().err
    (tmp_path / "dir_link").symlink_to(tmp_path)
    with pytest.raises(OutputError, match="it is a directory"):
        atomic_write_text(tmp_path / "dir_link", "x")


def test_a_socket_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "s.sock"
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
        sock.bind(str(path))
        with pytest.raises(OutputError) as info:
            atomic_write_text(path, "x")
    assert info.value.diagnostics[0].code == "O002" and "a socket" in str(info.value)
    assert stat.S_ISSOCK(os.lstat(path).st_mode)


def test_a_block_device_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "loop"
    try:
        os.mknod(path, stat.S_IFBLK | 0o600, os.makedev(7, 200))
    except (PermissionError, OSError):
        pytest.skip("cannot create a block device node here")
    with pytest.raises(OutputError, match="it is a block device") as info:
        atomic_write_text(path, "x")
    assert info.value.diagnostics[0].code == "O002"
    assert stat.S_ISBLK(os.lstat(path).st_mode)


def test_a_file_as_a_directory_names_the_path(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError) as info:
        atomic_write_text(tmp_path / "file" / "out.json", "x")
    assert str(tmp_path / "file" / "out.json") in str(info.value)
    assert info.value.diagnostics[0].code == "O005"


def test_new_directories_are_made(tmp_path: Path) -> None:
    atomic_write_text(tmp_path / "a" / "b" / "out.json", "x")
    assert (tmp_path / "a" / "b" / "out.json").read_text() == "x"


# -- permissions ---------------------------------------------------------------------------


def write_as_unprivileged(path: Path) -> str:
    """``atomic_write_text(path)`` in a forked child that drops root (if we are root) first;
    returns what the child reports: the OutputError's code and path, or "written"."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        report = "crashed"
        try:
            os.close(read)
            if ROOT_USER:
                os.setgroups([])
                os.setgid(65534)
                os.setuid(65534)
            try:
                atomic_write_text(path, "new")
                report = "written"
            except OutputError as exc:
                report = f"{exc.diagnostics[0].code} {exc.path}"
        finally:
            os.write(write, report.encode())
            os._exit(0)
    os.close(write)
    with os.fdopen(read) as fh:
        report = fh.read()
    os.waitpid(pid, 0)
    return report


def test_a_read_only_directory() -> None:
    """As an unprivileged user when we are root (root may write anywhere), as in CI.

    The directory is made under /tmp (pytest's tmp_path lies in a 0700 directory of root's,
    which the unprivileged user could not even look into)."""
    base = Path(tempfile.mkdtemp(prefix="sadsl-ro-"))
    base.chmod(0o755)
    ro = base / "ro"
    ro.mkdir()
    (ro / "old.json").write_text("old")
    ro.chmod(0o555)
    try:
        report = write_as_unprivileged(ro / "old.json")
        new_file = write_as_unprivileged(ro / "new.json")
        survived, listing = (ro / "old.json").read_text(), sorted(os.listdir(ro))
    finally:
        ro.chmod(0o755)
        shutil.rmtree(base)
    assert report == f"O004 {ro / 'old.json'}"
    assert new_file == f"O004 {ro / 'new.json'}"
    assert survived == "old" and listing == ["old.json"]


def test_permission_errors_name_the_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Independent of the user: the OS refuses the temporary file."""

    def refuse(*args: object, **kwargs: object) -> tuple[int, str]:
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(outputs.tempfile, "mkstemp", refuse)
    with pytest.raises(OutputError) as info:
        atomic_write_text(tmp_path / "out.json", "x")
    assert info.value.diagnostics[0].code == "O004"
    assert str(tmp_path / "out.json") in str(info.value)


# -- failures mid-write --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("number", "code"),
    [(errno.ENOSPC, "O003"), (errno.EDQUOT, "O003"), (errno.EIO, "O003"), (errno.EROFS, "O004")],
)
def test_failure_mid_write_keeps_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, number: int, code: str
) -> None:
    target = tmp_path / "out.json"
    target.write_text("old")

    def fail(fd: int) -> None:
        raise OSError(number, os.strerror(number))

    monkeypatch.setattr(outputs.os, "fsync", fail)
    with pytest.raises(OutputError) as info:
        atomic_write_text(target, "new")
    assert info.value.diagnostics[0].code == code and info.value.errno == number
    assert f"cannot write {target}" in str(info.value)
    assert target.read_text() == "old" and leftovers(tmp_path) == []


def test_keyboard_interrupt_mid_write_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupt(fd: int) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs.os, "fsync", interrupt)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_text(tmp_path / "out.json", "new")
    assert list(tmp_path.iterdir()) == []


def test_the_cli_names_the_path_on_a_full_disk(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def fail(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(outputs.os, "fsync", fail)
    out = tmp_path / "seq.json"
    assert main(["compile", SEQ, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"error: cannot write {out}: no space left on device [O003]" in err
    assert "hint: free some space" in err
    assert list(tmp_path.iterdir()) == []


@contextlib.contextmanager
def tiny_tmpfs(where: Path, size: str) -> Iterator[Path]:
    where.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip("cannot mount a tmpfs here (not root, or no permission)")
    try:
        yield where
    finally:
        subprocess.run(["umount", str(where)], check=False)


def test_a_really_full_file_system(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with tiny_tmpfs(tmp_path / "small", "64k") as small:
        (small / "old.json").write_text("old")
        with pytest.raises(OutputError) as info:
            atomic_write_bytes(small / "old.json", b"x" * 1_000_000)
        assert info.value.diagnostics[0].code == "O003"
        assert (small / "old.json").read_text() == "old"
        assert leftovers(small) == []
        assert main(["compile", SEQ, "-o", str(small / "seq.json")]) in (0, 2)
        err = capsys.readouterr().err
        if err:  # the file did not fit: the message names it, and nothing is left
            assert f"cannot write {small / 'seq.json'}" in err and "Traceback" not in err
            assert sorted(p.name for p in small.iterdir()) == ["old.json"]


# -- the error type ------------------------------------------------------------------------


def test_output_error_is_an_oserror_and_pickles(tmp_path: Path) -> None:
    with pytest.raises(OSError) as info:  # callers catching OSError keep working
        atomic_write_text(tmp_path, "x")
    exc = info.value
    assert isinstance(exc, SadslError) and isinstance(exc, OutputError)
    again = pickle.loads(pickle.dumps(exc))
    assert type(again) is OutputError and str(again) == str(exc)
    assert again.path == exc.path == str(tmp_path) and again.errno == exc.errno


def test_other_os_errors_name_their_paths(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(args: object) -> int:
        raise OSError(errno.EXDEV, "Invalid cross-device link", "a.json", None, "b.json")

    class Parser:
        def parse_args(self, argv: object) -> argparse.Namespace:
            return argparse.Namespace(func=broken)

    monkeypatch.setattr("sadsl.cli.build_parser", Parser)
    assert main(["anything"]) == 2
    err = capsys.readouterr().err
    assert err == "sadsl: cannot write or read a.json -> b.json: Invalid cross-device link\n"
