"""Modified Rodrigues Parameters (MRP) algebra, following Schaub & Junkins and Basilisk's ``RigidBodyKinematics``.

Conventions (Basilisk's): ``sigma_BN`` describes the body frame B relative to N; ``dcm_BN`` maps N-frame
components to B-frame components (``v_B = dcm_BN @ v_N``); quaternions are scalar first ``(q0, q1, q2, q3)``.
The short set has ``|sigma| <= 1`` (principal angle <= 180 deg); the shadow set ``-sigma / |sigma|^2`` describes
the same attitude. All functions are compiled with numba and also callable from Python on 3-vectors.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _dot3(a: np.ndarray, b: np.ndarray) -> float:
    """3-vector dot product (numba's np.dot would need scipy's BLAS)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def tilde(v: np.ndarray) -> np.ndarray:
    """Skew-symmetric cross-product matrix ``[v~]`` with ``[v~] @ w == cross(v, w)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@njit(cache=True)
def mrp_shadow(sigma: np.ndarray) -> np.ndarray:
    """The shadow set ``-sigma / |sigma|^2`` (same attitude)."""
    return -sigma / _dot3(sigma, sigma)


@njit(cache=True)
def mrp_short(sigma: np.ndarray) -> np.ndarray:
    """The set with ``|sigma| <= 1`` (switches to the shadow set when ``|sigma| > 1``, as Basilisk does)."""
    s2 = _dot3(sigma, sigma)
    if s2 > 1.0:
        return -sigma / s2
    return sigma.copy()


@njit(cache=True)
def mrp_to_dcm(sigma: np.ndarray) -> np.ndarray:
    """``dcm_BN`` of ``sigma_BN``: ``I + (8 [s~]^2 - 4 (1 - s^2) [s~]) / (1 + s^2)^2``."""
    s1, s2_, s3 = sigma[0], sigma[1], sigma[2]
    s2 = s1 * s1 + s2_ * s2_ + s3 * s3
    st = tilde(sigma)
    st2 = np.empty((3, 3))  # [s~]^2 = s s^T - s^2 I (explicit: numba's @ would need scipy's BLAS)
    for a in range(3):
        for b in range(3):
            st2[a, b] = sigma[a] * sigma[b] - (s2 if a == b else 0.0)
    return np.eye(3) + (8.0 * st2 - 4.0 * (1.0 - s2) * st) / (1.0 + s2) ** 2


@njit(cache=True)
def quat_to_mrp(q: np.ndarray) -> np.ndarray:
    """MRP (short set) of a unit quaternion ``q = (q0, q1, q2, q3)``."""
    if q[0] < 0.0:
        q = -q
    return q[1:] / (1.0 + q[0])


@njit(cache=True)
def mrp_to_quat(sigma: np.ndarray) -> np.ndarray:
    """Unit quaternion (scalar first) of an MRP set."""
    s2 = _dot3(sigma, sigma)
    q = np.empty(4)
    q[0] = (1.0 - s2) / (1.0 + s2)
    q[1:] = 2.0 * sigma / (1.0 + s2)
    return q


@njit(cache=True)
def dcm_to_quat(C: np.ndarray) -> np.ndarray:
    """Unit quaternion (scalar first, q0 >= 0) of a DCM, by Sheppard's method."""
    tr = C[0, 0] + C[1, 1] + C[2, 2]
    b2 = np.array([(1.0 + tr) / 4.0, (1.0 + 2 * C[0, 0] - tr) / 4.0,
                   (1.0 + 2 * C[1, 1] - tr) / 4.0, (1.0 + 2 * C[2, 2] - tr) / 4.0])
    i = np.argmax(b2)
    q = np.empty(4)
    if i == 0:
        q[0] = np.sqrt(b2[0])
        q[1] = (C[1, 2] - C[2, 1]) / 4.0 / q[0]
        q[2] = (C[2, 0] - C[0, 2]) / 4.0 / q[0]
        q[3] = (C[0, 1] - C[1, 0]) / 4.0 / q[0]
    elif i == 1:
        q[1] = np.sqrt(b2[1])
        q[0] = (C[1, 2] - C[2, 1]) / 4.0 / q[1]
        q[2] = (C[0, 1] + C[1, 0]) / 4.0 / q[1]
        q[3] = (C[2, 0] + C[0, 2]) / 4.0 / q[1]
    elif i == 2:
        q[2] = np.sqrt(b2[2])
        q[0] = (C[2, 0] - C[0, 2]) / 4.0 / q[2]
        q[1] = (C[0, 1] + C[1, 0]) / 4.0 / q[2]
        q[3] = (C[1, 2] + C[2, 1]) / 4.0 / q[2]
    else:
        q[3] = np.sqrt(b2[3])
        q[0] = (C[0, 1] - C[1, 0]) / 4.0 / q[3]
        q[1] = (C[2, 0] + C[0, 2]) / 4.0 / q[3]
        q[2] = (C[1, 2] + C[2, 1]) / 4.0 / q[3]
    if q[0] < 0.0:
        q = -q
    return q


@njit(cache=True)
def dcm_to_mrp(C: np.ndarray) -> np.ndarray:
    """MRP (short set) of a DCM."""
    return quat_to_mrp(dcm_to_quat(C))


@njit(cache=True)
def mrp_add(sigma_BN: np.ndarray, sigma_FB: np.ndarray) -> np.ndarray:
    """``sigma_FN`` of the composite rotation ``[FN] = [FB][BN]`` (short set)."""
    s1, s2 = sigma_BN, sigma_FB
    n1, n2 = _dot3(s1, s1), _dot3(s2, s2)
    den = 1.0 + n1 * n2 - 2.0 * _dot3(s1, s2)
    if abs(den) < 1e-5:  # near the 360 deg singularity of this set: use the shadow of the first
        s1 = mrp_shadow(s1)
        n1 = _dot3(s1, s1)
        den = 1.0 + n1 * n2 - 2.0 * _dot3(s1, s2)
    out = ((1.0 - n1) * s2 + (1.0 - n2) * s1 - 2.0 * np.cross(s2, s1)) / den
    return mrp_short(out)


@njit(cache=True)
def mrp_sub_rows(s1, s2, out):
    """``out[k] = sigma_BR`` of rows ``s1[k]`` (BN) and ``s2[k]`` (RN), short set."""
    for k in range(s1.shape[0]):
        a0, a1, a2 = s1[k, 0], s1[k, 1], s1[k, 2]
        b0, b1, b2 = s2[k, 0], s2[k, 1], s2[k, 2]
        n1 = a0 * a0 + a1 * a1 + a2 * a2
        n2 = b0 * b0 + b1 * b1 + b2 * b2
        den = 1.0 + n1 * n2 + 2.0 * (a0 * b0 + a1 * b1 + a2 * b2)
        if abs(den) < 1e-5:  # near 360 deg: use the shadow set of the first
            a0, a1, a2 = -a0 / n1, -a1 / n1, -a2 / n1
            n1 = a0 * a0 + a1 * a1 + a2 * a2
            den = 1.0 + n1 * n2 + 2.0 * (a0 * b0 + a1 * b1 + a2 * b2)
        o0 = ((1.0 - n2) * a0 - (1.0 - n1) * b0 + 2.0 * (a1 * b2 - a2 * b1)) / den
        o1 = ((1.0 - n2) * a1 - (1.0 - n1) * b1 + 2.0 * (a2 * b0 - a0 * b2)) / den
        o2 = ((1.0 - n2) * a2 - (1.0 - n1) * b2 + 2.0 * (a0 * b1 - a1 * b0)) / den
        oo = o0 * o0 + o1 * o1 + o2 * o2
        f = -1.0 / oo if oo > 1.0 else 1.0
        out[k, 0], out[k, 1], out[k, 2] = f * o0, f * o1, f * o2


@njit(cache=True)
def mrp_sub(sigma_BN: np.ndarray, sigma_RN: np.ndarray) -> np.ndarray:
    """Relative attitude ``sigma_BR`` with ``[BR] = [BN][RN]^T`` (short set), as Basilisk's ``subMRP``."""
    out = np.empty((1, 3))
    mrp_sub_rows(np.ascontiguousarray(sigma_BN).reshape(1, 3), np.ascontiguousarray(sigma_RN).reshape(1, 3), out)
    return out[0]


@njit(cache=True)
def principal_angle(sigma: np.ndarray) -> float:
    """Principal rotation angle in radians, in [0, pi]: ``4 atan(|sigma|)`` of the short set."""
    n = np.sqrt(_dot3(sigma, sigma))
    if n > 1.0:
        n = 1.0 / n
    return 4.0 * np.arctan(n)


@njit(cache=True)
def mrp_from_axis_angle(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """MRP of a rotation by ``angle_rad`` about the unit ``axis``: ``tan(angle / 4) * axis``."""
    return np.tan(angle_rad / 4.0) * axis / np.sqrt(_dot3(axis, axis))


@njit(cache=True)
def mrp_rate(sigma: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """MRP kinematics ``sigma_dot = 1/4 [(1 - s^2) I + 2 [s~] + 2 s s^T] omega``."""
    s2 = _dot3(sigma, sigma)
    return 0.25 * ((1.0 - s2) * omega + 2.0 * np.cross(sigma, omega) + 2.0 * _dot3(sigma, omega) * sigma)


def error_angle_deg(sigma_BR: np.ndarray) -> np.ndarray:
    """Principal angle ``4 atan |sigma|`` in degrees of short-set MRPs, shape (...). Compiled (the C library's
    ``atan``): numpy's own vectorised ``arctan`` differs in the last bit between CPUs."""
    s = np.asarray(sigma_BR, float)
    flat = np.ascontiguousarray(s.reshape(-1, 3))
    out = np.empty(flat.shape[0])
    _angle_rows(flat, out)
    return out.reshape(s.shape[:-1])


@njit(cache=True)
def _angle_rows(s, out):
    for i in range(s.shape[0]):
        out[i] = np.degrees(4.0 * np.arctan(np.sqrt(s[i, 0] * s[i, 0] + s[i, 1] * s[i, 1] + s[i, 2] * s[i, 2])))
