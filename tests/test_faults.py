"""Faults while writing: a full disk, a closed or broken output, an interrupt.

Each run is a real process (`python -m jaccli`) with the fault made real: stdout on
/dev/full or on a descriptor open for reading only, a file size limit (RLIMIT_FSIZE: a
write past it fails with EFBIG, as a full disk fails with ENOSPC), a signal sent while a
batch streams. The rules (docs/output.md): one `Error: …` line, exit 74 for a write fault,
130/143 for SIGINT/SIGTERM, the output ends at a whole line, and an output file is
replaced only by a complete one.
"""

import json
import os
import resource
import signal
import subprocess
import sys
import threading

import pytest

from jaccli import atomic
from jaccli.errors import InputError

GRADE = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "grade", "assignment.yaml")
LINES = 200_000  # planar-2r fk as JSON Lines: about 50 MB of output, a second or two


@pytest.fixture(scope="module")
def configs(tmp_path_factory):
    """A batch for planar-2r whose line i is the configuration (i, -i): the input line of
    any output line can be read off its q."""
    path = tmp_path_factory.mktemp("batch") / "configs.txt"
    path.write_text("".join(f"{i},{-i}\n" for i in range(1, LINES + 1)))
    return str(path)


def _child(limit=None, close_stdout=False):
    """What a child process does before jaccli starts: SIGINT as a terminal gives it (a
    test runner started in the background ignores it, and children inherit that),
    ``limit``: the largest file it may write (bytes), ``close_stdout``: no stdout."""
    def setup():
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        if close_stdout:
            os.close(1)

    return setup


def jaccli(*args, limit=None, close_stdout=False, **kw):
    """``python -m jaccli ARGS`` to the end, stderr kept."""
    kw.setdefault("stderr", subprocess.PIPE)
    return subprocess.run([sys.executable, "-m", "jaccli", *map(str, args)], preexec_fn=_child(limit, close_stdout),
                          timeout=120, **kw)


def popen(*args, **kw):
    """``python -m jaccli ARGS`` started, stdout and stderr pipes."""
    return subprocess.Popen([sys.executable, "-m", "jaccli", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, preexec_fn=_child(), **kw)


# ---------------------------------------------------------------- standard output


def _with_batch(args, configs):
    return [configs if a == "CONFIGS" else a for a in args]


@pytest.mark.parametrize("args, far", [
    (["fk", "puma560", "-q", "0,0,0,0,0,0"], ""),                                  # a table
    (["fk", "puma560", "-q", "0,0,0,0,0,0", "--json"], ""),
    (["fk", "planar-2r", "--batch", "CONFIGS", "--json"], " (no line of the input done)"),       # JSON Lines
    (["jacobian", "planar-2r", "--batch", "CONFIGS", "--format", "csv"], " (no line of the input done)"),
])
def test_stdout_on_a_full_device_is_one_line_exit_74(configs, args, far):
    with open("/dev/full", "w") as full:
        res = jaccli(*_with_batch(args, configs), stdout=full, text=True)
    assert (res.returncode, res.stderr) == (74, f"Error: cannot write stdout: No space left on device{far}\n")


@pytest.mark.parametrize("fmt, header", [("json", 0), ("csv", 1)])
def test_a_full_disk_mid_batch_says_how_far_and_leaves_whole_lines(tmp_path, configs, fmt, header):
    """The file may grow to 8 MB: the first chunk of output fits, a later one does not.
    The file is cut back to the last whole chunk, and the message names its last line."""
    out = tmp_path / "out"
    with open(out, "w") as fh:
        res = jaccli("fk", "planar-2r", "--batch", configs, "--format", fmt, stdout=fh, text=True,
                     limit=8_000_000)
    assert res.returncode == 74, res.stderr
    (line,) = res.stderr.splitlines()
    assert line.startswith("Error: cannot write stdout: File too large (after line ")
    n = int(line.split("after line ")[1].split()[0])
    text = out.read_text()
    assert 0 < n < LINES and text.endswith("\n") and text.count("\n") == n + header
    last = text.splitlines()[-1]
    q = json.loads(last)["q"] if fmt == "json" else [float(v) for v in last.split(",")[:2]]
    assert q == [n, -n]  # the last line written is the output of input line n, whole


def test_a_closed_stdout_is_a_write_error(tmp_path):
    res = jaccli("fk", "puma560", "-q", "0,0,0,0,0,0", "--json", text=True, close_stdout=True)
    assert (res.returncode, res.stderr) == (74, "Error: cannot write stdout: standard output is closed\n")
    with open(os.devnull, "rb") as read_only:  # open, but not for writing: EBADF
        res = jaccli("fk", "puma560", "-q", "0,0,0,0,0,0", stdout=read_only, text=True)
    assert (res.returncode, res.stderr) == (74, "Error: cannot write stdout: Bad file descriptor\n")


def test_draw_with_stdout_closed_still_writes_its_picture(tmp_path):
    pytest.importorskip("matplotlib")
    res = jaccli("draw", "planar-2r", "-q", "0,0", "-o", tmp_path / "arm.png", text=True, close_stdout=True)
    assert (res.returncode, res.stderr) == (0, "")
    assert (tmp_path / "arm.png").read_bytes().startswith(b"\x89PNG")


def test_a_reader_that_stops_is_quiet_exit_0(configs):
    """`jaccli … | head -1` in the middle of a long batch."""
    with popen("fk", "planar-2r", "--batch", configs, "--json") as p:
        first = p.stdout.readline()
        p.stdout.close()
        assert p.wait(timeout=60) == 0 and p.stderr.read() == b""
    assert json.loads(first)["q"] == [1, -1]


# ---------------------------------------------------------------- interrupts


class _Reader(threading.Thread):
    """Reads a process's stdout as fast as it comes; counts lines, keeps the tail."""

    def __init__(self, stream, wake_at: int):
        super().__init__(daemon=True)
        self.stream, self.wake_at, self.woken = stream, wake_at, threading.Event()
        self.size, self.lines, self.tail = 0, 0, b""

    def run(self):
        while block := self.stream.read1(1 << 16):
            self.size += len(block)
            self.lines += block.count(b"\n")
            self.tail = (self.tail + block)[-(1 << 16):]
            if self.size >= self.wake_at:
                self.woken.set()
        self.woken.set()


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
@pytest.mark.parametrize("after", [1, 5_000_000, 20_000_000])  # bytes of output read before the signal
def test_an_interrupted_batch_ends_at_a_whole_line_and_says_how_far(configs, sig, status, after):
    with popen("fk", "planar-2r", "--batch", configs, "--json") as p:
        reader = _Reader(p.stdout, after)
        reader.start()
        reader.woken.wait(60)
        p.send_signal(sig)
        reader.join(60)
        err = p.stderr.read().decode()
    assert p.returncode == status, err
    (line,) = err.splitlines()
    name = signal.Signals(sig).name
    assert line.startswith(f"Error: interrupted by {name} (after line "), line
    n = int(line.split("after line ")[1].split()[0])
    assert 0 < n < LINES and reader.lines == n and reader.tail.endswith(b"\n")
    assert json.loads(reader.tail.splitlines()[-1])["q"] == [n, -n]


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_while_waiting_for_input(sig, status):
    """A batch from a pipe that has given three lines, and waits: the three are out."""
    with popen("fk", "planar-2r", "--batch", "-", "--format", "csv", stdin=subprocess.PIPE) as p:
        p.stdin.write(b"q1,q2\n0,0\n# a comment\n1,-1\n")
        p.stdin.flush()
        got = [p.stdout.readline() for _ in range(3)]  # the header and two rows
        p.send_signal(sig)
        rest = p.stdout.read()
        err = p.stderr.read().decode()
    assert p.returncode == status
    assert err == f"Error: interrupted by {signal.Signals(sig).name} (after line 4 of the input)\n"
    assert rest == b"" and [r.split(b",")[:2] for r in got[1:]] == [[b"0.0", b"0.0"], [b"1.0", b"-1.0"]]


def test_an_interrupted_table_batch_ends_after_a_whole_report(configs):
    with popen("fk", "planar-2r", "--batch", configs, "--format", "table") as p:
        reader = _Reader(p.stdout, 20_000)
        reader.start()
        reader.woken.wait(60)
        p.send_signal(signal.SIGINT)
        reader.join(60)
        err = p.stderr.read().decode()
    assert p.returncode == 130, err
    n = int(err.split("after line ")[1].split()[0])
    last = reader.tail.decode(errors="replace").split("\n\n")[-1]  # a blank line between reports
    assert last.startswith(f"Planar 2R: q1 = {n} rad") and last.endswith("\u2518\n")  # the table's last corner


# ---------------------------------------------------------------- output files


@pytest.fixture(scope="module")
def pictures(tmp_path_factory):
    """A folder with a picture of each kind written by a run that succeeded (matplotlib's
    font cache is built then, so the runs under a size limit need not write it)."""
    pytest.importorskip("matplotlib")
    folder = tmp_path_factory.mktemp("pictures")
    for name, args in PICTURES.items():
        res = jaccli(*args, folder / name, input=b"0,0\n1,1\n2,2\n")
        assert res.returncode == 0, res.stderr
    return folder


PICTURES = {
    "arm.png": ["draw", "planar-2r", "-q", "0,0", "-o"],
    "arm.gif": ["draw", "planar-2r", "--batch", "-", "-o"],
    "map.png": ["singularities", "planar-2r", "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "21", "--plot"],
    "rates.png": ["path", "planar-2r", "-q", "0.1,0.2", "--velocity", "-1,0", "--rows", "vx,vy", "--duration", "1",
                  "--plot"],
}


@pytest.mark.parametrize("name", PICTURES)
def test_a_picture_that_cannot_be_written_leaves_the_previous_one(pictures, name):
    target = pictures / name
    before, listing = target.read_bytes(), sorted(os.listdir(pictures))
    args = PICTURES[name]
    res = jaccli(*args, target, input="0,0\n2,1\n", limit=1000, text=True)
    option = args[-1]
    assert res.returncode == 74, res.stderr
    assert res.stderr == f"Error: cannot write {option} {target}: File too large\n"
    assert target.read_bytes() == before and sorted(os.listdir(pictures)) == listing  # no temporary left


def test_a_grade_csv_that_cannot_be_written_leaves_the_previous_one(tmp_path):
    target = tmp_path / "grades.csv"
    target.write_text("name,total\nlast week,16\n")
    res = jaccli("grade", GRADE, "--csv", target, limit=100, stdout=subprocess.DEVNULL, text=True)
    assert (res.returncode, res.stderr) == (74, f"Error: cannot write --csv {target}: File too large\n")
    assert target.read_text() == "name,total\nlast week,16\n" and os.listdir(tmp_path) == ["grades.csv"]
    res = jaccli("grade", GRADE, "--csv", target, stdout=subprocess.DEVNULL, text=True)
    assert res.returncode == 0 and target.read_text().startswith("name,file,")


@pytest.mark.parametrize("where, says", [
    ("a-file/grades.csv", "Not a directory"),            # a folder that is a regular file: nothing can go in it
    ("no-such-folder/grades.csv", "No such file or directory"),
    ("/proc/grades.csv", "No such file or directory"),     # a folder no one makes files in, root included
    ("/dev/full", "it is a device, not a regular file"),
])
def test_an_output_file_that_cannot_be_made_is_one_line_exit_2(run, tmp_path, where, says):
    (tmp_path / "a-file").write_text("")
    target = where if where.startswith("/") else tmp_path / where
    res = run("grade", GRADE, "--csv", target)
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [f"Error: cannot write --csv {target}: {says}"]


def test_a_directory_is_not_a_picture(run, tmp_path):
    pytest.importorskip("matplotlib")
    (tmp_path / "arm.png").mkdir()
    res = run("draw", "planar-2r", "-q", "0,0", "-o", tmp_path / "arm.png")
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [f"Error: cannot write -o {tmp_path / 'arm.png'}: it is a directory, not a regular file"]
    assert os.listdir(tmp_path / "arm.png") == []


def test_dev_null_takes_an_output_file_and_stays_a_device(run):
    res = run("grade", GRADE, "--csv", os.devnull)
    assert res.exit_code == 0 and res.stderr == ""
    assert not os.path.isfile(os.devnull)


def test_an_interrupt_while_a_picture_is_written_leaves_the_previous_one(run, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    target = tmp_path / "arm.png"
    target.write_bytes(b"the previous picture")

    def interrupted(self, fname, **kw):
        with open(fname, "wb") as fh:
            fh.write(b"\x89PNG half")
        raise KeyboardInterrupt

    monkeypatch.setattr(Figure, "savefig", interrupted)
    res = run("draw", "planar-2r", "-q", "0,0", "-o", target)
    assert (res.exit_code, res.stderr) == (130, "Error: interrupted by SIGINT\n")
    assert target.read_bytes() == b"the previous picture" and os.listdir(tmp_path) == ["arm.png"]


# ---------------------------------------------------------------- jaccli.atomic


def test_replacing_keeps_the_old_file_until_the_new_one_is_complete(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic.replacing(target) as tmp:
            assert os.path.dirname(tmp) == str(tmp_path) and tmp.endswith(".csv")
            with open(tmp, "w") as fh:
                fh.write("half")
            assert target.read_text() == "old"
            raise RuntimeError("found late")
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["out.csv"]
    with atomic.replacing(target) as tmp, open(tmp, "w") as fh:
        fh.write("new")
    assert target.read_text() == "new" and os.listdir(tmp_path) == ["out.csv"]


def test_replacing_keeps_permissions_and_links(tmp_path):
    real, link = tmp_path / "real.csv", tmp_path / "link.csv"
    real.write_text("old")
    os.chmod(real, 0o640)
    link.symlink_to(real)
    with atomic.replacing(link) as tmp, open(tmp, "w") as fh:
        fh.write("new")
    assert link.is_symlink() and real.read_text() == "new" and (real.stat().st_mode & 0o777) == 0o640
    mask = os.umask(0o027)
    try:
        with atomic.replacing(tmp_path / "fresh.csv") as tmp, open(tmp, "w") as fh:
            fh.write("x")
    finally:
        os.umask(mask)
    assert ((tmp_path / "fresh.csv").stat().st_mode & 0o777) == 0o640  # as open() makes it under umask 027


def test_replacing_refuses_a_directory_before_writing(tmp_path):
    with pytest.raises(InputError, match="it is a directory"):
        with atomic.replacing(tmp_path, "-o pictures"):
            raise AssertionError("not reached")
