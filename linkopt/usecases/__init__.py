"""What the commands do, as library calls (above the optimizer and the executors, below io and viz): check
a design (`check_design`: evaluation, dense sweep, the terms' details, the certificate, the verdict); trace a
trajectory (`trace_rows`, `refusal`: where and why a row was refused)."""

import importlib as _importlib

#: the seam, loaded on first use (PEP 562): name -> its module
_SEAM = {
    "CheckReport": "check",
    "check_design": "check",
    "dense_verdict": "check",
    "trace_rows": "trace",
    "refusal": "trace",
    "variables": "trace",
    "Rows": "trace",
}

__all__ = ["CheckReport", "check_design", "dense_verdict", "trace_rows", "refusal", "variables", "Rows"]


def __getattr__(name: str):
    if name in _SEAM:
        value = getattr(_importlib.import_module(f".{_SEAM[name]}", __name__), name)
        globals()[name] = value  # later lookups skip this hook
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_SEAM])
