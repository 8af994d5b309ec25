"""Every tunable of gyroctl, declared once: name, default, unit, check, doc, users.

The tables are those of the config file, in the order ``gyroctl config`` prints them.
The selectors say which keys each variant uses: the controller kinds
(``controller.kind``) and the disturbance kinds (``disturbance.kind``). A key that a
selector's variants list applies only where an active variant uses it; giving it
otherwise is an error (no silent keys).

Adding a controller kind: declare its new keys in the ``controller`` table (or a
table of its own), add a :class:`~gyroctl.spec.core.Variant` to
:data:`CONTROLLER_KINDS` listing every key it uses, and write its law module (see
:mod:`gyroctl.laws.registry`). Nothing else changes.
"""

from __future__ import annotations

from gyroctl.parameters import (
    DIMENSIONLESS_FIELDS,
    PAPER_DIMENSIONLESS,
    PAPER_PARAMETERS,
    PHYSICAL_FIELDS,
)
from gyroctl.spec.core import (
    Param,
    Selector,
    Spec,
    Table,
    Variant,
    at_least,
    between,
    non_negative,
    positive,
)

__all__ = ["CONTROLLER_KINDS", "DISTURBANCE_KINDS", "MAP_GAINS", "PAPER_KINDS", "RATE_KINDS",
           "SPEC"]

_PHYSICAL = {
    "mass": ("proof mass m", "kg", "m"),
    "k_xx": ("spring constant of the x axis", "N/m", "k_{xx}"),
    "k_yy": ("spring constant of the y axis", "N/m", "k_{yy}"),
    "k_xy": ("coupling stiffness between the axes", "N/m", "k_{xy}"),
    "d_xx": ("damping constant of the x axis", "N s/m", "d_{xx}"),
    "d_yy": ("damping constant of the y axis", "N s/m", "d_{yy}"),
    "d_xy": ("coupling damping between the axes", "N s/m", "d_{xy}"),
    "omega_z": ("angular rate about z, Omega_z", "rad/s", r"\Omega_z"),
    "q0": ("reference length q0 (the unit of dimensionless position)", "m", "q_0"),
    "omega0": ("reference frequency omega0 (dimensionless time t* = omega0 t)", "rad/s",
               r"\omega_0"),
}
_DIMENSIONLESS = {
    "omega_x_sq": ("omega_x^2 = k_xx / (m omega0^2)", r"\omega_x^2"),
    "omega_y_sq": ("omega_y^2 = k_yy / (m omega0^2)", r"\omega_y^2"),
    "omega_xy": ("omega_xy = k_xy / (m omega0^2)", r"\omega_{xy}"),
    "d_xx": ("d_xx / (m omega0)", r"d_{xx}^*"),
    "d_yy": ("d_yy / (m omega0)", r"d_{yy}^*"),
    "d_xy": ("d_xy / (m omega0)", r"d_{xy}^*"),
    "omega_z": ("Omega_z / omega0", r"\Omega_z^*"),
}

MAP_GAINS = ("c1", "lambda1", "lambda2", "rho")
"""Gains a gain map can vary: those the surface and linearised-loop checks depend on."""

_relative = between(0.0, 1.0, upper_open=True)


def _controller_kinds() -> tuple[str, ...]:
    return SPEC.selectors["controller.kind"].names


def _disturbance_kinds() -> tuple[str, ...]:
    return SPEC.selectors["disturbance.kind"].names


def _rate_kinds() -> tuple[str, ...]:
    return SPEC.selectors["rate.kind"].names


TABLES = (
    Table(
        "gyroscope",
        "Physical gyroscope parameters in SI units; default: Chu, Fei and Hou (2019), "
        "Sec. IV, with omega0 = 1000 rad/s (the paper prints Hz; only rad/s gives its "
        "dimensionless values).",
        tuple(Param(name, getattr(PAPER_PARAMETERS, name), "float", doc, unit, symbol=sym)
              for name in PHYSICAL_FIELDS for doc, unit, sym in [_PHYSICAL[name]]),
    ),
    Table(
        "gyroscope.dimensionless",
        "Alternative to [gyroscope]: the dimensionless parameters of Eq. (2)-(4). With "
        "this table the physical scales are unknown, and SI outputs are null.",
        tuple(Param(name, getattr(PAPER_DIMENSIONLESS, name), "float", doc, symbol=sym)
              for name in DIMENSIONLESS_FIELDS for doc, sym in [_DIMENSIONLESS[name]]),
        alternative_to="gyroscope",
    ),
    Table(
        "controller",
        "The controller and its gains; keys are the paper's symbols (Sec. III-IV), "
        "defaults the paper's values where it gives them (see the docs page 'Theory and "
        "departures from the paper' for the others). A key the kind does not use is an "
        "error.",
        (
            Param("kind", "nbpidgsmfc", "str", "controller kind", "",
                  choices=_controller_kinds),
            Param("c1", 10.0, "float", "backstepping gain c1 of Eq. (11) (paper: c(0) = 10)",
                  "1/time unit", symbol="c_1"),
            Param("lambda1", 100.0, "float", "proportional gain lambda1 of the surface (17)",
                  "1/time unit", symbol=r"\lambda_1"),
            Param("lambda2", 10.0, "float", "integral gain lambda2 of the surface (17)",
                  "1/time unit^2", symbol=r"\lambda_2"),
            Param("k", 100.0, "float", "decay rate k of the global term f = f0 exp(-k t)",
                  "1/time unit", check=non_negative, symbol="k"),
            Param("rho", 100.0, "float", "switching gain rho of rho S / max(|S|, phi)",
                  "force units", check=non_negative, symbol=r"\rho"),
            Param("delta", 0.1, "float", "regularisation delta of S e1'e2 / (|S|^2 + "
                  "delta^2) (the paper's term is singular at S = 0)", "surface units",
                  check=positive, symbol=r"\delta"),
            Param("boundary_layer", 0.0, "float", "boundary layer phi of rho S / max(|S|, "
                  "phi); 0 is the paper's hard switching", "surface units",
                  check=non_negative, symbol=r"\phi"),
            Param("F", 50.0, "float", "learning rate F of the RBF weights, Eq. (34)",
                  check=non_negative, symbol="F"),
            Param("rbf_input", "state", "str", "RBF input: the state [q, q'] (Gamma(X) is a "
                  "function of it) or the paper's literal error [e, e']", "",
                  choices=("state", "error"), symbol="z"),
            Param("rbf_grid", 3, "int", "Gaussian nodes per input dimension (rbf_grid^4 "
                  "nodes on a grid over [-1, 1]^4, scaled)", "", check=between(1, 9),
                  symbol="L^{1/4}"),
            Param("rbf_width", 1.0, "float", "width sigma of the Gaussians, scaled units",
                  check=positive, symbol=r"\sigma_i"),
            Param("rbf_scale", (1.5, 1.5, 7.0, 7.0), "vector", "scales of the RBF input "
                  "(ranges of q and q' on the paper's reference)", check=positive,
                  length=4),
            Param("rbf_linear", False, "bool", "append the scaled input as four linear "
                  "features (Gamma(X) is linear in X)", ""),
            Param("gamma", 10.0, "float", "learning rate gamma of the fuzzy parameters, "
                  "Eq. (46)", check=non_negative, symbol=r"\gamma"),
            Param("fuzzy_centres", (-10.0, 0.0, 10.0), "vector", "centres of the "
                  "memberships NM, ZO, PM (paper Sec. IV)", "surface units", length=3),
            Param("fuzzy_width", 5.0, "float", "width of the memberships exp(-((S - c) / "
                  "width)^2) (paper Sec. IV)", "surface units", check=positive),
            Param("fuzzy_normalised", True, "bool", "normalise the fuzzy basis "
                  "(centre-average defuzzifier)", ""),
            Param("theta0", (-100.0, 0.0, 100.0), "vector", "initial fuzzy parameters "
                  "theta_hat(0) (NM, ZO, PM) on each axis", "force units", length=3,
                  symbol=r"\hat\theta(0)"),
            # Baselines. pid: a triple pole at -20 of e'' = -(kp e + ki int(e) + kd e'),
            # the error dynamics once the nominal model is cancelled.
            Param("kp", 1200.0, "float", "PID proportional gain (triple pole at -20: "
                  "3 a^2)", "1/time unit^2", check=non_negative),
            Param("ki", 8000.0, "float", "PID integral gain (a^3, a = 20)", "1/time unit^3",
                  check=non_negative),
            Param("kd", 60.0, "float", "PID derivative gain (3 a, a = 20)", "1/time unit",
                  check=non_negative),
            Param("derivative_filter", 2e-3, "float", "time constant of the PID's "
                  "first-order derivative filter (1/25 of the closed loop's 1/a)",
                  "time units", check=positive),
            # smc: Slotine and Li, s = e' + slope e, u_sw = eta sat(s / boundary_layer).
            Param("slope", 20.0, "float", "SMC and adaptive SMC surface slope: e decays as "
                  "exp(-slope t) on s = e' + slope e = 0", "1/time unit", check=positive),
            Param("eta", 45.0, "float", "SMC and adaptive SMC switching gain: 1.5 times the "
                  "3-sigma bound (30) of the paper's disturbance", "force units",
                  check=non_negative),
            # adaptive_smc: composite least-squares estimate of [D, K, omega_z].
            Param("estimator_filter", 10.0, "float", "adaptive SMC: bandwidth a of the "
                  "filter a / (s + a) of its prediction error", "rad per time unit",
                  check=positive, symbol="a"),
            Param("covariance0", 100.0, "float", "adaptive SMC: initial least-squares gain "
                  "P(0) = covariance0 I", "-", check=positive, symbol="P(0)"),
            Param("forgetting", 0.5, "float", "adaptive SMC: forgetting rate beta0 of the "
                  "least-squares gain (0: none; larger follows a varying rate faster and "
                  "averages noise less)", "1/time unit", check=non_negative,
                  symbol=r"\beta_0"),
            Param("covariance_bound", 1000.0, "float", "adaptive SMC: bound k0 of ||P||_F "
                  "(forgetting stops there)", "-", check=positive, symbol="k_0"),
            # lqr: LQ servo on [int(e), e, e'] of the nominal model.
            Param("q_weights", (1e8, 1e6, 1e2), "vector", "LQR state weights on int(e), e "
                  "and e' (each axis)", "-", check=non_negative, length=3),
            Param("r_weight", 1.0, "float", "LQR control weight (each axis)", "-",
                  check=positive),
            Param("design_rate", PAPER_DIMENSIONLESS.omega_z, "float", "the rate omega_z "
                  "of the controller's nominal model (what the controller assumes; the "
                  "true rate is [gyroscope] omega_z and [rate])", "-",
                  derived="the true constant rate; 0 under a non-constant [rate] "
                  "profile and in gyroctl rate", symbol=r"\hat\Omega_z"),
        ),
    ),
    Table(
        "reference",
        "Reference trajectory qd_i = amplitude_i sin(frequency_i t) (paper Sec. IV).",
        (
            Param("amplitude", (1.0, 1.0), "vector", "amplitude per axis [x, y]", length=2,
                  symbol="A_i"),
            Param("frequency", (6.17, 5.11), "vector", "angular frequency per axis [x, y]",
                  "rad per time unit", length=2, symbol=r"\omega_i"),
        ),
    ),
    Table(
        "disturbance",
        "Disturbance force, sampled every sample_time and held. The paper uses 10 randn "
        "per axis and gives no sample time. A key the kind does not use is an error.",
        (
            Param("kind", "gaussian", "str", "kind of disturbance", "",
                  choices=_disturbance_kinds),
            Param("value", (0.0, 0.0), "vector", "constant: force per axis", "force units",
                  length=2),
            Param("amplitude", (0.0, 0.0), "vector", "sinusoid: amplitude per axis",
                  "force units", length=2),
            Param("frequency", (0.0, 0.0), "vector", "sinusoid: angular frequency per axis",
                  "rad per time unit", length=2),
            Param("phase", (0.0, 0.0), "vector", "sinusoid: phase per axis", "rad",
                  length=2),
            Param("std", (10.0, 10.0), "vector", "gaussian: standard deviation per axis",
                  "force units", check=non_negative, length=2),
            Param("sample_time", 1e-3, "float", "hold time of each sample, a multiple of "
                  "simulation.step", "time units", check=positive),
            Param("seed", 0, "int", "gaussian: seed (run i of a batch draws from "
                  "SeedSequence(seed).spawn(N)[i])", "", check=non_negative),
        ),
    ),
    Table(
        "rate",
        "The true angular rate omega_z(t) fed to the plant. constant is [gyroscope] "
        "omega_z (its dimensionless value Omega0); step, sinusoid and ramp add to it; table "
        "reads omega_z(t) itself from a CSV file. A key the kind does not use is an error.",
        (
            Param("kind", "constant", "str", "rate profile", "", choices=_rate_kinds),
            Param("amplitude", 0.05, "float", "step: the rate's jump at start; sinusoid: "
                  "the amplitude of amplitude sin(frequency t + phase)"),
            Param("frequency", 0.05, "float", "sinusoid: angular frequency",
                  "rad per time unit", check=positive),
            Param("phase", 0.0, "float", "sinusoid: phase", "rad"),
            Param("start", 25.0, "float", "step: time of the jump; ramp: start of the ramp",
                  "time units", check=non_negative),
            Param("slope", 1e-3, "float", "ramp: d omega_z / dt after start",
                  "1/time unit"),
            Param("file", "", "str", "table: CSV file of rows t, omega_z (a header row is "
                  "allowed; relative to the config file), interpolated linearly, held "
                  "beyond its ends", ""),
            Param("full_scale", 0.2, "float", "full scale of the rate sensor (gyroctl rate): "
                  "the scale-factor sweep spans [-full_scale, full_scale], and the "
                  "nonlinearity is in ppm of it", "-", check=positive),
        ),
    ),
    Table(
        "noise",
        "Noise, seeded; its presence switches it on. Densities are one-sided power "
        "spectral densities: a white sample held for a step h has variance S / (2 h). "
        "Dimensionless units: a density in (unit)^2 per (1 / time unit).",
        (
            Param("thermomechanical", True, "bool", "the Brownian force noise of the "
                  "damping, one-sided PSD 4 k_B T D on the two axes (fluctuation-"
                  "dissipation; needs the physical scales)", "",
                  derived="true for a physical device, false for a dimensionless one"),
            Param("temperature", 300.0, "float", "temperature T of the thermomechanical "
                  "noise", "K", check=positive, symbol="T"),
            Param("position_psd", 0.0, "float", "white noise of the measured positions "
                  "(each axis), seen by the controller (fast engine)", "q0^2 time unit",
                  check=non_negative),
            Param("velocity_psd", 0.0, "float", "white noise of the measured velocities "
                  "(each axis), seen by the controller (fast engine)",
                  "q0^2 / time unit", check=non_negative),
            Param("flicker_psd", 0.0, "float", "level h(-1) of a flicker (1/f) drift b(t) of the "
                  "rate the Coriolis coupling sees, one-sided PSD h(-1) / f (f in cycles "
                  "per time unit): a bias instability sqrt(2 ln 2 h(-1)) / 0.664",
                  "rate^2", check=non_negative, symbol="h_{-1}"),
            Param("seed", 0, "int", "seed (run i draws from SeedSequence(seed, "
                  "spawn_key=(i, 1)), apart from the disturbance's)", "",
                  check=non_negative),
        ),
        switch=True,
    ),
    Table(
        "readout",
        "The rate readout omega_z_readout, for every controller: a least-squares fit, "
        "over a sliding window, of the rate-free nominal terms qd'' + D_n q' + K_n q - u "
        "to the Coriolis regressor 2 [q1', -q0']. Its presence switches it on (gyroctl "
        "rate and compare switch it on themselves).",
        (
            Param("window", 10.0, "float", "length of the sliding window (10 time units "
                  "span about 1.7 beats of the reference's two frequencies)", "time units",
                  check=positive, symbol="T_w"),
        ),
        switch=True,
    ),
    Table(
        "sampling",
        "Digital implementation: the controller runs at a fixed sample time on sampled "
        "(and quantised) measurements, its integrals and adaptive laws by forward "
        "Euler at the sample time, and holds u (zero-order hold). Its presence switches "
        "sampling on; without it the loop is continuous.",
        (
            Param("sample_time", 1e-3, "float", "sample time T, a multiple of "
                  "simulation.step (the default, one step, is a pure sample-and-hold)",
                  "time units", check=positive, symbol="T"),
            Param("sample_rate_hz", 0.0, "float", "the sample rate instead, when the "
                  "physical scales are known (T = omega0 / rate); 0: use sample_time",
                  "Hz", check=non_negative),
            Param("delay", 0, "int", "computation delay: samples between the measurement "
                  "and the output (0 or 1)", "", check=between(0, 1)),
            Param("adc_bits", 0, "int", "ADC word length on the measured positions (0: "
                  "none)", "", check=between(0, 32)),
            Param("adc_full_scale", 2.0, "float", "ADC range [-full scale, full scale]",
                  "q0", check=positive),
            Param("dac_bits", 0, "int", "DAC word length on u (0: none)", "",
                  check=between(0, 32)),
            Param("dac_full_scale", 1000.0, "float", "DAC range [-full scale, full scale]",
                  "force units", check=positive),
            Param("controller_rule", "euler", "str", "how the controller's integrals and "
                  "adaptive laws advance between samples: forward Euler at T (a DSP's "
                  "rule), or zoh: its equations integrated with its inputs held over the "
                  "sample (the zero-order-hold equivalent of the continuous design)", "",
                  choices=("euler", "zoh")),
            Param("measurement", "full", "str", "what the controller measures: the full "
                  "state, or the positions only (the velocities then come from the "
                  "observer)", "", choices=("full", "position")),
            Param("observer", "kalman", "str", "with positions only: a steady-state "
                  "Kalman filter (control.dlqe), a Luenberger observer (control.place), "
                  "both on the zoh-discretised nominal model, or a filtered "
                  "differentiator", "", choices=("kalman", "luenberger", "differentiator")),
            Param("kalman_weights", (100.0, 1e-8), "vector", "Kalman: variances per "
                  "sample of the force disturbance (the paper's 10 randn: 100) and of "
                  "the position measurement", "-", length=2, check=positive),
            Param("observer_poles", (-200.0, -220.0, -240.0, -260.0), "vector",
                  "Luenberger: continuous-equivalent poles s of the estimation error "
                  "(placed at z = exp(s T))", "rad per time unit", length=4,
                  check=lambda v: None if v < 0 else "be negative"),
            Param("differentiator_bandwidth", 300.0, "float", "differentiator: bandwidth "
                  "of its first-order filter", "rad per time unit", check=positive),
            Param("tracking_target", 1e-3, "float", "gyroctl sample-sweep: the rms "
                  "tracking error (worst axis) a sample time must meet", "q0",
                  check=positive),
        ),
        switch=True,
    ),
    Table(
        "datasheet",
        "The rate sensor's datasheet (gyroctl rate), in IEEE Std 1431-2004 and 952 terms. "
        "Times in time units (one is 1 ms for omega0 = 1000 rad/s).",
        (
            Param("record", 20_000.0, "float", "length of the noise record at zero rate "
                  "(20 s of the paper's device), kept every output_step", "time units",
                  check=positive),
            Param("output_step", 1.0, "float", "sample time T0 of the rate record",
                  "time units", check=positive),
            Param("settle", 50.0, "float", "time each run settles before it is read",
                  "time units", check=non_negative),
            Param("sweep_points", 9, "int", "rates of the scale-factor sweep, evenly over "
                  "[-full_scale, full_scale]", "", check=at_least(3)),
            Param("sweep_time", 150.0, "float", "averaging time of each sweep point",
                  "time units", check=positive),
            Param("bandwidth_amplitude", 0.01, "float", "amplitude of the sinusoidal "
                  "rates of the bandwidth sweep", "-", check=positive),
            Param("bandwidth_frequencies", (0.03, 3.0, 8.0), "vector", "[min, max, count] "
                  "of their angular frequencies (log-spaced; count an integer >= 2)",
                  "rad per time unit", length=3),
            Param("model_record", 2e7, "float", "length of the averaged model's record, "
                  "for the bias instability and rate random walk (2e4 s of the paper's "
                  "device)", "time units", check=positive),
        ),
    ),
    Table(
        "simulation",
        "Fixed-step simulation. The chattering of the hard switching law depends on the "
        "step: reports state it.",
        (
            Param("t_final", 20.0, "float", "horizon (the paper gives none)", "time units",
                  check=positive),
            Param("step", 1e-3, "float", "fixed step", "time units", check=positive),
            Param("method", "rk4", "str", "fixed-step method", "", choices=("rk4", "euler")),
            Param("engine", "fast", "str", "compiled engine or python-control's "
                  "interconnection", "", choices=("fast", "python-control")),
            Param("x0", (0.0, 0.0, 0.0, 0.0), "vector", "initial plant state [q0, q1, dq0, "
                  "dq1] (paper: zero)", length=4, symbol="X(0)"),
            Param("state_bound", 1e3, "float", "a run whose |q| or |dq| exceeds this has "
                  "diverged", check=positive),
            Param("transient", 1.0, "float", "metrics of the steady state start here",
                  "time units", check=non_negative),
            Param("output_step", 1e-3, "float", "trajectories are kept every output_step, "
                  "a multiple of step; the metrics are taken on every step whatever it is",
                  "time units", check=positive, derived="the step"),
        ),
    ),
    Table(
        "analysis",
        "Frequency analysis of the plant and of the linearised loops (gyroctl analyze). "
        "Frequencies in rad per time unit; the grid is refined around every lightly "
        "damped pole (the plant's modes have Q ~ 2000).",
        (
            Param("boundary_layer", 1.0, "float", "phi of the linearised switching term "
                  "rho S / phi (simulation uses [controller] boundary_layer)",
                  "surface units", check=positive),
            Param("omega_min", 1e-2, "float", "lowest frequency of the grid",
                  "rad per time unit", check=positive),
            Param("omega_max", 1e4, "float", "highest frequency of the grid",
                  "rad per time unit", check=positive),
            Param("points_per_decade", 50, "int", "points per decade of the log grid", "",
                  check=at_least(2)),
            Param("resonance_points", 201, "int", "points across each lightly damped "
                  "pole's peak (within resonance_span damping widths)", "",
                  check=at_least(3)),
            Param("resonance_span", 20.0, "float", "half-width of the dense grid around a "
                  "pole, in damping widths zeta wn", check=positive),
            Param("damping_threshold", 0.1, "float", "poles with a damping ratio below "
                  "this get a dense grid", check=positive),
            Param("omega_z_sweep", (0.0, 1.0, 21.0), "vector", "pole migration: [min, max, "
                  "count] of the dimensionless rate omega_z (count an integer >= 2)",
                  length=3),
        ),
    ),
    Table(
        "uncertainty",
        "Uncertain plant for gyroctl analyze: a box around the gyroscope, sampled at "
        "seeded random points and at its vertices; the controllers keep the nominal "
        "model. Relative half-widths r give each entry the range [p (1 - r), p (1 + r)].",
        (
            Param("k_xx", 0.05, "float", "relative half-width of the stiffness entry "
                  "omega_x^2 (k_xx)", check=_relative),
            Param("k_yy", 0.05, "float", "relative half-width of omega_y^2 (k_yy)",
                  check=_relative),
            Param("k_xy", 0.05, "float", "relative half-width of the coupling stiffness "
                  "omega_xy (k_xy)", check=_relative),
            Param("d_xx", 0.2, "float", "relative half-width of the damping d_xx",
                  check=_relative),
            Param("d_yy", 0.2, "float", "relative half-width of the damping d_yy",
                  check=_relative),
            Param("d_xy", 0.2, "float", "relative half-width of the coupling damping d_xy",
                  check=_relative),
            Param("omega_z", (0.05, 0.15), "vector", "absolute range [min, max] of the "
                  "dimensionless rate omega_z (paper: 0.1)", length=2),
            Param("samples", 200, "int", "number of seeded uniform random points (the 2^m "
                  "vertices come on top)", "", check=between(0, 100_000)),
            Param("seed", 0, "int", "seed of the random points (numpy SeedSequence)", "",
                  check=non_negative),
            Param("points_per_decade", 8, "int", "log grid density of each sample's disk "
                  "margin (refined around its minimum and the closed loop's lightly damped "
                  "poles)", "", check=at_least(2)),
        ),
    ),
    Table(
        "lmi",
        "Gain feasibility checks (gyroctl check-gains), each a small cvxpy problem with a "
        "verified certificate (Clarabel, SCS as fallback).",
        (
            Param("decay_rate", 0.05, "float", "required decay rate of the surface "
                  "dynamics; below the paper's slow surface pole (-0.091), and exp(-0.05 t) "
                  "still falls to 1/e within the 20-unit horizon", "1/time unit",
                  check=non_negative),
            Param("disturbance_bound", (-1.0, -1.0), "vector", "bound of |d_i| per axis; "
                  "negative: from [disturbance] (3 x std for gaussian, a 3-sigma bound; "
                  "exact otherwise)", "force units", length=2),
            Param("approximation_bound", 0.0, "float", "eps_b, bound of the RBF "
                  "approximation error (the paper: 'arbitrarily small')", "force units",
                  check=non_negative, symbol=r"\varepsilon_b"),
            Param("surface_tolerance", 1.0, "float", "largest acceptable ultimate bound "
                  "on |S_i| under the fuzzy switching (the reaching-time band: about 1/12 "
                  "of 2 qd'(0) = 12.3 on the paper's reference)", "surface units",
                  check=positive),
        ),
    ),
    Table(
        "lmi.map",
        "Gain map (gyroctl gain-map): the checks over a grid of two [controller] gains.",
        (
            Param("x_gain", "lambda1", "str", "first gain ([controller] key)", "",
                  choices=MAP_GAINS),
            Param("x_range", (20.0, 180.0), "vector", "[min, max] of the first gain "
                  "(the default grid holds the paper's lambda1 = 100)", length=2),
            Param("y_gain", "lambda2", "str", "second gain ([controller] key)", "",
                  choices=MAP_GAINS),
            Param("y_range", (2.0, 18.0), "vector", "[min, max] of the second gain "
                  "(the default grid holds the paper's lambda2 = 10)", length=2),
            Param("resolution", (5.0, 5.0), "vector", "grid points along x and y "
                  "(integers >= 2)", "", length=2,
                  check=lambda v: None if 2 <= v <= 201 and v == int(v) else
                  "be integers between 2 and 201"),
        ),
    ),
)

_SURFACE = ("controller.c1", "controller.lambda1", "controller.lambda2", "controller.k",
            "controller.delta")
_FIXED_SWITCHING = ("controller.rho", "controller.boundary_layer", "analysis.boundary_layer")
_RBF = ("controller.F", "controller.rbf_input", "controller.rbf_grid", "controller.rbf_width",
        "controller.rbf_scale", "controller.rbf_linear", "lmi.approximation_bound")
_FUZZY = ("controller.gamma", "controller.fuzzy_centres", "controller.fuzzy_width",
          "controller.fuzzy_normalised", "controller.theta0", "lmi.surface_tolerance")

CONTROLLER_KINDS = (
    Variant("bpidgsmc", "BPIDGSMC", "backstepping PID global sliding mode control with "
            "the nominal model for Gamma(X) and fixed switching (Sec. III-A)",
            _SURFACE + _FIXED_SWITCHING + ("controller.design_rate",),
            runtime="gyroctl.laws.bpidgsmc:KIND"),
    Variant("nbpidgsmc", "NBPIDGSMC", "with an RBF neural estimate of Gamma(X) and fixed "
            "switching (Sec. III-B)", _SURFACE + _FIXED_SWITCHING + _RBF,
            runtime="gyroctl.laws.nbpidgsmc:KIND"),
    Variant("nbpidgsmfc", "NBPIDGSMFC", "with the RBF estimate and an adaptive fuzzy "
            "switching term (Sec. III-C)", _SURFACE + _RBF + _FUZZY,
            runtime="gyroctl.laws.nbpidgsmfc:KIND"),
    Variant("pid", "PID", "baseline: computed-torque PID per axis (nominal model and "
            "reference acceleration fed forward), filtered derivative",
            ("controller.kp", "controller.ki", "controller.kd",
             "controller.derivative_filter", "controller.design_rate"),
            runtime="gyroctl.laws.pid:KIND"),
    Variant("smc", "SMC", "baseline: conventional sliding mode (Slotine and Li), "
            "equivalent control from the nominal model",
            ("controller.slope", "controller.eta", "controller.boundary_layer",
             "analysis.boundary_layer", "controller.design_rate"), runtime="gyroctl.laws.smc:KIND"),
    Variant("adaptive_smc", "adaptive SMC", "sliding mode with a composite least-squares "
            "estimate of the damping, the stiffness and the rate omega_z (output "
            "omega_z_hat); uses no rate from its model",
            ("controller.slope", "controller.eta", "controller.boundary_layer",
             "controller.estimator_filter", "controller.covariance0",
             "controller.forgetting", "controller.covariance_bound",
             "analysis.boundary_layer"), runtime="gyroctl.laws.adaptive_smc:KIND"),
    Variant("lqr", "LQR", "baseline: LQ servo with integral action on the nominal model, "
            "reference feedforward", ("controller.q_weights", "controller.r_weight",
                                        "controller.design_rate"),
            runtime="gyroctl.laws.lqr:KIND"),
)
"""The built-in controller kinds and the keys each one uses."""

PAPER_KINDS = ("bpidgsmc", "nbpidgsmc", "nbpidgsmfc")
"""The paper's three controllers, the kinds of ``gyroctl reproduce`` and ``analyze``."""

DISTURBANCE_KINDS = (
    Variant("none", "none", "no disturbance"),
    Variant("constant", "constant", "a constant force per axis", ("disturbance.value",)),
    Variant("sinusoid", "sinusoid", "amplitude sin(frequency t + phase) per axis, sampled "
            "and held", ("disturbance.amplitude", "disturbance.frequency",
                         "disturbance.phase", "disturbance.sample_time")),
    Variant("gaussian", "gaussian", "std randn per axis, sampled and held (the paper's "
            "10 randn)", ("disturbance.std", "disturbance.sample_time", "disturbance.seed")),
)
"""The disturbance kinds and the keys each one uses."""

RATE_KINDS = (
    Variant("constant", "constant", "omega_z(t) = Omega0, the [gyroscope] rate"),
    Variant("step", "step", "Omega0, then Omega0 + amplitude from t = start",
            ("rate.amplitude", "rate.start")),
    Variant("sinusoid", "sinusoid", "Omega0 + amplitude sin(frequency t + phase)",
            ("rate.amplitude", "rate.frequency", "rate.phase")),
    Variant("ramp", "ramp", "Omega0 + slope (t - start) from t = start",
            ("rate.slope", "rate.start")),
    Variant("table", "table", "omega_z(t) from a CSV table (t, omega_z), interpolated "
            "linearly", ("rate.file",)),
)
"""The rate profiles and the keys each one uses."""

SPEC = Spec(
    TABLES,
    (
        Selector("controller.kind", {v.name: v for v in CONTROLLER_KINDS}),
        Selector("disturbance.kind", {v.name: v for v in DISTURBANCE_KINDS}),
        Selector("rate.kind", {v.name: v for v in RATE_KINDS}),
    ),
)
"""The one spec of gyroctl: every table, every key, every selector."""
