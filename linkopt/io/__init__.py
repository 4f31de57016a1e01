"""Reading and writing: mechanism files, run configurations, JSON reports."""

from .yaml_source import key_line
from .config import (
    DEFAULT_CONFIG,
    config_error,
    config_origin,
    load_config,
    merge_config,
    resolve_config,
)
from .examples import (
    DOCUMENTS,
    Example,
    document_path,
    examples_dir,
    list_examples,
    shipped_config,
    shipped_example,
)
from .closures_yaml import (
    find_closures_file,
)
from .import_mechanism import (
    ImportResult,
    box_sentence,
    import_mechanism,
)
from .mjcf import (
    mjcf_document,
    spanning_tree,
)
from .reader import (
    load_mechanism,
    parse_mechanism,
)
from .report import (
    backward_report,
    check_report,
    dense_rows,
    edge_warning,
    info_report,
    joint_hits,
    named,
    parse_assignments,
    pose_report,
    verdict,
)
from .robustness_report import (
    robustness_report,
)
from .table import (
    TIME_COLUMNS,
    Table,
    csv_text,
    format_table,
    count_lines,
    parse_table,
    read_table,
    write_table,
)
from .urdf import (
    urdf_document,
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
    "config_error",
    "config_origin",
    "key_line",
    "pose_report",
    "named",
    "parse_assignments",
    "check_report",
    "backward_report",
    "csv_text",
    "dense_rows",
    "edge_warning",
    "info_report",
    "joint_hits",
    "verdict",
    "robustness_report",
    "Table",
    "TIME_COLUMNS",
    "read_table",
    "parse_table",
    "count_lines",
    "format_table",
    "write_table",
    "find_closures_file",
    "ImportResult",
    "box_sentence",
    "import_mechanism",
    "mjcf_document",
    "spanning_tree",
    "urdf_document",
    "Example",
    "DOCUMENTS",
    "document_path",
    "examples_dir",
    "list_examples",
    "shipped_config",
    "shipped_example",
]
