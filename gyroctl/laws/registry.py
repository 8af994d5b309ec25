"""The registry of controller kinds: what the rest of gyroctl knows about a kind.

A controller kind is declared in the specs (:data:`gyroctl.spec.CONTROLLER_KINDS`: its
name, label and the keys it uses) and implemented by one law module, which defines a
:class:`ControllerKind` named ``KIND``: the compiled law, the layouts of its
parameter and state vectors, how a design fills them, and its linearisation. The
systems, the engine, the simulations, the linear analysis, the plots and the checks
look a kind up here (:func:`get`) and never by name.

Adding a kind, step by step (see the developer guide):

1. declare its new keys and its :class:`~gyroctl.spec.Variant` in
   :mod:`gyroctl.spec.declarations` (or, for a kind outside gyroctl, call
   ``SPEC.register("controller.kind", Variant(..., runtime="module:KIND"))``);
2. write the law module with its ``KIND``;
3. test it.
"""

from __future__ import annotations

import abc

import numpy as np

from gyroctl.errors import ParameterError
from gyroctl.laws.layout import Layout
from gyroctl.spec import SPEC, controller_kinds

__all__ = ["ControllerKind", "get", "kinds", "label"]


class ControllerKind(abc.ABC):
    """A controller kind: its law and how a :class:`~gyroctl.laws.ControllerDesign`
    becomes the law's vectors.

    Subclasses implement the abstract methods below; the attributes describe the kind to the
    analysis and the metrics.

    Parameters
    ----------
    name : str
        The kind (as in ``[controller] kind``).
    law : callable
        The compiled law (:data:`gyroctl._numba.LAW_SIGNATURE`).
    output_names : tuple of str
        The law's outputs besides ``u``.
    estimate : {"model", "rbf", "none"}
        How the law estimates ``Gamma(X)``: the nominal model, an RBF network, or not.
    switching : {"fixed", "fuzzy", "none"}
        Its switching term: ``rho S / max(|S|, phi)``, the adaptive fuzzy term, or none.
    linearisation : str or None
        How :meth:`linear_controller` linearises the law (written in ``analysis.json``).
    surface : bool
        Whether the law slides on the paper's PID surface (17), so that the surface
        checks apply (``c1``, ``lambda1``, ``lambda2``).
    """

    def __init__(self, name: str, law, output_names: tuple[str, ...], *,
                 estimate: str = "none", switching: str = "none",
                 linearisation: str | None = None, surface: bool = False):
        self.name = name
        self.law = law
        self.output_names = tuple(output_names)
        self.estimate = estimate
        self.switching = switching
        self.linearisation = linearisation
        self.surface = surface

    def __repr__(self) -> str:
        return f"<ControllerKind {self.name}>"

    @property
    def label(self) -> str:
        """Display name (``"NBPIDGSMFC"``), from the spec."""
        return label(self.name)

    @property
    def keys(self) -> tuple[str, ...]:
        """The ``[controller]`` keys this kind uses (besides ``kind``), from the spec."""
        uses = SPEC.variant("controller.kind", self.name).uses
        return tuple(d.split(".", 1)[1] for d in uses if d.startswith("controller."))

    @abc.abstractmethod
    def parameter_layout(self, design) -> Layout:
        """Layout of the packed parameter vector ``p`` for ``design``.

        Parameters
        ----------
        design : ControllerDesign
            The gains (the sizes of some blocks depend on them, ``rbf_grid`` say).

        Returns
        -------
        Layout
        """

    @abc.abstractmethod
    def state_layout(self, design) -> Layout:
        """Layout of the controller state ``xc`` for ``design``.

        Parameters
        ----------
        design : ControllerDesign
            The gains.

        Returns
        -------
        Layout
        """

    @abc.abstractmethod
    def pack(self, design, *, nominal, x0, r0) -> np.ndarray:
        """The parameter vector ``p`` of the law.

        Parameters
        ----------
        design : ControllerDesign
            The gains.
        nominal : DimensionlessParameters
            The nominal model the controller uses.
        x0 : numpy.ndarray
            Initial plant state [-] (for terms fixed by the initial condition).
        r0 : numpy.ndarray
            Reference at ``t = 0`` (``qd, dqd, ddqd``) [-].

        Returns
        -------
        numpy.ndarray
            Of length ``parameter_layout(design).size``.
        """

    def initial_state(self, design) -> np.ndarray:
        """Initial controller state ``xc(0)`` (default: zeros).

        Parameters
        ----------
        design : ControllerDesign
            The gains.

        Returns
        -------
        numpy.ndarray
            Of length ``state_layout(design).size`` [-].
        """
        return np.zeros(self.state_layout(design).size)

    def linear_controller(self, design, nominal, boundary_layer):
        """The law linearised about a zero reference: ``(A, B, C, D, state_names)``.

        Inputs ``q[0], q[1], dq[0], dq[1]``, outputs ``u[0], u[1]``. ``None`` when the
        kind has no linearisation.

        Parameters
        ----------
        design : ControllerDesign
            The gains.
        nominal : DimensionlessParameters
            The nominal model the controller uses.
        boundary_layer : float
            Width ``phi`` of the linearised switching term ``rho S / phi``
            [surface units].

        Returns
        -------
        tuple or None
            ``(A, B, C, D, state_names)``: four numpy arrays and a tuple of str.
        """
        return None


def kinds() -> tuple[str, ...]:
    """The registered controller kinds, in registration order."""
    return controller_kinds()


def label(kind: str) -> str:
    """The display name of a kind (``"BPIDGSMC"``); the kind itself if unknown.

    Parameters
    ----------
    kind : str
        The kind (``"bpidgsmc"``).

    Returns
    -------
    str
    """
    variants = SPEC.selectors["controller.kind"].variants
    return variants[kind].label if kind in variants else kind


def get(kind: str) -> ControllerKind:
    """The :class:`ControllerKind` of a registered kind.

    Parameters
    ----------
    kind : str
        The kind (``"nbpidgsmfc"``).

    Returns
    -------
    ControllerKind

    Raises
    ------
    ParameterError
        For an unknown kind, listing the known ones.
    """
    variants = SPEC.selectors["controller.kind"].variants
    if not isinstance(kind, str) or kind not in variants:
        raise ParameterError("kind", kind, "be one of " + ", ".join(variants))
    obj = variants[kind].load()
    if not isinstance(obj, ControllerKind) or obj.name != kind:
        raise TypeError(f"{variants[kind].runtime} is not the ControllerKind of {kind!r}")
    return obj
