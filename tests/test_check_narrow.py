"""The check's table in a narrow terminal (80 columns): numbers and header words whole, nothing cut off."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from linkopt.cli.check import _narrow_layout
from terminal import run_in_terminal

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals are POSIX")
@pytest.mark.parametrize("name", ["five_bar_payload", "neck_3dof"])
def test_the_table_fits_80_columns_with_every_number_whole(name):
    r = run_in_terminal(["check", f"mechanisms/optimized/{name}.yaml"], ROOT, timeout=120, cols=80, rows=40)
    assert r.code == 0, r.text[-2000:]
    lines = r.text.splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith(f"{name.replace('_', '-')} ("))
    last = next(i for i, line in enumerate(lines) if line.startswith("f_design = "))
    table = lines[first + 1:last]
    assert table and all(len(line) <= 80 for line in table), [line for line in table if len(line) > 80]
    assert not [line for line in table if "…" in line], "\n".join(table)
    words = " ".join(" ".join(table).split())
    for word in ("reached", "residual", "adversarial", "culled"):
        assert word in words, words
    if name == "five_bar_payload":  # eight columns: the borders go so that all of them fit
        assert "effort" in words and "ratio" in words and "┃" not in words


def test_the_layout_keeps_words_and_numbers_and_gives_up_where_nothing_fits():
    headers, columns = ["target (x mm)", "residual"], [["-30, 50", "0, 110"], ["3.81e-10", "7.9e-06"]]
    assert _narrow_layout(headers, columns, 80) == (False, None)  # fits as it is
    light, widths = _narrow_layout(headers, columns, 20)
    assert widths[1] >= len("3.81e-10") and widths[0] >= len("target")
    assert sum(widths) + (2 * 2 - 2 if light else 3 * 2 + 1) <= 20
    assert _narrow_layout(headers, columns, 10) == (False, None)
