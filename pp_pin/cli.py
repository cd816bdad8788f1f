"""The pp-pin command line: run scenarios, list them, plot results."""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import math
import os
import re
import signal
import sys
from pathlib import Path

from . import _cli_arguments as arg
from ._progress import Progress
from ._signals import Terminated, exit_code, signal_name, terminate_as_exception
from .exceptions import PPPinError

EXIT_OK, EXIT_RUN_FAILED, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3
"""Exit codes: done; the run (or some runs of a sweep) did not hold; bad input; a bug.

A run's exit code is its verdict's (`pp_pin.simulation.verdict.exit_code`: 0 or 1). A
command stopped by a signal exits with 128 + its number (130 for Ctrl-C, 143 for SIGTERM).
"""


class _Prefixed(logging.Formatter):
    """``warning: message`` (the level in lower case, then the message), on one line.

    A Python warning (``path:line: Category: message`` and its source line) becomes
    ``warning: Category: message (file.py:line)``.
    """

    _PYTHON_WARNING = re.compile(r"(?s)^(?P<path>.*?):(?P<line>\d+): (?P<text>\w+: .*?)\n")

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage()
        found = self._PYTHON_WARNING.match(text) if record.name == "py.warnings" else None
        if found:
            text = f"{found['text']} ({Path(found['path']).name}:{found['line']})"
        return f"{record.levelname.lower()}: " + re.sub(r"\s*\n\s*", " ", text.strip())


def _configure_logging() -> logging.Handler:
    """Library warnings (pp_pin's and Python's ``warnings``) on stderr as ``warning: ...``."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_Prefixed())
    handler.setLevel(logging.WARNING)
    logging.captureWarnings(True)
    for name in ("pp_pin", "py.warnings"):
        logging.getLogger(name).addHandler(handler)
    return handler


def _simulation_overrides(args: argparse.Namespace, keys=("horizon", "rtol", "atol")) -> dict:
    """The ``--set`` overrides and the ``--horizon``-style flags as dotted scenario keys."""
    overrides = _overrides(getattr(args, "set", None))
    for key in keys:
        if getattr(args, key, None) is not None:
            overrides[f"simulation.{key}"] = getattr(args, key)
    return overrides


def _run(args: argparse.Namespace) -> int:
    from ._output_dir import OutputDirectory
    from .plotting import FIGURES
    from .scenario import load_scenario, run_scenario
    from .simulation import verdict
    from .simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE

    output = OutputDirectory(args.out, args.force)
    output.check((RESULT_FILE, METRICS_FILE, SCENARIO_FILE, *FIGURES))
    scenario = load_scenario(args.scenario, _simulation_overrides(args))
    progress = Progress(scenario.name, scenario.simulation.horizon)
    try:
        result = run_scenario(scenario, progress)
    finally:
        progress.close()
    result.metrics["scenario_file"] = str(_scenario_file(args.scenario))
    with output.transaction() as staging:  # complete, or nothing (see pp_pin._output_dir)
        result.write(staging)  # with scenario.toml: the scenario as run
        if not args.no_figures:
            from .plotting import plot_result

            plot_result(result, staging)
    out = output.path
    m = result.metrics
    summary = {
        k: m.get(k)
        for k in (
            "status",
            "t_end",
            "inside_envelope",
            "first_violation",
            "limit_crossings",
            "contact_lost",
            "min_normal_force",
            "steady_state_error",
            "wall_time_s",
            "n_rhs",
        )
    }
    print(json.dumps(summary, indent=2))
    print(f"wrote {out}", file=sys.stderr)
    return verdict.exit_code(m)  # the verdict's warning line said why when it is not 0


def _scenario_file(source: str) -> Path:
    """The TOML file `load_scenario` read for ``source`` (a path or a bundled name)."""
    from ._resources import scenario_dir

    path = Path(source)
    return (path if path.is_file() else scenario_dir() / f"{source}.toml").resolve()


def _record(args: argparse.Namespace):
    from .visualization import load_replay, record_scene

    return record_scene(load_replay(args.result, args.geometry), args.fps)


def _view(args: argparse.Namespace) -> int:
    import time

    from .visualization import MeshcatServer

    recording = _record(args)
    with MeshcatServer() as server:
        server.send(recording.commands)
        print(server.web_url, flush=True)
        print(
            "pp-pin: serving on 127.0.0.1 only; open the URL above (Ctrl-C stops)",
            file=sys.stderr,
            flush=True,
        )
        try:
            if args.duration is None:
                while True:
                    time.sleep(1.0)
            else:
                time.sleep(args.duration)
        except (KeyboardInterrupt, Terminated):  # the ways to stop serving: exit 0
            pass
    return EXIT_OK


def _write_file(path: Path, text: str) -> None:
    """Write a file the user named (``-o``, ``--out FILE``); refuse a directory.

    A regular file (or a link to one) is written atomically, to a temporary name renamed;
    a device or a pipe (``/dev/null``, ``/dev/stdout``) is written to, never replaced.
    """
    import stat

    from ._output_dir import write_atomically
    from .exceptions import ResultDirectoryError

    target = Path(os.path.realpath(path))
    if target.is_dir():
        raise ResultDirectoryError(f"{path} is a directory; give a file name")
    if target.exists() and not stat.S_ISREG(target.stat().st_mode):
        with target.open("w") as handle:
            handle.write(text)
        return
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ResultDirectoryError(f"cannot create {target.parent}: {exc.strerror}") from None
    write_atomically(target, text.encode())


def _export_html(args: argparse.Namespace) -> int:
    from .visualization import static_html

    recording = _record(args)
    name = Path(args.result).resolve().name
    _write_file(args.out, static_html(recording.commands, f"pp_pin: {name}"))
    print(f"wrote {args.out} ({args.out.stat().st_size / 1e6:.2f} MB)", file=sys.stderr)
    return EXIT_OK


def _add_replay_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("result", help="directory written by `pp-pin run`")
    command.add_argument(
        "--geometry",
        choices=("visual", "collision"),
        default="visual",
        help="the URDF's visual meshes, or its collision geometry (smaller; default: visual)",
    )
    command.add_argument(
        "--fps",
        type=arg.number(0, 1000),
        default=30.0,
        help="animation frames per simulated second, up to 1000 (default: 30)",
    )


def _overrides(texts: list[str] | None) -> dict:
    from .scenario import parse_override

    return dict(parse_override(text) for text in texts or ())


def _sweep(args: argparse.Namespace) -> int:
    from .sweep import Sweep, load_campaign, parse_parameter

    parameters = tuple(parse_parameter(text) for text in args.set or ())
    if args.command == "campaign":
        campaign = load_campaign(args.campaign)
        replaced = {p.key for p in parameters}
        kept = tuple(p for p in campaign.parameters if p.key not in replaced)
        sweep = dataclasses.replace(
            campaign,
            parameters=kept + parameters,
            samples=campaign.samples if args.samples is None else args.samples,
            seed=campaign.seed if args.seed is None else args.seed,
        )
    else:
        sweep = Sweep(args.scenario, parameters, args.random, args.seed or 0, name=args.scenario)
    return _run_sweep(sweep, args)


def _run_sweep(sweep, args: argparse.Namespace) -> int:
    from .sweep import run_sweep
    from .sweep.sweep import SPEC_FILE

    total = len(sweep.variations())
    progress = Progress(sweep.name, total, unit="runs", decimals=0)
    try:
        outcome = run_sweep(
            sweep,
            args.out,
            args.workers,
            args.scheduler,
            args.keep_results,
            args.table,
            progress,
            args.force,
        )
    except (KeyboardInterrupt, Terminated):
        progress.close()
        record = args.out / SPEC_FILE
        if record.is_file():  # written by run_sweep for the runs that finished
            runs = json.loads(record.read_text())
            print(
                f"pp-pin: sweep interrupted: {runs['runs']} of {runs['planned']} runs "
                f"finished; wrote {args.out / args.table}",
                file=sys.stderr,
            )
        raise
    finally:
        progress.close()
    rows = outcome.rows
    failed = ("error", "crashed")
    summary = {
        "runs": len(rows),
        "held": sum(bool(r.get("holds")) for r in rows),
        "failed": sum(not r.get("holds") and r.get("status") not in failed for r in rows),
        "errors": sum(r.get("status") == "error" for r in rows),
        "crashed": sum(r.get("status") == "crashed" for r in rows),
        "wall_time_s": round(outcome.wall_time_s, 2),
        "table": str(outcome.table),
        "plot": str(outcome.plot),
    }
    print(json.dumps(summary, indent=2))
    broken = [r for r in rows if r.get("status") in failed]
    if broken:
        print(
            f"pp-pin: {len(broken)} of {len(rows)} runs did not run to a verdict (status error "
            f"or crashed in {outcome.table}); the first: {broken[0].get('message', '')}",
            file=sys.stderr,
        )
    return EXIT_RUN_FAILED if broken else EXIT_OK


def _list(args: argparse.Namespace) -> int:
    from .scenario import list_scenarios, load_scenario

    for name in list_scenarios():
        print(f"{name:20s} {load_scenario(name).description}")
    return EXIT_OK


def _plot(args: argparse.Namespace) -> int:
    from ._output_dir import OutputDirectory
    from .exceptions import ResultDirectoryError
    from .plotting import FIGURES, plot_result
    from .simulation import SimulationResult

    directory = Path(args.result)
    if not directory.is_dir():
        raise ResultDirectoryError(f"{directory} is not a directory (write one with `pp-pin run`)")
    result = SimulationResult.load(directory)
    output = OutputDirectory(args.out or directory, args.force, kind="figures")
    output.check(FIGURES)
    with output.transaction(replaces=FIGURES) as staging:  # the other files stay
        names = [path.name for path in plot_result(result, staging)]
    for name in names:
        print(output.path / name)
    return EXIT_OK


def _compare(args: argparse.Namespace) -> int:
    from ._output_dir import OutputDirectory
    from .comparison import CONTROLLERS, compare, terminal_table, with_stiffness_scale, write_table
    from .comparison_plot import plot_comparison
    from .exceptions import UsageError
    from .scenario import load_scenario
    from .simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE

    scenario = load_scenario(args.scenario, _simulation_overrides(args, ("horizon",)))
    if args.stiffness_scale != 1.0:
        scenario = with_stiffness_scale(scenario, args.stiffness_scale)
    try:
        controllers = arg.names(CONTROLLERS)(args.controllers)
    except argparse.ArgumentTypeError as exc:
        raise UsageError(f"--controllers: {exc}") from None
    out = Path(args.out)
    output = OutputDirectory(out, args.force, kind="compare")
    output.check(_comparison_files(args.format))
    for kind in controllers:
        OutputDirectory(out / kind, args.force).check((RESULT_FILE, METRICS_FILE, SCENARIO_FILE))
    bars: list[Progress] = []

    def progress(kind: str) -> Progress:
        for bar in bars:  # one bar at a time (rich draws one live display)
            bar.close()
        bars.append(Progress(f"{scenario.name}/{kind}", scenario.simulation.horizon))
        return bars[-1]

    try:
        runs = compare(scenario, controllers, progress)
    finally:
        for bar in bars:
            bar.close()
    rows = [row for row, _, _ in runs]
    for row, result, _ in runs:  # result.npz + metrics.json per controller
        result.save(out / row["controller"], args.force)
    title = (
        f"{scenario.name}, contact stiffness x{args.stiffness_scale:g}, "
        f"horizon {scenario.simulation.horizon:g} s"
    )
    with output.transaction() as staging:
        names = [write_table(rows, staging, fmt, title).name for fmt in args.format]
        names.append(plot_comparison(runs, staging / "comparison.png", title).name)
    print(terminal_table(rows, title), end="")
    for name in names:
        print(f"wrote {out / name}", file=sys.stderr)
    return EXIT_OK


def _comparison_files(formats: list[str]) -> list[str]:
    """The files `pp-pin compare` writes in its directory for the table ``formats``."""
    suffix = {"markdown": "md", "csv": "csv", "json": "json"}
    return [*(f"comparison.{suffix[fmt]}" for fmt in formats), "comparison.png"]


def _advise(args: argparse.Namespace) -> int:
    from .advisor import advise_table, check_grid, expected_wall_time, markdown
    from .scenario import build, load_scenario
    from .sensors import Sensors
    from .simulation import SamplingOptions

    check_grid(len(args.periods), len(args.overshoots), args.iterations)  # before any work
    scenario = load_scenario(args.scenario, _simulation_overrides(args, ("horizon",)))
    if scenario.sampling is None:
        scenario = dataclasses.replace(scenario, sampling=SamplingOptions())
    if args.force_noise is not None:
        sensors = scenario.sensors or Sensors()
        force = dataclasses.replace(sensors.force, noise_std=args.force_noise)
        scenario = dataclasses.replace(scenario, sensors=dataclasses.replace(sensors, force=force))
    setup = build(scenario)
    if setup.dynamics.contact is not None:
        f0 = setup.dynamics.contact_state(scenario.q0, scenario.dq0).normal_force
        advice = setup.simulator.step_advice(scenario.q0, f0)
        print(f"step-size advice at q0, for the peak force of the run: {advice.describe()}")
        tiny = advice.tiny(min(args.periods))
        if tiny:
            print(f"warning: {tiny}", file=sys.stderr)
    task, horizon = scenario.task, scenario.simulation.horizon
    for name, envelope in (
        ("position", task.position_envelopes[0]),
        ("force", task.force_envelope),
    ):
        if envelope.decay * horizon < 3:
            left = math.exp(-envelope.decay * horizon)
            print(
                f"warning: at the horizon {horizon:g} s the {name} envelope is still "
                f"{left:.0%} of the way from rho0 to rho_inf (decay {envelope.decay:g} 1/s): "
                "the advice says little about rho_inf",
                file=sys.stderr,
            )
    cases = len(args.periods) * len(args.overshoots)
    workers = args.workers or os.cpu_count() or 1
    expected, how = expected_wall_time(
        scenario, args.periods, args.overshoots, args.iterations, workers
    )
    print(f"expected run time <= {expected:.3g} s ({how})", file=sys.stderr, flush=True)
    progress = Progress(f"advise {scenario.name}", cases, "cases", 0)
    finished = iter(range(1, cases + 1))
    try:
        table = advise_table(
            scenario,
            args.periods,
            args.overshoots,
            args.iterations,
            args.workers,
            lambda advice: progress(next(finished)),
        )
    finally:
        progress.close()
    text = markdown(table)
    print(text, end="")
    if args.out is not None:
        trials = [{**a._asdict(), "trials": [t._asdict() for t in a.trials]} for a in table]
        _write_file(args.out, text)
        _write_file(args.out.with_suffix(".json"), json.dumps(trials, indent=1))
        print(f"wrote {args.out} and {args.out.with_suffix('.json')}", file=sys.stderr)
    return EXIT_OK


_HORIZON = arg.number(0)
_WORKERS = arg.integer(1, arg.MAX_WORKERS)
_SAMPLES = arg.integer(1, arg.MAX_COUNT)


def _add_force_option(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "--force",
        action="store_true",
        help="overwrite files of the same name in the output directory that pp-pin did not "
        "write (files it wrote are always replaced)",
    )


def _periods(text: str) -> list[float]:
    from .advisor import parse_periods

    if text.count(",") >= arg.MAX_VALUES:
        raise argparse.ArgumentTypeError(
            f"{text.count(',') + 1} values; at most {arg.MAX_VALUES} are taken"
        )
    try:
        periods = parse_periods(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if len(set(periods)) < len(periods):
        raise argparse.ArgumentTypeError(f"a value is given twice in {text!r}")
    return periods


def _schema(args: argparse.Namespace) -> int:
    from .scenario.docs import json_schema_text, markdown

    if args.markdown:
        if args.campaign:
            raise PPPinError("--markdown documents scenario files; drop --campaign")
        print(markdown(), end="")
        return EXIT_OK
    if args.campaign:
        from .sweep.sweep import CampaignFile

        print(json_schema_text(CampaignFile), end="")
    else:
        print(json_schema_text(), end="")
    return EXIT_OK


def _formats(text: str) -> list[str]:
    from .comparison import FORMATS

    formats = [f.strip() for f in text.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise argparse.ArgumentTypeError(
            f"expected formats among {', '.join(FORMATS)}, got {text!r}"
        )
    return formats


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``pp-pin``."""
    top = argparse.ArgumentParser(prog="pp-pin", description=__doc__)
    commands = top.add_subparsers(dest="command", required=True)
    run = commands.add_parser(
        "run",
        help="simulate a scenario and write its result files",
        description="Simulate a scenario; write DIR/result.npz, DIR/metrics.json, "
        "DIR/scenario.toml (the scenario as run) and the figures, then DIR/manifest.json (the "
        "directory is complete). Exit code 0 when the run finished (every envelope held, "
        "contact kept, the joints inside their position, velocity and torque limits), 1 "
        "otherwise (metrics.json says when and why), 2 for bad input, 130/143 when "
        "Ctrl-C/SIGTERM stopped it (nothing is written then).",
    )
    run.add_argument("scenario", help="bundled scenario name (see `pp-pin list`) or TOML file")
    run.add_argument("--out", required=True, type=arg.path, help="output directory")
    run.add_argument("--horizon", type=_HORIZON, help="override the simulated time [s]")
    run.add_argument(
        "--rtol", type=arg.number(0, 1), help="override the integrator's relative tolerance"
    )
    run.add_argument(
        "--atol", type=arg.number(0), help="override the integrator's absolute tolerance"
    )
    run.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    _add_force_option(run)
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set a scenario key, e.g. contact.normal_force.stiffness=5000 (repeatable)",
    )
    run.set_defaults(handler=_run)
    listing = commands.add_parser(
        "list", help="list the bundled scenarios", description="List the bundled scenarios."
    )
    listing.set_defaults(handler=_list)
    plot = commands.add_parser(
        "plot",
        help="draw the figures of a result directory",
        description="Draw Figs 4-7 of a result written by `run`.",
    )
    plot.add_argument("result", help="directory holding result.npz and metrics.json")
    plot.add_argument("--out", type=arg.path, help="where to write the PNGs (default: RESULT)")
    _add_force_option(plot)
    plot.set_defaults(handler=_plot)
    comparison = commands.add_parser(
        "compare",
        help="run the PPC and baseline controllers on a scenario and tabulate them",
        description="Run each controller on the scenario (same task, plant and initial "
        "state); print the main columns, write the full table (DIR/comparison.md and "
        ".csv, or --format), DIR/comparison.png and each run's result files in "
        "DIR/CONTROLLER/. "
        "Exit code 0 once they are written: each run's status is in the table.",
    )
    comparison.add_argument("scenario", help="bundled scenario name or TOML file (type = 'ppc')")
    comparison.add_argument(
        "--controllers",
        default="ppc,pd_pi,impedance",
        help="comma-separated controller types (default: ppc,pd_pi,impedance)",
    )
    comparison.add_argument(
        "--stiffness-scale",
        type=arg.number(0),
        default=1.0,
        help="multiply the contact stiffness k by this factor (default 1)",
    )
    comparison.add_argument("--horizon", type=_HORIZON, help="override the simulated time [s]")
    comparison.add_argument("--out", required=True, type=arg.path, help="output directory")
    _add_force_option(comparison)
    comparison.add_argument(
        "--format",
        type=_formats,
        default=["markdown", "csv"],
        help="formats of the full table in DIR, comma-separated: markdown (comparison.md), "
        "csv, json (default: markdown,csv); the terminal shows its main columns",
    )
    comparison.set_defaults(handler=_compare)
    view = commands.add_parser(
        "view",
        help="replay a result in the browser (local meshcat server)",
        description="Replay a result with meshcat: robot, plane, desired path, tip trace "
        "and force arrow, with a time slider. Starts a meshcat server on 127.0.0.1, prints "
        "its URL and serves until Ctrl-C, SIGTERM or SIGHUP (or --duration), exit code 0; the "
        "server stops with it (and by itself if pp-pin view is killed).",
    )
    _add_replay_arguments(view)
    view.add_argument(
        "--duration",
        type=arg.number(0, 1e7),
        help="serve this long [s] and exit (default: until Ctrl-C, SIGTERM or SIGHUP)",
    )
    view.set_defaults(handler=_view)
    export = commands.add_parser(
        "export-html",
        help="write one self-contained HTML file that replays a result offline",
        description="Write one HTML file (viewer and scene inside, no server, no internet) "
        "that replays a result written by `run`.",
    )
    _add_replay_arguments(export)
    export.add_argument("-o", "--out", required=True, type=arg.path, help="the HTML file to write")
    export.set_defaults(handler=_export_html)
    _add_sweep_parsers(commands)
    _add_advise_parser(commands)
    schema = commands.add_parser(
        "schema",
        help="print the JSON Schema of scenario files (or the docs page)",
        description="Print the JSON Schema of scenario files, the one schema the loader "
        "checks them with; save it and name it on a scenario's first line "
        "(#:schema path/to/scenario.json) for completion and checks in TOML editors.",
    )
    schema.add_argument("--campaign", action="store_true", help="of campaign files instead")
    schema.add_argument(
        "--markdown", action="store_true", help="print docs/scenarios.md (Markdown) instead"
    )
    schema.set_defaults(handler=_schema)
    _add_tune_parser(commands)
    return top


def _add_advise_parser(commands) -> None:
    advise = commands.add_parser(
        "advise",
        help="find the tightest envelopes a sampled loop holds (bisection over runs)",
        description="For each control period and overshoot M, bisect rho_inf of the position "
        "errors (force at its loosest), then of the force error, over runs of the scenario "
        "in sampled mode with its sensors (default: typical noise) and gains. Each search "
        "starts at the scenario's own rho_inf and stays below its rho0; a range refused "
        "before any run is reported as the range's failure, not the loop's. Prints the "
        "step-size advice (and which term makes the physics step small), the expected run "
        "time, then a table of the tightest values and what fails below them.",
    )
    advise.add_argument("scenario", help="bundled scenario name or TOML file (a PPC task)")
    advise.add_argument(
        "--periods",
        type=_periods,
        default=[1e-4, 5e-4, 1e-3, 2e-3, 4e-3],
        help="control periods [s], comma-separated; 1ms or 500us also work "
        "(default: 1e-4,5e-4,1e-3,2e-3,4e-3)",
    )
    advise.add_argument(
        "--overshoots",
        type=arg.numbers(arg.number(0, 1, strict=False)),
        default=[0.0, 0.2],
        help="overshoots M in [0, 1] (default: 0,0.2)",
    )
    advise.add_argument(
        "--iterations", type=arg.integer(0, 50), default=6, help="bisection steps (default 6)"
    )
    advise.add_argument(
        "--force-noise", type=arg.number(0, strict=False), help="force sensor noise [N] (std)"
    )
    advise.add_argument("--horizon", type=_HORIZON, help="override the simulated time [s]")
    advise.add_argument("--workers", type=_WORKERS, help="processes (default: all cores)")
    advise.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario key"
    )
    advise.add_argument("--out", type=arg.path, help="also write the table (Markdown) and a JSON")
    advise.set_defaults(handler=_advise)


def _tune(args: argparse.Namespace) -> int:
    from .scenario import load_scenario
    from .tuning import TuneOptions, tune

    scenario = load_scenario(args.scenario, _overrides(args.set))
    corners = None if args.corners is None else tuple(args.corners)
    options = TuneOptions(
        args.period, args.mode, args.target, args.workers, args.horizon, args.rounds,
        args.chains, corners,
    )  # fmt: skip
    command = "pp-pin tune " + " ".join(args.argv or [args.scenario])
    output = _tune_output(args.out, args.force)
    result = tune(scenario, options, args.out, command, lambda line: print(line, file=sys.stderr))
    with output.transaction(adopt=[n for n in TUNE_FILES if (args.out / n).is_file()]):
        pass  # the files tune wrote in place, listed in the manifest: complete
    t = result.timings
    print(
        f"tune wall time {t['total']:.1f} s (screen {t['screen']:.1f} s, search and "
        f"verification {t['search']:.1f} s)"
    )
    name = "tuned.toml" if result.held else "best_tried.toml"
    print(f"wrote {args.out / name} and {args.out / 'report.md'}", file=sys.stderr)
    if not result.held:
        from .tuning.report import failure_summary

        print(f"pp-pin: tuning did not hold: {failure_summary(result)}", file=sys.stderr)
        return 1
    print(result.candidate.describe())
    return EXIT_OK


TUNE_FILES = ("tuned.toml", "best_tried.toml", "report.md")


def _tune_output(out: Path, force: bool):
    """The tune's output directory, checked before any work (see `pp_pin._output_dir`).

    Its files are claimed (a file of that name pp-pin did not write is refused unless
    ``force``), and so are the folders the tuner replaces: ``trials/`` (its runs, removed
    at the end) and ``verification/`` (a result directory).
    """
    from ._output_dir import MANIFEST, OutputDirectory
    from .exceptions import ResultDirectoryError

    output = OutputDirectory(out, force, kind="tune")
    for name in ("trials", "verification"):
        folder = out / name
        ours = name == "verification" and (folder / MANIFEST).is_file()
        if (folder.exists() or folder.is_symlink()) and not ours and not force:
            raise ResultDirectoryError(
                f"{folder} exists and was not written by pp-pin tune; choose another "
                "directory, or pass --force to overwrite it"
            )
    output.begin(TUNE_FILES)
    return output


def _corners(text: str) -> list[str]:
    items = [v.strip() for v in text.split(",") if v.strip()]
    if len(items) > arg.MAX_VALUES:
        raise argparse.ArgumentTypeError(f"{len(items)} values; at most {arg.MAX_VALUES} are taken")
    values = []
    for item in items:
        if item == "nominal":
            values.append(item)
            continue
        try:
            factor = float(item)
        except ValueError:
            factor = math.nan
        if not (math.isfinite(factor) and factor > 0):
            raise argparse.ArgumentTypeError(
                f"expected 'nominal' or contact stiffness factors > 0, got {item!r}"
            )
        values.append(f"stiffness x{factor:g}")
    return values


def _add_tune_parser(commands) -> None:
    tune = commands.add_parser(
        "tune",
        help="find gains and envelopes that hold with a margin on this arm and loop",
        description="Tune the PPC of a scenario for its arm, task, sampled loop (--period), "
        "sensors, drive limits and plant perturbation: screen gain candidates (range, noise "
        "floor, contact, torque and rate limits, and in twin mode the linearised sampled loop), "
        "simulate the best in parallel to find the tightest envelopes that hold with max |xi| "
        "<= --target of every bound and no torque or rate limit active, verify on every plant "
        "corner, and write OUT/tuned.toml (a scenario `pp-pin run` takes as it is), "
        "OUT/report.md and the verification run's figures. Prints the wall time. Exit code 0 "
        "when the tuned scenario held, 1 when nothing held (OUT/best_tried.toml and the report "
        "say why), 2 for bad input.",
    )
    tune.add_argument("scenario", help="bundled scenario name or TOML file (a PPC task)")
    tune.add_argument("--out", required=True, type=arg.path, help="output directory")
    _add_force_option(tune)
    tune.add_argument(
        "--period",
        type=arg.number(0, 1),
        help="control period T_s [s] (default: the scenario's, or 1e-3)",
    )
    tune.add_argument(
        "--mode",
        choices=("twin", "model-free"),
        default="twin",
        help="twin: the simulator's plant screens and ranks the candidates; model-free: only "
        "kinematics, T_s, sensor specs and limits (default: twin)",
    )
    tune.add_argument(
        "--target",
        type=arg.number(0, 1),
        default=0.8,
        help="margin: max |xi| of every bound, < 1 (0.8)",
    )
    tune.add_argument(
        "--workers", type=_WORKERS, help="processes for the simulations (default: all)"
    )
    tune.add_argument("--horizon", type=_HORIZON, help="simulated time of every run [s]")
    tune.add_argument(
        "--rounds", type=arg.integer(1, 50), default=8, help="envelope-search rounds, 1-50 (8)"
    )
    tune.add_argument(
        "--chains", type=arg.integer(1, 100), default=4, help="gain sets simulated, 1-100 (4)"
    )
    tune.add_argument(
        "--corners",
        type=_corners,
        help="plant corners to verify on besides the scenario's plant: 'nominal' (without "
        "the [plant] perturbation) and/or contact stiffness factors, e.g. nominal,0.5,2 "
        "(default: nominal when the scenario has a [plant])",
    )
    tune.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scenario key")
    tune.set_defaults(handler=_tune, argv=None)


_SWEEP_HELP = """\
Each --set KEY=SPEC varies one dotted scenario key (e.g. contact.friction.mu):
  v1,v2,...      these values (TOML literals: 5000, 1e-3, "power", [0.7, 0.8, 1.5];
                 a bare word is a string); --random picks one uniformly
  lo:hi:N        a grid of N evenly spaced values; lo:hi:N:log: logarithmically spaced
  lo:hi          (--random only) uniform on [lo, hi]; lo:hi:log: log-uniform
Without --random the runs are every combination (grid). Writes OUT/runs.csv (one row per
run: the set values, status, holds, inside_envelope, first violation, xi_max/xi_min/
min_margin per signal, min normal force, contact_lost, peak torques, wall time, ...),
OUT/summary.png and OUT/sweep.json; each row is appended to OUT/runs.jsonl as its run
finishes. A run that fails is a row with status "error" and its message, a worker process
that dies a row with status "crashed" naming the signal. Ctrl-C or SIGTERM stops the
workers and writes the table of the runs that finished. Exit code 0 when every run ran,
1 when some rows are errors or crashes, 2 for a bad scenario, key or spec, 130/143 when
interrupted."""


def _add_run_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("--out", required=True, type=arg.path, help="output directory")
    command.add_argument(
        "--seed", type=arg.integer(0, 2**63 - 1), help="seed of the random samples (default 0)"
    )
    command.add_argument(
        "--workers", type=_WORKERS, help="parallel local processes (default: os.cpu_count())"
    )
    command.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a dask.distributed scheduler (tcp://host:port), or 'local' to start a "
        "LocalCluster of --workers processes (needs pip install 'pp-pin[dask]')",
    )
    command.add_argument(
        "--keep-results", action="store_true", help="also keep each run's files in OUT/runs/NNNN"
    )
    command.add_argument(
        "--table", default="runs.csv", help="table name in OUT: .csv, or .parquet (pyarrow)"
    )
    _add_force_option(command)
    command.set_defaults(handler=_sweep)


def _add_sweep_parsers(commands) -> None:
    sweep = commands.add_parser(
        "sweep",
        help="run many variations of a scenario in parallel; one table of metrics",
        description="Run variations of a scenario in parallel and tabulate their metrics.",
        epilog=_SWEEP_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sweep.add_argument("scenario", help="bundled scenario name (see `pp-pin list`) or TOML file")
    sweep.add_argument(
        "--set", action="append", required=True, metavar="KEY=SPEC", help="a swept key"
    )
    sweep.add_argument("--random", type=_SAMPLES, metavar="N", help="N seeded random samples")
    _add_run_options(sweep)
    campaign = commands.add_parser(
        "campaign",
        help="run a bundled or file-defined sweep (e.g. robustness)",
        description="Run a campaign: a sweep defined in a TOML file (bundled: "
        "pp_pin/scenarios/campaigns/NAME.toml).",
        epilog=_SWEEP_HELP + "\n--set here replaces the campaign's spec of that key or adds one.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    campaign.add_argument("campaign", help="campaign name (e.g. robustness) or TOML file")
    campaign.add_argument("--set", action="append", metavar="KEY=SPEC", help="a swept key")
    campaign.add_argument("--samples", type=_SAMPLES, help="override the number of random samples")
    _add_run_options(campaign)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``pp-pin``; returns the exit code (see `EXIT_OK` and below).

    Every error ends as one line on stderr: ``pp-pin: error: ...`` (exit 2) for bad input,
    ``pp-pin: stopped by SIGNAL`` (128 + its number) for Ctrl-C, SIGTERM or SIGHUP, and,
    as the last resort, ``pp-pin: internal error: ...`` (exit 3) for an exception that is
    a bug (``PP_PIN_TRACEBACK=1`` shows its traceback).
    """
    args = parser().parse_args(argv)
    if getattr(args, "argv", 0) is None:
        args.argv = list(sys.argv[2:] if argv is None else argv[1:])
    handler = _configure_logging()
    with terminate_as_exception():
        try:
            code = args.handler(args)
            sys.stdout.flush()  # here, so that a closed pipe is handled below
            return code
        except (KeyboardInterrupt, Terminated) as stop:
            _say(f"stopped by {signal_name(stop)}")
            return exit_code(stop)
        except PPPinError as exc:
            _say(f"error: {exc}")
            return EXIT_USAGE
        except BrokenPipeError:  # stdout closed by the reader (`pp-pin list | head -1`)
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 128 + signal.SIGPIPE  # as if SIGPIPE had ended it, without a message
        except OSError as exc:
            _say(f"error: {exc}")
            return EXIT_USAGE
        except Exception as exc:  # the last resort: a bug, still no traceback
            if os.environ.get("PP_PIN_TRACEBACK"):
                raise
            _say(
                f"internal error: {type(exc).__name__}: {exc} (a bug in pp-pin: please report "
                "it with the command that caused it; PP_PIN_TRACEBACK=1 shows the traceback)"
            )
            return EXIT_INTERNAL
        finally:
            for name in ("pp_pin", "py.warnings"):
                logging.getLogger(name).removeHandler(handler)
            logging.captureWarnings(False)


def _say(text: str) -> None:
    """One line on stderr, prefixed ``pp-pin: ``."""
    print("pp-pin: " + re.sub(r"\s*\n\s*", " ", text.strip()), file=sys.stderr, flush=True)


if __name__ == "__main__":
    sys.exit(main())
