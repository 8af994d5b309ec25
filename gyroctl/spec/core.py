"""The machinery of the parameter specs: parameters, tables, selectors, records.

A :class:`Param` declares one tunable once: its name (the config key, the Python
keyword and the JSON key alike), default, type, unit, check and a one-line doc. A
:class:`Table` groups the parameters of one config table. A :class:`Selector` is a
key that chooses a variant, such as ``controller.kind``; each :class:`Variant` lists
the keys it uses, so that a key with no effect on the chosen variants is an error
rather than silently ignored.

:func:`record` derives a frozen dataclass from a table: its fields, defaults, checks
and the Parameters section of its docstring all come from the spec. The TOML schema
(:mod:`gyroctl.config`), ``gyroctl config`` and the nomenclature page are derived from
the same declarations (:mod:`gyroctl.spec.declarations`).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import json
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gyroctl.errors import ParameterError

__all__ = [
    "Param",
    "Selector",
    "Spec",
    "Table",
    "Variant",
    "at_least",
    "between",
    "non_negative",
    "positive",
    "record",
]

TYPES = ("float", "int", "bool", "str", "vector")


# -- checks: each returns None for a valid value or the reason, phrased to follow "must" --

def positive(value) -> str | None:
    """Check: the value must be > 0.

    Parameters
    ----------
    value : float
        The value to check.

    Returns
    -------
    str or None
        ``None`` if it passes, else the reason (to follow "must").
    """
    return None if value > 0 else "be > 0"


def non_negative(value) -> str | None:
    """Check: the value must be >= 0.

    Parameters
    ----------
    value : float
        The value to check.

    Returns
    -------
    str or None
        ``None`` if it passes, else the reason (to follow "must").
    """
    return None if value >= 0 else "be >= 0"


def between(low, high, *, upper_open: bool = False) -> Callable[[Any], str | None]:
    """Check factory: ``low <= value <= high`` (or ``< high`` with ``upper_open``).

    Parameters
    ----------
    low, high : float
        The bounds.
    upper_open : bool, optional
        Exclude ``high`` (default ``False``).

    Returns
    -------
    callable
        The check: ``check(value)`` returns ``None`` or the reason.
    """
    def check(value):
        inside = low <= value < high if upper_open else low <= value <= high
        return None if inside else (f"be >= {low:g} and < {high:g}" if upper_open
                                    else f"be between {low:g} and {high:g}")
    check.__doc__ = f"between {low} and {high}"
    return check


def at_least(low) -> Callable[[Any], str | None]:
    """Check factory: ``value >= low``.

    Parameters
    ----------
    low : float
        The lower bound.

    Returns
    -------
    callable
        The check: ``check(value)`` returns ``None`` or the reason.
    """
    def check(value):
        return None if value >= low else f"be >= {low:g}"
    return check


@dataclass(frozen=True)
class Param:
    """One tunable, declared once.

    Parameters
    ----------
    name : str
        The key: the same in TOML, in Python keywords and in JSON (the paper's symbol
        where it has one).
    default : object
        The value a missing key takes (a tuple for a vector).
    type : {"float", "int", "bool", "str", "vector"}
        ``"float"`` a finite number, ``"int"`` an integer, ``"bool"``, ``"str"`` (one
        of ``choices`` if given), ``"vector"`` a list of ``length`` finite numbers.
    doc : str
        One-line description (``gyroctl config`` comment, docstrings, nomenclature).
    unit : str
        Unit, ``"-"`` for dimensionless, ``""`` for none (strings, switches).
    check : callable, optional
        ``check(value)`` returns ``None`` or the reason it fails, phrased to follow
        "must"; applied to every entry of a vector.
    choices : tuple of str or callable, optional
        Allowed values of a ``"str"`` parameter; a callable returns them (for choices
        that a registry extends, such as the controller kinds).
    length : int, optional
        Number of entries of a ``"vector"``; 2 reads as "one per axis".
    symbol : str, optional
        The paper's symbol in LaTeX, for the nomenclature page.
    derived : str, optional
        When set, a missing key is not ``default`` but follows this rule (a phrase,
        "the true constant rate ..."), applied where the rule's inputs are known;
        ``default`` is the value of the rule on the defaults. ``gyroctl config`` prints
        the key commented out, so that a copied config keeps the rule.
    """

    name: str
    default: Any
    type: str
    doc: str
    unit: str = "-"
    check: Callable[[Any], str | None] | None = None
    choices: tuple[str, ...] | Callable[[], tuple[str, ...]] | None = None
    length: int | None = None
    symbol: str = ""
    derived: str = ""

    def __post_init__(self):
        if self.type not in TYPES:
            raise TypeError(f"param {self.name}: unknown type {self.type!r}")
        if (self.type == "vector") != (self.length is not None):
            raise TypeError(f"param {self.name}: a vector (and only a vector) has a length")
        # The default must pass the param's own checks: a spec bug fails at import.
        # (Choices from a registry are not known yet; a test checks those defaults.)
        if not callable(self.choices):
            object.__setattr__(self, "default", self.coerce(self.default))

    @property
    def allowed(self) -> tuple[str, ...] | None:
        """The allowed values of a string parameter (``None``: any string)."""
        return self.choices() if callable(self.choices) else self.choices

    @property
    def annotation(self) -> str:
        """The Python type annotation of the field."""
        return {"float": "float", "int": "int", "bool": "bool", "str": "str",
                "vector": "tuple[float, ...]"}[self.type]

    def coerce(self, value, field_name: str | None = None):
        """Check a value and return it normalised (``float``, tuple of floats, ...).

        Parameters
        ----------
        value : object
            From a config file (lists) or Python (tuples, arrays, numpy scalars).
        field_name : str, optional
            The name in the error message (default :attr:`name`).

        Returns
        -------
        object

        Raises
        ------
        ParameterError
            Naming the field and the value.
        """
        where = field_name or self.name

        def fail(reason):
            raise ParameterError(where, value, reason)

        if self.type == "float":
            if isinstance(value, bool | np.bool_) or not isinstance(
                    value, int | float | np.integer | np.floating):
                fail("be a number")
            out = float(value)
            if not math.isfinite(out):
                fail("be finite")
            items = (out,)
        elif self.type == "int":
            if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
                fail("be an integer")
            out = int(value)
            items = (out,)
        elif self.type == "bool":
            if not isinstance(value, bool | np.bool_):
                fail("be true or false")
            out = bool(value)
            items = ()
        elif self.type == "str":
            if not isinstance(value, str):
                fail("be a string")
            allowed = self.allowed
            if allowed is not None and value not in allowed:
                fail("be one of " + ", ".join(f'"{c}"' for c in allowed))
            out = value
            items = ()
        else:  # vector
            what = ("a list of two numbers, one per axis ([x, y])" if self.length == 2
                    else f"a list of {self.length} numbers")
            if isinstance(value, str | bytes | dict) or not isinstance(
                    value, Iterable):
                fail(f"be {what}")
            entries = list(value)
            if len(entries) != self.length or any(
                    isinstance(v, bool | np.bool_)
                    or not isinstance(v, int | float | np.integer | np.floating)
                    for v in entries):
                fail(f"be {what}")
            out = tuple(float(v) for v in entries)
            if not all(math.isfinite(v) for v in out):
                fail("be finite")
            items = out
        if self.check is not None:
            for item in items:
                reason = self.check(item)
                if reason:
                    fail(reason)
        return out

    def to_config(self, value):
        """A normalised value as written in TOML and JSON (vectors as lists).

        Parameters
        ----------
        value : object
            A value returned by :meth:`coerce`.

        Returns
        -------
        object
        """
        return list(value) if self.type == "vector" else value


@dataclass(frozen=True)
class Table:
    """The parameters of one config table.

    Parameters
    ----------
    name : str
        Dotted table name (``"gyroscope.dimensionless"``).
    doc : str
        Description, printed above the table by ``gyroctl config``.
    params : tuple of Param
        Its keys, in the order ``gyroctl config`` prints them.
    alternative_to : str, optional
        A table this one replaces: giving both is an error, and ``gyroctl config``
        prints this one commented out.
    switch : bool
        The table's presence switches a behaviour on: ``gyroctl config`` prints it
        commented out.
    """

    name: str
    doc: str
    params: tuple[Param, ...]
    alternative_to: str | None = None
    switch: bool = False

    def __post_init__(self):
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise TypeError(f"table {self.name}: duplicate keys")

    @property
    def names(self) -> tuple[str, ...]:
        """The keys, in order."""
        return tuple(p.name for p in self.params)

    def param(self, name: str) -> Param:
        """The :class:`Param` called ``name``.

        Parameters
        ----------
        name : str
            The key (``"rho"``).

        Returns
        -------
        Param

        Raises
        ------
        KeyError
            If the table has no such key.
        """
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"{self.name}.{name}")

    def defaults(self) -> dict[str, Any]:
        """The defaults, as written in a config (vectors as lists)."""
        return {p.name: p.to_config(p.default) for p in self.params}


@dataclass(frozen=True)
class Variant:
    """One value of a :class:`Selector` and the keys it uses.

    Parameters
    ----------
    name : str
        The selector's value (``"nbpidgsmfc"``, ``"gaussian"``).
    label : str
        Display name (``"NBPIDGSMFC"``), in figures and reports.
    doc : str
        One-line description.
    uses : tuple of str
        Dotted keys (``"controller.rho"``) whose value this variant reads.
    runtime : str, optional
        ``"module:attribute"`` of the object that implements the variant (for a
        controller kind, its :class:`gyroctl.laws.registry.ControllerKind`); imported
        on first use, so that the spec stays light.
    """

    name: str
    label: str
    doc: str
    uses: tuple[str, ...] = ()
    runtime: str | None = None

    def load(self):
        """Import and return the :attr:`runtime` object."""
        if self.runtime is None:
            raise LookupError(f"variant {self.name!r} has no runtime object")
        module, _, attr = self.runtime.partition(":")
        return getattr(importlib.import_module(module), attr)


@dataclass
class Selector:
    """A key whose value selects a variant, and the variants with the keys they use.

    A key that some variant lists in :attr:`Variant.uses` depends on the selector: it
    applies only where an active variant uses it. A key that no variant lists does not
    depend on this selector.

    Parameters
    ----------
    key : str
        The dotted selector key (``"controller.kind"``).
    variants : dict of str to Variant, optional
        Its variants by name, in registration order.
    """

    key: str
    variants: dict[str, Variant] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """The variant names, in registration order."""
        return tuple(self.variants)

    def users(self, dotted: str) -> tuple[str, ...] | None:
        """The variants that use ``dotted``, or ``None`` if none refers to it.

        Parameters
        ----------
        dotted : str
            A dotted key (``"controller.rho"``).

        Returns
        -------
        tuple of str or None
        """
        users = tuple(v.name for v in self.variants.values() if dotted in v.uses)
        return users or None


class Spec:
    """Every table and selector: the one source of truth of gyroctl's tunables.

    Parameters
    ----------
    tables : iterable of Table
        The config tables, in the order ``gyroctl config`` prints them.
    selectors : iterable of Selector
        The selectors; every key their variants use must be in ``tables``.

    Raises
    ------
    TypeError
        If a variant uses an unknown key.
    """

    def __init__(self, tables: Iterable[Table], selectors: Iterable[Selector]):
        self.tables: dict[str, Table] = {t.name: t for t in tables}
        self.selectors: dict[str, Selector] = {s.key: s for s in selectors}
        for sel in self.selectors.values():
            for variant in sel.variants.values():
                self._check_variant(variant)

    def table(self, name: str) -> Table:
        """The :class:`Table` called ``name`` (dotted).

        Parameters
        ----------
        name : str
            The dotted table name (``"lmi.map"``).

        Returns
        -------
        Table
        """
        return self.tables[name]

    def split(self, dotted: str) -> tuple[str, str]:
        """``"lmi.map.x_gain"`` -> ``("lmi.map", "x_gain")``.

        Parameters
        ----------
        dotted : str
            A dotted key.

        Returns
        -------
        tuple of str
            ``(table, key)``.

        Raises
        ------
        KeyError
            If the table is unknown.
        """
        table, _, key = dotted.rpartition(".")
        if table not in self.tables:
            raise KeyError(dotted)
        return table, key

    def param(self, dotted: str) -> Param:
        """The :class:`Param` of a dotted key (``"controller.rho"``).

        Parameters
        ----------
        dotted : str
            A dotted key.

        Returns
        -------
        Param

        Raises
        ------
        KeyError
            If the table or the key is unknown.
        """
        table, key = self.split(dotted)
        return self.tables[table].param(key)

    def keys(self) -> list[str]:
        """Every dotted key, table by table."""
        return [f"{t.name}.{p.name}" for t in self.tables.values() for p in t.params]

    def _check_variant(self, variant: Variant) -> None:
        for dotted in variant.uses:
            try:
                self.param(dotted)
            except KeyError:
                raise TypeError(f"variant {variant.name!r} uses unknown key {dotted!r}") \
                    from None

    def register(self, selector: str, variant: Variant) -> None:
        """Add a variant to a selector (a new controller kind, say).

        Parameters
        ----------
        selector : str
            The selector key (``"controller.kind"``).
        variant : Variant
            Its keys must exist in the spec.

        Raises
        ------
        ValueError
            If the selector already has a variant of that name.
        """
        self._check_variant(variant)
        sel = self.selectors[selector]
        if variant.name in sel.variants:
            raise ValueError(f"{selector} {variant.name!r} is already registered")
        sel.variants[variant.name] = variant

    def unregister(self, selector: str, name: str) -> None:
        """Remove a variant added by :meth:`register`.

        Parameters
        ----------
        selector : str
            The selector key (``"controller.kind"``).
        name : str
            The variant's name.
        """
        del self.selectors[selector].variants[name]

    def variant(self, selector: str, name: str) -> Variant:
        """The variant ``name`` of ``selector``.

        Parameters
        ----------
        selector : str
            The selector key (``"controller.kind"``).
        name : str
            The variant's name (``"nbpidgsmfc"``).

        Returns
        -------
        Variant
        """
        return self.selectors[selector].variants[name]

    def applies(self, dotted: str, active: dict[str, Iterable[str]]) -> tuple[bool, str, tuple]:
        """Whether a key has an effect under the active variants.

        Parameters
        ----------
        dotted : str
            The key.
        active : dict
            Selector key -> the active variant names (several for a command that runs
            several kinds). Selectors missing from it count as unknown: their keys
            apply.

        Returns
        -------
        tuple
            ``(applies, selector, users)``: ``selector`` and ``users`` name the first
            selector that rules the key out and the variants that use it.
        """
        for sel in self.selectors.values():
            users = sel.users(dotted)
            if users is None or sel.key not in active:
                continue
            if not set(users) & set(active[sel.key]):
                return False, sel.key, users
        return True, "", ()

    def unused(self, given: Iterable[str], active: dict[str, Iterable[str]]) -> list[tuple]:
        """The given keys that have no effect: ``[(dotted, selector, users), ...]``.

        Parameters
        ----------
        given : iterable of str
            Dotted keys set explicitly.
        active : dict
            Selector key -> the active variant names (as in :meth:`applies`).

        Returns
        -------
        list of tuple
            For each key without effect, as :meth:`applies` names it.
        """
        out = []
        for dotted in given:
            ok, sel, users = self.applies(dotted, active)
            if not ok:
                out.append((dotted, sel, users))
        return out


# -- records: frozen dataclasses derived from a table ------------------------------------

def _numpydoc_params(params: Iterable[Param], users=None) -> str:
    lines = ["Parameters", "----------"]
    for p in params:
        kind = {"float": "float", "int": "int", "bool": "bool", "str": "str",
                "vector": f"sequence of {p.length} floats"}[p.type]
        allowed = p.allowed
        if allowed:
            kind = "{" + ", ".join(f'"{c}"' for c in allowed) + "}"
        default = p.to_config(p.default)
        unit = f" [{p.unit}]" if p.unit and p.unit != "-" else (" [-]" if p.unit else "")
        lines.append(f"{p.name} : {kind}, optional")
        text = p.doc[0].upper() + p.doc[1:] if p.doc else ""
        # Plain text in reStructuredText: | and * would start substitutions and emphasis.
        text = text.replace("|", "\\|").replace("*", "\\*")
        used = users(p.name) if users else None
        lines.append(f"    {text}{unit}. Default ``{default!r}``."
                     + (f" Used by: {', '.join(used)}." if used else ""))
    return "\n".join(lines)


def record(spec: Spec, table: str, *, fields: Iterable[str] | None = None,
           selector: str | None = None):
    """Class decorator: a frozen dataclass whose fields come from a spec table.

    The decorated class declares only what the spec cannot: methods, a ``_check``
    hook for checks across fields, and extra (non-config) fields with their own
    annotations. Every spec field is keyword-only except the selector, which comes
    first; each value is checked and normalised by its :class:`Param` (vectors become
    tuples). The docstring's ``Parameters`` section is generated from the spec: a line
    ``{parameters}`` in the class docstring marks where it goes (extra fields can be
    documented on the lines that follow it).

    With a ``selector`` (the field that chooses the variant, such as ``kind``), a
    field given explicitly that the chosen variant does not use is a
    :class:`~gyroctl.errors.ParameterError`: no silent keys.

    Parameters
    ----------
    spec : Spec
        The specs.
    table : str
        The table (dotted).
    fields : iterable of str, optional
        A subset of the table's keys (default: all).
    selector : str, optional
        The selector field (its spec key is ``table.selector``).

    Returns
    -------
    callable
        The decorator.
    """
    tab = spec.table(table)
    names = tuple(fields) if fields is not None else tab.names
    params = [tab.param(n) for n in names]
    if selector is not None and names[0] != selector:
        raise TypeError(f"record {table}: the selector {selector!r} must come first")
    selector_key = f"{table}.{selector}" if selector else None

    def users(name):
        if selector_key is None or name == selector:
            return None
        return spec.selectors[selector_key].users(f"{table}.{name}")

    def wrap(cls):
        own = dict(inspect.get_annotations(cls))
        annotations = {}
        for p in params:
            annotations[p.name] = p.annotation
            setattr(cls, p.name, dataclasses.field(
                default=p.default, kw_only=p.name != selector))
        annotations.update(own)
        cls.__annotations__ = annotations
        hook = cls.__dict__.get("_check")

        def __post_init__(self):
            for p in params:
                object.__setattr__(self, p.name, p.coerce(getattr(self, p.name)))
            if hook is not None:
                hook(self)

        cls.__post_init__ = __post_init__
        cls = dataclass(frozen=True)(cls)
        init = cls.__init__
        positional = [f.name for f in dataclasses.fields(cls) if not f.kw_only]

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            # What was given is known to the _check hook (a key whose missing value
            # follows a rule, Param.derived, is checked only when given).
            given = frozenset(positional[:len(args)]) | frozenset(kwargs)
            object.__setattr__(self, "_given", given & set(names))
            init(self, *args, **kwargs)
            self._refuse_unused()

        def _refuse_unused(self):
            if selector_key is None:
                return
            kind = getattr(self, selector)
            bad = spec.unused((f"{table}.{n}" for n in sorted(self._given)),
                              {selector_key: (kind,)})
            if bad:
                keys = [d.rpartition(".")[2] for d, _, _ in bad]
                users = sorted({u for _, _, us in bad for u in us})
                raise ParameterError(
                    ", ".join(keys), tuple(getattr(self, k) for k in keys)
                    if len(keys) > 1 else getattr(self, keys[0]),
                    f"not be set for {selector} {kind!r}, which does not use "
                    f"{'them' if len(keys) > 1 else 'it'} (used by: {', '.join(users)})")

        def given(self) -> frozenset:
            """The spec fields set explicitly (the others hold their defaults)."""
            return self._given

        def replace(self, **changes):
            """A copy with some fields changed, checked again.

            Fields set before stay set, so a change of the selector to a variant
            that does not use one of them is an error.

            Parameters
            ----------
            **changes
                New values of fields, by name (spec fields and extra fields alike).

            Returns
            -------
            object
                A new instance of the same class.

            Raises
            ------
            ParameterError
                For a name that is not a field, or a value the field rejects.
            """
            known = {f.name for f in dataclasses.fields(self)}
            unknown = sorted(set(changes) - known)
            if unknown:
                raise ParameterError(unknown[0], changes[unknown[0]],
                                     f"be a {type(self).__name__} field")
            keep = {n: getattr(self, n) for n in self._given}
            if selector is not None:  # the variant is always kept, set or not
                keep[selector] = getattr(self, selector)
            extras = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                      if f.name not in names}
            return type(self)(**{**extras, **keep, **changes})

        def config_values(self) -> dict:
            """The spec fields as config values (vectors as lists)."""
            return {p.name: p.to_config(getattr(self, p.name)) for p in params}

        def _unchecked(cls_, given=(), **values):
            """Build without the unused-key check; ``given`` is what counts as set."""
            obj = cls_.__new__(cls_)
            object.__setattr__(obj, "_given", frozenset(given) & set(names))
            init(obj, **values)
            return obj

        cls.__init__ = __init__
        cls._refuse_unused = _refuse_unused
        cls.given = given
        if "replace" not in cls.__dict__:
            cls.replace = replace
        cls.config_values = config_values
        cls._unchecked = classmethod(_unchecked)
        cls.spec_table = tab
        cls.spec_fields = tuple(names)
        cls.__doc__ = inspect.cleandoc(cls.__doc__ or "").replace(
            "{parameters}", _numpydoc_params(params, users))
        return cls

    return wrap


def markdown_reference(spec: Spec) -> str:
    """The nomenclature of every tunable as Markdown tables, one per config table.

    Each row gives the key (the config key, the Python keyword and the JSON key), the
    paper's symbol, the default, the unit, the description and, for a key that
    depends on a selector, the variants that use it.

    Parameters
    ----------
    spec : Spec
        The specs.

    Returns
    -------
    str
        Markdown (MyST): a heading and a table per config table.
    """
    out = []
    for table in spec.tables.values():
        out += [f"### `[{table.name}]`", "", table.doc, "",
                "| key | paper | default | unit | meaning | used by |",
                "| --- | --- | --- | --- | --- | --- |"]
        for p in table.params:
            dotted = f"{table.name}.{p.name}"
            users = next((s.users(dotted) for s in spec.selectors.values()
                          if s.users(dotted)), None)
            symbol = f"${p.symbol}$" if p.symbol else ""
            default = json.dumps(p.to_config(p.default)) if not callable(p.choices) \
                else json.dumps(p.default)
            allowed = p.allowed
            meaning = p.doc + ("; one of " + ", ".join(f"`{c}`" for c in allowed)
                               if allowed else "")
            cells = [f"`{p.name}`", symbol, f"`{default}`", p.unit, meaning,
                     ", ".join(users) if users else "all"]
            out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        out.append("")
    return "\n".join(out)
