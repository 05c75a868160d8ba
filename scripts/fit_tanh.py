"""Fit the rational tanh of the compiled forward pass (``attitude_rl.policy.compiled.tanh_rational``).

    python scripts/fit_tanh.py

``tanh(x) ~ x P(x^2) / Q(x^2)`` with ``P(0) = Q(0) = 1`` (degree 6 each in ``x^2``) on ``[0, 12]``, by iterated
linearised least squares (``t Q = x P``, reweighted by ``1 / Q``: Loeb's method). Prints the coefficients and the
largest error against numpy's tanh over ``[-30, 30]`` with the clamp at 12. The coefficients in the package are
one run of this script, frozen: a refit on another machine may differ in the last bits (LAPACK), which is why they
are constants and not computed at import.
"""

from __future__ import annotations

import numpy as np

CLAMP = 12.0
DEGREE = 6


def fit(clamp: float = CLAMP, degree: int = DEGREE, iterations: int = 60) -> tuple[np.ndarray, np.ndarray]:
    x = np.linspace(1e-6, clamp, 200_001)
    t, u, w = np.tanh(x), x * x, np.ones_like(x)
    for _ in range(iterations):
        a = np.concatenate([np.stack([x * u**k for k in range(1, degree + 1)], 1),
                            np.stack([-t * u**k for k in range(1, degree + 1)], 1)], 1) * w[:, None]
        scale = np.abs(a).max(0)
        sol = np.linalg.lstsq(a / scale, (t - x) * w, rcond=None)[0] / scale
        p, q = np.r_[1.0, sol[:degree]], np.r_[1.0, sol[degree:]]
        w = 1.0 / np.abs(np.polyval(q[::-1], u))
    return p, q


def rational(x: np.ndarray, p: np.ndarray, q: np.ndarray, clamp: float = CLAMP) -> np.ndarray:
    a = np.clip(x, -clamp, clamp)
    return a * np.polyval(p[::-1], a * a) / np.polyval(q[::-1], a * a)


def main() -> None:
    p, q = fit()
    x = np.linspace(-30, 30, 4_000_001)
    print("TANH_P =", tuple(p.tolist()))
    print("TANH_Q =", tuple(q.tolist()))
    print("max |error| on [-30, 30]:", float(np.abs(rational(x, p, q) - np.tanh(x)).max()))


if __name__ == "__main__":
    main()
