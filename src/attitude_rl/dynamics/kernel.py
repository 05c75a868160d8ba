"""Compiled equations of motion and RK4 stepping for a batch of spacecraft (one code path for N >= 1).

The model is Basilisk's ``spacecraft.Spacecraft`` hub with a ``reactionWheelStateEffector`` of
``BalancedWheels``, a point-mass Earth, ``GravityGradientEffector`` and ``extForceTorque``:

    [I - sum_i Js_i g_i g_i^T] omega_dot = L_gg + L_ext - sum_i g_i (u_i + f_i)
                                           - omega x (I omega + sum_i Js_i Omega_i g_i)
    Omega_dot_i = (u_i + f_i) / Js_i - g_i . omega_dot
    sigma_dot   = 1/4 [(1 - s^2) I + 2 [s~] + 2 s s^T] omega
    r_dot = v,  v_dot = -mu r / |r|^3,   L_gg = 3 mu / |r|^5  r_B x (I r_B)

``I`` is the whole spacecraft's inertia (a balanced wheel adds no mass properties in Basilisk). The motor
torque ``u_i`` is evaluated once per integration step (``dt_s``) from the held command, as Basilisk's
``ConfigureRWRequests``: clamp to ``+-u_max``, zero below ``u_min``, then the truth-only faults, then the
speed limit (zero torque that would push ``|Omega| >= Omega_max`` further). Friction ``f_i`` (Coulomb +
viscous, linear below ``OMEGA_LIMIT_CYCLE``) is evaluated at every RK4 stage, as in Basilisk's
``updateContributions``. After each step the MRP is switched to the short set.

Layout (structure of arrays, satellites along the last axis, so the inner loops vectorise):
``X[NX, N]`` state rows :data:`SIGMA`, :data:`OMEGA`, :data:`R`, :data:`V`, :data:`WHEEL` (+ wheel index);
``U[MAX_WHEELS, N]`` commands in N m; ``F[MAX_FAULTS, FAULT_FIELDS, N]`` fault slots; ``P`` the packed
plant parameters (see :func:`attitude_rl.dynamics.plant.pack_params`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from attitude_rl.config.scenario import MAX_FAULTS

MAX_WHEELS = 6  # compile-time width of the wheel loops (unused slots are padded with inert wheels)
SIGMA, OMEGA, R, V, WHEEL = 0, 3, 6, 9, 12
NX = WHEEL + MAX_WHEELS
OMEGA_LIMIT_CYCLE = 1.0e-4  # rad/s, Basilisk's RWConfigPayload.omegaLimitCycle default

# packed parameter offsets
P_I, P_MINV, P_LEXT, P_MU, P_GG, P_NW, P_WHEELS = 0, 9, 18, 21, 22, 23, 24
W_GX, W_GY, W_GZ, W_JS, W_UMAX, W_UMIN, W_OMAX, W_FC, W_CV = range(9)
W_STRIDE = 9
N_PARAMS = P_WHEELS + W_STRIDE * MAX_WHEELS

# fault slot fields and kind codes
F_WHEEL, F_KIND, F_START, F_END, F_P1, F_P2 = range(6)
FAULT_FIELDS = 6
KIND_NONE, KIND_UNRESPONSIVE, KIND_DEGRADED, KIND_STUCK, KIND_FRICTION = 0, 1, 2, 3, 4

CHUNK = 128  # satellites per work item
WORK_ROWS = 6 * NX + 4 * MAX_WHEELS  # workspace rows per satellite (see _advance_chunk)


@njit(cache=True, error_model="numpy")
def _derivatives(Y, U, FC, CV, P, K):  # noqa: C901 - straight-line physics, one satellite per column
    """``K = f(Y)`` for every column of ``Y`` (``U``, ``FC``, ``CV``: motor torque, friction per wheel)."""
    mu = P[P_MU]
    gg = P[P_GG]
    I0, I1, I2, I3, I4, I5, I6, I7, I8 = P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8]
    n = Y.shape[1]
    nw = int(P[P_NW])
    for i in range(n):
        s1, s2, s3 = Y[SIGMA, i], Y[SIGMA + 1, i], Y[SIGMA + 2, i]
        w1, w2, w3 = Y[OMEGA, i], Y[OMEGA + 1, i], Y[OMEGA + 2, i]
        rx, ry, rz = Y[R, i], Y[R + 1, i], Y[R + 2, i]
        # translational: point-mass gravity
        rr = rx * rx + ry * ry + rz * rz
        rn = np.sqrt(rr)
        k_r3 = mu / (rr * rn)
        K[R, i], K[R + 1, i], K[R + 2, i] = Y[V, i], Y[V + 1, i], Y[V + 2, i]
        K[V, i], K[V + 1, i], K[V + 2, i] = -k_r3 * rx, -k_r3 * ry, -k_r3 * rz
        # gravity gradient: r_B = dcm_BN(sigma) r_N, L = 3 mu / r^5 r_B x (I r_B)
        ss = s1 * s1 + s2 * s2 + s3 * s3
        c1x, c1y, c1z = s2 * rz - s3 * ry, s3 * rx - s1 * rz, s1 * ry - s2 * rx
        c2x, c2y, c2z = s2 * c1z - s3 * c1y, s3 * c1x - s1 * c1z, s1 * c1y - s2 * c1x
        den = (1.0 + ss) * (1.0 + ss)
        a8, a4 = 8.0 / den, 4.0 * (1.0 - ss) / den
        bx, by, bz = rx + a8 * c2x - a4 * c1x, ry + a8 * c2y - a4 * c1y, rz + a8 * c2z - a4 * c1z
        ibx, iby, ibz = I0 * bx + I1 * by + I2 * bz, I3 * bx + I4 * by + I5 * bz, I6 * bx + I7 * by + I8 * bz
        kgg = gg * 3.0 * k_r3 / rr
        Lx = P[P_LEXT] + kgg * (by * ibz - bz * iby)
        Ly = P[P_LEXT + 1] + kgg * (bz * ibx - bx * ibz)
        Lz = P[P_LEXT + 2] + kgg * (bx * iby - by * ibx)
        # wheels: momentum and reaction torque
        hx, hy, hz = I0 * w1 + I1 * w2 + I2 * w3, I3 * w1 + I4 * w2 + I5 * w3, I6 * w1 + I7 * w2 + I8 * w3
        for j in range(nw):
            o = P_WHEELS + W_STRIDE * j
            gx, gy, gz, js = P[o + W_GX], P[o + W_GY], P[o + W_GZ], P[o + W_JS]
            om = Y[WHEEL + j, i]
            fc, cv = FC[j, i], CV[j, i]
            if abs(om) < OMEGA_LIMIT_CYCLE:
                fr = -(fc + cv * OMEGA_LIMIT_CYCLE) / OMEGA_LIMIT_CYCLE * om
            else:
                fr = -(fc * ((om > 0.0) - (om < 0.0)) + cv * om)
            tq = U[j, i] + fr
            K[WHEEL + j, i] = tq  # temporarily: total wheel torque, finished below
            hw = js * om
            hx += hw * gx
            hy += hw * gy
            hz += hw * gz
            Lx -= tq * gx
            Ly -= tq * gy
            Lz -= tq * gz
        Lx -= w2 * hz - w3 * hy
        Ly -= w3 * hx - w1 * hz
        Lz -= w1 * hy - w2 * hx
        m = P_MINV
        dw1 = P[m] * Lx + P[m + 1] * Ly + P[m + 2] * Lz
        dw2 = P[m + 3] * Lx + P[m + 4] * Ly + P[m + 5] * Lz
        dw3 = P[m + 6] * Lx + P[m + 7] * Ly + P[m + 8] * Lz
        K[OMEGA, i], K[OMEGA + 1, i], K[OMEGA + 2, i] = dw1, dw2, dw3
        for j in range(nw):
            o = P_WHEELS + W_STRIDE * j
            gdw = P[o + W_GX] * dw1 + P[o + W_GY] * dw2 + P[o + W_GZ] * dw3
            K[WHEEL + j, i] = K[WHEEL + j, i] / P[o + W_JS] - gdw
        # MRP kinematics
        sw = s1 * w1 + s2 * w2 + s3 * w3
        a = 1.0 - ss
        K[SIGMA, i] = 0.25 * (a * w1 + 2.0 * (s2 * w3 - s3 * w2) + 2.0 * sw * s1)
        K[SIGMA + 1, i] = 0.25 * (a * w2 + 2.0 * (s3 * w1 - s1 * w3) + 2.0 * sw * s2)
        K[SIGMA + 2, i] = 0.25 * (a * w3 + 2.0 * (s1 * w2 - s2 * w1) + 2.0 * sw * s3)


@njit(cache=True, error_model="numpy")
def _apply_faults(t, F, i, U, FC, CV):
    """Truth-only fault effects on satellite ``i``'s motor torques and friction at time ``t``."""
    for f in range(MAX_FAULTS):
        kind = F[f, F_KIND, i]
        if kind == KIND_NONE or not (F[f, F_START, i] <= t < F[f, F_END, i]):
            continue
        j = int(F[f, F_WHEEL, i])
        if kind == KIND_UNRESPONSIVE:
            U[j, i] = 0.0
        elif kind == KIND_DEGRADED:
            U[j, i] *= F[f, F_P1, i]
        elif kind == KIND_STUCK:
            U[j, i] = F[f, F_P1, i]
        elif kind == KIND_FRICTION:
            FC[j, i] += F[f, F_P1, i]
            CV[j, i] += F[f, F_P2, i]


@njit(cache=True, error_model="numpy")
def _motor_torques(X, t, Ucmd, F, P, U, FC, CV):
    """Applied motor torque and friction coefficients for one integration step (held over it)."""
    nw = int(P[P_NW])
    for i in range(X.shape[1]):
        for j in range(nw):
            o = P_WHEELS + W_STRIDE * j
            u = Ucmd[j, i]
            umax = P[o + W_UMAX]
            if umax > 0.0:
                u = min(max(u, -umax), umax)
            if abs(u) < P[o + W_UMIN]:
                u = 0.0
            U[j, i] = u
            FC[j, i] = P[o + W_FC]
            CV[j, i] = P[o + W_CV]
        _apply_faults(t, F, i, U, FC, CV)
        for j in range(nw):
            om = X[WHEEL + j, i]
            omax = P[P_WHEELS + W_STRIDE * j + W_OMAX]
            if omax > 0.0 and abs(om) >= omax and om * U[j, i] >= 0.0:
                U[j, i] = 0.0


@njit(cache=True, error_model="numpy")
def _axpy(Y, X0, h, K, nx):
    """``Y = X0 + h K`` over the first ``nx`` state rows."""
    for k in range(nx):
        for i in range(Y.shape[1]):
            Y[k, i] = X0[k, i] + h * K[k, i]


@njit(cache=True, error_model="numpy")
def _rk4_update_and_switch(X0, h6, K1, K2, K3, K4, nx):
    """The RK4 update, then the MRP switch to the short set (Basilisk's ``modifyStates``)."""
    for k in range(nx):
        for i in range(X0.shape[1]):
            X0[k, i] += h6 * (K1[k, i] + 2.0 * K2[k, i] + 2.0 * K3[k, i] + K4[k, i])
    for i in range(X0.shape[1]):
        ss = X0[0, i] * X0[0, i] + X0[1, i] * X0[1, i] + X0[2, i] * X0[2, i]
        if ss > 1.0:
            X0[0, i] = -X0[0, i] / ss
            X0[1, i] = -X0[1, i] / ss
            X0[2, i] = -X0[2, i] / ss


@njit(cache=True, error_model="numpy")
def _advance_chunk(X, W, lo, hi, t0, dt, n_sub, Ucmd, F, P, Uapp):
    """Advance satellites ``lo:hi`` by ``n_sub`` RK4 steps of ``dt``; ``Uapp`` gets the mean motor torque.

    ``W`` is this chunk's own zero-initialised workspace (:data:`WORK_ROWS` x :data:`CHUNK`, see
    :func:`workspace`), so chunks run in parallel without allocating or sharing cache lines.
    """
    nx = WHEEL + int(P[P_NW])
    n = hi - lo
    X0 = W[0:NX, :n]
    Y = W[NX:2 * NX, :n]
    K1 = W[2 * NX:3 * NX, :n]  # rows of padding wheels are never written and stay 0
    K2 = W[3 * NX:4 * NX, :n]
    K3 = W[4 * NX:5 * NX, :n]
    K4 = W[5 * NX:6 * NX, :n]
    b = 6 * NX
    U = W[b:b + MAX_WHEELS, :n]
    FC = W[b + MAX_WHEELS:b + 2 * MAX_WHEELS, :n]
    CV = W[b + 2 * MAX_WHEELS:b + 3 * MAX_WHEELS, :n]
    acc = W[b + 3 * MAX_WHEELS:b + 4 * MAX_WHEELS, :n]
    for k in range(nx):
        for i in range(n):
            X0[k, i] = X[k, lo + i]
    acc[:, :] = 0.0
    Uc = Ucmd[:, lo:hi]
    Fc = F[:, :, lo:hi]
    h2 = 0.5 * dt
    h6 = dt / 6.0
    for step in range(n_sub):
        t = t0 + step * dt
        _motor_torques(X0, t, Uc, Fc, P, U, FC, CV)
        _derivatives(X0, U, FC, CV, P, K1)
        _axpy(Y, X0, h2, K1, nx)
        _derivatives(Y, U, FC, CV, P, K2)
        _axpy(Y, X0, h2, K2, nx)
        _derivatives(Y, U, FC, CV, P, K3)
        _axpy(Y, X0, dt, K3, nx)
        _derivatives(Y, U, FC, CV, P, K4)
        _rk4_update_and_switch(X0, h6, K1, K2, K3, K4, nx)
        for j in range(nx - WHEEL):
            for i in range(n):
                acc[j, i] += U[j, i]
    for k in range(nx):
        for i in range(n):
            X[k, lo + i] = X0[k, i]
    for j in range(nx - WHEEL):
        for i in range(n):
            Uapp[j, lo + i] = acc[j, i] / n_sub


def workspace(n: int) -> np.ndarray:
    """Zeroed kernel scratch for a batch of ``n``: one contiguous block per chunk."""
    return np.zeros(((n + CHUNK - 1) // CHUNK, WORK_ROWS, min(n, CHUNK)))


@njit(cache=True, error_model="numpy")
def _first_nonfinite(X):
    for i in range(X.shape[1]):
        for k in range(X.shape[0]):
            if not np.isfinite(X[k, i]):
                return i
    return -1


@njit(cache=True, error_model="numpy")
def advance_serial(X, W, t0, dt, n_sub, Ucmd, F, P, Uapp):
    """Advance every satellite in ``X`` in place (one thread). Returns the first diverged column or -1."""
    N = X.shape[1]
    for c in range((N + CHUNK - 1) // CHUNK):
        _advance_chunk(X, W[c], c * CHUNK, min(N, (c + 1) * CHUNK), t0, dt, n_sub, Ucmd, F, P, Uapp)
    return _first_nonfinite(X)


@njit(cache=True, parallel=True, error_model="numpy")
def advance_parallel(X, W, t0, dt, n_sub, Ucmd, F, P, Uapp):
    """As :func:`advance_serial`, chunks spread over numba's threads."""
    N = X.shape[1]
    for c in prange((N + CHUNK - 1) // CHUNK):
        _advance_chunk(X, W[c], c * CHUNK, min(N, (c + 1) * CHUNK), t0, dt, n_sub, Ucmd, F, P, Uapp)
    return _first_nonfinite(X)
