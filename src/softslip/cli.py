"""The ``softslip`` command.

    softslip list                                   built-in scenarios
    softslip run SCENARIO_OR_FILE [--out DIR] [--dt DT] [--t-end T] [--set key=value ...]
                 [--overwrite] [--max-memory SIZE] [--figures [--format png|svg|pdf]]
    softslip sweep SCENARIO [--grid K=V1,V2 ...] [--random K=uniform:LO:HI ...] [--samples N]
                   [--seed S] [-j N | --dask ADDRESS|local [--workers N]] [--resume] [--force]
                                                    a study (docs/studies.md)
    softslip paper [--out DIR] [--quick] [--update-docs]
                                                    every paper scenario, figures, report, replays
    softslip replay DIR [--html FILE]               Meshcat replay (needs the viz extra)
    softslip --version
    softslip mujoco SCENARIO_OR_FILE [--out DIR] ... the scenario in MuJoCo (needs the mujoco extra)
    softslip compare DIR_A DIR_B [--out DIR]        two runs overlaid, with a metric table
    softslip bench [--only NAME ...] [--repeat N] [--json FILE]   step-loop benchmark

Every command also takes ``--debug`` (a traceback with the one-line error).

Exit codes (docs/conventions.md, "Exit codes"), the same for run, sweep, paper, mujoco and replay:
    0   ok
    1   a run finished but stopped early: its status (summary.json) is not "ok"
    2   bad input, or the output cannot be written: nothing was written; also a bare
        ``softslip`` (it prints the help with the commands)
    3   a study finished, and some of its samples are not "ok" (study.json has each status)
        (1 also when a study's worker process died; rerun with --resume)
    70  internal error (a bug in softslip; rerun with --debug and report the traceback)
    130 interrupted (Ctrl-C)
    141 (128 + SIGPIPE) the reader of the output went away (``softslip list | head``), quietly
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

from .errors import SoftslipError

EXIT_OK, EXIT_STOPPED, EXIT_BAD_INPUT, EXIT_FAILED_SAMPLES = 0, 1, 2, 3
EXIT_INTERNAL, EXIT_INTERRUPTED = 70, 130


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="softslip",
        description="Planar soft-finger slippage (Fakhari et al. 2019).",
        epilog="--debug (any command): print the traceback of an error. Exit codes: 0 ok, 1 a run "
        "stopped early, 2 bad input (nothing written), 3 a study has failed samples, 130 "
        "interrupted.",
    )
    p.add_argument("--version", action="version", version=f"softslip {_version()}")
    sub = p.add_subparsers(dest="cmd", metavar="COMMAND")
    sub.add_parser("list", help="list the built-in scenarios")
    r = sub.add_parser("run", help="run one scenario")
    r.add_argument("scenario", help="built-in scenario name or path to a TOML file")
    r.add_argument("--out", type=Path, default=None, help="output folder (default: results/NAME)")
    r.add_argument("--dt", type=float, default=None, help="time step [s]")
    r.add_argument("--t-end", type=float, default=None, help="duration [s]")
    r.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario value, e.g. controller.N_ini=0.5 (repeatable)",
    )
    r.add_argument("--figures", action="store_true", help="also write the run's figures")
    r.add_argument(
        "--format",
        choices=("png", "svg", "pdf"),
        default="png",
        help="file format of --figures (default png)",
    )
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an existing run folder whole (default: refuse a non-empty --out)",
    )
    r.add_argument(
        "--max-memory",
        default=None,
        metavar="SIZE",
        help="largest memory the run's records may take, e.g. 8G (default 2G)",
    )
    _sweep_parser(sub)
    pp = sub.add_parser("paper", help="run every paper scenario; write figures and the report")
    pp.add_argument("--out", type=Path, default=Path("results/paper"), help="output folder")
    pp.add_argument(
        "--report",
        type=Path,
        default=None,
        help="where to write the reproduction report (default: OUT/report.md, beside its figures)",
    )
    pp.add_argument(
        "--update-docs",
        action="store_true",
        help="also regenerate the checkout's tracked docs/paper-reproduction.md and docs/figures/",
    )
    pp.add_argument(
        "--quick",
        action="store_true",
        help="short check: each scenario for 0.3 s, no studies or comparisons (about 10 s)",
    )
    pp.add_argument("--no-replay", action="store_true", help="skip the HTML replays")
    pp.add_argument("--quiet", action="store_true", help="no progress lines")
    mj = sub.add_parser("mujoco", help="run one scenario in MuJoCo (the twin; mujoco extra)")
    mj.add_argument("scenario", help="built-in scenario name or path to a TOML file")
    mj.add_argument(
        "--out", type=Path, default=None, help="output folder (default: results/NAME-mujoco)"
    )
    mj.add_argument("--dt", type=float, default=None, help="time step [s] (both engines)")
    mj.add_argument("--t-end", type=float, default=None, help="duration [s]")
    mj.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scenario value, e.g. mujoco.impratio=1 (repeatable)")
    mj.add_argument("--figures", action="store_true", help="also write the run's figures")
    mj.add_argument("--quiet", action="store_true", help="no progress bar")
    mj.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an existing run folder whole (default: refuse a non-empty --out)",
    )
    cp = sub.add_parser("compare", help="overlay two run folders; table of metric differences")
    cp.add_argument("dir_a", type=Path, help="run folder A (e.g. softslip)")
    cp.add_argument("dir_b", type=Path, help="run folder B (e.g. its MuJoCo twin)")
    cp.add_argument("--out", type=Path, default=None,
                    help="output folder (default: DIR_B/compare-<name of DIR_A>)")
    bp = sub.add_parser("bench", help="benchmark the step loop (docs/performance.md)")
    bp.add_argument("--only", nargs="+", default=None, metavar="NAME", help="scenarios to time")
    bp.add_argument("--repeat", type=int, default=3, help="runs per case, best taken (default 3)")
    bp.add_argument("--no-scaling", action="store_true", help="skip the joints/t_end/dt tables")
    bp.add_argument("--no-mujoco", action="store_true", help="do not time the MuJoCo twin")
    bp.add_argument("--json", type=Path, default=None, metavar="FILE", help="also write JSON")
    rp = sub.add_parser("replay", help="replay a run folder in Meshcat", add_help=False)
    rp.add_argument("args", nargs=argparse.REMAINDER)
    return p


def _version() -> str:
    from . import __version__

    return __version__


def _sweep_parser(sub) -> None:
    w = sub.add_parser(
        "sweep",
        help="run a study: a grid, random samples, or the scenario's [study] (docs/studies.md)",
    )
    w.add_argument("scenario", nargs="?", help="built-in scenario name or TOML file "
                   "(optional with --resume --out DIR)")
    w.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="vary KEY over the values (repeatable: the Cartesian product)")
    w.add_argument("--random", action="append", default=[], metavar="KEY=DIST:A:B",
                   help="draw KEY per sample: uniform:LO:HI or normal:MEAN:STD[:LO:HI] "
                   "(repeatable)")
    w.add_argument("--samples", type=int, default=None, help="number of random samples")
    w.add_argument("--seed", type=int, default=None, help="study seed (a whole number >= 0)")
    w.add_argument("--range", type=float, default=None,
                   help="relative spread of an uncertainty study, in (0, 1)")
    w.add_argument("-j", "--jobs", type=int, default=1, help="local worker processes")
    w.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="a dask.distributed scheduler (tcp://host:8786), or 'local'")
    w.add_argument("--workers", type=int, default=None,
                   help="worker processes of --dask local (default 2)")
    w.add_argument("--out", type=Path, default=None, help="study folder (default: results/NAME)")
    w.add_argument("--dt", type=float, default=None, help="time step [s] of every sample")
    w.add_argument("--t-end", type=float, default=None, help="duration [s] of every sample")
    w.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario value for every sample, before the variations")
    w.add_argument("--keep-runs", action="store_true",
                   help="keep every sample's run folder (default: the failures' only)")
    w.add_argument("--resume", action="store_true",
                   help="continue the study in --out (must exist); without a scenario, use the "
                   "definition stored there")
    w.add_argument("--force", action="store_true",
                   help="start again in a folder that holds another study (deletes its rows)")
    w.add_argument("--metric", action="append", default=[],
                   help="a summary metric for the figures (repeatable)")
    w.add_argument("--no-figures", action="store_true", help="write no figures")
    w.add_argument("--quiet", action="store_true", help="no progress bar")


def _fail(msg: str, code: int = 2) -> int:
    print(f"softslip: error: {' '.join(str(msg).split())}", file=sys.stderr)
    return code


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code (see the module docstring)."""
    try:
        code = _guarded(argv)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        # the reader (e.g. `head`) closed the pipe: stop quietly. Point stdout at devnull so the
        # interpreter's final flush does not raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return 141


def _guarded(argv: list[str] | None = None) -> int:
    """Run a command; every error is one line on stderr: a SoftslipError (bad input, an output that cannot be
    written) exits 2, an OSError or MemoryError outside the simulation too; any other exception is
    a bug and exits 70. ``--debug`` re-raises instead, for the traceback.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    try:
        with warnings.catch_warnings():
            if not debug:  # numpy's overflow warnings: the status or the error names the cause
                warnings.simplefilter("ignore", RuntimeWarning)
            return _main(argv)
    except SoftslipError as exc:
        if debug:
            raise
        return _fail(_one_line(exc) or type(exc).__name__)
    except KeyboardInterrupt:
        if debug:
            raise
        return _fail("interrupted", EXIT_INTERRUPTED)
    except _UsageError as exc:
        return _fail(str(exc))
    except BrokenPipeError:
        raise  # main() ends quietly
    except (OSError, MemoryError, RecursionError) as exc:
        if debug:
            raise
        where = f"{exc.filename}: " if isinstance(exc, OSError) and exc.filename else ""
        return _fail(f"{where}{type(exc).__name__}: {_one_line(exc)}")
    except Exception as exc:
        if debug:
            raise
        return _fail(
            f"internal error: {type(exc).__name__}: {_one_line(exc)} (a bug in softslip; rerun "
            "with --debug and report the traceback)",
            EXIT_INTERNAL,
        )


def _one_line(exc: BaseException, limit: int = 500) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _main(argv: list[str]) -> int:
    if argv and argv[0] == "replay":
        try:
            import softslip_viz
        except ImportError as exc:
            return _fail(f"the replay needs the viz extra: pip install -e '.[viz]' ({exc})")
        return int(softslip_viz.main(argv[1:]))
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_BAD_INPUT
    if args.cmd is None:  # bare `softslip`: the help, with the commands
        parser.print_help()
        return EXIT_BAD_INPUT
    if args.cmd == "list":
        from .scenario import builtin_names, load_scenario

        for name in builtin_names():
            print(f"{name:18s} {load_scenario(name).params['description']}")
        return EXIT_OK
    if args.cmd == "run":
        return _run(args)
    if args.cmd == "sweep":
        return _sweep(args)
    if args.cmd == "mujoco":
        return _mujoco(args)
    if args.cmd == "bench":
        from .bench import main as bench_main

        return bench_main(
            args.only, args.repeat, not args.no_scaling, args.json, not args.no_mujoco
        )
    if args.cmd == "compare":
        from .compare import compare_runs

        doc = compare_runs(args.dir_a, args.dir_b, args.out)
        print(f"compare: {doc['a']['label']} vs {doc['b']['label']} -> {doc['files'][0]}")
        return EXIT_OK
    if args.cmd == "paper":
        from .paper import check_options, run_paper
        from .runfolder import preflight_dir

        check_options(quick=args.quick, update_docs=args.update_docs)
        preflight_dir(args.out)
        if args.report is not None:
            if args.report.is_dir():
                return _fail(
                    f"--report {args.report} is a folder; give a file name, e.g. report.md"
                )
            preflight_dir(args.report.parent or Path("."), "--report folder")
        return run_paper(
            args.out,
            report=args.report,
            replay=not args.no_replay,
            progress=not args.quiet,
            quick=args.quick,
            update_docs=args.update_docs,
        )
    return EXIT_BAD_INPUT


def _scenario_of(args):
    """The scenario a run-like command names, with its --set, --dt and --t-end applied."""
    from .scenario import load_scenario, parse_set

    scenario = load_scenario(args.scenario)
    overrides = parse_set(args.set)
    if args.dt is not None:
        overrides["sim.dt"] = args.dt
    if args.t_end is not None:
        overrides["sim.t_end"] = args.t_end
    return scenario.with_overrides(overrides) if overrides else scenario


def _run(args) -> int:
    from .runner import run_scenario

    max_memory = None
    if args.max_memory is not None:
        from .guards import parse_size

        try:
            max_memory = parse_size(args.max_memory)
        except ValueError:
            return _fail(f"--max-memory {args.max_memory!r}: expected a size such as 4G, 512M "
                         "or a number of bytes")
    scenario = _scenario_of(args)
    out = args.out if args.out is not None else Path("results") / scenario.name
    if "study" in scenario.params:  # the same as `softslip sweep` of it on one worker
        from .study import from_scenario

        return _run_study_cli(from_scenario(scenario), out, args)
    run = run_scenario(
        scenario,
        out,
        progress=not args.quiet,
        overwrite=args.overwrite,
        figures=args.format if args.figures else False,
        max_memory=max_memory,
    )
    m = run.summary["metrics"]
    if not m:  # stopped before a second sample: no metrics
        return _fail(run.summary["status"], EXIT_STOPPED)
    line = (
        f"{scenario.name}: {run.summary['status']}; max tracking error "
        f"{m['max_tracking_error_m']:.4g} m, peak delta_s {m['peak_delta_s']:.4g} m/s, "
        f"final N_c {m['final_N_c']:.4g} N, wall {run.summary['wall_time_s']:.2f} s -> {out}"
    )
    if run.summary["status"] != "ok":
        print(line)
        return _fail(run.summary["status"], EXIT_STOPPED)
    print(line)
    return 0


def _sweep(args) -> int:
    if (args.jobs > 1 and args.dask is None) or (args.dask == "local" and args.jobs == 1):
        # the workers' fork server warms up (imports, compiled kernels) on the other core while
        # this process imports the study machinery and validates the study (softslip._forkserver)
        from ._forkserver import start

        start(dask=args.dask is not None)
    from .study import StudyError, from_parts, load_definition

    if args.jobs < 1:
        raise StudyError(f"-j {args.jobs}: must be a whole number >= 1")
    if args.dask is not None and args.jobs != 1:
        raise StudyError("-j and --dask exclude each other: --dask local --workers N")
    if args.workers is not None and args.dask != "local":
        raise StudyError("--workers needs --dask local")
    if args.scenario is None:
        if not (args.resume and args.out is not None):
            raise StudyError("sweep needs a scenario, or --resume --out DIR")
        if args.grid or args.random or args.set or args.dt or args.t_end or args.samples:
            raise StudyError("--resume without a scenario takes no variations or overrides")
        return _run_study_cli(load_definition(args.out), args.out, args)
    scenario = _scenario_of(args)
    if args.grid and args.random:
        raise StudyError("--grid and --random exclude each other (one study kind at a time)")
    if args.grid:
        if args.samples is not None or args.range is not None:
            raise StudyError("--samples and --range do not apply to a --grid study")
        study = {"kind": "grid", "grid": _parse_grid(args.grid), "seed": args.seed or 0}
    elif args.random:
        if args.range is not None:
            raise StudyError("--range applies to an uncertainty study only")
        study = {"kind": "random", "random": _parse_random(args.random), "seed": args.seed or 0,
                 "samples": 20 if args.samples is None else args.samples}
    elif "study" in scenario.params:
        study = dict(scenario.params["study"])
        for key in ("samples", "seed", "range"):
            if getattr(args, key) is not None:
                study[key] = getattr(args, key)
    else:
        raise StudyError(
            f"{scenario.source} has no [study]: give --grid KEY=V1,V2,... or "
            "--random KEY=uniform:LO:HI (docs/studies.md)"
        )
    out = args.out if args.out is not None else Path("results") / scenario.name
    return _run_study_cli(from_parts(scenario, study), out, args)


def _parse_grid(items: list[str]) -> dict:
    import tomllib

    from .scenario import parse_set
    from .study import StudyError

    out: dict = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip() or not text.strip():
            raise StudyError(f"--grid {item!r}: expected KEY=V1,V2,..., e.g. controller.K_s=5,10,20")
        try:
            values = tomllib.loads(f"v = [{text}]")["v"]
        except tomllib.TOMLDecodeError:  # bare words: controller.reading=same-step,delayed
            values = [parse_set([f"v={v}"])["v"] for v in text.split(",")]
        out[key.strip()] = values
    return out


def _parse_random(items: list[str]) -> dict:
    from .study import StudyError

    out: dict = {}
    for item in items:
        key, sep, text = item.partition("=")
        parts = text.split(":")
        try:
            nums = [float(x) for x in parts[1:]]
        except ValueError:
            nums = None
        if not sep or nums is None or parts[0] not in ("uniform", "normal") or (
            parts[0] == "uniform" and len(nums) != 2) or (
            parts[0] == "normal" and len(nums) not in (2, 4)
        ):
            raise StudyError(
                f"--random {item!r}: expected KEY=uniform:LO:HI or KEY=normal:MEAN:STD[:LO:HI], "
                "e.g. ground.mu=uniform:0.05:0.2"
            )
        if parts[0] == "uniform":
            out[key.strip()] = {"dist": "uniform", "lo": nums[0], "hi": nums[1]}
        else:
            spec = {"dist": "normal", "mean": nums[0], "std": nums[1]}
            if len(nums) == 4:
                spec.update(lo=nums[2], hi=nums[3])
            out[key.strip()] = spec
    return out


def _run_study_cli(defn, out: Path, args) -> int:
    from .study import WorkerLost, make_executor, run_study

    executor = make_executor(
        getattr(args, "jobs", 1), getattr(args, "dask", None), getattr(args, "workers", None)
    )
    try:
        result = run_study(
            defn,
            out,
            executor,
            keep_runs=getattr(args, "keep_runs", False),
            force=getattr(args, "force", False) or getattr(args, "overwrite", False),
            resume=getattr(args, "resume", False),
            progress=not args.quiet,
            figures=not getattr(args, "no_figures", False),
            metrics=getattr(args, "metric", None) or None,
        )
    except WorkerLost as exc:
        return _fail(str(exc), 1)
    print(result.summary_line())
    return result.exit_code


def _mujoco(args) -> int:

    scenario = _scenario_of(args)
    try:
        from .mujoco import run_twin
    except SoftslipError as exc:
        return _fail(str(exc))
    out = args.out if args.out is not None else Path("results") / f"{scenario.name}-mujoco"
    run = run_twin(scenario, out, progress=not args.quiet, overwrite=args.overwrite)
    m = run.summary["metrics"]
    if not m:
        return _fail(run.summary["status"], 1)
    if args.figures:
        from .figures import run_figures

        run_figures(out, out / "figures")
    print(
        f"{scenario.name} (mujoco): {run.summary['status']}; max tracking error "
        f"{m['max_tracking_error_m']:.4g} m, peak delta_s {m['peak_delta_s']:.4g} m/s, "
        f"final N_c {m['final_N_c']:.4g} N, wall {run.summary['wall_time_s']:.2f} s -> {out}"
    )
    if run.summary["status"] != "ok":
        return _fail(run.summary["status"], 1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
