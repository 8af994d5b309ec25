"""Configuration files (TOML): validation and defaults, derived from the specs.

The schema is :data:`gyroctl.spec.SPEC`: one table per config table, one
:class:`~gyroctl.spec.Param` per key. Every command validates the whole file, then
uses the tables it needs:

* a missing key takes its default;
* an unknown key or table is an error (a typo must never fall back silently to a
  default), and so is a value of the wrong type or out of range; the message names
  the file, the key and the value;
* a key that has no effect on the kinds in use is an error too, naming every such key
  in full and the kinds (no silent keys). The controller kinds in use are the
  command's (``kinds``; by default ``[controller] kind``); the disturbance kind is
  ``[disturbance] kind``. A table that only another command reads is not an error:
  one file serves every command;
* ``[gyroscope]`` (physical parameters, SI units) and ``[gyroscope.dimensionless]``
  are alternatives: giving both is an error.

``gyroctl config`` prints :func:`default_config_text`: a complete config that loads
as it is, with a comment on every key and the keys that the chosen kinds do not use
commented out.
"""

from __future__ import annotations

import difflib
import json
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gyroctl.errors import ConfigError, ParameterError
from gyroctl.parameters import (
    PAPER_PARAMETERS,
    DimensionlessParameters,
    PhysicalParameters,
)
from gyroctl.spec import SPEC, Param, controller_kinds

__all__ = [
    "Config",
    "default_config_text",
    "load_config",
    "parse_config",
    "to_toml",
]


@dataclass(frozen=True)
class Config:
    """A validated configuration.

    Parameters
    ----------
    resolved : dict
        The complete configuration, every key present (defaults filled in), nested as
        in the file. For the gyroscope, only the table that was used appears.
    path : pathlib.Path or None
        The file it came from, or ``None`` for the defaults.
    gyroscope : PhysicalParameters or DimensionlessParameters
        The validated gyroscope parameters.
    given : frozenset of str
        The dotted keys the file sets (``"controller.rho"``).
    kinds : tuple of str
        The controller kinds the keys were checked against.
    present : frozenset of str
        The dotted tables the file holds, even empty ones (a table whose presence
        switches a behaviour on, such as ``[readout]``, may have no keys).
    """

    resolved: dict
    path: Path | None = None
    gyroscope: PhysicalParameters | DimensionlessParameters = field(
        default=PAPER_PARAMETERS
    )
    given: frozenset = frozenset()
    kinds: tuple[str, ...] = ()
    present: frozenset = frozenset()

    def has(self, table: str) -> bool:
        """Whether the file holds table ``table`` (a dotted name), with keys or not.

        Parameters
        ----------
        table : str
            The dotted table name (``"readout"``).

        Returns
        -------
        bool
        """
        return table in self.present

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
            The config key, when it differs from ``exc.field``.

        Returns
        -------
        ConfigError
        """
        return ConfigError(f"{self.source}: {table}.{key or exc.field} = {_show(exc.value)}: "
                           f"must {exc.reason}")

    def table(self, name: str) -> dict:
        """The resolved values of table ``name`` (a dotted name), vectors as lists.

        Parameters
        ----------
        name : str
            The dotted table name (``"lmi.map"``).

        Returns
        -------
        dict
            Key -> value, without the nested tables.
        """
        node = self.resolved
        for part in name.split("."):
            node = node[part]
        return {k: v for k, v in node.items() if not isinstance(v, dict)}

    def given_values(self, name: str) -> dict:
        """The values that the file sets in table ``name`` (the others are defaults).

        Parameters
        ----------
        name : str
            The dotted table name (``"controller"``).

        Returns
        -------
        dict
            Key -> value of the keys the file sets.
        """
        values = self.table(name)
        return {k: v for k, v in values.items() if f"{name}.{k}" in self.given}


def _where(source: str | None, name: str) -> str:
    return f"{source}: {name}" if source else name


def _show(value) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, tuple):
        return repr(list(value))
    return repr(value)


def _coerce(param: Param, value, dotted: str, source: str | None):
    """Check one value against its spec; return it as written in a config."""
    try:
        return param.to_config(param.coerce(value, dotted))
    except ParameterError as exc:
        raise ConfigError(f"{_where(source, dotted)} = {_show(value)}: must {exc.reason}") \
            from None


def _unknown(name: str, known: list[str], source: str | None, what: str) -> ConfigError:
    close = difflib.get_close_matches(name.rsplit(".", 1)[-1], known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    listing = ", ".join(known) if known else "none"
    return ConfigError(f"{_where(source, name)}: unknown {what}{hint}; known: {listing}")


def _check_kinds(kinds, source) -> tuple[str, ...]:
    known = controller_kinds()
    kinds = tuple(kinds)
    for kind in kinds:
        if kind not in known:
            raise ConfigError(f"{_where(source, 'kinds')} = {_show(kind)}: must be one of "
                              + ", ".join(json.dumps(k) for k in known))
    return kinds


def unused_keys_error(given: Iterable[str], active: dict, source: str | None) -> ConfigError | None:
    """The error for keys that have no effect on the active variants, or ``None``.

    Parameters
    ----------
    given : iterable of str
        Dotted keys that were set.
    active : dict
        Selector key -> active variant names.
    source : str or None
        The file, for the message.

    Returns
    -------
    ConfigError or None
    """
    bad = SPEC.unused(given, active)
    if not bad:
        return None
    parts = []
    for sel in dict.fromkeys(s for _, s, _ in bad):
        keys = [d for d, s, _ in bad if s == sel]
        users = sorted({u for d, s, us in bad if s == sel for u in us})
        chosen = ", ".join(active[sel])
        what = "kind" if len(active[sel]) == 1 else "kinds"
        parts.append(f"{', '.join(keys)}: not used by {sel.split('.')[0]} {what} "
                     f"{chosen} (used by {', '.join(users)}); remove "
                     f"{'it' if len(keys) == 1 else 'them'} or choose a kind that uses "
                     f"{'it' if len(keys) == 1 else 'them'}")
    return ConfigError(f"{_where(source, '')}" + "; ".join(parts) if source else
                       "; ".join(parts))


def parse_config(data: dict, *, source: str | None = None, path: Path | None = None,
                 kinds: Iterable[str] | None = None) -> Config:
    """Validate a parsed config against the specs and fill in the defaults.

    Parameters
    ----------
    data : dict
        The config as parsed from TOML.
    source : str, optional
        Where it came from, for error messages (a file name).
    path : pathlib.Path, optional
        The file, recorded in :attr:`Config.path`.
    kinds : iterable of str, optional
        The controller kinds the command runs (the paper's three for ``reproduce``
        and ``analyze``); default ``[controller] kind``. A controller-dependent key
        that none of them uses is an error.

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        For an unknown table or key, a value of the wrong type or out of range, a key
        the kinds in use do not use, or both ``[gyroscope]`` and
        ``[gyroscope.dimensionless]``.
    """
    tables = SPEC.tables
    top_tables = sorted({name.split(".")[0] for name in tables})
    for name, value in data.items():
        if name not in top_tables:
            raise _unknown(name, top_tables, source, "table")
        if not isinstance(value, dict):
            raise ConfigError(f"{_where(source, name)} = {_show(value)}: must be a table")

    values: dict[str, dict] = {}
    present = set()
    for table in tables.values():
        node = data
        found = True
        for part in table.name.split("."):
            found = found and isinstance(node, dict) and part in node
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if found:
            present.add(table.name)
        if not isinstance(node, dict):
            raise ConfigError(f"{_where(source, table.name)} = {_show(node)}: must be a table")
        given = {k: v for k, v in node.items() if f"{table.name}.{k}" not in tables}
        for k, v in given.items():
            if k not in table.names:
                subtables = [n.split(".")[-1] for n in tables if n.startswith(table.name + ".")]
                raise _unknown(f"{table.name}.{k}", [*table.names, *subtables], source, "key")
            if isinstance(v, dict):
                raise ConfigError(f"{_where(source, f'{table.name}.{k}')} = a table: must "
                                  f"be a value ({table.param(k).type})")
        values[table.name] = {
            k: _coerce(table.param(k), v, f"{table.name}.{k}", source) for k, v in given.items()
        }

    physical_given = values["gyroscope"]
    dimless_given = "dimensionless" in data.get("gyroscope", {})
    if physical_given and dimless_given:
        raise ConfigError(
            f"{_where(source, 'gyroscope')}: give either [gyroscope] (physical: "
            f"{', '.join(sorted(physical_given))}) or [gyroscope.dimensionless], not both"
        )

    resolved: dict[str, Any] = {}
    for table in tables.values():
        if table.name.startswith("gyroscope"):
            continue
        _set(resolved, table.name, {**table.defaults(), **values[table.name]})

    try:
        if dimless_given:
            prefix = "gyroscope.dimensionless"
            gvals = {**tables[prefix].defaults(), **values[prefix]}
            gyro = DimensionlessParameters(**gvals)
            resolved["gyroscope"] = {"dimensionless": gvals}
        else:
            prefix = "gyroscope"
            gvals = {**tables[prefix].defaults(), **physical_given}
            gyro = PhysicalParameters(**gvals)
            resolved["gyroscope"] = gvals
    except ParameterError as exc:
        raise ConfigError(
            f"{_where(source, f'{prefix}.{exc.field}')} = {_show(exc.value)}: must {exc.reason}"
        ) from None

    given_keys = frozenset(f"{t}.{k}" for t, vals in values.items() for k in vals)
    kinds = (resolved["controller"]["kind"],) if kinds is None else _check_kinds(kinds, source)
    active = _active(kinds, resolved)
    error = unused_keys_error(sorted(given_keys, key=SPEC.keys().index), active, source)
    if error is not None:
        raise error
    # Order the resolved tables as the spec does.
    ordered = {"gyroscope": resolved.pop("gyroscope"), **resolved}
    return Config(resolved=ordered, path=path, gyroscope=gyro, given=given_keys,
                  present=frozenset(present),
                  kinds=kinds)


def _set(tree: dict, dotted: str, value: dict) -> None:
    parts = dotted.split(".")
    node = tree
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node.setdefault(parts[-1], {}).update(value)


def load_config(path: str | Path | None = None, *, kinds: Iterable[str] | None = None
                ) -> Config:
    """Load and validate a TOML config file, or return the defaults.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        The file; ``None`` gives the default configuration.
    kinds : iterable of str, optional
        The controller kinds in use (see :func:`parse_config`); default
        ``[controller] kind``.

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        If the file cannot be read, is not valid TOML, or does not fit the specs.

    Examples
    --------
    >>> import pathlib
    >>> import tempfile
    >>> from gyroctl.config import load_config
    >>> load_config().table("controller")["kind"]  # no file: the defaults
    'nbpidgsmfc'
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "run.toml"
    >>> _ = path.write_text('[controller]\\nkind = "bpidgsmc"\\nrho = 50.0\\n')
    >>> cfg = load_config(path)
    >>> cfg.table("controller")["rho"], sorted(cfg.given)
    (50.0, ['controller.kind', 'controller.rho'])

    A key the kind does not use is an error, not silently ignored:

    >>> _ = path.write_text('[controller]\\nkind = "bpidgsmc"\\ngamma = 5.0\\n')
    >>> load_config(path)
    Traceback (most recent call last):
    ...
    gyroctl.errors.ConfigError: ...controller.gamma: not used by controller kind bpidgsmc...
    >>> folder.cleanup()
    """
    if path is None:
        return parse_config({}, kinds=kinds)
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"--config {str(path)!r}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"--config {str(path)!r}: is a folder, not a file") from None
    except OSError as exc:
        raise ConfigError(f"--config {str(path)!r}: cannot be read ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    return parse_config(data, source=str(path), path=path, kinds=kinds)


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


def _comment(param: Param, users: tuple[str, ...] | None) -> str:
    text = param.doc
    if param.unit:
        text += f" [{param.unit}]"
    if param.derived:
        text += f"; when not given: {param.derived}"
    allowed = param.allowed
    if allowed:
        text += "; one of " + ", ".join(json.dumps(c) for c in allowed)
    if users:
        text += f"; used by {', '.join(users)}"
    return text


def _active(kinds, resolved: dict | None) -> dict[str, tuple[str, ...]]:
    """The active variants of every selector: the command's controller kinds, and the
    configured (or, without ``resolved``, the default) variant of each other one."""
    active = {"controller.kind": tuple(kinds)}
    for key in SPEC.selectors:
        if key != "controller.kind":
            table, name = key.rsplit(".", 1)
            value = (resolved[table][name] if resolved is not None
                     else SPEC.table(table).param(name).default)
            active[key] = (value,)
    return active


def default_config_text(kinds: Iterable[str] | str | None = None) -> str:
    """The complete default config file, every key with a comment.

    Parameters
    ----------
    kinds : str or iterable of str, optional
        The controller kind (or kinds) to write the config for; the first is written as
        ``[controller] kind``. Default: the default kind. Keys that none of them uses,
        or that the default disturbance kind does not use, are written commented out,
        and so are alternative tables and tables whose presence switches a behaviour on.

    Returns
    -------
    str
        TOML text that :func:`load_config` reads back to the default configuration
        with ``[controller] kind`` set to the first of ``kinds``.
    """
    if kinds is None:
        kinds = (SPEC.table("controller").param("kind").default,)
    elif isinstance(kinds, str):
        kinds = (kinds,)
    kinds = _check_kinds(kinds, None)
    active = _active(kinds, None)
    lines = [
        "# gyroctl configuration (TOML). Every key is optional: a missing key takes the",
        "# value shown here; an unknown key or table is an error, and so is a key that",
        f"# the kind in use does not use (shown commented out; written for: "
        f"{', '.join(kinds)}).",
        "# Units: physical keys are SI; everything else is in the paper's dimensionless",
        "# units (time t* = omega0 t, position q / q0, force u / (m omega0^2 q0)).",
    ]
    for table in SPEC.tables.values():
        lead = "# " if table.alternative_to or table.switch else ""
        lines.append("")
        for doc_line in _wrap(table.doc, 86):
            lines.append(f"# {doc_line}")
        lines.append(f"{lead}[{table.name}]")
        shown = []
        for param in table.params:
            dotted = f"{table.name}.{param.name}"
            value = param.to_config(param.default)
            if dotted == "controller.kind":
                value = kinds[0]
            applies = SPEC.applies(dotted, active)[0]
            all_users = next((s.users(dotted) for s in SPEC.selectors.values()
                              if s.users(dotted) and len(s.users(dotted)) < len(s.names)),
                             None)
            commented = not applies or bool(param.derived)
            shown.append((f"{'# ' if commented else ''}{param.name} = {_toml_value(value)}",
                          _comment(param, all_users)))
        width = max(len(a) for a, _ in shown)
        for assignment, comment in shown:
            lines.append(f"{lead}{assignment:<{width}}  # {comment}")
    return "\n".join(lines) + "\n"


def to_toml(config: Config) -> str:
    """Write a configuration back as TOML: every key that applies to its kinds.

    Parameters
    ----------
    config : Config
        A validated configuration; its :attr:`~Config.kinds` and ``[disturbance]
        kind`` decide which keys apply (the others are left out, since giving them is
        an error).

    Returns
    -------
    str
        TOML text that :func:`load_config` (with the same ``kinds``) reads back to the
        same configuration.
    """
    active = _active(config.kinds, config.resolved)
    lines: list[str] = []

    def emit(prefix: str, node: dict) -> None:
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict)
                   and SPEC.applies(f"{prefix}.{k}", active)[0]}
        switch = prefix in SPEC.tables and SPEC.tables[prefix].switch
        if switch and not config.has(prefix):
            scalars = {}
        elif switch and not scalars:
            lines.extend([f"[{prefix}]", ""])
        if scalars:
            lines.append(f"[{prefix}]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in scalars.items())
            lines.append("")
        for k, v in node.items():
            if isinstance(v, dict):
                emit(f"{prefix}.{k}" if prefix else k, v)

    emit("", config.resolved)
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
