"""Plain-data reports of results, in the mechanism file's units (spec, "JSON").

No printing here: the CLI renders these dictionaries as tables or JSON, and the dense check's
cells as CSV rows (`dense_rows`, written by `linkopt.io.table.csv_text`).
"""

from __future__ import annotations

import numpy as np

from ..analysis import EDGE_FRACTION, REACH_TOL, clearance, motor_efforts, ReachDiagnosis, ReachSummary, design_thresholds, diagnose_reach, singularity_measure, worst_flagged
from ..kinematics import (
    State,
    end_effector_values,
    evaluate,
    free_motions,
    layout,
    limit_phrase,
    motor_values,
    rest_state,
)
from ..model import SINGULARITY_WORD, SYSTEMS, Mechanism
from .writer import limits_document

__all__ = ["pose_report", "physical_report", "named", "parse_assignments", "check_report", "verdict", "limit_report", "joint_hits",
           "backward_report", "info_report", "dense_rows", "edge_warning"]


def named(names, values) -> dict[str, float]:
    return {n: float(v) for n, v in zip(names, values)}


def physical_report(mech: Mechanism, state: State) -> dict:
    """``clearance`` {min (file length units), bodies [a, b]} with a ``geometry``, ``efforts``
    {motor: τ} (N·m or N) with a ``load``, at a state (`linkopt.analysis.clearance`, `efforts`)."""
    out: dict = {}
    if mech.geometry is not None:
        c = clearance(mech, state)
        out["clearance"] = {"min": float(c.value / mech.units.length_scale) if np.isfinite(c.value) else None,
                            "bodies": None if c.bodies is None else [mech.body_name(i) for i in c.bodies]}
    if mech.load is not None:
        out["efforts"] = named([m.name for m in mech.motors], motor_efforts(mech, state))
    return out


def pose_report(mech: Mechanism, state: State) -> dict:
    """Motors, end effector, f_sing, both σ_min and body poses of a state (file units), and its clearance
    and efforts where the file has solid parts or a load (`physical_report`)."""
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


def _ee(mech: Mechanism, b) -> dict[str, float]:
    return named([v.name for v in mech.end_effector], np.asarray(b) * mech.ee_scales())


def _motors(mech: Mechanism, a) -> dict[str, float]:
    return named([m.name for m in mech.motors], np.asarray(a) * mech.motor_scales())


def _f(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def check_report(mech: Mechanism, ev, dense=None, located=(), reach: ReachSummary | None = None) -> dict:
    """``linkopt check --json`` for one design (format spec keys, file units).

    ``located``: singular points found from the flagged samples (`analysis.locate_singularities`).
    ``reach``: why unreached targets were not reached (`analysis.diagnose_reach`, run here if not given).
    Kinds are written as words here ("forward"/"backward", `SINGULARITY_WORD`)."""
    sc = mech.ee_scales()
    reach = diagnose_reach(mech, ev) if reach is None else reach
    samples = []
    for t, ik, adv, diag in zip(ev.targets, ev.ik, ev.adversarial, reach.diagnoses):
        res = np.asarray(ik.residual) * sc
        samples.append({
            "target": _ee(mech, t),
            "reached": bool(ik.f_bk <= REACH_TOL),
            "reach": diag.reach,
            "limit": limit_report(mech, diag),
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
        "seconds": float(ev.seconds), "samples": samples, "verdict": verdict(mech, ev, dense, located, reach),
        "reach": {"reached": reach.count("reached"), "singularity_limited": reach.count("singularity-limited"),
                  "out_of_reach": reach.count("out-of-reach"), "seconds": float(reach.seconds)},
        "singular_points": [{"kind": SINGULARITY_WORD[p.kind], "end_effector": _ee(mech, p.b),
                             "motors": _motors(mech, p.a), "sigma_min": float(p.sigma), "located": bool(p.success)}
                            for p in located],
    }
    edge = min(ev.edge, _dense_edge(dense))
    out["edge"] = float(edge) if np.isfinite(edge) else None
    out["warnings"] = [edge_warning(mech, edge, ev.thresholds.alpha_minus)] \
        if ok and mech.tolerance is None and edge < EDGE_FRACTION else []
    if dense is not None:
        out["dense"] = {
            "n": dense.n, "cells": dense.cells, "ok": bool(dense.passes), "unreachable": dense.unreachable,
            "over_alpha_minus": dense.over_alpha, "two_way_failures": dense.two_way_failures,
            "min_sigma_fk": _f(dense.min_sigma_fk), "min_sigma_bk": _f(dense.min_sigma_bk),
            "max_f_sing": _f(dense.max_f_sing), "max_two_way_error": _f(dense.max_two_way_error / mech.units.length_scale),
            "worst": _ee(mech, dense.worst_point), "seconds": float(dense.seconds),
        }
    return out


def _dense_edge(dense) -> float:
    """(α− − max f_sing)/α− over a dense sweep's reached cells (inf without a sweep)."""
    if dense is None or not np.isfinite(dense.max_f_sing) or dense.alpha_minus <= 0:
        return np.inf
    return (dense.alpha_minus - dense.max_f_sing) / dense.alpha_minus


def edge_warning(mech: Mechanism, edge: float, alpha_minus: float) -> str:
    """Why a design that passes by less than `EDGE_FRACTION` of α−, with no tolerance to judge it by,
    may not work once built, and what to do."""
    worst = (1 - edge) * alpha_minus
    return (f"it passes by {100 * edge:.1f} % of α− only (worst f_sing {worst:.4g} against α− {alpha_minus:.4g}): "
            f"a copy built with small errors may fail; add a fabrication tolerance to the file, e.g. "
            f"tolerance: {{position: 0.25}} (in {mech.units.length}), to certify it (check --tolerance) and to "
            "optimize for a design that survives being built")


def _pt(mech: Mechanism, b) -> str:
    return "(" + ", ".join(f"{k}={v:.4g}" for k, v in _ee(mech, b).items()) + ")"


def verdict(mech: Mechanism, ev, dense=None, located=(), reach: ReachSummary | None = None) -> list[str]:
    """Why a design fails, in sentences (empty if it passes). ``reach``: as in `check_report`."""
    reach = diagnose_reach(mech, ev) if reach is None else reach
    out = _reach_sentences(mech, ev, reach)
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


def _unit(mech: Mechanism, i: int) -> str:
    """Motor i's unit as written after a value: "°" for degrees, else " unit"."""
    u = mech.units.length if mech.motors[i].kind == "displacement" else mech.units.angle
    return "°" if u == "deg" else f" {u}"


def limit_report(mech: Mechanism, diag: ReachDiagnosis) -> dict | None:
    """A sample's ``limit`` (None where reached; file units): ``kind`` (`analysis.LIMIT_KINDS`),
    ``motors`` at a range bound ({name, bound: lower/upper, value}), ``joints`` the passive joints at a
    limit ({name, limit: range/cone, angle, bound, value}), ``singularity`` (the nearer kind at ``pose``, a word), and ``pose``: the
    barrier-free IK's pose that meets the target (singularity-limited) or comes closest (out of reach)."""
    if diag.closest is None:
        return None
    c, ms = diag.closest, mech.motor_scales()
    bound = lambda h: {"name": h.name, "bound": h.side, "value": float(h.value * ms[h.index])}  # noqa: E731
    return {
        "kind": diag.limit, "motors": [bound(h) for h in diag.motors],
        "joints": joint_hits(mech, diag.joints),
        "singularity": SINGULARITY_WORD[diag.singularity] if diag.singularity else None,
        "pose": {"motors": _motors(mech, c.a), "end_effector": _ee(mech, c.b),
                 "residual": float(np.linalg.norm(np.asarray(c.residual) * mech.ee_scales())),
                 "f_bk": float(c.f_bk), "f_sing": _f(c.measure.f_sing),
                 "sigma_min_fk": float(c.measure.sigma_min_fk), "sigma_min_bk": float(c.measure.sigma_min_bk)},
    }


def joint_hits(mech: Mechanism, hits) -> list[dict]:
    """Passive joints at a limit (an `analysis.BoundHit` or a `kinematics.LimitHit` each), file units:
    ``[{name, limit: range/cone, angle, bound: lower/upper, value}]``."""
    return [{"name": h.name, "limit": h.limit, "angle": h.angle, "bound": h.side,
             "value": float(h.value * _joint_scale(mech, h))} for h in hits]


def _joint_scale(mech: Mechanism, h) -> float:
    """File units per SI unit of a joint limit's value."""
    return 1 / (mech.units.length_scale if h.is_length else mech.units.angle_scale)


def _limit_phrase(mech: Mechanism, d: ReachDiagnosis) -> str:
    """What stopped an out-of-reach target, in words (the group key of the verdict)."""
    if d.limit in ("motor_range", "joint_limit"):
        ms = mech.motor_scales()
        hits = [f"{h.name} at its range bound {h.value * ms[h.index]:.4g}{_unit(mech, h.index)}"
                for h in d.motors]
        hits += [limit_phrase(mech, h) for h in d.joints]
        return " and ".join(hits)
    if d.limit == "workspace_boundary" and d.singularity == "bk":
        return "the workspace boundary (a backward singularity: σ_min BK → 0)"
    if d.limit == "workspace_boundary":
        return "a forward singularity (the FK folds: σ_min FK → 0; the target lies beyond it on this assembly branch)"
    return ("a local minimum of the distance to it (f_BK stationary at a regular pose, no motor, joint limit or "
            "singularity there: no path from rest found)")


def _reach_sentences(mech: Mechanism, ev, reach: ReachSummary) -> list[str]:
    """The verdict's sentences on unreached targets: singularity-limited ones, then out-of-reach ones
    grouped by what stopped them."""
    out, n = [], len(ev.ik)
    am = ev.thresholds.alpha_minus
    lim = reach.of("singularity-limited")
    if lim:
        fs = [reach.diagnoses[i].f_sing for i in lim]
        within = sum(f <= am for f in fs)
        how = (f"reachable across f_sing above α− {am:.4g}: {min(fs):.4g} to {max(fs):.4g} at the target, {within} "
               "of them at most α− there, where only the path to them crosses α−" if within else
               f"reachable only with f_sing above α− {am:.4g}: {min(fs):.4g} to {max(fs):.4g} at the target")
        out.append(f"{len(lim)} of {n} targets singularity-limited ({how}): "
                   + ", ".join(_pt(mech, ev.targets[i]) for i in lim))
    far = reach.of("out-of-reach")
    if far:
        groups: dict[str, list[int]] = {}
        for i in far:
            groups.setdefault(_limit_phrase(mech, reach.diagnoses[i]), []).append(i)
        out.append(f"{len(far)} of {n} targets out of reach: "
                   + "; ".join(f"stopped by {why} at " + ", ".join(_pt(mech, ev.targets[i]) for i in idx)
                               for why, idx in groups.items()))
    return out


def backward_report(mech: Mechanism, judgement, state: State) -> dict:
    """A backward solve's pose that its motors do not give (`analysis.judge_backward`, not ok), file units:
    ``{reason: singular | crossed, text, ...}``: the singular kind and σ_min, or where the pose's motors take
    the mechanism from rest and the check's verdict on the target (``limit`` as `limit_report`)."""
    sm = singularity_measure(mech, state)
    if judgement.singular is not None:
        word, sigma = SINGULARITY_WORD[judgement.singular], (sm.sigma_min_fk if judgement.singular == "fk"
                                                            else sm.sigma_min_bk)
        what = "the motors do not hold it there" if judgement.singular == "fk" else "the end effector cannot move on"
        return {"reason": "singular", "kind": word, "sigma_min": float(sigma),
                "text": f"the pose found is a {word} singularity (σ_min {judgement.singular.upper()} {sigma:.2g}, "
                        f"f_sing {sm.f_sing:.3g}): {what}"}
    out = {"reason": "crossed", "motors": _motors(mech, motor_values(mech, state)),
           "motors_give": None if judgement.motors_pose is None else _ee(mech, end_effector_values(mech, judgement.motors_pose))}
    give = ("cannot be followed from rest" if judgement.motors_pose is None else
            f"take it from rest to {_pt(mech, end_effector_values(mech, judgement.motors_pose))} instead")
    text = (f"the backward path from rest crossed a forward singularity (the FK folds there): the pose found lies on "
            f"another assembly branch, its motors ({', '.join(f'{k}={v:.4g}' for k, v in out['motors'].items())}) "
            f"{give}")
    d = judgement.diagnosis
    if d is not None and d.reach != "reached":
        out["limit"] = limit_report(mech, d)
        text += (f"; check calls the target {d.reach.replace('-', ' ')}" +
                 (f": stopped by {_limit_phrase(mech, d)}" if d.reach == "out-of-reach" else ""))
    out["text"] = text
    return out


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
                    "motor": driven.get(i), **({j.spec.limit_key: limits_document(mech, j)} if j.limits else {})}
                   for i, j in enumerate(mech.joints)],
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

