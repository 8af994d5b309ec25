"""Figures: the only module of gyroctl that imports matplotlib.

Each function draws one figure of the paper's Sec. IV from
:class:`~gyroctl.simulate.ClosedLoopResponse` objects and returns the
:class:`matplotlib.figure.Figure`; :func:`save` writes it as PNG and closes it.
Time axes are dimensionless (``t* = omega0 t``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt
import numpy as np

__all__ = [
    "plot_control",
    "plot_estimate",
    "plot_fuzzy_parameters",
    "plot_memberships",
    "plot_surfaces",
    "plot_tracking",
    "plot_tracking_errors",
    "save",
]

_AXES = ("x", "y")
_LABELS = {"bpidgsmc": "BPIDGSMC", "nbpidgsmc": "NBPIDGSMC", "nbpidgsmfc": "NBPIDGSMFC"}


def _label(name: str) -> str:
    return _LABELS.get(name, name)


def _figure(title: str, rows: int = 2):
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 2.6 * rows), sharex=True,
                             layout="constrained")
    fig.suptitle(title, fontsize=11)
    return fig, np.atleast_1d(axes)


def save(fig, path: str | Path, *, dpi: int = 110) -> Path:
    """Write ``fig`` as PNG and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or pathlib.Path
        Destination.
    dpi : int, optional
        Resolution.

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_memberships(centres=(-10.0, 0.0, 10.0), width: float = 5.0, *,
                     normalised: bool = True, title: str = "Fig. 4: membership functions"):
    """Fig. 4: the Gaussian memberships NM, ZO, PM of the fuzzy switching term.

    Parameters
    ----------
    centres : sequence of 3 floats
        Centres [surface units] (paper: -10, 0, 10).
    width : float
        Width of ``exp(-((S - c) / width)^2)`` [surface units] (paper: 5).
    normalised : bool
        Also draw the normalised basis ``psi`` used by the law (dashed).
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    s = np.linspace(min(centres) - 3 * width, max(centres) + 3 * width, 801)
    mu = np.array([np.exp(-(((s - c) / width) ** 2)) for c in centres])
    fig, (ax,) = _figure(title, rows=1)
    for m, name in zip(mu, ("NM", "ZO", "PM"), strict=True):
        ax.plot(s, m, label=rf"$\mu_{{{name}}}$")
    if normalised:
        psi = mu / mu.sum(axis=0)
        for p, name in zip(psi, ("NM", "ZO", "PM"), strict=True):
            ax.plot(s, p, "--", lw=0.9, label=rf"$\psi_{{{name}}}$ (normalised)")
    ax.set_xlabel("S")
    ax.set_ylabel("membership")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    return fig


def plot_tracking(resp, *, title: str | None = None):
    """Fig. 5: position tracking of both axes, ``q`` against ``qd``.

    Parameters
    ----------
    resp : ClosedLoopResponse
        A closed-loop response.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(title or f"Fig. 5: position tracking, {_label(resp.controller_name)}")
    for i, ax in enumerate(axes):
        ax.plot(resp.time, resp.signal(f"qd[{i}]"), "k--", lw=1.2, label="reference")
        ax.plot(resp.time, resp.signal(f"q[{i}]"), lw=0.9, label="gyroscope")
        ax.set_ylabel(f"{_AXES[i]} [q0]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [dimensionless]")
    return fig


def plot_tracking_errors(responses, *, title: str = "Fig. 6: position tracking errors"):
    """Fig. 6: tracking errors ``e = q - qd`` of several controllers.

    Parameters
    ----------
    responses : sequence of ClosedLoopResponse
        The responses to compare.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(title)
    for resp in responses:
        for i, ax in enumerate(axes):
            ax.plot(resp.time, resp.signal(f"e[{i}]"), lw=0.8,
                    label=_label(resp.controller_name))
    for i, ax in enumerate(axes):
        ax.set_ylabel(f"e_{_AXES[i]} [q0]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [dimensionless]")
    return fig


def plot_control(resp, *, title: str | None = None):
    """Fig. 7 / Fig. 8: the control inputs of both axes.

    Parameters
    ----------
    resp : ClosedLoopResponse
        A closed-loop response.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    step = resp.settings.step
    fig, axes = _figure(title or f"control inputs, {_label(resp.controller_name)} "
                                 f"(RK4, h = {step:g})")
    for i, ax in enumerate(axes):
        ax.plot(resp.time, resp.signal(f"u[{i}]"), lw=0.5)
        ax.set_ylabel(f"u_{_AXES[i]} [force units]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [dimensionless]")
    return fig


def plot_surfaces(responses, *, title: str = "Fig. 9: sliding surfaces"):
    """Fig. 9: the sliding surfaces ``S`` of several controllers.

    Parameters
    ----------
    responses : sequence of ClosedLoopResponse
        The responses to compare.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(title)
    for resp in responses:
        for i, ax in enumerate(axes):
            ax.plot(resp.time, resp.signal(f"s[{i}]"), lw=0.7,
                    label=_label(resp.controller_name))
    for i, ax in enumerate(axes):
        ax.set_ylabel(f"S_{_AXES[i]}")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [dimensionless]")
    return fig


def plot_estimate(resp, *, title: str | None = None):
    """Fig. 10: the unknown dynamics ``Gamma(X)`` and its RBF estimate.

    Parameters
    ----------
    resp : ClosedLoopResponse
        A response of a controller with an RBF estimate.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(title or "Fig. 10: Gamma(X) and its RBF estimate, "
                                 f"{_label(resp.controller_name)}")
    for i, ax in enumerate(axes):
        ax.plot(resp.time, resp.signal(f"gamma[{i}]"), "k", lw=1.0, label="Gamma(X)")
        ax.plot(resp.time, resp.signal(f"gamma_hat[{i}]"), lw=0.7, label="RBF estimate")
        ax.set_ylabel(f"Gamma_{_AXES[i]} [force units]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [dimensionless]")
    return fig


def plot_fuzzy_parameters(resp, *, title: str | None = None):
    """Fig. 11: the adaptive fuzzy parameters ``theta_hat``.

    Parameters
    ----------
    resp : ClosedLoopResponse
        A response of NBPIDGSMFC.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(title or "Fig. 11: fuzzy parameters theta_hat, "
                                 f"{_label(resp.controller_name)}")
    theta = resp.controller_states[-6:]
    for i, ax in enumerate(axes):
        for m, name in enumerate(("NM", "ZO", "PM")):
            ax.plot(resp.controller_times, theta[3 * i + m], lw=0.9,
                    label=f"theta_{_AXES[i]},{name}")
        ax.set_ylabel(f"theta_hat ({_AXES[i]})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center right")
    axes[-1].set_xlabel("t [dimensionless]")
    return fig
