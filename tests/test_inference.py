"""Data-only policy files and the deterministic compiled forward pass: parity with torch and ONNX, identical
bytes run to run and under switches that imitate another CPU, and no code run from a policy file."""

import io
import json
import os
import pickle
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT
from typer.testing import CliRunner

from attitude_rl.agents.export import export_policy
from attitude_rl.agents.trusted import TorchActor, load_trusted_zip
from attitude_rl.cli import app
from attitude_rl.experiments.evaluate import LEARNED, policy_file
from attitude_rl.policy.compiled import CompiledPolicy, PolicyArrays, PolicyFileError, file_sha256
from attitude_rl.policy.flight import PolicyController, load_actor
from attitude_rl.policy.manifest import PolicyError

SHIPPED_ZIPS = ROOT / "policies"


def _random_obs(actor, n, rng):
    if not actor.goal:
        return rng.uniform(-1.5, 1.5, (n, 6)).astype(np.float32)
    obs = {"observation": rng.uniform(-1.5, 1.5, (n, 7)).astype(np.float32),
           "achieved_goal": rng.uniform(-0.6, 0.6, (n, 9)).astype(np.float32),
           "desired_goal": rng.uniform(-0.6, 0.6, (n, 9)).astype(np.float32)}
    # fine pointing: errors of 1e-5 rad, where the asinh scaling is linear
    obs["achieved_goal"][: n // 4, 3:6] = obs["desired_goal"][: n // 4, 3:6] + rng.normal(0, 1e-5, (n // 4, 3))
    return obs


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """Each shipped SB3 zip exported afresh (and the trusted torch model it came from)."""
    d = tmp_path_factory.mktemp("exported")
    out = {}
    for algo in LEARNED:
        src = SHIPPED_ZIPS / f"{algo}.zip"
        (d / f"{algo}.zip").write_bytes(src.read_bytes())
        (d / f"{algo}.json").write_text(src.with_suffix(".json").read_text())
        export_policy(d / f"{algo}.zip", onnx=d / f"{algo}.onnx")
        out[algo] = d
    return d


def test_rational_tanh_is_tanh_to_1e_10_and_odd():
    from numba import njit

    from attitude_rl.policy.compiled import tanh_rational

    @njit
    def apply(x):
        out = np.empty_like(x)
        for i in range(x.shape[0]):
            out[i] = tanh_rational(x[i])
        return out

    x = np.concatenate([np.linspace(-40, 40, 800_001), np.geomspace(1e-300, 1, 2001)])
    y = apply(x)
    assert np.abs(y - np.tanh(x)).max() < 1e-10
    assert np.array_equal(apply(-x), -y)  # odd, exactly
    assert np.abs(y).max() <= 1.0
    small = np.geomspace(1e-300, 1e-9, 100)
    assert np.array_equal(apply(small), small)  # tanh(x) = x to double precision there


def _input_ordered_forward(layers, row, head):
    """Reference: each output starts at its bias, every input added in order, plain Python floats."""
    a = [float(v) for v in row]
    for W, b, act in layers:
        c = [float(b[head, j]) for j in range(W.shape[2])]
        for i, ai in enumerate(a):
            for j in range(W.shape[2]):
                c[j] = c[j] + ai * float(W[head, i, j])
        a = [max(v, 0.0) for v in c] if act == "relu" else [float(np.tanh(v)) for v in c] if act == "tanh" else c
    return a


@pytest.mark.parametrize("widths", [(6, 256, 256, 4), (5, 40, 17, 3), (9, 7, 1)])
@pytest.mark.parametrize("heads", [1, 3])
def test_compiled_forward_is_the_input_ordered_sum_bit_for_bit(widths, heads):
    """The compiled pass skips zero inputs (half a ReLU layer) and keeps narrow layers' sums in registers; its
    result is still, bit for bit, a plain loop that adds every input in order (ReLU networks with many exact
    zeros, in the input too); with tanh layers it is that loop to the rational tanh's 1e-10."""
    rng = np.random.default_rng(7)
    for acts in (("relu", "relu", "identity"), ("tanh", "relu", "tanh")):
        layers = tuple((rng.normal(0, 1 / np.sqrt(n_in), (heads, n_in, n_out)), rng.normal(0, 0.3, (heads, n_out)),
                        acts[k] if k < len(widths) - 2 else acts[-1])
                       for k, (n_in, n_out) in enumerate(zip(widths[:-1], widths[1:], strict=True)))
        n_act = heads * widths[-1]
        arrays = PolicyArrays("flat", layers, "clip", -1e9 * np.ones(n_act), 1e9 * np.ones(n_act))
        x = rng.normal(0, 1, (64, widths[0]))
        x[:, ::3] = 0.0
        got = CompiledPolicy(arrays).act(x)
        for r in range(0, 64, 9):
            want = np.array([v for h in range(heads) for v in _input_ordered_forward(layers, x[r], h)])
            if "tanh" in acts:
                assert np.abs(got[r] - want).max() < 1e-9
            else:
                assert np.array_equal(got[r], want), (acts, r)


@pytest.mark.parametrize("algo", LEARNED)
def test_compiled_forward_equals_torch(exported, algo):
    """float64 compiled pass vs SB3's float32 torch policy on random observations: 1e-5."""
    torch_actor = TorchActor(load_trusted_zip(exported / f"{algo}.zip", algo))
    compiled = CompiledPolicy.from_file(exported / f"{algo}.npz")
    obs = _random_obs(torch_actor, 256, np.random.default_rng(7))
    a_t, a_c = torch_actor.act(obs), compiled.act(obs)
    assert a_c.shape == (256, 4) and a_c.dtype == np.float64
    np.testing.assert_allclose(a_c, a_t, atol=1e-5, rtol=0)
    assert np.ptp(a_c) > 0.1  # not a constant output


@pytest.mark.parametrize("algo", LEARNED)
def test_onnx_equals_compiled(exported, algo):
    ort = pytest.importorskip("onnxruntime")
    compiled = CompiledPolicy.from_file(exported / f"{algo}.npz")
    sess = ort.InferenceSession(str(exported / f"{algo}.onnx"), providers=["CPUExecutionProvider"])
    obs = _random_obs(type("A", (), {"goal": compiled.arrays.features == "goal_error"}), 128,
                      np.random.default_rng(3))
    feeds = obs if isinstance(obs, dict) else {"obs": obs}
    np.testing.assert_allclose(sess.run(None, feeds)[0], compiled.act(obs), atol=1e-5, rtol=0)


def test_shipped_policy_files_are_the_exports_of_the_shipped_zips(exported):
    for algo in LEARNED:
        a, b = PolicyArrays.from_npz(policy_file(algo)), PolicyArrays.from_npz(exported / f"{algo}.npz")
        for (Wa, ba, ka), (Wb, bb, kb) in zip(a.layers, b.layers, strict=True):
            np.testing.assert_array_equal(Wa, Wb)
            np.testing.assert_array_equal(ba, bb)
            assert ka == kb


def test_same_file_flown_twice_gives_identical_csv(tmp_path):
    sc = tmp_path / "short.yaml"
    sc.write_text((ROOT / "scenarios" / "paper.yaml").read_text().replace("duration_s: 8000", "duration_s: 300"))
    for i in (1, 2):
        res = CliRunner().invoke(app, ["evaluate", "-c", "td3hd", "-s", str(sc), "--csv", str(tmp_path / f"{i}.csv")])
        assert res.exit_code == 0, res.output
    assert (tmp_path / "1.csv").read_bytes() == (tmp_path / "2.csv").read_bytes()


class _Payload:
    """Unpickling this writes a marker file: proof that code from the policy file ran."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _poisoned_zip(tmp_path, marker, where: str):
    """The shipped TD3 zip with a pickle payload in its ``data`` entry (SB3's loader unpickles it) or in its
    ``policy.pth``."""
    import base64

    src = zipfile.ZipFile(SHIPPED_ZIPS / "td3.zip")
    out = tmp_path / f"evil-{where}.zip"
    with zipfile.ZipFile(out, "w") as z:
        for name in src.namelist():
            data = src.read(name)
            if name == "data" and where == "data":
                d = json.loads(data)
                d["observation_space"][":serialized:"] = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
                data = json.dumps(d).encode()
            if name == "policy.pth" and where == "policy.pth":
                buf = io.BytesIO()
                pickle.dump(_Payload(marker), buf)
                data = buf.getvalue()
            z.writestr(name, data)
    out.with_suffix(".json").write_text((SHIPPED_ZIPS / "td3.json").read_text())
    return out


@pytest.mark.parametrize("where", ["data", "policy.pth"])
def test_pickle_payload_in_a_zip_never_runs(tmp_path, where):
    marker = tmp_path / "pwned"
    evil = _poisoned_zip(tmp_path, marker, where)
    paper = str(ROOT / "scenarios" / "paper.yaml")
    res = CliRunner().invoke(app, ["evaluate", "-c", str(evil), "-s", paper])
    assert res.exit_code == 2 and "attitude-rl export" in res.output and "--trust-policy-file" in res.output
    assert "Traceback" not in res.output
    res = CliRunner().invoke(app, ["export", str(evil)])
    assert not marker.exists(), "code from the policy file ran"
    if where == "data":  # the weights are intact: the export reads only them, and the export flies
        assert res.exit_code == 0, res.output
        actor, _ = load_actor(evil.with_suffix(".npz"))
        assert actor.act(np.zeros((1, 6), np.float32)).shape == (1, 4)
    else:  # torch's weights-only reader refuses the pickled object
        assert res.exit_code == 2 and "not a plain state dict" in res.output
    assert not marker.exists()
    if where == "data":  # the payload is live: SB3's own loader, asked for explicitly, runs it
        short = tmp_path / "short.yaml"
        short.write_text(Path(paper).read_text().replace("duration_s: 8000", "duration_s: 5"))
        CliRunner().invoke(app, ["evaluate", "-c", str(evil), "-s", str(short), "--trust-policy-file"])
        assert marker.exists()


def test_bad_policy_files_are_refused(tmp_path):
    good = policy_file("td3")
    cases = {
        "not-a-zip.npz": b"hello",
        "pickled.npz": None,  # an object array: needs allow_pickle
    }
    for name, data in cases.items():
        p = tmp_path / name
        if data is None:
            np.savez(p, format=np.array(["x", 1], dtype=object))
        else:
            p.write_bytes(data)
        p.with_suffix(".json").write_text(good.with_suffix(".json").read_text())
        with pytest.raises(PolicyError):
            load_actor(p)
    d = dict(np.load(good, allow_pickle=False))
    for key, value in (("format", np.array("something-else")), ("act0", np.array("gelu")),
                       ("W1", np.zeros((1, 3, 3))), ("n_layers", np.array(99))):
        bad = tmp_path / f"bad-{key}.npz"
        np.savez(bad, **{**d, key: value})
        with pytest.raises(PolicyFileError, match=key.rstrip("01") if key != "W1" else "layer 1"):
            PolicyArrays.from_npz(bad)
    arr = PolicyArrays.from_npz(good)
    # a file that does not belong to its manifest
    other = tmp_path / "td3.npz"
    arr.to_npz(other)
    man = json.loads(good.with_suffix(".json").read_text())
    man["policy_file"]["sha256"] = "0" * 64
    other.with_suffix(".json").write_text(json.dumps(man))
    with pytest.raises(PolicyError, match="sha256"):
        load_actor(other)


def _with_manifest(path: Path, arrays_of: Path) -> Path:
    """``path``'s manifest: that of ``arrays_of`` with ``path``'s sha256 (a crafted file that passes the check)."""
    man = json.loads(arrays_of.with_suffix(".json").read_text())
    man["policy_file"]["sha256"] = file_sha256(path)
    path.with_suffix(".json").write_text(json.dumps(man))
    return path


def test_policy_settings_that_would_be_reinterpreted_are_refused(tmp_path):
    """A NaN or negative observation clip (the clip then lets everything through, or flips every feature) and
    action bounds other than the env's -1..1 (the action layer would map them to other torques): refused,
    naming the key, even with a manifest that matches the file."""
    from attitude_rl.config import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "paper.yaml")
    for algo, key, value, words in (("td3hd", "obs_clip", np.array(np.nan), "obs_clip"),
                                    ("td3hd", "obs_clip", np.array(-1.0), "obs_clip"),
                                    ("td3hd", "obs_clip", np.array(3.0), "obs_clip"),
                                    ("td3", "action_low", np.full(4, -1e308), "action bounds"),
                                    ("td3", "action_high", np.full(4, np.inf), "action bounds")):
        good = policy_file(algo)
        d = dict(np.load(good, allow_pickle=False))
        bad = tmp_path / f"{algo}-{key}.npz"
        np.savez(bad, **{**d, key: value})
        with pytest.raises(PolicyError, match=words):
            PolicyController.from_file(_with_manifest(bad, good), sc)


def test_policy_whose_action_overflows_is_stopped_with_the_time(tmp_path):
    """Finite weights whose sums overflow (inf - inf = NaN): the flight software refuses the action, naming the
    time and the spacecraft, before it reaches a wheel."""
    from attitude_rl.experiments.simulate import run_closed_loop

    good = policy_file("td3")
    d = dict(np.load(good, allow_pickle=False))
    bad = tmp_path / "overflow.npz"
    np.savez(bad, **{**d, "W0": d["W0"] * 1e300, "W1": d["W1"] * 1e300})
    short = tmp_path / "short.yaml"
    short.write_text((ROOT / "scenarios" / "paper.yaml").read_text().replace("duration_s: 8000", "duration_s: 5"))
    from attitude_rl.config import load_scenario

    sc = load_scenario(short)
    with pytest.raises(PolicyError, match=r"not finite .* at t = 0.000 s in spacecraft 0"):
        run_closed_loop(sc, PolicyController.from_file(_with_manifest(bad, good), sc))


def test_npz_declaring_huge_arrays_is_refused_before_allocation(tmp_path):
    """A small .npz whose .npy header declares 3.2 GB (numpy would allocate it before reading the data):
    refused from the header."""
    import io
    import zipfile

    d = dict(np.load(policy_file("td3"), allow_pickle=False))
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (1, 20000, 20000)})
    bomb = tmp_path / "bomb.npz"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for key, value in d.items():
            buf = io.BytesIO()
            np.save(buf, value)
            z.writestr(f"{key}.npy", header.getvalue() + bytes(1000) if key == "W0" else buf.getvalue())
    assert bomb.stat().st_size < 2**20  # the other layers: a normal policy file
    with pytest.raises(PolicyFileError, match="would take over"):
        PolicyArrays.from_npz(bomb)


SWITCHES = {"NUMBA_CPU_NAME": "haswell", "MKL_ENABLE_INSTRUCTIONS": "AVX2", "OPENBLAS_CORETYPE": "Prescott"}


@pytest.mark.parametrize("key", [pytest.param("NUMBA_CPU_NAME", marks=pytest.mark.slow),  # recompiles it all
                                 "MKL_ENABLE_INSTRUCTIONS", "OPENBLAS_CORETYPE"])
def test_policy_flown_under_other_cpu_switches_gives_identical_bytes(tmp_path, key):
    """Each switch changes a library's kernels as another CPU would (numba's code generation, MKL's and
    OpenBLAS's kernels); the flown trajectory, across the fault, stays the same to the last byte. numba's switch
    needs its own compile cache (every kernel compiled again, a minute or two): under ``-m slow``."""
    sc = tmp_path / "short.yaml"
    sc.write_text((ROOT / "scenarios" / "paper.yaml").read_text().replace("duration_s: 8000", "duration_s: 3030"))
    cli = [sys.executable, "-m", "attitude_rl.cli", "evaluate", "-c", "td3hd", "-s", str(sc), "--csv"]
    ref = tmp_path / "ref.csv"
    res = CliRunner().invoke(app, ["evaluate", "-c", "td3hd", "-s", str(sc), "--csv", str(ref)])
    assert res.exit_code == 0, res.output
    out = tmp_path / f"{key}.csv"
    env = {**os.environ, key: SWITCHES[key]}
    if key == "NUMBA_CPU_NAME":
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    proc = subprocess.run([*cli, str(out)], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes() == ref.read_bytes(), f"{key}={SWITCHES[key]} changed the trajectory"


def test_export_refuses_a_zip_whose_weights_unpack_too_large(tmp_path):
    import zipfile

    bomb = tmp_path / "bomb.zip"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED) as z, z.open("policy.pth", "w",
                                                                                   force_zip64=True) as fh:
        for _ in range(80):
            fh.write(bytes(2**20))  # 80 MiB of zeros, ~80 kB packed
    bomb.with_suffix(".json").write_text(policy_file("td3").with_suffix(".json").read_text())
    res = CliRunner().invoke(app, ["export", str(bomb)])
    assert res.exit_code == 2 and "unpacks to over" in res.output, res.output
    for name in ("no-pth.zip",):
        other = tmp_path / name
        with zipfile.ZipFile(other, "w") as z:
            z.writestr("data", "{}")
        other.with_suffix(".json").write_text(policy_file("td3").with_suffix(".json").read_text())
        res = CliRunner().invoke(app, ["export", str(other)])
        assert res.exit_code == 2 and "no policy.pth inside" in res.output and "plain state dict" not in res.output
