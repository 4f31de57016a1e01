"""``linkopt bench``: medians of the kinematics core, sampling, maps and optimization; the paper's Table I.

`linkopt.bench` needs `linkopt.viz` (matplotlib, ≈0.3 s to import): imported when the command runs.
"""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from ..errors import MechanismError
from .app import _guard, app, flag_error
from .outputs import check_folder, write_output
from .render import duration, err, out, print_json

__all__ = ["bench"]

_PARTS = ("kinematics", "sampling", "physical", "plot", "optimize", "startup", "linalg")


@app.command(epilog="Examples:\n\n- `linkopt bench --only kinematics`\n- `linkopt bench --table --examples five_bar --workers 2`")
@_guard
def bench(
    repeat: int = typer.Option(200, "--repeat", min=3, help="Repetitions per kinematics timing (medians are reported)."),
    only: Optional[str] = typer.Option(None, "--only", help="Comma-separated parts: kinematics,sampling,physical,plot,optimize,startup,linalg (default: the first four)."),
    optimize: bool = typer.Option(False, "--optimize", help="Also run the full optimization of mechanisms/five_bar.yaml (minutes)."),
    table: bool = typer.Option(False, "--table", help="Reproduce the paper's Table I: optimize every shipped example it has (hours)."),
    examples: Optional[str] = typer.Option(None, "--examples", help="With --table: only these examples, comma-separated (e.g. five_bar,neck_2dof)."),
    write: Optional[Path] = typer.Option(None, "--write", help="With --table: write each optimized design to DIR/NAME.yaml (and its run to DIR/runs/NAME)."),
    force: bool = typer.Option(False, "--force", help="With --write: overwrite designs already there."),
    workers: Optional[int] = typer.Option(None, "--workers", min=0, help="Workers for the optimizations and maps (0: one per core)."),
    as_json: bool = typer.Option(False, "--json", help="Print the figures as JSON."),
):
    """Benchmarks (medians) of the kinematics core, sampling, maps and optimization on the shipped examples."""
    # matplotlib, through linkopt.viz: see the module docstring
    from .. import bench as lb

    for given, flag in ((examples, "--examples"), (write, "--write")):  # they mean nothing without --table
        if given is not None and not table:
            raise MechanismError(f"{flag} needs --table (it applies to the paper's Table I); add --table",
                                 file="command line")
    # --table / --optimize alone run only the optimizations (hours); --only adds other parts
    parts = set(only.split(",")) if only else (set() if (table or optimize) else {"kinematics", "sampling", "physical", "plot"})
    unknown = parts - set(_PARTS)
    if unknown:
        raise flag_error(f"unknown part {sorted(unknown)[0]!r}; expected kinematics, sampling, physical, plot, optimize, "
                         "startup or linalg", "--only")
    if optimize:
        parts.add("optimize")
    result: dict = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                                "python": platform.python_version()}}
    if "kinematics" in parts:
        result["kinematics"] = _kinematics(lb, repeat, as_json)
    if "sampling" in parts:
        result["sampling"] = _sampling(lb, as_json)
    if "physical" in parts:
        result["physical"] = _physical(lb, as_json)
    if "plot" in parts:
        result["plot"] = _plot(lb, workers, as_json)
    if "startup" in parts:
        result["startup"] = _startup(lb, as_json)
    if "linalg" in parts:
        result["linalg"] = _linalg(lb, repeat, as_json)
    if "optimize" in parts or table:
        rows = _table(lb, examples, write, force, workers, as_json) if table else _five_bar(lb, workers, as_json)
        result["optimization"] = rows
        if table and write is not None:
            write_output(write / "table.json", json.dumps({"machine": result["machine"], "rows": rows}, indent=1,
                                                          default=str), "--write")
        if not as_json:
            _render_optimization(rows)
    if as_json:
        print_json(result)


def _us(x: float) -> str:
    return f"{1e6 * x:.2f}" if x < 1e-5 else f"{1e6 * x:.1f}"


def _kinematics(lb, repeat: int, as_json: bool) -> list[dict]:
    from ..io import load_mechanism
    rows = [lb.kinematics_benchmark(load_mechanism(lb.shipped(f)), far, repeat=repeat) for f, far in lb.BENCH_CASES.items()]
    if not as_json:
        t = Table(title=f"kinematics (medians of {repeat} runs, µs; the anchors in interleaved rounds with the warm FK)",
                  header_style="bold")
        t.add_column("")
        for r in rows:
            t.add_column(r["mechanism"], justify="right")
        for label, key, f in [("bodies", "bodies", str), ("rows × cols", None, None),
                              ("warm FK solve, 1° step (linkopt solve_forward)", "warm_fk", _us),
                              ("  its LM iterations", "warm_fk_iterations", str),
                              ("one m×n lstsq step", "lstsq", _us),
                              ("ratio: warm FK / (iterations × lstsq)", "warm_fk_over_linear_algebra", lambda x: f"{x:.2f}"),
                              ("one C + J evaluation", "eval_c_j", _us), ("cold FK path from rest", "cold_path", _us),
                              ("  its steps", "cold_path_steps", str), ("one f_sing", "f_sing", _us), ("one ds/da", "ds_da", _us)]:
            cells = [f"{r['rows']}×{r['cols']}" if key is None else f(r[key]) for r in rows]
            t.add_row(label, *cells)
        _anchor_rows(t, rows)
        out.print(t)
    return rows


def _linalg(lb, repeat: int, as_json: bool) -> list[dict]:
    from ..io import load_mechanism
    rows = [lb.linalg_benchmark(load_mechanism(lb.shipped(f)), repeat=repeat) for f in lb.LINALG_CASES]
    if not as_json:
        t = Table(title=f"the FK Jacobian's linear algebra (medians of {repeat} interleaved rounds, µs): in use and the "
                        "alternatives", header_style="bold")
        t.add_column("")
        for r in rows:
            t.add_column(r["mechanism"], justify="right")
        e = lambda x: "–" if x is None else f"{x:.1e}"  # noqa: E731
        for label, key, f in [("rows × cols (filled)", None, None), ("JᵀJ dense (BLAS)", "gram_dense", _us),
                              ("JᵀJ sparse (SP1)", "gram_sparse", _us), ("  its error (relative)", "gram_error", e),
                              ("ds/dv + σ_min: LU and (SV3), in use", "sens_sigma_now", _us),
                              ("ds/dv + σ_min: one Cholesky, inverse iteration (SP2)", "sens_sigma_new", _us),
                              ("  its iterations from the previous pose's vector", "iterations", str),
                              ("  σ_min error against the SVD: in use", "sigma_error_now", e),
                              ("  σ_min error against the SVD: (SP2)", "sigma_error_new", e),
                              ("  ds/dv against eq. 2 in use (relative)", "dsdv_error", e)]:
            t.add_row(label, *[f"{r['rows']}×{r['cols']} ({100 * r['fill']:.0f} %)" if key is None else f(r[key])
                               for r in rows])
        out.print(t)
    return rows


def _anchor_rows(t: Table, rows: list[dict]) -> None:
    """The anchors of the warm FK solve (`linkopt.bench.anchors`): their time, linkopt's ÷ theirs, agreement."""
    for key, label, extra in (("closed_form", "closed form (compiled), same step", []),
                              ("mujoco_gauss_newton", "MuJoCo kinematic Gauss–Newton, same step, to 1e-12 L",
                               [("  its iterations", lambda a: str(a["iterations"]))])):
        t.add_row(label, *[_us(r["anchors"][key]["seconds"]) if "seconds" in r["anchors"][key]
                           else r["anchors"][key]["status"] for r in rows])
        for sub, f in [*extra, ("  linkopt warm FK ÷ it", lambda a: f"{a['linkopt_over']:.1f}"),
                       ("  agreement with linkopt's FK (÷ L)", lambda a: f"{a['agreement']:.1e}")]:
            t.add_row(sub, *[f(r["anchors"][key]) if "seconds" in r["anchors"][key] else "-" for r in rows])


def _sampling(lb, as_json: bool) -> dict:
    sb = lb.sampling_benchmark()
    if not as_json:
        t = Table(title=f"sampling (medians of {sb['repeat']} runs, s)", header_style="bold")
        for c in ("what", "seconds", "detail"):
            t.add_column(c, justify="left" if c != "seconds" else "right")
        for name, r in sb["evaluate_design"].items():
            t.add_row(f"evaluate_design, {name} ({r['targets']} targets)", f"{r['seconds']:.3f}",
                      f"f_design {r['f_design']:.4g}, {r['fk_solves']} FK solves")
        d = sb["dense_check"]
        t.add_row(f"check --dense {d['n']}, {d['mechanism']} ({d['cells']} cells)", f"{d['seconds']:.2f}",
                  f"{d['unreachable']} unreachable, {d['over_alpha_minus']} over α−")
        out.print(t)
    return sb


def _physical(lb, as_json: bool) -> dict:
    pb = lb.physical_benchmark()
    if not as_json:
        t = Table(title=f"the physical terms: one f_design of {pb['mechanism']} ({pb['targets']} targets; medians of "
                        f"{pb['repeat']} interleaved rounds, s)", header_style="bold")
        for c in ("f_design with", "seconds", "terms"):
            t.add_column(c, justify="right" if c == "seconds" else "left")
        words = {"paper_terms": "the paper's two terms, passed explicitly", "absent": "no solid parts or load",
                 "present": "solid parts and a load"}
        for k, label in words.items():
            t.add_row(label, f"{pb['seconds'][k]:.3f}", ", ".join(pb["terms"][k]))
        out.print(t)
        out.print(f"present ÷ absent {pb['present_over_absent']:.3f} (at most 1.3 asked); absent ÷ the paper's terms "
                  f"{pb['absent_over_paper_terms']:.3f} (medians of each round's ratio)")
    return pb


def _plot(lb, workers: int | None, as_json: bool) -> dict:
    n_w = workers if workers else (os.cpu_count() or 1)
    pb = lb.plot_benchmark(workers=(1, n_w) if n_w > 1 else (1,))
    if not as_json:
        secs = ", ".join(f"{w} worker{'s' if w > 1 else ''}: {t_:.1f} s" for w, t_ in pb["seconds"].items())
        out.print(f"maps: {pb['mechanism']} {pb['resolution']}×{pb['resolution']} in motor and end-effector space "
                  f"({pb['cells']} cells): {secs}" + ("; identical across workers" if pb.get("identical") else ""))
    return pb


def _startup(lb, as_json: bool) -> dict:
    sb = lb.startup_benchmark(lb.shipped("five_bar.yaml"))
    if not as_json:
        t = Table(title=f"start-up: whole processes, medians of {sb['rounds']} interleaved rounds, against "
                        f"{sb['reference']}", header_style="bold")
        for c in ("command", "wall (s)", "CPU (s)", "÷ bare import (wall)", "÷ (CPU)", "exit"):
            t.add_column(c, justify="left" if c == "command" else "right")
        for label, r in sb["commands"].items():
            t.add_row(label, f"{r['wall']:.3f}", f"{r['cpu']:.3f}", f"{r['ratio']:.2f}", f"{r['cpu_ratio']:.2f}",
                      str(r["exit"]))
        out.print(t)
    return sb


def _progress(as_json: bool):
    def progress(info):
        if not as_json:
            err.print(f"  iteration {info['iteration']}: f_design {info['best_f_design']:.4g}, "
                      f"objective {info['best_objective']:.4g}, {info['seconds']:.0f} s", highlight=False)

    return progress


def _five_bar(lb, workers: int | None, as_json: bool) -> list[dict]:
    from ..io import load_mechanism, resolve_config
    mech = load_mechanism(lb.shipped("five_bar.yaml"))
    rows = [lb.optimization_benchmark(mech, resolve_config(mech), workers=workers, callback=_progress(as_json))]
    rows[0]["file"], rows[0]["paper"] = "five_bar.yaml", lb.PAPER_TABLE_I["five_bar.yaml"]
    return rows


def _table(lb, examples: str | None, write: Path | None, force: bool, workers: int | None, as_json: bool) -> list[dict]:
    from ..io import examples_dir, load_mechanism, resolve_config
    only_set = None if not examples else {e.strip().removesuffix(".yaml") for e in examples.split(",") if e.strip()}
    if only_set:
        known = {f.removesuffix(".yaml") for f in lb.PAPER_TABLE_I}
        if only_set - known:
            raise flag_error(f"unknown example {sorted(only_set - known)[0]!r}; expected one of "
                             + ", ".join(sorted(known)), "--examples")
    on_result = None
    if write is not None:
        check_folder(write, "--write")  # before hours of work: a folder, writable, space left
        for f in lb.PAPER_TABLE_I:
            target = write / f
            if (only_set is None or f.removesuffix(".yaml") in only_set) and target.exists() and not force:
                raise MechanismError(f"{target} exists; use --force to overwrite it", file=str(target))
        write.mkdir(parents=True, exist_ok=True)

        def on_result(fname, res):
            from ..io import dump_mechanism
            from ..optimize import write_optimized
            target = write / fname
            write_optimized(target, res, Path("mechanisms") / fname, dump_mechanism,
                            note="\nWritten by linkopt bench --table.")
            err.print(f"wrote {target}", highlight=False)

    return lb.table_one(None, load_mechanism, resolve_config, configs_dir=examples_dir("configs"),
                        workers=workers, callback=_progress(as_json), only=only_set, on_result=on_result,
                        run_root=None if write is None else write / "runs")


def _render_optimization(rows: list[dict]) -> None:
    t = Table(title="optimization (this machine) beside the paper's Table I (4-core i7-7700, C++)",
              header_style="bold")
    for c in ("example", "|s|", "|p|", "#targets", "#iter.", "evals", "time", "f_design before → after",
              "dense", "built copies (margin)", "paper: #iter., time"):
        t.add_column(c, justify="left" if c in ("example", "dense") else "right")
    for r in rows:
        pp = r["paper"]
        dense_txt = "-" if "dense_passes" not in r else (
            f"{'pass' if r['dense_passes'] else 'FAIL'} ({r['dense_cells']} cells, max f_sing "
            f"{r['dense_max_f_sing']:.4g} vs α− {r['alpha_minus']:.4g})")
        t.add_row(r["file"], f"{r['s']} ({pp['s']})", f"{r['p']} ({pp['p']})", f"{r['targets']} ({pp['targets']})",
                  str(r["iterations"]), str(r["evaluations"]), duration(r["seconds"]),
                  f"{r['f_design_before']:.3g} → {r['f_design_after']:.2g}", dense_txt, _copies(r),
                  f"{pp['iterations']}, {duration(pp['seconds'])}")
    out.print(t)
    for r in rows:  # why a run ended without a passing design (lost workers, a limit, …): the row alone hides it
        if not r["passes_after"] and r.get("status"):
            out.print(f"{r['file']}: {r['status']}", markup=False, highlight=False)


def _copies(r: dict) -> str:
    """The optimized design's tolerance certificate: pass rate of its perturbed copies and margin."""
    if "tolerance_rate" not in r:
        return "-"
    m = r["tolerance_margin"]
    margin = "" if m is None else f" (margin {'≥ ' if r['tolerance_margin_is_lower_bound'] else ''}±{m * 1e3:.3g} mm)"
    return f"{100 * r['tolerance_rate']:.1f} % of {r['tolerance_trials']}{margin}"
