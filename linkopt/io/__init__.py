"""Reading and writing: mechanism files, run configurations, JSON reports."""

from .config import (
    DEFAULT_CONFIG,
    merge_config,
)
from .reader import (
    dump_mechanism,
    load_config,
    load_mechanism,
    parse_mechanism,
    resolve_config,
)
from .report import (
    check_report,
    named,
    parse_assignments,
    pose_report,
    verdict,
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
]
