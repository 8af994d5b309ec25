"""Controller designs and runnable controllers.

A :class:`ControllerDesign` holds the gains and choices of any registered controller
kind, keyed by the config keys, which are the paper's symbols (``c1``, ``lambda1``,
``lambda2``, ``k``, ``rho``, ``delta``, ``F``, ``gamma``, ``theta0``, ...): one name in
TOML, in Python and in JSON. Its fields, defaults and checks come from the spec
(:mod:`gyroctl.spec.declarations`); the defaults are the paper's values where it gives
them (Sec. IV) and gyroctl's resolutions of what it leaves open (docs page "Theory and
departures from the paper"). A key the kind does not use is an error.

:class:`Controller` is what the closed-loop builders and the engine run: a compiled
law, its packed parameter vector, its initial state and the names of its states and
outputs. A design becomes one with :meth:`ControllerDesign.controller`; a user's own
law becomes one directly.

The nominal model rule: a design's ``model`` is the controller's nominal model; left
at ``None`` (the default), it is the true plant of the loop the controller is closed
around, in Python and in the command line alike.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from gyroctl._numba import compile_law
from gyroctl.errors import ParameterError
from gyroctl.laws import registry
from gyroctl.laws.layout import Layout
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.spec import SPEC, record

__all__ = ["Controller", "ControllerDesign", "as_design"]


@dataclass(frozen=True)
class Controller:
    """A controller law ready to run: compiled law, parameters, initial state, names.

    Parameters
    ----------
    name : str
        Name of the controller (the system name in an interconnection).
    law : callable
        The law ``law(t, xc, y, r, p, dxc, u, out)`` (see :mod:`gyroctl._numba`); a
        plain function in numba's subset is compiled on construction.
    parameters : array_like
        The parameter vector ``p`` passed to the law.
    initial_state : array_like
        Initial controller state ``xc(0)``; its length is the number of states.
    state_names : sequence of str, optional
        Names of the controller states (default ``xc[0]``, ``xc[1]``, ...).
    output_names : sequence of str, optional
        Names of the law's outputs ``out`` besides ``u`` (default none).
    design : ControllerDesign or None
        The design it was made from, for the registered kinds.
    context : dict or None
        What a design was made into this controller with (``x0``, ``reference``,
        ``plant``), so that changed gains can be packed the same way.

    Raises
    ------
    ParameterError
        If a name holds a ``.``, or (for a design) ``parameters`` or ``initial_state``
        does not have the length of its kind's layout: a compiled law would read or
        write past the end of the array.
    """

    name: str
    law: object
    parameters: np.ndarray
    initial_state: np.ndarray
    state_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    design: ControllerDesign | None = None
    context: dict | None = dataclasses.field(default=None, compare=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "law", compile_law(self.law))
        p = np.ascontiguousarray(self.parameters, dtype=float).ravel()
        x0 = np.ascontiguousarray(self.initial_state, dtype=float).ravel()
        if self.design is not None:
            kind = registry.get(self.design.kind)
            p = kind.parameter_layout(self.design).check(p, "parameters")
            x0 = kind.state_layout(self.design).check(x0, "initial_state")
        object.__setattr__(self, "parameters", p)
        object.__setattr__(self, "initial_state", x0)
        names = tuple(self.state_names) or tuple(f"xc[{i}]" for i in range(x0.size))
        if len(names) != x0.size:
            raise ParameterError(
                "state_names", len(names), f"have one name per state ({x0.size})"
            )
        object.__setattr__(self, "state_names", names)
        object.__setattr__(self, "output_names", tuple(self.output_names))
        for name in (*names, *self.output_names):
            if "." in name:
                raise ParameterError("signal name", name, "not contain '.'")

    @property
    def n_states(self) -> int:
        """Number of controller states."""
        return self.initial_state.size

    @property
    def n_outputs(self) -> int:
        """Number of outputs besides ``u``."""
        return len(self.output_names)

    @property
    def state_layout(self) -> Layout:
        """The blocks of the controller state (one block ``xc`` for a user's law)."""
        if self.design is not None:
            return registry.get(self.design.kind).state_layout(self.design)
        return Layout((("xc", self.n_states),))

    def check(self, vector, what: str) -> np.ndarray:
        """A replacement vector, as a contiguous float array of the length the law uses.

        Parameters
        ----------
        vector : array_like
            A replacement for :attr:`parameters` or :attr:`initial_state`.
        what : {"parameters", "initial_controller_state"}
            Which one (and its name in the error message).

        Returns
        -------
        numpy.ndarray

        Raises
        ------
        ParameterError
            On a length mismatch: the compiled law would read or write past the end.
        """
        size = self.parameters.size if what == "parameters" else self.n_states
        return Layout(((what, size),)).check(vector, what)

    def replace(self, **changes) -> Controller:
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            New values of fields, by name.

        Returns
        -------
        Controller
        """
        return dataclasses.replace(self, **changes)


@record(SPEC, "controller", selector="kind")
class ControllerDesign:
    """Gains and design choices of a controller, keyed by the config keys.

    Every keyword is the ``[controller]`` key of the same name; a key that ``kind``
    does not use is an error (``ControllerDesign(kind="nbpidgsmfc", rho=50)`` raises).
    The units are the paper's dimensionless ones (docs, "Conventions").

    {parameters}
    model : DimensionlessParameters or PhysicalParameters, optional
        The controller's nominal model (physical parameters are made dimensionless).
        Default ``None``: the true plant of the loop the controller is closed around.

    Raises
    ------
    ParameterError
        For a value out of range or a key the kind does not use, naming the field.

    Examples
    --------
    >>> import gyroctl
    >>> d = gyroctl.ControllerDesign(kind="nbpidgsmc", rho=50.0, lambda1=120.0)
    >>> d.rho, d.lambda1
    (50.0, 120.0)
    """

    model: DimensionlessParameters | None = None

    def _check(self):
        if isinstance(self.model, PhysicalParameters):
            object.__setattr__(self, "model", as_dimensionless(self.model))
        if self.model is not None and not isinstance(self.model, DimensionlessParameters):
            raise ParameterError("model", self.model,
                                 "be PhysicalParameters, DimensionlessParameters or None")

    # -- the kind -------------------------------------------------------------------------
    @property
    def implementation(self) -> registry.ControllerKind:
        """The registry entry of :attr:`kind` (law, layouts, linearisation)."""
        return registry.get(self.kind)

    @property
    def label(self) -> str:
        """Display name of the kind (``"NBPIDGSMFC"``)."""
        return registry.label(self.kind)

    @property
    def has_rbf(self) -> bool:
        """Whether the kind estimates ``Gamma(X)`` with an RBF network."""
        return self.implementation.estimate == "rbf"

    @property
    def has_fuzzy(self) -> bool:
        """Whether the kind uses the adaptive fuzzy switching."""
        return self.implementation.switching == "fuzzy"

    def uses(self, key: str) -> bool:
        """Whether the kind uses the ``[controller]`` key ``key``.

        Parameters
        ----------
        key : str
            A ``[controller]`` key (``"rho"``).

        Returns
        -------
        bool
        """
        return key in self.implementation.keys

    def state_names(self) -> tuple[str, ...]:
        """Names of the controller states, in the law's layout."""
        return self.implementation.state_layout(self).signal_names()

    def initial_state(self) -> np.ndarray:
        """Initial controller state (for the paper's kinds: zero integrals,
        ``W_hat(0) = 0``, ``theta_hat(0) = theta0``)."""
        return self.implementation.initial_state(self)

    def nominal(self, plant=None) -> DimensionlessParameters:
        """The nominal model: :attr:`model`, else ``plant``, else the paper's gyroscope,
        with the rate ``design_rate`` where it is given.

        Parameters
        ----------
        plant : PhysicalParameters or DimensionlessParameters, optional
            The true plant of the loop.

        Returns
        -------
        DimensionlessParameters
        """
        if self.model is not None:
            model = self.model
        else:
            model = PAPER_DIMENSIONLESS if plant is None else as_dimensionless(plant)
        if "design_rate" in self.given() and model.omega_z != self.design_rate:
            model = dataclasses.replace(model, omega_z=self.design_rate)
        return model

    def for_rate(self, rate) -> ControllerDesign:
        """This design under a rate profile: the design-rate rule applied.

        A kind that uses ``design_rate`` and was not given one assumes the true
        constant rate (the model's ``omega_z``, the paper's assumption); under a
        non-constant profile it assumes 0, since it cannot know the rate.

        Parameters
        ----------
        rate : RateProfile or None
            The true rate profile (``None``: constant).

        Returns
        -------
        ControllerDesign
        """
        if rate is None or rate.is_constant or not self.uses("design_rate") \
                or "design_rate" in self.given():
            return self
        return self.replace(design_rate=0.0)

    def pack(self, x0=(0.0, 0.0, 0.0, 0.0), reference=None, *, plant=None) -> np.ndarray:
        """The parameter vector ``p`` of the law (layout: the kind's
        ``parameter_layout``).

        Parameters
        ----------
        x0 : sequence of 4 floats
            Initial plant state [-] (the paper's global term puts it on the surface).
        reference : Reference, optional
            The reference (default: the paper's).
        plant : PhysicalParameters or DimensionlessParameters, optional
            The true plant, the nominal model when :attr:`model` is ``None``.

        Returns
        -------
        numpy.ndarray
        """
        from gyroctl.sources import Reference

        reference = reference or Reference()
        return self.implementation.pack(
            self, nominal=self.nominal(plant), x0=np.asarray(x0, dtype=float),
            r0=reference.evaluate(0.0))

    def controller(self, x0=(0.0, 0.0, 0.0, 0.0), reference=None, *, plant=None,
                   name: str | None = None) -> Controller:
        """This design as a runnable :class:`Controller`.

        Parameters
        ----------
        x0 : sequence of 4 floats
            Initial plant state [-] (see :meth:`pack`).
        reference : Reference, optional
            The reference (default: the paper's).
        plant : PhysicalParameters or DimensionlessParameters, optional
            The true plant (the nominal model when :attr:`model` is ``None``).
        name : str, optional
            Controller name; default: the kind.

        Returns
        -------
        Controller
        """
        kind = self.implementation
        return Controller(
            name=name or self.kind,
            law=kind.law,
            parameters=self.pack(x0, reference, plant=plant),
            initial_state=kind.initial_state(self),
            state_names=kind.state_layout(self).signal_names(),
            output_names=kind.output_names,
            design=self,
            context={"x0": tuple(float(v) for v in x0), "reference": reference,
                     "plant": plant},
        )

    def for_kind(self, kind: str) -> ControllerDesign:
        """The same gains for another kind; keys it does not use are carried, unset.

        Used where one set of gains serves several kinds (``gyroctl reproduce`` and
        ``analyze`` apply the ``[controller]`` gains to all three of the paper's).

        Parameters
        ----------
        kind : str
            A registered kind.

        Returns
        -------
        ControllerDesign
        """
        values = {n: getattr(self, n) for n in self.spec_fields}
        values["kind"] = registry.get(kind).name
        return type(self)._carrying(values, self._all_set() | {"kind"}, self.model)

    def _all_set(self) -> frozenset:
        """Every key set, including those carried for other kinds."""
        return getattr(self, "_set", self.given())

    @classmethod
    def _carrying(cls, values: dict, set_keys, model) -> ControllerDesign:
        keys = registry.get(values["kind"]).keys
        given = {n for n in set_keys if n == "kind" or n in keys}
        design = cls._unchecked(given=given, model=model, **values)
        object.__setattr__(design, "_set", frozenset(set_keys))
        return design

    @classmethod
    def from_config(cls, values: dict, model=None) -> ControllerDesign:
        """Build from the ``[controller]`` values a config file sets.

        The keys the config's kind uses are checked as by the constructor; the others
        are checked and carried, unset, for :meth:`for_kind` (the config was checked
        against the command's kinds, which may be several).

        Parameters
        ----------
        values : dict
            Config values keyed by the config keys (the others take their defaults).
        model : DimensionlessParameters or PhysicalParameters, optional
            The nominal model.

        Returns
        -------
        ControllerDesign
        """
        kind = values.get("kind", SPEC.table("controller").param("kind").default)
        keys = registry.get(kind).keys
        design = cls(**{n: v for n, v in values.items() if n == "kind" or n in keys},
                     model=model)
        carried = {n: cls.spec_table.param(n).coerce(v) for n, v in values.items()
                   if n != "kind" and n not in keys}
        if not carried:
            return design
        all_values = {**{n: getattr(design, n) for n in cls.spec_fields}, **carried}
        return cls._carrying(all_values, design.given() | set(carried), design.model)


def as_design(controller, *, name: str = "controller") -> ControllerDesign | None:
    """A kind string or a design as a :class:`ControllerDesign` (``None`` stays).

    Parameters
    ----------
    controller : str, ControllerDesign or None
        A registered kind (its defaults) or a design.
    name : str, optional
        The argument's name, for the error message.

    Returns
    -------
    ControllerDesign or None

    Raises
    ------
    ParameterError
        For an unknown kind.
    """
    if controller is None or isinstance(controller, ControllerDesign):
        return controller
    if isinstance(controller, str):
        if controller not in registry.kinds():
            raise ParameterError(name, controller,
                                 "be one of " + ", ".join(registry.kinds()))
        return ControllerDesign(kind=controller)
    return controller
