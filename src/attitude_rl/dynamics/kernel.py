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

Magnetic torque bars (Basilisk ``MtbEffector``, only when ``P[P_NMTB] > 0``; otherwise not one operation more,
so a spacecraft without bars is integrated to the same bits): their dipole commands are rows
``MAX_WHEELS + b`` of ``U``, clamped to ``+-max`` and held over the step, and the body torque is
``m_B x B_B`` with ``m_B = sum_b mu_b g_b`` and ``B_B = [BN(sigma)] B_N`` at every RK4 stage. ``B_N`` is
Basilisk's ``magneticFieldCenteredDipole`` (no planet rotation), evaluated once per integration step at the
step's start position, as Basilisk's field module does when it runs in the dynamics task before the
spacecraft integrates:

    B_N = R^3 (3 r (r . m) / |r|^5 - m / |r|^3),   m = (g11, h11, g10)
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from attitude_rl.config.scenario import MAX_FAULTS, MAX_MTB, MAX_WHEELS

SIGMA, OMEGA, R, V, WHEEL = 0, 3, 6, 9, 12
NX = WHEEL + MAX_WHEELS
OMEGA_LIMIT_CYCLE = 1.0e-4  # rad/s, Basilisk's RWConfigPayload.omegaLimitCycle default

# packed parameter offsets
P_I, P_MINV, P_LEXT, P_MU, P_GG, P_NW, P_WHEELS = 0, 9, 18, 21, 22, 23, 24
W_GX, W_GY, W_GZ, W_JS, W_UMAX, W_UMIN, W_OMAX, W_FC, W_CV, W_INVJS = range(10)
W_STRIDE = 10
P_NMTB = P_WHEELS + W_STRIDE * MAX_WHEELS  # number of torque bars (0: none)
P_FIELD = P_NMTB + 1  # g11, h11, g10 (T), R^3 (m^3) of the centered dipole
P_MTB = P_FIELD + 4
M_GX, M_GY, M_GZ, M_MAX = range(4)
M_STRIDE = 4
N_PARAMS = P_MTB + M_STRIDE * MAX_MTB
N_CMD = MAX_WHEELS + MAX_MTB  # rows of the command array: wheel torques, then bar dipoles

# fault slot fields and kind codes
F_WHEEL, F_KIND, F_START, F_END, F_P1, F_P2 = range(6)
FAULT_FIELDS = 6
KIND_NONE, KIND_UNRESPONSIVE, KIND_DEGRADED, KIND_STUCK, KIND_FRICTION = 0, 1, 2, 3, 4

FMA = {"contract"}  # fused multiply-add only: no reassociation, no NaN/inf assumptions
CHUNK = 32  # satellites per work item (a chunk's workspace stays in L1/L2)
# One flat workspace per chunk, rows CHUNK apart at compile-time offsets. A single buffer with constant
# distances lets LLVM prove the rows independent (no run-time alias checks) and unsigned indices drop
# numba's negative-index wraparound, so the per-satellite loops vectorise (AVX2: 4 satellites at a time).
OFF_X0, OFF_Y = 0, NX * CHUNK
OFF_K1, OFF_K2, OFF_K3, OFF_K4 = 2 * NX * CHUNK, 3 * NX * CHUNK, 4 * NX * CHUNK, 5 * NX * CHUNK
OFF_U = 6 * NX * CHUNK
OFF_FC = OFF_U + MAX_WHEELS * CHUNK
OFF_CV = OFF_FC + MAX_WHEELS * CHUNK
OFF_SL = OFF_CV + MAX_WHEELS * CHUNK  # friction slope below the limit-cycle speed
OFF_ACC = OFF_SL + MAX_WHEELS * CHUNK
OFF_BN = OFF_ACC + MAX_WHEELS * CHUNK  # field in N at the step's start (3 rows)
OFF_MB = OFF_BN + 3 * CHUNK  # the bars' total dipole in B (3 rows)
WORK_SIZE = OFF_MB + 3 * CHUNK


@njit(cache=True, inline="always")
def _ix(off, row, i):
    """Index of ``row`` of satellite ``i`` in the block at ``off`` of a chunk workspace."""
    return np.uint64(off + row * CHUNK + i)


@njit(cache=True, error_model="numpy", inline="always", fastmath=FMA)
def _wheel_torque(u, om, fc, cv, slope):
    """Motor torque plus Basilisk's Coulomb + viscous friction, linear (``-slope * om``) below
    ``OMEGA_LIMIT_CYCLE`` with ``slope = (fc + cv OMEGA_LIMIT_CYCLE) / OMEGA_LIMIT_CYCLE``."""
    lin = abs(om) < OMEGA_LIMIT_CYCLE
    sgn = (om > 0.0) - (om < 0.0)
    fr = -(fc * sgn + cv * om)
    return u + (-slope * om if lin else fr)


@njit(cache=True, error_model="numpy", inline="always", fastmath=FMA)
def _derivatives(W, src, dst, P, n):
    """``W[dst] = f(W[src])`` for the ``n`` satellites of a chunk (motor torque and friction from ``W``).

    One straight-line body per satellite (wheel loops have the compile-time trip count ``MAX_WHEELS``;
    padding wheels have no axis), vectorised across satellites.
    """
    mu = P[P_MU]
    gg = P[P_GG]
    has_mtb = P[P_NMTB] > 0.0
    I0, I1, I2, I3, I4, I5, I6, I7, I8 = P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8]
    for i in range(n):
        s1, s2, s3 = W[_ix(src, SIGMA, i)], W[_ix(src, SIGMA + 1, i)], W[_ix(src, SIGMA + 2, i)]
        w1, w2, w3 = W[_ix(src, OMEGA, i)], W[_ix(src, OMEGA + 1, i)], W[_ix(src, OMEGA + 2, i)]
        rx, ry, rz = W[_ix(src, R, i)], W[_ix(src, R + 1, i)], W[_ix(src, R + 2, i)]
        # translational: point-mass gravity
        rr = rx * rx + ry * ry + rz * rz
        inv_r = 1.0 / np.sqrt(rr)
        inv_rr = inv_r * inv_r
        k_r3 = mu * inv_rr * inv_r
        W[_ix(dst, R, i)] = W[_ix(src, V, i)]
        W[_ix(dst, R + 1, i)] = W[_ix(src, V + 1, i)]
        W[_ix(dst, R + 2, i)] = W[_ix(src, V + 2, i)]
        W[_ix(dst, V, i)] = -k_r3 * rx
        W[_ix(dst, V + 1, i)] = -k_r3 * ry
        W[_ix(dst, V + 2, i)] = -k_r3 * rz
        # gravity gradient: r_B = dcm_BN(sigma) r_N, L = 3 mu / r^5 r_B x (I r_B)
        ss = s1 * s1 + s2 * s2 + s3 * s3
        c1x, c1y, c1z = s2 * rz - s3 * ry, s3 * rx - s1 * rz, s1 * ry - s2 * rx
        c2x, c2y, c2z = s2 * c1z - s3 * c1y, s3 * c1x - s1 * c1z, s1 * c1y - s2 * c1x
        inv_den = 1.0 / ((1.0 + ss) * (1.0 + ss))
        a8, a4 = 8.0 * inv_den, 4.0 * (1.0 - ss) * inv_den
        bx, by, bz = rx + a8 * c2x - a4 * c1x, ry + a8 * c2y - a4 * c1y, rz + a8 * c2z - a4 * c1z
        ibx, iby, ibz = I0 * bx + I1 * by + I2 * bz, I3 * bx + I4 * by + I5 * bz, I6 * bx + I7 * by + I8 * bz
        kgg = gg * 3.0 * k_r3 * inv_rr
        Lx = P[P_LEXT] + kgg * (by * ibz - bz * iby)
        Ly = P[P_LEXT + 1] + kgg * (bz * ibx - bx * ibz)
        Lz = P[P_LEXT + 2] + kgg * (bx * iby - by * ibx)
        if has_mtb:  # torque bars: m_B x B_B, B_B = [BN] B_N at this stage's attitude
            nx_, ny_, nz_ = W[_ix(OFF_BN, 0, i)], W[_ix(OFF_BN, 1, i)], W[_ix(OFF_BN, 2, i)]
            d1x, d1y, d1z = s2 * nz_ - s3 * ny_, s3 * nx_ - s1 * nz_, s1 * ny_ - s2 * nx_
            d2x, d2y, d2z = s2 * d1z - s3 * d1y, s3 * d1x - s1 * d1z, s1 * d1y - s2 * d1x
            Bx, By, Bz = nx_ + a8 * d2x - a4 * d1x, ny_ + a8 * d2y - a4 * d1y, nz_ + a8 * d2z - a4 * d1z
            mx, my, mz = W[_ix(OFF_MB, 0, i)], W[_ix(OFF_MB, 1, i)], W[_ix(OFF_MB, 2, i)]
            Lx += my * Bz - mz * By
            Ly += mz * Bx - mx * Bz
            Lz += mx * By - my * Bx
        # wheels: momentum and reaction torque
        hx, hy, hz = I0 * w1 + I1 * w2 + I2 * w3, I3 * w1 + I4 * w2 + I5 * w3, I6 * w1 + I7 * w2 + I8 * w3
        for j in range(MAX_WHEELS):
            o = P_WHEELS + W_STRIDE * j
            gx, gy, gz = P[o + W_GX], P[o + W_GY], P[o + W_GZ]
            om = W[_ix(src, WHEEL + j, i)]
            tq = _wheel_torque(W[_ix(OFF_U, j, i)], om, W[_ix(OFF_FC, j, i)], W[_ix(OFF_CV, j, i)],
                               W[_ix(OFF_SL, j, i)])
            W[_ix(dst, WHEEL + j, i)] = tq  # kept for the wheel equation below
            hw = P[o + W_JS] * om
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
        W[_ix(dst, OMEGA, i)] = dw1
        W[_ix(dst, OMEGA + 1, i)] = dw2
        W[_ix(dst, OMEGA + 2, i)] = dw3
        for j in range(MAX_WHEELS):
            o = P_WHEELS + W_STRIDE * j
            gdw = P[o + W_GX] * dw1 + P[o + W_GY] * dw2 + P[o + W_GZ] * dw3
            W[_ix(dst, WHEEL + j, i)] = W[_ix(dst, WHEEL + j, i)] * P[o + W_INVJS] - gdw
        # MRP kinematics
        sw = s1 * w1 + s2 * w2 + s3 * w3
        a = 1.0 - ss
        W[_ix(dst, SIGMA, i)] = 0.25 * (a * w1 + 2.0 * (s2 * w3 - s3 * w2) + 2.0 * sw * s1)
        W[_ix(dst, SIGMA + 1, i)] = 0.25 * (a * w2 + 2.0 * (s3 * w1 - s1 * w3) + 2.0 * sw * s2)
        W[_ix(dst, SIGMA + 2, i)] = 0.25 * (a * w3 + 2.0 * (s1 * w2 - s2 * w1) + 2.0 * sw * s3)


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _apply_faults(W, F, lo, n, t, nw, slots):
    """Truth-only fault effects at time ``t`` on the chunk's motor torques and friction (branch-free selects
    over the fault slots in use, so the loops vectorise)."""
    for f in slots:
        for j in range(nw):
            for i in range(n):
                g = np.uint64(lo + i)
                kind = F[f, F_KIND, g]
                on = (F[f, F_WHEEL, g] == j) & (F[f, F_START, g] <= t) & (t < F[f, F_END, g])
                p1, p2 = F[f, F_P1, g], F[f, F_P2, g]
                u = W[_ix(OFF_U, j, i)]
                u = 0.0 if on & (kind == KIND_UNRESPONSIVE) else u
                u = u * p1 if on & (kind == KIND_DEGRADED) else u
                u = p1 if on & (kind == KIND_STUCK) else u
                W[_ix(OFF_U, j, i)] = u
                fric = on & (kind == KIND_FRICTION)
                W[_ix(OFF_FC, j, i)] += p1 if fric else 0.0
                W[_ix(OFF_CV, j, i)] += p2 if fric else 0.0


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _motor_torques(W, lo, n, t, Ucmd, F, P, slots):
    """Applied motor torque and friction coefficients of one integration step (held over it)."""
    nw = int(P[P_NW])
    for j in range(nw):
        o = P_WHEELS + W_STRIDE * j
        umax, umin = P[o + W_UMAX], P[o + W_UMIN]
        fc, cv = P[o + W_FC], P[o + W_CV]
        for i in range(n):
            u = Ucmd[j, np.uint64(lo + i)]
            if umax > 0.0:
                u = min(max(u, -umax), umax)
            if abs(u) < umin:
                u = 0.0
            W[_ix(OFF_U, j, i)] = u
            W[_ix(OFF_FC, j, i)] = fc
            W[_ix(OFF_CV, j, i)] = cv
    _apply_faults(W, F, lo, n, t, nw, slots)
    for j in range(nw):
        for i in range(n):
            W[_ix(OFF_SL, j, i)] = (W[_ix(OFF_FC, j, i)] + W[_ix(OFF_CV, j, i)] * OMEGA_LIMIT_CYCLE) / OMEGA_LIMIT_CYCLE
    _speed_limit(W, n, P, nw)


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _bars(W, lo, n, Ucmd, P, Uapp):
    """The bars' clamped dipoles (held over the step; ``Uapp`` rows ``MAX_WHEELS + b``) summed into ``m_B``, and
    the centered-dipole field at each satellite's position at the step's start (both into the workspace)."""
    nb = int(P[P_NMTB])
    g11, h11, g10, R3 = P[P_FIELD], P[P_FIELD + 1], P[P_FIELD + 2], P[P_FIELD + 3]
    for i in range(n):
        mx = 0.0
        my = 0.0
        mz = 0.0
        for b in range(nb):
            o = P_MTB + M_STRIDE * b
            mmax = P[o + M_MAX]
            d = min(max(Ucmd[MAX_WHEELS + b, np.uint64(lo + i)], -mmax), mmax)
            Uapp[MAX_WHEELS + b, np.uint64(lo + i)] = d
            mx += d * P[o + M_GX]
            my += d * P[o + M_GY]
            mz += d * P[o + M_GZ]
        W[_ix(OFF_MB, 0, i)] = mx
        W[_ix(OFF_MB, 1, i)] = my
        W[_ix(OFF_MB, 2, i)] = mz
        rx, ry, rz = W[_ix(OFF_X0, R, i)], W[_ix(OFF_X0, R + 1, i)], W[_ix(OFF_X0, R + 2, i)]
        rr = rx * rx + ry * ry + rz * rz
        inv_r = 1.0 / np.sqrt(rr)
        inv_r3 = inv_r * inv_r * inv_r
        k = 3.0 * (rx * g11 + ry * h11 + rz * g10) * inv_r3 * inv_r * inv_r
        W[_ix(OFF_BN, 0, i)] = R3 * (k * rx - g11 * inv_r3)
        W[_ix(OFF_BN, 1, i)] = R3 * (k * ry - h11 * inv_r3)
        W[_ix(OFF_BN, 2, i)] = R3 * (k * rz - g10 * inv_r3)


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _speed_limit(W, n, P, nw):
    """Basilisk's speed saturation: no torque that would push ``|Omega| >= Omega_max`` further."""
    for j in range(nw):
        omax = P[P_WHEELS + W_STRIDE * j + W_OMAX]
        if omax > 0.0:
            for i in range(n):
                om = W[_ix(OFF_X0, WHEEL + j, i)]
                if abs(om) >= omax and om * W[_ix(OFF_U, j, i)] >= 0.0:
                    W[_ix(OFF_U, j, i)] = 0.0


@njit(cache=True, error_model="numpy", inline="always", fastmath=FMA)
def _axpy(W, dst, h, k_off, nx, n):
    """``W[dst] = W[X0] + h W[k_off]`` over the first ``nx`` state rows."""
    for k in range(nx):
        for i in range(n):
            W[_ix(dst, k, i)] = W[_ix(OFF_X0, k, i)] + h * W[_ix(k_off, k, i)]


@njit(cache=True, error_model="numpy", inline="always", fastmath=FMA)
def _rk4_update_and_switch(W, h6, nx, n):
    """The RK4 update of ``W[X0]``, then the MRP switch to the short set (Basilisk's ``modifyStates``)."""
    for k in range(nx):
        for i in range(n):
            W[_ix(OFF_X0, k, i)] += h6 * (W[_ix(OFF_K1, k, i)] + 2.0 * W[_ix(OFF_K2, k, i)]
                                          + 2.0 * W[_ix(OFF_K3, k, i)] + W[_ix(OFF_K4, k, i)])
    for i in range(n):
        a, b, c = W[_ix(OFF_X0, 0, i)], W[_ix(OFF_X0, 1, i)], W[_ix(OFF_X0, 2, i)]
        ss = a * a + b * b + c * c
        f = -1.0 / ss if ss > 1.0 else 1.0
        W[_ix(OFF_X0, 0, i)] = f * a
        W[_ix(OFF_X0, 1, i)] = f * b
        W[_ix(OFF_X0, 2, i)] = f * c


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _fault_slots(F, lo, hi):
    """The fault slots used by any satellite of the chunk."""
    used = np.zeros(MAX_FAULTS, np.bool_)
    for f in range(MAX_FAULTS):
        for i in range(lo, hi):
            used[f] |= F[f, F_KIND, i] != KIND_NONE
    return np.nonzero(used)[0]


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _load_chunk(X, W, lo, n, nx, nw):
    """Copy the chunk's state into its workspace and clear the torque accumulator."""
    for k in range(nx):
        for i in range(n):
            W[_ix(OFF_X0, k, i)] = X[k, lo + i]
    for j in range(nw):
        for i in range(n):
            W[_ix(OFF_ACC, j, i)] = 0.0


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _advance_chunk(X, W, lo, hi, t0, dt, n_sub, Ucmd, F, P, Uapp):
    """Advance satellites ``lo:hi`` (at most :data:`CHUNK`) by ``n_sub`` RK4 steps of ``dt``.

    ``W`` is this chunk's own zero-initialised workspace of :data:`WORK_SIZE` (see :func:`workspace`); rows
    of padding wheels are never written and stay 0. ``Uapp`` gets the mean motor torque over the steps.
    """
    nw = int(P[P_NW])
    nx = WHEEL + nw
    n = hi - lo
    slots = _fault_slots(F, lo, hi)
    _load_chunk(X, W, lo, n, nx, nw)
    h2 = 0.5 * dt
    h6 = dt / 6.0
    has_mtb = P[P_NMTB] > 0.0
    for step in range(n_sub):
        _motor_torques(W, lo, n, t0 + step * dt, Ucmd, F, P, slots)
        if has_mtb:
            _bars(W, lo, n, Ucmd, P, Uapp)
        _derivatives(W, OFF_X0, OFF_K1, P, n)
        _axpy(W, OFF_Y, h2, OFF_K1, nx, n)
        _derivatives(W, OFF_Y, OFF_K2, P, n)
        _axpy(W, OFF_Y, h2, OFF_K2, nx, n)
        _derivatives(W, OFF_Y, OFF_K3, P, n)
        _axpy(W, OFF_Y, dt, OFF_K3, nx, n)
        _derivatives(W, OFF_Y, OFF_K4, P, n)
        _rk4_update_and_switch(W, h6, nx, n)
        for j in range(nw):
            for i in range(n):
                W[_ix(OFF_ACC, j, i)] += W[_ix(OFF_U, j, i)]
    return _store_chunk(X, W, lo, n, nx, nw, n_sub, Uapp)


@njit(cache=True, error_model="numpy", fastmath=FMA)
def _store_chunk(X, W, lo, n, nx, nw, n_sub, Uapp):
    """Write the chunk's new state back; a satellite whose state is not finite keeps its old state (for the
    error message). Returns the first such satellite's index, or -1."""
    bad = -1
    for i in range(n):
        finite = True
        for k in range(nx):
            finite &= np.isfinite(W[_ix(OFF_X0, k, i)])
        if not finite:
            bad = lo + i if bad < 0 else bad
            continue
        for k in range(nx):
            X[k, lo + i] = W[_ix(OFF_X0, k, i)]
        for j in range(nw):
            Uapp[j, lo + i] = W[_ix(OFF_ACC, j, i)] / n_sub
    return bad


def workspace(n: int) -> np.ndarray:
    """Zeroed kernel scratch for a batch of ``n``: one contiguous block per chunk."""
    return np.zeros(((n + CHUNK - 1) // CHUNK, WORK_SIZE))


@njit(cache=True, error_model="numpy", fastmath=FMA)
def advance_serial(X, W, t0, dt, n_sub, Ucmd, F, P, Uapp):
    """Advance every satellite in ``X`` in place (one thread). Returns the first diverged column (left at
    its state before the call) or -1."""
    N = X.shape[1]
    first = -1
    for c in range((N + CHUNK - 1) // CHUNK):
        bad = _advance_chunk(X, W[c], c * CHUNK, min(N, (c + 1) * CHUNK), t0, dt, n_sub, Ucmd, F, P, Uapp)
        if first < 0 and bad >= 0:
            first = bad
    return first


@njit(cache=True, parallel=True, error_model="numpy", fastmath=FMA)
def advance_parallel(X, W, t0, dt, n_sub, Ucmd, F, P, Uapp):
    """As :func:`advance_serial`, chunks spread over numba's threads."""
    N = X.shape[1]
    n_chunks = (N + CHUNK - 1) // CHUNK
    bad = np.empty(n_chunks, np.int64)
    for c in prange(n_chunks):
        bad[c] = _advance_chunk(X, W[c], c * CHUNK, min(N, (c + 1) * CHUNK), t0, dt, n_sub, Ucmd, F, P, Uapp)
    for c in range(n_chunks):
        if bad[c] >= 0:
            return bad[c]
    return -1
