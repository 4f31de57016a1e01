"""What the commands do, as library calls (above the optimizer and the executors, below io and viz): check
a design (`check_design`: evaluation, dense sweep, the terms' details, the certificate, the verdict)."""

from .check import CheckReport, check_design, dense_verdict

__all__ = ["CheckReport", "check_design", "dense_verdict"]
