"""Plain-data reports of results, in the mechanism file's units (spec, "JSON").

No printing here: the CLI renders these dictionaries as tables or JSON, and the dense check's
cells as CSV rows (`dense_rows`, written by `linkopt.io.table.csv_text`).
"""

from __future__ import annotations

import numpy as np

from ..analysis import REACH_TOL, design_thresholds, singularity_measure, worst_flagged
from ..kinematics import (
    State,
    end_effector_values,
    evaluate,
    layout,
    motor_values,
    rest_state,
)
from ..model import SINGULARITY_WORD, SYSTEMS, Mechanism

__all__ = ["pose_report", "named", "parse_assignments", "check_report", "verdict", "info_report", "free_motions",
           "dense_rows"]


def named(names, values) -> dict[str, float]:
    return {n: float(v) for n, v in zip(names, values)}


def pose_report(mech: Mechanism, state: State) -> dict:
    """Motors, end effector, f_sing, both σ_min and body poses of a state (file units)."""
    sm = singularity_measure(mech, state)
    ls = mech.units.length_scale
    a = motor_values(mech, state) * mech.motor_scales()
    b = end_effector_values(mech, state) * mech.ee_scales()
    return {
        "motors": named([m.name for m in mech.motors], a),
        "end_effector": named([v.name for v in mech.end_effector], b),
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


def _ee(mech: Mechanism, b) -> dict[str, float]:
    return named([v.name for v in mech.end_effector], np.asarray(b) * mech.ee_scales())


def _motors(mech: Mechanism, a) -> dict[str, float]:
    return named([m.name for m in mech.motors], np.asarray(a) * mech.motor_scales())


def _f(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def check_report(mech: Mechanism, ev, dense=None, located=()) -> dict:
    """``linkopt check --json`` for one design (format spec keys, file units).

    ``located``: singular points found from the flagged samples (`analysis.locate_singularities`).
    Kinds are written as words here ("forward"/"backward", `SINGULARITY_WORD`)."""
    sc = mech.ee_scales()
    samples = []
    for t, ik, adv in zip(ev.targets, ev.ik, ev.adversarial):
        res = np.asarray(ik.residual) * sc
        samples.append({
            "target": _ee(mech, t),
            "reached": bool(ik.f_bk <= REACH_TOL),
            "ik": {"motors": _motors(mech, ik.a), "end_effector": _ee(mech, ik.b), "residual": float(np.linalg.norm(res)),
                   "residual_by_variable": named([v.name for v in mech.end_effector], res),
                   "f_bk": float(ik.f_bk), "f_sing": _f(ik.measure.f_sing),
                   "sigma_min_fk": float(ik.measure.sigma_min_fk), "sigma_min_bk": float(ik.measure.sigma_min_bk)},
            "adversarial": {"motors": _motors(mech, adv.a), "end_effector": _ee(mech, adv.b),
                            "f_sing": _f(adv.measure.f_sing), "f_sing_culled": _f(adv.f_sing_culled),
                            "sigma_min_fk": float(adv.measure.sigma_min_fk),
                            "sigma_min_bk": float(adv.measure.sigma_min_bk),
                            "kind": SINGULARITY_WORD[adv.measure.kind]},
        })
    ok = bool(ev.passes and (dense is None or dense.passes))
    out = {
        "file": mech.source, "ok": ok, "f_design": float(ev.f_design), "reachability": float(ev.reachability),
        "singularity": float(ev.singularity), "alpha_minus": float(ev.thresholds.alpha_minus),
        "alpha_plus": float(ev.thresholds.alpha_plus),
        "reference_length": float(mech.reference_length / mech.units.length_scale),
        "seconds": float(ev.seconds), "samples": samples, "verdict": verdict(mech, ev, dense, located),
        "singular_points": [{"kind": SINGULARITY_WORD[p.kind], "end_effector": _ee(mech, p.b),
                             "motors": _motors(mech, p.a), "sigma_min": float(p.sigma), "located": bool(p.success)}
                            for p in located],
    }
    if dense is not None:
        out["dense"] = {
            "n": dense.n, "cells": dense.cells, "ok": bool(dense.passes), "unreachable": dense.unreachable,
            "over_alpha_minus": dense.over_alpha, "two_way_failures": dense.two_way_failures,
            "min_sigma_fk": _f(dense.min_sigma_fk), "min_sigma_bk": _f(dense.min_sigma_bk),
            "max_f_sing": _f(dense.max_f_sing), "max_two_way_error": _f(dense.max_two_way_error / mech.units.length_scale),
            "worst": _ee(mech, dense.worst_point), "seconds": float(dense.seconds),
        }
    return out


def _pt(mech: Mechanism, b) -> str:
    return "(" + ", ".join(f"{k}={v:.4g}" for k, v in _ee(mech, b).items()) + ")"


def verdict(mech: Mechanism, ev, dense=None, located=()) -> list[str]:
    """Why a design fails, in sentences (empty if it passes)."""
    out = []
    unreached = [(t, ik) for t, ik in zip(ev.targets, ev.ik) if ik.f_bk > REACH_TOL]
    if unreached:
        pts = ", ".join(_pt(mech, t) for t, _ in unreached)
        out.append(f"{len(unreached)} of {len(ev.ik)} targets out of reach: {pts}")
    for kind in SYSTEMS:
        worst = worst_flagged(ev, kind)
        if worst is None:
            continue
        n, small = len(ev.flagged(kind)), kind.upper()
        out.append(
            f"{n} adversarial sample{'s' if n > 1 else ''} within α− of a {SINGULARITY_WORD[kind]} singularity "
            f"(σ_min {small} small), the nearest at {_pt(mech, worst.b)} "
            f"(f_sing {worst.measure.f_sing:.4g} > α− {ev.thresholds.alpha_minus:.4g}; "
            f"σ_min FK {worst.measure.sigma_min_fk:.3g}, σ_min BK {worst.measure.sigma_min_bk:.3g})"
            + "".join(f"; {'singular' if p.success else 'σ_min ' + small + ' smallest'} at {_pt(mech, p.b)} "
                      f"(σ_min {small} {p.sigma:.2g})" for p in located if p.kind == kind))
    if dense is not None and not dense.passes:
        parts = []
        if dense.unreachable:
            parts.append(f"{dense.unreachable} cells unreachable")
        if dense.over_alpha:
            parts.append(f"{dense.over_alpha} cells with f_sing > α− (max {dense.max_f_sing:.4g})")
        if dense.two_way_failures:
            parts.append(f"{dense.two_way_failures} cells where FK of the BK motors does not return the same pose")
        out.append(f"dense check ({dense.n}^{len(mech.end_effector)} cells): " + ", ".join(parts)
                   + f"; e.g. at {_pt(mech, dense.worst_point)}")
    return out



def free_motions(J: np.ndarray) -> int:
    """Columns − rank of ``J``, the rank as in the loader's check (σ < 1e-9 · max(1, σ_max) is zero)."""
    n = J.shape[1]
    if J.shape[0] == 0:
        return n
    sv = np.linalg.svd(J, compute_uv=False)
    return n - int(np.sum(sv >= 1e-9 * max(1.0, float(sv[0]))))


def _summary(description: str) -> str:
    """The description's first line, cut after its first sentence (a folded ``>`` block is one line)."""
    line = (description.strip().splitlines() or [""])[0].strip()
    end = line.find(". ")
    return line[: end + 1] if end >= 0 else line


def _range(r, scale: float):
    return None if r is None else [float(r[0] * scale), float(r[1] * scale)]


def info_report(mech: Mechanism, config: dict) -> dict:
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
                    "motor": driven.get(i)} for i, j in enumerate(mech.joints)],
        "motors": [{"name": m.name, "joint": mech.joints[m.joint].name, "kind": m.kind, "range": _range(m.range, sc)}
                   for m, sc in zip(mech.motors, ms)],
        "end_effector": [{"name": v.name, "kind": v.kind, "unit": mech.units.length if v.is_length else mech.units.angle,
                          "range": _range(v.range, sc)} for v, sc in zip(mech.end_effector, es)],
        "design": [{"name": d.name, "value": float(d.value), "bounds": [float(d.bounds[0]), float(d.bounds[1])]}
                   for d in mech.design],
        "dof": {"motors_free": free_motions(joints_only), "motors_locked": free_motions(J)},
        "rest": {"f_sing": _f(sm.f_sing), "sigma_min_fk": float(sm.sigma_min_fk),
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

