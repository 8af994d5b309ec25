"""Config files: schema, defaults, validation, round trips."""

import pytest

from gyroctl import PAPER_DIMENSIONLESS, PAPER_PARAMETERS, ConfigError, load_config
from gyroctl.config import default_config_text, parse_config, to_toml
from gyroctl.parameters import DimensionlessParameters, PhysicalParameters
from gyroctl.spec import PAPER_KINDS, SPEC, controller_kinds


def write(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_defaults_are_the_paper_set():
    config = load_config()
    assert config.gyroscope == PAPER_PARAMETERS
    assert config.path is None


def test_default_config_text_reads_back_to_the_defaults(tmp_path):
    path = write(tmp_path, default_config_text())
    config = load_config(path)
    assert config.gyroscope == PAPER_PARAMETERS
    assert config.resolved == load_config().resolved


def test_default_config_text_comments_every_key():
    text = default_config_text()
    for table in SPEC.tables.values():
        for key in table.params:
            lines = [ln for ln in text.splitlines()
                     if ln.lstrip("# ").startswith(f"{key.name} = ")]
            assert lines, key.name
            assert all("  # " in ln for ln in lines), key.name


def test_missing_keys_take_defaults(tmp_path):
    config = load_config(write(tmp_path, "[gyroscope]\nomega_z = 50.0\n"))
    assert config.gyroscope == PAPER_PARAMETERS.replace(omega_z=50.0)


def test_integers_are_accepted_for_floats(tmp_path):
    config = load_config(write(tmp_path, "[gyroscope]\nomega_z = 50\n"))
    assert config.gyroscope.omega_z == 50.0


def test_dimensionless_table(tmp_path):
    config = load_config(
        write(tmp_path, "[gyroscope.dimensionless]\nomega_x_sq = 300.0\nomega_z = 0\n")
    )
    assert isinstance(config.gyroscope, DimensionlessParameters)
    assert config.gyroscope.scales is None
    assert config.gyroscope.omega_x_sq == 300.0
    assert config.gyroscope.omega_y_sq == PAPER_DIMENSIONLESS.omega_y_sq
    assert config.resolved["gyroscope"] == {"dimensionless": config.gyroscope.as_dict()}


def test_both_gyroscope_tables_is_an_error(tmp_path):
    path = write(tmp_path, "[gyroscope]\nmass = 1e-7\n[gyroscope.dimensionless]\nd_xx = 0.1\n")
    with pytest.raises(ConfigError, match="not both"):
        load_config(path)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[gyroscope]\nmas = 1.0\n", "gyroscope.mas: unknown key (did you mean 'mass'?)"),
        ("[gyroscop]\nmass = 1.0\n", "gyroscop: unknown table (did you mean 'gyroscope'?)"),
        ("[gyroscope.dimensionless]\nomega_x = 1.0\n",
         "gyroscope.dimensionless.omega_x: unknown key"),
        ("[gyroscope.other]\nx = 1\n", "gyroscope.other: unknown key"),
        ('[gyroscope]\nmass = "heavy"\n', 'gyroscope.mass = "heavy": must be a number'),
        ("[gyroscope]\nmass = true\n", "gyroscope.mass = true: must be a number"),
        ("[gyroscope]\nmass = nan\n", "gyroscope.mass = nan: must be finite"),
        ("[gyroscope]\nomega_z = inf\n", "gyroscope.omega_z = inf: must be finite"),
        ("[gyroscope]\nmass = -1.0\n", "gyroscope.mass = -1.0: must be > 0"),
        ("[gyroscope]\nk_xy = 100.0\n", "gyroscope.k_xy = 100.0: must satisfy"),
        ("[gyroscope.dimensionless]\nd_xx = -0.5\n",
         "gyroscope.dimensionless.d_xx = -0.5: must be >= 0"),
        ("gyroscope = 3\n", "gyroscope = 3: must be a table"),
        ("[gyroscope]\nmass = [1, 2]\n", "gyroscope.mass = [1, 2]: must be a number"),
    ],
)
def test_errors_name_file_field_and_value(tmp_path, text, expected):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(str(path) + ": ")
    assert expected in message
    assert "\n" not in message


def test_invalid_toml(tmp_path):
    path = write(tmp_path, "[gyroscope\nmass = 1\n")
    with pytest.raises(ConfigError, match=r"invalid TOML.*line 1"):
        load_config(path)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_config(tmp_path / "nope.toml")


def test_not_utf8(tmp_path):
    path = tmp_path / "bin.toml"
    path.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ConfigError, match="UTF-8"):
        load_config(path)


def test_to_toml_round_trip(tmp_path):
    config = parse_config({"gyroscope": {"omega_z": 12.5, "k_xy": 1.0}})
    again = load_config(write(tmp_path, to_toml(config)))
    assert again.resolved == config.resolved
    assert isinstance(again.gyroscope, PhysicalParameters)
    dimless = parse_config({"gyroscope": {"dimensionless": {"omega_z": 0.3}}})
    again = load_config(write(tmp_path, to_toml(dimless), "d.toml"))
    assert again.resolved == dimless.resolved
    # With the paper's three kinds in use, the keys of all three are written.
    three = parse_config({"controller": {"rho": 50.0}}, kinds=PAPER_KINDS)
    text = to_toml(three)
    assert "rho = 50.0" in text and "theta0 = " in text
    assert load_config(write(tmp_path, text, "3.toml"), kinds=PAPER_KINDS).resolved \
        == three.resolved


@pytest.mark.parametrize("kind", controller_kinds())
def test_config_for_every_kind_loads_back_unchanged(tmp_path, kind):
    # Expected: the defaults with [controller] kind = K (parse_config of that alone).
    text = default_config_text(kind)
    config = load_config(write(tmp_path, text))
    assert config.resolved == parse_config({"controller": {"kind": kind}}).resolved
    # Every key that K does not use is there, commented out, and so is a key whose
    # missing value follows a rule (design_rate): a copied config keeps the rule.
    for name in SPEC.table("controller").names:
        dotted = f"controller.{name}"
        line = next(ln for ln in text.splitlines() if ln.lstrip("# ").startswith(f"{name} ="))
        used = SPEC.applies(dotted, {"controller.kind": (kind,)})[0]
        derived = bool(SPEC.table("controller").param(name).derived)
        assert line.startswith("#") is (not used or derived), (kind, name)


def test_a_key_the_kind_does_not_use_is_an_error_naming_every_such_key(tmp_path):
    path = write(tmp_path, '[controller]\nkind = "nbpidgsmfc"\nrho = 50.0\n'
                 "boundary_layer = 0.5\n[analysis]\nboundary_layer = 2.0\n")
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    for key in ("controller.rho", "controller.boundary_layer", "analysis.boundary_layer"):
        assert key in message
    assert "nbpidgsmfc" in message and "\n" not in message
    # The same file serves reproduce and analyze, which run the paper's three kinds.
    config = load_config(path, kinds=PAPER_KINDS)
    assert config.table("controller")["rho"] == 50.0


def test_a_disturbance_key_the_disturbance_kind_does_not_use_is_an_error(tmp_path):
    path = write(tmp_path, '[disturbance]\nkind = "none"\nstd = [1.0, 1.0]\n')
    with pytest.raises(ConfigError, match=r"disturbance\.std: not used by disturbance kind "
                       r"none \(used by gaussian\)"):
        load_config(path)


def test_tables_of_other_commands_are_not_errors(tmp_path):
    # [lmi.map] is read by gain-map only; a simulate config may carry it.
    config = load_config(write(tmp_path, '[lmi.map]\nx_gain = "c1"\n'))
    assert config.table("lmi.map")["x_gain"] == "c1"
    assert config.given == frozenset({"lmi.map.x_gain"})
