"""Verify the shipped examples (issue 6): every initial design in mechanisms/ fails
`linkopt check`, and its optimized version in mechanisms/optimized/ passes `linkopt check`
and `linkopt check --dense N`.

    python scripts/verify_examples.py [--dense N] [--dense-3d N] [NAME ...]

Runs the same functions as the CLI (evaluate_design, dense_check) with each example's run
configuration (configs/NAME.yaml when there is one). The fast examples are also verified in
tests/test_examples.py; this script covers the slow ones' dense checks (minutes). Exit status
0 if every expectation holds, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ["five_bar", "finger", "neck_2dof", "jansen_2motor", "neck_3dof",
            "planar_3rrr", "delta", "spherical_wrist", "stewart"]
#: beyond three end-effector variables: `check` of the default 3 per variable (3^6 = 729 targets
#: for the Stewart platform, not its optimization's 64 corners) and no dense sweep (n^6 cells)
MAX_DENSE_DIMENSIONS = 3


def main(argv=None) -> int:
    from linkopt.analysis import dense_check, design_thresholds, evaluate_design
    from linkopt.bench import example_config
    from linkopt.io import load_mechanism, resolve_config

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("names", nargs="*", default=EXAMPLES)
    ap.add_argument("--dense", type=int, default=30, help="cells per end-effector variable (default 30)")
    ap.add_argument("--dense-3d", type=int, default=15,
                    help="cells per variable for three end-effector variables (default 15: 3375 cells)")
    args = ap.parse_args(argv)
    ok_all = True
    rows = []
    for name in args.names:
        cfg_path = example_config(ROOT / "configs", name)
        for kind, path in (("initial", ROOT / "mechanisms" / f"{name}.yaml"),
                           ("optimized", ROOT / "mechanisms" / "optimized" / f"{name}.yaml")):
            if not path.exists():
                rows.append((name, kind, "missing", "", ""))
                ok_all = False
                continue
            mech = load_mechanism(path)
            wide = len(mech.end_effector) > MAX_DENSE_DIMENSIONS
            cfg = resolve_config(mech, None if wide else cfg_path)
            t0 = time.perf_counter()
            th = design_thresholds(mech, cfg)
            ev = evaluate_design(mech, cfg, thresholds=th)
            n = args.dense if len(mech.end_effector) < 3 else args.dense_3d
            dense = dense_check(mech, th.alpha_minus, n) if kind == "optimized" and not wide else None
            passes = ev.passes and (dense is None or dense.passes)
            expected = passes if kind == "optimized" else not ev.passes
            ok_all &= expected
            detail = f"f_design {ev.f_design:.3g}, {int(ev.reached.sum())}/{len(ev.reached)} reached, " \
                     f"{int(ev.singular.sum())} singular"
            if dense is not None:
                detail += (f"; dense {dense.cells} cells: {dense.unreachable} unreachable, {dense.over_alpha} over α−, "
                           f"{dense.two_way_failures} two-way failures, max f_sing {dense.max_f_sing:.4g} "
                           f"(α− {th.alpha_minus:.4g})")
            rows.append((name, kind, "pass" if passes else "FAIL", "as expected" if expected else "UNEXPECTED",
                         f"{detail}; {time.perf_counter() - t0:.1f} s"))
            print(" | ".join(rows[-1]), flush=True)
    print("all as expected" if ok_all else "SOME EXPECTATIONS FAILED")
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main())
