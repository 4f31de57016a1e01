r"""The end effector of an imported mechanism, from ``--ee`` specs.

A spec is ``FRAME:VARS`` or ``FRAME``: FRAME a frame of the description (a URDF link or joint, an
MJCF site or body), VARS a comma list of ``x``, ``y``, ``z`` (the world coordinates of the frame's
origin, fixed on its body) and ``roll``, ``pitch``, ``yaw`` (its body's rotation from rest, Z-Y-X
angles about the world axes). ``FRAME`` alone picks as many variables as there are motors, in two
passes (`choose_variables`):

    S_p = ∂p/∂ã  (3, n_m) / L,   S_θ = ∂θ/∂ã  (3, n_m)      at rest, by eq. 2 (`linkopt.kinematics.ds_da`)

(ã: the motors homogenized, prismatic ones per L; p the frame's origin, θ its body's rotation): the
coordinates in decreasing order of ‖row of S_p‖ (the ones the motors move most), each kept if it
raises the rank of the rows kept (tolerance 1e-6 of the largest), then the rotations (yaw only, for
a planar mechanism) in decreasing order of ‖row of S_θ‖ likewise, until there are n_m. A frame that
does not give n_m independent variables (the motors move parts it does not see) is refused with
what it gives. Names are the coordinates' (``x``, ``roll``); with several specs that share one, the
frame's name comes first (``foot_x``).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..kinematics import ds_da, rest_state
from ..model import BODY_ROTATIONS, GROUND, Mechanism, is_planar_joint
from .imported import EeChoice, ImportedModel
from .messages import suggest

__all__ = ["EeSpec", "parse_ee_specs", "resolve_ee", "choose_variables"]

_POINT = ("x", "y", "z")


class EeSpec(tuple):
    """``(frame, variables or None)``."""


def parse_ee_specs(texts: list[str]) -> list[EeSpec]:
    """``["tip:x,y", "platform:yaw"]`` → specs; bad text is a `ParameterError` of ``ee``."""
    if not texts:
        raise ParameterError("ee", "name the end effector: --ee FRAME (the variables are chosen), "
                                   "--ee FRAME:x,y,z or --ee BODY:roll,pitch,yaw")
    out = []
    for text in texts:
        frame, sep, rest = text.rpartition(":") if ":" in text else (text, "", "")
        frame = frame.strip()
        if not frame:
            raise ParameterError("ee", f"expected FRAME or FRAME:x,y,z, got {text!r}")
        names = None
        if sep:
            names = [v.strip() for v in rest.split(",") if v.strip()]
            bad = [v for v in names if v not in _POINT + BODY_ROTATIONS]
            if bad or not names:
                raise ParameterError("ee", f"{text!r}: expected variables among x, y, z, roll, pitch, yaw, got "
                                           f"{', '.join(bad) or 'none'}")
            if len(set(names)) != len(names):
                raise ParameterError("ee", f"{text!r}: a variable is named twice")
        out.append(EeSpec((frame, names)))
    return out


def _frame(model: ImportedModel, name: str):
    if name not in model.frames:
        hint = suggest(name, model.frames)
        kinds = "links and joints" if model.format == "URDF" else "sites and bodies"
        raise ParameterError("ee", f"unknown frame {name!r}: not one of the model's {kinds}"
                                   f"{f'; did you mean {hint!r}?' if hint else ''}")
    f = model.frames[name]
    if f.body == model.ground:
        raise ParameterError("ee", f"frame {name!r} is on the ground ({model.ground}): it does not move; "
                                   "name a frame on a moving body")
    return f


def _sensitivities(mech: Mechanism, body: int, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """S_p, S_θ of the module docstring for the point ``p`` on ``body``."""
    S = ds_da(mech, rest_state(mech))
    L = mech.reference_length
    S = S * np.array([1.0 if m.kind == "angle" else L for m in mech.motors])
    dx, dth = S[6 * body:6 * body + 3], S[6 * body + 3:6 * body + 6]
    return dx + np.cross(dth.T, p).T / L, dth


def choose_variables(mech: Mechanism, body: int, p: np.ndarray) -> tuple[list[str], str]:
    """The variables a frame alone gives (module docstring) and why, in words."""
    Sp, Sth = _sensitivities(mech, body, p)
    rows = {**{c: Sp[i] for i, c in enumerate(_POINT)}, **{r: Sth[i] for i, r in enumerate(BODY_ROTATIONS)}}
    planar = all(is_planar_joint(j) for j in mech.joints)
    rotations = ["yaw"] if planar else list(BODY_ROTATIONS)
    scale = max(float(np.abs(Sp).max()), float(np.abs(Sth).max()), 1e-300)
    chosen: list[str] = []
    for group in (sorted(_POINT, key=lambda c: -np.linalg.norm(rows[c])),
                  sorted(rotations, key=lambda r: -np.linalg.norm(rows[r]))):
        for v in group:
            if len(chosen) == mech.n_motors:
                break
            M = np.array([rows[c] for c in chosen + [v]])
            if np.linalg.matrix_rank(M, tol=1e-6 * scale) == len(chosen) + 1:
                chosen.append(v)
    moves = ", ".join(f"{c} {np.linalg.norm(rows[c]):.3g}" for c in _POINT)
    turns = ", ".join(f"{r} {np.linalg.norm(rows[r]):.3g}" for r in rotations)
    why = (f"how far the motors move it at rest, per unit motor (point in units of the size L, "
           f"rotations in rad): {moves}; {turns}")
    return chosen, why


def resolve_ee(model: ImportedModel, mech: Mechanism, specs: list[EeSpec]) -> tuple[tuple[EeChoice, ...], list[str]]:
    """The end-effector variables of ``specs`` and a sentence per spec on what was taken."""
    names = list(mech.bodies)
    picked, lines = [], []
    for frame, variables in specs:
        f = _frame(model, frame)
        body = names.index(f.body) if f.body != model.ground else GROUND
        if variables is None:
            variables, why = choose_variables(mech, body, f.position)
            lines.append(f"end effector: frame {frame} ({f.kind}, on body {f.body}): {', '.join(variables)}, chosen "
                         f"for {mech.n_motors} motor{'s' if mech.n_motors != 1 else ''} (point coordinates first, "
                         f"the ones the motors move most, then rotations; {why})")
        else:
            lines.append(f"end effector: frame {frame} ({f.kind}, on body {f.body}): {', '.join(variables)}")
        picked.append((frame, f, variables))
    seen = [v for _, _, vs in picked for v in vs]
    out = []
    for frame, f, variables in picked:
        for v in variables:
            name = v if seen.count(v) == 1 else f"{frame}_{v}"
            if v in _POINT:
                out.append(EeChoice(name, "point", f.body, _POINT.index(v), tuple(float(c) for c in f.position)))
            else:
                out.append(EeChoice(name, "rotation", f.body, BODY_ROTATIONS.index(v)))
    if len(out) != mech.n_motors:
        raise ParameterError("ee", f"{len(out)} end-effector variable{'s' if len(out) != 1 else ''} for "
                                   f"{mech.n_motors} motors ({', '.join(m.name for m in mech.motors)}): "
                                   + ("; ".join(lines) + ". The motors move parts this frame does not follow; "
                                      "name frames that together see every motor (several --ee)"
                                      if len(out) < mech.n_motors else "give one variable per motor"))
    return tuple(out), lines
