"""The `qsscontrol` command line: run, bench, plot, show and list scenarios; demo the QSS2 engine.

A scenario is `paper` (the built-in preset, the paper's manoeuvre), the name of a scenario
shipped with the package (`qsscontrol scenarios` lists them) or a TOML file.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import _core
from ._core import __version__
from ._core import ModelDomainError, SimulationError
from .scenario.scenario import Scenario, ScenarioSpec, resolve_scenario
from .scenario.validation import ScenarioError

EXIT_BAD_INPUT = 2
EXIT_INTERNAL_ERROR = 2  # the same status: a script need not tell the two apart
REPORT_HINT = "this is a bug in qsscontrol: please report it with the command and the output of --debug"


class _Parser(argparse.ArgumentParser):
    """Bad arguments: one line naming the command and the problem, no usage dump."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _scenario(name: str) -> ScenarioSpec:
    """The scenario an argument names: "paper", a shipped name or a file (ValueError otherwise)."""
    return resolve_scenario(name)


def _is_paper(scenario: Scenario) -> bool:
    """True for the paper's own scenario (equal to the preset, whatever it is called)."""
    from .scenario.scenario import paper_scenario

    return scenario == paper_scenario()


def _check_out(out: Path) -> None:
    """Raises ValueError unless `out` is a folder that exists or can be made, and takes a file.

    Checked before a run, so a bad --out throws no finished run away. Tried for real (a
    folder made, a file written), since permission bits say little to root or on network
    file systems; what the check made is removed again.
    """
    for ancestor in (out, *out.parents):
        if ancestor.exists():
            if not ancestor.is_dir():
                where = "is a file" if ancestor == out else f"is inside {ancestor}, which is a file"
                raise ValueError(f"--out {out}: {where}, not a folder")
            break
    made = [folder for folder in (out, *out.parents) if not folder.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as error:
        raise ValueError(f"--out {out}: cannot write there ({error.strerror or error})") from None
    finally:
        for folder in made:  # deepest first
            try:
                folder.rmdir()
            except OSError:
                break


def _table(rows: list[tuple[str, str, str]], head: tuple[str, str, str]) -> str:
    width = max(len(r[0]) for r in rows + [head]) + 2
    a = max(len(r[1]) for r in rows + [head]) + 2
    b = max(len(r[2]) for r in rows + [head]) + 2
    return "\n".join(f"{n:{width}s}{x:>{a}s}{y:>{b}s}" for n, x, y in [head, *rows])


def _split(stats: dict[str, Any]) -> str:
    return f"{100 * stats['qss2']:.0f}/{100 * stats['control']:.0f}/{100 * stats['executor']:.0f}"


def _statistics_table(stats: dict[str, Any], with_paper: bool) -> str:
    """The run's statistics; beside the paper's (section 4.2) only for the paper's scenario."""
    rows = [
        ("control calculations", f"{stats['control_calculations']:d}", "15334"),
        ("mean update rate [Hz]", f"{stats['mean_update_rate_hz']:.1f}", "51"),
        ("real-time factor", f"{stats['real_time_factor']:.0f}x", "35x"),
        ("split qss2/control/executor [%]", _split(stats), "36/52/12"),
    ]
    return _paper_table(rows, with_paper)


def _paper_table(rows: list[tuple[str, str, str]], with_paper: bool) -> str:
    if with_paper:
        return _table(rows, ("", "ours", "paper"))
    width = max(len(name) for name, _, _ in rows) + 2
    ours = max(len(value) for _, value, _ in rows) + 2
    return "\n".join(f"{name:{width}s}{value:>{ours}s}" for name, value, _ in rows)


def envelope_warnings(stats: dict[str, Any]) -> list[str]:
    """One line per rule of the safe envelope the run left: when, which rule, the state's value."""
    lines = []
    for v in stats.get("envelope_violations", []):
        below = v["lower"] is not None and v["value"] < v["lower"]
        bound = f"lower bound {v['lower']:g}" if below else f"upper bound {v['upper']:g}"
        lines.append(f"warning: safe envelope left at t = {v['time']:.2f} s: {v['rule']}: "
                     f"{v['state']} = {v['value']:.6g} ({bound}); the full state is in summary.json")
    return lines


def _run_with_progress(scenario: Scenario, label: str) -> Any:
    from .progress import progress_bar
    from .runner import run

    with progress_bar(scenario.t_end, label) as progress:
        return run(scenario, progress=progress)


# ------------------------------------------------------------------------------ commands


def _cmd_run(args: argparse.Namespace) -> int:
    from .results.analysis import gamma_z_stern, gamma_z_stern_exact, gamma_series_limit, summarize
    from .plots.figures import all_figures, gamma_plot
    from .runner import PAPER_STATS

    spec = _scenario(args.scenario)
    scenario = spec.scenario
    if spec.source == "scenario":  # files were validated as they were read, the preset is valid
        scenario.validate(spec.source)
    out = Path(args.out) if args.out else Path("out") / spec.label
    _check_out(out)
    paper = _is_paper(scenario)
    result = _run_with_progress(scenario, spec.label)
    out.mkdir(parents=True, exist_ok=True)
    files = [p.name for p in result.save(out / "result")]
    files.append(scenario.to_toml(out / "scenario.toml").name)
    figures: list[str] = []
    crossing = None
    if not args.no_figures:
        figures += [p.name for p in all_figures(result, out)]
    if not args.no_figures and scenario.plant.model == _core.paper_scenario().plant.model:
        # The paper's Fig. 4: Gamma[z, delta_s] of the paper's vehicle at its trim (its own figure).
        taus = np.logspace(-2, 1.5, 400)
        values, crossing = gamma_z_stern(taus)
        figures.append(gamma_plot(taus, values, crossing, out / "gamma_z_stern.png",
                                  series_limit=gamma_series_limit(), exact=gamma_z_stern_exact(taus)).name)
    summary: dict[str, Any] = {
        "scenario": spec.label,
        "source": spec.source,
        "stats": result.stats,
    }
    if paper:
        summary["paper"] = PAPER_STATS
    if crossing is not None:
        summary["gamma_z_stern_sign_change_s"] = crossing
    summary["analysis"] = summarize(result)
    outcome = result.outcome()
    summary["outcome"] = outcome.to_dict()
    files.append("summary.json")
    summary["files"] = sorted(files + figures)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    print(f"{spec.label}: {scenario.t_end:g} s simulated in {result.stats['wall_time_s'] * 1e3:.1f} ms")
    print(_statistics_table(result.stats, with_paper=paper))
    if scenario.guidance.waypoints:
        reached = result.waypoint_reached_times
        last = f", the last at {reached[-1]:.1f} s" if reached else ""
        print(f"waypoints reached: {len(reached)} of {len(scenario.guidance.waypoints)}{last}")
        legs = summary["analysis"]["cross_track"]
        print("cross-track error per leg, max / RMS [m]: "
              + ", ".join("-" if leg["max_m"] is None else f"{leg['max_m']:.1f} / {leg['rms_m']:.1f}" for leg in legs))
    for line in envelope_warnings(result.stats):
        print(line, file=sys.stderr)
    for line in outcome.lines():
        print(line)
    written = ", ".join(files)
    if figures:
        written += f" and {len(figures)} figures ({', '.join(figures)})"
    print(f"written to {out}: {written}")
    if args.check and not outcome.ok:
        print(f"{spec.label}: check failed: an objective did not settle or the safe envelope was left",
              file=sys.stderr)
        return 1
    return 0


def _per_f_alone(points: int = 20000, repeat: int = 5) -> float:
    """Seconds per NpsAuv f evaluation, vectorised over points near trim (best of `repeat`)."""
    from ._core import NpsAuv

    rng = np.random.default_rng(1)
    x = np.zeros((points, 12))
    x[:, 0] = rng.uniform(1.0, 1.6, points)
    x[:, 1:6] = rng.normal(0.0, 0.02, (points, 5))
    x[:, 8] = rng.uniform(10.0, 30.0, points)
    x[:, 9:12] = rng.normal(0.0, 0.1, (points, 3))
    u = np.zeros((points, 6))
    u[:, :5] = rng.uniform(-0.3, 0.3, (points, 5))
    u[:, 5] = rng.uniform(800.0, 1200.0, points)
    auv = NpsAuv()
    best = np.inf
    for _ in range(repeat):
        started = time.perf_counter()
        auv.derivatives(x, u)
        best = min(best, time.perf_counter() - started)
    return best / points


def _per_f_visited(scenario: Scenario, x: np.ndarray, u: np.ndarray, repeat: int = 5) -> float | None:
    """Seconds per plain f of the scenario's plant at the states a run visited (fastest of
    `repeat` vectorised passes); None for a plant without a vectorised f (derivatives)."""
    plant: Any = _core.make_plant(scenario.plant_config())  # as the run builds it, from the registry
    if not hasattr(plant, "derivatives"):
        return None
    best = np.inf
    for _ in range(repeat):
        started = time.perf_counter()
        plant.derivatives(x, u)
        best = min(best, time.perf_counter() - started)
    return float(best / len(x))


def _cmd_bench(args: argparse.Namespace) -> int:
    from .runner import run

    if args.repeat < 1:
        raise ValueError(f"--repeat must be >= 1, got {args.repeat}")
    spec = _scenario(args.scenario)
    scenario, label = spec.scenario, spec.label
    paper = _is_paper(scenario)
    scenario.profile = True  # the split needs it
    run(scenario)  # warm-up: page in the code, fill the caches
    results = [run(scenario) for _ in range(args.repeat)]
    stats = [r.stats for r in results]

    def median(key: str) -> float:
        return statistics.median(s[key] for s in stats)

    rtf = [s["real_time_factor"] for s in stats]
    wall = [s["wall_time_s"] for s in stats]
    s0 = stats[0]  # the counts are the same in every run
    rtf_median = statistics.median(rtf)
    spread = (max(rtf) - min(rtf)) / rtf_median if rtf_median else 0.0
    per_event = median("wall_time_s") / s0["events"]
    per_f_run = statistics.median(s["wall_time_s"] * s["qss2"] / s["f_evaluations"] for s in stats)
    per_control = statistics.median(s["wall_time_s"] * s["control"] / s["control_calculations"] for s in stats)
    per_f_alone = _per_f_alone()
    # The wall time per event in plain f at the states the run visited,
    # timed after each run in this process (the load cancels in the ratio).
    f_visited = [_per_f_visited(scenario, r.x, r.u) for r in results]
    feq_integrator = feq_event = None
    if all(f is not None for f in f_visited):
        feq_integrator = statistics.median(
            s["wall_time_s"] / s["integrator_events"] / f for s, f in zip(stats, f_visited) if f)
        feq_event = statistics.median(s["wall_time_s"] / s["events"] / f for s, f in zip(stats, f_visited) if f)
    split = {key: median(key) for key in ("qss2", "control", "executor")}
    print(f"{label}: {args.repeat} runs of {scenario.t_end:g} s simulated (after one warm-up run)")
    print(_paper_table([
        ("real-time factor (median)", f"{rtf_median:.0f}x", "35x"),
        ("  spread min .. max", f"{min(rtf):.0f} .. {max(rtf):.0f}x", ""),
        ("  spread (max - min) / median", f"{100 * spread:.1f} %", ""),
        ("wall time per run [ms]", f"{1e3 * statistics.median(wall):.2f}", ""),
        ("split qss2/control/executor [%]", _split(split), "36/52/12"),
        ("control calculations", f"{s0['control_calculations']:d}", "15334"),
        ("events (integrator + input)", f"{s0['events']:d}", ""),
        ("time per event [us]", f"{1e6 * per_event:.2f}", ""),
        ("time per control calculation [us]", f"{1e6 * per_control:.2f}", ""),
        ("time per f evaluation, in the run [us]", f"{1e6 * per_f_run:.3f}", ""),
        ("time per f evaluation, alone [us]", f"{1e6 * per_f_alone:.3f}", ""),
        ("  integrator / input events", f"{s0['integrator_events']:d} / {s0['input_events']:d}", ""),
        ("f-equivalents per integrator event", "-" if feq_integrator is None else f"{feq_integrator:.1f}", ""),
        ("f-equivalents per event", "-" if feq_event is None else f"{feq_event:.1f}", ""),
    ], with_paper=paper))
    print("per event: wall time / events. per f, in the run: the QSS2 share of the wall time / "
          f"{s0['f_evaluations']} f evaluations\n(so with the Jacobian columns, second derivatives and "
          "scheduling); alone: NpsAuv.derivatives vectorised over 20000 points.\n"
          "f-equivalents: (wall time / events) / (one plain f of the plant at the run's sampled states, "
          "vectorised, timed after each run).")
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from .plots.figures import all_figures
    from .results.run_result import RunResult, result_paths

    from .studies.sweeps import is_sweep_folder, plot_command
    if is_sweep_folder(args.result):  # a sweep's folder: its distributions and metrics against keys
        return plot_command(args)
    npz, summary = result_paths(args.result)
    if not npz.is_file() or not summary.is_file():
        raise ValueError(f"no result at {args.result}: expected {npz} and {summary} (as `qsscontrol run` writes them)")
    out = Path(args.out) if args.out else npz.parent
    _check_out(out)
    result = RunResult.load(args.result)
    paths = all_figures(result, out)
    print(f"{len(paths)} figures written to {out}: {', '.join(p.name for p in paths)}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .studies.comparison import compare, controller_kinds

    names = [c.strip() for c in args.controllers.split(",") if c.strip()]
    known = controller_kinds()
    unknown = [c for c in names if c not in known]
    if unknown or not names:
        raise ValueError(f"--controllers: unknown {unknown or 'empty list'}; known: {', '.join(known)}")
    spec = _scenario(args.scenario)
    out = Path(args.out) if args.out else Path("out") / f"compare_{spec.label.replace('/', '_')}"
    _check_out(out)
    result = compare(spec.scenario, controllers=names)
    result.scenario = spec.label
    paths = result.save(out, figures=not args.no_figures)
    sys.stdout.write(result.markdown())
    print(f"{len(paths)} files written to {out}: {', '.join(p.name for p in paths)}")
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    spec = _scenario(args.scenario)
    source = "the built-in preset" if spec.source == "built-in preset" else spec.source
    header = (f"{source}, resolved: every field, the preset's values where the file says nothing.\n"
              f"Units: m, s, rad, rpm (qsscontrol {__version__}).")
    from .scenario.files import dumps_scenario

    sys.stdout.write(dumps_scenario(spec.scenario, header=header))
    return 0


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .scenario.scenario import describe_scenarios

    described = describe_scenarios()
    width = max(len(name) for name in described) + 2
    for name, description in described.items():
        print(f"{name:{width}s}{description}".rstrip())
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    """The built-in QSS2 example: Van der Pol, mu = 1, from (2, 0) over 20 s."""
    import matplotlib

    from ._core import VanDerPol
    from .simulation import simulate

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    times = np.linspace(0.0, 20.0, 2001)
    result = simulate(VanDerPol(1.0), [2.0, 0.0], 20.0, dq_rel=1e-4, dq_min=1e-7, sample_times=times)
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, name in enumerate(result.state_names):
        ax.plot(result.t, result.x[:, i], label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("state [-]")
    ax.set_title(f"Van der Pol, QSS2, {result.requantizations} requantisations")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "van_der_pol.png", dpi=120)
    plt.close(fig)
    summary = {
        "example": "van_der_pol",
        "requantizations": result.requantizations,
        "events_per_state": result.events_per_state.tolist(),
        "wall_time_s": result.wall_time,
        "requantizations_per_second": result.requantizations / result.wall_time if result.wall_time > 0 else None,
        "x_end": result.x[-1].tolist(),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    return 0


def parser() -> argparse.ArgumentParser:
    top = _Parser(prog="qsscontrol", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    top.add_argument("--version", action="version", version=f"qsscontrol {__version__}")
    debug_help = "on an error, show the full traceback too"
    top.add_argument("--debug", action="store_true", help=debug_help)
    # Every command takes --debug as well; SUPPRESS keeps a command's default from hiding the top one.
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=debug_help)
    commands = top.add_subparsers(dest="command", required=True, metavar="COMMAND",  # type: ignore[call-overload]
                                  parser_class=lambda **kw: _Parser(parents=[common], **kw))
    scenario_help = "'paper' (the built-in preset), a shipped scenario's name (see `qsscontrol scenarios`) or a .toml file"

    p = commands.add_parser("run", help="run a scenario; write results, figures and summary.json",
                            description="Runs a scenario and writes result.npz / result.json (RunResult.load reads "
                                        "them), scenario.toml (resolved), the figures and summary.json into DIR; "
                                        "prints the statistics (next to the paper's, for the paper's scenario). "
                                        "DIR is checked before the run starts.")
    p.add_argument("scenario", help=scenario_help)
    p.add_argument("--out", metavar="DIR", help="output directory (default: out/NAME, NAME the scenario's)")
    p.add_argument("--no-figures", action="store_true", help="write results and summary only")
    p.add_argument("--check", action="store_true",
                   help="exit with status 1 when an objective did not settle within its [outcome] band or the "
                        "safe envelope was left")
    p.set_defaults(handler=_cmd_run)

    p = commands.add_parser("bench", help="time a scenario over several runs",
                            description="Runs a scenario N times (--repeat) after a warm-up run and prints the real-time "
                                        "factor (median and spread), the profile split, time per event, per control "
                                        "calculation and per f evaluation.")
    p.add_argument("scenario", nargs="?", default="paper", help=scenario_help + " (default: paper)")
    p.add_argument("--repeat", type=int, default=5, metavar="N", help="timed runs (default: 5)")
    p.set_defaults(handler=_cmd_bench)

    p = commands.add_parser("plot", help="draw the figures of a saved result",
                            description="Reads a result written by `qsscontrol run` (its directory, or "
                                        "PATH.npz / PATH.json) and writes every figure beside it, or into DIR.")
    p.add_argument("result", help="a run's output directory, or the path of its result.npz / result.json")
    p.add_argument("--out", metavar="DIR", help="where the figures go (default: the result's folder)")
    p.set_defaults(handler=_cmd_plot)

    p = commands.add_parser("compare", help="fly a scenario under several controllers; one table and overlays",
                            description="Runs the scenario under each controller in the same QSS2 loop (any kind "
                                        "of the core's registry: odc, pid, smc, mpc and kinds registered from "
                                        "Python) and writes compare.json, compare.csv, compare.md and the overlay "
                                        "figures into DIR.")
    p.add_argument("scenario", help=scenario_help)
    # The known kinds are checked when the command runs (the registry's, at that time), not
    # here: building the parser must not load the core.
    p.add_argument("--controllers", default="odc,pid,smc", help="comma-separated kinds (default: odc,pid,smc)")
    p.add_argument("--out", metavar="DIR", help="output directory (default: out/compare_NAME)")
    p.add_argument("--no-figures", action="store_true", help="write the table only")
    p.set_defaults(handler=_cmd_compare)

    p = commands.add_parser("show", help="print a scenario with every default filled in (TOML)",
                            description="Prints the resolved scenario as TOML: what the file gives, and the "
                                        "paper preset's values for everything it leaves out.")
    p.add_argument("scenario", help=scenario_help)
    p.set_defaults(handler=_cmd_show)

    p = commands.add_parser("scenarios", help="list the scenarios that can be given by name",
                            description="Lists 'paper' and the scenario files shipped with the package, each with "
                                        "the first comment line of its file.")
    p.set_defaults(handler=_cmd_scenarios)

    p = commands.add_parser("demo", help="run the built-in QSS2 example (Van der Pol) and write its plot",
                            description="Van der Pol, mu = 1, from (2, 0) over 20 s, with QSS2.")
    p.add_argument("--out", default="out/demo", metavar="DIR", help="output directory (default: out/demo)")
    p.set_defaults(handler=_cmd_demo)

    from .studies.sweeps import add_sweep_command
    add_sweep_command(commands)
    return top


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (0; 1 for `run --check` when the run failed its objectives
    or left the safe envelope; 2 for any error; 130 on Ctrl-C)."""
    args = parser().parse_args(argv)
    debug = bool(getattr(args, "debug", False))
    prefix = f"qsscontrol {args.command}: error: "
    try:
        return int(args.handler(args))
    except KeyboardInterrupt:
        print("qsscontrol: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        # A run holds every sample in memory (the core reports std::bad_alloc as MemoryError).
        _traceback(debug)
        print(f"{prefix}out of memory: a run keeps all t_end / sample_period samples "
              "in memory; choose a longer sample_period (or a shorter t_end)", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (ScenarioError, ModelDomainError, SimulationError, ValueError, OSError, RuntimeError) as error:
        # The documented errors of bad input: one line. ScenarioError already names the file and
        # the key; the qsscontrol types are listed although they derive from ValueError /
        # RuntimeError, so that stays so if that changes.
        _traceback(debug)
        print(f"{prefix}{_one_line(error)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as error:  # noqa: BLE001  (a bug: still one line, with the way to report it)
        _traceback(debug)
        print(f"qsscontrol {args.command}: internal error: {type(error).__name__}: {_one_line(error)} "
              f"({REPORT_HINT})", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split()) or type(error).__name__


def _traceback(debug: bool) -> None:
    if debug:
        traceback.print_exc(file=sys.stderr)
