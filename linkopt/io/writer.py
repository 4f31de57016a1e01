"""Writing a mechanism back to YAML in its file's units (format 1, loadable by `load_mechanism`)."""

from __future__ import annotations

import textwrap
from typing import Any

import numpy as np
import yaml

from ..model import BODY_ROTATIONS, DesignParameter, EndEffectorVar, Joint, Mechanism, Motor

__all__ = ["mechanism_document", "dump_mechanism", "limits_document"]


def _num(x: float) -> str:
    x = float(x)
    if x == 0:
        return "0"
    v = float(f"{x:.12g}")
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    text = repr(v)
    mantissa, e, exponent = text.partition("e")
    if e and "." not in mantissa:  # YAML 1.1 reads 1e-14 as text: write 1.0e-14
        text = f"{mantissa}.0e{exponent if exponent[0] in '+-' else '+' + exponent}"
    return text


def _flow(obj) -> str:
    if isinstance(obj, dict):
        return "{" + ", ".join(f"{k}: {_flow(v)}" for k, v in obj.items()) + "}"
    if isinstance(obj, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_flow(v) for v in obj) + "]"
    if isinstance(obj, (bool, np.bool_)):
        return "true" if obj else "false"
    if isinstance(obj, (int, float, np.floating, np.integer)):
        return _num(obj)
    return yaml.safe_dump(obj, default_flow_style=True, width=10**6).strip().removesuffix("...").strip()


def mechanism_document(mech: Mechanism) -> dict:
    """The mechanism as plain data in the file's units (format 1)."""
    ls = mech.units.length_scale
    doc: dict[str, Any] = {"linkopt": 1, "name": mech.name}
    if mech.description:
        doc["description"] = mech.description
    doc["units"] = {"length": mech.units.length, "angle": mech.units.angle}
    bodies = [mech.ground] + list(mech.bodies)
    doc["bodies"] = bodies
    doc["ground"] = mech.ground
    motors = {m.joint: m for m in mech.motors}
    doc["joints"] = {j.name: _joint_document(mech, j, motors.get(i)) for i, j in enumerate(mech.joints)}
    doc["end_effector"] = {v.name: _variable_document(mech, v) for v in mech.end_effector}
    if mech.design:
        doc["design"] = {p.name: _parameter_document(p) for p in mech.design}
    sing = {}
    if mech.reference_length_given:
        sing["reference_length"] = mech.reference_length / ls
    if mech.alpha_minus is not None:
        sing["alpha_minus"] = mech.alpha_minus
    if sing:
        doc["singularity"] = sing
    if mech.tolerance is not None:
        tol = mech.tolerance
        parts = {"position": tol.position / ls, "axis": tol.axis / mech.units.angle_scale}
        doc["tolerance"] = {k: v for k, v in parts.items() if v} or {"position": 0}  # a key left out is 0
    doc.update(_physical_document(mech))
    if mech.config:
        doc["config"] = dict(mech.config)
    return doc


def _physical_document(mech: Mechanism) -> dict:
    """The ``geometry``, ``clearance`` and ``load`` blocks (file units; forces in N, torques in N·m)."""
    ls = mech.units.length_scale
    out: dict[str, Any] = {}
    geo = mech.geometry
    if geo is not None:
        bodies = {}
        for bg in geo.bodies:
            d: dict[str, Any] = {}
            if bg.radius is not None:
                d["radius"] = bg.radius / ls
                if np.any(bg.offset):
                    d["offset"] = [x / ls for x in bg.offset]
            if bg.capsules:
                d["capsules"] = [[mech.joints[e.joint].name if e.joint >= 0 else [x / ls for x in e.point]
                                  for e in c.ends] + [c.radius / ls] for c in bg.capsules]
            bodies[mech.body_name(bg.body)] = d
        out["geometry"] = bodies
        clear: dict[str, Any] = {"min": geo.clearance_min / ls}
        if geo.ignore:
            clear["ignore"] = [[mech.body_name(a), mech.body_name(b)] for a, b in geo.ignore]
        out["clearance"] = clear
    load = mech.load
    if load is not None:
        ld: dict[str, Any] = {load.kind: list(load.vector)}
        if load.kind == "torque":
            ld["body"] = mech.body_name(load.body)
        elif load.variable < 0:
            ld["point"] = {"body": mech.body_name(load.body)}
            if load.joint >= 0:
                ld["point"]["joint"] = mech.joints[load.joint].name
            else:
                ld["point"]["at"] = [x / ls for x in load.at]
        out["load"] = ld
    return out


def _joint_document(mech: Mechanism, j: Joint, motor: Motor | None) -> dict:
    ls, an = mech.units.length_scale, mech.units.angle_scale
    spec = j.spec
    d: dict[str, Any] = {"type": j.type, "bodies": [mech.body_name(j.body_a), mech.body_name(j.body_b)],
                         "at": [v / ls for v in j.at]}
    if spec.axes_key == "axis":
        d["axis"] = list(j.axis)
    elif spec.axes_key == "axes" and (
            spec.axes_required or not np.allclose(j.axes, np.eye(3)[: spec.n_axes], atol=1e-15)):
        d["axes"] = [list(a) for a in j.axes]  # optional axes are written when not the world axes
    if motor is not None:
        s = an if motor.kind == "angle" else ls
        d["motor"] = {} if motor.range is None else {"range": [motor.range[0] / s, motor.range[1] / s]}
        if motor.effort is not None:
            d["motor"]["effort"] = motor.effort
    if j.limits:
        d[spec.limit_key] = limits_document(mech, j)
    return d


def limits_document(mech: Mechanism, j: Joint):
    """A joint's ``range``, ``ranges`` or ``cone`` (file units)."""
    ls, an = mech.units.length_scale, mech.units.angle_scale
    if j.spec.limit_key == "cone":
        return j.limits[0].upper / an
    by_angle = {lim.angle: [lim.lower / (ls if lim.is_length else an), lim.upper / (ls if lim.is_length else an)]
                for lim in j.limits}
    if j.spec.limit_key == "range":
        return by_angle[0]
    return [by_angle.get(i) for i in range(j.spec.n_angles)]


def _variable_document(mech: Mechanism, v: EndEffectorVar) -> dict:
    ls, an = mech.units.length_scale, mech.units.angle_scale
    s = ls if v.is_length else an
    if v.kind == "point":
        pt = {"body": mech.body_name(v.body)}
        if v.at is not None:
            pt["at"] = [x / ls for x in v.at]
        else:
            pt["joint"] = mech.joints[v.joint].name
        return {"point": pt, "coordinate": "xyz"[v.coordinate], "range": [v.range[0] / s, v.range[1] / s]}
    if v.kind == "rotation":
        return {"body": mech.body_name(v.body), "rotation": BODY_ROTATIONS[v.angle],
                "range": [v.range[0] / s, v.range[1] / s]}
    d: dict[str, Any] = {"joint": mech.joints[v.joint].name}
    if mech.joints[v.joint].spec.n_angles > 1:
        d["angle"] = v.angle
    d["range"] = [v.range[0] / s, v.range[1] / s]
    return d


def _parameter_document(p: DesignParameter) -> dict:
    moves = []
    for mv in p.moves:
        md = {mv.target: mv.name, "field": mv.field}
        if mv.scale != 1.0:
            md["scale"] = mv.scale
        moves.append(md)
    return {"value": p.value, "bounds": list(p.bounds), "moves": moves}


def dump_mechanism(mech: Mechanism, header: str = "") -> str:
    """YAML text of ``mech`` in its file's units, loadable by `load_mechanism`.

    ``header`` lines are written as ``#`` comments at the top.
    """
    doc = mechanism_document(mech)
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    for k, v in doc.items():
        if k == "description":
            lines.append("description: >")
            lines.extend("  " + ln for ln in _wrap_text(v))
        elif k in ("joints", "end_effector", "design", "geometry"):
            lines.append(f"{k}:")
            for name, item in v.items():
                lines.append(f"  {name}: {_flow(item)}")
        elif k in ("config", "singularity", "tolerance", "units", "clearance", "load") and isinstance(v, dict):
            lines.append(f"{k}: {_flow(v)}")
        else:
            lines.append(f"{k}: {_flow(v)}")
    return "\n".join(lines) + "\n"


def _wrap_text(text: str, width: int = 78) -> list[str]:
    return textwrap.wrap(" ".join(text.split()), width) or [""]
