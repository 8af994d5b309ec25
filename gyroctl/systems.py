"""python-control systems: the controllers, the sources and the closed loops.

Factories (one per system kind, as python-control's ``nlsys`` and ``ss``):

* :func:`controller_nlsys` wraps a controller law (built-in or a user's) as a
  :class:`control.NonlinearIOSystem`; :func:`bpidgsmc`, :func:`nbpidgsmc` and
  :func:`nbpidgsmfc` build the paper's three with their gains as ``params``;
* :func:`reference_source` and :func:`disturbance_source` are systems without
  inputs whose outputs are the reference (with derivatives) and the held
  disturbance;
* :func:`closed_loop` connects the gyroscope, a controller and the reference by
  signal names with :func:`control.interconnect`.

Signal names: plant ``q[i]``, ``dq[i]``, ``u[i]``, ``d[i]``, ``omega_z``; reference
``qd[i]``, ``dqd[i]``, ``ddqd[i]``; controller outputs ``s[i]`` (the surface),
``gamma_hat[i]`` (the estimate of ``Gamma(X)``), ``u_sw[i]`` (the switching term).
"""

from __future__ import annotations

import control
import numpy as np

from gyroctl.laws import controllers as _c
from gyroctl.laws.design import Controller, ControllerDesign, global_offset
from gyroctl.parameters import (
    PAPER_DIMENSIONLESS,
    DimensionlessParameters,
    PhysicalParameters,
    as_dimensionless,
)
from gyroctl.plant import STATE_NAMES, gyroscope_nlsys
from gyroctl.sources import Disturbance, Reference

__all__ = [
    "CONTROLLER_INPUTS",
    "REFERENCE_OUTPUTS",
    "bpidgsmc",
    "closed_loop",
    "controller_nlsys",
    "disturbance_source",
    "nbpidgsmc",
    "nbpidgsmfc",
    "reference_source",
]

REFERENCE_OUTPUTS = ("qd[0]", "qd[1]", "dqd[0]", "dqd[1]", "ddqd[0]", "ddqd[1]")
"""Outputs of the reference source: position, velocity and acceleration per axis."""
CONTROLLER_INPUTS = (*STATE_NAMES, *REFERENCE_OUTPUTS)
"""Inputs of every controller: the measured plant state, then the reference."""

_DESIGN_PARAMS = (
    "backstepping_gain", "proportional_gain", "integral_gain", "global_decay_rate",
    "switching_gain", "singular_regularisation", "boundary_layer", "rbf_learning_rate",
    "fuzzy_learning_rate", "rbf_width", "rbf_scale", "fuzzy_centres", "fuzzy_width",
    "fuzzy_normalised", "rbf_input", "rbf_linear",
)


class _Packer:
    """The parameter vector of a controller, from python-control ``params``.

    For a built-in design the gains are ``params`` keys (full names) and the vector is
    repacked when they change; for a user's law the key is ``"parameters"``.
    """

    def __init__(self, controller: Controller):
        self.controller = controller
        self.design = controller.design
        self._key = None
        self._p = controller.parameters

    def default_params(self) -> dict:
        if self.design is None:
            return {"parameters": self.controller.parameters}
        params = {name: getattr(self.design, name) for name in _DESIGN_PARAMS}
        offset = self.controller.parameters[_c.P_F0:_c.P_F0 + 2]
        params["global_offset"] = (float(offset[0]), float(offset[1]))
        return params

    def __call__(self, params: dict) -> np.ndarray:
        if self.design is None:
            return np.ascontiguousarray(params.get("parameters", self._p), dtype=float)
        values = tuple(
            (name, params[name]) for name in (*_DESIGN_PARAMS, "global_offset")
            if name in params
        )
        key = tuple((n, tuple(v) if isinstance(v, list | tuple | np.ndarray) else v)
                    for n, v in values)
        if key != self._key:
            changes = {n: v for n, v in values if n != "global_offset"}
            design = self.design.replace(**changes)
            self._p = design.pack(params.get("global_offset", (0.0, 0.0)))
            self._key = key
        return self._p


def controller_nlsys(
    controller: Controller, *, name: str | None = None
) -> control.NonlinearIOSystem:
    """A controller law as a python-control nonlinear system.

    Parameters
    ----------
    controller : Controller
        The law, its parameters, initial state and names (a built-in one from
        :meth:`ControllerDesign.controller`, or a user's).
    name : str, optional
        System name; default ``controller.name``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs :data:`CONTROLLER_INPUTS`; outputs ``u[0], u[1]`` and the law's other
        outputs; states ``controller.state_names``. ``params``: for a built-in design
        its gains by full name plus ``global_offset``; for a user's law
        ``parameters`` (the vector ``p``). The initial state is
        ``controller.initial_state`` (pass it in ``X0``).
    """
    law = controller.law
    packer = _Packer(controller)
    n_states = controller.n_states
    n_out = controller.n_outputs

    def _evaluate(t, x, u_in, params):
        y = np.ascontiguousarray(u_in[0:4], dtype=float)
        r = np.ascontiguousarray(u_in[4:10], dtype=float)
        xc = np.ascontiguousarray(x, dtype=float)
        dxc = np.empty(n_states)
        u = np.empty(2)
        out = np.empty(n_out)
        law(float(t), xc, y, r, packer(params), dxc, u, out)
        return dxc, u, out

    def updfcn(t, x, u_in, params):
        return _evaluate(t, x, u_in, params)[0]

    def outfcn(t, x, u_in, params):
        _, u, out = _evaluate(t, x, u_in, params)
        return np.concatenate([u, out])

    return control.nlsys(
        updfcn, outfcn,
        inputs=list(CONTROLLER_INPUTS),
        outputs=["u[0]", "u[1]", *controller.output_names],
        states=list(controller.state_names),
        params=packer.default_params(),
        name=name or controller.name,
    )


def _builtin(kind, design, offset, name, overrides):
    design = (design or ControllerDesign()).replace(kind=kind, **overrides)
    return controller_nlsys(design.controller(offset), name=name or kind)


def bpidgsmc(design: ControllerDesign | None = None, *, offset=(0.0, 0.0),
             name: str | None = None, **gains) -> control.NonlinearIOSystem:
    """BPIDGSMC, the backstepping PID global sliding mode controller (Sec. III-A).

    Parameters
    ----------
    design : ControllerDesign, optional
        Gains and choices; default: the paper's (:class:`ControllerDesign`).
    offset : pair of float
        Global offset ``f0`` [surface units] (see :func:`gyroctl.laws.global_offset`);
        :func:`closed_loop` computes it from the initial state.
    name : str, optional
        System name; default ``"bpidgsmc"``.
    **gains
        Fields of :class:`ControllerDesign` to change (``switching_gain=50``, ...).

    Returns
    -------
    control.NonlinearIOSystem
        See :func:`controller_nlsys`. States ``int_e[0], int_e[1]``.
    """
    return _builtin("bpidgsmc", design, offset, name, gains)


def nbpidgsmc(design: ControllerDesign | None = None, *, offset=(0.0, 0.0),
              name: str | None = None, **gains) -> control.NonlinearIOSystem:
    """NBPIDGSMC, with the RBF estimate of ``Gamma(X)`` (Sec. III-B).

    Parameters
    ----------
    design : ControllerDesign, optional
        Gains and choices; default: the paper's.
    offset : pair of float
        Global offset ``f0`` [surface units].
    name : str, optional
        System name; default ``"nbpidgsmc"``.
    **gains
        Fields of :class:`ControllerDesign` to change.

    Returns
    -------
    control.NonlinearIOSystem
        States ``int_e[0:2]`` and the RBF weights ``w_hat[0:2L]``.
    """
    return _builtin("nbpidgsmc", design, offset, name, gains)


def nbpidgsmfc(design: ControllerDesign | None = None, *, offset=(0.0, 0.0),
               name: str | None = None, **gains) -> control.NonlinearIOSystem:
    """NBPIDGSMFC, with the RBF estimate and the adaptive fuzzy switching (Sec. III-C).

    Parameters
    ----------
    design : ControllerDesign, optional
        Gains and choices; default: the paper's.
    offset : pair of float
        Global offset ``f0`` [surface units].
    name : str, optional
        System name; default ``"nbpidgsmfc"``.
    **gains
        Fields of :class:`ControllerDesign` to change.

    Returns
    -------
    control.NonlinearIOSystem
        States ``int_e[0:2]``, ``w_hat[0:2L]`` and ``theta_hat[0:6]``.
    """
    return _builtin("nbpidgsmfc", design, offset, name, gains)


def reference_source(reference: Reference | None = None, *, name: str = "reference"):
    """The reference ``qd_i = A_i sin(w_i t)`` and its derivatives as a system.

    Parameters
    ----------
    reference : Reference, optional
        Default: the paper's, ``x_d = sin(6.17 t)``, ``y_d = sin(5.11 t)``.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs, no states; outputs :data:`REFERENCE_OUTPUTS`.
    """
    reference = reference or Reference()

    def outfcn(t, x, u, params):
        return reference.evaluate(float(t))

    return control.nlsys(None, outfcn, inputs=0, outputs=list(REFERENCE_OUTPUTS), name=name)


def disturbance_source(disturbance: Disturbance | None = None, *, t_final: float = 20.0,
                       run: int = 0, name: str = "disturbance"):
    """A held disturbance as a system: ``d(t) = d_k`` for ``k Ts <= t < (k + 1) Ts``.

    For hand-built loops simulated with :func:`control.input_output_response`. (The
    fixed-step simulations of :func:`gyroctl.simulation.simulate` feed the samples as inputs
    instead, held over each step.)

    Parameters
    ----------
    disturbance : Disturbance, optional
        Default: the paper's ``10 randn`` per axis, held 1e-3.
    t_final : float
        Time up to which samples are drawn [-].
    run : int
        Run index (random stream) for a gaussian disturbance.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        No inputs, no states; outputs ``d[0], d[1]``.
    """
    disturbance = disturbance or Disturbance()
    n = int(np.ceil(t_final / disturbance.sample_time)) + 2
    samples = disturbance.samples(n, run)

    def outfcn(t, x, u, params):
        return disturbance.at(float(t), samples)

    return control.nlsys(None, outfcn, inputs=0, outputs=["d[0]", "d[1]"], name=name)


def closed_loop(
    controller: Controller | ControllerDesign | None = None,
    plant: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    reference: Reference | None = None,
    *,
    x0=(0.0, 0.0, 0.0, 0.0),
    name: str = "closed_loop",
) -> control.InterconnectedSystem:
    """The gyroscope, a controller and the reference, connected by signal names.

    Parameters
    ----------
    controller : Controller or ControllerDesign, optional
        Default: the paper's NBPIDGSMFC. For a design, the global offset ``f0`` is
        computed from ``x0`` and the reference so that ``S(0) = 0``.
    plant : PhysicalParameters or DimensionlessParameters
        The true plant (the controller keeps its own nominal model).
    reference : Reference, optional
        Default: the paper's.
    x0 : sequence of 4 floats
        Initial plant state, used for the global offset.
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``d[0], d[1], omega_z``; outputs ``q, dq, qd, dqd, ddqd, u`` and the
        controller's outputs; states the plant's (``gyroscope_q[0]`` ...) then the
        controller's. ``X0`` for a simulation is :func:`initial_state`-like:
        ``[x0, controller.initial_state]``.
    """
    reference = reference or Reference()
    if controller is None:
        controller = ControllerDesign()
    if isinstance(controller, ControllerDesign):
        offset = global_offset(controller, x0, reference.evaluate(0.0))
        controller = controller.controller(offset)
    plant_sys = gyroscope_nlsys(as_dimensionless(plant), name="gyroscope")
    ctrl_sys = controller_nlsys(controller, name="controller")
    ref_sys = reference_source(reference, name="reference")
    outputs = [*STATE_NAMES, *REFERENCE_OUTPUTS, "u[0]", "u[1]", *controller.output_names]
    return control.interconnect(
        [plant_sys, ctrl_sys, ref_sys],
        inputs=["d[0]", "d[1]", "omega_z"],
        outputs=outputs,
        name=name,
    )
