"""The specs: one declaration per tunable, and everything derived from it agrees.

Expected values come from the spec itself only where the test is that a derived
artefact (a dataclass, the config, the docs) agrees with it; behaviour is checked
against closed forms (the reduced dynamics, the definition of the switching term) or
against an independent path (the other engine, the other interface).
"""

import dataclasses
import inspect
import json
import warnings

import numpy as np
import pytest

import gyroctl
from gyroctl import PAPER_DIMENSIONLESS, PAPER_PARAMETERS, ParameterError
from gyroctl.analysis import GainCheckSettings, GridSettings, linear_loop
from gyroctl.analysis.uncertainty import UncertainBox
from gyroctl.app.cli import main
from gyroctl.batch import simulate_batch
from gyroctl.config import default_config_text, load_config, parse_config
from gyroctl.engine import run_loop
from gyroctl.laws import Controller, ControllerDesign, registry
from gyroctl.laws.paper import PARAMETERS
from gyroctl.parameters import DIMENSIONLESS_FIELDS, PHYSICAL_FIELDS
from gyroctl.simulation import SimulationSettings, simulate
from gyroctl.sources import Disturbance, Reference
from gyroctl.spec import PAPER_KINDS, SPEC, Variant, controller_kinds
from gyroctl.systems import closed_loop, controller_nlsys

NONE = Disturbance(kind="none")

RECORDS = [
    (ControllerDesign, "controller"),
    (Reference, "reference"),
    (Disturbance, "disturbance"),
    (SimulationSettings, "simulation"),
    (GainCheckSettings, "lmi"),
    (GridSettings, "analysis"),
    (UncertainBox, "uncertainty"),
]


# -- 1. everything derived from the spec agrees with it --------------------------------
@pytest.mark.parametrize(("cls", "table"), RECORDS, ids=[t for _, t in RECORDS])
def test_dataclasses_are_the_spec(cls, table):
    tab = SPEC.table(table)
    names = cls.spec_fields
    # Fields: the spec's keys, in the spec's order, with its defaults.
    fields = {f.name: f for f in dataclasses.fields(cls)}
    assert [n for n in fields if n in tab.names] == list(names)
    assert set(names) <= set(tab.names)
    for name in names:
        assert fields[name].default == tab.param(name).default, name
    # The default instance is the default config, key for key.
    assert cls().config_values() == {n: parse_config({}).table(table)[n] for n in names}
    # The docstring documents every field with its default.
    doc = inspect.getdoc(cls)
    for name in names:
        assert f"\n{name} : " in doc, name
        assert f"Default ``{tab.param(name).to_config(tab.param(name).default)!r}``" in doc


def test_gyroscope_tables_are_the_parameter_classes():
    # The parameter classes keep their own fields (layer 1); the spec names the same.
    assert SPEC.table("gyroscope").names == PHYSICAL_FIELDS
    assert SPEC.table("gyroscope.dimensionless").names == DIMENSIONLESS_FIELDS
    for name in PHYSICAL_FIELDS:
        assert SPEC.param(f"gyroscope.{name}").default == getattr(PAPER_PARAMETERS, name)
    for name in DIMENSIONLESS_FIELDS:
        assert SPEC.param(f"gyroscope.dimensionless.{name}").default == \
            getattr(PAPER_DIMENSIONLESS, name)


def test_default_config_text_has_every_key_once():
    text = default_config_text()
    for dotted in SPEC.keys():
        table, key = SPEC.split(dotted)
        section = text.split(f"[{table}]\n", 1)[1].split("\n\n", 1)[0]
        hits = [ln for ln in section.splitlines() if ln.lstrip("# ").startswith(f"{key} = ")]
        assert len(hits) == 1, dotted


def test_every_controller_key_is_used_by_a_kind_and_every_kind_loads():
    users = SPEC.selectors["controller.kind"]
    for name in SPEC.table("controller").names:
        if name != "kind":
            assert users.users(f"controller.{name}"), f"controller.{name} is used by no kind"
    for kind in controller_kinds():
        impl = registry.get(kind)
        assert impl.name == kind
        assert set(impl.keys) <= set(SPEC.table("controller").names)
    assert SPEC.param("controller.kind").default in controller_kinds()
    assert SPEC.param("disturbance.kind").default in SPEC.selectors["disturbance.kind"].names


@pytest.mark.parametrize(("table", "key", "value"), [
    ("controller", "delta", 0.0), ("controller", "rbf_grid", 10), ("simulation", "step", -1.0),
    ("disturbance", "std", [1.0, -1.0]), ("uncertainty", "k_xx", 1.0),
    ("analysis", "points_per_decade", 1), ("lmi", "decay_rate", -0.1),
])
def test_python_and_the_config_reject_a_value_for_the_same_reason(tmp_path, table, key,
                                                                  value):
    cls = dict((t, c) for c, t in RECORDS)[table]
    with pytest.raises(ParameterError) as py:
        cls(**{key: value})
    path = tmp_path / "c.toml"
    path.write_text(f"[{table}]\n{key} = {json.dumps(value)}\n")
    with pytest.raises(gyroctl.ConfigError) as cf:
        load_config(path, kinds=PAPER_KINDS)
    assert py.value.field == key
    assert f"{table}.{key} = " in str(cf.value)
    assert str(cf.value).endswith(f"must {py.value.reason}")


# -- 2. one vocabulary, no silent keys ---------------------------------------------------
def test_design_takes_the_config_keys_and_rho_changes_an_nbpidgsmc_run():
    design = ControllerDesign(kind="nbpidgsmc", rho=50.0, lambda1=120.0)
    assert (design.rho, design.lambda1) == (50.0, 120.0)
    a = simulate(design, disturbance=NONE, t_final=2.0)
    b = simulate(design.replace(rho=100.0), disturbance=NONE, t_final=2.0)
    # Hard switching u_sw = rho S / |S| (docs, Theory): wherever S != 0 its norm is rho.
    for resp, rho in ((a, 50.0), (b, 100.0)):
        usw = np.hypot(resp.signal("u_sw[0]"), resp.signal("u_sw[1]"))
        moving = np.hypot(resp.signal("s[0]"), resp.signal("s[1]")) > 0
        assert moving.sum() > 1000
        np.testing.assert_allclose(usw[moving], rho, rtol=1e-12)
    assert not np.allclose(a.signal("q[0]"), b.signal("q[0]"))


def test_a_key_the_kind_does_not_use_is_refused_in_python_and_at_the_command_line(
        tmp_path, capsys):
    with pytest.raises(ParameterError, match=r"rho = 50.0: must not be set for kind "
                       r"'nbpidgsmfc', which does not use it \(used by: bpidgsmc, "
                       r"nbpidgsmc\)"):
        ControllerDesign(kind="nbpidgsmfc", rho=50.0)
    with pytest.raises(ParameterError, match="std"):
        Disturbance(kind="constant", std=(1.0, 1.0))
    cfg = tmp_path / "c.toml"
    cfg.write_text('[controller]\nkind = "nbpidgsmfc"\nrho = 50.0\n')
    code = main(["simulate", "--config", str(cfg), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert "controller.rho" in err and "nbpidgsmfc" in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    # reproduce runs the paper's three kinds: the same file is valid there.
    assert load_config(cfg, kinds=PAPER_KINDS).given_values("controller")["rho"] == 50.0


@pytest.mark.parametrize("kind", controller_kinds())
def test_gyroctl_config_for_a_kind_loads_back_unchanged(tmp_path, capsys, kind):
    assert main(["config", "--kind", kind]) == 0
    path = tmp_path / "c.toml"
    path.write_text(capsys.readouterr().out)
    # Expected: the defaults with that kind.
    assert load_config(path).resolved == parse_config({"controller": {"kind": kind}}).resolved


def test_for_kind_carries_the_gains_and_replace_keeps_the_kind():
    design = ControllerDesign(kind="nbpidgsmc", rho=40.0, lambda1=150.0)
    fuzzy = design.for_kind("nbpidgsmfc")
    assert fuzzy.kind == "nbpidgsmfc" and fuzzy.lambda1 == 150.0
    assert "rho" not in fuzzy.given()  # carried for other kinds, not set for this one
    again = fuzzy.for_kind("bpidgsmc")
    assert again.rho == 40.0 and "rho" in again.given()
    # replace keeps the kind (a regression: an unset kind fell back to the default).
    assert design.for_kind("nbpidgsmc").replace(F=2000.0).kind == "nbpidgsmc"
    with pytest.raises(ParameterError, match="rhoo"):
        design.replace(rhoo=1.0)


# -- 3. layouts generated and guarded -----------------------------------------------------
def test_layouts_come_from_the_blocks():
    # Contiguous blocks: each offset is the sum of the widths before it.
    at = 0
    for name, width in PARAMETERS.blocks:
        assert PARAMETERS.offset(name) == at
        at += width
    design = ControllerDesign(kind="nbpidgsmfc", rbf_grid=2, rbf_linear=True)
    ctrl = design.controller()
    n_features = 2**4 + 4
    assert ctrl.state_names[2 + 2 * n_features] == "theta_hat[0]"
    assert len(ctrl.state_names) == 2 + 2 * n_features + 6
    # The law reads the state offsets from p: they are the layout's.
    assert ctrl.parameters[PARAMETERS.offset("xc_theta_hat")] == 2 + 2 * n_features
    assert ctrl.parameters[PARAMETERS.offset("xc_w_hat")] == 2
    assert ctrl.parameters.size == PARAMETERS.size + 2  # the RBF axis: rbf_grid values


def test_the_bounds_guard_refuses_a_mismatched_vector():
    design = ControllerDesign(kind="nbpidgsmfc")
    ctrl = design.controller()
    with pytest.raises(ParameterError, match=r"parameters = '35 entries': must have 36"):
        Controller("bad", ctrl.law, ctrl.parameters[:-1], ctrl.initial_state,
                   design=design)
    with pytest.raises(ParameterError, match="initial_state"):
        Controller("bad", ctrl.law, ctrl.parameters, ctrl.initial_state[:-6],
                   design=design)
    dist = np.zeros((11, 2))
    args = (PAPER_DIMENSIONLESS.as_array(), np.zeros(4), Reference().as_array(), dist)
    kw = {"steps_per_sample": 1, "step": 1e-3, "n_steps": 10}
    with pytest.raises(ParameterError, match="parameters"):
        run_loop(ctrl, *args, parameters=ctrl.parameters[:10], **kw)
    with pytest.raises(ParameterError, match="initial_controller_state"):
        run_loop(ctrl, *args, initial_controller_state=np.zeros(3), **kw)
    # A user's law: python-control params of another length are refused too.
    sys = controller_nlsys(Controller("mine", ctrl.law, ctrl.parameters, ctrl.initial_state))
    u_in = np.zeros(10)
    with pytest.raises(ParameterError, match="parameters"):
        sys.output(0.0, ctrl.initial_state, u_in, params={"parameters": np.zeros(5)})


# -- 4. a registry of kinds: a toy kind added by one module -----------------------------
@pytest.fixture
def toy():
    SPEC.register("controller.kind", Variant(
        "toy", "TOY", "a PD law with model feedforward (tests/toy_kind.py)",
        ("controller.c1", "controller.lambda1"), runtime="toy_kind:KIND"))
    yield
    SPEC.unregister("controller.kind", "toy")


def test_a_toy_kind_needs_only_its_module_and_its_spec_entry(toy, tmp_path, capsys):
    # Config and command line pick it up from the registry.
    assert main(["config", "--kind", "toy"]) == 0
    text = capsys.readouterr().out
    assert 'kind = "toy"' in text and "# rho = " in text and "\nlambda1 = " in text
    cfg = tmp_path / "toy.toml"
    cfg.write_text('[controller]\nkind = "toy"\nlambda1 = 400.0\nc1 = 40.0\n'
                   '[disturbance]\nkind = "none"\n[simulation]\nt_final = 2.0\n')
    bad = tmp_path / "bad.toml"
    bad.write_text('[controller]\nkind = "toy"\nrho = 1.0\n')
    with pytest.raises(gyroctl.ConfigError, match=r"controller\.rho: not used by "
                       r"controller kind toy"):
        load_config(bad)
    assert main(["simulate", "--config", str(cfg), "--out", str(tmp_path / "run")]) == 0
    # Python: design, both engines, the interconnection, the linear analysis.
    design = ControllerDesign(kind="toy", lambda1=400.0, c1=40.0)
    fast = simulate(design, disturbance=NONE, t_final=2.0)
    pc = simulate(design, disturbance=NONE, t_final=2.0, engine="python-control")
    np.testing.assert_allclose(fast.y, pc.y, rtol=0, atol=1e-9)  # same law, same RK4
    # Exact feedforward (nominal = true plant): e'' + 40 e' + 400 e = 0, a double pole
    # at -20, with e(0) = 0 and e'(0) = -qd'(0): e = e'(0) t exp(-20 t) (closed form).
    t = fast.time
    expected = -6.17 * t * np.exp(-20 * t)
    np.testing.assert_allclose(fast.signal("e_toy[0]"), expected, rtol=0, atol=1e-6)
    assert "e_toy[1]" in closed_loop(design).output_labels
    poles = np.sort_complex(linear_loop(design).poles)
    # Plant + feedforward + PD: s^2 + 40 s + 400 per axis; the integrators at 0.
    np.testing.assert_allclose(poles.real, [-20, -20, -20, -20, 0, 0], atol=1e-5)
    from gyroctl.plotting import _label
    assert _label("toy") == "TOY"


# -- 5. one nominal-model rule, one API -------------------------------------------------
def test_the_nominal_model_is_the_true_plant_unless_set(tmp_path):
    plant = PAPER_DIMENSIONLESS.replace(omega_x_sq=380.0, omega_z=0.2)
    # BPIDGSMC with the exact model, d = 0 and S(0) = 0 keeps S = 0 (docs, Theory: the
    # reduced dynamics; with a boundary layer S' = -(rho/phi) S - O(S^3)). What is left
    # is RK4's global error, O(h^4): about 7e-6 at h = 1e-3, 16 times less at h / 2.
    design = ControllerDesign(kind="bpidgsmc", boundary_layer=1.0)
    follows = simulate(design, plant=plant, disturbance=NONE, t_final=2.0)
    fine = simulate(design, plant=plant, disturbance=NONE, t_final=2.0, step=5e-4)
    s_h, s_h2 = (np.abs(r.signal("s[0]")).max() for r in (follows, fine))
    assert s_h < 1e-5 and 12 < s_h / s_h2 < 20
    # Pinned to the paper's device, the model no longer matches the plant: S ~ 0.5.
    pinned = simulate(design.replace(model=PAPER_PARAMETERS), plant=plant,
                      disturbance=NONE, t_final=2.0)
    assert np.abs(pinned.signal("s[0]")).max() > 0.1
    # The command line follows the same rule: [gyroscope] is the plant and the model.
    cfg = tmp_path / "c.toml"
    cfg.write_text("[gyroscope.dimensionless]\nomega_x_sq = 380.0\nomega_z = 0.2\n"
                   '[controller]\nkind = "bpidgsmc"\nboundary_layer = 1.0\n'
                   '[disturbance]\nkind = "none"\n[simulation]\nt_final = 2.0\n')
    assert main(["simulate", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 0
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert metrics["rms_error"] == follows.metrics["rms_error"]


def test_one_api_for_kinds_designs_and_parameter_types():
    # Physical parameters are converted wherever a model or plant is taken.
    d = ControllerDesign(kind="bpidgsmc", model=PAPER_PARAMETERS)
    assert d.model == PAPER_DIMENSIONLESS
    batch = simulate_batch("bpidgsmc", 2, plants=PAPER_PARAMETERS, disturbance=NONE,
                           settings=SimulationSettings(t_final=2.0))
    single = simulate("bpidgsmc", plant=PAPER_PARAMETERS, disturbance=NONE, t_final=2.0)
    assert batch.metrics[0]["rms_error"] == single.metrics["rms_error"]
    assert closed_loop("nbpidgsmc").nstates == 4 + 2 + 2 * 81
    with pytest.raises(ParameterError, match="workers = 0"):
        simulate_batch("bpidgsmc", 2, workers=0)
    with pytest.raises(ParameterError, match="controller = 'pid-of-my-dreams': must be one"):
        simulate("pid-of-my-dreams")


def test_modal_analysis_is_a_mapping():
    modes = gyroctl.modal_analysis(PAPER_DIMENSIONLESS)
    assert list(modes) == ["drive", "sense"] and len(modes) == 2
    assert dict(modes.items())["drive"] is modes["drive"]
    # Drive mode: the smaller |eigenvalue| of the state matrix (numpy, independently).
    lam = np.linalg.eigvals(gyroctl.gyroscope_statespace(PAPER_DIMENSIONLESS).A)
    assert modes["drive"].natural_frequency == pytest.approx(np.abs(lam).min(), rel=1e-12)


def test_short_horizon_warns_and_nulls_the_steady_state_metrics(tmp_path, capsys):
    with pytest.warns(UserWarning, match=r"t_final = 0.5 <= transient = 1"):
        resp = simulate("bpidgsmc", disturbance=NONE, t_final=0.5)
    assert resp.metrics["rms_error"] is None and resp.metrics["iae"] is not None
    with pytest.warns(UserWarning, match="transient"):
        simulate_batch("bpidgsmc", 1, settings=SimulationSettings(t_final=0.5))
    cfg = tmp_path / "c.toml"
    cfg.write_text("[simulation]\nt_final = 0.5\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the command line prints it instead
        assert main(["simulate", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert err.startswith("gyroctl simulate: warning: t_final = 0.5 <= transient = 1")


def test_the_nomenclature_tables_list_every_key_with_its_default_and_users():
    from gyroctl.spec import markdown_reference

    md = markdown_reference(SPEC)
    for dotted in SPEC.keys():
        table, key = SPEC.split(dotted)
        section = md.split(f"### `[{table}]`\n", 1)[1].split("\n### ", 1)[0]
        row = next(ln for ln in section.splitlines() if ln.startswith(f"| `{key}` |"))
        param = SPEC.param(dotted)
        assert f"`{json.dumps(param.to_config(param.default))}`" in row, dotted
    row = next(ln for ln in md.splitlines() if ln.startswith("| `rho` |"))
    assert row.endswith("| bpidgsmc, nbpidgsmc |")
