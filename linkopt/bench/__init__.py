"""`linkopt bench`: kinematics, sampling and map benchmarks, and the paper's Table I."""

from .kinematics import (
    BENCH_CASES,
    kinematics_benchmark,
    plot_benchmark,
    sampling_benchmark,
    shipped,
    time_median,
)
from .paper import (
    PAPER_TABLE_I,
    example_config,
    optimization_benchmark,
    table_one,
)

__all__ = [
    "time_median",
    "kinematics_benchmark",
    "BENCH_CASES",
    "shipped",
    "plot_benchmark",
    "sampling_benchmark",
    "PAPER_TABLE_I",
    "optimization_benchmark",
    "table_one",
    "example_config",
]
