"""Nothing of the user's touched (issue 23, items 1-6 and 10-12): the fallback write never lands on an
existing file, a run folder's files that linkopt did not write are refused (never overwritten, never
listed), --resume replaces only its own design, foreign lock files are left alone, a stale lock is
taken over by exactly one contender, device nodes and FIFOs are never written or read, a symbolic
link's target is locked, names too long and a read-only remount are one line."""

from __future__ import annotations

import errno
import json
import multiprocessing
import os
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from linkopt.cli import app
from linkopt.optimize import CHECKPOINT, HISTORY, LOCK, MANIFEST, RunFolderError, output_lock_path, prepare_run
from linkopt.optimize.folder import acquire_lock

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
SMALL_YAML = "sampling: {per_dimension: 2}\noptimizer: {particles: 3, iterations: 1, seed: 11, workers: 1}\n"
runner = CliRunner()


def workdir(tmp_path: Path, name: str = "five_bar.yaml") -> tuple[Path, Path]:
    src = tmp_path / name
    src.write_text(FIVE_BAR.read_text())
    conf = tmp_path / "small.yaml"
    conf.write_text(SMALL_YAML)
    return src, conf


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() and not p.is_symlink() else p.lstat().st_mode)
            for p in sorted(folder.rglob("*"))}


def one_line(r, code: int = 2) -> str:
    assert r.exit_code == code, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "Traceback" not in r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and (code == 2 or "error:" in ln)]
    assert len(lines) == 1, r.stderr  # exit 2: nothing else on stderr; exit 1: one error among the progress
    return lines[0]


def _full_disk(monkeypatch, full: set[Path]):
    """Writing the design into a folder of ``full`` fails with ENOSPC."""
    import linkopt.cli.optimize as opt_mod
    import linkopt.optimize.run as run_mod

    real = run_mod.write_optimized

    def write(path, *a, **k):
        if Path(path).parent.resolve() in {f.resolve() for f in full}:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, *a, **k)

    monkeypatch.setattr(run_mod, "write_optimized", write)
    monkeypatch.setattr(opt_mod, "write_optimized", write, raising=False)  # where the CLI wrote it itself


# --------------------------------------------------------------------------- item 1: the fallback write
def test_the_fallback_never_overwrites_the_input_and_force_never_deletes_it(tmp_path, monkeypatch):
    """`optimize fb.yaml -o share/fb.yaml --run-dir .` with share/ full at the end."""
    src, conf = workdir(tmp_path, "fb.yaml")
    given = src.read_bytes()
    (tmp_path / "share").mkdir()
    _full_disk(monkeypatch, {tmp_path / "share"})
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["optimize", "fb.yaml", "-c", "small.yaml", "-o", "share/fb.yaml", "--run-dir", "."])
    line = one_line(r, 1)
    assert src.read_bytes() == given  # the input is untouched
    assert "wrote it to fb-1.yaml instead" in line, line
    fallback = tmp_path / "fb-1.yaml"
    assert "Optimized by linkopt" in fallback.read_text()
    files = json.loads((tmp_path / MANIFEST).read_text())["files"]
    assert "fb-1.yaml" in files and "fb.yaml" not in files and "small.yaml" not in files
    r = runner.invoke(app, ["optimize", "fb.yaml", "-c", "small.yaml", "-o", "share/fb.yaml", "--run-dir", ".",
                            "--force"])
    assert "files linkopt did not write" in " ".join(one_line(r).split())
    assert src.read_bytes() == given and fallback.exists()


def test_the_fallback_takes_a_new_name_beside_a_users_file_of_the_outputs_name(tmp_path, monkeypatch):
    src, conf = workdir(tmp_path)
    out = tmp_path / "o" / "out.yaml"
    out.parent.mkdir()
    rdir = tmp_path / "run"
    rdir.mkdir()
    (rdir / "out.yaml").write_text("my own out.yaml\n")
    _full_disk(monkeypatch, {out.parent})
    args = ["optimize", str(src), "-c", str(conf), "-o", str(out), "--run-dir", str(rdir)]
    assert f"wrote it to {rdir / 'out-1.yaml'} instead" in one_line(runner.invoke(app, args), 1)
    assert (rdir / "out.yaml").read_text() == "my own out.yaml\n"
    files = json.loads((rdir / MANIFEST).read_text())["files"]
    assert "out-1.yaml" in files and "out.yaml" not in files
    r = runner.invoke(app, [*args, "--force"])  # the user's out.yaml is not linkopt's to remove
    assert "out.yaml" in one_line(r) and (rdir / "out.yaml").read_text() == "my own out.yaml\n"


# --------------------------------------------------------------------------- item 2: the user's run files
@pytest.mark.parametrize("force", [False, True])
def test_a_users_history_in_the_run_folder_is_refused_not_overwritten(tmp_path, force):
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "mine"
    rdir.mkdir()
    (rdir / HISTORY).write_text("my measurements\n1,2,3\n")
    before = snapshot(rdir)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--run-dir", str(rdir)] + (["--force"] if force else []))
    line = " ".join(one_line(r).split())
    assert "history.csv, which linkopt did not write" in line, line
    assert snapshot(rdir) == before  # no manifest, no lock left, the file as it was
    assert not (tmp_path / "five_bar.optimized.yaml").exists()


def test_a_file_of_the_manifests_name_that_is_not_a_manifest_is_refused(tmp_path):
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "mine"
    rdir.mkdir()
    (rdir / MANIFEST).write_text("my notes, not JSON")
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--run-dir", str(rdir)])
    assert "is not a linkopt manifest" in one_line(r)
    assert (rdir / MANIFEST).read_text() == "my notes, not JSON"


def test_plots_never_replace_a_users_file_of_that_name(tmp_path):
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "run"
    rdir.mkdir()
    (rdir / "before_after.png").write_bytes(b"my picture")
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--run-dir", str(rdir), "--plots"])
    assert "before_after.png, which linkopt did not write" in " ".join(one_line(r).split())
    assert (rdir / "before_after.png").read_bytes() == b"my picture"


# --------------------------------------------------------------------------- item 3: --resume -o another file
def test_resume_replaces_only_the_design_this_run_wrote(tmp_path):
    src, conf = workdir(tmp_path)
    rdir, out, mine = tmp_path / "run", tmp_path / "out.yaml", tmp_path / "mine.yaml"
    base = ["optimize", str(src), "-c", str(conf), "--run-dir", str(rdir)]
    assert runner.invoke(app, [*base, "-o", str(out)]).exit_code in (0, 1)
    mine.write_text("name: my own design\n")
    r = runner.invoke(app, [*base, "-o", str(mine), "--resume", "--iterations", "2"])
    line = one_line(r)
    assert "mine.yaml exists and is not the design this run wrote" in line and "--force" in line
    assert mine.read_text() == "name: my own design\n"
    r = runner.invoke(app, [*base, "-o", str(out), "--resume", "--iterations", "2"])  # its own design: replaced
    assert r.exit_code in (0, 1) and "Traceback" not in r.output, r.output
    assert "(2 iterations)" in out.read_text()
    out.write_text(out.read_text() + "# my edit\n")  # changed since: no longer only linkopt's
    r = runner.invoke(app, [*base, "-o", str(out), "--resume", "--iterations", "3"])
    assert "is not the design this run wrote (or it changed since)" in one_line(r)
    assert out.read_text().endswith("# my edit\n")


# --------------------------------------------------------------------------- item 4: foreign lock files
@pytest.mark.parametrize("where", ["run folder", "output"])
def test_a_lock_file_linkopt_did_not_write_is_left_alone(tmp_path, where):
    src, conf = workdir(tmp_path)
    rdir, out = tmp_path / "run", tmp_path / "out.yaml"
    rdir.mkdir()
    lock = rdir / LOCK if where == "run folder" else output_lock_path(out)
    lock.write_text("not json: my own file")
    old = time.time() - 60
    os.utime(lock, (old, old))  # older than any grace period
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(out), "--run-dir", str(rdir)])
    assert "is not a lock linkopt wrote" in one_line(r)
    assert lock.read_text() == "not json: my own file" and not out.exists()


# --------------------------------------------------------------------------- item 5: the stale lock race
def _race(path: Path, trials: int, contenders: int, Barrier, Value, start_contender) -> list[int]:
    """Lay a stale lock (a dead PID's) at ``path``, let every contender try it at once, count the winners
    (who hold it until all have tried); ``trials`` times."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    start, done, wins = Barrier(contenders + 1), Barrier(contenders + 1), Value("i", 0)
    workers = [start_contender(str(path), trials, start, done, wins) for _ in range(contenders)]
    counts = []
    try:
        for _ in range(trials):
            path.write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(), "started": "then"}))
            wins.value = 0
            start.wait(60)
            done.wait(60)  # every contender has tried; the winners hold the lock
            counts.append(wins.value)
            done.wait(60)  # the winners have released it
    finally:
        for w in workers:
            w.join(30)
            if hasattr(w, "kill") and w.is_alive():  # a process stuck in a broken race: not left behind
                w.kill()
                w.join(5)
    return counts


def _contender(path: str, trials: int, start, done, wins) -> None:
    """One contender of `_race` (a thread or a spawned process)."""
    from linkopt.optimize.folder import RunFolderError, acquire_lock

    for _ in range(trials):
        try:
            start.wait(60)
            try:
                lock = acquire_lock(Path(path), "the run folder")
            except RunFolderError:
                lock = None
            with wins.get_lock():
                wins.value += lock is not None
            done.wait(60)
            if lock is not None:
                lock.release()
            done.wait(60)
        except threading.BrokenBarrierError:  # the race was called off (a contender failed): stop
            return


class _SharedInt:
    """multiprocessing.Value's interface for threads."""

    def __init__(self, typecode: str, value: int):
        self.value, self._lock = value, threading.Lock()

    def get_lock(self):
        return self._lock


def test_a_stale_lock_is_taken_over_by_exactly_one_of_many_threads(tmp_path):
    def start(*args):
        t = threading.Thread(target=_contender, args=args)
        t.start()
        return t

    counts = _race(tmp_path / LOCK, 200, 8, threading.Barrier, _SharedInt, start)
    assert counts == [1] * 200, {k: counts.count(k) for k in set(counts)}


def test_a_stale_lock_is_taken_over_by_exactly_one_of_several_processes(tmp_path):
    ctx = multiprocessing.get_context("spawn")

    def start(*args):
        p = ctx.Process(target=_contender, args=args)
        p.start()
        return p

    counts = _race(tmp_path / LOCK, 30, 3, ctx.Barrier, ctx.Value, start)
    assert counts == [1] * 30, {k: counts.count(k) for k in set(counts)}


def test_a_live_flock_holder_is_refused_even_with_its_pid_text_gone(tmp_path):
    path = tmp_path / LOCK
    held = acquire_lock(path, "the run folder")
    try:
        path.write_text("")  # a holder between its create and its write
        with pytest.raises(RunFolderError) as e:
            acquire_lock(path, "the run folder")
        assert e.value.reason == "locked"
    finally:
        held.release()
    assert not path.exists()
    acquire_lock(path, "the run folder").release()


# --------------------------------------------------------------------------- item 6: devices, FIFOs, links
def _special_files(tmp_path: Path, suffix: str) -> list[Path]:
    """A FIFO, and (as root) a character device node of our own (never the system's /dev/null)."""
    fifo = tmp_path / f"fifo{suffix}"
    os.mkfifo(fifo)
    made = [fifo]
    try:
        os.mknod(tmp_path / f"null{suffix}", 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        made.append(tmp_path / f"null{suffix}")
    except (PermissionError, OSError):
        pass
    link = tmp_path / f"link{suffix}"
    link.symlink_to(made[-1])
    return made + [link]


@pytest.mark.parametrize("command, suffix", [
    (["export", str(FIVE_BAR), "--force", "--mjcf"], ".xml"),
    (["export", str(FIVE_BAR), "--force", "--urdf"], ".urdf"),
    (["plot", str(FIVE_BAR), "--space", "none", "--draw", "--force", "-o"], ".png"),
    (["trace", str(FIVE_BAR), "--ee", "PATH", "--force", "-o"], ".csv"),
    (["check", str(FIVE_BAR), "--dense", "2", "--csv"], ".csv"),
])
def test_outputs_that_are_not_regular_files_are_refused_even_with_force(tmp_path, command, suffix):
    for target in _special_files(tmp_path, suffix):
        kind = stat.S_IFMT(target.stat().st_mode)
        args = [str(tmp_path / "path.csv") if a == "PATH" else a for a in command]
        (tmp_path / "path.csv").write_text("t,x,y\n0,0,90\n")
        r = runner.invoke(app, [*args, str(target)])
        assert "not a regular file" in one_line(r), target
        assert stat.S_IFMT(target.stat().st_mode) == kind  # still the FIFO or the device


def test_examples_copy_refuses_a_fifo_among_the_copies_even_with_force(tmp_path):
    os.mkfifo(tmp_path / "five_bar.yaml")
    r = runner.invoke(app, ["examples", "--copy", str(tmp_path), "--force"])
    assert "is a FIFO, not a regular file" in one_line(r)
    assert stat.S_ISFIFO((tmp_path / "five_bar.yaml").lstat().st_mode) and len(list(tmp_path.iterdir())) == 1


def test_optimize_refuses_a_device_or_fifo_output_even_with_force(tmp_path):
    src, conf = workdir(tmp_path)
    for target in _special_files(tmp_path, ".yaml"):
        kind = stat.S_IFMT(target.stat().st_mode)
        r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(target), "--force",
                                "--run-dir", str(tmp_path / "run")])
        assert "not a regular file" in one_line(r) and stat.S_IFMT(target.stat().st_mode) == kind
    assert not (tmp_path / "run").exists()


def test_an_output_through_a_symbolic_link_locks_and_writes_the_file_it_names(tmp_path):
    src, conf = workdir(tmp_path)
    real, link = tmp_path / "real.yaml", tmp_path / "link.yaml"
    real.write_text("old design\n")
    link.symlink_to(real)
    assert output_lock_path(link) == output_lock_path(real)
    with prepare_run(src, real, tmp_path / "first.run", force=True):
        with pytest.raises(RunFolderError) as e:
            prepare_run(src, link, tmp_path / "second.run", force=True)
        assert e.value.reason == "locked"
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(link), "--force"])
    assert r.exit_code in (0, 1) and "Traceback" not in r.output, r.output
    assert link.is_symlink() and "Optimized by linkopt" in real.read_text()


# --------------------------------------------------------------------------- item 10: a FIFO among the run files
def _unblock_later(fifo: Path, seconds: float = 8.0) -> threading.Thread:
    """Should linkopt open the FIFO for reading and block, write to it after ``seconds`` so the test ends."""
    def feed():
        time.sleep(seconds)
        try:
            fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
        except OSError:
            return  # nobody reads it: linkopt did not block on it
        os.write(fd, b"{}")
        os.close(fd)

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    return t


@pytest.mark.parametrize("name", [CHECKPOINT, HISTORY, MANIFEST])
def test_a_fifo_in_the_run_folder_is_refused_at_once_never_read(tmp_path, name):
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "five_bar.optimized.run"
    assert runner.invoke(app, ["optimize", str(src), "-c", str(conf)]).exit_code in (0, 1)
    (rdir / name).unlink()
    os.mkfifo(rdir / name)
    feeder = _unblock_later(rdir / name)
    t0 = time.perf_counter()
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--resume", "--iterations", "2"])
    seconds = time.perf_counter() - t0
    line = one_line(r)
    assert "is a FIFO" in line and name in line, line
    assert seconds < 5.0 and stat.S_ISFIFO((rdir / name).lstat().st_mode)
    feeder.join(10)


# --------------------------------------------------------------------------- item 11: names too long
LONG = "n" * 300


@pytest.mark.parametrize("args, flag", [
    (["export", str(FIVE_BAR), "--mjcf", LONG + ".xml"], "--mjcf"),
    (["export", str(FIVE_BAR), "--urdf", LONG + ".urdf"], "--urdf"),
    (["new", LONG], "-o"),
    (["new", "x", "-o", LONG], "-o"),
    (["trace", str(FIVE_BAR), "--ee", "PATH", "-o", LONG + ".csv"], "-o"),
    (["trace", str(FIVE_BAR), "--ee", "PATH", "--plot", LONG + ".png"], "--plot"),
    (["check", str(FIVE_BAR), "--dense", "2", "--csv", LONG + ".csv"], "--csv"),
    (["plot", str(FIVE_BAR), "-o", LONG + ".png"], "-o"),
    (["plot", str(FIVE_BAR), "--data", LONG + ".npz"], "--data"),
    (["examples", "--copy", LONG], "--copy"),
    (["check", str(FIVE_BAR), "-c", LONG], None),
    (["optimize", str(FIVE_BAR), "-c", LONG + ".yaml"], None),
    (["optimize", str(FIVE_BAR), "-o", LONG + ".yaml"], None),
    (["optimize", str(FIVE_BAR), "--run-dir", LONG], None),
    (["check", LONG + ".yaml"], None),
    (["trace", str(FIVE_BAR), "--ee", LONG + ".csv"], None),
])
def test_a_name_longer_than_the_file_system_takes_is_one_line(tmp_path, monkeypatch, args, flag):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "path.csv").write_text("t,x,y\n0,0,90\n")
    r = runner.invoke(app, ["path.csv" if a == "PATH" else a for a in args])
    line = one_line(r)
    assert "too long" in line or "bytes long" in line, line
    if flag is not None:
        assert f"command line: {flag}:" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.csv"]


def test_a_default_output_too_long_for_its_input_is_one_line(tmp_path):
    src, conf = workdir(tmp_path, "m" * 245 + ".yaml")  # the input fits; NAME.optimized.yaml does not
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf)])
    assert "bytes long, more than the 255" in one_line(r)


# --------------------------------------------------------------------------- item 12: read-only at the end
def test_a_read_only_remount_at_the_end_is_one_line_not_a_traceback(tmp_path, monkeypatch):
    """The output's folder full, then every unlink of a lock fails with EROFS (remounted read-only)."""
    src, conf = workdir(tmp_path)
    out = tmp_path / "o" / "out.yaml"
    out.parent.mkdir()
    rdir = tmp_path / "run"
    _full_disk(monkeypatch, {out.parent})
    real_unlink = Path.unlink

    def read_only(self, *a, **k):
        if self.name.endswith(".lock"):
            raise OSError(errno.EROFS, "Read-only file system", str(self))
        return real_unlink(self, *a, **k)

    monkeypatch.setattr(Path, "unlink", read_only)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(out), "--run-dir", str(rdir)])
    assert "instead" in one_line(r, 1)
    monkeypatch.undo()
    # the locks stayed behind (they could not be removed) and are stale: the next run takes them over
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(out), "--run-dir", str(rdir), "--force"])
    assert r.exit_code in (0, 1) and "Traceback" not in r.output, r.output
    assert not (rdir / LOCK).exists() and not output_lock_path(out).exists()
