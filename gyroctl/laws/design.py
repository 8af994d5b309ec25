"""Controller designs: gains and network choices, validated, packed for the laws.

A :class:`ControllerDesign` holds everything the paper's three controllers need, with
the paper's values as defaults (Sec. IV: ``c1 = 10``, ``lambda1 = 100``,
``lambda2 = 10``, ``k = 100``, ``rho = 100``, ``F = 50``, ``gamma = 10``) and
gyroctl's resolutions of what the paper leaves open (``paper-notes.md`` items 7, 9,
10; see the docs page "Theory and departures from the paper"). Public names are full
words; the paper's symbols are the config keys (:data:`CONFIG_KEYS`).

:class:`Controller` is what the closed-loop builders and the engine run: a compiled
law, its packed parameter vector, its initial state and the names of its states and
outputs. A user's own law becomes a :class:`Controller` the same way.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from gyroctl._checks import real_number as _finite
from gyroctl._checks import real_vector as _vector
from gyroctl._numba import compile_law
from gyroctl.errors import ParameterError
from gyroctl.laws import controllers as _c
from gyroctl.parameters import PAPER_DIMENSIONLESS, DimensionlessParameters

__all__ = [
    "CONFIG_KEYS",
    "KINDS",
    "LAWS",
    "Controller",
    "ControllerDesign",
    "global_offset",
]

KINDS = ("bpidgsmc", "nbpidgsmc", "nbpidgsmfc")
"""The paper's controllers: BPIDGSMC (Sec. III-A), NBPIDGSMC (III-B), NBPIDGSMFC (III-C)."""

LAWS = {
    "bpidgsmc": _c.bpidgsmc_law,
    "nbpidgsmc": _c.nbpidgsmc_law,
    "nbpidgsmfc": _c.nbpidgsmfc_law,
}
"""The compiled law of each kind."""

CONFIG_KEYS = {
    "kind": "kind",
    "c1": "backstepping_gain",
    "lambda1": "proportional_gain",
    "lambda2": "integral_gain",
    "k": "global_decay_rate",
    "rho": "switching_gain",
    "delta": "singular_regularisation",
    "boundary_layer": "boundary_layer",
    "F": "rbf_learning_rate",
    "gamma": "fuzzy_learning_rate",
    "rbf_input": "rbf_input",
    "rbf_grid": "rbf_grid",
    "rbf_width": "rbf_width",
    "rbf_scale": "rbf_scale",
    "rbf_linear": "rbf_linear",
    "fuzzy_centres": "fuzzy_centres",
    "fuzzy_width": "fuzzy_width",
    "fuzzy_normalised": "fuzzy_normalised",
    "theta0": "theta0",
}
"""``[controller]`` config key (the paper's symbol) -> :class:`ControllerDesign` field."""

OUTPUT_NAMES = ("s[0]", "s[1]", "gamma_hat[0]", "gamma_hat[1]", "u_sw[0]", "u_sw[1]")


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
        The design it was made from, for the built-in laws.
    """

    name: str
    law: object
    parameters: np.ndarray
    initial_state: np.ndarray
    state_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    design: ControllerDesign | None = None

    def __post_init__(self):
        object.__setattr__(self, "law", compile_law(self.law))
        p = np.ascontiguousarray(self.parameters, dtype=float).ravel()
        x0 = np.ascontiguousarray(self.initial_state, dtype=float).ravel()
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

    def replace(self, **changes) -> Controller:
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class ControllerDesign:
    """Gains and design choices of the paper's three controllers.

    Parameters
    ----------
    kind : {"bpidgsmc", "nbpidgsmc", "nbpidgsmfc"}
        BPIDGSMC (model-based ``Gamma``, fixed switching), NBPIDGSMC (RBF estimate,
        fixed switching), NBPIDGSMFC (RBF estimate, adaptive fuzzy switching).
    backstepping_gain : float
        ``c1`` of the virtual control (11) [1/time unit]; paper: 10 (``c(0)``).
    proportional_gain : float
        ``lambda1`` of the surface (17) [1/time unit]; paper: 100.
    integral_gain : float
        ``lambda2`` of the surface (17) [1/time unit^2]; paper: 10.
    global_decay_rate : float
        ``k`` of the global term ``f = f0 exp(-k t)`` [1/time unit]; paper: 100.
    switching_gain : float
        ``rho`` of the switching term [force units]; paper: 100. Also the scale of
        the default initial fuzzy parameters.
    singular_regularisation : float
        ``delta`` in ``S e1'e2 / (|S|^2 + delta^2)`` [surface units]; > 0. Default 0.1
        (the paper's term is singular at ``S = 0``, where the run starts).
    boundary_layer : float
        ``phi`` in ``rho S / max(|S|, phi)`` [surface units]; 0 (default) is the
        paper's hard switching.
    rbf_learning_rate : float
        ``F`` of the weight law (34) [-]; paper: 50.
    fuzzy_learning_rate : float
        ``gamma`` of the fuzzy law (46) [-]; paper: 10.
    rbf_input : {"state", "error"}
        Network input: the state ``X = [q, q']`` (default; ``Gamma(X)`` is a function
        of the state) or the paper's literal ``[e1, e1']``.
    rbf_grid : int
        Gaussian nodes per input dimension, on a grid over ``[-1, 1]`` in scaled
        units: ``rbf_grid**4`` nodes (default 3: 81 nodes).
    rbf_width : float
        Width ``sigma`` of the Gaussians, in scaled units (default 1.0, the grid
        spacing for ``rbf_grid = 3``).
    rbf_scale : sequence of 4 floats
        Scales dividing the input before the Gaussians (default
        ``(1.5, 1.5, 7.0, 7.0)``: the ranges of ``q`` and ``q'`` on the paper's
        reference).
    rbf_linear : bool
        Append the scaled input itself as four linear features (default false).
        ``Gamma(X)`` is linear in ``X``, so it can then be represented exactly.
    fuzzy_centres : sequence of 3 floats
        Centres of the memberships NM, ZO, PM (paper: -10, 0, 10).
    fuzzy_width : float
        Width of the memberships ``exp(-((S - c) / width)^2)`` (paper: 5).
    fuzzy_normalised : bool
        Normalise the fuzzy basis (centre-average defuzzifier, default true).
    theta0 : sequence of 3 floats
        Initial fuzzy parameters for NM, ZO, PM on each axis (default
        ``(-100, 0, 100)``: the fixed switching ``rho = 100`` that the fuzzy term
        replaces).
    model : DimensionlessParameters
        The nominal model used by BPIDGSMC for ``Gamma(X)`` (default: the paper's).

    Raises
    ------
    ParameterError
        For a value out of range, naming the field.
    """

    kind: str = "nbpidgsmfc"
    backstepping_gain: float = 10.0
    proportional_gain: float = 100.0
    integral_gain: float = 10.0
    global_decay_rate: float = 100.0
    switching_gain: float = 100.0
    singular_regularisation: float = 0.1
    boundary_layer: float = 0.0
    rbf_learning_rate: float = 50.0
    fuzzy_learning_rate: float = 10.0
    rbf_input: str = "state"
    rbf_grid: int = 3
    rbf_width: float = 1.0
    rbf_scale: tuple[float, float, float, float] = (1.5, 1.5, 7.0, 7.0)
    rbf_linear: bool = False
    fuzzy_centres: tuple[float, float, float] = (-10.0, 0.0, 10.0)
    fuzzy_width: float = 5.0
    fuzzy_normalised: bool = True
    theta0: tuple[float, float, float] = (-100.0, 0.0, 100.0)
    model: DimensionlessParameters = PAPER_DIMENSIONLESS

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ParameterError("kind", self.kind, "be one of " + ", ".join(KINDS))
        for name in ("backstepping_gain", "proportional_gain", "integral_gain",
                     "global_decay_rate", "switching_gain", "singular_regularisation",
                     "boundary_layer", "rbf_learning_rate", "fuzzy_learning_rate",
                     "rbf_width", "fuzzy_width"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        for name in ("switching_gain", "boundary_layer", "rbf_learning_rate",
                     "fuzzy_learning_rate", "global_decay_rate"):
            if getattr(self, name) < 0:
                raise ParameterError(name, getattr(self, name), "be >= 0")
        for name in ("singular_regularisation", "rbf_width", "fuzzy_width"):
            if not getattr(self, name) > 0:
                raise ParameterError(name, getattr(self, name), "be > 0")
        if self.rbf_input not in ("state", "error"):
            raise ParameterError("rbf_input", self.rbf_input, 'be "state" or "error"')
        if isinstance(self.rbf_grid, bool) or not isinstance(self.rbf_grid, int | np.integer):
            raise ParameterError("rbf_grid", self.rbf_grid, "be an integer")
        if not 1 <= self.rbf_grid <= 9:
            raise ParameterError("rbf_grid", self.rbf_grid, "be between 1 and 9 (9^4 nodes)")
        object.__setattr__(self, "rbf_scale", _vector("rbf_scale", self.rbf_scale, 4))
        if min(self.rbf_scale) <= 0:
            raise ParameterError("rbf_scale", self.rbf_scale, "have entries > 0")
        object.__setattr__(self, "fuzzy_centres", _vector("fuzzy_centres", self.fuzzy_centres, 3))
        object.__setattr__(self, "theta0", _vector("theta0", self.theta0, 3))
        for name in ("rbf_linear", "fuzzy_normalised"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ParameterError(name, getattr(self, name), "be true or false")
        if not isinstance(self.model, DimensionlessParameters):
            raise ParameterError("model", self.model, "be DimensionlessParameters")

    # -- derived sizes and names -------------------------------------------------------
    @property
    def n_rbf_nodes(self) -> int:
        """Number of Gaussian nodes, ``rbf_grid**4``."""
        return self.rbf_grid**4

    @property
    def n_features(self) -> int:
        """Number of RBF features ``L`` (nodes, plus 4 linear features if enabled)."""
        return self.n_rbf_nodes + (4 if self.rbf_linear else 0)

    @property
    def has_rbf(self) -> bool:
        """Whether the kind uses the RBF estimate."""
        return self.kind != "bpidgsmc"

    @property
    def has_fuzzy(self) -> bool:
        """Whether the kind uses the adaptive fuzzy switching."""
        return self.kind == "nbpidgsmfc"

    def state_names(self) -> tuple[str, ...]:
        """Names of the controller states, in the law's layout."""
        names = ["int_e[0]", "int_e[1]"]
        if self.has_rbf:
            names += [f"w_hat[{i}]" for i in range(2 * self.n_features)]
        if self.has_fuzzy:
            names += [f"theta_hat[{i}]" for i in range(6)]
        return tuple(names)

    def initial_state(self) -> np.ndarray:
        """Initial controller state: zero integrals, ``W_hat(0) = 0``, ``theta_hat(0) = theta0``."""
        parts = [np.zeros(2)]
        if self.has_rbf:
            parts.append(np.zeros(2 * self.n_features))
        if self.has_fuzzy:
            parts.append(np.tile(np.asarray(self.theta0), 2))
        return np.concatenate(parts)

    def _rbf_axis(self) -> np.ndarray:
        return np.linspace(-1.0, 1.0, self.rbf_grid) if self.rbf_grid > 1 else np.zeros(1)

    def rbf_centres(self) -> np.ndarray:
        """The ``(rbf_grid**4, 4)`` Gaussian centres [scaled units], a grid over ``[-1, 1]^4``."""
        return np.array(list(itertools.product(self._rbf_axis(), repeat=4)), dtype=float)

    def pack(self, offset=(0.0, 0.0)) -> np.ndarray:
        """The parameter vector ``p`` of the laws (layout: :mod:`gyroctl.laws.controllers`).

        Parameters
        ----------
        offset : sequence of 2 floats
            The global offset ``f0`` [surface units]; see :func:`global_offset`.

        Returns
        -------
        numpy.ndarray
        """
        f0 = _vector("global_offset", offset, 2)
        header = np.zeros(_c.P_HEADER)
        header[_c.P_C1] = self.backstepping_gain
        header[_c.P_LAMBDA1] = self.proportional_gain
        header[_c.P_LAMBDA2] = self.integral_gain
        header[_c.P_K] = self.global_decay_rate
        header[_c.P_F0:_c.P_F0 + 2] = f0
        header[_c.P_RHO] = self.switching_gain
        header[_c.P_DELTA] = self.singular_regularisation
        header[_c.P_PHI] = self.boundary_layer
        header[_c.P_F] = self.rbf_learning_rate
        header[_c.P_GAMMA] = self.fuzzy_learning_rate
        header[_c.P_MODEL:_c.P_MODEL + 7] = self.model.as_array()
        header[_c.P_RBF_INPUT] = 0.0 if self.rbf_input == "state" else 1.0
        header[_c.P_RBF_GRID] = self.rbf_grid if self.has_rbf else 0
        header[_c.P_RBF_LINEAR] = 1.0 if self.rbf_linear else 0.0
        header[_c.P_RBF_WIDTH] = self.rbf_width
        header[_c.P_RBF_SCALE:_c.P_RBF_SCALE + 4] = self.rbf_scale
        header[_c.P_FUZZY_NORMALISED] = 1.0 if self.fuzzy_normalised else 0.0
        header[_c.P_FUZZY_WIDTH] = self.fuzzy_width
        header[_c.P_FUZZY_CENTRES:_c.P_FUZZY_CENTRES + 3] = self.fuzzy_centres
        return np.concatenate([header, self._rbf_axis()])

    def controller(self, offset=(0.0, 0.0), *, name: str | None = None) -> Controller:
        """This design as a runnable :class:`Controller`.

        Parameters
        ----------
        offset : sequence of 2 floats
            The global offset ``f0``; see :func:`global_offset`.
        name : str, optional
            Controller name; default: the kind.

        Returns
        -------
        Controller
        """
        return Controller(
            name=name or self.kind,
            law=LAWS[self.kind],
            parameters=self.pack(offset),
            initial_state=self.initial_state(),
            state_names=self.state_names(),
            output_names=OUTPUT_NAMES,
            design=self,
        )

    def replace(self, **changes) -> ControllerDesign:
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            name = sorted(unknown)[0]
            raise ParameterError(name, changes[name], "be a ControllerDesign field")
        return dataclasses.replace(self, **changes)

    def config_values(self) -> dict:
        """The design as ``[controller]`` config values, keyed by the paper's symbols."""
        out = {}
        for key, name in CONFIG_KEYS.items():
            value = getattr(self, name)
            out[key] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_config(cls, values: dict, model: DimensionlessParameters) -> ControllerDesign:
        """Build from ``[controller]`` config values (keys are the paper's symbols).

        Parameters
        ----------
        values : dict
            Config values keyed by :data:`CONFIG_KEYS`.
        model : DimensionlessParameters
            The nominal model (the configured gyroscope).

        Returns
        -------
        ControllerDesign
        """
        kwargs = {CONFIG_KEYS[k]: (tuple(v) if isinstance(v, list) else v)
                  for k, v in values.items()}
        return cls(model=model, **kwargs)


def global_offset(design: ControllerDesign, x0, r0) -> tuple[float, float]:
    """The offset ``f0`` of the global term that puts the initial state on the surface.

    ``f0 = e2(0) + e1'(0) + lambda1 e1(0) = 2 e1'(0) + (c1 + lambda1) e1(0)`` (the
    integral is zero at ``t = 0``), so that ``S(0) = 0`` (``paper-notes.md`` item 6).

    Parameters
    ----------
    design : ControllerDesign
        Gives ``c1`` and ``lambda1``.
    x0 : array_like
        Initial plant state ``[q0, q1, dq0, dq1]`` [-].
    r0 : array_like
        Reference at ``t = 0``, ``[qd0, qd1, dqd0, dqd1, ...]`` [-].

    Returns
    -------
    tuple of 2 floats
        ``(f0_x, f0_y)`` [surface units].
    """
    x0 = np.asarray(x0, dtype=float)
    r0 = np.asarray(r0, dtype=float)
    gain = design.backstepping_gain + design.proportional_gain
    e = x0[0:2] - r0[0:2]
    de = x0[2:4] - r0[2:4]
    f0 = 2.0 * de + gain * e
    return float(f0[0]), float(f0[1])
