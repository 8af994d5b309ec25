"""The ``gyroctl`` command line.

Conventions shared by every command (see :mod:`gyroctl.errors`,
:mod:`gyroctl.app.formats`, :mod:`gyroctl.app.folders` and :mod:`gyroctl.config`, where
each is kept):

* ``--config FILE`` reads a TOML file validated against the whole spec; a key that has
  no effect on the command's controller kinds is an error (exit 2) naming every such
  key;
* ``--json`` prints one strict JSON object on standard output (no ``NaN``; undefined
  values are ``null``);
* exit codes: 0 success, 1 a negative result, 2 a user error (one line on standard
  error naming the field and the value, no traceback), 3 a solver or numerical
  failure, 4 an internal error (a bug: the traceback is printed);
* ``--out DIR`` refuses a non-empty folder unless ``--force``, and appears only when
  complete, with a ``run.json`` saying what made it.
"""

from __future__ import annotations

import argparse
import sys
import traceback
import warnings
from collections.abc import Callable, Sequence

from gyroctl._version import __version__
from gyroctl.app.formats import dumps, fmt
from gyroctl.config import Config, default_config_text, load_config
from gyroctl.errors import ExitCode, GyroctlError, UserError
from gyroctl.parameters import PhysicalParameters, as_dimensionless
from gyroctl.plant import modal_analysis

__all__ = ["main", "model_report"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line and exit with code 2."""

    def error(self, message: str):
        self.exit(
            ExitCode.USER_ERROR,
            f"{self.prog}: error: {message} (see '{self.prog} --help')\n",
        )


def _add_config(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config", metavar="FILE", default=None,
        help="TOML config file (default: the built-in defaults; see 'gyroctl config')",
    )


def _add_json(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--json", action="store_true", help="print one strict JSON object on stdout"
    )


def model_report(config: Config) -> dict:
    """The JSON report of ``gyroctl model``.

    Parameters
    ----------
    config : Config
        A validated configuration.

    Returns
    -------
    dict
        ``source`` (``"physical"`` or ``"dimensionless"``), ``dimensionless`` (the
        parameters of Eq. (2)-(4)), ``units`` (``time_unit_s``, ``length_unit_m``,
        ``force_unit_n``, each ``None`` without physical scales), ``modes`` (name,
        natural frequency [rad per t* unit], damping ratio, quality factor, frequency
        [Hz] or ``None``, x fraction, eigenvalues), ``named_by``, ``mode_split``
        [rad per t* unit] and ``mode_split_hz``.
    """
    params = config.gyroscope
    dimless = as_dimensionless(params)
    scales = dimless.scales
    modal = modal_analysis(dimless)
    return {
        "source": "physical" if isinstance(params, PhysicalParameters) else "dimensionless",
        "dimensionless": dimless.as_dict(),
        "units": {
            "time_unit_s": scales.time_unit_s if scales else None,
            "length_unit_m": scales.length_unit_m if scales else None,
            "force_unit_n": scales.force_unit_n if scales else None,
        },
        **modal.as_dict(),
    }


def _cmd_model(args) -> int:
    config = load_config(args.config)
    report = model_report(config)
    if args.json:
        print(dumps(report))
        return ExitCode.OK
    print(f"gyroscope parameters ({report['source']}"
          + (f", from {config.path}" if config.path else ", defaults: paper Sec. IV") + ")")
    print("\ndimensionless parameters, Eq. (2)-(4)")
    for name, value in report["dimensionless"].items():
        print(f"  {name:<12} {value:.6g}")
    units = report["units"]
    print("\nunits: one dimensionless unit of time = " + fmt(units["time_unit_s"]) + " s, "
          "of length = " + fmt(units["length_unit_m"]) + " m, "
          "of force = " + fmt(units["force_unit_n"]) + " N")
    print(f"\nmodes (named by {report['named_by']}; natural frequency in rad per "
          "dimensionless time unit)")
    header = ("mode", "natural_freq", "damping_ratio", "quality_factor", "frequency_hz")
    print("  " + "  ".join(f"{h:>14}" for h in header))
    for mode in report["modes"]:
        row = (
            mode["name"], fmt(mode["natural_frequency"]), fmt(mode["damping_ratio"], ".4g"),
            fmt(mode["quality_factor"], ".5g"), fmt(mode["frequency_hz"], ".6g"),
        )
        print("  " + "  ".join(f"{c:>14}" for c in row))
    print(f"\nmode split: {fmt(report['mode_split'])} rad per time unit"
          + (f" ({fmt(report['mode_split_hz'])} Hz)" if report["mode_split_hz"] else ""))
    return ExitCode.OK


def _add_out(parser: argparse.ArgumentParser, default: str | None) -> None:
    parser.add_argument(
        "--out", metavar="DIR", default=default, required=default is None,
        help="output folder (refused if not empty, unless --force)"
        + (f"; default {default!r}" if default else ""),
    )
    parser.add_argument("--force", action="store_true",
                        help="replace a non-empty output folder (only once complete)")


def _add_engine(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--engine", choices=("fast", "python-control"), default=None,
                        help="simulation engine (default: [simulation] engine)")


def _kinds(args, paper_default: bool = True) -> tuple[str, ...] | None:
    """``--kinds a,b,...`` (checked by :func:`load_config`); without it the paper's three,
    or ``None`` (the config's ``[controller] kind``) when ``paper_default`` is false."""
    from gyroctl.spec import PAPER_KINDS

    if not args.kinds:
        return PAPER_KINDS if paper_default else None
    return tuple(k for k in args.kinds.split(",") if k)


def _add_kinds(parser: argparse.ArgumentParser, what: str,
               default: str = "the paper's three") -> None:
    parser.add_argument("--kinds", default=None, metavar="K1,K2,...",
                        help=f"registered kinds to {what} (default: {default}; the "
                        "others are pid, smc, lqr and adaptive_smc)")


def _scenario(args, kinds=None):
    from gyroctl.scenario import Scenario

    config = load_config(args.config, kinds=kinds)
    scenario = Scenario.from_config(config)
    if getattr(args, "engine", None):
        import dataclasses

        scenario = scenario.replace(
            settings=dataclasses.replace(scenario.settings, engine=args.engine))
    return config, scenario


def _simulation_record(scenario) -> dict:
    st, d = scenario.settings, scenario.disturbance
    return {"engine": st.engine, "method": st.method, "step": st.step,
            "t_final": st.t_final, "transient": st.transient,
            "disturbance_kind": d.kind, "sample_time": d.sample_time, "seed": d.seed}


def _si_metrics(metrics: dict, scales) -> dict:
    """SI counterparts of the metrics that have a physical unit (null without scales)."""
    def conv(key, method):
        value = metrics.get(key)
        if value is None or scales is None:
            return None
        fn = getattr(scales, method)
        return [None if v is None else float(fn(v)) for v in value]

    return {
        "rms_error_m": conv("rms_error", "length_to_metres"),
        "max_error_m": conv("max_error", "length_to_metres"),
        "control_rms_n": conv("control_rms", "force_to_newtons"),
        "control_peak_n": conv("control_peak", "force_to_newtons"),
        "reaching_time_s": conv("reaching_time", "time_to_seconds"),
    }


def _cmd_simulate(args) -> int:
    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.formats import write_csv, write_json
    from gyroctl.errors import ParameterError

    config, scenario = _scenario(args)
    try:
        resp = scenario.simulate()
    except ParameterError as exc:
        raise config.error("simulation", exc) from None
    metrics = {
        "controller": scenario.design.kind,
        "diverged": resp.diverged,
        "message": resp.message,
        **_simulation_record(scenario),
        **resp.metrics,
        **_si_metrics(resp.metrics, scenario.plant.scales),
    }
    with output_folder(args.out, force=args.force) as tmp:
        write_csv(tmp / "trajectory.csv", ["t", *resp.output_labels],
                  [resp.time, *resp.y])
        write_json(tmp / "metrics.json", metrics)
        write_run_record(tmp, config, "simulate", **_simulation_record(scenario))
    if resp.diverged:
        print(f"gyroctl simulate: {scenario.design.kind} {resp.message}; the run up to "
              f"then is in {args.out}", file=sys.stderr)
        return ExitCode.NEGATIVE
    rms = metrics["rms_error"]
    summary = ("no steady-state metrics (t_final <= transient)" if rms is None else
               f"rms tracking error {rms[0]:.4g}, {rms[1]:.4g} "
               f"(t >= {scenario.settings.transient:g})")
    print(f"{scenario.design.kind}: {summary}; wrote {args.out}")
    return ExitCode.OK


def _cmd_reproduce(args) -> int:
    import time

    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.reports import write_reproduction
    from gyroctl.spec import PAPER_KINDS
    from gyroctl.studies.reproduce import reproduce

    start = time.perf_counter()
    config, scenario = _scenario(args, PAPER_KINDS)
    rep = reproduce(config) if not args.engine else _reproduce_with(config, scenario)
    with output_folder(args.out, force=args.force) as tmp:
        files = write_reproduction(rep, tmp)
        write_run_record(tmp, config, "reproduce", **_simulation_record(rep.scenario),
                         simulation_wall_seconds=rep.seconds)
    for v in rep.verdicts:
        verdict = "holds" if v["holds"] else "does not hold"
        adjusted = "holds" if v["holds_adjusted"] else "does not hold"
        print(f"  {v['key']:<11} paper's values: {verdict:<14} adjusted: {adjusted}")
    print(f"reproduction: {len(files)} files in {args.out} "
          f"({time.perf_counter() - start:.1f} s; simulations {rep.seconds:.2f} s)")
    if rep.diverged:
        print(f"gyroctl reproduce: diverged: {', '.join(rep.diverged)} (see report.md)",
              file=sys.stderr)
        return ExitCode.NEGATIVE
    return ExitCode.OK


def _reproduce_with(config, scenario):
    from gyroctl.studies.reproduce import reproduce

    return reproduce(config, scenario=scenario)


def _cmd_analyze(args) -> int:
    import time

    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.reports import summary_lines, write_analysis
    from gyroctl.studies.analysis import analyze

    start = time.perf_counter()
    kinds = _kinds(args)
    config = load_config(args.config, kinds=kinds)
    with output_folder(args.out, force=args.force) as tmp:
        result = analyze(config, kinds)
        files = write_analysis(result, tmp)
        st = result.settings
        write_run_record(tmp, config, "analyze", seed=st.seed, samples=st.samples,
                         vertices=int(sum(o == "vertex" for o in result.uncertainty.origin)),
                         boundary_layer=st.boundary_layer, analysis_wall_seconds=result.seconds)
    if args.json:
        print(dumps(result.as_dict()))
        return ExitCode.OK
    for line in summary_lines(result):
        print(line)
    print(f"analysis: {len(files)} files in {args.out} ({time.perf_counter() - start:.1f} s)")
    return ExitCode.OK


def _cmd_config(args) -> int:
    sys.stdout.write(default_config_text(args.kind))
    return ExitCode.OK


def _cmd_check_gains(args) -> int:
    from gyroctl.analysis import run_checks

    config = load_config(args.config)
    report = run_checks(config)
    if args.json:
        print(dumps(report.as_dict()))
    else:
        print(f"{'check':<18} {'status':<15} {'value':>12}  solver    detail")
        for c in report.checks:
            value = "-" if c.value is None else f"{c.value:.6g}"
            print(f"{c.name:<18} {c.status:<15} {value:>12}  {c.solver or '-':<9} "
                  f"{c.message}")
        print(f"verdict: {report.verdict} (not_applicable checks left out; "
              f"{report.seconds:.2f} s)")
    if report.verdict == "solver_error":
        return ExitCode.NUMERICAL_FAILURE
    return ExitCode.OK if report.feasible else ExitCode.NEGATIVE


def _cmd_gain_map(args) -> int:
    import numpy as np

    from gyroctl import plotting
    from gyroctl.analysis import CheckContext, gain_map
    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.formats import save_figure, write_table
    from gyroctl.errors import ParameterError
    from gyroctl.scenario import Scenario

    config = load_config(args.config)
    scenario = Scenario.from_config(config)
    context = CheckContext.from_config(config)
    m = config.table("lmi.map")
    nx, ny = (int(v) for v in m["resolution"])
    try:
        gmap = gain_map(scenario.design, m["x_gain"], np.linspace(*m["x_range"], nx),
                        m["y_gain"], np.linspace(*m["y_range"], ny), context=context)
    except ParameterError as exc:
        raise config.error("lmi.map", exc) from None
    with output_folder(args.out, force=args.force) as tmp:
        write_table(tmp / "gain_map.csv", gmap.header(), gmap.rows())
        save_figure(plotting.plot_gain_map(gmap, decay_rate=context.settings.decay_rate),
                      tmp / "gain_map.png")
        write_run_record(tmp, config, "gain-map", checks=list(gmap.checks),
                         map_wall_seconds=gmap.seconds)
    feasible = int(np.sum(gmap.status == "feasible"))
    print(f"gain map {m['x_gain']} x {m['y_gain']} ({', '.join(gmap.checks)}): {feasible} "
          f"of {gmap.status.size} points feasible ({gmap.seconds:.1f} s); wrote {args.out}")
    return ExitCode.OK


def _cmd_rate(args) -> int:
    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.reports import datasheet_markdown, write_datasheet
    from gyroctl.progress import Progress
    from gyroctl.studies.rate import datasheet

    config = load_config(args.config)
    with output_folder(args.out, force=args.force) as tmp:
        sheet = datasheet(config, progress=Progress("rate", 1))
        write_datasheet(sheet, tmp)
        write_run_record(tmp, config, "rate", controller=sheet.kind, output=sheet.output,
                         rate_wall_seconds=sheet.seconds)
    if args.json:
        print(dumps(sheet.as_dict()))
    else:
        sys.stdout.write(datasheet_markdown(sheet))
        print(f"rate: datasheet in {args.out} ({sheet.seconds:.1f} s)")
    return ExitCode.OK


def _numbers(text, name, cast=float):
    """A comma-separated list of numbers from the command line (exit 2 if malformed)."""
    if text is None:
        return None
    try:
        return tuple(cast(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise UserError(f"--{name} = {text!r}: must be comma-separated numbers") from None


def _cmd_sample_sweep(args) -> int:
    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.reports import sweep_markdown, write_sweep
    from gyroctl.progress import Progress
    from gyroctl.studies.sampling import DEFAULT_TIMES, sample_sweep

    kinds = _kinds(args, paper_default=False)
    config = load_config(args.config, kinds=kinds)
    times = _numbers(args.sample_times, "sample-times") or DEFAULT_TIMES
    bits = _numbers(args.adc_bits, "adc-bits", int) or ()
    delays = _numbers(args.delays, "delays", int) or ()
    with output_folder(args.out, force=args.force) as tmp:
        sweep = sample_sweep(config, kinds, sample_times=times, adc_bits=bits,
                             delays=delays, progress=Progress("sample-sweep", 1))
        write_sweep(sweep, tmp)
        write_run_record(tmp, config, "sample-sweep", sample_times=list(times),
                         adc_bits=list(bits), delays=list(delays),
                         sample_sweep_wall_seconds=sweep.seconds)
    if args.json:
        print(dumps(sweep.as_dict()))
    else:
        sys.stdout.write(sweep_markdown(sweep))
        print(f"sample-sweep: {len(sweep.rows)} runs in {args.out} ({sweep.seconds:.1f} s)")
    return ExitCode.OK


def _cmd_compare(args) -> int:
    from gyroctl.app.folders import output_folder, write_run_record
    from gyroctl.app.reports import comparison_markdown, write_comparison
    from gyroctl.studies.compare import compare

    kinds = _kinds(args)
    config = load_config(args.config, kinds=kinds)
    users = [_load_user_controller(spec) for spec in args.controller]
    with output_folder(args.out, force=args.force) as tmp:
        result = compare(config, kinds, controllers=users, runs=args.runs,
                         uncertain=args.uncertain)
        write_comparison(result, tmp)
        write_run_record(tmp, config, "compare", kinds=list(kinds),
                         controllers=[getattr(u, "name", "user") for u in users],
                         runs=args.runs, uncertain=args.uncertain,
                         compare_wall_seconds=result.seconds)
    if args.json:
        print(dumps(result.as_dict()))
    else:
        sys.stdout.write(comparison_markdown(result))
        print(f"compare: {len(result.rows)} controllers, {result.runs + result.uncertain} "
              f"runs each ({result.seconds:.1f} s); wrote {args.out}")
    return ExitCode.OK


def _load_user_controller(spec: str):
    """``FILE.py:NAME`` -> the object ``NAME`` of that file (a user's controller)."""
    import importlib.util
    from pathlib import Path

    from gyroctl.errors import UserError

    path, sep, name = spec.rpartition(":")
    if not sep or not path.endswith(".py") or not name:
        raise UserError(f"--controller {spec!r}: must be FILE.py:NAME")
    file = Path(path)
    if not file.is_file():
        raise UserError(f"--controller {spec!r}: no such file {path!r}")
    module_spec = importlib.util.spec_from_file_location(f"gyroctl_user_{file.stem}", file)
    module = importlib.util.module_from_spec(module_spec)
    try:
        module_spec.loader.exec_module(module)
    except Exception as exc:  # the user's file: report, do not crash
        raise UserError(f"--controller {spec!r}: {path} fails to load "
                        f"({type(exc).__name__}: {exc})") from None
    if not hasattr(module, name):
        raise UserError(f"--controller {spec!r}: {path} has no {name!r}")
    return getattr(module, name)


def _build_parser() -> _Parser:
    parser = _Parser(
        prog="gyroctl",
        description="Control-systems toolbox for MEMS vibratory gyroscopes "
        "(Chu, Fei and Hou, IEEE Access 2019), built on python-control.",
    )
    parser.add_argument("--version", action="version", version=f"gyroctl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    from gyroctl.spec import controller_kinds

    p = sub.add_parser("config", help="print the complete default config, with comments; "
                       "keys the kind does not use are commented out")
    p.add_argument("--kind", choices=controller_kinds(), default=None,
                   help="write the config for this controller kind (default: the "
                   "default kind)")
    p.set_defaults(handler=_cmd_config)

    p = sub.add_parser("model", help="gyroscope parameters and modal figures")
    _add_config(p)
    _add_json(p)
    p.set_defaults(handler=_cmd_model)

    p = sub.add_parser("simulate", help="simulate the configured closed loop")
    _add_config(p)
    _add_out(p, None)
    _add_engine(p)
    p.set_defaults(handler=_cmd_simulate)

    p = sub.add_parser("reproduce", help="reproduce Sec. IV of the paper (the main job)")
    _add_config(p)
    _add_out(p, "reproduction")
    _add_engine(p)
    p.set_defaults(handler=_cmd_reproduce)

    p = sub.add_parser("analyze", help="frequency and robustness analysis of the plant "
                       "and of the linearised loops, with parameter uncertainty")
    _add_config(p)
    _add_kinds(p, "analyse")
    _add_out(p, None)
    _add_json(p)
    p.set_defaults(handler=_cmd_analyze)

    p = sub.add_parser("check-gains", help="LMI feasibility checks of the configured gains")
    _add_config(p)
    _add_json(p)
    p.set_defaults(handler=_cmd_check_gains)

    p = sub.add_parser("compare", help="several controllers on the same scenario: "
                       "comparison.csv/.json/.md and figures")
    _add_config(p)
    _add_kinds(p, "compare")
    p.add_argument("--controller", action="append", default=[], metavar="FILE.py:NAME",
                   help="a user's controller (python-control system or Controller) "
                   "from a file; may be repeated")
    p.add_argument("--runs", type=int, default=10,
                   help="disturbance realisations, the same for every controller")
    p.add_argument("--uncertain", type=int, default=0,
                   help="more runs on plants sampled from [uncertainty]")
    _add_out(p, None)
    _add_json(p)
    p.set_defaults(handler=_cmd_compare)

    p = sub.add_parser("rate", help="the rate sensor's datasheet (IEEE 1431/952): scale "
                       "factor, bias, bandwidth, Allan deviation, ARW, bias instability")
    _add_config(p)
    _add_out(p, None)
    _add_json(p)
    p.set_defaults(handler=_cmd_rate)

    p = sub.add_parser("sample-sweep", help="sampled-data controllers over sample times, "
                       "ADC bits and delays: rms error, chattering, surface band")
    _add_config(p)
    _add_kinds(p, "sweep", "[controller] kind")
    p.add_argument("--sample-times", default=None, metavar="T1,T2,...",
                   help="sample times, multiples of the step (default 1e-3,2e-3,4e-3,8e-3)")
    p.add_argument("--adc-bits", default=None, metavar="B1,B2,...",
                   help="ADC word lengths swept at [sampling] sample_time")
    p.add_argument("--delays", default=None, metavar="0,1",
                   help="computation delays swept at [sampling] sample_time")
    _add_out(p, None)
    _add_json(p)
    p.set_defaults(handler=_cmd_sample_sweep)

    p = sub.add_parser("gain-map", help="feasible region over two gains ([lmi.map])")
    _add_config(p)
    _add_out(p, None)
    p.set_defaults(handler=_cmd_gain_map)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``gyroctl`` command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit code (see :class:`gyroctl.errors.ExitCode`).
    """
    parser = _build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler

    def show(message, category, filename, lineno, file=None, line=None):
        # A warning is one line on standard error, like an error, without a source line.
        print(f"gyroctl {args.command}: warning: {message}", file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default", UserWarning)
            warnings.showwarning = show
            return int(handler(args))
    except GyroctlError as exc:
        print(f"gyroctl {args.command}: error: {exc}", file=sys.stderr)
        return int(exc.exit_code)
    except KeyboardInterrupt:
        print(f"gyroctl {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return int(ExitCode.OK)
    except Exception:  # a bug: show it in full
        traceback.print_exc()
        print(f"gyroctl {args.command}: internal error (a bug in gyroctl {__version__}; "
              "please report it with the traceback above)", file=sys.stderr)
        return int(ExitCode.INTERNAL_ERROR)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
