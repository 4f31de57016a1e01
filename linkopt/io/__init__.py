"""Reading and writing: mechanism files, run configurations, JSON reports."""

from .config import (
    DEFAULT_CONFIG,
    load_config,
    merge_config,
    resolve_config,
)
from .examples import (
    Example,
    examples_dir,
    list_examples,
    shipped_config,
    shipped_example,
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
    "Example",
    "examples_dir",
    "list_examples",
    "shipped_config",
    "shipped_example",
]
