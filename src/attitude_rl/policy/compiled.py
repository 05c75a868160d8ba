"""A trained actor as plain data, and one deterministic forward pass for it.

A **policy file** ``NAME.npz`` (written by ``attitude-rl export``, read with ``allow_pickle=False``: loading it
runs no code) holds the actor as arrays:

``format``            ``"attitude_rl-policy-v1"``
``features``          ``"flat"`` (the observation vector as it is) or ``"goal_error"`` (a goal env's Dict: the
                      asinh-scaled ``sigma_BR`` of ``achieved_goal[3:6]`` to ``desired_goal[3:6]``, then
                      ``observation``: :class:`attitude_rl.agents.features.GoalErrorExtractor`)
``sigma_resolution``  the goal-error scaling (``goal_error`` only); ``obs_clip`` its clip
``n_layers``          ``L``; layer ``l`` is ``W{l}`` (heads, in, out), ``b{l}`` (heads, out), ``act{l}`` (``relu``,
                      ``tanh`` or ``identity``). One head: an ordinary MLP; one head per wheel: TD3-HD's actor
                      (each head's outputs are concatenated)
``output``            ``"unscale"`` (a tanh output mapped onto ``[action_low, action_high]``, as SB3's TD3) or
                      ``"clip"`` (clipped to it, as SB3's PPO / A2C ``predict``)

The observation scaling and the action layer that surround the network are the training config's ``env``
section, which is in the policy's JSON manifest beside the file (:mod:`attitude_rl.policy.manifest`).

**The forward pass** is compiled (numba, float64, no BLAS, no fastmath, no threads) with one fixed summation
order: each output starts at its bias and each input is added into all outputs in input order, so the inner
loop over outputs vectorises without reassociating any sum. The same file gives the same actions, bit for bit,
on every FMA-capable x86-64 CPU whatever its SIMD width (docs/policies.md, "Deterministic inference").
"""

from __future__ import annotations

import hashlib
import io
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from attitude_rl.files import write_atomic

FORMAT = "attitude_rl-policy-v1"
ACTIVATIONS = ("identity", "relu", "tanh")
FEATURES = ("flat", "goal_error")
OUTPUTS = ("unscale", "clip")
MAX_FILE_BYTES = 64 * 2**20  # a policy of this project is a few MB; refuse to read anything far larger


class PolicyFileError(ValueError):
    """A policy file that is not one of this project's (names the file and what is wrong)."""


def _check_array_sizes(path: Path) -> None:
    """Refuse (``ValueError``) an ``.npz`` whose arrays would take more than ``MAX_FILE_BYTES`` in memory, from
    the ``.npy`` headers alone, before numpy allocates them: a few MB of compressed zeros can declare tens of GB
    (numpy allocates the declared shape before reading the data)."""
    total = 0
    with zipfile.ZipFile(path) as z:
        for info in z.infolist():
            with z.open(info) as fh:
                version = np.lib.format.read_magic(fh)
                if version not in ((1, 0), (2, 0)):
                    raise ValueError(f"{info.filename}: .npy format version {version} is not read here")
                read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                               else np.lib.format.read_array_header_2_0)
                shape, _, dtype = read_header(fh)
            total += int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
            if total > MAX_FILE_BYTES:
                raise ValueError(f"{info.filename}: its arrays would take over {MAX_FILE_BYTES // 2**20} MiB in "
                                 "memory")


@dataclass(frozen=True)
class PolicyArrays:
    """The actor of a policy file (see the module docstring). ``layers``: ``(W, b, act)`` per layer."""

    features: str
    layers: tuple[tuple[np.ndarray, np.ndarray, str], ...]
    output: str
    action_low: np.ndarray
    action_high: np.ndarray
    sigma_resolution: float = 4.363e-5
    obs_clip: float = 1.5

    @property
    def n_heads(self) -> int:
        return self.layers[0][0].shape[0]

    @property
    def in_dim(self) -> int:
        return self.layers[0][0].shape[1]

    @property
    def action_dim(self) -> int:
        return self.n_heads * self.layers[-1][0].shape[2]

    def validate(self, where: str = "policy") -> PolicyArrays:
        def bad(msg):
            raise PolicyFileError(f"{where}: {msg}")

        if self.features not in FEATURES:
            bad(f"key 'features' is {self.features!r}; allowed: {', '.join(FEATURES)}")
        if self.output not in OUTPUTS:
            bad(f"key 'output' is {self.output!r}; allowed: {', '.join(OUTPUTS)}")
        if not self.layers:
            bad("no layers")
        if self.layers[0][0].ndim != 3:
            bad(f"layer 0: W has shape {self.layers[0][0].shape}; (heads, inputs, outputs) expected")
        heads, dim = self.layers[0][0].shape[0], self.layers[0][0].shape[1]
        for i, (W, b, act) in enumerate(self.layers):
            if act not in ACTIVATIONS:
                bad(f"key 'act{i}' is {act!r}; allowed: {', '.join(ACTIVATIONS)}")
            if W.ndim != 3 or b.ndim != 2 or W.shape[0] != heads or W.shape[1] != dim or b.shape != (heads, W.shape[2]):
                bad(f"layer {i}: W {W.shape} and b {b.shape} do not chain (heads {heads}, inputs {dim})")
            if not (np.all(np.isfinite(W)) and np.all(np.isfinite(b))):
                bad(f"layer {i}: non-finite weights")
            dim = W.shape[2]
        self._validate_settings(bad)
        return self

    def _validate_settings(self, bad) -> None:
        n = self.action_dim
        if self.action_low.shape != (n,) or self.action_high.shape != (n,) or np.any(
                ~(self.action_low < self.action_high)):
            bad(f"action bounds must be {n} finite pairs with low < high")
        if not (np.all(np.isfinite(self.action_low)) and np.all(np.isfinite(self.action_high))):
            bad("action bounds must be finite")
        if not (np.isfinite(self.sigma_resolution) and self.sigma_resolution > 0):
            bad("key 'sigma_resolution' must be a positive number")
        if not (np.isfinite(self.obs_clip) and self.obs_clip > 0):
            bad(f"key 'obs_clip' is {self.obs_clip!r}; it must be a positive number")

    # --- file ------------------------------------------------------------------------------------------------
    def to_npz(self, path: str | Path) -> Path:
        path = Path(path)
        d = {"format": np.array(FORMAT), "features": np.array(self.features), "output": np.array(self.output),
             "n_layers": np.array(len(self.layers)), "action_low": self.action_low, "action_high": self.action_high,
             "sigma_resolution": np.array(self.sigma_resolution), "obs_clip": np.array(self.obs_clip)}
        for i, (W, b, act) in enumerate(self.layers):
            d[f"W{i}"], d[f"b{i}"], d[f"act{i}"] = W, b, np.array(act)
        buf = io.BytesIO()
        np.savez(buf, **d)
        return write_atomic(path, buf.getvalue())

    @classmethod
    def from_npz(cls, path: str | Path) -> PolicyArrays:
        """Read a policy file; never unpickles (``allow_pickle=False``), refuses anything malformed."""
        path = Path(path)
        if not path.is_file():
            raise PolicyFileError(f"{path}: no such policy file")
        if path.stat().st_size > MAX_FILE_BYTES:
            raise PolicyFileError(f"{path}: {path.stat().st_size} bytes, over the {MAX_FILE_BYTES} a policy may have")
        try:
            _check_array_sizes(path)
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
        except (ValueError, OSError, zipfile.BadZipFile, EOFError, KeyError) as exc:
            raise PolicyFileError(f"{path}: not a policy file of this project ({type(exc).__name__}: {exc}); "
                                  "write one with `attitude-rl export`") from None

        def get(key, kind):
            return _field(d, path, key, kind)

        if (fmt := get("format", "str")) != FORMAT:
            raise PolicyFileError(f"{path}: key 'format' is {fmt!r}; allowed: {FORMAT}")
        n = get("n_layers", "int")
        if not 1 <= n <= 16:
            raise PolicyFileError(f"{path}: key 'n_layers' is {n}; allowed: 1 to 16")
        layers = tuple((get(f"W{i}", "array"), get(f"b{i}", "array"), get(f"act{i}", "str")) for i in range(n))
        return cls(features=get("features", "str"), layers=layers, output=get("output", "str"),
                   action_low=get("action_low", "array"), action_high=get("action_high", "array"),
                   sigma_resolution=get("sigma_resolution", "float"),
                   obs_clip=get("obs_clip", "float")).validate(str(path))


def _field(d: dict, path: Path, key: str, kind: str):
    """Entry ``key`` of a policy file as ``kind`` (``str``, ``int``, ``float`` or a float64 ``array``)."""
    if key not in d:
        raise PolicyFileError(f"{path}: key {key!r} is missing; write the file with `attitude-rl export`")
    v = d[key]
    try:
        if kind == "str":
            if v.dtype.kind != "U" or v.ndim != 0:
                raise TypeError
            return str(v)
        if kind in ("int", "float"):
            if v.ndim != 0 or v.dtype.kind not in "fiu":
                raise TypeError
            if kind == "int":  # a whole number, not 3.9 read as 3 nor inf
                x = float(v)
                if not (math.isfinite(x) and x.is_integer()):
                    raise PolicyFileError(f"{path}: key {key!r} is {x!r}; a whole number expected")
                return int(x)
            return float(v)
        if v.dtype.kind not in "fiu" or v.ndim == 0:
            raise TypeError
        return np.ascontiguousarray(v, np.float64)
    except (TypeError, ValueError):
        raise PolicyFileError(f"{path}: key {key!r} has the wrong type ({v.dtype}, shape {v.shape})") from None


def file_sha256(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# --- the compiled forward pass -------------------------------------------------------------------------------
@njit(cache=True)
def _mrp_sub_goal(s1, s2, out):
    """``sigma_BR`` of MRP ``s1`` (BN) to ``s2`` (RN), short set, as :func:`attitude_rl.agents.features.mrp_sub_torch`
    (the same branch points, float64)."""
    n1 = s1[0] * s1[0] + s1[1] * s1[1] + s1[2] * s1[2]
    n2 = s2[0] * s2[0] + s2[1] * s2[1] + s2[2] * s2[2]
    d12 = s1[0] * s2[0] + s1[1] * s2[1] + s1[2] * s2[2]
    den = 1.0 + n1 * n2 + 2.0 * d12
    a0, a1, a2 = s1[0], s1[1], s1[2]
    if abs(den) < 1e-5:
        m = max(n1, 1e-30)
        a0, a1, a2 = -a0 / m, -a1 / m, -a2 / m
        n1 = a0 * a0 + a1 * a1 + a2 * a2
        den = 1.0 + n1 * n2 + 2.0 * (a0 * s2[0] + a1 * s2[1] + a2 * s2[2])
    c0 = a1 * s2[2] - a2 * s2[1]
    c1 = a2 * s2[0] - a0 * s2[2]
    c2 = a0 * s2[1] - a1 * s2[0]
    o0 = ((1.0 - n2) * a0 - (1.0 - n1) * s2[0] + 2.0 * c0) / den
    o1 = ((1.0 - n2) * a1 - (1.0 - n1) * s2[1] + 2.0 * c1) / den
    o2 = ((1.0 - n2) * a2 - (1.0 - n1) * s2[2] + 2.0 * c2) / den
    oo = o0 * o0 + o1 * o1 + o2 * o2
    if oo > 1.0:
        o0, o1, o2 = -o0 / oo, -o1 / oo, -o2 / oo
    out[0], out[1], out[2] = o0, o1, o2


@njit(cache=True)
def goal_error_features(achieved, desired, observation, sigma_resolution, obs_clip, out):
    """Rows of ``[scaled sigma_BR(achieved[3:6], desired[3:6]), observation]`` (float32-rounded, as the torch
    extractor feeds its float32 network)."""
    k = 1.0 / np.arcsinh(1.0 / sigma_resolution)
    e = np.empty(3)
    for r in range(achieved.shape[0]):
        _mrp_sub_goal(achieved[r, 3:6], desired[r, 3:6], e)
        for c in range(3):
            v = min(max(np.arcsinh(e[c] / sigma_resolution) * k, -obs_clip), obs_clip)
            out[r, c] = np.float32(v)
        for c in range(observation.shape[1]):
            out[r, 3 + c] = observation[r, c]


META_COLS = 6  # per layer: heads, inputs, outputs, activation code, offset of W, offset of b (in the flat params)


@njit(cache=True)
def _dot_heads(A, W, C, n_heads, n_in):
    """``C[h, 0] += A[h, i] W[h, i, 0]`` for ``i = 0, 1, ...`` in order, four heads at a time in registers."""
    h = 0
    while h + 4 <= n_heads:
        s0, s1, s2, s3 = C[h, 0], C[h + 1, 0], C[h + 2, 0], C[h + 3, 0]
        for i in range(n_in):
            s0 += A[h, i] * W[h, i, 0]
            s1 += A[h + 1, i] * W[h + 1, i, 0]
            s2 += A[h + 2, i] * W[h + 2, i, 0]
            s3 += A[h + 3, i] * W[h + 3, i, 0]
        C[h, 0], C[h + 1, 0], C[h + 2, 0], C[h + 3, 0] = s0, s1, s2, s3
        h += 4
    for k in range(h, n_heads):
        s = C[k, 0]
        for i in range(n_in):
            s += A[k, i] * W[k, i, 0]
        C[k, 0] = s


# tanh as a fixed rational function, x P(x^2) / Q(x^2) on [-12, 12] (+-1 beyond, where tanh is within 7.5e-11 of
# it); max |error| 7e-11 against the C library (tests/test_inference.py). Plain multiply, add and divide: no libm
# call (glibc's tanh goes through expm1, which glibc picks per CPU at load time, and differs between versions), and
# the activation loop vectorises. Coefficients: a least-squares rational fit, scripts/fit_tanh.py.
TANH_CLAMP = 12.0
TANH_P = (1.0, 0.14485298261792445, 0.004961243884663488, 5.8165504897430725e-05, 2.4446054148024435e-07,
          3.0381886223808064e-10, 4.894956603435342e-14)
TANH_Q = (1.0, 0.4781863159264526, 0.031023349241871827, 0.0006093603909850337, 4.310051984457557e-06,
          1.0292979365581936e-08, 5.616842544768354e-12)


@njit(cache=True, inline="always", error_model="numpy")
def tanh_rational(x):
    """``tanh(x)`` to 7e-11, pure arithmetic (see ``TANH_P``; Horner, highest power first)."""
    P, Q = TANH_P, TANH_Q
    a = min(max(x, -TANH_CLAMP), TANH_CLAMP)
    u = a * a
    p = (((((P[6] * u + P[5]) * u + P[4]) * u + P[3]) * u + P[2]) * u + P[1]) * u + P[0]
    q = (((((Q[6] * u + Q[5]) * u + Q[4]) * u + Q[3]) * u + Q[2]) * u + Q[1]) * u + Q[0]
    return a * p / q


@njit(cache=True, error_model="numpy")  # numpy: no zero-divisor check, so the tanh loop vectorises
def _activate(A, C, n_heads, n_out, act):
    """``A[h, j] = act(C[h, j])``: one activation per loop, so each loop vectorises."""
    for h in range(n_heads):
        if act == 1:
            for j in range(n_out):
                A[h, j] = max(C[h, j], 0.0)
        elif act == 2:
            for j in range(n_out):
                A[h, j] = tanh_rational(C[h, j])
        else:
            for j in range(n_out):
                A[h, j] = C[h, j]


@njit(cache=True)
def _nonzero_inputs(a, n_in, idx):
    """Indices ``i`` (in order) with ``a[i] != 0`` into ``idx``; their count. Branch-free: a ReLU layer's zeros
    are scattered, and a branch per input would be mispredicted half the time."""
    m = 0
    for i in range(n_in):
        idx[m] = i
        m += a[i] != 0.0
    return m


@njit(cache=True)
def _accumulate_dense(A, W, C, h, n_in, n_out):
    """``C[h, j] += A[h, i] W[h, i, j]`` for ``i = 0, 1, ...`` in order, each input into all outputs."""
    i = 0
    while i + 4 <= n_in:  # four inputs per pass over the outputs, added one after the other
        a0, a1, a2, a3 = A[h, i], A[h, i + 1], A[h, i + 2], A[h, i + 3]
        for j in range(n_out):
            c = C[h, j] + a0 * W[h, i, j]
            c = c + a1 * W[h, i + 1, j]
            c = c + a2 * W[h, i + 2, j]
            C[h, j] = c + a3 * W[h, i + 3, j]
        i += 4
    while i < n_in:
        ai = A[h, i]
        for j in range(n_out):
            C[h, j] += ai * W[h, i, j]
        i += 1


@njit(cache=True)
def _accumulate_sparse(A, W, C, idx, h, m, n_out):
    """As :func:`_accumulate_dense` over the inputs ``idx[:m]`` only (in order)."""
    k = 0
    while k + 4 <= m:  # four inputs per pass over the outputs, added one after the other
        i0, i1, i2, i3 = idx[k], idx[k + 1], idx[k + 2], idx[k + 3]
        a0, a1, a2, a3 = A[h, i0], A[h, i1], A[h, i2], A[h, i3]
        for j in range(n_out):
            c = C[h, j] + a0 * W[h, i0, j]
            c = c + a1 * W[h, i1, j]
            c = c + a2 * W[h, i2, j]
            C[h, j] = c + a3 * W[h, i3, j]
        k += 4
    while k < m:
        i0 = idx[k]
        a0 = A[h, i0]
        for j in range(n_out):
            C[h, j] += a0 * W[h, i0, j]
        k += 1


@njit(cache=True)
def _accumulate_narrow(A, W, C, idx, h, m, n_out):
    """As :func:`_accumulate_sparse` for a few outputs: four outputs' sums at a time in registers."""
    j = 0
    while j + 4 <= n_out:
        s0, s1, s2, s3 = C[h, j], C[h, j + 1], C[h, j + 2], C[h, j + 3]
        for k in range(m):
            i = idx[k]
            a = A[h, i]
            s0 += a * W[h, i, j]
            s1 += a * W[h, i, j + 1]
            s2 += a * W[h, i, j + 2]
            s3 += a * W[h, i, j + 3]
        C[h, j], C[h, j + 1], C[h, j + 2], C[h, j + 3] = s0, s1, s2, s3
        j += 4
    for jj in range(j, n_out):
        s = C[h, jj]
        for k in range(m):
            i = idx[k]
            s += A[h, i] * W[h, i, jj]
        C[h, jj] = s


NARROW = 16  # layers with fewer outputs keep their sums in registers (an action layer of 4 wheels)


@njit(cache=True)
def _layer(A, W, b, C, idx, n_heads, n_in, n_out, act):
    """``A[h, :n_out] = act(b[h] + sum_i A[h, i] W[h, i, :])`` for every head, the inputs added in order.

    Inputs that are exactly zero (a ReLU's inactive units, about half of them) are skipped: a skipped term adds
    ``+-0`` to a sum, which leaves it unchanged (up to the sign of an exactly-zero sum, which no later operation
    can tell apart), so the result is that of the full sum in the same order."""
    for h in range(n_heads):
        for j in range(n_out):
            C[h, j] = b[h, j]
    if n_out == 1:  # a per-wheel head's single output: the heads' sums side by side, in registers
        _dot_heads(A, W, C, n_heads, n_in)
    else:
        for h in range(n_heads):
            m = _nonzero_inputs(A[h], n_in, idx)
            if n_out < NARROW:
                _accumulate_narrow(A, W, C, idx, h, m, n_out)
            elif m == n_in:  # no zero input (a tanh layer): the same loop without the indirection
                _accumulate_dense(A, W, C, h, n_in, n_out)
            else:  # each input into all outputs, so the loop over outputs vectorises
                _accumulate_sparse(A, W, C, idx, h, m, n_out)
    _activate(A, C, n_heads, n_out, act)


@njit(cache=True)
def _forward_row(x, blob, A, C, idx, out):
    """One feature row ``x`` through every head's layers; head outputs side by side in ``out``.

    Each output starts at its bias and each input is added into all outputs in input order
    (``C[h, j] += A[h, i] W[h, i, j]`` for ``i = 0, 1, ...``): one fixed summation order, whatever the loop
    arrangement (vectorised over outputs, or several heads' single-output sums side by side), so no sum is ever
    reassociated. ``blob``: :func:`pack`; ``A``, ``C``: scratch (heads, width); ``idx``: scratch (width,)."""
    n_layers, t0 = int(blob[B_N_LAYERS]), int(blob[B_TABLE])
    n_heads = int(blob[t0])
    d = x.shape[0]
    for h in range(n_heads):
        for j in range(d):
            A[h, j] = x[j]
    for li in range(n_layers):
        r = t0 + li * META_COLS
        n_in, n_out, act, w0, b0 = int(blob[r + 1]), int(blob[r + 2]), int(blob[r + 3]), int(blob[r + 4]), int(
            blob[r + 5])
        W = blob[w0:w0 + n_heads * n_in * n_out].reshape((n_heads, n_in, n_out))
        b = blob[b0:b0 + n_heads * n_out].reshape((n_heads, n_out))
        _layer(A, W, b, C, idx, n_heads, n_in, n_out, act)
        d = n_out
    for h in range(n_heads):
        for j in range(d):
            out[h * d + j] = A[h, j]


@njit(cache=True)
def _to_action(y, blob):
    n_act, lo = y.shape[0], int(blob[B_BOUNDS])
    unscale = blob[B_UNSCALE] != 0.0
    for j in range(n_act):
        low, high = blob[lo + j], blob[lo + n_act + j]
        if unscale:
            y[j] = low + 0.5 * (y[j] + 1.0) * (high - low)
        else:
            y[j] = min(max(y[j], low), high)


# The kernel's one argument besides the rows (a numba call pays per argument): a float64 array of the settings,
# the action bounds, a table of META_COLS entries per layer (heads, inputs, outputs, activation code, offset of W,
# offset of b) and the weights. Integers up to 2**53 are exact in float64.
(B_N_LAYERS, B_SIGMA_RES, B_OBS_CLIP, B_UNSCALE, B_WIDTH, B_N_HEADS, B_BOUNDS, B_TABLE, B_HEADER) = range(9)


def pack(arrays: PolicyArrays) -> np.ndarray:
    """The :class:`PolicyArrays` as the kernels' one float64 array (see ``B_*``)."""
    n_act, n_layers = arrays.action_dim, len(arrays.layers)
    width = int(max(arrays.in_dim, *(W.shape[2] for W, _, _ in arrays.layers)))
    bounds = B_HEADER
    table = bounds + 2 * n_act
    off = table + n_layers * META_COLS
    meta, chunks = [], []
    for W, b, act in arrays.layers:
        meta += [W.shape[0], W.shape[1], W.shape[2], ACTIVATIONS.index(act), off, off + W.size]
        chunks += [np.ascontiguousarray(W, np.float64).ravel(), np.ascontiguousarray(b, np.float64).ravel()]
        off += W.size + b.size
    header = [n_layers, arrays.sigma_resolution, arrays.obs_clip, float(arrays.output == "unscale"), width,
              arrays.n_heads, bounds, table]
    return np.concatenate([np.array(header, np.float64), arrays.action_low, arrays.action_high,
                           np.array(meta, np.float64), *chunks])


@njit(cache=True)
def _scratch(blob):
    n_heads, width = int(blob[B_N_HEADS]), int(blob[B_WIDTH])
    AC = np.empty((2, n_heads, width))
    return AC[0], AC[1], np.empty(width, np.int64)


@njit(cache=True)
def act_rows(x, blob, out):
    """Actions ``out`` (n, n_act) of feature rows ``x`` (``flat`` features: the observation), float64
    arithmetic; ``blob``: :func:`pack`."""
    A, C, idx = _scratch(blob)
    row = np.empty(x.shape[1])
    for r in range(x.shape[0]):
        for j in range(x.shape[1]):
            row[j] = x[r, j]
        _forward_row(row, blob, A, C, idx, out[r])
        _to_action(out[r], blob)


@njit(cache=True)
def act_goal_rows(observation, achieved, desired, blob, out):
    """Actions of goal-env rows: the goal-error features (:func:`goal_error_features`, from the float64 values of
    the float32 observation), then the network."""
    A, C, idx = _scratch(blob)
    n, n_obs = observation.shape
    ach = np.empty((1, 9))
    des = np.empty((1, 9))
    ob = np.empty((1, n_obs))
    feats = np.empty((1, 3 + n_obs))
    for r in range(n):
        for j in range(9):
            ach[0, j] = achieved[r, j]
            des[0, j] = desired[r, j]
        for j in range(n_obs):
            ob[0, j] = observation[r, j]
        goal_error_features(ach, des, ob, blob[B_SIGMA_RES], blob[B_OBS_CLIP], feats)
        _forward_row(feats[0], blob, A, C, idx, out[r])
        _to_action(out[r], blob)


class CompiledPolicy:
    """``act(obs) -> action`` of a :class:`PolicyArrays` for a batch (n, ...) of observations, deterministic.

    :param arrays: the actor; ``obs`` of :meth:`act` is an array (n, in) for ``flat`` features, or a dict with
        ``observation``, ``achieved_goal``, ``desired_goal`` rows for ``goal_error``.
    """

    def __init__(self, arrays: PolicyArrays):
        self.arrays = arrays.validate()
        self._blob = pack(arrays)
        self.action_dim = arrays.action_dim
        self.in_dim = arrays.in_dim
        self._goal = arrays.features == "goal_error"

    @classmethod
    def from_file(cls, path: str | Path) -> CompiledPolicy:
        return cls(PolicyArrays.from_npz(path))

    @staticmethod
    def _rows(x) -> np.ndarray:
        """2-D C-contiguous float32 or float64 rows (the kernels read them into float64: all arithmetic is
        float64)."""
        if type(x) is np.ndarray and x.ndim == 2 and x.dtype.char in "fd" and x.flags.c_contiguous:
            return x  # the usual case, checked cheaply (this is on the per-step path of every closed loop)
        x = np.asarray(x)
        if x.ndim == 1:
            x = x[None]
        if x.dtype != np.float32 and x.dtype != np.float64:
            x = x.astype(np.float64)
        return x if x.flags.c_contiguous else np.ascontiguousarray(x)

    def act(self, obs) -> np.ndarray:
        """Deterministic actions (n, action_dim), float64."""
        if self._goal:
            ob, ach, des = self._rows(obs["observation"]), self._rows(obs["achieved_goal"]), self._rows(
                obs["desired_goal"])
            if (3 + ob.shape[1] != self.in_dim or ach.shape[1] != 9 or des.shape[1] != 9 or not
                    ob.shape[0] == ach.shape[0] == des.shape[0]):
                raise PolicyFileError(f"the policy reads rows of {self.in_dim - 3} observation entries and 9-entry "
                                      f"goals; this observation gives {ob.shape}, {ach.shape}, {des.shape}")
            out = np.empty((ob.shape[0], self.action_dim))
            act_goal_rows(ob, ach, des, self._blob, out)
            return out
        x = self._rows(obs)
        if x.shape[1] != self.in_dim:
            raise PolicyFileError(f"the policy reads {self.in_dim} features; this observation gives {x.shape[1]}")
        out = np.empty((x.shape[0], self.action_dim))
        act_rows(x, self._blob, out)
        return out
