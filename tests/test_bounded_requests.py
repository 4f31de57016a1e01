"""Every request bounded (issue 23, items 7-9, 13 and 15): optimize estimates its run before it starts and
refuses beyond the limits, naming the setting at its file and line (or flag); trace counts its CSV's
rows before parsing it, parses it as it reads, refuses past the limits, and reads a spreadsheet's CSV
(byte-order mark, CR line ends) while refusing times that go back and numbers float() would guess at;
a scheduler address where something other than Dask answers is refused within 5 s, nothing made;
--trials is refused in copies, at the file's line when a file gave it."""

from __future__ import annotations

import http.server
import os
import signal
import socket
import threading
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt.optimize  # where the command looks optimize_design up (inside the command)
import linkopt.analysis.budget as budget
from linkopt.analysis import estimate, run_estimate
from linkopt.analysis.budget import MAX_SECONDS
from linkopt.cli import app
from linkopt.io import count_lines, load_mechanism, read_table, resolve_config
from linkopt.optimize import estimate_run

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
OPTIMIZED = ROOT / "mechanisms" / "optimized" / "five_bar.yaml"
runner = CliRunner()


def one_line(r, *words) -> str:
    assert r.exit_code == 2, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.output, r.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def _no_work(monkeypatch):
    import linkopt.cli.optimize as opt_mod

    def never(*a, **k):
        raise AssertionError("the optimization ran")

    monkeypatch.setattr("linkopt.optimize.optimize_design", never)


def _five_bar(tmp_path: Path, config_block: str = "") -> Path:
    src = tmp_path / "five_bar.yaml"
    text = FIVE_BAR.read_text()
    src.write_text(text.replace("\nname:", f"\n{config_block}\nname:", 1) if config_block else text)
    return src


# --------------------------------------------------------------------------- item 7: optimize's estimate
@pytest.mark.parametrize("conf, where, words", [
    ("sampling:\n  per_dimension: 1000\n", "big.yaml:2: sampling.per_dimension:", "at most 12 per variable"),
    ("# many\noptimizer:\n  seed: 3\n  particles: 100000\n", "big.yaml:4: optimizer.particles:", "particles"),
])
def test_optimize_refuses_a_configuration_beyond_the_limits_at_its_line(tmp_path, monkeypatch, conf, where, words):
    _no_work(monkeypatch)
    src = _five_bar(tmp_path)
    (tmp_path / "big.yaml").write_text(conf)
    t0 = time.perf_counter()
    r = runner.invoke(app, ["optimize", str(src), "-c", str(tmp_path / "big.yaml")])
    line = one_line(r, where, words, "an iteration", "--no-limit")
    assert time.perf_counter() - t0 < 5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.yaml", "five_bar.yaml"], line  # nothing made


def test_optimize_refuses_the_mechanisms_config_block_and_the_flag(tmp_path, monkeypatch):
    _no_work(monkeypatch)
    src = _five_bar(tmp_path, "config: {sampling: {per_dimension: 400}}")
    one_line(runner.invoke(app, ["optimize", str(src)]), f"{src}:2: config.sampling.per_dimension:", "at most 12 per")
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--particles", "100000"])
    one_line(r, "command line: --particles: particles 100000", "at most")


def test_optimize_no_limit_goes_past_the_limit(tmp_path, monkeypatch):
    import linkopt.cli.optimize as opt_mod

    class Ran(Exception):
        pass

    def ran(*a, **k):
        raise Ran

    monkeypatch.setattr("linkopt.optimize.optimize_design", ran)
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--particles", "100000", "--no-limit"])
    assert isinstance(r.exception, Ran), r.output


def test_the_run_estimate_counts_copies_iterations_and_memory():
    base = dict(particles=20, iterations=100, copies=4, trials=200, margin_steps=3, workers=2)
    e = run_estimate(3, 2, 4, 2, **base)
    assert e.within and e.evaluations == 100 and e.targets == 9
    assert e.iteration_seconds == pytest.approx(100 * 9 * 4 * budget.COSTS["targets"].seconds / 2)
    assert e.run_seconds == pytest.approx(100 * e.iteration_seconds + e.certificate_seconds)
    big = run_estimate(1000, 2, 4, 2, **base)  # 1e6 targets: memory and time both beyond
    assert not big.within and big.bytes > budget.MAX_BYTES and big.largest_per_dimension == e.largest_per_dimension
    k = big.largest_per_dimension
    assert run_estimate(k, 2, 4, 2, **base).within and not run_estimate(k + 1, 2, 4, 2, **base).within
    p = run_estimate(3, 2, 4, 2, **{**base, "particles": 100000}).largest_particles
    assert run_estimate(3, 2, 4, 2, **{**base, "particles": p}).within
    assert not run_estimate(3, 2, 4, 2, **{**base, "particles": p + 1}).within


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "mechanisms").glob("*.yaml")))
def test_every_shipped_run_is_within_the_limits_on_one_core(name):
    """The shipped examples with their shipped configurations are never refused (one worker: the worst)."""
    mech = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    conf = ROOT / "configs" / f"{name}.yaml"
    e = estimate_run(mech, resolve_config(mech, conf if conf.exists() else None), workers=1)
    assert e.within, e.describe()


# --------------------------------------------------------------------------- item 13: --trials
def test_trials_beyond_the_limits_are_refused_in_copies():
    r = runner.invoke(app, ["check", str(FIVE_BAR), "--trials", "100000", "--workers", "1"])
    line = one_line(r, "command line: --trials: 100000 copies")
    largest = estimate("targets", 100000, 1, 4, multiplier=9 * 4, workers=1, unit="copies").largest
    assert largest > 100 and f"at most {largest} copies with these settings" in line, line


def test_trials_from_a_file_are_refused_at_the_files_line(tmp_path):
    src = _five_bar(tmp_path, "config:\n  robustness: {trials: 1000000}")
    one_line(runner.invoke(app, ["check", str(src), "--tolerance"]), f"{src}:3: config.robustness.trials: 1000000 copies")
    conf = tmp_path / "c.yaml"
    conf.write_text("robustness:\n  seed: 1\n  trials: 1000000\n")
    one_line(runner.invoke(app, ["check", str(FIVE_BAR), "--tolerance", "-c", str(conf)]),
             f"{conf}:3: robustness.trials: 1000000 copies")


def test_samples_per_dimension_from_a_configuration_file_has_its_line(tmp_path):
    conf = tmp_path / "c.yaml"
    conf.write_text("optimizer: {seed: 1}\nsampling:\n  per_dimension: 1000\n")
    one_line(runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(conf)]), f"{conf}:3: sampling.per_dimension:")


# --------------------------------------------------------------------------- item 8: trace's input bounded
def _circle_rows(n: int) -> str:
    th = np.linspace(0, 2 * np.pi, n)
    return "t,x,y\n" + "".join(f"{0.1 * i:.1f},{20 * np.cos(a):.4f},{80 + 20 * np.sin(a):.4f}\n"
                               for i, a in enumerate(th))


def test_trace_refuses_a_csv_beyond_the_limits_before_parsing_it(tmp_path, monkeypatch):
    path = tmp_path / "long.csv"
    path.write_text(_circle_rows(2000))
    # 2000 rows at 1 s a row and body (as if each row were 4000 times slower): 2.2 h, beyond the hour
    monkeypatch.setitem(budget.COSTS, "trace rows", budget.Cost("trace rows", seconds=1.0, bytes=80.0))

    def never(*a, **k):
        raise AssertionError("the CSV was parsed")

    monkeypatch.setattr("linkopt.io.read_table", never)  # the command reads it from the io seam when it runs
    r = runner.invoke(app, ["trace", str(OPTIMIZED), "--ee", str(path)])
    one_line(r, f"{path}: up to 2000 rows give, on five-bar", "at most 900 rows", "--no-limit")
    monkeypatch.undo()
    monkeypatch.setitem(budget.COSTS, "trace rows", budget.Cost("trace rows", seconds=1.0, bytes=80.0))
    r = runner.invoke(app, ["trace", str(OPTIMIZED), "--ee", str(path), "--no-limit", "-o", str(tmp_path / "m.csv")])
    assert r.exit_code == 0, r.output


def test_a_ten_million_row_trace_is_refused_by_the_estimate():
    e = estimate("trace rows", 10_000_000, 1, 4, over="", unit="rows")
    assert not e.within and e.seconds > MAX_SECONDS and 1_000_000 < e.largest < 10_000_000


@pytest.mark.slow
def test_a_table_is_parsed_as_it_is_read_into_arrays(tmp_path):
    path = tmp_path / "big.csv"
    path.write_text(_circle_rows(100_000))  # 2.6 MB of text, 2.4 MB of float64 arrays
    tracemalloc.start()
    table = read_table(path, ["x", "y"])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert table.values.shape == (100_000, 2) and table.lines[-1] == 100_001 and table.time[-1] == pytest.approx(9999.9)
    # the whole text as a str (2.6 MB) plus 300,000 Python floats in lists (~10 MB) was the old way
    assert peak < 6e6, peak


@pytest.mark.parametrize("data, lines", [
    (b"a\nb\nc\n", 3), (b"a\r\nb\r\nc", 3), (b"a\rb\rc\r", 3), (b"", 0), (b"a", 1), (b"\n\n", 2),
])
def test_count_lines_counts_every_kind_of_line_end(tmp_path, data, lines):
    (tmp_path / "f").write_bytes(data)
    assert count_lines(tmp_path / "f") == lines


# --------------------------------------------------------------------------- item 15: spreadsheet CSVs
def test_a_byte_order_mark_and_cr_line_ends_are_read(tmp_path):
    rows = [("0", "0", "80"), ("0.5", "5", "82")]
    for name, data in (("bom.csv", "\ufeff" + "t,x,y\n" + "".join(",".join(r) + "\n" for r in rows)),
                       ("cr.csv", "t,x,y\r" + "".join(",".join(r) + "\r" for r in rows)),
                       ("bomcrlf.csv", "\ufeff" + "t,x,y\r\n" + "".join(",".join(r) + "\r\n" for r in rows))):
        path = tmp_path / name
        path.write_bytes(data.encode("utf-8"))
        table = read_table(path, ["x", "y"])
        assert table.time_name == "t" and table.values.tolist() == [[0, 80], [5, 82]] and tuple(table.lines) == (2, 3)
        r = runner.invoke(app, ["trace", str(OPTIMIZED), "--ee", str(path)])
        assert r.exit_code == 0, (name, r.output)


@pytest.mark.parametrize("body, line, words", [
    ("t,x,y\n0,0,80\n0.5,1,80\n0.4,2,80\n", 4, "column t: '0.4' does not come after the row before's 0.5"),
    ("t,x,y\n0,0,80\n0,1,80\n", 3, "column t: '0' does not come after"),
    ("time,x,y\n-1,0,80\n", 2, "column time: '-1' is negative"),
    ("t,x,y\n0,1_0,80\n", 2, "column x: '1_0' is not a number as a table writes one; write it with the digits 0-9"),
    ("t,x,y\n0,\u0661\u0660,80\n", 2, "(it has digits or signs that are not ASCII)"),
    ("t,x,y\n0,\uff11\uff10,80\n", 2, "is not a number as a table writes one"),
    ("t,x,y\n0,0,80\n1,0,8_0.5\n", 3, "column y: '8_0.5'"),
])
def test_times_that_go_back_and_numbers_float_would_guess_are_refused_at_their_line(tmp_path, body, line, words):
    path = tmp_path / "p.csv"
    path.write_text(body, encoding="utf-8")
    one_line(runner.invoke(app, ["trace", str(OPTIMIZED), "--ee", str(path)]), f"{path}:{line}:", words)


# --------------------------------------------------------------------------- item 9: not a Dask scheduler
class _Silent:
    """A TCP listener that accepts (the kernel's backlog) and never says a word."""

    def __enter__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        return f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"

    def __exit__(self, *exc):
        self.sock.close()


class _Http:
    """An HTTP server (http.server) in a thread: it waits for a request, as a dashboard would."""

    def __enter__(self):
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()
        return f"tcp://127.0.0.1:{self.httpd.server_address[1]}"

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()


class _Http400:
    """A server that answers every connection at once with an HTTP 400 (Dask read its first 8 bytes as a
    frame length of 3 EiB)."""

    def __enter__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.stop = False
        threading.Thread(target=self._serve, daemon=True).start()
        return f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"

    def _serve(self):
        while not self.stop:
            try:
                c, _ = self.sock.accept()
            except OSError:
                return
            with c:
                c.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")

    def __exit__(self, *exc):
        self.stop = True
        self.sock.close()


@pytest.mark.parametrize("server, words", [
    (_Silent, "said nothing within 3 s"),
    (_Http, "said nothing within 3 s"),
    (_Http400, "it answered 'HTTP/1.1 400 Bad Request' (an HTTP server, not a Dask scheduler)"),
])
def test_a_scheduler_address_where_something_else_answers_is_refused_within_5_s(tmp_path, server, words):
    pytest.importorskip("distributed")
    src = _five_bar(tmp_path)
    with server() as address:
        # should it hang (as it did, in Dask's handshake), a Ctrl-C after 20 s makes the test fail instead
        watchdog = threading.Timer(20.0, os.kill, (os.getpid(), signal.SIGINT))
        watchdog.start()
        try:
            t0 = time.perf_counter()
            done = {"r": runner.invoke(app, ["optimize", str(src), "--scheduler", address])}
            done["seconds"] = time.perf_counter() - t0
        finally:
            watchdog.cancel()
    one_line(done["r"], f"command line: --scheduler: {address} is not a Dask scheduler", words)
    assert done["seconds"] < 5.0, done["seconds"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five_bar.yaml"]  # no run folder, no output
