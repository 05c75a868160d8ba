"""``attitude-rl export``: an SB3 zip (or a run) to a data-only policy file (and ONNX)."""

from __future__ import annotations

from pathlib import Path

import typer

from attitude_rl.cli.common import (
    _distinct,
    _fail,
    _writable,
    app,
    console,
)


@app.command()
def export(
    source: Path = typer.Argument(..., help="an SB3 policy NAME.zip (with NAME.json) or a training run folder"),
    out: Path | None = typer.Option(None, "--out", help="policy file to write (default: NAME.npz beside it, or "
                                                         "RUN/policy.npz)"),
    onnx: Path | None = typer.Option(None, "--onnx", help="also write the same observation -> action map as ONNX"),
) -> None:
    """Write a data-only policy file (.npz arrays + .json manifest) from an SB3 policy, reading only its weights
    (nothing in the zip is unpickled); optionally an ONNX model of it."""
    from attitude_rl.agents.export import export_path, export_policy
    from attitude_rl.policy.compiled import PolicyFileError
    from attitude_rl.policy.manifest import PolicyError

    _writable(out, "--out")
    _writable(onnx, "--onnx")
    dest = export_path(source, out)
    src = Path(source)
    zip_path, man_path = (src / "model.zip", src / "manifest.json") if src.is_dir() else (src, src.with_suffix(".json"))
    if out is not None and Path(out).suffix not in ("", ".npz"):
        _fail(f"--out {out}: a policy file is NAME.npz (its manifest NAME.json is written beside it)")
    # the policy file's manifest may update the source's own (NAME.zip -> NAME.npz + NAME.json): not a clash
    _distinct({"SOURCE": zip_path, "SOURCE's manifest": man_path}, {"--out": dest, "--onnx": onnx})
    _distinct({"SOURCE": zip_path}, {"the manifest of --out": dest.with_suffix(".json"), "--onnx": onnx})
    try:
        man = export_policy(source, out, onnx)
    except (PolicyError, PolicyFileError, FileNotFoundError) as exc:
        _fail(str(exc))
    except ImportError as exc:
        _fail(f"--onnx needs the onnx extra (pip install onnx onnxruntime): {exc}")
    pf = man["policy_file"]
    console.print(f"policy file written: {dest} (sha256 {pf['sha256'][:16]}...), manifest {dest.with_suffix('.json')}"
                  + (f", ONNX {onnx}" if onnx else ""))
