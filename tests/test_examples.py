"""The paper's five examples (issue 6): each initial design in mechanisms/ fails `check` for
the reason its description gives; each optimized design in mechanisms/optimized/ passes
`check`, and the fast ones pass `check --dense` here (scripts/verify_examples.py runs the
dense check of all five)."""

from pathlib import Path

import pytest

from linkopt.analysis import dense_check, design_thresholds, evaluate_design
from linkopt.bench import example_config
from linkopt.io import check_report, load_mechanism, resolve_config
from linkopt.model import SINGULARITY_WORD

ROOT = Path(__file__).parent.parent
#: what each initial design's description says is wrong: kinds of singularity, and unreachable targets
EXPECTED = {
    "five_bar": {"forward", "unreachable"},
    "finger": {"forward"},
    "neck_2dof": {"forward"},
    "jansen_2motor": {"forward", "backward"},
    "neck_3dof": {"forward", "backward", "unreachable"},
}
FAST = ("five_bar", "neck_2dof", "finger")
DENSE = 20


def _config(name, mech):
    return resolve_config(mech, example_config(ROOT / "configs", name))


def _evaluate(path, name):
    mech = load_mechanism(path)
    cfg = _config(name, mech)
    th = design_thresholds(mech, cfg)
    return mech, th, evaluate_design(mech, cfg, thresholds=th)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_initial_design_fails_for_the_stated_reason(name):
    mech, th, ev = _evaluate(ROOT / "mechanisms" / f"{name}.yaml", name)
    assert not ev.passes
    found = {SINGULARITY_WORD[a.measure.kind] for a in ev.adversarial if a.f_sing_culled > 0}
    if not ev.reached.all():
        found.add("unreachable")
    assert EXPECTED[name] <= found, f"{name}: expected {EXPECTED[name]}, check found {found}"
    verdict = " ".join(check_report(mech, ev)["verdict"])
    for kind in EXPECTED[name] - {"unreachable"}:
        assert f"{kind} singularity" in verdict
    if "unreachable" in EXPECTED[name]:
        assert "out of reach" in verdict


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_optimized_design_passes_check(name):
    path = ROOT / "mechanisms" / "optimized" / f"{name}.yaml"
    assert path.exists(), f"{path} is not shipped"
    mech, th, ev = _evaluate(path, name)
    initial = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    # judged by the initial design's yardstick, which the optimized file carries
    assert th.alpha_minus == pytest.approx(design_thresholds(initial, _config(name, initial)).alpha_minus)
    assert ev.passes, check_report(mech, ev)["verdict"]
    # only design parameters moved, within their bounds
    assert [d.name for d in mech.design] == [d.name for d in initial.design]
    lo_, hi = initial.parameter_bounds.T
    assert all(lo_ <= mech.parameter_values) and all(mech.parameter_values <= hi)


@pytest.mark.parametrize("name", FAST)
def test_fast_optimized_designs_pass_the_dense_check(name):
    mech, th, _ = _evaluate(ROOT / "mechanisms" / "optimized" / f"{name}.yaml", name)
    dn = dense_check(mech, th.alpha_minus, DENSE)
    assert dn.passes and dn.unreachable == 0 and dn.over_alpha == 0 and dn.two_way_failures == 0
    assert dn.cells == DENSE ** len(mech.end_effector) and dn.max_f_sing < th.alpha_minus
