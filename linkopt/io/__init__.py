"""Reading and writing (yaml lives here only): mechanism files, run configurations, trajectory tables, the JSON
documents of the commands, the shipped examples, the export formats (MJCF, URDF), and the import of robot
descriptions (URDF with loop closures, MJCF: `linkopt import`)."""

from .closures_yaml import find_closures_file
from .config import DEFAULT_CONFIG, config_error, load_config, resolve_config
from .import_mechanism import box_sentence, import_mechanism
from .examples import DOCUMENTS, Example, document_path, examples_dir, list_examples, shipped_config, shipped_example
from .exporters import EXPORT_FORMATS, ExportFormat, export_design, register_export_format, suffix_problem
from .mjcf import mjcf_document
from .reader import load_mechanism, parse_mechanism
from .report import check_document, dense_rows, info_report, optimize_document, parse_assignments, pose_report
from .robustness_report import robustness_report
from .table import TIME_COLUMNS, Table, count_lines, csv_text, format_table, parse_table, read_table, write_table
from .urdf import urdf_document
from .writer import dump_mechanism
from .yaml_source import key_line

__all__ = [
    "load_mechanism",
    "parse_mechanism",
    "dump_mechanism",
    "DEFAULT_CONFIG",
    "load_config",
    "resolve_config",
    "config_error",
    "key_line",
    "check_document",
    "optimize_document",
    "info_report",
    "pose_report",
    "robustness_report",
    "dense_rows",
    "parse_assignments",
    "Table",
    "TIME_COLUMNS",
    "read_table",
    "parse_table",
    "format_table",
    "write_table",
    "csv_text",
    "count_lines",
    "EXPORT_FORMATS",
    "ExportFormat",
    "export_design",
    "register_export_format",
    "suffix_problem",
    "mjcf_document",
    "urdf_document",
    "Example",
    "DOCUMENTS",
    "document_path",
    "examples_dir",
    "list_examples",
    "shipped_config",
    "shipped_example",
    "import_mechanism",
    "box_sentence",
    "find_closures_file",
]
