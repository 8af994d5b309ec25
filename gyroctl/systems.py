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

from dataclasses import dataclass

import control
import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.laws.design import Controller, ControllerDesign, as_design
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
    "LOOP_SIGNALS",
    "REFERENCE_OUTPUTS",
    "SystemController",
    "as_blocks",
    "as_system_controller",
    "bpidgsmc",
    "closed_loop",
    "controller_nlsys",
    "disturbance_source",
    "initial_state",
    "nbpidgsmc",
    "nbpidgsmfc",
    "reference_source",
]

REFERENCE_OUTPUTS = ("qd[0]", "qd[1]", "dqd[0]", "dqd[1]", "ddqd[0]", "ddqd[1]")
"""Outputs of the reference source: position, velocity and acceleration per axis."""
CONTROLLER_INPUTS = (*STATE_NAMES, *REFERENCE_OUTPUTS)
"""Inputs of every controller: the measured plant state, then the reference."""
LOOP_SIGNALS = (*CONTROLLER_INPUTS, "omega_z")
"""The signals a user's controller system may take as inputs (any subset)."""


@dataclass(frozen=True)
class SystemController:
    """A user's python-control system used as the controller of a loop.

    Made by :func:`as_system_controller`, which checks the signal names. It carries
    what the simulations need of a controller (names, states); the system itself runs
    on python-control's engine only, since the fast engine needs a compiled law (a
    :class:`~gyroctl.laws.Controller`).

    Parameters
    ----------
    system : control.NonlinearIOSystem or control.StateSpace
        The controller, its inputs named from :data:`LOOP_SIGNALS`, its outputs
        ``u[0]``, ``u[1]`` and any others.
    name : str
        Its name (the system's own).
    """

    system: object
    name: str

    design = None
    context = None

    @property
    def output_names(self) -> tuple[str, ...]:
        """The outputs besides ``u[0]``, ``u[1]`` (kept as loop signals)."""
        return tuple(n for n in self.system.output_labels if n not in ("u[0]", "u[1]"))

    @property
    def state_names(self) -> tuple[str, ...]:
        """The system's state names."""
        return tuple(self.system.state_labels)

    @property
    def n_states(self) -> int:
        """Number of states."""
        return self.system.nstates

    @property
    def n_outputs(self) -> int:
        """Number of outputs besides ``u``."""
        return len(self.output_names)

    @property
    def initial_state(self) -> np.ndarray:
        """Zero: a python-control system carries no initial state."""
        return np.zeros(self.system.nstates)

    @property
    def state_layout(self):
        """One block, ``xc``."""
        from gyroctl.laws.layout import Layout

        return Layout((("xc", self.n_states),))


def _named_system(system, what: str):
    """A python-control system with its own signal names (a TF converted to a SS)."""
    if isinstance(system, control.TransferFunction):
        system = control.ss(system, name=system.name)
    if not isinstance(system, control.InputOutputSystem):
        raise ParameterError(what, system, "be a python-control system")
    inputs, outputs = list(system.input_labels), list(system.output_labels)
    default_in = bool(inputs) and all(n.startswith("u[") for n in inputs)
    default_out = all(n.startswith("y[") for n in outputs)
    refused = (default_in or default_out) if what == "controller" else default_out
    if refused:
        example = ("inputs=['q[0]', 'q[1]', 'dq[0]', 'dq[1]', 'qd[0]', 'qd[1]', "
                   "'dqd[0]', 'dqd[1]', 'ddqd[0]', 'ddqd[1]'], outputs=['u[0]', 'u[1]']"
                   if what == "controller" else "inputs=['q[0]'], outputs=['q[0]']")
        raise ParameterError(
            what, system.name, "name its signals from the loop, not python-control's "
            "defaults (inputs " + ", ".join(inputs) + "; outputs " + ", ".join(outputs)
            + f"): for example sys.update_names({example}), or inputs=/outputs= when "
            "creating it")
    for n in (*inputs, *outputs, *system.state_labels):
        if "." in n:
            raise ParameterError("signal name", n, "not contain '.'")
    return system


def as_system_controller(system, signals=LOOP_SIGNALS) -> SystemController:
    """Check a python-control system's signal names for use as a loop's controller.

    Parameters
    ----------
    system : control.NonlinearIOSystem, control.StateSpace or control.TransferFunction
        The controller (a transfer function is converted to a state space).
    signals : sequence of str, optional
        The signals it may take as inputs: :data:`LOOP_SIGNALS`, and in
        :func:`closed_loop` the outputs of the extra blocks.

    Returns
    -------
    SystemController

    Raises
    ------
    ParameterError
        For python-control's default names (``u[i]`` in, ``y[i]`` out: the message
        shows the renaming), an input that is not a loop signal, or no ``u[0]`` and
        ``u[1]`` among the outputs.
    """
    system = _named_system(system, "controller")
    inputs, outputs = list(system.input_labels), list(system.output_labels)
    unknown = [n for n in inputs if n not in signals]
    if unknown:
        raise ParameterError("controller input", unknown[0],
                             "be one of the loop's signals: " + ", ".join(signals))
    missing = [n for n in ("u[0]", "u[1]") if n not in outputs]
    if missing:
        raise ParameterError("controller output", missing[0],
                             "be among the outputs (" + ", ".join(outputs) + ")")
    return SystemController(system, system.name)


_RESERVED = ("gyroscope", "controller", "reference")


def as_blocks(blocks) -> tuple:
    """Check the extra blocks of a loop: named signals, unique names.

    Parameters
    ----------
    blocks : sequence of python-control systems
        Sensors, filters, actuators (see :func:`closed_loop`); a transfer function is
        converted to a state space.

    Returns
    -------
    tuple of control.InputOutputSystem

    Raises
    ------
    ParameterError
        For a system with python-control's default output names (the message shows
        the renaming), a name used twice or reserved (``gyroscope``, ``controller``,
        ``reference``), or a block with no outputs.
    """
    if isinstance(blocks, control.InputOutputSystem):
        blocks = (blocks,)
    out, names = [], set()
    for block in blocks:
        block = _named_system(block, "block")
        if block.name in _RESERVED or block.name in names:
            raise ParameterError("block name", block.name, "be unique and none of "
                                 + ", ".join(_RESERVED) + " (name=... when creating it)")
        if not block.noutputs:
            raise ParameterError("block", block.name, "have at least one output")
        names.add(block.name)
        out.append(block)
    return tuple(out)


class _Packer:
    """The parameter vector of a controller, from python-control ``params``.

    For a design the keys are the config keys its kind uses, and the vector is
    repacked (same initial state, reference and plant) when they change; for a
    user's law the key is ``"parameters"``, checked against the law's length.
    """

    def __init__(self, controller: Controller, repack):
        self.controller = controller
        self.design = controller.design
        self.repack = repack
        self._key = None
        self._p = controller.parameters

    def default_params(self) -> dict:
        if self.design is None:
            return {"parameters": self.controller.parameters}
        values = self.design.config_values()
        return {k: values[k] for k in self.design.implementation.keys}

    def __call__(self, params: dict) -> np.ndarray:
        if self.design is None:
            if "parameters" not in params:
                return self._p
            return self.controller.check(params["parameters"], "parameters")
        keys = self.design.implementation.keys
        values = tuple((name, params[name]) for name in keys if name in params)
        key = tuple((n, tuple(v) if isinstance(v, list | tuple | np.ndarray) else v)
                    for n, v in values)
        if key != self._key:
            design = self.design.replace(**dict(values))
            impl = design.implementation
            if impl.state_layout(design) != impl.state_layout(self.design):
                changed = ", ".join(n for n, v in values if v != getattr(self.design, n))
                raise ParameterError("params", changed, "not change the size of the "
                                     "controller state; build a new system instead")
            self._p = self.repack(design)
            self._key = key
        return self._p


def controller_nlsys(
    controller: Controller | ControllerDesign | str, *, name: str | None = None,
    x0=(0.0, 0.0, 0.0, 0.0), reference: Reference | None = None,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
) -> control.NonlinearIOSystem:
    """A controller law as a python-control nonlinear system.

    Parameters
    ----------
    controller : Controller, ControllerDesign or str
        The law, its parameters, initial state and names (a user's :class:`Controller`),
        or a design or kind, made into one with ``x0``, ``reference`` and ``plant``.
    name : str, optional
        System name; default the controller's name (the kind for a design).
    x0 : sequence of 4 floats
        Initial plant state [-] (a design's global term puts it on the surface).
    reference : Reference, optional
        The reference (default: the paper's).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The nominal model of a design whose ``model`` is ``None`` (default: the
        paper's gyroscope).

    Returns
    -------
    control.NonlinearIOSystem
        Inputs :data:`CONTROLLER_INPUTS`; outputs ``u[0], u[1]`` and the law's other
        outputs; states ``controller.state_names``. ``params``: for a design, the
        config keys its kind uses (``rho``, ``lambda1``, ...); for a user's law,
        ``parameters`` (the vector ``p``). The initial state is
        ``controller.initial_state`` (pass it in ``X0``).
    """
    design = as_design(controller)
    if isinstance(design, ControllerDesign):
        controller = design.controller(x0, reference, plant=plant)
    elif not isinstance(controller, Controller):
        raise ParameterError("controller", controller,
                             "be a kind, a ControllerDesign or a Controller")
    context = controller.context or {}

    def repack(d):
        # The same initial state, reference and plant as the controller was made with.
        return d.pack(context.get("x0", (0.0, 0.0, 0.0, 0.0)), context.get("reference"),
                      plant=context.get("plant"))

    law = controller.law
    packer = _Packer(controller, repack)
    n_states = controller.n_states
    n_out = controller.n_outputs

    def _evaluate(t, x, u_in, params):
        y = np.ascontiguousarray(u_in[0:4], dtype=float)
        r = np.ascontiguousarray(u_in[4:10], dtype=float)
        xc = np.ascontiguousarray(x, dtype=float)
        if xc.size != n_states:
            raise ParameterError("controller state", f"{xc.size} entries",
                                 f"have {n_states} entries")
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


def _builtin(kind, design, x0, reference, plant, name, overrides):
    design = (design or ControllerDesign(kind=kind)).for_kind(kind)
    if overrides:
        design = design.replace(**overrides)
    return controller_nlsys(design, x0=x0, reference=reference, plant=plant,
                            name=name or kind)


def bpidgsmc(design: ControllerDesign | None = None, *, x0=(0.0, 0.0, 0.0, 0.0),
             reference: Reference | None = None, plant=None, name: str | None = None,
             **gains) -> control.NonlinearIOSystem:
    """BPIDGSMC, the backstepping PID global sliding mode controller (Sec. III-A).

    Parameters
    ----------
    design : ControllerDesign, optional
        Gains and choices; default: the paper's (:class:`ControllerDesign`).
    x0 : sequence of 4 floats
        Initial plant state [-]; the global offset ``f0`` puts it on the surface.
    reference : Reference, optional
        The reference (default: the paper's).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The nominal model when ``design.model`` is ``None`` (default: the paper's).
    name : str, optional
        System name; default ``"bpidgsmc"``.
    **gains
        Config keys to change (``rho=50``, ...).

    Returns
    -------
    control.NonlinearIOSystem
        See :func:`controller_nlsys`. States ``int_e[0], int_e[1]``.
    """
    return _builtin("bpidgsmc", design, x0, reference, plant, name, gains)


def nbpidgsmc(design: ControllerDesign | None = None, *, x0=(0.0, 0.0, 0.0, 0.0),
              reference: Reference | None = None, plant=None, name: str | None = None,
              **gains) -> control.NonlinearIOSystem:
    """NBPIDGSMC, with the RBF estimate of ``Gamma(X)`` (Sec. III-B).

    Parameters
    ----------
    design : ControllerDesign, optional
        Gains and choices; default: the paper's.
    x0 : sequence of 4 floats
        Initial plant state [-].
    reference : Reference, optional
        The reference (default: the paper's).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The nominal model when ``design.model`` is ``None``.
    name : str, optional
        System name; default ``"nbpidgsmc"``.
    **gains
        Config keys to change.

    Returns
    -------
    control.NonlinearIOSystem
        States ``int_e[0:2]`` and the RBF weights ``w_hat[0:2L]``.
    """
    return _builtin("nbpidgsmc", design, x0, reference, plant, name, gains)


def nbpidgsmfc(design: ControllerDesign | None = None, *, x0=(0.0, 0.0, 0.0, 0.0),
               reference: Reference | None = None, plant=None, name: str | None = None,
               **gains) -> control.NonlinearIOSystem:
    """NBPIDGSMFC, with the RBF estimate and the adaptive fuzzy switching (Sec. III-C).

    Parameters
    ----------
    design : ControllerDesign, optional
        Gains and choices; default: the paper's.
    x0 : sequence of 4 floats
        Initial plant state [-].
    reference : Reference, optional
        The reference (default: the paper's).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The nominal model when ``design.model`` is ``None``.
    name : str, optional
        System name; default ``"nbpidgsmfc"``.
    **gains
        Config keys to change.

    Returns
    -------
    control.NonlinearIOSystem
        States ``int_e[0:2]``, ``w_hat[0:2L]`` and ``theta_hat[0:6]``.
    """
    return _builtin("nbpidgsmfc", design, x0, reference, plant, name, gains)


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
    controller: Controller | ControllerDesign | str | None = None,
    plant: PhysicalParameters | DimensionlessParameters = PAPER_DIMENSIONLESS,
    reference: Reference | None = None,
    *,
    blocks=(),
    x0=(0.0, 0.0, 0.0, 0.0),
    name: str = "closed_loop",
) -> control.InterconnectedSystem:
    """The gyroscope, a controller and the reference, connected by signal names.

    Parameters
    ----------
    controller : Controller, ControllerDesign, str or a python-control system, optional
        Default: the paper's NBPIDGSMFC. A kind takes its defaults. For a design, the
        global offset ``f0`` is computed from ``x0`` and the reference so that
        ``S(0) = 0``, and a ``model`` of ``None`` takes ``plant`` as the nominal model.
        A python-control system (``NonlinearIOSystem``, ``StateSpace`` or
        ``TransferFunction``) is connected by its signal names (see
        :func:`as_system_controller`).
    plant : PhysicalParameters or DimensionlessParameters
        The true plant.
    reference : Reference, optional
        Default: the paper's.
    blocks : sequence of python-control systems, optional
        Extra blocks (sensors, measurement filters, actuators), placed by signal name
        in the order given (see Notes).
    x0 : sequence of 4 floats
        Initial plant state [-], used for the global offset.
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``d[0], d[1], omega_z``, then the blocks' inputs that no system
        provides (a noise input, say); outputs ``q, dq, qd, dqd, ddqd, u``, the
        controller's outputs, then the blocks' outputs; states the plant's
        (``gyroscope_q[0]`` ...), the controller's, then the blocks'.

    Notes
    -----
    **Blocks.** A block's input ``X`` takes the signal ``X`` as it is at the block's
    place: from the plant (``q[i]``, ``dq[i]``), the reference, the controller
    (``u[i]``), the loop's inputs (``d[i]``, ``omega_z``) or an earlier block. A block's
    output ``Y`` then provides ``Y`` to every system after it, the plant and the
    controller included. A filter with input and output ``q[0]`` therefore gives the
    controller the filtered ``q[0]``; an actuator with input and output ``u[0]`` gives
    the plant the actuated ``u[0]``; two blocks on ``q[0]`` form a chain. The loop's
    outputs ``q[0]``, ``u[0]``, ... stay the true (plant's, controller's) signals; an
    output of block ``b`` that replaces a signal ``Y`` is the loop output ``b_Y``
    (``filter_q[0]``), any other keeps its name. A block's input that nothing provides
    becomes an input of the loop. A block sees only signals before it: place the
    blocks in the order of the signal flow.

    To simulate the loop with :func:`control.input_output_response`:

    * ``U`` must carry ``omega_z`` (the loop takes the rate as an input), as well as
      ``d[0]``, ``d[1]``;
    * start from ``X0 = gyroctl.initial_state(loop)``, not from ``X0 = 0``: the
      controller's state does not start at zero (NBPIDGSMFC's fuzzy parameters start
      at ``theta0``), so ``X0 = 0`` simulates another controller;
    * ``control.linearize`` of a loop with hard switching (``rho S / |S|``) is
      meaningless (its Jacobian at ``S = 0`` does not exist, and the result has
      spurious right-half-plane poles): use :func:`gyroctl.analysis.linear_loop`,
      which linearises each law as documented.

    :func:`gyroctl.simulate` runs the same loop with a fixed step and held disturbance
    samples.

    Examples
    --------
    >>> import control, numpy as np, gyroctl
    >>> loop = gyroctl.closed_loop("bpidgsmc")
    >>> T = np.linspace(0.0, 0.1, 101)
    >>> U = np.vstack([np.zeros((2, T.size)), np.full(T.size, 0.1)])  # d[0], d[1], omega_z
    >>> resp = control.input_output_response(loop, T, U, gyroctl.initial_state(loop))
    >>> resp.outputs.shape[1]
    101

    A first-order measurement filter on the drive axis's position:

    >>> lag = control.tf([200.0], [1.0, 200.0], inputs="q[0]", outputs="q[0]", name="lag")
    >>> loop = gyroctl.closed_loop("bpidgsmc", blocks=[lag])
    >>> loop.output_labels[-1], loop.nstates
    ('lag_q[0]', 7)
    """
    reference = reference or Reference()
    plant = as_dimensionless(plant)
    blocks = as_blocks(blocks)
    if isinstance(controller, control.InputOutputSystem):
        provided = tuple(n for b in blocks for n in b.output_labels)
        controller = as_system_controller(controller, (*LOOP_SIGNALS, *provided))
    design = as_design(controller if controller is not None else ControllerDesign())
    if isinstance(design, ControllerDesign):
        controller = design.controller(x0, reference, plant=plant)
    plant_sys = gyroscope_nlsys(plant, name="gyroscope")
    if isinstance(controller, SystemController):
        ctrl_sys = controller.system.copy(name="controller")
    else:
        ctrl_sys = controller_nlsys(controller, name="controller")
    ref_sys = reference_source(reference, name="reference")
    systems = [plant_sys, ctrl_sys, ref_sys, *blocks]
    connections, inputs, outputs = _wiring(plant_sys, ctrl_sys, blocks)
    loop = control.interconnect(
        systems,
        connections=connections,
        inplist=[specs for _, specs in inputs],
        inputs=[n for n, _ in inputs],
        outlist=[spec for _, spec in outputs],
        outputs=[n for n, _ in outputs],
        name=name,
    )
    # What initial_state needs: the plant state the offset was computed for, and the
    # initial states of the controller and of the blocks (zero).
    blocks_x0 = np.zeros(sum(b.nstates for b in blocks))
    loop.gyroctl_initial = (np.asarray(x0, dtype=float).copy(),
                            np.concatenate([controller.initial_state, blocks_x0]))
    return loop


_EXTERNAL = ("d[0]", "d[1]", "omega_z")


def _wiring(plant_sys, ctrl_sys, blocks):
    """Explicit connections, loop inputs and loop outputs (see :func:`closed_loop`)."""
    # Who provides each signal so far: "system.signal", or None for a loop input.
    provider: dict[str, str | None] = {n: None for n in _EXTERNAL}
    provider.update({n: f"gyroscope.{n}" for n in STATE_NAMES})
    provider.update({n: f"reference.{n}" for n in REFERENCE_OUTPUTS})
    provider.update({n: f"controller.{n}" for n in ctrl_sys.output_labels})
    feeds: dict[str, list[str]] = {n: [] for n in _EXTERNAL}  # loop input -> consumers
    connections = []
    outputs = [(n, f"gyroscope.{n}") for n in STATE_NAMES]
    outputs += [(n, f"reference.{n}") for n in REFERENCE_OUTPUTS]
    outputs += [(n, f"controller.{n}") for n in ctrl_sys.output_labels]

    def connect(consumer: str, signal: str) -> None:
        source = provider.get(signal)
        if source is None:
            feeds.setdefault(signal, []).append(f"{consumer}.{signal}")
        else:
            connections.append([f"{consumer}.{signal}", source])

    for block in blocks:
        for signal in block.input_labels:
            connect(block.name, signal)
        for signal in block.output_labels:
            label = f"{block.name}_{signal}" if signal in provider else signal
            if label in (n for n, _ in outputs):
                raise ParameterError("block output", f"{block.name}.{signal}",
                                     f"not repeat the loop output {label}")
            outputs.append((label, f"{block.name}.{signal}"))
            provider[signal] = f"{block.name}.{signal}"
    for signal in plant_sys.input_labels:
        connect("gyroscope", signal)
    for signal in ctrl_sys.input_labels:
        connect("controller", signal)
    return connections, list(feeds.items()), outputs


def initial_state(loop, x0=None) -> np.ndarray:
    """The ``X0`` with which :func:`control.input_output_response` of a
    :func:`closed_loop` starts where :func:`gyroctl.simulate` does.

    Parameters
    ----------
    loop : control.InterconnectedSystem
        A loop from :func:`closed_loop`.
    x0 : sequence of 4 floats, optional
        The plant's initial state ``[q0, q1, dq0, dq1]`` [-]; default the one the loop
        was built with (zero by default), whose global offset the controller holds.

    Returns
    -------
    numpy.ndarray
        The plant state, then the controller's initial state (``theta_hat(0) =
        theta0`` for NBPIDGSMFC, not zero), in the loop's state order.

    Raises
    ------
    ParameterError
        For a loop that :func:`closed_loop` did not build, or an ``x0`` other than the
        loop's (build the loop with ``closed_loop(..., x0=x0)`` instead).

    Examples
    --------
    >>> import gyroctl
    >>> loop = gyroctl.closed_loop("nbpidgsmfc")
    >>> gyroctl.initial_state(loop)[-6:]  # theta_hat(0) = theta0 on each axis
    array([-100.,    0.,  100., -100.,    0.,  100.])
    """
    info = getattr(loop, "gyroctl_initial", None)
    if info is None:
        raise ParameterError("loop", getattr(loop, "name", loop),
                             "be a loop built by gyroctl.closed_loop")
    built, xc0 = info
    if x0 is not None:
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (4,) or not np.array_equal(x0, built):
            raise ParameterError("x0", x0.tolist(), f"be the initial state the loop was "
                                 f"built with, {built.tolist()} (its global offset puts it "
                                 "on the surface); build the loop with closed_loop(..., "
                                 "x0=x0)")
    return np.concatenate([built, xc0])
