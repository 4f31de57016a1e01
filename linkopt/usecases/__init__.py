"""What the commands do, as library calls (above the optimizer and the executors, below io and viz): check
a design (`check_design`: evaluation, dense sweep, the terms' details, the certificate, the verdict); trace a
trajectory (`trace_rows`, `refusal`: where and why a row was refused)."""

from .check import CheckReport, check_design, dense_verdict
from .trace import Rows, refusal, trace_rows, variables

__all__ = ["CheckReport", "check_design", "dense_verdict", "trace_rows", "refusal", "variables", "Rows"]
