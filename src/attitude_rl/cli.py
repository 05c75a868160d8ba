"""``attitude-rl``: the one entry point. Bad input exits with code 2 and a message, never a traceback."""

from __future__ import annotations

import math
from enum import Enum
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table
from rich.text import Text

from attitude_rl.config import ScenarioError, load_scenario
from attitude_rl.config.scenario import CONTROLLER_KINDS
from attitude_rl.config.train import ALGOS, MAX_STEPS
from attitude_rl.resources import CONFIG_DIR

# the same output whatever the terminal: tables laid out for a fixed width (not COLUMNS, not tty or pipe),
# messages never wrapped; usage errors and help as plain text laid out for HELP_WIDTH columns (Typer's rich
# panels are laid out for the terminal, so one mistake read differently in another window)
WIDTH = 260
HELP_WIDTH = 100
app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  context_settings={"terminal_width": HELP_WIDTH, "max_content_width": HELP_WIDTH},
                  help="Fault-tolerant spacecraft attitude control: truth model, classical and RL controllers.")


def shown(text) -> str:
    """User text (a scenario name, a path) as it may reach the terminal: control characters (escape sequences,
    carriage returns) written as visible escapes. Markup is never read from it: the consoles have markup off."""
    return "".join(c if c.isprintable() or c == "\n" else c.encode("unicode_escape").decode("ascii")
                   for c in str(text))


class PlainConsole(Console):
    """A rich console that reads no markup and shows every string through :func:`shown` (the one helper for
    what the CLI echoes: a name with ``[/]`` is printed as written, an escape sequence as ``\x1b``)."""

    def render_str(self, text: str, **kwargs):
        return super().render_str(shown(text), **kwargs)


console = PlainConsole(width=WIDTH, soft_wrap=True, markup=False, highlight=False)
err_console = PlainConsole(stderr=True, width=WIDTH, soft_wrap=True, markup=False, highlight=False)


ControllerKind = Enum("ControllerKind", {k.replace("-", "_"): k for k in CONTROLLER_KINDS}, type=str)


_SIGNALLED: list[int] = []  # the signal that stopped the command, if any


def _on_sigterm(signum, frame) -> None:
    """SIGTERM (a scheduler, ``docker stop``, ``kill``) is handled as Ctrl-C: the same checkpoint or clean stop,
    then exit 143 (128 + 15) instead of 130."""
    _SIGNALLED.append(signum)
    raise KeyboardInterrupt


def _interrupted_code() -> int:
    import signal

    return 128 + signal.SIGTERM if signal.SIGTERM in _SIGNALLED else 130


@app.callback()
def _main() -> None:
    """Fault-tolerant spacecraft attitude control with deep reinforcement learning."""


def _fmt(x, unit: str = "", digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "not settled"
    return f"{x:.{digits}g}{unit}"


SUMMARY_COLUMNS = (("RMS pre (deg)", "rms_pre_deg"), ("RMS post (deg)", "rms_post_deg"),
                   ("max post (deg)", "max_post_deg"), ("settle post (s)", "settle_post_s"),
                   ("steady state (deg)", "steady_state_deg"), ("effort (N m s)", "effort_nms"),
                   ("torque TV (N m/s)", "torque_tv_nm_per_s"),
                   ("peak |Omega| (rpm)", "peak_wheel_speed_rpm"), ("detection delay (s)", "detection_delay_s"))


def summary_table(summaries, title: str, extra: dict[str, list[str]] | None = None) -> Table:
    """The pointing summary of each run, the same columns in ``simulate``, ``evaluate`` and ``paper``."""
    table = Table(title=title)
    for col in ("controller", *(c for c, _ in SUMMARY_COLUMNS), *(extra or {})):
        table.add_column(col, justify="right")
    for i, s in enumerate(summaries):
        table.add_row(s.controller, *(_fmt(getattr(s, k)) for _, k in SUMMARY_COLUMNS),
                      *(v[i] for v in (extra or {}).values()))
    return table


def _bold_column(fmt: str) -> TextColumn:
    """A progress-bar column in bold that reads no markup (task descriptions hold scenario names)."""
    return TextColumn(fmt, style="bold", markup=False)


def _say(kind: str, style: str, message: str) -> None:
    """A whole message on stderr: never wrapped, never read as rich markup."""
    err_console.print(Text.assemble((f"{kind}: ", style), shown(message)), soft_wrap=True, highlight=False)


def _fail(message: str) -> None:
    _say("error", "bold red", message)
    raise typer.Exit(code=2)


def _writable(path: Path | None, option: str, folder: bool = False) -> None:
    """Exit 2 naming ``option`` unless a file can be written at ``path`` (into the folder ``path`` when
    ``folder``), checked before a run rather than after it; missing folders are created."""
    import tempfile

    if path is None:
        return
    from attitude_rl.files import special_file_kind

    where = Path(path) if folder else Path(path).parent
    if not folder and (kind := special_file_kind(path)) is not None:
        _fail(f"{option} {path}: is {kind}, not a regular file; left as it is (give a file path)")
    try:
        if not folder and Path(path).is_dir():
            raise IsADirectoryError(21, "is a folder")
        where.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=where):
            pass
    except OSError as exc:
        _fail(f"{option} {path}: cannot write there ({exc.strerror or exc})")


def _distinct(inputs: dict, outputs: dict) -> None:
    """Exit 2 if an output path (option -> path) is an input file or another output (the same file however
    written: links and relative paths resolved), before anything runs: the run would overwrite its input, or
    one output replace another while both are reported written."""
    import os

    seen: dict[str, str] = {}
    for option, path in [*inputs.items(), *outputs.items()]:
        if path is None:
            continue
        key = os.path.realpath(path)
        if key in seen:
            what = "an input" if seen[key] in inputs else "another output"
            _fail(f"{option} {path}: the same file as {seen[key]} ({what}); give each output its own file")
        seen[key] = option


def _figure_format(path: Path | None, option: str) -> None:
    """Exit 2 unless matplotlib can write a figure named ``path`` (its suffix names the format; none: PNG),
    checked before the run, not after it."""
    if path is None or not Path(path).suffix:
        return
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    formats = sorted(FigureCanvasAgg.get_supported_filetypes())
    if Path(path).suffix.lstrip(".").lower() not in formats:
        _fail(f"{option} {path}: matplotlib cannot write {Path(path).suffix!r} figures; allowed suffixes: "
              + ", ".join(f".{f}" for f in formats))


MAX_SEED = 2**32 - 1  # numpy's and SB3's seeds


def _seeds(values: list[str], option: str = "--seeds") -> list[int]:
    """Seeds from comma-separated or repeated ``values``, each a whole number in [0, 2**32 - 1], or exit 2."""
    out = []
    for v in _split(values):
        try:
            seed = int(v)
        except ValueError:
            _fail(f"{option}: whole numbers from 0 to {MAX_SEED} expected, got {v!r}")
        if not 0 <= seed <= MAX_SEED:
            _fail(f"{option}: whole numbers from 0 to {MAX_SEED} expected, got {seed}")
        if seed in out:  # the same cases counted twice, or one run folder trained twice
            _fail(f"{option}: seed {seed} given twice; give each once")
        out.append(seed)
    if not out:
        _fail(f"{option}: at least one seed expected")
    return out


def _scenario_path(path) -> Path:
    """``path``, or for a bare name such as ``paper.yaml`` that is no file here, the shipped scenario's path."""
    from attitude_rl.resources import SCENARIO_DIR, locate

    p = Path(path)
    if not p.exists() and str(p.parent) in (".", "scenarios"):
        p = locate(p, SCENARIO_DIR)
    return p


def _load(path):
    """The scenario file at :func:`_scenario_path` of ``path``, or exit 2 with the file, key and allowed
    values."""
    p = _scenario_path(path)
    try:
        return load_scenario(p)
    except ScenarioError as exc:
        _fail(str(exc))


@app.command()
def simulate(
    scenario: Path = typer.Argument(..., help="scenario YAML file"),
    controller: ControllerKind | None = typer.Option(None, "--controller", "-c",
                                                     help="override the scenario's controller.kind"),
    csv: Path | None = typer.Option(None, "--csv", help="write the telemetry CSV here"),
    plot: Path | None = typer.Option(None, "--plot",
                                      help="write a figure here (PNG; the suffix picks another: .svg, .pdf, ...)"),
) -> None:
    """Run SCENARIO in closed loop with a classical controller; print the pointing summary."""
    sc = _load(scenario)
    _run_and_report(sc, controller.value if controller is not None else sc.controller.kind, csv, plot,
                    inputs={"the scenario": _scenario_path(scenario)})


def axes_lost_to_faults(sc) -> str | None:
    """A sentence when the scenario's faults that take a wheel's torque (unresponsive, stuck) leave the wheels in use
    (backups switched in) unable to torque three axes: the controllers fly what those wheels can, and say so."""
    import numpy as np

    from attitude_rl.control.allocation import span_deficit
    from attitude_rl.control.classical import active_wheels

    failed = np.zeros(sc.wheels.n_wheels, bool)
    for f in sorted(sc.faults, key=lambda f: f.start_s):
        if f.kind in ("unresponsive", "stuck_torque") and f.end_s is None:
            failed[f.wheel] = True
            deficit = span_deficit(sc.wheels.gs_B, active_wheels(failed, list(sc.wheels.backup)))
            if deficit is not None:
                return (f"{sc.name}: from t = {f.start_s:g} s (faults.{sc.faults.index(f)}, wheel {f.wheel}) {deficit}:"
                        " the controllers fly the torque those wheels can give (least squares), the other axis drifts")
    return None


def _run_and_report(sc, kind: str, csv: Path | None, plot: Path | None, trust_zip: bool = False,
                    inputs: dict | None = None) -> None:
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import run_evaluation
    from attitude_rl.policy.manifest import PolicyError

    _distinct(inputs or {}, {"--csv": csv, "--plot": plot})
    _writable(csv, "--csv")
    _writable(plot, "--plot")
    _figure_format(plot, "--plot")

    duration = sc.simulation.duration_s
    with Progress(_bold_column("{task.description}"), BarColumn(), TextColumn("t = {task.completed:.0f} s"),
                  TimeRemainingColumn(), console=err_console, transient=True) as bar:
        task = bar.add_task(f"{sc.name} / {kind}", total=duration)
        try:
            ev = run_evaluation(kind, sc, progress=lambda t: bar.update(task, completed=t), trust_zip=trust_zip)
        except (PolicyError, SimulationDiverged, ValueError) as exc:
            _fail(str(exc))
    s, traj = ev.summary, ev.trajectory
    console.print(summary_table([s], title=f"{sc.name}: {ev.controller}, {duration:g} s"))
    if (lost := axes_lost_to_faults(sc)) is not None:
        _say("note", "yellow", lost)
    for e in traj.events:
        backup = f", backup RW{e['backup']} activated" if e["backup"] is not None else ""
        who = "oracle (told the truth)" if kind.endswith("-oracle") else "FDIR"
        console.print(f"{who}: RW{e['wheel']} declared failed at t = {e['t_s']:.1f} s{backup}")
    if s.false_alarms:
        console.print(f"false alarm: {s.false_alarms} declaration{'s' if s.false_alarms > 1 else ''} before the fault"
                      f"{'' if s.fault_time_s is None else f' at t = {s.fault_time_s:g} s'}, the first at t = "
                      f"{s.first_false_alarm_s:.1f} s")
    if s.detection_delay_s is not None:
        console.print(f"detection delay: {s.detection_delay_s:.1f} s after the fault at t = {s.fault_time_s:g} s")
    if csv is not None:
        console.print(f"CSV written: {traj.to_csv(csv)}")
    if plot is not None:
        traj.plot(plot)
        console.print(f"figure written: {plot}")


@app.command()
def evaluate(
    controller: str = typer.Option(..., "--controller", "-c",
                                   help="pd, pd-fdir, pd-oracle, pid-fdir, pid-oracle, a shipped policy (ppo, a2c, "
                                        "td3, td3hd) or a policy file NAME.npz (with NAME.json) or a training run "
                                        "folder"),
    scenario: Path = typer.Option(..., "--scenario", "-s", help="scenario YAML file"),
    csv: Path | None = typer.Option(None, "--csv", help="write the telemetry CSV here"),
    plot: Path | None = typer.Option(None, "--plot",
                                      help="write a figure here (PNG; the suffix picks another: .svg, .pdf, ...)"),
    trust_policy_file: bool = typer.Option(False, "--trust-policy-file",
                                           help="fly an SB3 NAME.zip as it is: SB3's loader unpickles it, which "
                                                "can run code from the file (prefer `attitude-rl export`)"),
) -> None:
    """Run one controller, classical or learned, on SCENARIO; same summary and CSV columns as simulate."""
    sc = _load(scenario)
    inputs = {"the scenario": _scenario_path(scenario)}
    if Path(controller).suffix in (".npz", ".json", ".zip"):
        inputs["--controller"] = Path(controller)
    _run_and_report(sc, controller, csv, plot, trust_zip=trust_policy_file, inputs=inputs)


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


Algo = Enum("Algo", {a: a for a in ALGOS}, type=str)  # the CLI's choices: the config's algorithm names
Selection = Enum("Selection", {"paper": "paper", "validation": "validation"}, type=str)
SELECT_HELP = ("how the shipped seed is chosen: paper (lowest post-fault RMS on the paper case) or validation "
               "(highest success on the campaign's tuning cases, seeds 100-102, never reported)")



@app.command()
def train(
    algo: Algo = typer.Option(..., "--algo", help="algorithm"),
    config: Path | None = typer.Option(None, "--config", help="training config YAML (default configs/ALGO.yaml)"),
    seed: int = typer.Option(0, "--seed", min=0, max=MAX_SEED),
    steps: int | None = typer.Option(None, "--steps", min=1, max=MAX_STEPS, help="total env steps (default: the "
                                                                                 "config's)"),
    out: Path | None = typer.Option(None, "--out", help="output folder (default runs/ALGO-sSEED)"),
    resume: bool = typer.Option(False, "--resume", help="continue from the latest checkpoint in OUT"),
    no_her: bool = typer.Option(False, "--no-her", help="TD3-HD ablation: no HER (plain env)"),
    no_dwc: bool = typer.Option(False, "--no-dwc", help="TD3-HD ablation: TD3's actor loss"),
    shared_actor: bool = typer.Option(False, "--shared-actor", help="TD3-HD ablation: one actor network"),
    no_redistribution: bool = typer.Option(False, "--no-redistribution", help="TD3-HD ablation: no eq. 7 layer"),
    scenario: Path | None = typer.Option(None, "--scenario", help="train for this scenario instead of the config's "
                                                                  "(the config otherwise as it is)"),
) -> None:
    """Train ALGO with TensorBoard logs, periodic evaluation on the config's own scenario and checkpoints."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.checkpoints import RunLocked
    from attitude_rl.experiments.train import TrainingInterrupted, run_training
    from attitude_rl.policy.manifest import Ablations

    config = config or CONFIG_DIR / f"{algo.value}.yaml"
    try:
        cfg = load_train_config(config)
    except ScenarioError as exc:
        _fail(str(exc))
    if cfg.algo != algo.value:
        _fail(f"{config}: algo is {cfg.algo!r} but --algo {algo.value} was given")
    if scenario is not None:
        from attitude_rl.experiments.sweep import with_scenario

        cfg = with_scenario(cfg, _scenario_option(scenario))
    out = out or Path("runs") / f"{algo.value}-s{seed}"
    _writable(out, "--out", folder=True)
    ablations = Ablations(no_her=no_her, no_dwc=no_dwc, shared_actor=shared_actor,
                          no_redistribution=no_redistribution)
    if algo.value != "td3hd" and any(ablations.__dict__.values()):
        _fail("--no-her, --no-dwc, --shared-actor and --no-redistribution apply to --algo td3hd only")
    _task_check_or_fail(cfg, config, ablations)
    try:
        manifest = run_training(cfg, out, seed=seed, steps=steps, resume=resume, ablations=ablations,
                                config_file=str(config))
    except TrainingInterrupted as exc:
        _say("interrupted", "yellow", f"{exc}; continue with --resume")
        raise typer.Exit(code=_interrupted_code()) from None
    except SimulationDiverged as exc:
        _fail(f"the training simulation diverged: {exc}; the checkpoints in {out} are kept (--resume)")
    except (FileNotFoundError, ScenarioError, TypeError, ValueError, RunLocked) as exc:
        _fail(str(exc))
    for skipped in manifest.get("skipped_checkpoints", []):
        _say("warning", "yellow", f"--resume skipped {skipped['file']}: {skipped['reason']}")
    ev = manifest["eval"]
    console.print(f"{algo.value}: {manifest['num_timesteps']} steps in {manifest['wall_time_s']:.1f} s -> {out}")
    asked = steps or cfg.training.steps
    if manifest["num_timesteps"] != asked:  # said, not silently: steps come in batches of the parallel episodes
        _say("note", "yellow", f"{asked} steps asked, {manifest['num_timesteps']} in the run (steps come in "
                               f"batches of the config's {cfg.n_envs} parallel episodes)")
    console.print("evaluation on the fault case: " + ", ".join(f"{k} = {v:.4g}" for k, v in ev.items()))


def _task_check_or_fail(cfg, config_path, ablations=None) -> None:
    """Refuse (exit 2, the returns in the message) a training config whose task pays a degenerate policy at least
    as much as the reference controller (``check-task``)."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.task_check import check_train_config
    from attitude_rl.policy.manifest import Ablations

    try:
        check = check_train_config(cfg, source=config_path, ablations=ablations or Ablations())
    except SimulationDiverged as exc:
        _fail(f"{config_path}: the task's simulation diverged in the task check: {exc}; nothing was trained")
    except (ScenarioError, ValueError) as exc:
        _fail(f"{config_path}: {exc}")
    if not check.passed:
        _fail(check.message() + "; nothing was trained (see `attitude-rl check-task --config FILE`)")
    console.print(check.message(), highlight=False, markup=False)


def _task_checks_or_fail(runs) -> None:
    """:func:`_task_check_or_fail` of each config of a sweep's runs, once each, before Ray or any run starts."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.sweep import with_scenario

    for cfg_path, scenario in dict.fromkeys((r.config, r.scenario) for r in runs):
        _task_check_or_fail(with_scenario(load_train_config(cfg_path), scenario), cfg_path)


TaskReward = Enum("TaskReward", {"own": "own", "paper": "paper", "fine_pointing": "fine_pointing", "both": "both"},
                  type=str)
TaskReference = Enum("TaskReference", {r.replace("-", "_"): r for r in ("best", "pd", "pid-fdir", "pd-rate-limited")},
                     type=str)


def _trained_policies(paths: list[Path], sc) -> dict:
    """``--policy`` of check-task: name -> actor of each policy, refused (exit 2) when it is not a policy file or
    was trained on another observation or action than the task's."""
    from attitude_rl.experiments.task_check import load_policy
    from attitude_rl.policy.manifest import PolicyError

    trained = {}
    _same_file_twice(paths, "--policy", "it would be flown twice")
    for p in paths:
        try:
            actor, mismatch = load_policy(p, sc)
        except PolicyError as exc:
            _fail(f"--policy: {exc}")
        if mismatch:
            _fail(f"--policy {p}: not trained on this task's observation and action ({'; '.join(mismatch)}); fly "
                  "it on the config it was trained with")
        trained[str(p)] = actor
    return trained


@app.command("check-task")
def check_task(
    config: Path = typer.Option(..., "--config", help="training config YAML (or a scenario file: its env section)"),
    reward: TaskReward = typer.Option(TaskReward.own, "--reward",
                                      help="the reward to fly: the config's own, paper, fine_pointing or both"),
    episodes: int = typer.Option(64, "--episodes", min=1, max=4096, help="sampled training episodes"),
    seed: int = typer.Option(0, "--seed", min=0, max=MAX_SEED, help="seed of the episodes"),
    reference: TaskReference = typer.Option(TaskReference.best, "--reference",
                                            help="controller the degenerate policies are held against (best: the "
                                                 "best of pd, pid-fdir and, for direct torque, pd-rate-limited)"),
    policy: list[Path] = typer.Option([], "--policy",
                                      help="a trained policy (NAME.npz with NAME.json, or a training run folder) "
                                           "to fly on the same episodes beside them, deterministically: how much "
                                           "of the reference's margin it captured; repeatable; not part of the "
                                           "verdict"),
    scenario: Path | None = typer.Option(None, "--scenario",
                                         help="check the training config's task on this scenario's vehicle instead "
                                              "of the config's (as train --scenario trains it)"),
) -> None:
    """Does the task reward control? Fly a reference controller and degenerate policies (zero action, full torque
    in every sign pattern, null-space spin-up, uniform random) over the same training episodes; exit 2 if any
    degenerate policy earns at least the reference's return. With --policy, trained policies beside them."""

    from attitude_rl.config.loading import read_yaml
    from attitude_rl.config.train import load_train_config
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.task_check import check_scenario, train_config_scenario

    try:  # the one bounded reader: size, encoding, duplicate keys, aliases (a 50 MB file is refused at once)
        raw = read_yaml(config, "training config") if config.is_file() else None
    except ScenarioError as exc:
        _fail(str(exc))
    is_train = isinstance(raw, dict) and "algo" in raw
    override = _scenario_option(scenario)
    if override is not None and not is_train:
        _fail(f"--scenario {scenario}: replaces a training config's scenario; {config} is a scenario file")
    kinds = ["paper", "fine_pointing"] if reward.value == "both" else [None if reward.value == "own" else
                                                                        reward.value]
    failed = False
    for kind in kinds:
        try:
            if is_train or not config.is_file():
                from attitude_rl.experiments.sweep import with_scenario

                sc = train_config_scenario(with_scenario(load_train_config(config), override), reward=kind)
            else:
                sc = _load(config)
                if kind is not None:
                    sc = sc.model_copy(update={"env": sc.env.model_validate(
                        {**sc.env.model_dump(), "reward": {"kind": kind}})})
            check = check_scenario(sc, episodes, seed, source=str(config), reference=reference.value,
                                   policies=_trained_policies(policy, sc))
        except ScenarioError as exc:
            _fail(str(exc))
        except SimulationDiverged as exc:
            _fail(f"{config}: the task's simulation diverged: {exc}")
        except ValueError as exc:
            _fail(f"{config}: {exc}")
        t = Table(title=f"task check: {config} ({check.reward} reward, {episodes} episodes, seed {seed})")
        cols = ("policy", "role", "mean return", "median steps", "lost control") + (
            ("captured",) if check.trained else ())
        for col in cols:
            t.add_column(col, justify="right")
        ref = check.reference.mean_return
        for r in sorted(check.returns, key=lambda r: -r.mean_return):
            style = "red" if r.role == "degenerate" and r.mean_return >= ref else "cyan" if r.role == "trained" \
                else None
            row = [Text(r.name), r.role, f"{r.mean_return:.5g}", f"{r.median_steps:g}", f"{r.lost_fraction:.0%}"]
            if check.trained:  # of the reference's margin over the best degenerate policy
                row.append(f"{check.captured(r):.0%}" if r.role != "degenerate" else "")
            t.add_row(*row, style=style)
        console.print(t)
        console.print(check.message(), highlight=False, markup=False)
        failed |= not check.passed
    if failed:
        raise typer.Exit(code=2)


@app.command()
def ship(
    algo: Algo = typer.Option(..., "--algo", help="algorithm of the runs"),
    runs: list[Path] = typer.Argument(..., help="training run folders (one per seed)"),
    policies: Path | None = typer.Option(None, "--policies",
                                         help="destination (default, in a source checkout only: its policies/)"),
    select: Selection = typer.Option(Selection.paper, "--select", help=SELECT_HELP),
    with_seeds: bool = typer.Option(False, "--with-seeds",
                                    help="also every seed's policy as POLICIES/seeds/ALGO-sSEED.npz + .json"),
) -> None:
    """Evaluate each seed's run on the scenario it trained for; ship the best as policies/ALGO.npz + ALGO.json."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import POLICY_DIR
    from attitude_rl.experiments.ship import ship as ship_runs
    from attitude_rl.policy.manifest import PolicyError
    from attitude_rl.resources import IN_CHECKOUT

    if policies is None and not IN_CHECKOUT:
        _fail(f"--policies: give the destination folder; the default is the installed package's own {POLICY_DIR}, "
              "whose shipped policies `evaluate` and `paper` fly (ship into it from a source checkout)")
    _writable(policies or POLICY_DIR, "--policies", folder=True)
    dest = Path(policies or POLICY_DIR)
    inputs = {f"{r}/{name}": Path(r) / name for r in runs for name in ("policy.npz", "model.zip", "policy.json",
                                                                        "manifest.json")}
    outputs = {f"--policies {dest}/{algo.value}{ext}": dest / f"{algo.value}{ext}" for ext in (".npz", ".zip", ".json")}
    _distinct(inputs, outputs)  # shipping a run onto its own files would replace what it reads
    try:
        man = ship_runs(algo.value, runs, None, policies or POLICY_DIR, select.value, with_seeds=with_seeds)
    except (PolicyError, ValueError, FileNotFoundError, SimulationDiverged) as exc:
        _fail(str(exc))
    for e in man["seeds"]:
        v = e.get("validation")
        console.print(f"seed {e['seed']}: RMS post {_fmt(e['metrics']['rms_post_deg'])} deg, "
                      f"RMS pre {_fmt(e['metrics']['rms_pre_deg'])} deg"
                      + (f"; tuning cases: success {v['success_rate']:.3f}, RMS post over the "
                         f"{v['cases_solved_by_every_seed']} solved by every seed "
                         f"{_fmt(v['rms_post_mean_deg_solved_by_every_seed'])} deg" if v else "")
                      + f" ({e['run']})")
    console.print(f"shipped seed {man['seed']} -> {(policies or POLICY_DIR) / (algo.value + '.npz')}")


@app.command()
def sweep(
    algos: list[str] = typer.Option(["td3hd", "td3"], "--algos", help="algorithms (comma-separated or repeated)"),
    seeds: list[str] = typer.Option(["0", "1", "2"], "--seeds", help="training seeds (comma-separated or repeated)"),
    steps: int | None = typer.Option(None, "--steps", min=1, max=MAX_STEPS,
                                     help="env steps per run (default: the config's)"),
    config: Path | None = typer.Option(None, "--config",
                                       help="training config file (a sweep of one algorithm) or a folder of ALGO.yaml "
                                            "files"),
    out: Path = typer.Option(Path("runs"), "--out", help="folder of the runs (OUT/ALGO-sSEED)"),
    address: str | None = typer.Option(None, "--address", help="Ray cluster address (default: local Ray)"),
    policies: Path | None = typer.Option(None, "--policies", help="ship into this folder (default: OUT/policies)"),
    ship_runs: bool = typer.Option(True, "--ship/--no-ship", help="ship each algorithm's best seed at the end"),
    select: Selection = typer.Option(Selection.paper, "--select", help=SELECT_HELP),
    scenario: Path | None = typer.Option(None, "--scenario", help="train every run for this scenario instead of the "
                                                                  "configs' (the configs otherwise as they are)"),
) -> None:
    """Train algorithms x seeds as Ray tasks (one core each), resumable: a rerun skips finished runs and resumes
    unfinished ones from their checkpoints; then ship each algorithm's best seed."""
    from rich.live import Live

    from attitude_rl.experiments.checkpoints import RunLock, RunLocked
    from attitude_rl.experiments.sweep import plan, run_sweep, ship_all
    from attitude_rl.experiments.workers import RayUnavailable

    names = _names(algos, "--algos")
    for a in names:
        if a not in ALGOS:
            _fail(f"--algos: unknown algorithm {a!r}; allowed: {', '.join(ALGOS)}")
    _writable(out, "--out", folder=True)
    _writable(policies, "--policies", folder=True)
    seed_list = _seeds(seeds)
    try:
        runs = plan(names, seed_list, out, steps, config, _scenario_option(scenario))
    except ValueError as exc:
        _fail(f"--config: {exc}")
    except ScenarioError as exc:
        _fail(str(exc))
    _task_checks_or_fail(runs)

    def table(progress) -> Table:
        t = Table(title=f"sweep: {len(runs)} runs into {out}")
        for col in ("run", "state", "steps", "env-steps/s", "eval RMS post (deg)"):
            t.add_column(col, justify="right")
        for r, p in zip(runs, progress, strict=True):
            t.add_row(r.name, p["state"], f"{p['steps']:,}/{p['total']:,}", _fmt(p.get("env_steps_per_s")),
                      _fmt(p.get("eval_rms_post_fault_deg")))
        return t

    with Live(console=err_console, auto_refresh=False) as live:
        try:
            with RunLock(out, "a sweep"):  # (each run's folder is locked by its training task too)
                final = run_sweep(runs, address, on_progress=lambda rs, pr: live.update(table(pr), refresh=True))
        except (RayUnavailable, RunLocked) as exc:
            _fail(str(exc))
        except KeyboardInterrupt:
            _say("interrupted", "yellow", f"checkpoints are in {out}/*/checkpoints; rerun the same command to resume")
            raise typer.Exit(code=_interrupted_code()) from None
    console.print(table(final))
    if ship_runs:
        for algo, man in ship_all(runs, policies or out / "policies", selection=select.value).items():
            console.print(f"{algo}: shipped seed {man['seed']} -> {(policies or out / 'policies') / (algo + '.npz')}")


def _scenario_option(scenario: Path | None) -> str | None:
    """``--scenario`` of train and sweep: the scenario file's path (a shipped one by its bare name), validated."""
    if scenario is None:
        return None
    _load(scenario)
    return str(_scenario_path(scenario))


def _split(values: list[str]) -> list[str]:
    return [v.strip() for item in values for v in item.split(",") if v.strip()]


def _names(values: list[str], option: str) -> list[str]:
    """The comma-separated or repeated entries of ``option``, or exit 2 if there are none or one is given twice
    (a campaign would count its cases twice, a sweep train one run folder twice)."""
    names = _split(values)
    if not names:
        _fail(f"{option}: at least one entry expected")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        _fail(f"{option}: {', '.join(twice)} given twice; give each once")
    return names


MAX_CAMPAIGN_RUNS = 100_000  # cases per seed (each flown by every controller); 100 take minutes on two cores


def _same_file_twice(paths, option: str, why: str) -> None:
    """Exit 2 if two of ``paths`` are one file (a link, ``./x`` beside ``x``, an absolute path: resolved)."""
    import os

    seen: dict[str, str] = {}
    for p in paths:
        key = os.path.realpath(p)
        if key in seen:
            _fail(f"{option}: {p} and {seen[key]} are the same file ({why}); give each once")
        seen[key] = str(p)


def _campaign_names(controllers: list[str], scenarios: list[Path], success_window_s: float):
    """The campaign's controllers and scenario paths (as its cases read them), or exit 2."""
    from attitude_rl.experiments.evaluate import SHIPPED, controller_names, policy_file

    ctrls = _names(controllers, "--controllers")
    files = [str(_scenario_path(p)) for p in _names([str(s) for s in scenarios], "--scenarios")]
    _same_file_twice(files, "--scenarios", "its cases would count twice")
    if not (math.isfinite(success_window_s) and success_window_s > 0):
        _fail(f"--success-window-s: a positive number of seconds expected, got {success_window_s:g}")
    for c in ctrls:
        if c not in controller_names() and not c.endswith(".npz"):
            _fail(f"--controllers: unknown controller {c!r}; allowed: {', '.join(controller_names())} or NAME.npz")
        if (c in SHIPPED and not policy_file(c).exists()) or (c.endswith(".npz") and not Path(c).exists()):
            _fail(f"--controllers: no policy file for {c!r}")
    return ctrls, files


@app.command()
def campaign(
    controllers: list[str] = typer.Option(["pd", "pd-fdir", "pid-fdir", "pid-oracle", "td3hd"], "--controllers",
                                          help="controllers (comma-separated or repeated)"),
    scenarios: list[Path] = typer.Option(..., "--scenarios", help="scenario files (comma-separated or repeated)"),
    seeds: list[str] = typer.Option(["0"], "--seeds", help="Monte Carlo seeds (comma-separated or repeated)"),
    runs: int = typer.Option(100, "--runs", min=1, max=MAX_CAMPAIGN_RUNS,
                             help="Monte Carlo cases; every controller flies each"),
    address: str | None = typer.Option(None, "--address", help="Ray cluster address (default: local Ray)"),
    out: Path = typer.Option(Path("out/campaign"), "--out", help="output folder (campaign.csv, figure)"),
    duration_s: float | None = typer.Option(None, "--duration-s", help="horizon of each run (default: the "
                                                                        "scenario's)"),
    success_window_s: float = typer.Option(300.0, "--success-window-s",
                                           help="success: inside the requirement within this time after the fault, "
                                                "held"),
    requirement_deg: float = typer.Option(0.25, "--requirement-deg",
                                          help="pointing requirement of success (deg; the paper's 0.25); the summary "
                                               "also reports 0.25 and 0.01"),
) -> None:
    """Monte Carlo over random fault wheel, kind, time and initial attitude, as Ray tasks; resumable."""
    from attitude_rl.experiments.campaign import CampaignSpec, run_campaign

    ctrls, files = _campaign_names(controllers, scenarios, success_window_s)
    if not (math.isfinite(requirement_deg) and 0 < requirement_deg < 180):
        _fail(f"--requirement-deg: a pointing requirement above 0 and below 180 deg expected, got {requirement_deg:g}")
    scs = [_load(f) for f in files]
    if duration_s is not None:
        for f, sc in zip(files, scs, strict=True):
            try:
                sc.simulation.with_duration(duration_s)
            except ValueError as exc:
                _fail(f"--duration-s {duration_s:g} with {f}: {exc}")
    seed_list = tuple(_seeds(seeds))
    for option, given in (("--seeds", seed_list), ("--scenarios", files)):
        if runs < len(given):  # case k takes seeds[k % n] and scenarios[k % m]: the rest would never be flown
            _fail(f"--runs {runs}: fewer cases than the {len(given)} {option} given (case k takes entry k modulo "
                  f"{len(given)}): {', '.join(map(str, given[runs:]))} would never be flown; raise --runs to at "
                  f"least {len(given)} or give fewer")
    spec = CampaignSpec(tuple(ctrls), tuple(files), seed_list, runs, duration_s, success_window_s=success_window_s,
                        requirement_deg=requirement_deg)
    _writable(out, "--out", folder=True)
    rows = _resumable("campaign", "runs", lambda progress: run_campaign(spec, out, address, progress=progress),
                      f"finished runs are in {out / 'campaign.csv'}")
    _campaign_report(rows, ctrls, runs, files, out, success_window_s)


@app.command()
def tune(
    scenario: Path = typer.Option(..., "--scenario", "-s", help="scenario YAML file of the vehicle"),
    out: Path = typer.Option(..., "--out", help="the scenario written with the tuned controller.pid block"),
    controller: str = typer.Option("pid-fdir", "--controller", help="controller to tune: pid-fdir or pid-oracle"),
    seeds: list[str] = typer.Option(["100,101,102"], "--seeds", help="tuning seeds (never used for reporting)"),
    cases: int = typer.Option(24, "--cases", min=1, max=MAX_CAMPAIGN_RUNS, help="tuning cases"),
    check_seeds: list[str] = typer.Option(["200,201"], "--check-seeds",
                                          help="seeds of the check cases (derived vs tuned, not tuned on)"),
    check_cases: int = typer.Option(16, "--check-cases", min=1, max=MAX_CAMPAIGN_RUNS, help="check cases"),
    duration_s: float | None = typer.Option(None, "--duration-s", help="horizon of each case (default: the "
                                                                        "scenario's)"),
    address: str | None = typer.Option(None, "--address", help="Ray cluster address (default: this process)"),
) -> None:
    """Tune CONTROLLER's gains for the vehicle of SCENARIO on fault cases drawn around it, starting from the
    vehicle-derived defaults; write the scenario with the tuned block; print derived vs tuned on check cases.
    Resumable: the work is kept in OUT.tune/."""
    from attitude_rl.experiments.tune import TUNABLE, TuneSpec, run_tune, tuned_yaml

    if controller not in TUNABLE:
        _fail(f"--controller {controller!r}: tune tunes {', '.join(TUNABLE)}")
    path = _scenario_path(scenario)
    sc = _load(path)
    if duration_s is not None:
        try:
            sc.simulation.with_duration(duration_s)
        except ValueError as exc:
            _fail(f"--duration-s {duration_s:g} with {path}: {exc}")
    seed_list, check_list = tuple(_seeds(seeds)), tuple(_seeds(check_seeds, "--check-seeds"))
    if both := sorted(set(seed_list) & set(check_list)):
        _fail(f"--check-seeds {both} are also tuning seeds: the check must fly cases it did not tune on")
    work = out.with_name(out.name + ".tune")
    _distinct({"--scenario": path}, {"--out": out})
    _writable(out, "--out")
    import hashlib

    spec = TuneSpec(scenario=str(path), scenario_sha256=hashlib.sha256(path.read_bytes()).hexdigest(),
                    controller=controller, seeds=seed_list, cases=cases,
                    check_seeds=check_list, check_cases=check_cases, duration_s=duration_s)
    result = _resumable("tune", "candidates", lambda progress: run_tune(spec, work, sc, address, progress=progress),
                        f"finished candidates are in {work / 'tuning.csv'}")
    from attitude_rl.files import write_atomic

    command = (f"attitude-rl tune --scenario {scenario} --controller {controller} --seeds "
               f"{','.join(map(str, seed_list))} --cases {cases}")
    write_atomic(out, tuned_yaml(path.read_text(), result.written, command).encode())
    table = Table(title=f"{controller} on {sc.name}: {check_cases} check cases (seeds "
                        f"{','.join(map(str, check_list))}), not tuned on")
    for col in ("gains", "K_nm", "P_nms", "Ki", "integral_limit", "success 0.25 deg", "success 0.01 deg",
                "mean RMS post (deg)"):
        table.add_column(col, justify="right")
    for name, cand in (("derived", result.derived), ("tuned", result.tuned)):
        c = result.check[name]
        table.add_row(name, *(f"{cand[k]:.4g}" for k in ("K_nm", "P_nms", "Ki", "integral_limit")),
                      f"{c['success']:.3f}", f"{c['success_0p01']:.3f}", f"{c['rms_post_deg']:.4g}")
    console.print(table)
    kept = " (the tuned gains did worse on the check cases: the derived ones written)" if result.kept_derived else ""
    console.print(f"written: {out}{kept}")


def _resumable(label: str, unit: str, run, done_where: str):
    """``run(progress)`` under a progress bar of ``unit``; a settings mismatch, a missing Ray cluster or a folder in
    use exits 2; Ctrl-C says where the finished work is (a rerun of the same command resumes)."""
    from attitude_rl.experiments.campaign import CampaignMismatch
    from attitude_rl.experiments.checkpoints import RunLocked
    from attitude_rl.experiments.workers import RayUnavailable

    with Progress(_bold_column(label), BarColumn(), TextColumn("{task.completed}/{task.total} " + unit),
                  TimeRemainingColumn(), console=err_console) as bar:
        task = bar.add_task(label, total=None)
        try:
            return run(lambda done, total: bar.update(task, completed=done, total=total))
        except (CampaignMismatch, RayUnavailable, RunLocked) as exc:
            _fail(str(exc))
        except KeyboardInterrupt:
            _say("interrupted", "yellow", f"{done_where}; rerun the same command to resume")
            raise typer.Exit(code=_interrupted_code()) from None


def _campaign_report(rows: list[dict], ctrls: list[str], runs: int, files: list[str], out: Path,
                     success_window_s: float) -> None:
    """The campaign's tables (per requirement; paired against pid-fdir) printed and written beside its rows."""
    from attitude_rl.analysis.campaign_summary import (
        PAIRED_REFERENCE,
        paired_metrics,
        plot_campaign,
        summarize_campaign,
        write_summary,
    )

    summary = summarize_campaign(rows, ctrls)
    table = Table(title=f"campaign: {runs} cases x {len(ctrls)} controllers over {len(files)} scenario files")
    for col in ("requirement (deg)", "controller", "runs", "success rate [95% CI]", "success on feasible [95% CI]",
                "time inside, mean", "recovery median (s)", "RMS post mean [95% CI] (deg)",
                "max post mean [95% CI] (deg)", "effort mean (N m s)", "torque TV mean (N m/s)", "diverged",
                f"vs {PAIRED_REFERENCE}: only it / only {PAIRED_REFERENCE} solves (McNemar p)",
                "momentum budget = oracle"):
        table.add_column(col, justify="right")
    for s in summary:
        table.add_row(f"{s['requirement_deg']:g}", s["controller"], str(s["runs"]),
                      f"{s['success_rate']:.2f} [{s['success_ci_low']:.2f}, {s['success_ci_high']:.2f}]",
                      (f"{s['success_rate_feasible']:.2f} [{s['feasible_ci_low']:.2f}, {s['feasible_ci_high']:.2f}] "
                       f"({s['feasible_runs']} cases)" if s["feasible_runs"] else "- (no pid-oracle)"),
                      _fmt(s["inside_mean"]), _fmt(s["settle_post_median_s"]),
                      f"{_fmt(s['rms_post_mean_deg'])} [{_fmt(s['rms_post_ci_low'])}, {_fmt(s['rms_post_ci_high'])}]",
                      f"{_fmt(s['max_post_mean_deg'])} [{_fmt(s['max_post_ci_low'])}, {_fmt(s['max_post_ci_high'])}]",
                      _fmt(s["effort_mean_nms"]), _fmt(s["torque_tv_mean_nm_per_s"]), str(s["diverged"]),
                      "-" if math.isnan(s["paired_mcnemar_p"]) else
                      f"{s['paired_wins']} / {s['paired_losses']} (p = {s['paired_mcnemar_p']:.2g})",
                      "-" if math.isnan(s["budget_agrees_oracle"]) else f"{s['budget_agrees_oracle']:.2f}")
    console.print(table)
    paired = paired_metrics(rows, ctrls)
    if paired:
        pt = Table(title=f"paired with {PAIRED_REFERENCE} over the cases both solve: controller - {PAIRED_REFERENCE}")
        for col in ("controller", "fault kind", "metric", "cases", "mean difference [95% CI]", "lower / higher"):
            pt.add_column(col, justify="right")
        for p in paired:
            if p["fault_kind"] == "all":
                pt.add_row(p["controller"], p["fault_kind"], p["metric"], str(p["cases"]),
                           f"{_fmt(p['mean_diff'])} [{_fmt(p['ci_low'])}, {_fmt(p['ci_high'])}]",
                           f"{p['wins']} / {p['losses']}")
        console.print(pt)
        write_summary(paired, out / "campaign_paired.csv")
    write_summary(summary, out / "campaign_summary.csv")
    fig = plot_campaign(rows, ctrls, out / "campaign.png", success_window_s)
    console.print(f"written: {out / 'campaign.csv'}, {out / 'campaign_summary.csv'}"
                  f"{', ' + str(out / 'campaign_paired.csv') if paired else ''}, {fig}")


def paper_table(results, title: str) -> Table:
    seeds = []
    for r in results:
        st = r.seed_stats()
        seeds.append("-" if st is None else f"{st[0]:.3g} +- {st[1]:.2g} (n={st[2]})")
    return summary_table([r.summary for r in results], title, extra={"RMS post over seeds (deg)": seeds})


def ensemble_table(results, title: str) -> Table:
    """Mean [95 % interval] of each metric over the ensemble, per controller."""
    from attitude_rl.experiments.ensemble import ENSEMBLE_METRICS

    heads = dict((k, c) for c, k in SUMMARY_COLUMNS)
    table = Table(title=title)
    table.add_column("controller", justify="right")
    keys = [k for k in ENSEMBLE_METRICS if k in heads]
    for k in keys:
        table.add_column(heads[k], justify="right")
    for r in results:
        cells = []
        for k in keys:
            st = r.ensemble[k]
            count = "" if st.n_finite == st.n else f" ({st.n_finite}/{st.n})"
            cells.append("never" if st.n_finite == 0 else f"{_fmt(st.mean, digits=3)} [{_fmt(st.low, digits=3)}, "
                                                       f"{_fmt(st.high, digits=3)}]{count}")
        table.add_row(r.name, *cells)
    return table


def paired_table(results, title: str) -> Table:
    """Each controller against the reference on the same ensemble members: mean relative difference [95 %
    interval] and the members where it is lower."""
    from attitude_rl.analysis.report import PAIRED_METRICS, paired_cell

    heads = dict((k, c) for c, k in SUMMARY_COLUMNS)
    table = Table(title=title)
    table.add_column("controller", justify="right")
    for k in PAIRED_METRICS:
        table.add_column(heads.get(k, k), justify="right")
    for r in results:
        if not r.paired:
            continue
        cells = [paired_cell(r.paired.get(k)) for k in PAIRED_METRICS]
        table.add_row(r.name, *cells)
    return table


@app.command()
def paper(
    out: Path = typer.Option(Path("out/paper"), "--out", help="output folder"),
    quick: bool = typer.Option(False, "--quick", help="shortened horizon for tests (the faults and 300 s after)"),
    ensemble: int = typer.Option(32, "--ensemble", min=0, max=4096,
                                 help="variations of the paper case flown beside it (0: the paper case only)"),
    scenario: Path | None = typer.Option(None, "--scenario", "-s",
                                         help="the same comparison for this vehicle's scenario (default: the paper's)"),
    controllers: list[str] = typer.Option([], "--controllers",
                                          help="controllers (comma-separated or repeated; default: all for the paper "
                                               "scenario, pd, pd-fdir, pid-fdir, pid-oracle for another)"),
) -> None:
    """The paper's comparison: pd, pd-fdir, pid-fdir and the shipped PPO, A2C, TD3, TD3-HD and flight-mode TD3-HD
    policies on the paper scenario and an ensemble of its variations; tables, the paper's figures per controller,
    a comparison figure, metrics.csv/json, ensemble.csv, ensemble_paired.csv (each controller against pid-fdir,
    member by member) and report.html."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.ensemble import EnsembleSpec
    from attitude_rl.experiments.evaluate import make_any_controller
    from attitude_rl.experiments.paper import PAIRED_REFERENCE, available_controllers, paper_scenario
    from attitude_rl.experiments.paper import paper as run_and_write

    file = None if scenario is None else _scenario_path(scenario)
    names = tuple(_names(controllers, "--controllers")) if controllers else None
    if file is not None or names:
        sc = _load(file) if file is not None else paper_scenario()
        if quick:
            try:
                sc = paper_scenario(True, file)
            except ValueError as exc:
                _fail(f"--quick with {file}: {exc}")
        for name in names or ():
            try:  # a policy that cannot fly this vehicle (another wheel count, observation) is refused here
                make_any_controller(name, [sc])
            except (ValueError, FileNotFoundError) as exc:
                _fail(f"--controllers {name}: {exc}")
    _writable(out, "--out", folder=True)
    with Progress(_bold_column("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                  console=err_console, transient=True) as bar:
        n_ctrl = len(available_controllers(names)[0]) if names else len(available_controllers()[0])
        task = bar.add_task(f"paper: {n_ctrl} controllers x {1 + ensemble} runs", total=2)
        stages = {"simulations": 0, "outputs": 1}
        try:
            run = run_and_write(out, quick, EnsembleSpec(size=ensemble),
                                progress=lambda stage: bar.update(task, completed=stages[stage], description=stage),
                                scenario_file=file, controllers=names)
        except SimulationDiverged as exc:
            _fail(f"the simulation diverged: {exc}")
        except KeyboardInterrupt:  # every output is written whole or not at all (files.write_atomic)
            _say("interrupted", "yellow", f"nothing half-written in {out}; rerun the same command")
            raise typer.Exit(code=_interrupted_code()) from None
    for m in run.missing:
        _say("warning", "yellow", f"no shipped policy for {m} (policies/{m}.npz); skipped")
    sc = run.scenario
    console.print(paper_table(run.results, title=f"{sc.name}, {sc.simulation.duration_s:g} s: the paper case"))
    if ensemble:
        console.print(ensemble_table(run.results, title=f"{sc.name}: ensemble of {ensemble} variations, mean "
                                                        "[95 % interval]"))
        if any(r.paired for r in run.results):
            console.print(paired_table(run.results, title=f"{sc.name}: ensemble, member by member against "
                                                          f"{PAIRED_REFERENCE}: mean relative difference [95 % "
                                                          "interval], members lower"))
    console.print(f"written to {out}: report.html, metrics.csv, metrics.json, "
                  + ("ensemble.csv, ensemble_paired.csv, " if ensemble else "")
                  + f"comparison_error_angle.png and {2 * len(run.results)} per-controller figures "
                  f"({run.wall_s:.1f} s)")


def main() -> None:
    """The ``attitude-rl`` command: :data:`app`, with a file that cannot be read or written (disk full, a
    folder removed during a run) reported as exit 2 and a message rather than a traceback, and SIGTERM handled
    as Ctrl-C (exit 143). The handler is the program's, not the library's: :data:`app` called in another
    process (a test runner) leaves its signals alone."""
    import signal

    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        app()
    except OSError as exc:
        _say("error", "bold red", f"{exc.filename}: {exc.strerror or exc}" if exc.filename else str(exc))
        raise SystemExit(2) from None


if __name__ == "__main__":  # pragma: no cover
    main()
