"""The registered terms of f_design (`linkopt.analysis.objective`): the paper's reachability (eq. 4) and
singularity (eq. 5), and the physical design's clearance of the solid parts and motor efforts under a load
(issue 22; they apply only to a file that declares them, `box_measure`). A new term is one module here (or anywhere: `register_term` at its import) and its
configuration block or file keys and docs (docs/architecture.md, "Adding an objective term")."""

from ..objective import register_term
from .clearance import ClearanceTerm
from .effort import EffortTerm
from .reach import ReachabilityTerm, backward_document, limit_report
from .singularity import (
    EDGE_FRACTION,
    SingularityTerm,
    adversarial_weights,
    edge,
    edge_warning,
    flagged,
    locate_singularities,
    max_f_sing,
    worst_flagged,
)

register_term(ReachabilityTerm())
register_term(SingularityTerm())
register_term(ClearanceTerm())
register_term(EffortTerm())

__all__ = ["ReachabilityTerm", "SingularityTerm", "ClearanceTerm", "EffortTerm", "EDGE_FRACTION", "adversarial_weights", "edge", "edge_warning",
           "flagged", "locate_singularities", "max_f_sing", "worst_flagged", "limit_report", "backward_document"]
