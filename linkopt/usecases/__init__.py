"""What the commands do, as library calls (above the optimizer and the executors, below io and viz): check
a design (`check_design`: evaluation, dense sweep, the terms' details, the certificate, the verdict); trace a
trajectory (`trace_rows`, `refusal`: where and why a row was refused)."""

from ..lazy import lazy_seam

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


__getattr__, __dir__ = lazy_seam(__name__, _SEAM)
