"""Reading and writing (yaml lives here only): mechanism files, run configurations, trajectory tables, the JSON
documents of the commands, the shipped examples, the export formats (MJCF, URDF), and the import of robot
descriptions (URDF with loop closures, MJCF: `linkopt import`).

The seam loads lazily (PEP 562): a name's module is imported when the name is first used, so that
``linkopt docs`` or ``examples`` load no kinematics and no compiler."""

import importlib as _importlib

from ..lazy import lazy_seam

#: the seam, loaded on first use (PEP 562): name -> its module
_SEAM = {
    "load_mechanism": "reader",
    "parse_mechanism": "reader",
    "dump_mechanism": "writer",
    "DEFAULT_CONFIG": "config",
    "load_config": "config",
    "resolve_config": "config",
    "config_error": "config",
    "key_line": "yaml_source",
    "check_document": "report",
    "optimize_document": "report",
    "info_report": "report",
    "pose_report": "report",
    "robustness_report": "certificate_report",
    "dense_rows": "report",
    "parse_assignments": "report",
    "Table": "table",
    "TIME_COLUMNS": "table",
    "read_table": "table",
    "parse_table": "table",
    "format_table": "table",
    "write_table": "table",
    "csv_text": "table",
    "count_lines": "table",
    "EXPORT_FORMATS": "exporters",
    "ExportFormat": "exporters",
    "export_design": "exporters",
    "register_export_format": "exporters",
    "suffix_problem": "exporters",
    "mjcf_document": "mjcf",
    "urdf_document": "urdf",
    "Example": "examples",
    "DOCUMENTS": "examples",
    "document_path": "examples",
    "examples_dir": "examples",
    "list_examples": "examples",
    "shipped_config": "examples",
    "shipped_example": "examples",
    "import_mechanism": "importer",
    "box_sentence": "importer",
    "find_closures_file": "closures_yaml",
}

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


#: the modules that register the shipped export formats: loaded before the registry is first used
_FORMATS = ("mjcf", "urdf")


def _register_formats(module: str) -> None:
    """The export registry is filled by the format modules' imports: load them before it is first used."""
    if module == "exporters":
        for fmt in _FORMATS:
            _importlib.import_module(f".{fmt}", __name__)


__getattr__, __dir__ = lazy_seam(__name__, _SEAM, before=_register_formats)
