"""`linkopt bench`: kinematics (with their anchors: a closed-form five-bar, MuJoCo's Gauss–Newton), sampling and
map benchmarks, what the physical terms cost (physical), the paper's Table I, and start-up (whole processes against a
bare Python import)."""

from .anchors import (
    GN_TOL,
    MujocoLoop,
    NotFiveBar,
    closed_form_anchor,
    five_bar_geometry,
    five_bar_tip,
    mujoco_anchor,
    mujoco_loop,
)
from .kinematics import (
    BENCH_CASES,
    anchors_benchmark,
    interleaved_medians,
    kinematics_benchmark,
    linalg_benchmark,
    LINALG_CASES,
    plot_benchmark,
    sampling_benchmark,
    shipped,
    time_median,
)
from .paper import PAPER_TABLE_I, example_config, optimization_benchmark, table_one
from .physical import physical_benchmark
from .startup import startup_benchmark

__all__ = [
    "kinematics_benchmark",
    "sampling_benchmark",
    "linalg_benchmark",
    "LINALG_CASES",
    "plot_benchmark",
    "physical_benchmark",
    "anchors_benchmark",
    "optimization_benchmark",
    "table_one",
    "startup_benchmark",
    "PAPER_TABLE_I",
    "BENCH_CASES",
    "shipped",
    "example_config",
    "time_median",
    "interleaved_medians",
    "closed_form_anchor",
    "mujoco_anchor",
    "mujoco_loop",
    "MujocoLoop",
    "NotFiveBar",
    "five_bar_geometry",
    "five_bar_tip",
    "GN_TOL",
]
