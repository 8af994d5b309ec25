"""The ``rate`` study: the rate sensor's datasheet from a controller design.

:func:`datasheet` runs the configured gyroscope and controller as a rate sensor and
reads it in the terms of IEEE Std 1431-2004 (Coriolis vibratory gyros) and IEEE Std
952-1997 (Allan variance). The sensor's output is the controller's online estimate
``omega_z_hat`` where it has one (``adaptive_smc``), else the least-squares readout
``omega_z_readout`` (:mod:`gyroctl.readout`), which works under every controller.

* **Scale factor and nonlinearity**: constant rates evenly over ``[-FS, FS]``
  (``[rate] full_scale``), without noise; each output is the mean after ``settle``; the
  scale factor is the least-squares slope, the nonlinearity the largest residual in
  ppm of ``FS``.
* **Bias**: the output at zero rate (the sweep's middle point).
* **Bandwidth**: sinusoidal rates of amplitude ``bandwidth_amplitude``; the gain is the
  amplitude of the output's fitted sinusoid over the input's; the -3 dB point is
  interpolated in log frequency (``null`` beyond the sweep).
* **Noise**: a zero-rate record of ``record`` time units with ``[noise]`` (by default
  the thermomechanical force at 300 K), sampled every ``output_step``; its overlapping
  Allan deviation (:func:`gyroctl.allan_deviation`). The **ARW** ``N`` is the -1/2 line
  fitted where white noise dominates, read at ``tau = 1 s``.
* **Predicted ARW**, from the averaged (demodulated) model: the least-squares
  estimate of the rate from Eq. (4) over a window sees the force noise projected on
  the Coriolis regressor ``phi = 2 [qd1', -qd0']``, so its rate-equivalent one-sided
  PSD is ``mean(phi^T S_F phi) / mean(|phi|^2)^2`` and ``N = sqrt(PSD / 2)``. (The
  linearisation about ``qd = 0`` predicts nothing: the regressor vanishes there.) The
  single-axis closed form ``sqrt(4 k_B T d) / (2 m A omega)`` is given beside it.
* **Bias instability and rate random walk** need records far longer than a full
  simulation affords: they come from the averaged model (white noise of the predicted
  ARW, plus the flicker drift of ``[noise]``) over ``model_record`` time units,
  validated against the full simulation's ARW; ``*_source`` keys say which is which.

Physical units when the scales are known (``null`` otherwise): rates in deg/h, ARW in
deg/sqrt(h), bandwidth in Hz.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from gyroctl.allan import allan_deviation
from gyroctl.config import Config, load_config
from gyroctl.errors import ParameterError
from gyroctl.noise import BOLTZMANN, NoiseModel
from gyroctl.readout import Readout
from gyroctl.sources import Disturbance, RateProfile

__all__ = ["DATASHEET_KEYS", "Datasheet", "datasheet", "predicted_arw"]

DEG = 180.0 / math.pi
"""Degrees per radian."""

DATASHEET_KEYS = (
    "scale_factor", "scale_factor_nonlinearity_ppm", "bias", "bias_deg_h", "bandwidth",
    "bandwidth_hz", "arw", "arw_deg_sqrt_h", "arw_predicted", "arw_predicted_deg_sqrt_h",
    "arw_closed_form_deg_sqrt_h", "bias_instability", "bias_instability_deg_h",
    "rate_random_walk", "rate_random_walk_deg_h_sqrt_h",
)
"""The datasheet's named figures: each a plain number or ``null``."""


def predicted_arw(force_psd: np.ndarray, reference) -> float:
    """The ARW ``N`` of a least-squares rate estimate from the averaged model.

    Parameters
    ----------
    force_psd : numpy.ndarray
        2x2 one-sided PSD of the force noise [force units^2 per (1 / time unit)].
    reference : Reference
        The drive: ``phi = 2 [qd1', -qd0']`` with ``mean(qd_i'^2) = (A_i w_i)^2 / 2``.

    Returns
    -------
    float
        ``N`` [rate per sqrt(time unit)]: ``sigma(tau) = N / sqrt(tau)``.
    """
    v2 = (np.asarray(reference.amplitude) * np.asarray(reference.frequency)) ** 2 / 2.0
    phi2 = 4.0 * (v2[0] + v2[1])
    # phi = 2 [qd1', -qd0']: its quadratic form with S (the cross term averages to zero
    # for distinct frequencies).
    quad = 4.0 * (force_psd[0, 0] * v2[1] + force_psd[1, 1] * v2[0])
    return math.sqrt(quad / phi2**2 / 2.0)


@dataclass(frozen=True)
class Datasheet:
    """Everything ``gyroctl rate`` computes.

    Parameters
    ----------
    values : dict
        :data:`DATASHEET_KEYS` to numbers or ``None``, and the ``*_source`` keys.
    output : str
        The signal read as the sensor's output.
    kind : str
        The controller kind.
    sweep : dict
        ``rates`` and ``outputs`` of the scale-factor sweep [-].
    bandwidth : dict
        ``frequencies`` [rad per time unit] and ``gains`` [-].
    allan : dict
        ``taus`` [time units] and ``adev`` [-] of the simulated record; ``model_taus``,
        ``model_adev`` of the averaged model's.
    example : ClosedLoopResponse
        A bandwidth run: the estimate against the true rate.
    settings : dict
        What was run (records, steps, noise), for ``datasheet.json``.
    seconds : float
        Wall time [s].
    """

    values: dict
    output: str
    kind: str
    sweep: dict
    bandwidth: dict
    allan: dict
    example: object
    settings: dict
    seconds: float

    def as_dict(self) -> dict:
        """The content of ``datasheet.json``."""
        return {**self.values, "output": self.output, "controller": self.kind,
                "units": "dimensionless unless the key says: _deg_h deg/h, _deg_sqrt_h "
                         "deg/sqrt(h), _deg_h_sqrt_h deg/h/sqrt(h), _hz Hz, _ppm ppm of "
                         "full scale",
                "settings": self.settings, "rate_wall_seconds": self.seconds}


def _output_name(resp) -> str:
    return "omega_z_hat" if "omega_z_hat" in resp.output_labels else "omega_z_readout"


def datasheet(config: Config | None = None, *, progress=None) -> Datasheet:
    """The rate sensor's datasheet for a configuration (see the module docstring).

    Parameters
    ----------
    config : Config, optional
        The gyroscope, the controller (``[controller] kind``; a ``design_rate`` not
        given is 0: the sensor does not know the rate), ``[rate] full_scale``,
        ``[datasheet]``, ``[noise]`` (default: the thermomechanical force of a physical
        device), ``[readout]``, and ``[disturbance]`` (``none`` unless the config gives
        a kind: the paper's 10 randn would swamp the sensor).
    progress : gyroctl.progress.Progress, optional
        Counts the simulated time (``None``: silent).

    Returns
    -------
    Datasheet

    Raises
    ------
    ConfigError
        For a rejected value, naming ``table.key``.
    """
    from gyroctl.scenario import Scenario

    start = time.perf_counter()
    config = config or load_config()
    scenario = Scenario.from_config(config)
    plant = scenario.plant
    design = scenario.design
    if design.uses("design_rate") and "design_rate" not in design.given():
        design = design.replace(design_rate=0.0)
    design = design.replace(model=plant)
    disturbance = (scenario.disturbance if "disturbance.kind" in config.given
                   else Disturbance(kind="none"))
    try:
        noise = (NoiseModel(**config.given_values("noise")) if config.has("noise")
                 else NoiseModel())
        force_psd = noise.force_psd(plant)
    except ParameterError as exc:
        raise config.error("noise", exc) from None
    readout = scenario.readout or Readout()
    ds = config.table("datasheet")
    full_scale = config.table("rate")["full_scale"]
    lo, hi, count = ds["bandwidth_frequencies"]
    if not (count == int(count) and count >= 2 and 0 < lo < hi):
        raise config.error("datasheet", ParameterError(
            "bandwidth_frequencies", ds["bandwidth_frequencies"],
            "be [min, max, count] with 0 < min < max and count an integer >= 2")) from None
    base = scenario.settings
    h = base.step
    for key in ("record", "output_step", "sweep_time"):
        if abs(ds[key] / h - round(ds[key] / h)) > 1e-9 * ds[key] / h:
            raise config.error("datasheet", ParameterError(
                key, ds[key], f"be a whole multiple of the step ({h!r})")) from None
    frequencies = np.geomspace(lo, hi, int(count))
    rates = np.linspace(-full_scale, full_scale, ds["sweep_points"])
    settle = ds["settle"]

    def run(omega_z, t_final, rate=None, with_noise=False, output_step=None):
        kw = {"output_step": output_step} if output_step else {}
        settings = base.replace(t_final=t_final, transient=min(settle, t_final / 2), **kw)
        from gyroctl.simulation import simulate

        resp = simulate(design, plant=dataclasses.replace(plant, omega_z=omega_z),
                        reference=scenario.reference, disturbance=disturbance,
                        settings=settings, rate=rate, readout=readout,
                        noise=noise if with_noise else None)
        if resp.diverged:
            raise ParameterError("controller", design.kind, f"give a sensor that runs: "
                                 f"{resp.message}")
        return resp

    # Progress in simulated time units (the averaged model counted as a tenth of its
    # length: it is plain numpy).
    periods = 2 * np.pi / frequencies
    work = (rates.size * (settle + ds["sweep_time"]) + np.sum(settle + 3 * periods)
            + settle + ds["record"] + ds["model_record"] / 1000)
    if progress is not None:
        progress.start(work)

    def tick(what, units):
        if progress is not None:
            progress.step(what, units)

    # 1. Scale factor, nonlinearity, bias: constant rates, no noise.
    outputs = []
    def kept(every):
        # A kept sample time near `every`, a whole number of steps.
        return max(round(every / h), 1) * h

    for r in rates:
        resp = run(float(r), settle + ds["sweep_time"], output_step=kept(1.0))
        name = _output_name(resp)
        late = resp.time >= settle
        outputs.append(float(np.mean(resp.signal(name)[late])))
        tick("scale-factor sweep", settle + ds["sweep_time"])
    outputs = np.array(outputs)
    slope, offset = np.polyfit(rates, outputs, 1)
    residual = outputs - (slope * rates + offset)
    bias = float(outputs[rates.size // 2]) if rates.size % 2 else float(offset)

    # 2. Bandwidth: sinusoidal rates on zero.
    gains = []
    example = None
    for w in frequencies:
        period = 2 * math.pi / w
        t_final = settle + 3.0 * period
        t_final = math.ceil(t_final / h) * h
        profile = RateProfile(kind="sinusoid", amplitude=ds["bandwidth_amplitude"],
                              frequency=float(w))
        resp = run(0.0, t_final, rate=profile, output_step=kept(min(1.0, period / 40)))
        late = resp.time >= settle
        t = resp.time[late]
        basis = np.column_stack([np.ones(t.size), np.sin(w * t), np.cos(w * t)])
        coef, *_ = np.linalg.lstsq(basis, resp.signal(_output_name(resp))[late], rcond=None)
        gains.append(float(np.hypot(coef[1], coef[2]) / ds["bandwidth_amplitude"]))
        if example is None:
            example = resp
        tick("bandwidth sweep", settle + 3.0 * period)
    gains = np.array(gains)
    bandwidth = None
    below = np.flatnonzero(gains < 1.0 / math.sqrt(2.0))
    if below.size and below[0] > 0:
        i = below[0]
        g0, g1 = 20 * np.log10(gains[i - 1]), 20 * np.log10(gains[i])
        x0, x1 = np.log(frequencies[i - 1]), np.log(frequencies[i])
        bandwidth = float(np.exp(x0 + (-3.0103 - g0) * (x1 - x0) / (g1 - g0)))

    # 3. The zero-rate noise record and its Allan deviation.
    t0 = ds["output_step"]
    resp = run(0.0, settle + ds["record"], with_noise=True, output_step=t0)
    output = _output_name(resp)
    record = resp.signal(output)[resp.time >= settle]
    taus, adev = allan_deviation(record, t0)
    tick("noise record", settle + ds["record"])
    # The white region: above the estimator's own averaging (the readout's window, a
    # few samples) and with at least 10 clusters.
    floor = max(4 * t0, 2 * readout.window if output == "omega_z_readout" else 4 * t0)
    white = (taus >= floor) & (taus <= record.size * t0 / 10)
    arw = (float(np.exp(np.mean(np.log(adev[white]) + 0.5 * np.log(taus[white]))))
           if white.any() else None)

    # 4. The averaged model: white noise of the predicted ARW plus the flicker drift.
    n_pred = predicted_arw(force_psd, scenario.reference)
    n_model = int(ds["model_record"] / t0)
    rng = np.random.default_rng(np.random.SeedSequence(noise.seed, spawn_key=(0, 2)))
    model = rng.standard_normal(n_model) * (n_pred / math.sqrt(t0))
    if noise.flicker_psd > 0:
        flicker = dataclasses.replace(noise, thermomechanical=False, position_psd=0.0,
                                      velocity_psd=0.0)
        model += flicker.stream(plant, t0, n_model).get(0, n_model)[:, 2]
    model_taus, model_adev = allan_deviation(model, t0)
    tick("averaged model", ds["model_record"] / 1000)
    k = int(np.argmin(model_adev))
    bias_instability = float(model_adev[k] / 0.664)
    at_end = k == model_adev.size - 1
    slope_end = (np.diff(np.log(model_adev[-3:])) / np.diff(np.log(model_taus[-3:]))).mean()
    rrw = None
    if slope_end > 0.3:  # a +1/2 slope is visible: K = sigma(tau) sqrt(3 / tau)
        rrw = float(model_adev[-1] * math.sqrt(3.0 / model_taus[-1]))

    # Physical units.
    scales = getattr(plant, "scales", None)
    w0 = scales.omega0 if scales is not None else None

    def deg_h(v):
        return None if v is None or w0 is None else v * w0 * DEG * 3600.0

    def deg_sqrt_h(v):
        return None if v is None or w0 is None else v * math.sqrt(w0) * DEG * 60.0

    closed = None
    if scales is not None and force_psd.any():
        d_phys = plant.d_yy * scales.mass * scales.omega0
        amp = scenario.reference.amplitude[0] * scales.q0
        omega = scenario.reference.frequency[0] * scales.omega0
        closed = (math.sqrt(4 * BOLTZMANN * noise.temperature * d_phys)
                  / (2 * scales.mass * amp * omega)) * DEG * 60.0
    white_taus = taus[white]
    values = {
        "scale_factor": float(slope),
        "scale_factor_nonlinearity_ppm": float(np.max(np.abs(residual)) / full_scale * 1e6),
        "bias": bias,
        "bias_deg_h": deg_h(bias),
        "bandwidth": bandwidth,
        "bandwidth_hz": None if bandwidth is None or w0 is None else bandwidth * w0 / (2 * math.pi),
        "bandwidth_source": (f"-3 dB of the fitted sinusoid, amplitude "
                             f"{ds['bandwidth_amplitude']:g}" if bandwidth is not None else
                             "not reached within the sweep"),
        "arw": arw,
        "arw_deg_sqrt_h": deg_sqrt_h(arw),
        "arw_source": (f"simulation: -1/2 line fitted to the Allan deviation over tau in "
                       f"[{white_taus.min():g}, {white_taus.max():g}] time units, read at "
                       "tau = 1 s" if arw is not None else "record too short"),
        "arw_predicted": n_pred,
        "arw_predicted_deg_sqrt_h": deg_sqrt_h(n_pred),
        "arw_closed_form_deg_sqrt_h": closed,
        "bias_instability": bias_instability,
        "bias_instability_deg_h": deg_h(bias_instability),
        "bias_instability_source": (
            f"averaged model over {ds['model_record']:g} time units (its ARW is the "
            f"predicted one, {n_pred / arw:.2f} times the simulated)" if arw else
            "averaged model") + ("; the minimum is at the longest tau: white noise "
                                 "still falls there, so this is an upper bound"
                                 if at_end else ""),
        "rate_random_walk": rrw,
        # K* [rate per sqrt(time unit)] is K* omega0^1.5 rad/s/sqrt(s).
        "rate_random_walk_deg_h_sqrt_h": None if rrw is None or w0 is None else
        rrw * w0**1.5 * DEG * 3600.0 * 60.0,
        "rate_random_walk_source": ("averaged model: +1/2 slope at the longest taus"
                                    if rrw is not None else "not visible (no +1/2 slope)"),
    }
    settings = {
        "controller": design.kind, "output": output, "full_scale": full_scale,
        "sweep_rates": rates.tolist(), "record": ds["record"], "output_step": t0,
        "settle": settle, "step": h, "method": base.method,
        "noise": noise.config_values(), "thermomechanical": bool(force_psd.any()),
        "disturbance_kind": disturbance.kind, "readout_window": readout.window,
        "model_record": ds["model_record"],
        "record_s": None if w0 is None else ds["record"] / w0,
    }
    return Datasheet(values, output, design.kind,
                     {"rates": rates, "outputs": outputs},
                     {"frequencies": frequencies, "gains": gains},
                     {"taus": taus, "adev": adev, "model_taus": model_taus,
                      "model_adev": model_adev, "white": white, "arw": arw,
                      "min_index": k},
                     example, settings, time.perf_counter() - start)

