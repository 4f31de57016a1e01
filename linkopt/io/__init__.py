"""Reading and writing: mechanism files, run configurations, JSON reports."""

from .config import (
    DEFAULT_CONFIG,
    load_config,
    merge_config,
    resolve_config,
)
from .reader import (
    load_mechanism,
    parse_mechanism,
)
from .report import (
    check_report,
    named,
    parse_assignments,
    pose_report,
    verdict,
)
from .writer import (
    dump_mechanism,
)
from .mjcf import (
    mjcf_document,
    spanning_tree,
)
from .urdf import (
    urdf_document,
)

__all__ = [
    "DEFAULT_CONFIG",
    "merge_config",
    "load_mechanism",
    "parse_mechanism",
    "dump_mechanism",
    "load_config",
    "resolve_config",
    "pose_report",
    "named",
    "parse_assignments",
    "check_report",
    "verdict",
    "mjcf_document",
    "spanning_tree",
    "urdf_document",
]
