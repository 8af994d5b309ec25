"""Configuration files (TOML): the schema, its defaults and its validation.

One schema describes every table any gyroctl command reads. Every command validates
the whole file against the whole schema, then uses the tables it needs:

* a missing key takes its default;
* an unknown key or table is an error (a typo must never fall back silently to a
  default), and so is a value of the wrong type or out of range; the message names
  the file, the key and the value;
* ``[gyroscope]`` (physical parameters, SI units) and ``[gyroscope.dimensionless]``
  (the dimensionless parameters of the paper's Eq. (2)-(4)) are alternatives: giving
  both is an error.

``gyroctl config`` prints :func:`default_config_text`, the complete default file with
a comment on every key, as a starting point.

To add a table, add a :class:`Table` to :data:`SCHEMA`; nothing else changes.
"""

from __future__ import annotations

import difflib
import json
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gyroctl.errors import ConfigError, ParameterError
from gyroctl.parameters import (
    DIMENSIONLESS_FIELDS,
    PAPER_DIMENSIONLESS,
    PAPER_PARAMETERS,
    PHYSICAL_FIELDS,
    DimensionlessParameters,
    PhysicalParameters,
)

__all__ = [
    "SCHEMA",
    "Config",
    "Key",
    "Table",
    "default_config_text",
    "load_config",
    "parse_config",
    "to_toml",
]


@dataclass(frozen=True)
class Key:
    """One key of a config table.

    Parameters
    ----------
    name : str
        The key as written in the file.
    default : object
        The value a missing key takes.
    kind : str
        ``"float"`` (a finite number), ``"int"``, ``"bool"``, ``"str"``, ``"pair"``
        (a list of two finite numbers, one per axis), or ``"vector"`` (a list of
        ``length`` finite numbers).
    doc : str
        One-line description, printed as the key's comment by ``gyroctl config``.
    unit : str
        Unit, in brackets in the comment (``"-"`` for dimensionless).
    choices : tuple of str, optional
        Allowed values of a ``"str"`` key.
    check : callable, optional
        ``check(value)`` returns ``None`` if the value is valid, or the reason it is
        not, phrased to follow "must" (``"be > 0"``).
    length : int, optional
        Number of entries of a ``"vector"`` key.
    """

    name: str
    default: Any
    kind: str
    doc: str
    unit: str = "-"
    choices: tuple[str, ...] | None = None
    check: Callable[[Any], str | None] | None = None
    length: int = 2


@dataclass(frozen=True)
class Table:
    """One table of the config schema.

    Parameters
    ----------
    name : str
        Dotted table name (``"gyroscope.dimensionless"``).
    doc : str
        Description, printed above the table by ``gyroctl config``.
    keys : tuple of Key
        The table's keys.
    alternative_to : str, optional
        Name of a table this one replaces: giving both is an error, and
        ``gyroctl config`` prints this one commented out.
    """

    name: str
    doc: str
    keys: tuple[Key, ...]
    alternative_to: str | None = None

    def key(self, name: str) -> Key:
        """The :class:`Key` called ``name``."""
        for k in self.keys:
            if k.name == name:
                return k
        raise KeyError(name)

    def defaults(self) -> dict[str, Any]:
        """The table's default values."""
        return {k.name: k.default for k in self.keys}


def positive(value) -> str | None:
    """Check for :class:`Key`: the value must be > 0."""
    return None if value > 0 else "be > 0"


def non_negative(value) -> str | None:
    """Check for :class:`Key`: the value must be >= 0."""
    return None if value >= 0 else "be >= 0"


_PHYSICAL_DOCS = {
    "mass": ("proof mass m", "kg"),
    "k_xx": ("spring constant of the x axis", "N/m"),
    "k_yy": ("spring constant of the y axis", "N/m"),
    "k_xy": ("coupling stiffness between the axes", "N/m"),
    "d_xx": ("damping constant of the x axis", "N s/m"),
    "d_yy": ("damping constant of the y axis", "N s/m"),
    "d_xy": ("coupling damping between the axes", "N s/m"),
    "omega_z": ("angular rate about z, Omega_z", "rad/s"),
    "q0": ("reference length q0 (the unit of dimensionless position)", "m"),
    "omega0": ("reference frequency omega0 (dimensionless time t* = omega0 t)", "rad/s"),
}
_DIMENSIONLESS_DOCS = {
    "omega_x_sq": "omega_x^2 = k_xx / (m omega0^2)",
    "omega_y_sq": "omega_y^2 = k_yy / (m omega0^2)",
    "omega_xy": "omega_xy = k_xy / (m omega0^2)",
    "d_xx": "d_xx / (m omega0)",
    "d_yy": "d_yy / (m omega0)",
    "d_xy": "d_xy / (m omega0)",
    "omega_z": "Omega_z / omega0",
}

# Gains a gain map can vary (gyroctl.gains.MAP_GAINS; repeated here because the schema
# sits below the laws and may not import them, and a test holds the two equal).
_MAP_GAINS = ("c1", "lambda1", "lambda2", "rho")

SCHEMA: dict[str, Table] = {
    "gyroscope": Table(
        "gyroscope",
        "Physical gyroscope parameters in SI units; default: Chu, Fei and Hou (2019), "
        "Sec. IV, with omega0 = 1000 rad/s (the paper prints Hz; only rad/s gives its "
        "dimensionless values).",
        tuple(
            Key(name, getattr(PAPER_PARAMETERS, name), "float", *_PHYSICAL_DOCS[name])
            for name in PHYSICAL_FIELDS
        ),
    ),
    "gyroscope.dimensionless": Table(
        "gyroscope.dimensionless",
        "Alternative to [gyroscope]: the dimensionless parameters of Eq. (2)-(4). With "
        "this table the physical scales are unknown, and SI outputs are null.",
        tuple(
            Key(name, getattr(PAPER_DIMENSIONLESS, name), "float", _DIMENSIONLESS_DOCS[name])
            for name in DIMENSIONLESS_FIELDS
        ),
        alternative_to="gyroscope",
    ),
    "controller": Table(
        "controller",
        "The controller and its gains; keys are the paper's symbols (Sec. III-IV), "
        "defaults the paper's values where it gives them (see the docs page 'Theory "
        "and departures from the paper' for the others).",
        (
            Key("kind", "nbpidgsmfc", "str", "BPIDGSMC, NBPIDGSMC (RBF) or NBPIDGSMFC "
                "(RBF and fuzzy switching)", "", choices=("bpidgsmc", "nbpidgsmc",
                                                           "nbpidgsmfc")),
            Key("c1", 10.0, "float", "backstepping gain c1 of Eq. (11) (paper: c(0) = 10)",
                "1/time unit"),
            Key("lambda1", 100.0, "float", "proportional gain lambda1 of the surface (17)",
                "1/time unit"),
            Key("lambda2", 10.0, "float", "integral gain lambda2 of the surface (17)",
                "1/time unit^2"),
            Key("k", 100.0, "float", "decay rate k of the global term f = f0 exp(-k t)",
                "1/time unit", check=non_negative),
            Key("rho", 100.0, "float", "switching gain rho (fixed gain of BPIDGSMC and "
                "NBPIDGSMC)", "force units", check=non_negative),
            Key("delta", 0.1, "float", "regularisation delta of S e1'e2 / (|S|^2 + "
                "delta^2) (the paper's term is singular at S = 0)", "surface units",
                check=positive),
            Key("boundary_layer", 0.0, "float", "boundary layer phi of rho S / max(|S|, "
                "phi); 0 is the paper's hard switching", "surface units",
                check=non_negative),
            Key("F", 50.0, "float", "learning rate F of the RBF weights, Eq. (34)",
                check=non_negative),
            Key("gamma", 10.0, "float", "learning rate gamma of the fuzzy parameters, "
                "Eq. (46)", check=non_negative),
            Key("rbf_input", "state", "str", "RBF input: the state [q, q'] (Gamma(X) is a "
                "function of it) or the paper's literal error [e, e']", "",
                choices=("state", "error")),
            Key("rbf_grid", 3, "int", "Gaussian nodes per input dimension (rbf_grid^4 "
                "nodes on a grid over [-1, 1]^4, scaled)", "",
                check=lambda v: None if 1 <= v <= 9 else "be between 1 and 9"),
            Key("rbf_width", 1.0, "float", "width sigma of the Gaussians, scaled units",
                check=positive),
            Key("rbf_scale", [1.5, 1.5, 7.0, 7.0], "vector", "scales of the RBF input "
                "(ranges of q and q' on the paper's reference)", check=positive, length=4),
            Key("rbf_linear", False, "bool", "append the scaled input as four linear "
                "features (Gamma(X) is linear in X)", ""),
            Key("fuzzy_centres", [-10.0, 0.0, 10.0], "vector", "centres of the "
                "memberships NM, ZO, PM (paper Sec. IV)", "surface units", length=3),
            Key("fuzzy_width", 5.0, "float", "width of the memberships exp(-((S - c) / "
                "width)^2) (paper Sec. IV)", "surface units", check=positive),
            Key("fuzzy_normalised", True, "bool", "normalise the fuzzy basis "
                "(centre-average defuzzifier)", ""),
            Key("theta0", [-100.0, 0.0, 100.0], "vector", "initial fuzzy parameters "
                "(NM, ZO, PM) on each axis", "force units", length=3),
        ),
    ),
    "reference": Table(
        "reference",
        "Reference trajectory qd_i = amplitude_i sin(frequency_i t) (paper Sec. IV).",
        (
            Key("amplitude", [1.0, 1.0], "pair", "amplitude per axis [x, y]"),
            Key("frequency", [6.17, 5.11], "pair", "angular frequency per axis [x, y]",
                "rad per time unit"),
        ),
    ),
    "disturbance": Table(
        "disturbance",
        "Disturbance force, sampled every sample_time and held. The paper uses "
        "10 randn per axis and gives no sample time.",
        (
            Key("kind", "gaussian", "str", "kind of disturbance", "",
                choices=("none", "constant", "sinusoid", "gaussian")),
            Key("value", [0.0, 0.0], "pair", "constant: force per axis", "force units"),
            Key("amplitude", [0.0, 0.0], "pair", "sinusoid: amplitude per axis",
                "force units"),
            Key("frequency", [0.0, 0.0], "pair", "sinusoid: angular frequency per axis",
                "rad per time unit"),
            Key("phase", [0.0, 0.0], "pair", "sinusoid: phase per axis", "rad"),
            Key("std", [10.0, 10.0], "pair", "gaussian: standard deviation per axis",
                "force units", check=non_negative),
            Key("sample_time", 1e-3, "float", "hold time of each sample, a multiple of "
                "simulation.step", "time units", check=positive),
            Key("seed", 0, "int", "gaussian: seed (run i of a batch draws from "
                "SeedSequence(seed).spawn(N)[i])", "", check=non_negative),
        ),
    ),
    "simulation": Table(
        "simulation",
        "Fixed-step simulation. The chattering of the hard switching law depends on "
        "the step: reports state it.",
        (
            Key("t_final", 20.0, "float", "horizon (the paper gives none)", "time units",
                check=positive),
            Key("step", 1e-3, "float", "fixed step", "time units", check=positive),
            Key("method", "rk4", "str", "fixed-step method", "", choices=("rk4", "euler")),
            Key("engine", "fast", "str", "compiled engine or python-control's "
                "interconnection", "", choices=("fast", "python-control")),
            Key("initial_state", [0.0, 0.0, 0.0, 0.0], "vector",
                "initial plant state [q0, q1, dq0, dq1] (paper: zero)", length=4),
            Key("state_bound", 1e3, "float", "a run whose |q| or |dq| exceeds this has "
                "diverged", check=positive),
            Key("transient", 1.0, "float", "metrics of the steady state start here",
                "time units", check=non_negative),
        ),
    ),
    "analysis": Table(
        "analysis",
        "Frequency analysis of the plant and of the linearised loops (gyroctl analyze). "
        "Frequencies in rad per time unit; the grid is refined around every lightly "
        "damped pole (the plant's modes have Q ~ 2000).",
        (
            Key("boundary_layer", 1.0, "float", "phi of the linearised switching term rho "
                "S / phi (simulation uses [controller] boundary_layer)", "surface units",
                check=positive),
            Key("omega_min", 1e-2, "float", "lowest frequency of the grid",
                "rad per time unit", check=positive),
            Key("omega_max", 1e4, "float", "highest frequency of the grid",
                "rad per time unit", check=positive),
            Key("points_per_decade", 50, "int", "points per decade of the log grid", "",
                check=lambda v: None if v >= 2 else "be >= 2"),
            Key("resonance_points", 201, "int", "points across each lightly damped pole's "
                "peak (within resonance_span damping widths)", "",
                check=lambda v: None if v >= 3 else "be >= 3"),
            Key("resonance_span", 20.0, "float", "half-width of the dense grid around a "
                "pole, in damping widths zeta wn", check=positive),
            Key("damping_threshold", 0.1, "float", "poles with a damping ratio below this "
                "get a dense grid", check=positive),
            Key("omega_z_sweep", [0.0, 1.0, 21.0], "vector", "pole migration: [min, max, "
                "count] of the dimensionless rate omega_z (count an integer >= 2)",
                length=3),
        ),
    ),
    "uncertainty": Table(
        "uncertainty",
        "Uncertain plant for gyroctl analyze: a box around the gyroscope, sampled at "
        "seeded random points and at its vertices; the controllers keep the nominal "
        "model. Relative half-widths r give each entry the range [p (1 - r), p (1 + r)].",
        (
            Key("k_xx", 0.05, "float", "relative half-width of the stiffness entry "
                "omega_x^2 (k_xx)", check=lambda v: None if 0 <= v < 1 else
                "be >= 0 and < 1"),
            Key("k_yy", 0.05, "float", "relative half-width of omega_y^2 (k_yy)",
                check=lambda v: None if 0 <= v < 1 else "be >= 0 and < 1"),
            Key("k_xy", 0.05, "float", "relative half-width of the coupling stiffness "
                "omega_xy (k_xy)", check=lambda v: None if 0 <= v < 1 else
                "be >= 0 and < 1"),
            Key("d_xx", 0.2, "float", "relative half-width of the damping d_xx",
                check=lambda v: None if 0 <= v < 1 else "be >= 0 and < 1"),
            Key("d_yy", 0.2, "float", "relative half-width of the damping d_yy",
                check=lambda v: None if 0 <= v < 1 else "be >= 0 and < 1"),
            Key("d_xy", 0.2, "float", "relative half-width of the coupling damping d_xy",
                check=lambda v: None if 0 <= v < 1 else "be >= 0 and < 1"),
            Key("omega_z", [0.05, 0.15], "vector", "absolute range [min, max] of the "
                "dimensionless rate omega_z (paper: 0.1)", length=2),
            Key("samples", 200, "int", "number of seeded uniform random points (the 2^m "
                "vertices come on top)", "",
                check=lambda v: None if 0 <= v <= 100_000 else "be between 0 and 100000"),
            Key("seed", 0, "int", "seed of the random points (numpy SeedSequence)", "",
                check=non_negative),
            Key("points_per_decade", 8, "int", "log grid density of each sample's disk "
                "margin (refined around its minimum and the closed loop's lightly damped "
                "poles)", "", check=lambda v: None if v >= 2 else "be >= 2"),
        ),
    ),
    "lmi": Table(
        "lmi",
        "Gain feasibility checks (gyroctl check-gains), each a small cvxpy problem with a "
        "verified certificate (Clarabel, SCS as fallback).",
        (
            Key("decay_rate", 0.05, "float", "required decay rate of the surface dynamics; "
                "below the paper's slow surface pole (-0.091), and exp(-0.05 t) still "
                "falls to 1/e within the 20-unit horizon", "1/time unit",
                check=non_negative),
            Key("disturbance_bound", [-1.0, -1.0], "pair", "bound of |d_i| per axis; "
                "negative: from [disturbance] (3 x std for gaussian, a 3-sigma bound; "
                "exact otherwise)", "force units"),
            Key("approximation_bound", 0.0, "float", "eps_b, bound of the RBF "
                "approximation error (the paper: 'arbitrarily small')", "force units",
                check=non_negative),
            Key("fuzzy_bound", 0.0, "float", "sigma_b, bound of the fuzzy approximation "
                "error (at least the fuzzy term's reach is used: see the docs)",
                "force units", check=non_negative),
        ),
    ),
    "lmi.map": Table(
        "lmi.map",
        "Gain map (gyroctl gain-map): the checks over a grid of two [controller] gains.",
        (
            Key("x_gain", "lambda1", "str", "first gain ([controller] key)", "",
                choices=_MAP_GAINS),
            Key("x_range", [20.0, 300.0], "pair", "[min, max] of the first gain"),
            Key("y_gain", "lambda2", "str", "second gain ([controller] key)", "",
                choices=_MAP_GAINS),
            Key("y_range", [1.0, 60.0], "pair", "[min, max] of the second gain"),
            Key("resolution", [11, 11], "pair", "grid points along x and y (integers >= 2)",
                "", check=lambda v: None if 2 <= v <= 201 and v == int(v) else
                "be integers between 2 and 201"),
        ),
    ),
}
"""The whole config schema, table by table, in the order ``gyroctl config`` prints."""


@dataclass(frozen=True)
class Config:
    """A validated configuration.

    Attributes
    ----------
    resolved : dict
        The complete configuration, every key present (defaults filled in), nested as
        in the file. For the gyroscope, only the table that was used appears.
    path : pathlib.Path or None
        The file it came from, or ``None`` for the defaults.
    gyroscope : PhysicalParameters or DimensionlessParameters
        The validated gyroscope parameters.
    """

    resolved: dict
    path: Path | None = None
    gyroscope: PhysicalParameters | DimensionlessParameters = field(
        default=PAPER_PARAMETERS
    )

    @property
    def source(self) -> str:
        """Where the config came from, for error messages (the file, or ``"config"``)."""
        return str(self.path) if self.path else "config"

    def error(self, table: str, exc: ParameterError, key: str | None = None) -> ConfigError:
        """The config error for a value an object rejected, naming ``table.key``.

        Parameters
        ----------
        table : str
            The dotted table the value came from.
        exc : ParameterError
            The rejection (its field, value and reason).
        key : str, optional
            The config key, when it differs from ``exc.field`` (a Python name).

        Returns
        -------
        ConfigError
        """
        return ConfigError(f"{self.source}: {table}.{key or exc.field} = {_show(exc.value)}: "
                           f"must {exc.reason}")

    def table(self, name: str) -> dict:
        """The resolved values of table ``name`` (a dotted name)."""
        node = self.resolved
        for part in name.split("."):
            node = node[part]
        return dict(node)


def _where(source: str | None, name: str) -> str:
    return f"{source}: {name}" if source else name


def _coerce(key: Key, value, field_name: str, source: str | None):
    """Check the type and range of one value; return it normalised."""

    def fail(reason):
        raise ConfigError(f"{_where(source, field_name)} = {_show(value)}: must {reason}")

    if key.kind == "float":
        if isinstance(value, bool) or not isinstance(value, int | float):
            fail("be a number")
        value = float(value)
        if not math.isfinite(value):
            fail("be finite")
    elif key.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            fail("be an integer")
    elif key.kind == "bool":
        if not isinstance(value, bool):
            fail("be true or false")
    elif key.kind == "str":
        if not isinstance(value, str):
            fail("be a string")
        if key.choices is not None and value not in key.choices:
            fail("be one of " + ", ".join(json.dumps(c) for c in key.choices))
    elif key.kind in ("pair", "vector"):
        size = 2 if key.kind == "pair" else key.length
        if (
            not isinstance(value, list)
            or len(value) != size
            or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)
        ):
            fail("be a list of two numbers, one per axis ([x, y])" if key.kind == "pair"
                 else f"be a list of {size} numbers")
        value = [float(v) for v in value]
        if not all(math.isfinite(v) for v in value):
            fail("be finite")
    else:  # pragma: no cover - a schema bug, not a user error
        raise TypeError(f"unknown key kind {key.kind!r}")
    if key.check is not None:
        items = value if key.kind in ("pair", "vector") else [value]
        for item in items:
            reason = key.check(item)
            if reason:
                fail(reason)
    return value


def _show(value) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a table"
    return repr(value)


def _unknown(name: str, known: list[str], source: str | None, what: str) -> ConfigError:
    close = difflib.get_close_matches(name.rsplit(".", 1)[-1], known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    listing = ", ".join(known) if known else "none"
    return ConfigError(f"{_where(source, name)}: unknown {what}{hint}; known: {listing}")


def parse_config(data: dict, *, source: str | None = None, path: Path | None = None) -> Config:
    """Validate a parsed config against :data:`SCHEMA` and fill in the defaults.

    Parameters
    ----------
    data : dict
        The config as parsed from TOML.
    source : str, optional
        Where it came from, for error messages (a file name).
    path : pathlib.Path, optional
        The file, recorded in :attr:`Config.path`.

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        For an unknown table or key, a value of the wrong type or out of range, or
        both ``[gyroscope]`` and ``[gyroscope.dimensionless]``.
    """
    top_tables = sorted({name.split(".")[0] for name in SCHEMA})
    for name, value in data.items():
        if name not in top_tables:
            raise _unknown(name, top_tables, source, "table")
        if not isinstance(value, dict):
            raise ConfigError(f"{_where(source, name)} = {_show(value)}: must be a table")

    values: dict[str, dict] = {}
    for table in SCHEMA.values():
        node = data
        for part in table.name.split("."):
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if not isinstance(node, dict):
            raise ConfigError(f"{_where(source, table.name)} = {_show(node)}: must be a table")
        given = {k: v for k, v in node.items() if f"{table.name}.{k}" not in SCHEMA}
        known = [k.name for k in table.keys]
        for k, v in given.items():
            if k not in known:
                subtables = [n.split(".")[-1] for n in SCHEMA if n.startswith(table.name + ".")]
                raise _unknown(f"{table.name}.{k}", known + subtables, source, "key")
            if isinstance(v, dict):
                raise ConfigError(f"{_where(source, f'{table.name}.{k}')} = a table: must "
                                  f"be a value ({table.key(k).kind})")
        values[table.name] = {
            k: _coerce(table.key(k), v, f"{table.name}.{k}", source) for k, v in given.items()
        }

    physical_given = values["gyroscope"]
    dimless_given = "dimensionless" in data.get("gyroscope", {})
    if physical_given and dimless_given:
        raise ConfigError(
            f"{_where(source, 'gyroscope')}: give either [gyroscope] (physical: "
            f"{', '.join(sorted(physical_given))}) or [gyroscope.dimensionless], not both"
        )

    resolved: dict[str, Any] = {}
    for table in SCHEMA.values():
        if table.name.startswith("gyroscope"):
            continue
        _set(resolved, table.name, {**table.defaults(), **values[table.name]})

    try:
        if dimless_given:
            prefix = "gyroscope.dimensionless"
            gvals = {**SCHEMA[prefix].defaults(), **values[prefix]}
            gyro = DimensionlessParameters(**gvals)
            resolved["gyroscope"] = {"dimensionless": gvals}
        else:
            prefix = "gyroscope"
            gvals = {**SCHEMA[prefix].defaults(), **physical_given}
            gyro = PhysicalParameters(**gvals)
            resolved["gyroscope"] = gvals
    except ParameterError as exc:
        raise ConfigError(
            f"{_where(source, f'{prefix}.{exc.field}')} = {_show(exc.value)}: must {exc.reason}"
        ) from None
    # Order the resolved tables as the schema does.
    ordered = {"gyroscope": resolved.pop("gyroscope"), **resolved}
    return Config(resolved=ordered, path=path, gyroscope=gyro)


def _set(tree: dict, dotted: str, value: dict) -> None:
    parts = dotted.split(".")
    node = tree
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node.setdefault(parts[-1], {}).update(value)


def load_config(path: str | Path | None = None) -> Config:
    """Load and validate a TOML config file, or return the defaults.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        The file; ``None`` gives the default configuration.

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        If the file cannot be read, is not valid TOML, or does not fit the schema.
    """
    if path is None:
        return parse_config({})
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"--config {str(path)!r}: no such file") from None
    except OSError as exc:
        raise ConfigError(f"--config {str(path)!r}: cannot be read ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    return parse_config(data, source=str(path), path=path)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} as TOML")


def _comment(key: Key) -> str:
    text = key.doc
    if key.unit:
        text += f" [{key.unit}]"
    if key.choices:
        text += "; one of " + ", ".join(json.dumps(c) for c in key.choices)
    return text


def default_config_text() -> str:
    """The complete default config file, every key with a comment.

    Returns
    -------
    str
        TOML text that :func:`load_config` reads back to the default configuration.
    """
    lines = [
        "# gyroctl configuration (TOML). Every key is optional: a missing key takes the",
        "# value shown here; an unknown key or table is an error.",
        "# Units: physical keys are SI; everything else is in the paper's dimensionless",
        "# units (time t* = omega0 t, position q / q0, force u / (m omega0^2 q0)).",
    ]
    for table in SCHEMA.values():
        lead = "# " if table.alternative_to else ""
        lines.append("")
        for doc_line in _wrap(table.doc, 86):
            lines.append(f"# {doc_line}")
        lines.append(f"{lead}[{table.name}]")
        width = max(len(f"{k.name} = {_toml_value(k.default)}") for k in table.keys)
        for key in table.keys:
            assignment = f"{key.name} = {_toml_value(key.default)}"
            lines.append(f"{lead}{assignment:<{width}}  # {_comment(key)}")
    return "\n".join(lines) + "\n"


def to_toml(resolved: dict) -> str:
    """Write a resolved configuration (:attr:`Config.resolved`) back as TOML.

    Parameters
    ----------
    resolved : dict
        Nested tables of values.

    Returns
    -------
    str
        TOML text that :func:`load_config` reads back to the same configuration.
    """
    lines: list[str] = []

    def emit(prefix: str, node: dict) -> None:
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict)}
        if scalars:
            lines.append(f"[{prefix}]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in scalars.items())
            lines.append("")
        for k, v in node.items():
            if isinstance(v, dict):
                emit(f"{prefix}.{k}" if prefix else k, v)

    emit("", resolved)
    return "\n".join(lines)


def _wrap(text: str, width: int) -> list[str]:
    words, lines, line = text.split(), [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    if line:
        lines.append(line)
    return lines
