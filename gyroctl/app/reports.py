"""Report writers: the files of ``gyroctl reproduce`` and ``gyroctl analyze``.

The studies (:mod:`gyroctl.studies`) compute and return data; these functions turn it
into the files of an output folder: figures (PNG), ``metrics.json`` or
``analysis.json`` (strict JSON), ``samples.csv`` and the Markdown report.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyroctl.app.formats import fmt, write_csv, write_json
from gyroctl.simulation import ClosedLoopResponse
from gyroctl.studies.analysis import Analysis
from gyroctl.studies.reproduce import ADJUSTMENTS, Reproduction

__all__ = ["comparison_markdown", "report_markdown", "summary_lines", "write_analysis",
           "write_comparison", "write_reproduction"]


_TABLE_ROWS = (
    ("rms_error", "rms tracking error (t >= transient)"),
    ("max_error", "max tracking error (t >= transient)"),
    ("iae", "integral of abs(e)"),
    ("control_rms", "rms control"),
    ("control_peak", "peak control"),
    ("chattering_index", "chattering index (TV of u per time unit)"),
    ("reaching_time", "reaching time (abs(S) <= 1 for good)"),
    ("surface_peak", "peak abs(S)"),
    ("surface_band", "abs(S) after the transient (quasi-sliding band)"),
    ("dynamics_estimate_rms_error", "rms(Gamma - Gamma_hat)"),
    ("theta_drift", "theta_hat drift, last quarter"),
)


def _metrics_table(runs: dict[str, ClosedLoopResponse]) -> list[str]:
    names = list(runs)
    lines = ["| metric [x, y] | " + " | ".join(n.upper() for n in names) + " |",
             "| --- |" + " --- |" * len(names)]
    for key, label in _TABLE_ROWS:
        cells = [fmt(runs[n].metrics[key], ".3g") for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def report_markdown(rep: Reproduction) -> str:
    """The reproduction report (Markdown).

    Parameters
    ----------
    rep : Reproduction
        A finished reproduction.

    Returns
    -------
    str
    """
    sc = rep.scenario
    st = sc.settings
    d = sc.disturbance
    from gyroctl.parameters import PAPER_DIMENSIONLESS

    plant = ("the gyroscope of Sec. IV" if sc.plant == PAPER_DIMENSIONLESS
             else "the configured gyroscope")
    start = ("zero initial state" if not any(sc.settings.x0)
             else f"initial state {list(sc.x0)}")
    diverged = [f"- {kind.upper()}{' (adjusted)' if adj else ''}: {resp.message}"
                for adj, runs in ((False, rep.runs), (True, rep.adjusted))
                for kind, resp in runs.items() if resp.diverged]
    lines = [
        "# Reproduction of Chu, Fei and Hou (2019), Sec. IV",
        "",
        *(["**Diverged runs** (their metrics cover the part computed):", "", *diverged, ""]
          if diverged else []),
        f"Plant: {plant}, in dimensionless units (omega0 = 1000 rad/s for the paper's), "
        f"reference x_d = {sc.reference.amplitude[0]:g} sin({sc.reference.frequency[0]:g} t), "
        f"y_d = {sc.reference.amplitude[1]:g} sin({sc.reference.frequency[1]:g} t), {start}, "
        "gains c1 = "
        f"{sc.design.c1:g}, lambda1 = {sc.design.lambda1:g}, "
        f"lambda2 = {sc.design.lambda2:g}, k = {sc.design.k:g}, "
        f"rho = {sc.design.rho:g}, F = {sc.design.F:g}, "
        f"gamma = {sc.design.gamma:g}.",
        "",
        f"Simulation: fixed-step {st.method.upper()}, step h = {st.step:g}, horizon "
        f"{st.t_final:g}, engine {st.engine}. Disturbance: {d.kind}"
        + (f", std {d.std[0]:g}, {d.std[1]:g} per axis, held for {d.sample_time:g}, "
           f"seed {d.seed}" if d.kind == "gaussian" else "")
        + f". Metrics after the transient t >= {st.transient:g}. The chattering index "
        "depends on the step (it grows as h shrinks for the hard switching law).",
        "",
        "Departures from the paper (algebraic loop, regularisation, RBF input and design, "
        "fuzzy basis, disturbance sample time) are derived in the docs page 'Theory and "
        "departures from the paper'.",
        "",
        "## The three controllers with the paper's values",
        "",
        *_metrics_table(rep.runs),
        "",
        "## The paper's claims",
        "",
        "| claim | figure | criterion | paper's values | adjusted run |",
        "| --- | --- | --- | --- | --- |",
    ]
    for v in rep.verdicts:
        lines.append(
            f"| {v['claim']} | {v['figure']} | {v['criterion']} | "
            f"{'holds' if v['holds'] else '**does not hold**'} "
            f"({_measured(v['measured'])}) | "
            f"{'holds' if v['holds_adjusted'] else '**does not hold**'} "
            f"({_measured(v['measured_adjusted'])}) |"
        )
    lines += [
        "",
        "## The adjusted run",
        "",
        "Clearly labelled: not the paper's values. What changed, per controller:",
        "",
    ]
    for kind, changes in ADJUSTMENTS.items():
        text = ", ".join(f"{k} = {fmt(list(v) if isinstance(v, tuple) else v, '.3g')}"
                         for k, v in changes.items())
        lines.append(f"- {kind.upper()}: {text}")
    lines += [
        "",
        "Why: Gamma(X) is linear in the state, so linear features let the network "
        "represent it exactly; a larger F keeps it learning after the loop slides "
        "(W_hat' = F phi S stops when S ~ 0); narrower memberships give the fuzzy term "
        "slope where the surface actually lives, and starting it at amplitude 200 keeps "
        "the loop sliding from the start. Figures: *_adjusted.png.",
        "",
        *_metrics_table(rep.adjusted),
        "",
        f"Simulation wall time: {rep.seconds:.2f} s for {len(rep.runs) + len(rep.adjusted)} "
        "runs.",
        "",
    ]
    return "\n".join(lines)


def _measured(measured: dict) -> str:
    return "; ".join(f"{k} {fmt(v, '.3g')}" for k, v in measured.items())


def write_reproduction(rep: Reproduction, folder: Path) -> list[Path]:
    """Write the figures, ``metrics.json`` and ``report.md`` of a reproduction.

    Parameters
    ----------
    rep : Reproduction
        A finished reproduction.
    folder : pathlib.Path
        Output folder (normally the temporary folder of
        :func:`gyroctl.app.folders.output_folder`).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    from gyroctl import plotting as pl
    from gyroctl.app.formats import save_figure

    folder = Path(folder)
    runs, adj = rep.runs, rep.adjusted
    fc, n = runs["nbpidgsmfc"], runs["nbpidgsmc"]
    design = rep.scenario.design
    written = [
        save_figure(pl.plot_memberships(design.fuzzy_centres, design.fuzzy_width),
                folder / "fig04_memberships.png"),
        save_figure(pl.plot_tracking(fc), folder / "fig05_tracking.png"),
        save_figure(pl.plot_tracking_errors(list(runs.values())),
                    folder / "fig06_tracking_errors.png"),
        save_figure(pl.plot_control(fc, title="Fig. 7: control inputs, NBPIDGSMFC (fuzzy "
                                f"switching; {fc.settings.method.upper()}, "
                                f"h = {fc.settings.step:g})"),
                folder / "fig07_control_nbpidgsmfc.png"),
        save_figure(pl.plot_control(n, title="Fig. 8: control inputs, NBPIDGSMC, fixed gain rho = "
                                f"{design.rho:g} ({n.settings.method.upper()}, "
                                f"h = {n.settings.step:g})"),
                folder / "fig08_control_nbpidgsmc.png"),
        save_figure(pl.plot_surfaces(list(runs.values())), folder / "fig09_surfaces.png"),
        save_figure(pl.plot_estimate(fc), folder / "fig10_rbf_estimate.png"),
        save_figure(pl.plot_fuzzy_parameters(fc), folder / "fig11_theta.png"),
        save_figure(pl.plot_tracking_errors(
            [runs["bpidgsmc"], *adj.values()],
            title="Fig. 6, adjusted run: tracking errors (BPIDGSMC unchanged)"),
            folder / "fig06_tracking_errors_adjusted.png"),
        save_figure(pl.plot_control(adj["nbpidgsmfc"], title="Fig. 7, adjusted run: control "
                                "inputs, NBPIDGSMFC"), folder / "fig07_control_adjusted.png"),
        save_figure(pl.plot_surfaces(list(adj.values()), title="Fig. 9, adjusted run: sliding "
                                 "surfaces"), folder / "fig09_surfaces_adjusted.png"),
        save_figure(pl.plot_estimate(adj["nbpidgsmfc"], title="Fig. 10, adjusted run: Gamma(X) "
                                 "and its RBF estimate, NBPIDGSMFC"),
                folder / "fig10_rbf_estimate_adjusted.png"),
        save_figure(pl.plot_fuzzy_parameters(adj["nbpidgsmfc"], title="Fig. 11, adjusted run: "
                                         "fuzzy parameters"),
                folder / "fig11_theta_adjusted.png"),
    ]
    settings = rep.scenario.settings
    metrics = {kind: resp.metrics for kind, resp in runs.items()}
    metrics["adjusted"] = {
        "changes": {k: {n: (list(v) if isinstance(v, tuple) else v) for n, v in c.items()}
                    for k, c in ADJUSTMENTS.items()},
        **{kind: resp.metrics for kind, resp in adj.items()},
    }
    metrics["diverged"] = {
        name: (adj[name.split()[-1]] if name.startswith("adjusted") else runs[name]).message
        for name in rep.diverged
    }
    metrics["claims"] = [
        {k: v[k] for k in ("key", "claim", "figure", "criterion", "holds", "holds_adjusted")}
        for v in rep.verdicts
    ]
    metrics["settings"] = {"t_final": settings.t_final, "step": settings.step,
                           "method": settings.method, "engine": settings.engine,
                           "transient": settings.transient,
                           "sample_time": rep.scenario.disturbance.sample_time,
                           "seed": rep.scenario.disturbance.seed}
    written.append(write_json(folder / "metrics.json", metrics))
    report = folder / "report.md"
    report.write_text(report_markdown(rep), encoding="utf-8")
    written.append(report)
    return written


def write_analysis(analysis: Analysis, folder: Path) -> list[Path]:
    """Write the figures, ``analysis.json`` and ``samples.csv`` into a folder.

    Parameters
    ----------
    analysis : Analysis
        From :func:`analyze`.
    folder : pathlib.Path
        An existing folder (the temporary one of :func:`gyroctl.app.folders.output_folder`).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    from gyroctl import plotting as pl
    from gyroctl.app.formats import save_figure

    folder = Path(folder)
    files = [
        save_figure(pl.plot_plant_bode(analysis.plant.response), folder / "plant_bode.png"),
        save_figure(pl.plot_singular_values(analysis.plant, analysis.loops),
                folder / "singular_values.png"),
        save_figure(pl.plot_disk_margins(analysis.loops), folder / "disk_margins.png"),
        save_figure(pl.plot_pole_migration(analysis.plant.pole_migration),
                folder / "pole_migration.png"),
        save_figure(pl.plot_margin_distributions(analysis.uncertainty),
                folder / "margin_distributions.png"),
    ]
    header, cols = analysis.uncertainty.table()
    files.append(write_csv(folder / "samples.csv", header, cols))
    files.append(write_json(folder / "analysis.json", analysis.as_dict()))
    return files


def summary_lines(analysis: Analysis) -> list[str]:
    """A few lines for the terminal: plant norm, each loop, the uncertainty verdict.

    Parameters
    ----------
    analysis : Analysis
        From :func:`analyze`.

    Returns
    -------
    list of str
    """
    def num(v, spec=".4g"):
        # A figure that is undefined (an unstable loop) reads "null", as in the JSON.
        return fmt(v if v is None or np.isfinite(v) else None, spec, missing="null")

    lines = [f"plant: H-infinity norm u -> q {num(analysis.plant.hinf_norm)} "
             f"({analysis.plant.omega.size} grid points)"]
    for kind, a in analysis.loops.items():
        d = a.as_dict()
        lines.append(
            f"  {kind:<11} stable: {str(d['stable']).lower():<5} disk margin "
            f"{num(d['disk_margin'])} ({num(d['disk_gain_margin_db'], '.3g')} dB, "
            f"{num(d['disk_phase_margin_deg'], '.3g')} deg), |e/d|inf "
            f"{num(d['hinf_d_to_e'])}")
    for kind, d in (analysis.sampled or {}).items():
        lines.append(
            f"  {kind:<11} sampled (T = {d['sample_time']:g}): stable: "
            f"{str(d['stable']).lower():<5} disk margin {num(d['disk_margin'])} "
            f"({num(d['disk_gain_margin_db'], '.3g')} dB, "
            f"{num(d['disk_phase_margin_deg'], '.3g')} deg), max |z| "
            f"{num(d['max_pole_magnitude'], '.6g')}")
    u = analysis.uncertainty
    w = u.worst_case()
    lines.append(f"uncertainty: {u.count} plants, robustly stable (sampled): "
                 f"{str(u.robustly_stable_sampled).lower()}; worst: {w['loop']} disk "
                 f"margin {num(w['disk_margin'])} ({w['origin']} {w['index']})")
    return lines


def comparison_markdown(comparison) -> str:
    """The Markdown table of ``gyroctl compare``: one row per controller.

    Parameters
    ----------
    comparison : gyroctl.studies.compare.Comparison
        The comparison.

    Returns
    -------
    str
    """
    def cell(row, key):
        mean = [row[f"{key}_{a}_mean"] for a in "xy"]
        low = [row[f"{key}_{a}_low"] for a in "xy"]
        high = [row[f"{key}_{a}_high"] for a in "xy"]
        return "; ".join(f"{fmt(m, '.3g')} [{fmt(lo, '.3g')}, {fmt(hi, '.3g')}]"
                         for m, lo, hi in zip(mean, low, high, strict=True))

    n = comparison.runs + comparison.uncertain
    lines = [
        "# Comparison of controllers", "",
        f"Every controller on the same scenario: {comparison.runs} disturbance "
        f"realisations (the same for all) and {comparison.uncertain} runs on plants "
        f"sampled from [uncertainty], {n} in all. Each cell [x; y]: the mean over the "
        "runs and its 95 % Student-t interval; steady-state figures after the "
        "transient.", "",
        "| controller | engine | rms error | peak error (worst) | rms control | peak "
        "control | chattering index | reaching time | surface band | disk margin | "
        "H-inf d->e | rate readout rms (run 0) | rate estimate rms (run 0) | check-gains "
        "| diverged |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
        "| --- | --- |",
    ]
    for row in comparison.rows:
        lines.append(
            f"| {row['controller']} | {row['engine']} | {cell(row, 'rms_error')} | "
            f"{fmt([row['max_error_x'], row['max_error_y']], '.3g')} | "
            f"{cell(row, 'control_rms_steady')} | {cell(row, 'control_peak_steady')} | "
            f"{cell(row, 'chattering_index')} | {cell(row, 'reaching_time')} | "
            f"{cell(row, 'surface_band')} | "
            f"{fmt(row['disk_margin'], '.3g')} | {fmt(row['hinf_d_to_e'], '.3g')} | "
            f"{fmt(row['rate_readout_rms_error'], '.3g')} | "
            f"{fmt(row['rate_estimate_rms_error'], '.3g')} | "
            f"{row['check_gains'] or '-'} | {row['diverged']} of {row['runs']} |")
    return "\n".join(lines) + "\n"


def write_comparison(comparison, folder: Path) -> list[Path]:
    """Write ``comparison.csv``, ``comparison.json``, ``comparison.md`` and the figures.

    Parameters
    ----------
    comparison : gyroctl.studies.compare.Comparison
        The comparison.
    folder : pathlib.Path
        An existing folder (the temporary one of
        :func:`gyroctl.app.folders.output_folder`).

    Returns
    -------
    list of pathlib.Path
    """
    from gyroctl import plotting as pl
    from gyroctl.app.formats import save_figure, write_table

    folder = Path(folder)
    header = list(comparison.rows[0])
    written = [
        write_table(folder / "comparison.csv", header,
                    ([row[k] for k in header] for row in comparison.rows)),
        write_json(folder / "comparison.json", comparison.as_dict()),
        save_figure(pl.plot_comparison_overlays(comparison.examples, "e"),
                    folder / "errors.png"),
        save_figure(pl.plot_comparison_overlays(comparison.examples, "u"),
                    folder / "controls.png"),
        save_figure(pl.plot_comparison_bars(comparison, "rms_error"),
                    folder / "rms_error.png"),
    ]
    md = folder / "comparison.md"
    md.write_text(comparison_markdown(comparison), encoding="utf-8")
    written.append(md)
    return written


_DATASHEET_ROWS = (
    ("scale factor", "scale_factor", None, "-"),
    ("scale-factor nonlinearity", "scale_factor_nonlinearity_ppm", None, "ppm of FS"),
    ("bias (zero-rate output)", "bias", "bias_deg_h", "deg/h"),
    ("bandwidth (-3 dB)", "bandwidth", "bandwidth_hz", "Hz"),
    ("angle random walk, simulated", "arw", "arw_deg_sqrt_h", "deg/sqrt(h)"),
    ("angle random walk, predicted", "arw_predicted", "arw_predicted_deg_sqrt_h",
     "deg/sqrt(h)"),
    ("angle random walk, closed form", None, "arw_closed_form_deg_sqrt_h", "deg/sqrt(h)"),
    ("bias instability", "bias_instability", "bias_instability_deg_h", "deg/h"),
    ("rate random walk", "rate_random_walk", "rate_random_walk_deg_h_sqrt_h",
     "deg/h/sqrt(h)"),
)


def datasheet_markdown(sheet) -> str:
    """The Markdown datasheet of ``gyroctl rate``.

    Parameters
    ----------
    sheet : gyroctl.studies.rate.Datasheet
        The datasheet.

    Returns
    -------
    str
    """
    v, st = sheet.values, sheet.settings
    lines = [
        f"# Rate-sensor datasheet: {sheet.kind}", "",
        f"Output: `{sheet.output}`. IEEE Std 1431-2004 and 952-1997 terms. Noise record "
        f"{st['record']:g} time units at zero rate"
        + (f" ({st['record_s']:g} s)" if st["record_s"] else "")
        + f", sampled every {st['output_step']:g}; disturbance `{st['disturbance_kind']}`; "
        f"thermomechanical noise {'on' if st['thermomechanical'] else 'off'}.", "",
        "| figure | dimensionless | physical | unit |",
        "| --- | --- | --- | --- |",
    ]
    for label, key, phys, unit in _DATASHEET_ROWS:
        lines.append(f"| {label} | {fmt(v[key], '.4g') if key else '-'} | "
                     f"{fmt(v[phys], '.4g') if phys else '-'} | {unit} |")
    lines += ["", "Sources:", ""]
    for key in ("bandwidth_source", "arw_source", "bias_instability_source",
                "rate_random_walk_source"):
        lines.append(f"- `{key.removesuffix('_source')}`: {v[key]}")
    return "\n".join(lines) + "\n"


def write_datasheet(sheet, folder: Path) -> list[Path]:
    """Write ``datasheet.json``, ``datasheet.md``, ``allan.csv`` and the figures.

    Parameters
    ----------
    sheet : gyroctl.studies.rate.Datasheet
        The datasheet.
    folder : pathlib.Path
        An existing folder (the temporary one of
        :func:`gyroctl.app.folders.output_folder`).

    Returns
    -------
    list of pathlib.Path
    """
    from gyroctl import plotting as pl
    from gyroctl.app.formats import save_figure, write_csv

    folder = Path(folder)
    w0 = sheet.values["bias_deg_h"] / sheet.values["bias"] if (
        sheet.values["bias_deg_h"] is not None and sheet.values["bias"]) else None
    taus, adev = sheet.allan["taus"], sheet.allan["adev"]
    seconds = sheet.settings["record_s"] and sheet.settings["record_s"] / sheet.settings["record"]
    columns = [taus, taus * seconds if seconds else np.full(taus.size, np.nan), adev,
               adev * w0 if w0 else np.full(taus.size, np.nan)]
    md = folder / "datasheet.md"
    md.write_text(datasheet_markdown(sheet))
    return [
        write_json(folder / "datasheet.json", sheet.as_dict()), md,
        write_csv(folder / "allan.csv", ["tau", "tau_s", "adev", "adev_deg_h"], columns),
        save_figure(pl.plot_allan(sheet), folder / "allan.png"),
        save_figure(pl.plot_scale_factor(sheet), folder / "scale_factor.png"),
        save_figure(pl.plot_bandwidth(sheet), folder / "bandwidth.png"),
        save_figure(pl.plot_rate_estimate(sheet), folder / "estimate.png"),
    ]


def sweep_markdown(sweep) -> str:
    """The Markdown table of ``gyroctl sample-sweep``.

    Parameters
    ----------
    sweep : gyroctl.studies.sampling.SampleSweep
        The sweep.

    Returns
    -------
    str
    """
    lines = ["# Sampled-data controllers", "",
             f"Tracking target (rms, worst axis): {fmt(sweep.target, '.3g')}.", "",
             "| controller | sweep | sample time | sample rate [Hz] | ADC bits | delay | "
             "rms error | chattering index | surface band | diverged |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in sweep.rows:
        lines.append(
            f"| {r['controller']} | {r['sweep']} | {fmt(r['sample_time'], '.3g')} | "
            f"{fmt(r['sample_rate_hz'], '.4g')} | {r['adc_bits'] or '-'} | {r['delay']} | "
            f"{fmt(r['rms_error'], '.3g')} | {fmt(r['chattering_index'], '.3g')} | "
            f"{fmt(r['surface_band'], '.3g')} | {r['diverged']} |")
    lines += ["", "| controller | order of surface band in T | hard switching | largest "
              "sample time meeting the target | lowest sample rate [Hz] |",
              "| --- | --- | --- | --- | --- |"]
    for kind, s in sweep.summary.items():
        lines.append(f"| {kind} | {fmt(s['surface_band_order'], '.3g')} | "
                     f"{s['hard_switching']} | {fmt(s['largest_sample_time'], '.3g')} | "
                     f"{fmt(s['lowest_sample_rate_hz'], '.4g')} |")
    return "\n".join(lines) + "\n"


def write_sweep(sweep, folder: Path) -> list[Path]:
    """Write ``sweep.csv``, ``sweep.json``, ``sweep.md`` and ``sample_sweep.png``.

    Parameters
    ----------
    sweep : gyroctl.studies.sampling.SampleSweep
        The sweep.
    folder : pathlib.Path
        An existing folder (the temporary one of
        :func:`gyroctl.app.folders.output_folder`).

    Returns
    -------
    list of pathlib.Path
    """
    from gyroctl import plotting as pl
    from gyroctl.app.formats import save_figure, write_table

    folder = Path(folder)
    header = list(sweep.rows[0])
    md = folder / "sweep.md"
    md.write_text(sweep_markdown(sweep))
    return [
        write_table(folder / "sweep.csv", header, ([r[k] for k in header] for r in sweep.rows)),
        write_json(folder / "sweep.json", sweep.as_dict()), md,
        save_figure(pl.plot_sample_sweep(sweep), folder / "sample_sweep.png"),
    ]
