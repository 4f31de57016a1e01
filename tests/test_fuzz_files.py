"""Issue 15, deliver 6: fuzzing the shipped mechanism files.

Each case mutates one of ``mechanisms/*.yaml`` (delete or rename a key, change a value's
type, scale a number by 0, -1, 1e300 or make it a nan/inf text, insert a control
character, add an anchor and aliases, truncate the text) and asserts that
`parse_mechanism` either succeeds or raises one `MechanismError` (one line), in bounded
time and memory; for some cases ``linkopt check --samples 2`` runs in-process on a tmp
file and must exit 0, 1 or 2 with no traceback. Deterministic (``derandomize=True``, no
example database), and small enough for CI (about 20 s of CPU).
"""

from __future__ import annotations

import re
import time
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import parse_mechanism

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "mechanisms").glob("*.yaml"))
TEXTS = {p.name: p.read_text(encoding="utf-8") for p in FILES}
NAMES = sorted(TEXTS)
SECONDS = 5.0  # per case
MEGABYTES = 100  # peak memory the loader may allocate per case
runner = CliRunner()

_KEY = re.compile(r"(?m)(?<![\w.])([A-Za-z_][\w]*)(?=:\s)")  # a mapping key (block or flow)
_NUMBER = re.compile(r"(?<![\w.+-])(-?\d+(?:\.\d+)?)(?![\w.])")  # a plain number
_VALUE = re.compile(r"(?<=: )([^\s{}\[\],#][^,{}\[\]\n#]*)")  # a scalar after a key

CONTROL = "\x00\x01\x07\x08\x0b\x0c\x1b\x7f\x85\ufffe"
SCALES = ["0", "-1", "1.0e+300", "-1.0e+300", "1e300", "nan", ".nan", ".inf", "-.inf", "1.0e-300", "99999999999",
          "1" + "0" * 40]
REPLACEMENTS = ["[]", "{}", "~", "true", "''", "x", "[1, 2]", "{a: 1}", "0", "-1", "1.5", "[0, 0, 0]",
                "[[1, 2], [3, 4]]", "!!binary aGVsbG8=", "2021-02-30", "*missing", "&anchor 1"]


def _spans(pattern: re.Pattern, text: str) -> list[tuple[int, int]]:
    return [m.span(1) for m in pattern.finditer(text)]


@st.composite
def mutated(draw) -> tuple[str, str]:
    """(file name, mutated text): one to three mutations of a shipped file."""
    name = draw(st.sampled_from(NAMES))
    text = TEXTS[name]
    for _ in range(draw(st.integers(1, 3))):
        text = draw(_mutation(text))
    return name, text


def _mutation(text: str):
    kinds = ["delete_key", "rename_key", "retype", "scale", "control", "alias", "truncate", "duplicate_line"]
    return st.sampled_from(kinds).flatmap(lambda kind: _MUTATIONS[kind](text))


def _pick(text: str, pattern: re.Pattern):
    spans = _spans(pattern, text)
    if not spans:
        return st.just(None)
    return st.sampled_from(spans)


def _delete_key(text: str):
    lines = text.splitlines(keepends=True)
    return st.integers(0, max(0, len(lines) - 1)).map(lambda i: "".join(lines[:i] + lines[i + 1:]))


def _rename_key(text: str):
    return st.tuples(_pick(text, _KEY), st.sampled_from(["typo", "Type", "at2", "bodys", "motor", "range", "linkopt"])).map(
        lambda a: text if a[0] is None else text[: a[0][0]] + a[1] + text[a[0][1]:])


def _retype(text: str):
    return st.tuples(_pick(text, _VALUE), st.sampled_from(REPLACEMENTS)).map(
        lambda a: text if a[0] is None else text[: a[0][0]] + a[1] + text[a[0][1]:])


def _scale(text: str):
    return st.tuples(_pick(text, _NUMBER), st.sampled_from(SCALES)).map(
        lambda a: text if a[0] is None else text[: a[0][0]] + a[1] + text[a[0][1]:])


def _control(text: str):
    return st.tuples(st.integers(0, len(text)), st.sampled_from(CONTROL)).map(lambda a: text[: a[0]] + a[1] + text[a[0]:])


def _alias(text: str):
    """An anchored value used again elsewhere, or a small alias bomb in front of the file."""
    bomb = "".join(f"b{i}: &b{i} [" + ", ".join([f"*b{i - 1}" if i else "1"] * 9) + "]\n" for i in range(9))

    def apply(a):
        span, where, mode = a
        if mode == "bomb":
            return bomb + text
        if span is None:
            return text
        value = text[span[0]: span[1]]
        out = text[: span[0]] + "&fz " + value + text[span[1]:]
        spans = [s for s in _spans(_VALUE, out) if s[0] > span[1] + 4]
        if not spans:
            return out
        s = spans[where % len(spans)]
        return out[: s[0]] + "*fz" + out[s[1]:]

    return st.tuples(_pick(text, _VALUE), st.integers(0, 1000), st.sampled_from(["reuse", "bomb", "reuse"])).map(apply)


def _truncate(text: str):
    return st.integers(0, len(text)).map(lambda n: text[:n])


def _duplicate_line(text: str):
    lines = text.splitlines(keepends=True)
    return st.integers(0, max(0, len(lines) - 1)).map(lambda i: "".join(lines[: i + 1] + lines[i:]))


_MUTATIONS = {"delete_key": _delete_key, "rename_key": _rename_key, "retype": _retype, "scale": _scale,
              "control": _control, "alias": _alias, "truncate": _truncate, "duplicate_line": _duplicate_line}

FUZZ = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.slow
@FUZZ
@given(mutated())
def test_mutated_files_load_or_give_one_error(case):
    name, text = case
    t0 = time.perf_counter()
    tracemalloc.start()
    try:
        parse_mechanism(text, name)
    except MechanismError as e:
        assert "\n" not in str(e), str(e)
        assert e.file == name
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert time.perf_counter() - t0 < SECONDS
    assert peak < MEGABYTES * 2**20, f"{peak / 2**20:.0f} MB"


@settings(max_examples=30, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture])
@pytest.mark.slow
@given(mutated())
def test_mutated_files_through_check(tmp_path, case):
    name, text = case
    path = tmp_path / name
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    t0 = time.perf_counter()
    r = runner.invoke(app, ["check", str(path), "--samples", "2"])
    assert r.exit_code in (0, 1, 2), (r.exit_code, r.output, r.exception)
    assert "Traceback" not in r.output, r.output
    if r.exception is not None:
        assert isinstance(r.exception, SystemExit), repr(r.exception)
    if r.exit_code == 2:
        assert r.output.strip().count("\n") == 0, r.output
    assert time.perf_counter() - t0 < 4 * SECONDS


@pytest.mark.parametrize("name", NAMES)
def test_every_truncation_point_of_a_line_start(name):
    """Truncated at each line start (the likeliest cut of a partial copy): success or one error."""
    text = TEXTS[name]
    for m in re.finditer(r"\n", text):
        try:
            parse_mechanism(text[: m.start()], name, check_rank=False)
        except MechanismError as e:
            assert "\n" not in str(e)
