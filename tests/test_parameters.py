"""Parameters: the paper's printed numbers, conversions and validation."""

import math

import numpy as np
import pytest

from gyroctl import (
    PAPER_DIMENSIONLESS,
    PAPER_PARAMETERS,
    DimensionlessParameters,
    ParameterError,
    PhysicalParameters,
    Scales,
)

# Chu, Fei and Hou (2019), Sec. IV, as printed, with the number of decimals printed.
PRINTED = [
    ("omega_x_sq", 355.3, 1),
    ("omega_y_sq", 532.9, 1),
    ("omega_xy", 70.99, 2),
    ("d_xx", 0.01, 2),
    ("d_yy", 0.01, 2),
    ("d_xy", 0.002, 3),
    ("omega_z", 0.1, 1),
]


@pytest.mark.parametrize(("name", "printed", "decimals"), PRINTED)
def test_paper_set_reproduces_printed_dimensionless_values(name, printed, decimals):
    value = getattr(PAPER_DIMENSIONLESS, name)
    assert round(value, decimals) == pytest.approx(printed, abs=1e-12)


def test_omega0_in_hz_would_not_reproduce_the_paper():
    # docs/theory.md Section 1: with omega0 = 2*pi*1000 rad/s, omega_x^2 would be
    # 63.955 / (1.8e-7 * (2000 pi)^2) = 9.0, not 355.3.
    wrong = PAPER_PARAMETERS.replace(omega0=2 * math.pi * 1000).to_dimensionless()
    assert wrong.omega_x_sq == pytest.approx(9.0, abs=0.01)
    assert round(wrong.omega_x_sq, 1) != 355.3


def test_round_trip_physical_dimensionless_physical():
    back = PAPER_DIMENSIONLESS.to_physical()
    for name, value in PAPER_PARAMETERS.as_dict().items():
        # Two multiplications and two divisions: rounding of a few ulps.
        assert getattr(back, name) == pytest.approx(value, rel=1e-14)


def test_round_trip_dimensionless_physical_dimensionless():
    p = DimensionlessParameters(100.0, 150.0, -3.0, 0.02, 0.03, 0.001, 0.5)
    scales = Scales(mass=2e-9, q0=1e-5, omega0=3e4)
    again = p.to_physical(scales).to_dimensionless()
    for name in ("omega_x_sq", "omega_y_sq", "omega_xy", "d_xx", "d_yy", "d_xy", "omega_z"):
        assert getattr(again, name) == pytest.approx(getattr(p, name), rel=1e-14)


def test_scales_closed_form():
    s = PAPER_PARAMETERS.scales
    # t* = omega0 t with omega0 = 1000 rad/s: one unit of t* is 1 ms.
    assert s.time_to_seconds(20.0) == pytest.approx(0.02, rel=1e-15)
    assert s.seconds_to_time(0.02) == pytest.approx(20.0, rel=1e-15)
    # q0 = 1 um.
    assert s.length_to_metres(1.5) == pytest.approx(1.5e-6, rel=1e-15)
    assert s.metres_to_length(1.5e-6) == pytest.approx(1.5, rel=1e-15)
    # Force unit m omega0^2 q0 = 1.8e-7 * 1e6 * 1e-6 = 1.8e-7 N.
    assert s.force_unit_n == pytest.approx(1.8e-7, rel=1e-15)
    assert s.force_to_newtons(10.0) == pytest.approx(1.8e-6, rel=1e-15)
    assert s.newtons_to_force(1.8e-6) == pytest.approx(10.0, rel=1e-15)
    # 2 pi rad per t* unit is omega0 Hz... / (2 pi): 1000 Hz for 2*pi*1 rad/unit.
    assert s.frequency_to_hz(2 * math.pi) == pytest.approx(1000.0, rel=1e-15)
    assert s.hz_to_frequency(1000.0) == pytest.approx(2 * math.pi, rel=1e-15)


def test_matrices():
    p = PAPER_DIMENSIONLESS
    np.testing.assert_allclose(
        p.stiffness, [[p.omega_x_sq, p.omega_xy], [p.omega_xy, p.omega_y_sq]]
    )
    # Eq. (4): M = D + 2 Omega with Omega = [[0, -Oz], [Oz, 0]].
    np.testing.assert_allclose(
        p.damping_coriolis(), [[0.01, 0.002 - 0.2], [0.002 + 0.2, 0.01]], rtol=1e-15
    )


BAD_PHYSICAL = [
    ("mass", 0.0, "be > 0"),
    ("mass", -1.8e-7, "be > 0"),
    ("q0", 0.0, "be > 0"),
    ("omega0", -1000.0, "be > 0"),
    ("k_xx", 0.0, "positive definite"),
    ("k_yy", -5.0, "positive definite"),
    ("k_xy", 80.0, "positive definite"),  # 80^2 > 63.955 * 95.92 = 6134.6
    ("d_xx", -1e-6, "positive semidefinite"),
    ("d_xy", 2e-6, "positive semidefinite"),  # (2e-6)^2 > (1.8e-6)^2
    ("omega_z", math.inf, "be finite"),
    ("k_xx", math.nan, "be finite"),
    ("mass", "heavy", "be a real number"),
    ("mass", True, "be a real number"),
]


@pytest.mark.parametrize(("field", "value", "reason"), BAD_PHYSICAL)
def test_physical_validation_names_field_and_value(field, value, reason):
    with pytest.raises(ParameterError) as info:
        PAPER_PARAMETERS.replace(**{field: value})
    assert info.value.field == field
    message = str(info.value)
    assert message.startswith(f"{field} = {value!r}")
    assert reason in message


BAD_DIMENSIONLESS = [
    ("omega_x_sq", 0.0, "positive definite"),
    ("omega_xy", 500.0, "positive definite"),
    ("d_yy", -0.1, "positive semidefinite"),
    ("d_xy", 0.02, "positive semidefinite"),
    ("omega_z", math.nan, "be finite"),
]


@pytest.mark.parametrize(("field", "value", "reason"), BAD_DIMENSIONLESS)
def test_dimensionless_validation_names_field_and_value(field, value, reason):
    with pytest.raises(ParameterError) as info:
        PAPER_DIMENSIONLESS.replace(**{field: value})
    assert info.value.field == field
    assert reason in str(info.value)


def test_singular_damping_is_accepted():
    # d_xy^2 == d_xx d_yy: positive semidefinite, not definite; allowed.
    p = PAPER_PARAMETERS.replace(d_xy=1.8e-6)
    assert p.d_xy == 1.8e-6


def test_to_physical_without_scales_is_an_error():
    p = DimensionlessParameters(100.0, 150.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ParameterError, match="scales"):
        p.to_physical()


def test_frozen():
    with pytest.raises(AttributeError):
        PAPER_PARAMETERS.mass = 1.0


def test_physical_parameters_accept_numpy_scalars():
    p = PhysicalParameters(**{k: np.float64(v) for k, v in PAPER_PARAMETERS.as_dict().items()})
    assert p == PAPER_PARAMETERS
