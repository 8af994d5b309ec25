"""Figures: the only module of gyroctl that imports matplotlib.

Each function draws one figure of the paper's Sec. IV from
:class:`~gyroctl.simulation.ClosedLoopResponse` objects and returns the
:class:`matplotlib.figure.Figure`; :func:`save` writes it as PNG and closes it.
Time axes are dimensionless (``t* = omega0 t``).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt
import numpy as np

__all__ = [
    "plot_comparison_bars",
    "plot_comparison_overlays",
    "plot_control",
    "plot_disk_margins",
    "plot_estimate",
    "plot_fuzzy_parameters",
    "plot_gain_map",
    "plot_margin_distributions",
    "plot_memberships",
    "plot_plant_bode",
    "plot_pole_migration",
    "plot_singular_values",
    "plot_surfaces",
    "plot_tracking",
    "plot_tracking_errors",
]

_AXES = ("x", "y")
def _label(name: str) -> str:
    """Display name of a controller kind (from the spec); other names as they are."""
    from gyroctl.laws.registry import label

    return label(name)


def _figure(title: str, rows: int = 2):
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 2.6 * rows), sharex=True,
                             layout="constrained")
    fig.suptitle(title, fontsize=11)
    return fig, np.atleast_1d(axes)


def _compare(responses, signal: str, ylabel: str, title: str):
    """One signal of several responses, both axes, one line per controller."""
    fig, axes = _figure(title)
    for resp in responses:
        for i, ax in enumerate(axes):
            ax.plot(resp.time, resp.signal(f"{signal}[{i}]"), lw=0.8,
                    label=_label(resp.controller_name))
    for i, ax in enumerate(axes):
        ax.set_ylabel(ylabel.format(axis=_AXES[i]))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [dimensionless]")
    return fig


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
    return _compare(responses, "e", "e_{axis} [q0]", title)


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
                                 f"({resp.settings.method.upper()}, h = {step:g})")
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
    return _compare(responses, "s", "S_{axis}", title)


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


# -- frequency analysis (gyroctl analyze) ------------------------------------------------

__all__ += [
    "plot_disk_margins",
    "plot_margin_distributions",
    "plot_plant_bode",
    "plot_pole_migration",
    "plot_singular_values",
]


def plot_plant_bode(response, *, title: str = "Gyroscope u -> q (resonance-aware grid)"):
    """Bode plot of the plant's 2x2 ``u -> q``, drawn by :func:`control.bode_plot`.

    Parameters
    ----------
    response : control.FrequencyResponseData
        The plant's response on a resonance-aware grid
        (:attr:`gyroctl.analysis.PlantAnalysis.response`); frequencies in rad per time
        unit.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import control

    plt.figure(figsize=(9.0, 6.5))  # bode_plot draws into the current (empty) figure
    cplt = control.bode_plot(response, title=title)
    for ax in cplt.axes[-1, :]:
        ax.set_xlabel("omega [rad per time unit]")
    return cplt.figure


def plot_singular_values(plant, loops, *, title: str = "Singular values"):
    """Singular values of the plant, and ``sigma_max`` of ``S`` and ``T`` of each loop.

    Parameters
    ----------
    plant : gyroctl.analysis.PlantAnalysis
        Gives ``omega`` [rad per time unit] and ``singular_values`` [-].
    loops : dict
        Kind -> :class:`gyroctl.analysis.LoopAnalysis`.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0), layout="constrained")
    fig.suptitle(title, fontsize=11)
    ax = axes[0]
    for k, sv in enumerate(plant.singular_values):
        ax.loglog(plant.omega, sv, lw=0.9, label=f"sigma_{k + 1}(G)")
    ax.set_title("plant u -> q", fontsize=9)
    ax.set_xlabel("omega [rad per time unit]")
    ax.set_ylabel("singular value [-]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax = axes[1]
    for kind, a in loops.items():
        line, = ax.loglog(a.omega, a.sensitivity, lw=0.9,
                          label=f"S, {_label(kind)}" + ("" if a.stable else " (unstable)"))
        ax.loglog(a.omega, a.complementary_sensitivity, lw=0.9, ls="--",
                  color=line.get_color(), label=f"T, {_label(kind)}")
    ax.axhline(1 / np.sqrt(2), color="k", lw=0.6, ls=":", label="-3 dB")
    ax.set_title("sigma_max of S = (I + L)^-1 and T = I - S (plant input)", fontsize=9)
    ax.set_xlabel("omega [rad per time unit]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return fig


def plot_disk_margins(loops, *, title: str = "Disk margin (balanced) against frequency"):
    """The MIMO disk margin ``alpha(omega)`` of each stable loop.

    Parameters
    ----------
    loops : dict
        Kind -> :class:`gyroctl.analysis.LoopAnalysis`; an unstable loop has no margin
        and is named in the legend only.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(7.5, 4.0), layout="constrained")
    fig.suptitle(title, fontsize=11)
    for kind, a in loops.items():
        if a.disk is None:
            ax.plot([], [], " ", label=f"{_label(kind)}: unstable, no margin")
            continue
        line, = ax.semilogx(a.disk.omega, a.disk.alphas, lw=0.9,
                            label=f"{_label(kind)}: alpha = {a.disk.alpha:.3g}")
        ax.plot(a.disk.frequency, a.disk.alpha, "o", color=line.get_color(), ms=4)
    ax.set_xlabel("omega [rad per time unit]")
    ax.set_ylabel("disk margin alpha [-]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def plot_pole_migration(migration, *, title: str = "Plant poles against omega_z"):
    """How the plant's poles move with the angular rate: loci and natural frequencies.

    Parameters
    ----------
    migration : dict
        From :func:`gyroctl.analysis.pole_migration`.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rates = np.asarray(migration["omega_z"], dtype=float)
    poles = np.asarray(migration["poles"], dtype=float)  # (rates, 4, 2), sorted by Im
    fig, axes = plt.subplots(1, 3, figsize=(12.0, 3.8), layout="constrained")
    fig.suptitle(title, fontsize=11)
    # Sorted by imaginary part, columns 2 and 3 are the two upper-half-plane poles.
    for ax, col, name in ((axes[0], 2, "lower mode"), (axes[1], 3, "upper mode")):
        sc = ax.scatter(poles[:, col, 0], poles[:, col, 1], c=rates, s=14, cmap="viridis")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("Re p [rad per time unit]")
        ax.grid(alpha=0.3)
        ax.ticklabel_format(useOffset=False)
    axes[0].set_ylabel("Im p [rad per time unit]")
    fig.colorbar(sc, ax=axes[1], label="omega_z [-]")
    ax = axes[2]
    for name in ("drive", "sense"):
        ax.plot(rates, migration[name]["natural_frequency"], "o-", ms=3, lw=0.9,
                label=name)
    ax.set_xlabel("omega_z [-]")
    ax.set_ylabel("natural frequency [rad per time unit]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_margin_distributions(result, *, title: str | None = None):
    """Histograms of the disk margin and of ``||e/d||_inf`` over the uncertain samples.

    Parameters
    ----------
    result : gyroctl.analysis.uncertainty.UncertaintyResult
        The sampled loops; unstable samples have no margin and are counted in the
        panel titles.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    kinds = result.kinds
    fig, axes = plt.subplots(2, len(kinds), figsize=(3.6 * len(kinds), 5.2),
                             layout="constrained", squeeze=False)
    fig.suptitle(title or f"Over {result.count} sampled plants (random and vertices)",
                 fontsize=11)
    for col, kind in enumerate(kinds):
        ok = result.stable[kind]
        axes[0, col].set_title(f"{_label(kind)}: {int((~ok).sum())} unstable", fontsize=9)
        for row, values, xlabel in ((0, result.disk_margin[kind][ok], "disk margin [-]"),
                                    (1, result.hinf_d_to_e[kind][ok], "||e / d||_inf [-]")):
            ax = axes[row, col]
            if values.size:
                ax.hist(values, bins=25, color=f"C{col}", alpha=0.8)
                ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4),
                                    useOffset=False)
            else:
                ax.text(0.5, 0.5, "no stable sample", ha="center", va="center",
                        transform=ax.transAxes)
            ax.set_xlabel(xlabel)
            ax.grid(alpha=0.3)
        axes[0, col].set_ylabel("samples")
        axes[1, col].set_ylabel("samples")
    return fig


# The Okabe-Ito palette: distinguishable with every common colour-vision deficiency.
_PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
_VERDICT_COLOURS = {"feasible": "#009E73", "infeasible": "#D55E00", "unverified": "#E69F00",
                    "solver_error": "#CC79A7", "invalid": "#999999"}


def plot_gain_map(gmap, *, decay_rate: float | None = None,
                  title: str | None = None):
    """The verdict of ``check-gains`` over a gain map, the surface decay rate, the bound.

    Left: the verdict at each grid point (every check that applies, as in
    ``gyroctl check-gains``), with contours of the certifiable surface decay rate and
    the required rate drawn thick. Right: the certified H-infinity bound ``d -> e`` of
    the linearised loop. The design the map varies is marked on both.

    Parameters
    ----------
    gmap : gyroctl.analysis.GainMap
        The map.
    decay_rate : float, optional
        Required decay rate, drawn as a thick contour [1 per time unit].
    title : str, optional
        Figure title (default: names the gains and the checks).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    fig.suptitle(title or f"Gain map over {gmap.x_gain} and {gmap.y_gain}: "
                 f"{', '.join(gmap.checks)}", fontsize=10)
    xx, yy = np.meshgrid(gmap.x, gmap.y)
    names = list(_VERDICT_COLOURS)
    codes = np.vectorize(lambda v: names.index(v.split(" ")[0]) if v.split(" ")[0]
                         in names else names.index("invalid"))(gmap.status)
    d0 = (getattr(gmap.design, gmap.x_gain), getattr(gmap.design, gmap.y_gain))
    design_label = f"design ({gmap.x_gain} = {d0[0]:g}, {gmap.y_gain} = {d0[1]:g})"
    ax = axes[0]
    ax.pcolormesh(xx, yy, codes, cmap=ListedColormap(list(_VERDICT_COLOURS.values())),
                  vmin=-0.5, vmax=len(names) - 0.5, shading="nearest")
    handles = [Patch(color=_VERDICT_COLOURS[n], label=n) for n in names
               if (codes == names.index(n)).any()]
    rate = gmap.check_value.get("surface_decay")
    if rate is not None and np.isfinite(rate).sum() >= 4 and gmap.x.size > 1 \
            and gmap.y.size > 1:
        cs = ax.contour(xx, yy, rate, colors="k", linewidths=0.6)
        ax.clabel(cs, fontsize=7)
        handles.append(Line2D([], [], color="k", lw=0.6,
                              label="certifiable surface decay rate [1/time unit]"))
        if decay_rate is not None and np.nanmin(rate) < decay_rate < np.nanmax(rate):
            ax.contour(xx, yy, rate, levels=[decay_rate], colors="#0072B2", linewidths=2.2)
            handles.append(Line2D([], [], color="#0072B2", lw=2.2,
                                  label=f"required decay rate {decay_rate:g}"))
    ax.plot(*d0, marker="*", ms=14, mec="k", mfc="w", ls="none")
    handles.append(Line2D([], [], marker="*", ms=12, mec="k", mfc="w", ls="none",
                          label=design_label))
    ax.set_xlabel(f"{gmap.x_gain} [{_gain_unit(gmap.x_gain)}]")
    ax.set_ylabel(f"{gmap.y_gain} [{_gain_unit(gmap.y_gain)}]")
    ax.set_title("verdict of check-gains at each point", fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="upper center", ncol=2,
              bbox_to_anchor=(0.5, -0.14), borderaxespad=0)
    ax = axes[1]
    bound = gmap.check_value.get("hinf_bound", np.full(xx.shape, np.nan))
    with np.errstate(divide="ignore", invalid="ignore"):
        mesh = ax.pcolormesh(xx, yy, np.log10(bound), shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="log10 of the H-inf bound d -> e [-]")
    ax.plot(*d0, marker="*", ms=14, mec="k", mfc="w", ls="none")
    ax.set_xlabel(f"{gmap.x_gain} [{_gain_unit(gmap.x_gain)}]")
    ax.set_ylabel(f"{gmap.y_gain} [{_gain_unit(gmap.y_gain)}]")
    ax.set_title("H-infinity bound of the linearised loop (star: the design; blank: "
                 "none certified)", fontsize=9)
    return fig


def _gain_unit(key: str) -> str:
    """The unit of a ``[controller]`` gain, from the spec."""
    from gyroctl.spec import SPEC

    return SPEC.param(f"controller.{key}").unit or "-"


def plot_comparison_overlays(examples: dict, signal: str = "e", *,
                             title: str | None = None):
    """The same signal of several controllers, overlaid (run 0 of a comparison).

    Parameters
    ----------
    examples : dict
        Controller name -> :class:`~gyroctl.simulation.ClosedLoopResponse`.
    signal : {"e", "u"}
        The tracking error or the control.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    unit = "q0" if signal == "e" else "m omega0^2 q0"
    name = "tracking error" if signal == "e" else "control"
    return _compare(list(examples.values()), signal, f"{signal}_{{axis}} [{unit}]",
                    title or f"{name}, run 0 of each controller")


def plot_comparison_bars(comparison, metric: str = "rms_error", *,
                         title: str | None = None):
    """A metric of each controller as bars with their 95 % intervals, per axis.

    Parameters
    ----------
    comparison : gyroctl.studies.compare.Comparison
        The comparison.
    metric : str
        One of :data:`gyroctl.studies.compare.STATISTICS`.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(7.5, 3.4), layout="constrained")
    names = comparison.names
    x = np.arange(len(names))
    for k, axis in enumerate("xy"):
        mean = np.array([np.nan if r[f"{metric}_{axis}_mean"] is None
                         else r[f"{metric}_{axis}_mean"] for r in comparison.rows])
        low = np.array([np.nan if r[f"{metric}_{axis}_low"] is None
                        else r[f"{metric}_{axis}_low"] for r in comparison.rows])
        high = np.array([np.nan if r[f"{metric}_{axis}_high"] is None
                         else r[f"{metric}_{axis}_high"] for r in comparison.rows])
        err = np.vstack([mean - low, high - mean])
        ax.bar(x + (k - 0.5) * 0.38, mean, 0.36, yerr=np.nan_to_num(err), capsize=3,
               color=_PALETTE[k], label=f"{axis} axis (mean, 95 % interval)")
    ax.set_xticks(x, [_label(n) for n in names], fontsize=8, rotation=25, ha="right")
    ax.set_yscale("log")
    unit = {"rms_error": "q0", "chattering_index": "force units per time unit",
            "reaching_time": "time units"}.get(metric, "m omega0^2 q0")
    ax.set_ylabel(f"{metric} [{unit}]")
    ax.set_title(title or f"{metric} over {comparison.runs + comparison.uncertain} runs",
                 fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


# -- the rate sensor's datasheet (gyroctl rate) ------------------------------------------
def plot_allan(sheet, *, title: str | None = None):
    """The Allan deviation of the rate record, the averaged model, the reading points.

    Parameters
    ----------
    sheet : gyroctl.studies.rate.Datasheet
        The datasheet.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    a, v = sheet.allan, sheet.values
    fig, ax = plt.subplots(figsize=(7.5, 4.8), constrained_layout=True)
    ax.loglog(a["taus"], a["adev"], "o-", color=_PALETTE[0], ms=3,
              label=f"simulation ({sheet.output})")
    ax.loglog(a["model_taus"], a["model_adev"], "-", color=_PALETTE[2], lw=1,
              label="averaged model")
    if a["arw"] is not None:
        t = a["taus"][a["white"]]
        ax.loglog(t, a["arw"] / np.sqrt(t), "--", color=_PALETTE[1],
                  label=f"-1/2 fit: N = {a['arw']:.3g}")
    if v["arw_predicted"]:
        t = a["model_taus"]
        ax.loglog(t, v["arw_predicted"] / np.sqrt(t), ":", color="k", lw=1,
                  label=f"predicted: N = {v['arw_predicted']:.3g}")
    k = a["min_index"]
    ax.plot(a["model_taus"][k], a["model_adev"][k], "s", color=_PALETTE[3],
            label=f"minimum {a['model_adev'][k]:.3g}: bias instability "
                  f"{v['bias_instability']:.3g} (= min / 0.664)")
    if sheet.settings.get("record_s"):
        one_s = sheet.settings["record"] / sheet.settings["record_s"]  # time units in 1 s
        ax.axvline(one_s, color="0.5", lw=0.8, ls="--")
        if a["arw"] is not None:
            ax.plot(one_s, a["arw"] / np.sqrt(one_s), "D", color=_PALETTE[1],
                    label="ARW read at tau = 1 s")
    ax.set_xlabel("cluster time tau [time units]")
    ax.set_ylabel("Allan deviation of the rate [-]")
    ax.set_title(title or f"{sheet.kind}: Allan deviation of the zero-rate output")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_scale_factor(sheet, *, title: str | None = None):
    """The scale-factor sweep: output against input, and the residual of the fit.

    Parameters
    ----------
    sheet : gyroctl.studies.rate.Datasheet
        The datasheet.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    r, y = sheet.sweep["rates"], sheet.sweep["outputs"]
    sf = sheet.values["scale_factor"]
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True,
                                  constrained_layout=True)
    ax.plot(r, y, "o", color=_PALETTE[0], label="output")
    ax.plot(r, np.polyval(np.polyfit(r, y, 1), r), "-", color=_PALETTE[1],
            label=f"fit: scale factor {sf:.8f}")
    ax.set_ylabel("output rate [-]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    resid = y - np.polyval(np.polyfit(r, y, 1), r)
    full = max(abs(r.min()), abs(r.max()))
    ax2.plot(r, resid / full * 1e6, "o-", color=_PALETTE[2])
    ax2.set_xlabel("true rate omega_z [-]")
    ax2.set_ylabel("residual [ppm of full scale]")
    ax2.grid(alpha=0.3)
    fig.suptitle(title or f"{sheet.kind}: scale factor and nonlinearity")
    return fig


def plot_bandwidth(sheet, *, title: str | None = None):
    """The gain of the output against the true rate's frequency, with the -3 dB point.

    Parameters
    ----------
    sheet : gyroctl.studies.rate.Datasheet
        The datasheet.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    f, g = sheet.bandwidth["frequencies"], sheet.bandwidth["gains"]
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.semilogx(f, 20 * np.log10(g), "o-", color=_PALETTE[0])
    ax.axhline(-3.0103, color="k", lw=0.8, ls="--", label="-3 dB")
    bw = sheet.values["bandwidth"]
    if bw is not None:
        ax.axvline(bw, color=_PALETTE[1], lw=1, label=f"bandwidth {bw:.3g} rad per time unit")
    ax.set_xlabel("frequency of the rate [rad per time unit]")
    ax.set_ylabel("gain of the output [dB]")
    ax.set_title(title or f"{sheet.kind}: bandwidth of the rate output")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_rate_estimate(sheet, *, title: str | None = None):
    """The output against the true rate in the slowest bandwidth run.

    Parameters
    ----------
    sheet : gyroctl.studies.rate.Datasheet
        The datasheet.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    resp = sheet.example
    fig, ax = plt.subplots(figsize=(8, 3.6), constrained_layout=True)
    ax.plot(resp.time, resp.signal("omega_z"), color="k", lw=1, label="true rate")
    ax.plot(resp.time, resp.signal(sheet.output), color=_PALETTE[0], lw=1,
            label=sheet.output)
    ax.set_xlabel("t [time units]")
    ax.set_ylabel("omega_z [-]")
    ax.set_title(title or f"{sheet.kind}: the output against the true rate")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_sample_sweep(sweep, *, title: str = "Sampled-data controllers"):
    """``surface_band`` and the rms tracking error against the sample time (or rate).

    Parameters
    ----------
    sweep : gyroctl.studies.sampling.SampleSweep
        The sweep.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    rows = [r for r in sweep.rows if r["sweep"] == "sample_time"]
    hz = all(r["sample_rate_hz"] is not None for r in rows)
    for i, kind in enumerate(sweep.summary):
        own = [r for r in rows if r["controller"] == kind and not r["diverged"]]
        x = [r["sample_rate_hz"] if hz else r["sample_time"] for r in own]
        order = sweep.summary[kind]["surface_band_order"]
        band = [(xi, r["surface_band"]) for xi, r in zip(x, own, strict=True)
                if r["surface_band"] is not None]
        if band:
            axes[0].loglog(*zip(*band, strict=True), "o-", color=_PALETTE[i % 7],
                           label=f"{kind}" + (f" (order {order:.2f})" if order else ""))
        axes[1].loglog(x, [r["rms_error"] for r in own], "o-", color=_PALETTE[i % 7],
                       label=kind)
    axes[1].axhline(sweep.target, color="k", lw=0.8, ls="--", label="tracking target")
    for ax, ylabel in zip(axes, ("surface band max |S| after the transient [surface "
                                 "units]", "rms tracking error, worst axis [q0]"),
                          strict=True):
        ax.set_xlabel("sample rate [Hz]" if hz else "sample time T [time units]")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return fig
