"""What the physical terms cost (issue 22), behind ``linkopt bench --only physical``: medians of one
f_design evaluation (`linkopt.analysis.evaluate_design`, 3^2 targets) of the five-bar of
``five_bar_payload.yaml`` in interleaved rounds, three ways:

* ``absent``: the design without solid parts or load (its ``load:`` block taken out): the registered
  terms that apply, which are the paper's two;
* ``paper_terms``: the same design evaluated with only the paper's two terms passed explicitly (no
  registry, no `Term.applies`): what f_design cost before the physical terms existed;
* ``present``: the same design with the solid parts and clearance of ``five_bar_frame.yaml`` and the
  load: both physical terms (their samples, then the adversarial ones near each).

``present_over_absent`` is what the two measures add (the issue asks ≤ 1.3), ``absent_over_paper_terms``
what they cost when a design does not have them (≈ 1): each the median over the rounds of the ratio of the
two evaluations of one round (a shared machine's load drifts slower than a round; the ratio of the medians
is given too, ``ratio_of_medians``).
"""

from __future__ import annotations

import re
import statistics

from ..analysis import TERMS, design_thresholds, evaluate_design
from ..io import examples_dir, parse_mechanism, resolve_config
from .kinematics import _call_timer

__all__ = ["physical_benchmark"]


def _designs():
    folder = examples_dir("mechanisms")
    payload = (folder / "five_bar_payload.yaml").read_text(encoding="utf-8")
    frame = (folder / "five_bar_frame.yaml").read_text(encoding="utf-8")
    absent = re.sub(r"(?m)^load:.*\n", "", payload)
    solid = frame[frame.index("\ngeometry:") + 1:]
    return (parse_mechanism(absent, str(folder / "five_bar_payload.yaml")),
            parse_mechanism(payload + solid, str(folder / "five_bar_payload.yaml")))


def physical_benchmark(repeat: int = 15) -> dict:
    """Medians (s) of the three evaluations of the module docstring, their ratios and what each evaluated."""
    absent, present = _designs()
    cfg_a, cfg_p = resolve_config(absent), resolve_config(present)
    th_a, th_p = design_thresholds(absent, cfg_a), design_thresholds(present, cfg_p)
    paper = (TERMS["reachability"], TERMS["singularity"])
    runs = {"absent": lambda: evaluate_design(absent, cfg_a, thresholds=th_a),
            "paper_terms": lambda: evaluate_design(absent, cfg_a, thresholds=th_a, terms=paper),
            "present": lambda: evaluate_design(present, cfg_p, thresholds=th_p)}
    timers = {k: _call_timer(f) for k, f in runs.items()}
    rounds = [{k: t() for k, t in timers.items()} for _ in range(max(1, repeat) + 1)][1:]  # the first warms up
    med = {k: statistics.median(r[k] for r in rounds) for k in runs}
    evs = {k: f() for k, f in runs.items()}
    return {"mechanism": present.name, "repeat": repeat, "targets": len(evs["present"].targets), "seconds": med,
            "terms": {k: list(ev.terms) for k, ev in evs.items()},
            "f_design": {k: float(ev.f_design) for k, ev in evs.items()},
            "present_over_absent": statistics.median(r["present"] / r["absent"] for r in rounds),
            "absent_over_paper_terms": statistics.median(r["absent"] / r["paper_terms"] for r in rounds),
            "ratio_of_medians": {"present_over_absent": med["present"] / med["absent"],
                                 "absent_over_paper_terms": med["absent"] / med["paper_terms"]}}
