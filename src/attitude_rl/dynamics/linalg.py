"""Small dense algebra with one fixed order of operations, for the closed loop (flight software and the
plant's set-up): no BLAS or LAPACK, whose kernels (and so the last bits of a sum) depend on the CPU they run
on. Every result here is a fixed sequence of IEEE additions and multiplications (numpy element-wise ufuncs,
which are exact whatever their SIMD width), so a run gives the same bytes on every x86-64 machine."""

from __future__ import annotations

import numpy as np


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A @ x`` for ``A`` (..., m, k) and ``x`` (..., k): columns added in order."""
    A = np.asarray(A, float)
    x = np.asarray(x, float)
    y = A[..., :, 0] * x[..., None, 0]
    for j in range(1, A.shape[-1]):
        y = y + A[..., :, j] * x[..., None, j]
    return y


def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for 2-D ``A`` (m, k) and ``B`` (k, n): terms added in order of ``k``."""
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    y = A[:, 0:1] * B[0:1, :]
    for j in range(1, A.shape[1]):
        y = y + A[:, j:j + 1] * B[j:j + 1, :]
    return y


def inv3(M: np.ndarray) -> np.ndarray:
    """Inverse of a 3x3 matrix by its adjugate (raises ``np.linalg.LinAlgError`` when singular)."""
    m = np.asarray(M, float)
    c = np.array([[m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1], m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2],
                   m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]],
                  [m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2], m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0],
                   m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]],
                  [m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0], m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1],
                   m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]]])
    det = m[0, 0] * c[0, 0] + m[0, 1] * c[1, 0] + m[0, 2] * c[2, 0]
    scale = np.abs(m).max()
    if not np.isfinite(det) or abs(det) <= 1e-12 * scale**3:
        raise np.linalg.LinAlgError("singular 3x3 matrix")
    return c / det


def norm(x: np.ndarray) -> float:
    """Euclidean norm of a vector, terms added in order."""
    x = np.asarray(x, float)
    s = 0.0
    for v in x.ravel():
        s += float(v) * float(v)
    return float(np.sqrt(s))
