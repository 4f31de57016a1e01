"""Plain-data reports of results, in the mechanism file's units (spec, "JSON").

No printing here: the CLI renders these dictionaries as tables or JSON, and the dense check's
cells as CSV rows (`dense_rows`, written by `linkopt.io.table.csv_text`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..analysis import clearance, design_thresholds, motor_efforts, singularity_measure
from ..kinematics import (
    State,
    end_effector_values,
    evaluate,
    free_motions,
    layout,
    motor_values,
    rest_state,
)
from ..model import Mechanism, ee_values, finite_or_none, motor_values_named
from ..runconfig import RunConfig
from .certificate_report import robustness_report
from .writer import limits_document

if TYPE_CHECKING:  # an annotation only: the report of a pose (solve) needs no checking machinery
    from ..usecases import CheckReport

__all__ = ["pose_report", "physical_report", "parse_assignments", "check_document", "optimize_document", "info_report", "dense_rows"]


def physical_report(mech: Mechanism, state: State) -> dict:
    """``clearance`` {min (file length units), bodies [a, b]} with a ``geometry``, ``efforts``
    {motor: τ} (N·m or N) with a ``load``, at a state (`linkopt.analysis.clearance`, `motor_efforts`)."""
    out: dict = {}
    if mech.geometry is not None:
        c = clearance(mech, state)
        out["clearance"] = {"min": float(c.value / mech.units.length_scale) if np.isfinite(c.value) else None,
                            "bodies": None if c.bodies is None else [mech.body_name(i) for i in c.bodies]}
    if mech.load is not None:
        out["efforts"] = {m.name: float(t) for m, t in zip(mech.motors, motor_efforts(mech, state))}
    return out


def pose_report(mech: Mechanism, state: State) -> dict:
    """Motors, end effector, f_sing, both σ_min and body poses of a state (file units), and its clearance
    and efforts where the file has solid parts or a load (`physical_report`)."""
    sm = singularity_measure(mech, state)
    ls = mech.units.length_scale
    return {
        "motors": motor_values_named(mech, motor_values(mech, state)),
        "end_effector": ee_values(mech, end_effector_values(mech, state)),
        "f_sing": float(sm.f_sing),
        "sigma_min_fk": float(sm.sigma_min_fk),
        "sigma_min_bk": float(sm.sigma_min_bk),
        "bodies": {
            name: {
                "position": [float(x) for x in state.positions[i] / ls],
                "quaternion": [float(x) for x in state.quaternions[i]],
            }
            for i, name in enumerate(mech.bodies)
        },
        **physical_report(mech, state),
    }


def parse_assignments(text: str, names: list[str], what: str) -> dict[str, float]:
    """``"a=1,b=2"`` → {a: 1.0, b: 2.0}; raises ValueError with a pointed message."""
    out: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        if "=" not in part:
            raise ValueError(f"expected NAME=VALUE in {what}, got {part!r}")
        k, v = (x.strip() for x in part.split("=", 1))
        if k not in names:
            raise ValueError(f"unknown {what[:-1] if what.endswith('s') else what} {k!r}; expected one of: {', '.join(names)}")
        if k in out:
            raise ValueError(f"{k!r} is given twice")
        try:
            out[k] = float(v)
        except ValueError:
            raise ValueError(f"expected a number for {k!r}, got {v!r}") from None
        if not np.isfinite(out[k]):
            raise ValueError(f"expected a finite number for {k!r}, got {v!r}")
    return out


def check_document(rep: CheckReport) -> dict:
    """``linkopt check --json`` for one design (format spec keys, file units): the generic fields, each
    term's share of f_design, its fields per target (``samples``) and its own fields (`Term.document`,
    `Term.sample_document`: the reach diagnosis, the located singular points, …), the verdict and
    warnings, the dense sweep and the certificate where there are ones. Kinds are written as words
    ("forward"/"backward", `SINGULARITY_WORD`)."""
    ctx, mech, ev = rep.context, rep.mech, rep.ev
    samples = [{"target": ee_values(mech, t), **{k: v for term in ev.objective
                                                  for k, v in term.sample_document(ctx, i).items()}}
               for i, t in enumerate(ev.targets)]
    out = {
        "file": mech.source, "ok": bool(rep.ok), "f_design": float(ev.f_design),
        **{name: float(value) for name, value in ev.parts.items()},
        "alpha_minus": float(ev.thresholds.alpha_minus), "alpha_plus": float(ev.thresholds.alpha_plus),
        "reference_length": float(mech.reference_length / mech.units.length_scale),
        "seconds": float(ev.seconds), "samples": samples, "verdict": list(rep.verdict),
    }
    for term in ev.objective:
        out.update(term.document(ctx))
    out["warnings"] = list(rep.warnings)
    dense = rep.dense
    if dense is not None:
        out["dense"] = {
            "n": dense.n, "cells": dense.cells, "ok": bool(dense.passes), "unreachable": dense.unreachable,
            "over_alpha_minus": dense.over_alpha, "two_way_failures": dense.two_way_failures,
            "min_sigma_fk": finite_or_none(dense.min_sigma_fk), "min_sigma_bk": finite_or_none(dense.min_sigma_bk),
            "max_f_sing": finite_or_none(dense.max_f_sing),
            "max_two_way_error": finite_or_none(dense.max_two_way_error / mech.units.length_scale),
            "worst": ee_values(mech, dense.worst_point), "seconds": float(dense.seconds),
        }
    if rep.certificate is not None:
        out["robustness"] = robustness_report(mech, rep.certificate, rep.config)
    return out


def _summary(description: str) -> str:
    """The description's first line, cut after its first sentence (a folded ``>`` block is one line)."""
    line = (description.strip().splitlines() or [""])[0].strip()
    end = line.find(". ")
    return line[: end + 1] if end >= 0 else line


def _range(r, scale: float):
    return None if r is None else [float(r[0] * scale), float(r[1] * scale)]


def info_report(mech: Mechanism, config: RunConfig) -> dict:
    """``linkopt info --json``: what the file declares and its rest pose's measures, no sampling (file units).

    ``dof``: free motions at rest (columns − rank of the rest Jacobian) with the motors free (the
    joints' rows only) and locked (C_FK). ``alpha_minus``/``alpha_plus``: `design_thresholds` with
    ``config``; ``reference_length`` in the file's length unit."""
    s0 = rest_state(mech)
    lay = layout(mech, "fk")
    J = evaluate(lay, s0, None)[1]
    joints_only = np.delete(J, lay.target_rows, axis=0)
    sm = singularity_measure(mech, s0)
    th = design_thresholds(mech, config)
    driven = {m.joint: m.name for m in mech.motors}
    ms, es = mech.motor_scales(), mech.ee_scales()
    return {
        "file": mech.source, "name": mech.name, "description": _summary(mech.description),
        "units": {"length": mech.units.length, "angle": mech.units.angle},
        "ground": mech.ground, "bodies": list(mech.bodies),
        "joints": [{"name": j.name, "type": j.type, "bodies": [mech.body_name(j.body_a), mech.body_name(j.body_b)],
                    "motor": driven.get(i), **({j.spec.limit_key: limits_document(mech, j)} if j.limits else {})}
                   for i, j in enumerate(mech.joints)],
        "motors": [{"name": m.name, "joint": mech.joints[m.joint].name, "kind": m.kind, "range": _range(m.range, sc)}
                   for m, sc in zip(mech.motors, ms)],
        "end_effector": [{"name": v.name, "kind": v.kind, "unit": mech.units.length if v.is_length else mech.units.angle,
                          "range": _range(v.range, sc)} for v, sc in zip(mech.end_effector, es)],
        "design": [{"name": d.name, "value": float(d.value), "bounds": [float(d.bounds[0]), float(d.bounds[1])]}
                   for d in mech.design],
        "dof": {"motors_free": free_motions(joints_only), "motors_locked": free_motions(J)},
        "rest": {"f_sing": finite_or_none(sm.f_sing), "sigma_min_fk": float(sm.sigma_min_fk),
                 "sigma_min_bk": float(sm.sigma_min_bk)},
        "alpha_minus": float(th.alpha_minus), "alpha_plus": float(th.alpha_plus),
        "alpha_minus_given": mech.alpha_minus is not None,
        "reference_length": float(mech.reference_length / mech.units.length_scale),
    }


def dense_rows(mech: Mechanism, dense) -> tuple[list[str], list[list]]:
    """The dense check's cells as ``(header, rows)``, one row per cell in grid order (file units).

    Columns: each end-effector variable (``NAME``, the cell's target), ``reached`` (0/1), each
    motor (``NAME``; empty where not reached), ``f_sing``, ``sigma_min_fk``, ``sigma_min_bk``,
    ``two_way_error`` (file length units; ``inf`` where FK failed) and ``two_way_ok`` (0/1)."""
    sw = dense.sweep
    ee = [v.name for v in mech.end_effector]
    motors = [m.name for m in mech.motors]
    header = ee + ["reached"] + motors + ["f_sing", "sigma_min_fk", "sigma_min_bk", "two_way_error", "two_way_ok"]
    b = sw.points * mech.ee_scales()
    a = sw.motors * mech.motor_scales()
    err = dense.two_way_error / mech.units.length_scale
    ok = dense.two_way_ok
    order = np.lexsort(sw.points.T[::-1])  # the first variable slowest
    num = lambda x: "" if np.isnan(x) else float(x)  # noqa: E731
    rows = []
    for k in order:
        reached = bool(sw.reached[k])
        rows.append([float(x) for x in b[k]] + [int(reached)] + [num(x) for x in a[k]]
                    + [num(sw.f_sing[k]), num(sw.sigma_fk[k]), num(sw.sigma_bk[k]), num(err[k]), int(ok[k])])
    return header, rows



def optimize_document(mech: Mechanism, res, run_dir, written, config: RunConfig) -> dict:
    """``linkopt optimize --json`` (file units): ok, status, message, where the design was written (None:
    nowhere), the run folder, the initial design's record (``before``: its terms' shares, violations and
    facts, the targets, α−, the reference length in the file's length unit), the best design's objective
    and shares (``after``), each parameter's before/after/bounds, the iterations, evaluations and seconds,
    and the certificate (``robustness``) of a design with a tolerance."""
    changed = {d.name: {"before": float(a), "after": float(b), "bounds": list(d.bounds)}
               for d, a, b in zip(mech.design, mech.parameter_values, res.x)}
    before = dict(res.initial)
    if "reference_length" in before:  # the library's is in metres
        before["reference_length"] = float(before["reference_length"] / mech.units.length_scale)
    out = {"ok": bool(res.success), "status": res.status, "message": res.message,
           "output": None if written is None else str(written), "run_dir": str(run_dir), "before": before,
           "after": {"objective": res.objective, "f_design": res.f_design, **res.parts, "passes": res.success,
                     "passes_nominally": res.nominal},
           "parameters": changed, "iterations": res.iterations, "evaluations": res.evaluations,
           "seconds": res.seconds}
    if res.certificate is not None:
        out["robustness"] = robustness_report(res.mech, res.certificate, config)
    return out
