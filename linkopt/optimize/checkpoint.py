"""What a checkpoint records of its problem, and the checks made before a run resumes from it.

A checkpoint (format 4) records the mechanism as loaded (every field that can change a result:
bodies, ground, joints, motors, end-effector variables and ranges, design parameters and
bounds, units, reference length, alpha_minus; not its name, ``source``, ``description`` or
``config:`` block, which reaches the run through the resolved configuration) with its SHA-256
digest, the resolved configuration, the seed, the number of particles and the iteration limit.

Resuming refuses (`CheckpointError`, naming what changed) a different mechanism, configuration
or seed. What cannot change the result is not compared: ``optimizer.workers`` (and the
executor and scheduler, which are not part of the configuration): one seed gives the same run
whatever the workers. The iteration limit may change: a run resumed with a new limit
(``iterations``, or a changed ``optimizer.iterations``) ends where an uninterrupted run with
that limit ends, as the inertia schedule follows ``inertia_iterations``, not the limit; a limit
below the iterations already done is refused.

A checkpoint that is truncated, empty, not JSON, lacks keys, has wrong types, non-finite or
wrong-length positions is refused with what is wrong, as is one written by an older linkopt
(format 2 ranked failing designs by F alone, format 3 by their unreached targets only, and named
f_design's two parts by hand; format 4 records each registered term's share and the violations of
every term that ranks: an older one's particles' bests would not compare with this run's, so it is
not resumed).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..atomic import read_regular
from ..model import Mechanism
from ..runconfig import RunConfig
from .folder import RunFolderError
from .pso import PSOConfig

__all__ = ["FORMAT", "CheckpointError", "mechanism_record", "problem_record", "load_checkpoint", "check_resume"]

FORMAT = 4
#: configuration keys that cannot change the result
_IGNORED = frozenset({"optimizer.workers"})
_OWN = frozenset({"optimizer.seed", "optimizer.iterations"})  # compared as the seed and the limit
_NOT_MECHANISM = frozenset({"_cache", "name", "source", "description", "config"})
_PARTS = ("objective", "f_design", "passes")  # every record has these (and its terms' keys)


class CheckpointError(RunFolderError):
    """The checkpoint cannot be resumed: ``reason`` ``"checkpoint_corrupt"``, ``"checkpoint_old"`` or
    ``"checkpoint_changed"``. For a changed seed or iteration limit, ``parameter`` names it and
    ``given`` / ``saved`` are the values, ``argument``: whether ``given`` came as an argument."""

    def __init__(self, reason: str, what: str, *, file: str, parameter: str | None = None,
                 given: Any = None, saved: Any = None, argument: bool = False, rest: str = ""):
        self.what, self.parameter, self.given, self.saved, self.argument, self.rest = (
            what, parameter, given, saved, argument, rest)
        super().__init__(reason, f"cannot resume: {what}", file=file)


def _plain(x: Any) -> Any:
    if is_dataclass(x) and not isinstance(x, type):
        return {f.name: _plain(getattr(x, f.name)) for f in fields(x) if f.name != "_cache"}
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


def _json(x: Any) -> Any:
    """``x`` as it reads back from a checkpoint (tuples become lists, floats round-trip exactly)."""
    return json.loads(json.dumps(_plain(x)))


def mechanism_record(mech: Mechanism) -> dict:
    """The parts of ``mech`` that can change a result, and their digest."""
    parts = _json({f.name: getattr(mech, f.name) for f in fields(mech) if f.name not in _NOT_MECHANISM})
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()
    return {"digest": digest, "parts": parts}


def problem_record(mech: Mechanism, config: RunConfig, seed: int, particles: int, iterations: int,
                   terms: tuple[str, ...] = ()) -> dict:
    """What a checkpoint records of its problem (see the module docstring); ``terms``: the names of the
    objective's terms, in order."""
    return {"mechanism": mechanism_record(mech), "config": _json(config), "terms": list(terms), "seed": int(seed),
            "particles": int(particles), "iterations": int(iterations)}


# --------------------------------------------------------------------------- reading
def _need(ok: bool, what: str, path: Path) -> None:
    if not ok:
        raise CheckpointError("checkpoint_corrupt", what, file=str(path))


def _is_int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _matrix(x, rows: int, cols: int, finite: bool, nullable: bool = False) -> bool:
    return (isinstance(x, list) and len(x) == rows and all(isinstance(r, list) and len(r) == cols for r in x)
            and all((v is None and nullable) or (_is_num(v) and (not finite or math.isfinite(v)))
                    for r in x for v in r))


def load_checkpoint(path: Path) -> dict:
    """The checkpoint at ``path``, its record and shape checked (`CheckpointError` if unusable)."""
    path = Path(path)
    try:
        text = read_regular(path).decode("utf-8")  # a FIFO is refused, never read (it would block)
    except (OSError, UnicodeDecodeError) as e:
        raise CheckpointError("checkpoint_corrupt", f"cannot read it ({getattr(e, 'strerror', None) or e})",
                              file=str(path)) from None
    _need(text.strip() != "", "it is empty", path)
    try:
        data = json.loads(text)
    except ValueError as e:
        raise CheckpointError("checkpoint_corrupt", f"it is not valid JSON (truncated?): {e}", file=str(path)) from None
    _need(isinstance(data, dict), "it is not a JSON object", path)
    version = data.get("version")
    if version != FORMAT and not (_is_int(version) and version > FORMAT):
        why = {2: "which ranked failing designs by F alone, not by their unreached targets first",
               3: "which recorded f_design's two parts by name, not the registered terms of the objective and "
                  "their violations"}.get(version, "without a record of its mechanism and configuration")
        raise CheckpointError("checkpoint_old", f"it was written by an older linkopt, {why}", file=str(path))
    _need(version == FORMAT, f"it was written by a newer linkopt (format {version}); update linkopt", path)
    _check_record(data, path)
    _check_state(data, path)
    return data


def _check_record(data: dict, path: Path) -> None:
    for key in ("mechanism", "config", "terms", "seed", "particles", "iterations", "pso", "warm", "history",
                "initial", "best", "stale", "seconds", "done"):
        _need(key in data, f"it lacks the key {key!r}", path)
    m = data["mechanism"]
    _need(isinstance(m, dict) and isinstance(m.get("digest"), str) and isinstance(m.get("parts"), dict),
          "'mechanism' is not a record of a mechanism", path)
    _need(isinstance(data["config"], dict) and all(isinstance(v, dict) for v in data["config"].values()),
          "'config' is not a configuration", path)
    _need(isinstance(data["terms"], list) and all(isinstance(n, str) for n in data["terms"]),
          "'terms' is not a list of objective terms", path)
    for key in ("seed", "particles", "iterations", "stale"):
        _need(_is_int(data[key]) and data[key] >= 0, f"{key!r} is not a non-negative integer", path)
    _need(_is_num(data["seconds"]) and data["seconds"] >= 0, "'seconds' is not a non-negative number", path)
    _need(isinstance(data["done"], bool), "'done' is not true or false", path)


def _check_state(data: dict, path: Path) -> None:
    """The PSO state's keys, types and shapes (particles × design parameters, finite positions)."""
    pso, n = data["pso"], data["particles"]
    _need(isinstance(pso, dict), "'pso' is not an object", path)
    for key in ("lower", "upper", "config", "rng", "u", "v", "best_u", "best_f", "best_violation", "grad",
                "iteration", "evaluations", "want_grad", "pending"):
        _need(key in pso, f"'pso' lacks the key {key!r}", path)
    d = len(data["mechanism"]["parts"].get("design", []))
    for key in ("lower", "upper"):
        _need(_matrix([pso[key]], 1, d, True), f"pso.{key} is not {d} finite numbers", path)
    for key in ("u", "v", "best_u"):
        _need(_matrix(pso[key], n, d, True), f"pso.{key} is not {n} × {d} finite numbers", path)
    _need(_matrix(pso["grad"], n, d, False, nullable=True), f"pso.grad is not {n} × {d} numbers", path)
    _need(_matrix([pso["best_f"]], 1, n, False, nullable=True), f"pso.best_f is not {n} numbers", path)
    bv = pso["best_violation"]
    _need(isinstance(bv, list) and len(bv) == n and bool(bv) and isinstance(bv[0], list)
          and _matrix(bv, n, len(bv[0]), False, nullable=True), f"pso.best_violation is not {n} rows of numbers",
          path)
    for key in ("want_grad", "best_feasible"):
        v = pso.get(key, [True] * n)
        _need(isinstance(v, list) and len(v) == n and all(isinstance(b, bool) for b in v),
              f"pso.{key} is not {n} booleans", path)
    _need(isinstance(pso["pending"], bool), "pso.pending is not true or false", path)
    for key in ("iteration", "evaluations"):
        _need(_is_int(pso[key]) and pso[key] >= 0, f"pso.{key} is not a non-negative integer", path)
    try:
        cfg = PSOConfig(**{**pso["config"], "inertia": tuple(pso["config"]["inertia"])})
        np.random.default_rng().bit_generator.state = pso["rng"]
    except (TypeError, KeyError, ValueError, AttributeError) as e:
        raise CheckpointError("checkpoint_corrupt", f"pso.config or pso.rng is malformed ({e})", file=str(path)) \
            from None
    _need(cfg.particles == n, f"pso.config.particles {cfg.particles} differs from 'particles' {n}", path)
    _need(isinstance(data["warm"], list) and len(data["warm"]) == n
          and all(w is None or isinstance(w, list) for w in data["warm"]), f"'warm' is not {n} warm starts", path)
    h = data["history"]
    _need(isinstance(h, list) and len(h) == pso["iteration"] and all(isinstance(r, dict) for r in h),
          f"'history' is not {pso['iteration']} rows", path)
    for key in ("initial", "best"):
        v = data[key]
        _need(v is None or isinstance(v, dict) and all(k in v for k in _PARTS), f"{key!r} is malformed", path)
    b = data["best"]
    _need(b is None or _matrix([b.get("x")], 1, d, True), f"best.x is not {d} finite numbers", path)


# --------------------------------------------------------------------------- comparing
def _flat(d: Mapping, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _mechanism_changes(saved: dict, now: dict) -> list[str]:
    """What differs, e.g. ``end_effector x: range``, ``design half_base removed``, ``units``."""
    changes = []
    for key in sorted(set(saved) | set(now)):
        a, b = saved.get(key), now.get(key)
        if a == b:
            continue
        named = all(isinstance(v, list) and all(isinstance(x, dict) and "name" in x for x in v) for v in (a, b))
        if not named:
            changes.append(f"{key} differs")
            continue
        old, new = {x["name"]: x for x in a}, {x["name"]: x for x in b}
        changes += [f"{key} {n} removed" for n in old if n not in new]
        changes += [f"{key} {n} added" for n in new if n not in old]
        for n in (n for n in new if n in old and old[n] != new[n]):
            diff = [f for f in sorted(set(old[n]) | set(new[n])) if old[n].get(f) != new[n].get(f)]
            changes.append(f"{key} {n}: {', '.join(diff)} {'differ' if len(diff) > 1 else 'differs'}")
        if not changes or changes[-1].split()[0] != key:
            changes.append(f"{key}: order differs")
    return changes


def _show(v: Any) -> str:
    return "(none)" if v is None else json.dumps(v)


def check_resume(saved: dict, mech: Mechanism, config: RunConfig, seed: int | None, iterations: int | None,
                 path: Path, terms: tuple[str, ...] = ()) -> tuple[int, int]:
    """The seed and iteration limit of resuming ``saved`` (from `load_checkpoint`) with this
    mechanism, configuration, ``seed`` and ``iterations`` (None: the checkpoint's); `CheckpointError`
    naming what changed."""
    file = str(path)
    now = mechanism_record(mech)
    if now["digest"] != saved["mechanism"]["digest"]:
        what = "; ".join(_mechanism_changes(saved["mechanism"]["parts"], now["parts"])) or "its digest differs"
        raise CheckpointError("checkpoint_changed", f"the mechanism changed since the checkpoint ({what})", file=file)
    old_cfg, new_cfg = _flat(saved["config"]), _flat(_json(config))
    diff = [f"{k} {_show(old_cfg.get(k))} → {_show(new_cfg.get(k))}" for k in sorted(set(old_cfg) | set(new_cfg))
            if k not in _IGNORED | _OWN and old_cfg.get(k) != new_cfg.get(k)]
    if diff:
        raise CheckpointError("checkpoint_changed", "config: " + ", ".join(diff), file=file)
    if list(terms) != saved["terms"]:
        raise CheckpointError("checkpoint_changed", f"the objective's terms changed since the checkpoint "
                              f"({', '.join(saved['terms']) or 'none'} → {', '.join(terms) or 'none'})", file=file)
    s = _requested(seed, new_cfg.get("optimizer.seed"), old_cfg.get("optimizer.seed"), saved["seed"])
    if s != saved["seed"]:
        rest = f"differs from the checkpoint's seed {saved['seed']}"
        raise CheckpointError("checkpoint_changed", f"{_subject('seed', s, seed)} {rest}", file=file,
                              parameter="seed", given=s, saved=saved["seed"], argument=seed is not None, rest=rest)
    limit = _requested(iterations, new_cfg.get("optimizer.iterations"), old_cfg.get("optimizer.iterations"),
                       saved["iterations"])
    done = saved["pso"]["iteration"]
    if limit < done:
        rest = f"is below the {done} iterations the checkpoint has done"
        raise CheckpointError("checkpoint_changed", f"{_subject('iterations', limit, iterations)} {rest}", file=file,
                              parameter="iterations", given=limit, saved=done, argument=iterations is not None,
                              rest=rest)
    return int(s), int(limit)


def _requested(given, config_now, config_saved, saved):
    """An argument if given, else the configuration's value if it changed, else the checkpoint's."""
    if given is not None:
        return int(given)
    return int(config_now) if config_now != config_saved and config_now is not None else int(saved)


def _subject(name: str, value, given) -> str:
    return f"{name} {value}" if given is not None else f"config: optimizer.{name} {value}"
