"""What every ``attitude-rl`` command shares: the Typer app, the consoles (output independent of the terminal),
user text shown as written, the exit-2 message of bad input, the checks of output paths, seeds and lists, the
scenario loader, the resumable progress bar of campaign and tune, and SIGTERM handled as Ctrl-C."""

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
from attitude_rl.config.train import ALGOS

Algo = Enum("Algo", {a: a for a in ALGOS}, type=str)  # the CLI's choices: the config's algorithm names
Selection = Enum("Selection", {"paper": "paper", "validation": "validation"}, type=str)
CheckpointRule = Enum("CheckpointRule", {"final": "final", "validation": "validation"}, type=str)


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


MAX_CAMPAIGN_RUNS = 100_000  # cases per seed (each flown by every controller); 100 take minutes on two cores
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


CHECKPOINT_HELP = ("which policy of each run is its seed's: final (the run's last) or validation (its checkpoint with "
                   "the lowest mean post-fault RMS over 16 validation episodes around its vehicle; the own case, "
                   "which is reported, takes no part)")
SELECT_HELP = ("how the shipped seed is chosen: paper (lowest post-fault RMS on the paper case) or validation "
               "(highest success on the campaign's tuning cases, seeds 100-102, never reported)")


def _task_check_or_fail(cfg, config_path, ablations=None) -> None:
    """Refuse (exit 2, the returns in the message) a training config whose task pays a degenerate policy at least
    as much as the reference controller (``check-task``)."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.task_check import check_train_config
    from attitude_rl.policy.manifest import Ablations
    from attitude_rl.resources import SCENARIO_DIR, locate

    # a fleet-wide config trains on every vehicle of its fleet: each one's task is checked
    scenarios = [cfg.scenario] if cfg.fleet is None else list(cfg.fleet.vehicles)
    for scenario in scenarios:
        where = config_path if cfg.fleet is None else f"{config_path} on {scenario}"
        try:
            check = check_train_config(cfg.model_copy(update={"scenario": str(locate(scenario, SCENARIO_DIR))}),
                                       source=where,
                                       ablations=ablations or Ablations())
        except SimulationDiverged as exc:
            _fail(f"{where}: the task's simulation diverged in the task check: {exc}; nothing was trained")
        except (ScenarioError, ValueError) as exc:
            _fail(f"{where}: {exc}")
        if not check.passed:
            _fail(check.message() + "; nothing was trained (see `attitude-rl check-task --config FILE`)")
        console.print(check.message(), highlight=False, markup=False)


def _task_checks_or_fail(runs) -> None:
    """:func:`_task_check_or_fail` of each config of a sweep's runs, once each, before Ray or any run starts."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.sweep import with_scenario

    for cfg_path, scenario in dict.fromkeys((r.config, r.scenario) for r in runs):
        _task_check_or_fail(with_scenario(load_train_config(cfg_path), scenario), cfg_path)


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


def _same_file_twice(paths, option: str, why: str) -> None:
    """Exit 2 if two of ``paths`` are one file (a link, ``./x`` beside ``x``, an absolute path: resolved)."""
    import os

    seen: dict[str, str] = {}
    for p in paths:
        key = os.path.realpath(p)
        if key in seen:
            _fail(f"{option}: {p} and {seen[key]} are the same file ({why}); give each once")
        seen[key] = str(p)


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
