"""Fault accommodation: what a faulty wheel still does, estimated from the FDIR's telemetry, and used.

The detector (:mod:`attitude_rl.control.fdir`) estimates, every control period, the motor torque each wheel
really delivered (``delivered``) and the torque it should have delivered for its command (``expected``). Once a
wheel is declared failed, its recent samples are fitted by least squares to

    delivered = gain * expected + bias

over the samples since the wheel was first suspected (the fault's own samples, not the healthy ones before
it); while the window is not yet full, a wheel that is kept is refitted each period on its growing record. This
covers the four fault kinds of the truth model: unresponsive (gain 0, bias 0), degraded (gain = factor),
stuck torque (gain 0, bias = the stuck torque) and extra friction (gain 1, bias = the extra friction torque).
A wheel with ``gain < min_gain`` is dropped from allocation (its backup switched in); above it the wheel is kept
and allocated with its gain. The bias of every faulty wheel is then tracked by a first-order filter (time
constant ``bias_time_s``) and fed forward: the other wheels are asked for ``Lr + sum_j g_j bias_j`` so the body
still feels ``Lr`` (the body feels ``-g_j`` times a wheel's motor torque).

When the commands over the window hardly vary (a wheel held near one command), gain and bias cannot be told
apart; the fit then takes the cautious reading, gain 0 (drop the wheel) and bias = the mean delivered torque.
"""

from __future__ import annotations

import numpy as np

from attitude_rl.dynamics.linalg import matvec

# commands over the window vary by less than this (N m, standard deviation; the FDIR's default absolute threshold):
# gain and bias are not separable
MIN_COMMAND_SPREAD_NM = 2.0e-7


def fit_gain_bias(expected: np.ndarray, delivered: np.ndarray) -> tuple[float, float]:
    """Least-squares ``(gain, bias)`` of ``delivered = gain * expected + bias`` (gain clipped to [0, 1])."""
    x, y = np.asarray(expected, float), np.asarray(delivered, float)
    if len(x) == 0:
        return 0.0, 0.0
    mx, my = float(np.mean(x)), float(np.mean(y))
    sx = float(np.mean((x - mx) ** 2))
    if len(x) < 2 or sx < MIN_COMMAND_SPREAD_NM**2:
        return 0.0, my
    gain = float(np.mean((x - mx) * (y - my))) / sx
    gain = min(max(gain, 0.0), 1.0)
    return gain, my - gain * mx


class FaultAccommodation:
    """Per-wheel gain and bias estimates for ``n`` spacecraft; a rolling window of the FDIR's samples.

    :param n_wheels: wheels per spacecraft, :param window: samples kept (control periods), :param alpha: bias
        filter gain per control period (``control_period_s / bias_time_s``).
    """

    def __init__(self, n: int, n_wheels: int, window: int, alpha: float):
        self.n, self.n_wheels, self.window, self.alpha = n, n_wheels, max(int(window), 3), float(alpha)
        self.reset()

    def reset(self) -> None:
        self.gain = np.ones((self.n, self.n_wheels))
        self.bias_nm = np.zeros((self.n, self.n_wheels))
        self.faulty = np.zeros((self.n, self.n_wheels), bool)
        self._exp = np.zeros((self.n, self.n_wheels, self.window))
        self._del = np.zeros((self.n, self.n_wheels, self.window))
        self._count = 0
        self._first = np.zeros((self.n, self.n_wheels), np.int64)  # sample index of the first suspect sample

    def reset_rows(self, index) -> None:
        """Forget the spacecraft in ``index`` (new episodes)."""
        self.gain[index] = 1.0
        self.bias_nm[index] = 0.0
        self.faulty[index] = False
        self._exp[index] = 0.0
        self._del[index] = 0.0
        self._first[index] = self._count

    def record(self, expected: np.ndarray, delivered: np.ndarray, blocked: np.ndarray) -> None:
        """One control period's samples (n, n_wheels); the bias of each faulty wheel follows them, except while
        ``blocked`` (the wheel at its speed limit: its torque is then stopped by the limit, not by the fault)."""
        k = self._count % self.window
        self._exp[:, :, k] = expected
        self._del[:, :, k] = delivered
        self._count += 1
        target = delivered - self.gain * expected
        follow = self.faulty & ~blocked
        self.bias_nm = np.where(follow, self.bias_nm + self.alpha * (target - self.bias_nm), self.bias_nm)

    def blocked(self, Omega: np.ndarray, max_speed_rads: np.ndarray) -> np.ndarray:
        """Faulty wheels whose bias torque the speed limit stops now (at the limit, pushed further out): the
        rule the truth model applies to every motor torque, from the data sheet the flight software knows."""
        return self.faulty & (np.abs(Omega) >= max_speed_rads) & (Omega * self.bias_nm >= 0.0)

    def _fit(self, k: int, wheel: int) -> tuple[float, float]:
        m = min(self._count - int(self._first[k, wheel]), self.window)
        idx = [(self._count - 1 - i) % self.window for i in range(m)]
        return fit_gain_bias(self._exp[k, wheel, idx], self._del[k, wheel, idx])

    def declare(self, k: int, wheel: int, n_suspect: int) -> tuple[float, float]:
        """Wheel ``wheel`` of spacecraft ``k`` was declared failed after ``n_suspect`` suspect samples (the last
        ones recorded): fit its gain and bias over them."""
        self._first[k, wheel] = self._count - max(int(n_suspect), 1)
        gain, bias = self._fit(k, wheel)
        self.set(k, wheel, gain, bias)
        return gain, bias

    def refine(self, kept: np.ndarray) -> None:
        """Refit the faulty wheels in ``kept`` (n, n_wheels; those still allocated) whose record since the
        fault does not fill the window yet (the gain then stays as last fitted)."""
        for k, wheel in zip(*np.nonzero(self.faulty & kept), strict=True):
            if self._count - int(self._first[k, wheel]) <= self.window:
                self.gain[k, wheel], self.bias_nm[k, wheel] = self._fit(int(k), int(wheel))

    def set(self, k: int, wheel: int, gain: float, bias_nm: float) -> None:
        self.faulty[k, wheel] = True
        self.gain[k, wheel] = gain
        self.bias_nm[k, wheel] = bias_nm

    def feed_forward_B(self, gs_B: np.ndarray, blocked: np.ndarray) -> np.ndarray:
        """``sum_j g_j bias_j`` over the faulty wheels whose bias is not ``blocked`` (n, 3): add to ``Lr``
        before allocation."""
        return matvec(np.asarray(gs_B, float).T, np.where(self.faulty & ~blocked, self.bias_nm, 0.0))
