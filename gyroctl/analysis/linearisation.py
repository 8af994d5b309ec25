"""Linearised controllers and closed loops.

:func:`linear_loop` linearises each of the paper's controllers near the sliding
surface, for regulation about a zero reference (``qd = 0``, so ``e1 = q``):

* the global term ``f`` is set to 0: it is an exogenous signal that decays as
  ``exp(-k t)`` and does not depend on the loop's state;
* the singular term ``S e1'e2 / (|S|^2 + delta^2)`` is dropped: it is cubic in small
  signals (its Jacobian at the origin is zero);
* the switching term ``rho S / max(|S|, phi)`` is replaced by its boundary-layer
  linear form ``(rho / phi) S`` with ``phi`` = ``boundary_layer`` (hard switching has no
  linearisation);
* for NBPIDGSMFC the fuzzy term ``theta_hat' psi(S)`` is linearised at ``S = 0`` with
  ``theta_hat`` frozen at ``theta0``: slope ``d(theta0' psi(S))/dS`` at 0 (2.83 for the
  paper's memberships and ``theta0 = (-100, 0, 100)``); the constant
  ``theta0' psi(0)`` (0 for a symmetric ``theta0``) only offsets the equilibrium;
* the RBF estimate is frozen at its initial weights ``W_hat(0) = 0``, so NBPIDGSMC and
  NBPIDGSMFC have ``Gamma_hat = 0``; BPIDGSMC uses its nominal model
  ``Gamma_hat = -M_n q' - K_n q`` (the design's ``model``).

With these, the law of :mod:`gyroctl.laws.controllers` (algebraic loop solved),

.. math::

    u = -\\hat\\Gamma - \\tfrac12\\big[(c_1+\\lambda_1)\\dot e_1 + \\lambda_2 e_1
        + \\kappa S\\big],
    \\qquad S = 2\\dot e_1 + (c_1+\\lambda_1) e_1 + \\lambda_2\\textstyle\\int e_1,

with ``kappa`` the slope of the switching term, is a linear time-invariant controller
with states ``int_e[0]``, ``int_e[1]``, inputs ``q[0], q[1], dq[0], dq[1]`` and outputs
``u[0], u[1]`` (:func:`linear_controller`). It always uses the design's nominal model;
the plant it is closed around may be perturbed. A test holds the linear controller to
the Jacobian of the compiled laws (finite differences), so the linear model follows
the laws written once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from gyroctl.analysis.norms import is_stable
from gyroctl.errors import ParameterError
from gyroctl.laws.design import ControllerDesign, as_design
from gyroctl.laws.paper import switching_slope
from gyroctl.parameters import DimensionlessParameters, PhysicalParameters, as_dimensionless
from gyroctl.plant import gyroscope_statespace
from gyroctl.spec import PAPER_KINDS

__all__ = ["LinearLoop", "design_loops", "linear_controller", "linear_loop", "switching_slope",
           "system_loop"]

_Q = ("q[0]", "q[1]")
_U = ("u[0]", "u[1]")
_D = ("d[0]", "d[1]")
_Y = ("q[0]", "q[1]", "dq[0]", "dq[1]")


def linear_controller(
    design: ControllerDesign | str,
    *,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
    boundary_layer: float | None = None,
    name: str | None = None,
) -> control.StateSpace:
    """A controller linearised about a zero reference, as a StateSpace.

    Parameters
    ----------
    design : ControllerDesign or str
        Gains, kind and nominal model (a kind takes its defaults).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The plant the loop is closed around: the nominal model when ``design.model``
        is ``None`` (BPIDGSMC cancels the nominal model). Default: the paper's.
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form ``(rho / phi) S`` [surface units];
        default ``design.boundary_layer`` (must then be > 0 for BPIDGSMC, NBPIDGSMC).
    name : str, optional
        System name (default: the kind).

    Returns
    -------
    control.StateSpace
        Inputs ``q[0], q[1], dq[0], dq[1]``; outputs ``u[0], u[1]``, with
        ``u = C xi + D y`` (see the module docstring); for the paper's kinds the states
        are ``int_e[0], int_e[1]``.

    Raises
    ------
    ParameterError
        If the kind has no linearisation, or for hard switching.
    """
    design = as_design(design)
    lin = design.implementation.linear_controller(design, design.nominal(plant),
                                                  boundary_layer)
    if lin is None:
        raise ParameterError("kind", design.kind, "have a linearisation (this kind "
                             "declares none)")
    a, b, c, d, states = lin
    return control.ss(a, b, c, d, states=list(states), inputs=list(_Y),
                      outputs=list(_U), name=name or design.kind)


@dataclass(frozen=True)
class LinearLoop:
    """A linearised closed loop: nominal-model controller around a (perturbed) plant.

    Parameters
    ----------
    design : ControllerDesign or None
        The controller design (its ``model`` is the nominal plant); ``None`` for a
        user's python-control system (:func:`system_loop`).
    plant : DimensionlessParameters
        The true plant the loop is closed around.
    boundary_layer : float or None
        ``phi`` used for the switching term (``None`` for NBPIDGSMFC).
    controller : control.StateSpace
        :func:`linear_controller`.
    plant_system : control.StateSpace
        :func:`gyroscope_statespace` of :attr:`plant`.
    closed_loop : control.StateSpace
        Inputs ``d[0], d[1]``; outputs ``e[0], e[1]`` (``= q``, zero reference) and
        ``u[0], u[1]``; states the plant's then the controller's.
    loop_transfer : control.StateSpace
        ``L = -K G_u``, broken at the plant input (2x2), so that ``S = (I + L)^-1``.
    description : str or None
        How a user's system was linearised (``None`` for a design: its kind says).
    """

    design: ControllerDesign | None
    plant: DimensionlessParameters
    boundary_layer: float | None
    controller: control.StateSpace
    plant_system: control.StateSpace
    closed_loop: control.StateSpace
    loop_transfer: control.StateSpace
    description: str | None = None

    @property
    def kind(self) -> str:
        """The controller kind (a user system's name)."""
        return self.design.kind if self.design is not None else self.controller.name

    @property
    def linearisation(self) -> str:
        """How the law was linearised (the kind's registry text, or a user system's)."""
        if self.design is None:
            return self.description or ""
        return self.design.implementation.linearisation

    @property
    def poles(self) -> np.ndarray:
        """Closed-loop poles [rad per time unit]."""
        return np.linalg.eigvals(self.closed_loop.A)

    @property
    def stable(self) -> bool:
        """Asymptotic stability (every pole with ``Re(p) < -1e-8``)."""
        return is_stable(self.poles)

    def disturbance_to_error(self) -> control.StateSpace:
        """The closed loop from ``d`` to ``e = q - qd`` (2x2)."""
        return self.closed_loop[["e[0]", "e[1]"], list(_D)]

    def channel_loop(self, channel: int) -> control.StateSpace:
        """SISO loop transfer at plant input ``channel`` with the other loop closed.

        Parameters
        ----------
        channel : {0, 1}
            The axis whose loop is broken (0: x, 1: y).

        Returns
        -------
        control.StateSpace
            ``L_i`` such that closing it with unity negative feedback gives the loop.
        """
        if channel not in (0, 1):
            raise ParameterError("channel", channel, "be 0 or 1")
        other = 1 - channel
        closing = np.zeros((2, 2))
        closing[other, other] = 1.0
        return self.loop_transfer.feedback(closing)[channel, channel]


def linear_loop(
    design: ControllerDesign | str,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
    *,
    boundary_layer: float | None = None,
) -> LinearLoop:
    """The linearised loop of a design around a (possibly perturbed) plant.

    Parameters
    ----------
    design : ControllerDesign or str
        The controller (a kind takes its defaults). Its nominal model is
        ``design.model``, or the true plant when that is ``None``: to close a fixed
        controller around a perturbed plant, set ``model``.
    plant : PhysicalParameters or DimensionlessParameters, optional
        The true plant (default: ``design.model``, else the paper's gyroscope).
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form [surface units]; default
        ``design.boundary_layer``.

    Returns
    -------
    LinearLoop

    Examples
    --------
    >>> import gyroctl
    >>> from gyroctl.analysis import linear_loop
    >>> loop = linear_loop(gyroctl.ControllerDesign(kind="bpidgsmc", boundary_layer=1.0))
    >>> loop.stable
    True
    """
    design = as_design(design)
    p = design.nominal() if plant is None else as_dimensionless(plant)
    k = linear_controller(design, plant=p, boundary_layer=boundary_layer)
    g, closed, loop = _close(k, p, design.kind)
    phi = None if design.implementation.switching != "fixed" else (
        design.boundary_layer if boundary_layer is None else float(boundary_layer))
    return LinearLoop(design, p, phi, k, g, closed, loop)


def _close(k, p, name):
    """The loop of the linear controller ``k`` (inputs q, dq) around the plant ``p``."""
    g = gyroscope_statespace(p)
    a, b, c = g.A, g.B, g.C  # c = I, D = 0: the plant outputs its state
    b_u, b_d = b[:, 0:2], b[:, 2:4]
    ak, bk, ck, dk = k.A, k.B, k.C, k.D
    n, nk = a.shape[0], ak.shape[0]
    a_cl = np.block([[a + b_u @ dk @ c, b_u @ ck], [bk @ c, ak]])
    b_cl = np.vstack([b_d, np.zeros((nk, 2))])
    c_e = np.hstack([c[0:2], np.zeros((2, nk))])
    c_u = np.hstack([dk @ c, ck])
    closed = control.ss(
        a_cl, b_cl, np.vstack([c_e, c_u]), np.zeros((4, 2)),
        states=[*g.state_labels, *k.state_labels], inputs=list(_D),
        outputs=["e[0]", "e[1]", *_U], name=f"{name}_closed_loop")
    # L = -K G_u: the plant driven at its input, the controller's output negated.
    a_l = np.block([[a, np.zeros((n, nk))], [bk @ c, ak]])
    b_l = np.vstack([b_u, np.zeros((nk, 2))])
    c_l = -np.hstack([dk @ c, ck])
    loop = control.ss(a_l, b_l, c_l, np.zeros((2, 2)),
                      states=[*g.state_labels, *k.state_labels],
                      inputs=["u_in[0]", "u_in[1]"], outputs=["u_out[0]", "u_out[1]"],
                      name=f"{name}_loop")
    return g, closed, loop


def system_loop(system, plant=None, *, operating_point=None, state=None) -> LinearLoop:
    """The linearised loop of a user's python-control controller around the plant.

    An LTI controller (``StateSpace``, ``TransferFunction``) is taken as it is; a
    nonlinear one is linearised by :func:`control.linearize` at the stated operating
    point. In both cases the loop is regulation about a zero reference: the inputs
    ``qd``, ``dqd``, ``ddqd`` are zero (as for :func:`linear_loop`), and only the
    columns of ``q``, ``dq`` act.

    Parameters
    ----------
    system : control.NonlinearIOSystem, control.StateSpace or control.TransferFunction
        The controller, with the signal names of :func:`gyroctl.systems.closed_loop`.
    plant : PhysicalParameters or DimensionlessParameters, optional
        The plant (default: the paper's gyroscope).
    operating_point : dict, optional
        Input signal -> value at which to linearise a nonlinear controller (default:
        every input zero, ``omega_z`` the plant's).
    state : array_like, optional
        The controller's state at the operating point (default zero).

    Returns
    -------
    LinearLoop
        With ``design = None`` and a ``description`` of the linearisation.

    Raises
    ------
    ParameterError
        For signal names :func:`gyroctl.systems.as_system_controller` refuses.
    """
    from gyroctl.parameters import PAPER_DIMENSIONLESS
    from gyroctl.systems import as_system_controller

    ext = as_system_controller(system)
    sys = ext.system
    p = PAPER_DIMENSIONLESS if plant is None else as_dimensionless(plant)
    point = {"omega_z": p.omega_z, **(operating_point or {})}
    if isinstance(sys, control.StateSpace):
        lin = sys
        text = "LTI controller, as given; regulation about qd = 0"
    else:
        u_eq = [float(point.get(n, 0.0)) for n in sys.input_labels]
        x_eq = np.zeros(sys.nstates) if state is None else np.asarray(state, dtype=float)
        lin = control.linearize(sys, x_eq, u_eq)
        text = ("control.linearize at " + ", ".join(f"{n} = {v:g}" for n, v in
                zip(sys.input_labels, u_eq, strict=True)) + "; regulation about qd = 0")
    inputs = list(sys.input_labels)
    rows = [list(sys.output_labels).index(n) for n in _U]
    b_y = np.zeros((lin.nstates, 4))
    d_y = np.zeros((2, 4))
    for j, name in enumerate(_Y):
        if name in inputs:
            col = inputs.index(name)
            b_y[:, j] = np.asarray(lin.B)[:, col]
            d_y[:, j] = np.asarray(lin.D)[rows, col]
    k = control.ss(lin.A, b_y, np.asarray(lin.C)[rows], d_y,
                   states=[f"xc[{i}]" for i in range(lin.nstates)], inputs=list(_Y),
                   outputs=list(_U), name=ext.name)
    g, closed, loop = _close(k, p, ext.name)
    return LinearLoop(None, p, None, k, g, closed, loop, description=text)


def design_loops(
    design: ControllerDesign,
    plant: PhysicalParameters | DimensionlessParameters | None = None,
    *,
    boundary_layer: float | None = None,
    kinds: Sequence[str] = PAPER_KINDS,
) -> dict[str, LinearLoop]:
    """The linearised loops of several kinds with the same gains.

    Parameters
    ----------
    design : ControllerDesign
        Gains and nominal model, applied to each of ``kinds``
        (:meth:`~gyroctl.laws.ControllerDesign.for_kind`).
    plant : PhysicalParameters or DimensionlessParameters, optional
        The true plant (default ``design.model``, else the paper's).
    boundary_layer : float, optional
        ``phi`` of the switching term's linear form [surface units].
    kinds : sequence of str, optional
        Default: the paper's three.

    Returns
    -------
    dict
        Kind -> :class:`LinearLoop`.
    """
    return {k: linear_loop(design.for_kind(k), plant, boundary_layer=boundary_layer)
            for k in kinds}
