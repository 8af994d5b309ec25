"""The rate readout: ``Omega_z`` from a closed loop's signals, for any controller.

Eq. (4), ``q'' = u + d - (D + 2 Omega) q' - K q``, holds over every step
``[t_k, t_k+1]`` of a run in its averaged form: with ``u_k`` the control the step
applied (:attr:`gyroctl.engine.EngineRun.applied_control`), ``dq_k+1 - dq_k`` the
velocity change and bars the step's means of ``q`` and ``q'`` as the integrator applied
them (RK4: the weighted mean of its stages, 1/6, 1/3, 1/3, 1/6; so the equation holds
to rounding, whatever the law does within the step),

    y_k = (dq_k+1 - dq_k) / h + D_n qbar'_k + K_n qbar_k - u_k = omega_z phi_k + d_k,
    phi_k = 2 [qbar'_1, -qbar'_0]_k,

the rate-free nominal terms equal the Coriolis regressor ``phi`` times the rate, plus
the disturbance. The readout is their least-squares fit over a sliding window of the
``n_w = T_w / h`` steps before ``t``::

    omega_z_readout(t) = sum(phi_k . y_k) / sum(|phi_k|^2).

It holds for every law, the paper's included: ``u`` already carries whatever the law
does about the Coriolis term (an estimate ``Gamma_hat`` cancels it, or not), and the
readout reads what the plant needed (do not add ``Gamma_hat`` back). Assumptions: the
nominal ``D_n``, ``K_n`` are the true ones (an error enters as a bias, the correlation
of ``q``, ``q'`` with ``phi``), the disturbance is zero-mean and white (its average
over the window is the readout's noise, about ``sigma_d / (|phi| sqrt(n_w))``), the
rate is slow against the window, and the motion excites ``phi`` (before it does the
readout is 0). IEEE Std 1431-2004, Annex B, reads the rate of a force-rebalance gyro
the same way, from the control effort that cancels the Coriolis force.

Why the measured acceleration and the applied control, not ``qd''`` and ``u(t_k)``:
with the paper's hard switching, ``u`` changes within a step, and on the default
scenario the readout from ``qd''`` and ``u(t_k)`` was off by up to 0.75 under
BPIDGSMC; this form holds to rounding and reads the true rate to 2e-15 for every
built-in kind without disturbance, and is unbiased under a white disturbance
(``qd''`` is not: ``e''`` correlates with ``phi``).
"""

from __future__ import annotations

import numpy as np

from gyroctl.spec import SPEC, record

__all__ = ["Readout", "rate_readout"]


@record(SPEC, "readout")
class Readout:
    """The rate readout's settings (the ``[readout]`` table).

    {parameters}
    """


def rate_readout(t, dq, applied_state, applied_control, nominal, window: float) -> np.ndarray:
    """The sliding-window least-squares rate readout (see the module docstring).

    Parameters
    ----------
    t : numpy.ndarray
        Times ``t_k = k h`` [-], equally spaced.
    dq : numpy.ndarray
        ``(2, len(t))``: velocities at ``t_k`` [-].
    applied_state : numpy.ndarray
        ``(4, len(t))``: the step means of ``q``, ``q'`` [-] (the last entry unused).
    applied_control : numpy.ndarray
        ``(2, len(t))``: the control each step applied [-] (the last entry unused).
    nominal : DimensionlessParameters
        The nominal model: its damping ``D_n`` and stiffness ``K_n`` (not its rate).
    window : float
        Window length ``T_w`` [-]; before ``t = T_w`` the window is ``[0, t]``.

    Returns
    -------
    numpy.ndarray
        ``omega_z_readout`` at each ``t_k``, from the steps before it, ``(len(t),)``;
        0 at ``t_0`` [-].
    """
    out = np.zeros(t.size)
    if t.size < 2:
        return out
    h = (t[-1] - t[0]) / (t.size - 1)
    q_mean = applied_state[0:2, :-1]
    dq_mean = applied_state[2:4, :-1]
    y = ((dq[:, 1:] - dq[:, :-1]) / h + nominal.damping @ dq_mean
         + nominal.stiffness @ q_mean - applied_control[:, :-1])
    phi = 2.0 * np.vstack([dq_mean[1], -dq_mean[0]])
    num = np.concatenate([[0.0], np.cumsum((phi * y).sum(axis=0))])
    den = np.concatenate([[0.0], np.cumsum((phi * phi).sum(axis=0))])
    width = max(round(window / h), 1)
    k = np.arange(1, t.size)  # t_k sees steps max(k - width, 0) .. k - 1
    lo = np.maximum(k - width, 0)
    n, d = num[k] - num[lo], den[k] - den[lo]
    ok = d > 0
    out[1:][ok] = n[ok] / d[ok]
    return out
