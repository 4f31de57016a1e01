"""``linkopt import``: a robot description (URDF + loop closures, or MJCF) as a linkopt mechanism file.

`import_mechanism` runs the steps in order and returns an `ImportResult` (the file's text, the
mechanism loaded back from it, and what was done, in sentences):

1. read the description (`linkopt.io.urdf_import`, `linkopt.io.mjcf_import`), loops assembled; the
   branches hanging off the linkage away from the end effector left out (`linkopt.io.imported.prune`);
2. mend the loop closures so that DOF = motors (`linkopt.io.loop_repair`);
3. the end effector from the ``--ee`` specs (`linkopt.io.import_ee`);
4. the target box: ``--box x=-10..10,...`` (file units: mm, deg), or proposed
   (`linkopt.analysis.propose_box`);
5. ``--design`` joints: three parameters each (the location's x, y, z; z left out for a planar
   mechanism), bounds ± a tenth of the size;
6. the text (`dump_mechanism`, with comments on where each joint came from and what changed),
   loaded back by `parse_mechanism` with every check of the loader, mobility included.
"""

from __future__ import annotations

import datetime
import importlib.metadata
import os
import re
from dataclasses import dataclass, field, replace

import numpy as np

from ..analysis import BoxProposal, propose_box
from ..errors import MechanismError, ParameterError
from ..model import DesignParameter, Mechanism, Move, is_planar_joint
from .config import resolve_config
from .imported import ImportedModel, prune, to_mechanism
from .import_ee import parse_ee_specs, resolve_ee
from .loop_repair import repair_loops
from .mjcf_import import read_mjcf
from .reader import parse_mechanism
from .urdf_import import read_urdf
from .writer import dump_mechanism

__all__ = ["ImportResult", "import_mechanism", "read_description", "parse_box", "box_sentence"]


@dataclass
class ImportResult:
    """What `import_mechanism` made (module docstring)."""

    text: str
    mechanism: Mechanism
    model: ImportedModel
    changes: list[str] = field(default_factory=list)
    ee: list[str] = field(default_factory=list)
    box: BoxProposal | None = None  # None when --box gave it


def read_description(path: str | os.PathLike, closures: str | os.PathLike | None = None) -> ImportedModel:
    """The `ImportedModel` of a URDF (``.urdf``, or XML whose root is ``<robot>``) or an MJCF file."""
    file = str(path)
    if not os.path.exists(file):
        raise MechanismError("no such file", file=file)
    with open(file, "rb") as f:
        head = f.read(4096).decode("utf-8", "replace")
    body = re.sub(r"<\?.*?\?>|<!--.*?-->", "", head, flags=re.S).lstrip()
    if file.lower().endswith(".urdf") or body.startswith("<robot"):
        return read_urdf(file, closures)
    if closures is not None:
        raise ParameterError("closures", "a closure file goes with a URDF; an MJCF model closes its loops with "
                                         "<equality> connect and weld")
    return read_mjcf(file)


def parse_box(text: str, names: list[str]) -> dict[str, tuple[float, float]]:
    """``x=-10..10,y=80..120`` → ranges in file units, one per variable (a `ParameterError` of ``box``)."""
    out = {}
    for part in [p for p in text.split(",") if p.strip()]:
        name, eq, rng = part.partition("=")
        lo, dots, hi = rng.partition("..")
        try:
            value = (float(lo), float(hi))
        except ValueError:
            value = None
        if not eq or not dots or value is None or not value[0] < value[1]:
            raise ParameterError("box", f"expected NAME=LO..HI with LO < HI, got {part.strip()!r}")
        if name.strip() not in names:
            raise ParameterError("box", f"unknown end-effector variable {name.strip()!r}; the variables are "
                                        f"{', '.join(names)}")
        out[name.strip()] = value
    missing = [n for n in names if n not in out]
    if missing:
        raise ParameterError("box", f"give a range for every end-effector variable; missing: {', '.join(missing)}")
    return out


def _design(mech: Mechanism, joints: list[str]) -> tuple[DesignParameter, ...]:
    names = [j.name for j in mech.joints]
    planar = all(is_planar_joint(j) for j in mech.joints)
    ls = mech.units.length_scale
    span = round(0.1 * mech.reference_length / ls, 3)
    out = []
    for name in joints:
        if name not in names:
            raise ParameterError("design", f"unknown joint {name!r}; the joints are {', '.join(names)}")
        at = mech.joints[names.index(name)].at / ls
        for k, c in enumerate("xyz"[: 2 if planar else 3]):
            v = round(float(at[k]), 9)
            out.append(DesignParameter(f"{name}_{c}", v, (v - span, v + span), (Move("joint", name, names.index(name),
                                                                                       f"at.{c}"),)))
    return tuple(out)


def import_mechanism(path, ee: list[str], *, box: str | None = None, design: list[str] = (),
                     closures=None, box_seconds: float = 30.0, progress=None) -> ImportResult:
    """Import a description (module docstring). Bad input is a `MechanismError` (a `ParameterError`
    names ``ee``, ``box``, ``design`` or ``closures``). ``progress(done, total, stage)`` is told of
    each step (the box search: of each IK sample)."""
    say = progress if progress is not None else (lambda *_: None)
    specs = parse_ee_specs(list(ee))
    say(0, None, "reading, assembling the loops")
    model = read_description(path, closures)
    if not any(j.motor for j in model.joints):
        raise MechanismError("no motors: name the actuated joints (name_mot in the closure file; MJCF actuators)",
                             file=model.source)
    prune(model, {model.frames[f].body for f, _ in specs if f in model.frames})
    if not any(j.motor for j in model.joints):
        raise MechanismError("no motor moves the end effector's linkage (every motor drives a branch hanging off "
                             "it)", file=model.source)
    say(0, None, "making DOF equal the motors")
    changes = repair_loops(model)
    mech = to_mechanism(model)
    choice, ee_lines = resolve_ee(model, mech, specs)
    mech = to_mechanism(model, choice)
    proposal = None
    scales = mech.ee_scales()
    if box is not None:
        given = parse_box(box, [v.name for v in mech.end_effector])
        ranges = [(given[v.name][0] / s, given[v.name][1] / s) for v, s in zip(mech.end_effector, scales)]
    else:
        proposal = propose_box(mech, resolve_config(mech), seconds=box_seconds, progress=progress)
        flat = [v.name for v, lo, hi in zip(mech.end_effector, proposal.lower, proposal.upper) if not hi > lo]
        if flat:
            raise MechanismError(f"no target box to propose: check reaches no target away from rest along "
                                 f"{', '.join(flat)} ({_stops(mech, proposal, flat)}); choose other variables "
                                 "(--ee FRAME:...) or give --box", file=model.source)
        ranges = _rounded(proposal, scales)
    mech = to_mechanism(model, choice, ranges)
    n_loops = len(model.closures)
    mech = replace(mech, design=_design(mech, list(design)), description=(
        f"{model.format} robot {model.name!r} imported from {os.path.basename(model.source)}: "
        f"{mech.n_bodies} moving bodies, {len(mech.joints)} joints ({n_loops} loop closure{'s' if n_loops != 1 else ''}), "
        f"motors {', '.join(m.name for m in mech.motors)}."))
    if mech.n_motors >= 5:  # 3^d targets: 243 or 729; 2^d keeps check within minutes
        mech = replace(mech, config={"sampling": {"per_dimension": 2}})
    text = _text(model, mech, changes, ee_lines, proposal)
    try:
        loaded = parse_mechanism(text, model.source)
    except MechanismError as e:
        raise MechanismError(f"the imported mechanism is not usable: {e.message}"
                             + (f" (after: {'; '.join(changes)})" if changes else ""), file=model.source) from None
    return ImportResult(text, loaded, model, changes, ee_lines, proposal)


def _rounded(p: BoxProposal, scales: np.ndarray) -> list[tuple[float, float]]:
    """The proposed box, each side's reach from rest rounded down to 3 significant digits in file
    units (SI out)."""
    def down(h):
        if not h > 0:
            return 0.0
        digits = 2 - int(np.floor(np.log10(h)))
        return float(np.floor(h * 10 ** digits) / 10 ** digits)

    return [(b0 - down((b0 - lo) * s) / s, b0 + down((hi - b0) * s) / s)
            for b0, lo, hi, s in zip(p.rest, p.lower, p.upper, scales)]


def _stops(mech: Mechanism, p: BoxProposal, names=None) -> str:
    """Per variable, how far each side reaches from rest and what stopped it, in file units."""
    u = mech.units
    out = []
    for i, (v, s) in enumerate(zip(mech.end_effector, mech.ee_scales())):
        if names is not None and v.name not in names:
            continue
        unit = u.length if v.is_length else u.angle
        sides = [f"{w} {h * s:.3g} {unit} ({BoxProposal.why(stop)})" for w, h, stop in
                 zip(("below", "above"), (p.below[i], p.above[i]), p.stops[i])]
        out.append(f"{v.name}: " + ", ".join(sides))
    return "; ".join(out)


def box_sentence(mech: Mechanism, p: BoxProposal) -> str:
    """How the proposed box was found, and where the rest pose is near a singularity, in one sentence."""
    text = (f"proposed by IK samples from rest as check takes them (the singularity barrier at alpha-, the motor "
            f"ranges, the joint limits): each variable's reach below and above rest (what stopped it: the "
            f"singularity barrier, a motor range, a joint limit, the workspace edge, or the search limit of L/2, "
            f"60 deg pitch, 90 deg other angles), then the largest common scale ({p.scale:.3g}) at which every "
            f"corner and face centre of the box is reached; {p.samples} samples, {p.seconds:.1f} s"
            f"{'' if p.complete else ', cut short by the time limit'}. Reach from rest: {_stops(mech, p)}")
    if p.near_singular:
        names = ", ".join(f"{mech.end_effector[i].name} {side}" for i, side in p.near_singular)
        text += (f". The rest pose is near a singularity ({names}: that side reaches under an eighth of the "
                 "other), so the box leans away from it")
    return text


def _text(model: ImportedModel, mech: Mechanism, changes, ee_lines, proposal) -> str:
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    try:
        version = importlib.metadata.version("linkopt")
    except importlib.metadata.PackageNotFoundError:
        version = "(source)"
    head = [f"Imported by linkopt {version} ({model.format}) from {model.source} on {stamp}.",
            "Lengths in mm, angles in deg; the rest pose is the description's assembled pose "
            "(motor values 0 there)."]
    head += [f"note: {n}" for n in model.notes]
    head += [f"changed: {c}" for c in changes]
    head += ee_lines
    if proposal is None:
        head.append("target box: given with --box")
    else:
        head.append(f"target box: {box_sentence(mech, proposal)}; edit the ranges to the box your robot must serve")
    if mech.config:
        head.append("config: 2 targets per variable (2^d), so that check takes minutes for this many motors")
    out = dump_mechanism(mech, "\n".join(head))
    comments = {j.name: j.origin + (f"; {j.comment}" if j.comment else "") for j in model.joints}
    lines, section = [], None
    for line in out.splitlines():
        if not line.startswith(" "):
            section = line.split(":")[0]
        name = line.strip().split(":")[0]
        if section == "joints" and line.startswith("  ") and name in comments:
            line += f"   # {comments[name]}"
        lines.append(line)
    if not mech.design:
        j = mech.joints[-1]
        at = j.at / mech.units.length_scale
        lines += ["# design: none. To let linkopt optimize move a joint, add e.g. (or import with --design JOINT,...):",
                  "# design:", f"#   {j.name}_x: {{value: {at[0]:.6g}, bounds: [{at[0] - 10:.6g}, {at[0] + 10:.6g}], "
                  f"moves: [{{joint: {j.name}, field: at.x}}]}}"]
    return "\n".join(lines) + "\n"
