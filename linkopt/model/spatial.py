"""Spatial math: unit quaternions, rotations and the exponential map.

Conventions
-----------
* A quaternion is ``q = [w, x, y, z]`` (scalar first), kept unit.
* A body pose is (x, R): a point whose rest-world coordinates are ``r`` sits at
  ``x + R r``. At rest x = 0 and R = I (the file format's convention).
* Perturbations live in the tangent space, 6 numbers per body: ``(dx, dθ)``
  with the *world-frame* (left) rotation update

      R ← exp([dθ]×) R,        q ← q(dθ) ⊗ q,                          (S1)

  so that a body point moves by ``d(x + R r) = dx + dθ × (R r)``.
* ``Rot(a, θ)`` is the rotation by θ about the unit axis a (right-hand rule).
* A body's orientation as end-effector variables (`BODY_ROTATIONS`): Z-Y-X Tait–Bryan
  angles about the world axes, R = Rz(yaw) Ry(pitch) Rx(roll), read off R's entries

      yaw   = atan2(R_10, R_00)
      pitch = atan2(−R_20, √(R_00² + R_10²))                             (S2)
      roll  = atan2(R_21, R_22)

  with R_ij = e_i · (R e_j); `body_rotation_reading` gives them as the dot products
  ``(vy, wy, vx, wx, x2, sign)`` of a joint angle reading between the ground and the body.

Shapes: single vectors are ``(3,)``; batched arrays carry leading axes
``(..., 3)``, ``(..., 4)``, ``(..., 3, 3)``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "quat_to_matrix",
    "matrix_to_quat",
    "quat_multiply",
    "quat_exp",
    "rotate_quat",
    "axis_angle_matrix",
    "skew",
    "perpendicular_basis",
    "BODY_ROTATIONS",
    "body_rotation_reading",
]

#: the names of a body's rotation variables, in the order of `EndEffectorVar.angle` (S2)
BODY_ROTATIONS = ("roll", "pitch", "yaw")


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)``."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - 2 * (yy + zz)
    out[..., 0, 1] = 2 * (xy - wz)
    out[..., 0, 2] = 2 * (xz + wy)
    out[..., 1, 0] = 2 * (xy + wz)
    out[..., 1, 1] = 1 - 2 * (xx + zz)
    out[..., 1, 2] = 2 * (yz - wx)
    out[..., 2, 0] = 2 * (xz - wy)
    out[..., 2, 1] = 2 * (yz + wx)
    out[..., 2, 2] = 1 - 2 * (xx + yy)
    return out


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w ≥ 0) of one rotation matrix ``(3, 3)`` (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 1e-300))
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


# Hamilton product as a bilinear map: (p ⊗ q)_i = Σ_jk _HAMILTON[4j + k, i] p_j q_k
_HAMILTON = np.zeros((16, 4))
for (_j, _k, _i, _s) in [
    (0, 0, 0, 1), (1, 1, 0, -1), (2, 2, 0, -1), (3, 3, 0, -1),
    (0, 1, 1, 1), (1, 0, 1, 1), (2, 3, 1, 1), (3, 2, 1, -1),
    (0, 2, 2, 1), (1, 3, 2, -1), (2, 0, 2, 1), (3, 1, 2, 1),
    (0, 3, 3, 1), (1, 2, 3, 1), (2, 1, 3, -1), (3, 0, 3, 1),
]:
    _HAMILTON[4 * _j + _k, _i] = _s


def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p ⊗ q`` of quaternion arrays ``(..., 4)``."""
    p, q = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(q, dtype=float))
    shape = p.shape
    pq = (p[..., :, None] * q[..., None, :]).reshape(shape[:-1] + (16,))
    return pq @ _HAMILTON


def quat_exp(v: np.ndarray) -> np.ndarray:
    """Quaternion of the rotation vector ``v (..., 3)``: ``[cos(|v|/2), sin(|v|/2) v/|v|]``."""
    v = np.asarray(v, dtype=float)
    angle = np.sqrt(np.sum(v * v, axis=-1))
    half = 0.5 * angle
    # sin(h)/angle → 1/2 as angle → 0; the series keeps full precision there.
    small = angle < 1e-8
    safe = np.where(small, 1.0, angle)
    k = np.where(small, 0.5 - angle * angle / 48.0, np.sin(half) / safe)
    out = np.empty(v.shape[:-1] + (4,))
    out[..., 0] = np.cos(half)
    out[..., 1:] = v * k[..., None]
    return out


def rotate_quat(q: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """Left (world-frame) update (S1): ``normalize(exp(dθ) ⊗ q)`` for ``q (..., 4)``, ``dθ (..., 3)``."""
    q, dtheta = np.asarray(q, dtype=float), np.asarray(dtheta, dtype=float)
    if q.ndim != 2:
        shape = np.broadcast_shapes(q.shape[:-1], dtheta.shape[:-1])
        q2 = np.broadcast_to(q, shape + (4,)).reshape(-1, 4)
        d2 = np.broadcast_to(dtheta, shape + (3,)).reshape(-1, 3)
        return rotate_quat(q2, d2).reshape(shape + (4,))
    th2 = np.einsum("ij,ij->i", dtheta, dtheta)
    th = np.sqrt(th2)
    small = th < 1e-6
    k = np.where(small, 0.5 - th2 / 48.0, np.sin(0.5 * th) / np.where(small, 1.0, th))
    p = np.concatenate([np.cos(0.5 * th)[:, None], k[:, None] * dtheta], axis=1)
    out = (p[:, :, None] * q[:, None, :]).reshape(-1, 16) @ _HAMILTON
    return out / np.sqrt(np.einsum("ij,ij->i", out, out))[:, None]


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """``Rot(a, θ) = I + sin θ [a]× + (1 − cos θ) [a]×²`` for a unit axis ``a (3,)``."""
    K = skew(np.asarray(axis, dtype=float))
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``[v]× (..., 3, 3)`` with ``[v]× w = v × w``."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def perpendicular_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``u, w`` with ``(u, w, axis)`` a right-handed orthonormal frame."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = np.cross(helper, a)
    u /= np.linalg.norm(u)
    w = np.cross(a, u)
    return u, w


def body_rotation_reading(rotation: int):
    """Angle ``rotation`` (0 roll, 1 pitch, 2 yaw; `BODY_ROTATIONS`) of a body's rotation R as
    ``(vy, wy, vx, wx, x2, sign)``: ``sign · atan2(vy·(R wy), X)``, ``X = vx·(R wx)`` or
    ``√(X² + (x2[0]·(R x2[1]))²)`` (S2)."""
    ex, ey, ez = np.eye(3)
    if rotation == 0:
        return ez, ey, ez, ez, None, 1.0
    if rotation == 1:
        return -ez, ex, ex, ex, (ey, ex), 1.0
    if rotation == 2:
        return ey, ex, ex, ex, None, 1.0
    raise ValueError(f"no body rotation {rotation}; expected 0 (roll), 1 (pitch) or 2 (yaw)")
