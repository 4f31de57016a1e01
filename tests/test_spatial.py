"""Spatial math (linkopt.model.spatial) and the tangent-space retraction (linkopt.kinematics.state)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import linkopt
from linkopt.kinematics import State, difference, rest_state, retract
from linkopt.model.spatial import (
    axis_angle_matrix,
    matrix_to_quat,
    perpendicular_basis,
    quat_exp,
    quat_multiply,
    quat_to_matrix,
    rotate_quat,
    skew,
)

SETTINGS = settings(deadline=None, max_examples=40)

vec3 = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)
quat4 = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).map(np.array)


def unit(v, min_norm=0.1):
    n = float(np.linalg.norm(v))
    assume(n > min_norm)
    return v / n


def is_rotation(R, atol=1e-12):
    return np.allclose(R @ R.T, np.eye(3), atol=atol) and abs(np.linalg.det(R) - 1.0) < atol


# --------------------------------------------------------------------------- quaternion <-> matrix
@SETTINGS
@given(q=quat4)
def test_quat_matrix_round_trip(q):
    q = unit(q)
    R = quat_to_matrix(q)
    assert is_rotation(R)
    q2 = matrix_to_quat(R)
    assert q2[0] >= 0.0
    assert abs(np.linalg.norm(q2) - 1.0) < 1e-14
    # q and −q are the same rotation
    assert min(np.abs(q2 - q).max(), np.abs(q2 + q).max()) < 1e-12
    np.testing.assert_allclose(quat_to_matrix(q2), R, atol=1e-13)


@SETTINGS
@given(axis=vec3, angle=st.floats(-np.pi, np.pi))
def test_matrix_quat_round_trip(axis, angle):
    a = unit(axis)
    R = axis_angle_matrix(a, angle)
    assert is_rotation(R)
    np.testing.assert_allclose(quat_to_matrix(matrix_to_quat(R)), R, atol=1e-12)


@pytest.mark.parametrize(
    "axis",
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, -1], [1, -1, 1], [-1, 2, 3]],
)
@pytest.mark.parametrize("angle", [np.pi, np.pi - 1e-9, 0.999 * np.pi, 2.5, -2.5])
def test_matrix_to_quat_all_shepperd_branches(axis, angle):
    """Rotations by ~180° have trace ≤ 0: every diagonal-pivot branch is taken."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    R = axis_angle_matrix(a, angle)
    q = matrix_to_quat(R)
    np.testing.assert_allclose(quat_to_matrix(q), R, atol=1e-12)
    # the quaternion's vector part is along ±a, with |sin(θ/2)|
    assert abs(abs(q[1:] @ a) - abs(np.sin(angle / 2))) < 1e-12


def test_quat_to_matrix_batched_and_identity():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(4, 5, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    R = quat_to_matrix(q)
    assert R.shape == (4, 5, 3, 3)
    for i in range(4):
        for j in range(5):
            np.testing.assert_allclose(R[i, j], quat_to_matrix(q[i, j]), atol=0)
    np.testing.assert_array_equal(quat_to_matrix(np.array([1.0, 0, 0, 0])), np.eye(3))


@SETTINGS
@given(p=quat4, q=quat4)
def test_quat_multiply_is_matrix_product(p, q):
    p, q = unit(p), unit(q)
    np.testing.assert_allclose(quat_to_matrix(quat_multiply(p, q)), quat_to_matrix(p) @ quat_to_matrix(q), atol=1e-13)


# --------------------------------------------------------------------------- exp map
@SETTINGS
@given(axis=vec3, angle=st.floats(-3.0, 3.0))
def test_quat_exp_is_axis_angle(axis, angle):
    a = unit(axis)
    q = quat_exp(angle * a)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-14
    np.testing.assert_allclose(quat_to_matrix(q), axis_angle_matrix(a, angle), atol=1e-13)
    # one-parameter subgroup: exp(v) ⊗ exp(v) = exp(2v)
    np.testing.assert_allclose(quat_multiply(q, q), quat_exp(2 * angle * a), atol=1e-13)


@SETTINGS
@given(axis=vec3, log_angle=st.floats(-16.0, -4.0))
def test_quat_exp_small_angle_accuracy(axis, log_angle):
    """Tiny rotations keep full relative precision (both sides of the series switch)."""
    a = unit(axis)
    angle = 10.0**log_angle
    q = quat_exp(angle * a)
    # exact: [cos(θ/2), sin(θ/2) a]; sin(θ/2) ≈ θ/2 (1 − θ²/24), computed stably
    half = 0.5 * angle
    want_v = np.sin(half) * a
    np.testing.assert_allclose(q[1:], want_v, rtol=1e-14, atol=1e-16 * half)  # atol: subnormal components
    assert abs(q[0] - np.cos(half)) < 1e-16
    assert abs(np.linalg.norm(q) - 1.0) < 1e-15


def test_quat_exp_zero_and_continuity_at_switch():
    np.testing.assert_array_equal(quat_exp(np.zeros(3)), [1.0, 0.0, 0.0, 0.0])
    assert quat_exp(np.zeros((2, 7, 3))).shape == (2, 7, 4)
    a = np.array([2.0, -1.0, 2.0]) / 3.0
    below, above = quat_exp((1e-8 * (1 - 1e-12)) * a), quat_exp((1e-8 * (1 + 1e-12)) * a)
    np.testing.assert_allclose(below[1:], above[1:], rtol=1e-11)
    np.testing.assert_allclose(below[1:], 0.5e-8 * a, rtol=1e-12)


@SETTINGS
@given(q=st.lists(quat4, min_size=1, max_size=5), d=vec3, scale=st.floats(0.0, 3.0), tiny=st.floats(-12, -5))
def test_rotate_quat_unit_and_left_update(q, d, scale, tiny):
    q = np.array([unit(v) for v in q])  # (n, 4), as state.retract calls it
    n_q = len(q)
    # one ordinary, one tiny (series branch), one zero rotation, cycled over the batch
    choices = [d * scale, d * 10.0**tiny, np.zeros(3)]
    dtheta = np.array([choices[i % 3] for i in range(n_q)])
    q2 = rotate_quat(q, dtheta)
    assert q2.shape == (n_q, 4)
    np.testing.assert_allclose(np.linalg.norm(q2, axis=1), 1.0, atol=1e-15)
    # world-frame (left) update (S1): R ← exp([dθ]×) R, i.e. exp(dθ) ⊗ q
    for i in range(n_q):
        n = np.linalg.norm(dtheta[i])
        E = np.eye(3) if n == 0 else axis_angle_matrix(dtheta[i] / n, n)
        np.testing.assert_allclose(quat_to_matrix(q2[i]), E @ quat_to_matrix(q[i]), atol=1e-13)
        want = quat_multiply(quat_exp(dtheta[i]), q[i])
        np.testing.assert_allclose(q2[i], want / np.linalg.norm(want), atol=1e-15)


def test_rotate_quat_single_quaternion():
    """The module's shape convention: single vectors (4,), (3,) work like batches of one."""
    q = np.array([0.5, 0.5, -0.5, 0.5])
    d = np.array([0.1, -0.2, 0.3])
    want = rotate_quat(q[None], d[None])[0]
    try:
        got = rotate_quat(q, d)
    except Exception as e:  # noqa: BLE001 - report what happened as an assertion
        pytest.fail(f"rotate_quat(q (4,), dθ (3,)) raised {type(e).__name__}: {e}; "
                    "linkopt.model.spatial promises single vectors and (..., 4) batches")
    np.testing.assert_allclose(got, want, atol=1e-15)


def test_rotate_quat_many_steps_stays_unit():
    rng = np.random.default_rng(1)
    q = np.tile([1.0, 0.0, 0.0, 0.0], (8, 1))
    for _ in range(2000):
        q = rotate_quat(q, rng.normal(size=(8, 3)))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)


# --------------------------------------------------------------------------- helpers
@SETTINGS
@given(v=vec3, w=vec3)
def test_skew_is_cross_product(v, w):
    np.testing.assert_allclose(skew(v) @ w, np.cross(v, w), atol=1e-15)
    np.testing.assert_allclose(skew(v), -skew(v).T, atol=0)


@SETTINGS
@given(v=vec3, angle=st.floats(-3.0, 3.0))
def test_axis_angle_matrix_fixes_axis(v, angle):
    a = unit(v)
    R = axis_angle_matrix(a, angle)
    assert is_rotation(R)
    np.testing.assert_allclose(R @ a, a, atol=1e-14)
    assert abs(np.trace(R) - (1 + 2 * np.cos(angle))) < 1e-13
    # right-hand rule: a vector u ⟂ a turns towards a × u
    u, w = perpendicular_basis(a)
    np.testing.assert_allclose(R @ u, np.cos(angle) * u + np.sin(angle) * w, atol=1e-13)


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1], [1, 1, 1], [1e-9, 1, 0]])
def test_perpendicular_basis_fixed_axes(axis):
    _check_basis(np.asarray(axis, float))


@SETTINGS
@given(v=vec3, s=st.floats(1e-3, 1e3))
def test_perpendicular_basis_random_axes(v, s):
    assume(np.linalg.norm(v) > 1e-3)
    _check_basis(v * s)  # need not be unit


def _check_basis(axis):
    a = axis / np.linalg.norm(axis)
    u, w = perpendicular_basis(axis)
    F = np.array([u, w, a])
    np.testing.assert_allclose(F @ F.T, np.eye(3), atol=1e-14)
    assert abs(np.linalg.det(F) - 1.0) < 1e-14  # right-handed
    np.testing.assert_allclose(np.cross(u, w), a, atol=1e-14)


# --------------------------------------------------------------------------- retract / difference
MECH_TEXT = """
linkopt: 1
name: three
units: {length: mm, angle: deg}
bodies: [ground, a, b, c]
ground: ground
joints:
  j0: {type: revolute, bodies: [ground, a], at: [0, 0, 0], axis: [0, 0, 1], motor: {}}
  j1: {type: spherical, bodies: [a, b], at: [50, 0, 0]}
  j2: {type: universal, bodies: [b, c], at: [50, 40, 0], axes: [[1, 0, 0], [0, 1, 0]]}
end_effector:
  x: {point: {body: c, at: [60, 40, 10]}, coordinate: x, range: [-100, 100]}
singularity: {reference_length: 250}
"""


@pytest.fixture(scope="module")
def mech3():
    return linkopt.parse_mechanism(MECH_TEXT, check_rank=False)


def _random_state(rng, n):
    q = rng.normal(size=(n, 4))
    return State(rng.normal(size=(n, 3)) * 0.1, q / np.linalg.norm(q, axis=1, keepdims=True))


def test_reference_length_is_si(mech3):
    assert mech3.reference_length == pytest.approx(0.25)


@settings(deadline=None, max_examples=40)
@given(seed=st.integers(0, 2**31 - 1), dx=st.lists(st.floats(-3, 3), min_size=9, max_size=9),
       dth=st.lists(st.floats(-1, 1), min_size=9, max_size=9), mag=st.floats(0.0, 1.999))
def test_difference_inverts_retract(mech3, seed, dx, dth, mag):
    rng = np.random.default_rng(seed)
    s = _random_state(rng, mech3.n_bodies)
    th = np.array(dth).reshape(3, 3)
    norms = np.linalg.norm(th, axis=1, keepdims=True)
    th = np.where(norms > 1e-12, th / np.where(norms > 1e-12, norms, 1.0) * mag, 0.0)  # |δθ| = mag < 2
    delta = np.concatenate([np.array(dx).reshape(3, 3), th], axis=1).ravel()
    s1 = retract(mech3, s, delta)
    assert np.allclose(np.linalg.norm(s1.quaternions, axis=1), 1.0, atol=1e-15)
    # the position part is homogenized: x moves by L·δx̃
    np.testing.assert_allclose(s1.positions - s.positions, mech3.reference_length * np.array(dx).reshape(3, 3),
                               atol=1e-15)
    np.testing.assert_allclose(difference(mech3, s1, s), delta, atol=1e-12)


@settings(deadline=None, max_examples=40)
@given(seed=st.integers(0, 2**31 - 1))
def test_retract_difference_reaches_target(mech3, seed):
    """retract(s0, difference(s1, s0)) == s1 for arbitrary s0, s1 (rotations up to q ≡ −q)."""
    rng = np.random.default_rng(seed)
    s0, s1 = _random_state(rng, 3), _random_state(rng, 3)
    d = difference(mech3, s1, s0)
    assert np.all(np.linalg.norm(d.reshape(3, 6)[:, 3:], axis=1) <= np.pi + 1e-12)  # shortest rotation
    s2 = retract(mech3, s0, d)
    np.testing.assert_allclose(s2.positions, s1.positions, atol=1e-15)
    np.testing.assert_allclose(s2.rotations(), s1.rotations(), atol=1e-12)


def test_difference_of_equal_states_is_zero(mech3):
    rng = np.random.default_rng(3)
    s = _random_state(rng, 3)
    np.testing.assert_array_equal(difference(mech3, s, s), np.zeros(18))
    # q and −q are the same state
    s_neg = State(s.positions.copy(), -s.quaternions)
    np.testing.assert_allclose(difference(mech3, s_neg, s), 0.0, atol=1e-15)
    assert rest_state(mech3).as_vector().shape == (21,)
