"""``linkopt check``: is every target reachable, away from singularities? (the sampled check, optionally dense)."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import List, Optional

import typer
from rich.markup import escape
from rich.table import Table

from ..errors import MechanismError
from .app import EXIT_FAIL, EXIT_INTERRUPT, EXIT_USAGE, _guard, app, flag_error
from .outputs import check_output, write_output
from .progress import task
from .render import (
    NO_LIMIT,
    QUIET,
    VERBOSE,
    err,
    fmt,
    out,
    print_error,
    print_json,
    quiet_option,
    verbose_option,
    verbosity,
)

__all__ = ["check"]


@app.command(epilog="Examples:\n\n- `linkopt check mechanisms/five_bar.yaml`\n- `linkopt check mechanisms/optimized/five_bar.yaml --dense 60`\n- `linkopt check mechanisms/optimized/neck_2dof.yaml --tolerance`")
@_guard  # a file's bad input is reported and the next file checked; this guards the rest (exit 2, Ctrl-C 130)
def check(
    files: List[Path] = typer.Argument(..., help="Mechanism files (YAML)."),
    config: Optional[Path] = typer.Option(None, "--config", "-c", help="Run configuration: a file, or the name of a shipped one (e.g. five_bar_quick; see linkopt examples). Default: configs/default.yaml values."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON (one object per file; a list for several)."),
    samples: Optional[int] = typer.Option(None, "--samples", min=2, help="Targets per end-effector variable (overrides sampling.per_dimension)."),
    dense: Optional[int] = typer.Option(None, "--dense", min=2, help="Also sweep an N^d grid of the target box by continuation."),
    no_limit: bool = typer.Option(False, "--no-limit", help="Run even a check estimated to take over 1 h or 4 GB (refused by default)."),
    csv_out: Optional[Path] = typer.Option(None, "--csv", help="With --dense and one file: write one row per dense cell to this CSV file (a new file)."),
    tolerance: bool = typer.Option(False, "--tolerance", help="Also certify the design at the file's fabrication tolerance: judge perturbed copies (Monte Carlo), exit 1 below the required pass rate."),
    tolerance_position: Optional[float] = typer.Option(None, "--tolerance-position", help="With --tolerance (implied): the position tolerance D (file length units) instead of the file's."),
    trials: Optional[int] = typer.Option(None, "--trials", min=1, help="With --tolerance (implied): perturbed copies (overrides robustness.trials)."),
    workers: int = typer.Option(0, "--workers", "-w", min=0, help="With --tolerance: processes for the copies (0: one per core); the result does not depend on it."),
    quiet: bool = quiet_option(),
    verbose: bool = verbose_option("a line per file as it is checked"),
):
    """Check designs: is every target reachable, away from singularities? Exit 0 if all pass, 1 if any fails,
    2 on bad input (a file that cannot be read is reported and the others checked; with --json nothing
    is printed for it), 130 interrupted.

    The number of targets (samples^d) and of dense cells (dense^d, d end-effector variables) is
    bounded: a request estimated to take over 1 h or 4 GB (`linkopt.analysis.estimate`) is refused
    with the estimate and the largest value within the limits, unless --no-limit.

    --csv OUT.csv (with --dense, one file) writes the dense cells, one row each in grid order (the first
    end-effector variable slowest), after a header row: each end-effector variable (the cell's target),
    reached (1/0), each motor (empty where not reached), f_sing, sigma_min_fk, sigma_min_bk, two_way_error
    (length unit; inf where FK failed) and two_way_ok (1/0), in the file's units. It is written atomically
    and only if the file loads; an existing OUT.csv is refused (check has no --force).

    --tolerance (implied by --tolerance-position, --trials): certify the file's `tolerance:` block with
    robustness.trials perturbed copies judged like the design (its α−, reference length): pass rate and
    95 % Wilson interval, failure reasons, worst copies, tolerance margin; with --json a `robustness`
    object, and `ok` needs the pass rate too (docs/mechanism-format.md, "Fabrication tolerance").

    --quiet prints only the PASS/FAIL line of each file and errors; --verbose adds "checking FILE …" on
    stderr even when piped.
    """
    from ..io import check_document, csv_text, dense_rows
    level = verbosity(quiet, verbose)
    robust, over = _request(tolerance, tolerance_position, trials, samples)
    if csv_out is not None:
        _check_csv(csv_out, files, dense)
    results, bad = [], False
    try:
        for f in files:
            try:
                mech, cfg = _load(f, config, over, samples, dense, no_limit,
                                  robust and (tolerance_position, max(1, workers or os.cpu_count() or 1)))
            except MechanismError as e:
                print_error(e)
                bad = True
                continue
            checked = _check_one(f, mech, cfg, dense, robust, workers, level, as_json)
            rep = check_document(checked)
            if csv_out is not None:
                write_output(csv_out, csv_text(*dense_rows(mech, checked.dense)).encode("utf-8"), "--csv")
                if not as_json:
                    out.print(f"dense cells written to {csv_out}", highlight=False, markup=False, soft_wrap=True)
            results.append((mech, rep))
            if not as_json:
                _render_check(mech, rep, level)
    except KeyboardInterrupt:
        err.print("[yellow]interrupted[/]")
        raise typer.Exit(EXIT_INTERRUPT)
    if as_json and results:  # nothing on stdout when no file could be checked
        reps = [r for _, r in results]
        print_json(reps[0] if len(files) == 1 and len(reps) == 1 else reps)
    elif len(files) > 1 and level > QUIET:
        _render_summary(results)
    if bad:
        raise typer.Exit(EXIT_USAGE)
    raise typer.Exit(0 if all(r["ok"] for _, r in results) else EXIT_FAIL)


def _check_one(f: Path, mech, cfg, dense, robust: bool, workers: int, level: int, as_json: bool):
    """One file's `CheckReport` (`linkopt.usecases.check_design`), with a progress line while it works."""
    from ..analysis import warm_up
    from ..usecases import check_design
    warm_up(mech, cfg, parts=True)  # its clearance and effort kernels compiled (once, said) before the progress line
    with task(f"check {mech.name}", level=level, as_json=as_json) as bar:
        if level == VERBOSE:
            bar.line(f"checking {f} …")

        def certifying(trials: int) -> None:
            bar.title, bar.unit = f"certify {mech.name}", "copies"

        return check_design(mech, cfg, dense=dense, tolerance=robust, workers=workers, progress=bar.callback,
                            on_certify=certifying)


def _check_csv(path: Path, files: list, dense: int | None) -> None:
    """Before any work: --csv needs --dense and one file, and names a new, writable file."""
    if not dense:
        raise flag_error("the CSV holds the dense check's cells: add --dense N (e.g. --dense 30)", "--csv")
    if len(files) != 1:
        raise flag_error(f"one CSV per check: give one mechanism file, got {len(files)}", "--csv")
    check_output(path, "--csv", example="cells.csv")
    if path.exists():
        raise flag_error(f"{path} exists and check has no --force: remove it or name another file", "--csv")


def _request(tolerance: bool, position: float | None, trials: int | None, samples: int | None):
    """(certify?, the configuration's overrides by flags); a negative --tolerance-position refused."""
    import numpy as np
    if position is not None and not (position >= 0 and np.isfinite(position)):
        raise flag_error(f"expected a non-negative length (file units), got {position:g}", "--tolerance-position")
    over = {**({"robustness": {"trials": trials}} if trials else {}),
            **({"sampling": {"per_dimension": samples}} if samples else {})}
    return tolerance or position is not None or trials is not None, over


def _load(f: Path, config, over: dict, samples, dense, no_limit: bool, robust):
    """(mechanism, resolved configuration) of one file, checked within the limits; ``robust``:
    False, or (the --tolerance-position value, the certificate's workers)."""
    from ..io import load_mechanism, resolve_config
    mech = load_mechanism(f)
    cfg = resolve_config(mech, config, over or None)
    if robust:
        mech = _with_tolerance(mech, robust[0])
    if not no_limit:
        _within_limits(mech, cfg, samples, dense, config, robust[1] if robust else 0, over.get("robustness", {}).get("trials"))
    return mech, cfg


def _with_tolerance(mech, position: float | None):
    """``mech`` with the tolerance to certify: its file's, its position part replaced by ``position`` (file units)."""
    from ..model import Tolerance
    if position is None:
        if mech.tolerance is None:
            raise MechanismError("no tolerance: block to certify; add one, e.g. tolerance: {position: 0.25, "
                                 "axis: 0.5} (file units), or give --tolerance-position D", file=mech.source)
        return mech
    axis = mech.tolerance.axis if mech.tolerance is not None else 0.0
    return replace(mech, tolerance=Tolerance(position * mech.units.length_scale, axis))


def _within_limits(mech, cfg, samples: int | None, dense: int | None, config: Path | None,
                   robust_workers: int = 0, trials: int | None = None) -> None:
    """Refuse (`MechanismError`) a number of targets, dense cells or copies estimated beyond the limits."""
    from ..analysis import estimate
    from ..io import config_error
    d, bodies = len(mech.end_effector), mech.n_bodies
    k = int(cfg.sampling.per_dimension)
    e = estimate("targets", k, d, bodies)
    if not e.within:
        message = f"{k} per variable gives, on {mech.name}, {e.describe()}; {NO_LIMIT}"
        if samples:
            raise flag_error(message, "--samples")
        raise config_error(mech, config, "sampling.per_dimension", message)
    if dense:
        e = estimate("cells", dense, d, bodies)
        if not e.within:
            raise flag_error(f"{dense} per variable gives, on {mech.name}, {e.describe()}; {NO_LIMIT}", "--dense")
    if robust_workers:
        rc = cfg.robustness
        e = estimate("targets", int(rc.trials), 1, bodies, multiplier=k ** d * (1 + int(rc.margin_steps)),
                     workers=robust_workers, over="", unit="copies", concurrent=robust_workers / int(rc.trials))
        if not e.within:
            message = (f"{rc.trials} copies (each judged on {k ** d} targets, at the margin's "
                       f"{1 + int(rc.margin_steps)} tolerance levels) give, on {mech.name}, {e.describe()}; {NO_LIMIT}")
            if trials:
                raise flag_error(message, "--trials")
            raise config_error(mech, config, "robustness.trials", message)


_MOODS = {"good": "green", "bad": "red", "warn": "yellow"}


def _narrow_layout(headers: list[str], columns: list[list[str]], width: int) -> tuple[bool, list[int] | None]:
    """How a table of these columns fits ``width``: ``(light, widths)``, None where it fits as it is. Each
    column keeps its longest word, a column of single words (numbers) its widest cell, so that a narrow
    terminal wraps the headers and the lists at their spaces rather than cut "3.8e-…"; the borders between
    columns go (``light``) where they alone would not leave room; the room left goes to the columns in
    proportion to what they lack. None, too, where even that does not fit (rich shrinks every column)."""
    whole = [max(len(x) for x in (h, *cells)) for h, cells in zip(headers, columns)]
    words = [max(len(w) for x in (h, *cells) for w in x.split()) for h, cells in zip(headers, columns)]
    least = [max(w, max(map(len, cells), default=1)) if not any(" " in x for x in cells) else w
             for w, cells in zip(words, columns)]
    boxed = 3 * len(columns) + 1  # a cell's padding and border
    if sum(whole) + boxed <= width:
        return False, None
    for light, chrome in ((False, boxed), (True, 2 * len(columns) - 2)):
        room = width - chrome - sum(least)
        if room >= 0:
            lack = [w - m for w, m in zip(whole, least)]
            share = [room * d // max(sum(lack), 1) for d in lack]
            return light, [m + min(d, s) for m, d, s in zip(least, lack, share)]
    return False, None


def _cell(text: str, mood: str | None) -> str:
    return f"[{_MOODS[mood]}]{escape(text)}[/]" if mood else escape(text)


def _render_summary(results) -> None:
    from ..analysis import TERMS
    t = Table(title="summary", header_style="bold")
    parts = [name for name in TERMS if any(name in r for _, r in results)]
    for c in ("file", "verdict", "f_design", *parts, "dense"):
        t.add_column(c)
    for mech, r in results:
        d = r.get("dense")
        t.add_row(str(r["file"]), "[green]pass[/]" if r["ok"] else "[red]FAIL[/]", fmt(r["f_design"], 4),
                  *(fmt(r[p], 4) if p in r else "-" for p in parts),
                  "-" if d is None else ("pass" if d["ok"] else "FAIL"))
    out.print(t)


def _render_check(mech, rep, level: int) -> None:
    import numpy as np
    from ..analysis import TERMS
    if level == QUIET:
        _verdict_line(rep)
        return
    names = [v.name for v in mech.end_effector]
    units = [mech.units.length if v.is_length else mech.units.angle for v in mech.end_effector]
    # the title is a line of its own (a table's title is centred and wrapped to the table's width)
    out.print(f"{mech.name} ({rep['file']}): {len(rep['samples'])} samples, α− = {rep['alpha_minus']:.4g}",
              highlight=False, markup=False, soft_wrap=True)
    targets = [", ".join(f"{smp['target'][n]:.4g}" for n in names) for smp in rep["samples"]]
    columns = [c for name, term in TERMS.items() if name in rep for c in term.columns(mech, rep["samples"])]
    headers = ["target (" + ", ".join(f"{n} {u}" for n, u in zip(names, units)) + ")", *(c.header for c in columns)]
    light, widths = _narrow_layout(headers, [targets, *([x for x, _ in c.cells] for c in columns)], out.width)
    widths = widths or [None] * len(headers)
    t = Table(header_style="bold", **({"box": None, "pad_edge": False} if light else {}))
    t.add_column(headers[0], width=widths[0])
    for c, w in zip(columns, widths[1:]):
        t.add_column(c.header, justify="right" if c.right else "left", width=w)
    for i, target in enumerate(targets):
        t.add_row(target, *(_cell(*c.cells[i]) for c in columns))
    out.print(t)
    d = rep.get("dense")
    if d is not None:
        out.print(f"dense check: {d['cells']} cells in {d['seconds']:.1f} s; unreachable {d['unreachable']}, "
                  f"f_sing > α− {d['over_alpha_minus']}, two-way failures {d['two_way_failures']}; "
                  f"min σ_min FK {fmt(d['min_sigma_fk'] or 0, 3)}, min σ_min BK {fmt(d['min_sigma_bk'] or 0, 3)}, "
                  f"max f_sing {fmt(d['max_f_sing'] if d['max_f_sing'] is not None else np.inf, 4)}")
    shares = ", ".join(f"{name} {rep[name]:.4g}" for name in TERMS if name in rep)
    out.print(f"f_design = {rep['f_design']:.4g} ({shares}); {rep['seconds']:.2f} s")
    if "robustness" in rep:
        _render_robustness(mech, rep["robustness"])
    _verdict_line(rep)


def _render_robustness(mech, rob: dict) -> None:
    out.print(f"tolerance: {rob['summary']}", highlight=False, markup=False, soft_wrap=True)
    for r in rob["reasons"]:
        out.print(f"  {r['copies']} cop{'y' if r['copies'] == 1 else 'ies'}: {r['text']}", highlight=False,
                  markup=False, soft_wrap=True)
    for w in rob["worst"]:
        f = "inf" if w["f_design"] is None else f"{w['f_design']:.4g}"
        out.print(f"  worst: copy {w['copy']} (f_design {f}): {'; '.join(w['reasons'])}", highlight=False,
                  markup=False, soft_wrap=True)


def trials_note(rob: dict) -> str:
    """Beside a certificate's verdict: too few copies for its interval to clear ``required``."""
    need = rob.get("trials_to_show_required")
    if not need or rob["trials"] >= need or rob["interval"][0] >= rob["required"]:
        return ""
    return (f"{rob['passed']} of {rob['trials']} copies pass; {rob['trials']} copies cannot show ≥ "
            f"{100 * rob['required']:.4g} % at 95 % confidence; use --trials {need} or more")


def _verdict_line(rep) -> None:
    note = trials_note(rep["robustness"]) if rep.get("robustness") and rep["ok"] else ""
    if rep["ok"]:
        out.print(f"[bold green]PASS[/] {escape(rep['file'])}" + (f" ({escape(note)})" if note else ""),
                  soft_wrap=True)
    else:
        out.print(f"[bold red]FAIL[/] {escape(rep['file'])}: " + escape("; ".join(rep["verdict"])), soft_wrap=True)
    for w in rep.get("warnings", ()):
        err.print(f"[yellow]warning:[/] {escape(w)}", soft_wrap=True)
