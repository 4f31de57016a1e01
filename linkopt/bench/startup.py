"""What a person waits for before linkopt does anything: whole processes, timed against a bare Python import.

    ratio(command) = median wall time of the command / median wall time of
                     ``python -c "import numpy, scipy.linalg, yaml"``                       (ST1)

Each round runs every command once, in turn (after one warm-up round that also fills the kernel
cache), so that the medians share the machine's load; the CPU time (user + system, of the child
process) is reported beside the wall time. The targets (issue 25): ``linkopt --help`` ≤ 1.5, a warm
``linkopt solve`` of the five-bar ≤ 3.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["startup_benchmark", "startup_commands", "BARE_IMPORT"]

#: the reference: what any numpy/scipy/yaml command-line tool pays before it starts
BARE_IMPORT = "python -c 'import numpy, scipy.linalg, yaml'"


def _linkopt() -> list[str]:
    """The ``linkopt`` console script beside this Python, else ``python -m linkopt``."""
    script = Path(sys.executable).with_name("linkopt")
    return [str(script)] if script.exists() else [sys.executable, "-m", "linkopt"]


def startup_commands(mechanism: Path) -> dict[str, list[str]]:
    """label -> argv of the commands timed (the reference first)."""
    lk = _linkopt()
    return {
        BARE_IMPORT: [sys.executable, "-c", "import numpy, scipy.linalg, yaml"],
        "linkopt --help": [*lk, "--help"],
        "linkopt --version": [*lk, "--version"],
        f"linkopt solve {mechanism.name} --motors motor_l=10,motor_r=-5":
            [*lk, "solve", str(mechanism), "--motors", "motor_l=10,motor_r=-5"],
    }


def _run(argv: list[str]) -> tuple[float, float, int]:
    """(wall seconds, CPU seconds of the child, exit status) of one run."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    return wall, usage.ru_utime + usage.ru_stime, proc.returncode


def startup_benchmark(mechanism: Path, rounds: int = 7) -> dict:
    """Medians of ``rounds`` interleaved rounds (module docstring): per command its wall and CPU seconds,
    its exit status and (ST1); ``reference`` names the bare import."""
    commands = startup_commands(mechanism)
    samples: dict[str, list[tuple[float, float]]] = {k: [] for k in commands}
    status: dict[str, int] = {}
    for r in range(max(1, rounds) + 1):
        for label, argv in commands.items():
            wall, cpu, code = _run(argv)
            status[label] = code
            if r:  # round 0 warms the caches (the OS's, numba's)
                samples[label].append((wall, cpu))
    rows = {}
    for label, runs in samples.items():
        rows[label] = {"wall": statistics.median(w for w, _ in runs), "cpu": statistics.median(c for _, c in runs),
                       "exit": status[label]}
    base = rows[BARE_IMPORT]
    for row in rows.values():
        row["ratio"] = row["wall"] / base["wall"]
        row["cpu_ratio"] = row["cpu"] / base["cpu"]
    return {"rounds": max(1, rounds), "reference": BARE_IMPORT, "commands": rows}
