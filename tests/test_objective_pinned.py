"""Today's results, pinned: f_design and its parts, the verdict, a short optimization's history and a
certificate, against values computed before the objective became a sum of registered terms (issue 21).

The literals below were computed on main at commit 2d621ff (before issue 21) by evaluating the same
calls; the registered terms must give them bit for bit (floats compared with ==)."""

from __future__ import annotations

import pytest

from linkopt.analysis import certify, design_thresholds, evaluate_design, partial_gradient
from linkopt.io import check_document, examples_dir, load_mechanism, resolve_config, robustness_report
from linkopt.optimize import optimize_design
from linkopt.optimize.robust import design_problem
from linkopt.usecases import check_design

M = examples_dir("mechanisms")

PINNED = {'five_bar.yaml': {'f_design': 19.64667252174284,
                   'reachability': 0.0038745764499571725,
                   'singularity': 19.642797945292884,
                   'passes': False,
                   'verdict': ['2 of 9 targets singularity-limited (reachable only with f_sing above α− 31.1: 172.2 '
                               'to 172.8 at the target): (x=-30, y=50), (x=30, y=50)',
                               '4 of 9 targets out of reach: stopped by the workspace boundary (a backward '
                               'singularity: σ_min BK → 0) at (x=-30, y=110), (x=0, y=110), (x=30, y=110); stopped '
                               'by a forward singularity (the FK folds: σ_min FK → 0; the target lies beyond it on '
                               'this assembly branch) at (x=0, y=50)',
                               '6 adversarial samples within α− of a forward singularity (σ_min FK small), the '
                               'nearest at (x=-23.94, y=59.3) (f_sing 38.61 > α− 31.1; σ_min FK 0.0304, σ_min BK '
                               '0.174); singular at (x=-21.22, y=53.35) (σ_min FK 1.7e-10)',
                               '3 adversarial samples within α− of a backward singularity (σ_min BK small), the '
                               'nearest at (x=21.96, y=98.19) (f_sing 37.75 > α− 31.1; σ_min FK 0.172, σ_min BK '
                               '0.0313); singular at (x=20.76, y=99.48) (σ_min BK 3.6e-09)'],
                   'edge': -0.2415556269988373,
                   'ok': False,
                   'gradient': [16.73999550632407, 144.59056339187282, -102.83178731641678],
                   'ik_f_bk': [0.0022096966924347824,
                               1.2357280850483874e-24,
                               0.00946060316736886,
                               0.0001389442374940685,
                               1.8194171302959284e-25,
                               0.011672480313939998,
                               0.0022590318978336884,
                               1.7291322205012517e-24,
                               0.009130431740543154],
                   'adv_culled': [23.860854956950277,
                                  18.707248823303612,
                                  18.760696688524078,
                                  18.10391627664095,
                                  18.790635247074633,
                                  18.876350936126485,
                                  22.185370381750754,
                                  18.70436323149819,
                                  18.795744965766986]},
 'neck_2dof.yaml': {'f_design': 15.149703887371304,
                    'reachability': 0.0018350951826242386,
                    'singularity': 15.14786879218868,
                    'passes': False,
                    'verdict': ['2 of 9 targets singularity-limited (reachable only with f_sing above α− 42.6: 91.48 '
                                'to 91.48 at the target): (pitch=45, roll=-20), (pitch=45, roll=20)',
                                '6 adversarial samples within α− of a forward singularity (σ_min FK small), the '
                                'nearest at (pitch=41.21, roll=-17.35) (f_sing 51.66 > α− 42.6; σ_min FK 0.0244, '
                                'σ_min BK 0.094); σ_min FK smallest at (pitch=45, roll=-20) (σ_min FK 0.012)'],
                    'edge': -0.21254399643597557,
                    'ok': False,
                    'gradient': [-3.567602449580268,
                                 -73.3133546804366,
                                 5.807746679143369,
                                 38.93348565373531,
                                 128.42959561157164,
                                 -86.54220555265111],
                    'ik_f_bk': [6.895929003790278e-20,
                                6.136476357208693e-15,
                                6.895952032992384e-20,
                                1.336695846268782e-25,
                                3.1057060473908255e-23,
                                1.3358296022223111e-25,
                                0.008257928321799047,
                                5.1586702713375273e-20,
                                0.008257928321812961],
                    'adv_culled': [0.0,
                                   0.0,
                                   0.0,
                                   22.018488684396562,
                                   21.2743877197477,
                                   22.018488669601364,
                                   25.43270526036724,
                                   20.15404353420323,
                                   25.43270526138202]},
 'optimized/five_bar.yaml': {'f_design': 8.11155368303189e-16,
                             'reachability': 8.11155368303189e-16,
                             'singularity': 0.0,
                             'passes': True,
                             'verdict': [],
                             'edge': 0.268750520979049,
                             'ok': True,
                             'gradient': [-4.211680454753868e-12, -3.9587032987866514e-10, 2.3915744314719657e-10],
                             'ik_f_bk': [3.650214962279931e-15,
                                         3.278192956135335e-25,
                                         1.1801667682886775e-21,
                                         4.009534705585123e-21,
                                         2.7053958628944554e-25,
                                         5.31811831109209e-26,
                                         3.650176981374513e-15,
                                         5.48836720101738e-25,
                                         1.1801724070216501e-21],
                             'adv_culled': [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]},
 'optimize': {'history': [{'iteration': 1,
                           'best_objective': 113.38753100911748,
                           'best_f_design': 113.37748599038648,
                           'best_reachability': 0.0028477620156798153,
                           'best_singularity': 113.3746382283708,
                           'best_passes': False,
                           'best_unreached': 5,
                           'evaluations': 4,
                           'rejected_early': 0,
                           'gradient_steps': 2,
                           'p_half_base': 33.714859261870885,
                           'p_elbow_y': 65.01232382720436,
                           'p_tip_y': 108.25511154555444},
                          {'iteration': 2,
                           'best_objective': 96.41077967673748,
                           'best_f_design': 96.39220992220038,
                           'best_reachability': 0.0028637545937595828,
                           'best_singularity': 96.38934616760662,
                           'best_passes': False,
                           'best_unreached': 3,
                           'evaluations': 8,
                           'rejected_early': 0,
                           'gradient_steps': 2,
                           'p_half_base': 31.382544291285008,
                           'p_elbow_y': 66.52062505812656,
                           'p_tip_y': 111.36640910807075},
                          {'iteration': 3,
                           'best_objective': 10.241242777187928,
                           'best_f_design': 10.225095928062373,
                           'best_reachability': 0.00020753137346476733,
                           'best_singularity': 10.22488839668891,
                           'best_passes': False,
                           'best_unreached': 1,
                           'evaluations': 12,
                           'rejected_early': 0,
                           'gradient_steps': 2,
                           'p_half_base': 33.334756941327875,
                           'p_elbow_y': 58.91236139705012,
                           'p_tip_y': 114.6948828303392}],
              'x': [33.334756941327875, 58.91236139705012, 114.6948828303392],
              'objective': 10.241242777187928,
              'f_design': 10.225095928062373,
              'status': 1,
              'initial': {'objective': 19.64667252174284,
                          'f_design': 19.64667252174284,
                          'reachability': 0.0038745764499571725,
                          'singularity': 19.642797945292884,
                          'passes': False,
                          'unreached': 6,
                          'singular': ['fk', 'bk'],
                          'edge': -0.2415556269988373,
                          'targets': 9,
                          'alpha_minus': 31.10014271511009,
                          'reference_length': 0.1077032961426901}},
 'certificate': {'passed': 6,
                 'trials': 6,
                 'margin': 0.001,
                 'levels': [[0.00025, True], [0.0005, True], [0.001, True]],
                 'verdicts': [[0, True, 1.2165627998861765e-15, []],
                              [1, True, 1.2859644042302134e-15, []],
                              [2, True, 1.1943333296189577e-15, []],
                              [3, True, 9.879209281044132e-17, []],
                              [4, True, 8.301218126028967e-16, []],
                              [5, True, 3.168088960217306e-16, []]]},
 'robust': {'objective': 0.7253829681598353, 'passes': True, 'message': 'all 2 copies pass; margin h 0.7254'},
 'certificate_failing': {'position': 0.008,
                         'passed': 2,
                         'verdicts': [[0,
                                       False,
                                       6.830811170193625,
                                       [['unreached', 5], ['unreached', 8], ['singular', 'fk']]],
                                      [1, False, 1.2484952265437035, [['unreached', 8], ['singular', 'bk']]],
                                      [2, True, 6.180226136193419e-17, []],
                                      [3, True, 3.665427436838359e-17, []]],
                         'reasons': [{'reason': 'unreached',
                                      'target': {'x': 30.0, 'y': 110.0},
                                      'text': 'target (x=30, y=110) out of reach',
                                      'copies': 2},
                                     {'reason': 'singular',
                                      'kind': 'backward',
                                      'text': 'within α− of a backward singularity',
                                      'copies': 1},
                                     {'reason': 'singular',
                                      'kind': 'forward',
                                      'text': 'within α− of a forward singularity',
                                      'copies': 1},
                                     {'reason': 'unreached',
                                      'target': {'x': 0.0, 'y': 50.0},
                                      'text': 'target (x=0, y=50) out of reach',
                                      'copies': 1}],
                         'worst': [{'copy': 0,
                                    'f_design': 6.830811170193625,
                                    'reasons': ['target (x=0, y=50) out of reach',
                                                'target (x=30, y=110) out of reach',
                                                'within α− of a forward singularity']},
                                   {'copy': 1,
                                    'f_design': 1.2484952265437035,
                                    'reasons': ['target (x=30, y=110) out of reach',
                                                'within α− of a backward singularity']}],
                         'summary': '2 of 4 copies pass at ±8 mm (50.0 %, 95 % interval 15.0–85.0 %; required 95 %)'}}


@pytest.mark.parametrize("name", ["five_bar.yaml", "neck_2dof.yaml", "optimized/five_bar.yaml"])
def test_f_design_its_parts_gradient_and_verdict_are_unchanged(name):
    want = PINNED[name]
    mech = load_mechanism(M / name)
    cfg = resolve_config(mech, None)
    ev = evaluate_design(mech, cfg)
    assert ev.f_design == want["f_design"]
    assert ev.parts == {"reachability": want["reachability"], "singularity": want["singularity"]}
    assert ev.passes == want["passes"]
    assert [float(s.f_bk) for s in ev.ik] == want["ik_f_bk"]
    assert [float(s.f_sing_culled) for s in ev.adversarial] == want["adv_culled"]
    assert [float(x) for x in partial_gradient(mech, ev)] == want["gradient"]
    rep = check_document(check_design(mech, cfg))
    assert rep["verdict"] == want["verdict"]
    assert rep["ok"] == want["ok"] and rep["edge"] == want["edge"]
    assert rep["f_design"] == want["f_design"] and rep["reachability"] == want["reachability"]


@pytest.mark.slow
def test_a_short_optimization_runs_as_before():
    want = PINNED["optimize"]
    mech = load_mechanism(M / "five_bar.yaml")
    cfg = resolve_config(mech, None, {"optimizer": {"particles": 4, "workers": 1}})
    res = optimize_design(mech, cfg, iterations=3, seed=0, workers=1)
    rows = [{k: v for k, v in row.items() if k not in ("iteration_seconds", "seconds")} for row in res.history]
    assert rows == want["history"]
    assert [float(v) for v in res.x] == want["x"]
    assert (res.objective, res.f_design, res.status) == (want["objective"], want["f_design"], want["status"])
    assert res.initial == want["initial"]


@pytest.mark.slow
def test_the_certificate_and_the_robust_objective_are_unchanged():
    mech = load_mechanism(M / "optimized/five_bar.yaml")
    cfg = resolve_config(mech, None, {"robustness": {"trials": 6, "margin_steps": 2, "copies": 2}})
    cert = certify(mech, cfg)
    want = PINNED["certificate"]
    assert (cert.passed, cert.trials, cert.margin) == (want["passed"], want["trials"], want["margin"])
    assert [[float(d), bool(h)] for d, h in cert.levels] == want["levels"]
    assert [[v.index, v.passes, v.f_design, [list(r) for r in v.reasons]] for v in cert.verdicts] == want["verdicts"]
    r = design_problem(mech, cfg, design_thresholds(mech, cfg)).evaluate(mech.parameter_values)
    # the robust objective's copies start from the nominal's samples since issue 25 (warm, `CopyJudge`): the
    # same samples to the solvers' tolerance, so F agrees to rounding (2e-16 here), not bit for bit
    want = PINNED["robust"]
    assert r.objective == pytest.approx(want["objective"], rel=1e-12)
    assert (r.passes, r.message) == (want["passes"], want["message"])
    want = PINNED["certificate_failing"]
    cert = certify(mech, cfg, position=want["position"], trials=4, margin=False)
    assert cert.passed == want["passed"]
    assert [[v.index, v.passes, v.f_design, [list(r) for r in v.reasons]] for v in cert.verdicts] == want["verdicts"]
    rep = robustness_report(mech, cert, cfg)
    assert {k: rep[k] for k in ("reasons", "worst", "summary")} == {k: want[k] for k in ("reasons", "worst", "summary")}
