"""The ``gyroctl`` command line.

Conventions shared by every command (see :mod:`gyroctl.errors`, :mod:`gyroctl.jsonio`,
:mod:`gyroctl.output` and :mod:`gyroctl.config`, where each is kept):

* ``--config FILE`` reads a TOML file validated against the whole schema;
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
from collections.abc import Callable, Sequence

from gyroctl._version import __version__
from gyroctl.config import Config, default_config_text, load_config
from gyroctl.errors import ExitCode, GyroctlError
from gyroctl.jsonio import dumps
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


def _fmt(value, spec: str = ".6g") -> str:
    if value is None:
        return "-"
    return format(value, spec)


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
    print("\nunits: one dimensionless unit of time = " + _fmt(units["time_unit_s"]) + " s, "
          "of length = " + _fmt(units["length_unit_m"]) + " m, "
          "of force = " + _fmt(units["force_unit_n"]) + " N")
    print(f"\nmodes (named by {report['named_by']}; natural frequency in rad per "
          "dimensionless time unit)")
    header = ("mode", "natural_freq", "damping_ratio", "quality_factor", "frequency_hz")
    print("  " + "  ".join(f"{h:>14}" for h in header))
    for mode in report["modes"]:
        row = (
            mode["name"], _fmt(mode["natural_frequency"]), _fmt(mode["damping_ratio"], ".4g"),
            _fmt(mode["quality_factor"], ".5g"), _fmt(mode["frequency_hz"], ".6g"),
        )
        print("  " + "  ".join(f"{c:>14}" for c in row))
    print(f"\nmode split: {_fmt(report['mode_split'])} rad per time unit"
          + (f" ({_fmt(report['mode_split_hz'])} Hz)" if report["mode_split_hz"] else ""))
    return ExitCode.OK


def _cmd_config(args) -> int:
    sys.stdout.write(default_config_text())
    return ExitCode.OK


def _build_parser() -> _Parser:
    parser = _Parser(
        prog="gyroctl",
        description="Control-systems toolbox for MEMS vibratory gyroscopes "
        "(Chu, Fei and Hou, IEEE Access 2019), built on python-control.",
    )
    parser.add_argument("--version", action="version", version=f"gyroctl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("config", help="print the complete default config, with comments")
    p.set_defaults(handler=_cmd_config)

    p = sub.add_parser("model", help="gyroscope parameters and modal figures")
    _add_config(p)
    _add_json(p)
    p.set_defaults(handler=_cmd_model)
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
    try:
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
