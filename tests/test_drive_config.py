"""Drive config: validation names the field, value and rule; layout and assembly."""

import math
from pathlib import Path

import numpy as np
import pytest

from camchain.config.base import ConfigError
from camchain.config.drive import load_drive
from camchain.drive import compile_drive, static_preload
from camchain.drive.cases import tw550_drive, tw550_drive_data, two_sprocket_drive


def _tw550_data():
    return tw550_drive_data()


def test_tw550_drive_validates_in_si():
    cfg = tw550_drive()
    assert cfg.chain.pitch == pytest.approx(6.35e-3)
    assert cfg.chain.link_mass == pytest.approx(2.2e-3)
    assert cfg.chain.bushing.stiffness == pytest.approx(5e7)
    assert cfg.run.crank_speed == pytest.approx(6000 * 2 * math.pi / 60)
    assert cfg.sense == -1.0  # clockwise crank


def test_unknown_key_is_named():
    data = _tw550_data()
    data["chain"]["colour"] = "blue"
    with pytest.raises(ConfigError, match="chain.colour"):
        load_drive(data)


def test_missing_unit_is_named_with_an_example():
    data = _tw550_data()
    data["chain"]["pitch"] = 6.35
    with pytest.raises(ConfigError, match=r"chain\.pitch.*missing unit"):
        load_drive(data)


def test_free_sprocket_without_inertia_is_refused():
    data = _tw550_data()
    del data["sprockets"][1]["inertia"]
    with pytest.raises(ConfigError, match="inlet.*inertia"):
        load_drive(data)


def test_exactly_one_driver():
    data = _tw550_data()
    data["sprockets"][1]["driver"] = True
    with pytest.raises(ConfigError, match=r"exactly one driver sprocket, got \['crank', 'inlet'\]"):
        load_drive(data)


def test_tensioner_must_push_a_pivoting_guide():
    data = _tw550_data()
    data["tensioners"][0]["guide"] = "tight_guide"
    with pytest.raises(ConfigError, match="fixed"):
        load_drive(data)


def test_a_chain_that_cannot_wrap_names_the_numbers():
    data = _tw550_data()
    data["chain"]["links"] = 120
    cfg = load_drive(data)
    with pytest.raises(ConfigError, match=r"120 links of 6.35 mm cannot wrap"):
        compile_drive(cfg)


def test_fixed_centre_drive_with_wrong_length_names_both_lengths():
    cfg = two_sprocket_drive(links=40)
    data = cfg.model_dump(mode="json")
    data["chain"]["links"] = 44
    with pytest.raises(ConfigError, match=r"44 links .* do not fit the path"):
        compile_drive(load_drive(data))


def test_a_chain_that_cannot_wrap_says_how_far_off_it_is_and_what_would_fit():
    data = _tw550_data()
    data["chain"]["links"] = 120
    with pytest.raises(ConfigError, match=r"76\.3 mm too short \(about 132 links would fit\)"):
        compile_drive(load_drive(data))
    cfg = two_sprocket_drive(links=40)
    data = cfg.model_dump(mode="json")
    data["chain"]["links"] = 44
    with pytest.raises(ConfigError, match=r"25\.5 mm too long \(about 40 links would fit\)"):
        compile_drive(load_drive(data))


def test_too_few_teeth_for_the_flank_angle_says_how_many_are_needed():
    data = _tw550_data()
    data["chain"]["flank_angle"] = "10 deg"
    data["sprockets"][0]["teeth"] = 12
    with pytest.raises(ConfigError, match=r"teeth = 12 too few .* teeth >= 26"):
        load_drive(data)


def test_flank_angle_range_in_the_message_is_the_one_checked():
    # Checked: 0.1 < flank_angle < 1.4 rad; the message said 6..80 deg.
    data = _tw550_data()
    data["chain"]["flank_angle"] = "5.7 deg"
    with pytest.raises(ConfigError, match=r"flank_angle = 5.7 deg: allowed 5.7 < angle < 80.2"):
        load_drive(data)


def test_bushing_smoothing_wider_than_the_clearance_is_refused():
    data = _tw550_data()
    data["chain"]["bushing"]["smoothing"] = "0.03 mm"
    with pytest.raises(ConfigError, match=r"smoothing = 0.03 mm must lie in \[0, clearance = 0.02"):
        load_drive(data)


def test_missing_cam_load_is_named():
    cfg = two_sprocket_drive()
    data = cfg.model_dump(mode="json")
    data["sprockets"][1]["load"] = {"kind": "valve_train", "camshaft": "exhaust"}
    with pytest.raises(ConfigError, match="exhaust"):
        compile_drive(load_drive(data))


def test_tw550_assembly_closes_and_the_static_preload_puts_the_plunger_mid_stroke():
    cfg = tw550_drive()
    model = compile_drive(cfg)
    # The taut wrap (before the static solve brings it to rest) closes.
    wrap = compile_drive(cfg, at_rest=False).wrap
    pitch_eff = cfg.chain.pitch + cfg.chain.bushing.clearance
    gaps = np.hypot(*np.diff(wrap.pins, axis=0).T)
    # Closing error spread over all joints stays far below the clearance.
    assert np.abs(gaps - pitch_eff).max() < 0.1 * cfg.chain.bushing.clearance
    assert set(wrap.touched) >= {"crank", "inlet", "exhaust", "slack_guide"}
    stroke = cfg.tensioners[0].stroke
    (x,) = model.wrap.plunger_x
    assert 0 < x < stroke
    assert model.free_plunger_travel[0] == pytest.approx(stroke - x)
    # The layout was chosen so that at rest the plunger sits mid-stroke.
    rest = static_preload(model)
    assert rest.attrs["converged"] == 1
    assert rest["plunger_displacement"].item() == pytest.approx(stroke / 2, abs=0.5e-3)
    # Guide on the pad: the plunger force is the spring force there (40 N at 6 mm,
    # 2.8 N/mm) plus the supply pressure on the plunger (the chamber at rest).
    x_rest = rest["plunger_displacement"].item()
    spring = 40.0 - 2800.0 * (x_rest - 6e-3)
    supply = 0.25e6 * math.pi * 0.012**2 / 4
    assert rest["plunger_force"].item() == pytest.approx(spring + supply, rel=0.02)


def test_regression_pins_on_a_sprocket_sit_at_its_teeth():
    # Bug: the chain was closed from one start point and placed from another,
    # so the pins of the last sprocket missed its teeth (of the taut wrap, on
    # R(p + c), that the static solve starts from).
    cfg = tw550_drive()
    model = compile_drive(cfg, at_rest=False)
    pins = model.wrap.pins[:-1]
    for k, s in enumerate(cfg.sprockets):
        rel = pins - np.array(s.centre)
        r = np.hypot(*rel.T)
        pitch_eff = cfg.chain.pitch + cfg.chain.bushing.clearance
        r_eff = pitch_eff / (2 * math.sin(math.pi / s.teeth))
        on = np.abs(r - r_eff) < 1e-6
        assert on.sum() >= 5, s.name
        rel_angle = np.arctan2(rel[on, 1], rel[on, 0]) - model.wrap.sprocket_angle[k]
        frac = rel_angle / (2 * math.pi / s.teeth)
        assert np.abs(frac - np.round(frac)).max() < 1e-3, s.name


def test_regression_static_preload_does_not_turn_the_crank():
    # Bug: the step that evaluates the relaxed state ran the crank at the
    # configured speed, a 1e-3 rad turn at 6000 rpm under the seated chain
    # that moved crank-side tensions by up to 2.8 N.
    fast = static_preload(compile_drive(tw550_drive()))
    slow = static_preload(compile_drive(tw550_drive(crank_speed="1000 rpm")))
    np.testing.assert_array_equal(fast["tension"].values, slow["tension"].values)


def _mirrored_tw550():
    """The tw550 drive mirrored about the y axis, turning counter-clockwise."""

    def mirror(p):
        x = p[0].strip()
        return [x[1:] if x.startswith("-") else "-" + x, p[1]]

    d = tw550_drive_data()
    d["crank_rotation"] = "ccw"
    for s in d["sprockets"]:
        s["centre"] = mirror(s["centre"])
    for g in d["guides"]:
        if "pivot" in g:
            g["pivot"] = mirror(g["pivot"])
        g["shoe"]["start"] = mirror(g["shoe"]["start"])
        g["shoe"]["end"] = mirror(g["shoe"]["end"])
    t = d["tensioners"][0]
    t["pad"] = mirror(t["pad"])
    t["axis_angle"] = f"{180 - float(t['axis_angle'].split()[0])} deg"
    return load_drive(d)


def test_mirrored_drive_turning_the_other_way_gives_the_mirrored_static_state():
    # Every sign that depends on the travel sense (tooth flanks, plate backs,
    # loads, assembly) is exercised: gravity is symmetric about the y axis.
    a = static_preload(compile_drive(tw550_drive()))
    b = static_preload(compile_drive(_mirrored_tw550()))
    np.testing.assert_allclose(b["link_x"], -a["link_x"], atol=2e-6)
    np.testing.assert_allclose(b["link_y"], a["link_y"], atol=2e-6)
    # Relaxation stops at 1 mm/s: the tensions agree to well below 0.5 N.
    np.testing.assert_allclose(b["tension"], a["tension"], atol=0.5)
    assert b["plunger_displacement"].item() == pytest.approx(
        a["plunger_displacement"].item(), abs=5e-6
    )


def test_a_drive_only_toml_runs_through_camchain_simulate(capsys):
    import json

    from camchain.cli import main

    toml = Path(__file__).resolve().parent.parent / "examples" / "roller_chain_drive.toml"
    assert main(["simulate", str(toml), "--rpm", "600 rpm", "--time", "0.17", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["drive"].endswith("roller_chain_drive.toml")
    stats = payload["cases"][0]["summary"]
    assert stats["slider_force_max_driven"] > 1000.0
    assert stats["tension_rms"] > 0


def test_time_and_revs_exclude_each_other(capsys):
    from camchain.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "tw550", "--time", "0.01", "--revs", "1"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "--revs" in err and "--time" in err
    assert "Traceback" not in err


def test_contact_parameters_carry_their_laws_units_and_hunt_crossley_refuses_damping():
    data = tw550_drive_data()
    for contact, words in [
        ({"stiffness": 1e8}, ["stiffness", "missing unit"]),
        ({"stiffness": "1e8 N/m^1.5"}, ["stiffness", "wrong unit"]),
        ({"damping": "3 N s/m^2"}, ["damping", "recurdyn"]),
        ({"m2": 3.0}, ["m2", "recurdyn"]),
        ({"law": "recurdyn", "m2": -1.0}, ["m2", "> 0"]),
        ({"law": "recurdyn", "stiffness": "1e8 N/m", "damping": "3 N s/m"}, ["damping"]),
    ]:
        data["tooth_contact"] = contact
        with pytest.raises(ConfigError) as err:
            load_drive(data)
        message = str(err.value)
        for w in words:
            assert w in message, (contact, message)
        assert "chain" not in message, "the whole config is not echoed"
    data["tooth_contact"] = {"stiffness": "3.2e10 N/m^1.5", "exponent": 1.5}
    assert load_drive(data).tooth_contact.stiffness == pytest.approx(3.2e10)
    data["tooth_contact"] = {"stiffness": "1e5 N/mm"}
    assert load_drive(data).tooth_contact.stiffness == pytest.approx(1e8)
    data["tooth_contact"] = {
        "law": "recurdyn",
        "stiffness": "1e8 N/m",
        "damping": "2e4 N s/m^2",
        "m2": 1.0,
        "m3": 1.0,
    }
    assert load_drive(data).tooth_contact.damping == pytest.approx(2e4)
    data["gravity"] = [0.0, -9.81]
    with pytest.raises(ConfigError, match="gravity"):
        load_drive(data)
    data["gravity"] = ["0 m/s^2", "-1 g0"]
    assert load_drive(data).gravity[1] == pytest.approx(-9.80665)


def test_a_tensioner_on_a_fixed_guide_is_refused_without_echoing_the_config():
    data = tw550_drive_data()
    data["tensioners"][0]["guide"] = "tight_guide"
    with pytest.raises(ConfigError) as err:
        load_drive(data)
    message = str(err.value)
    assert "fixed" in message and "tight_guide" in message
    assert len(message) < 300, message


def test_a_run_ending_before_the_settle_time_is_bad_input(capsys):
    from camchain.cli import main

    assert main(["simulate", "tw550", "--time", "0.005"]) == 2
    err = capsys.readouterr().err
    assert "settle" in err and "Traceback" not in err


def test_the_core_itself_refuses_non_finite_and_negative_values_naming_the_field():
    # Callers past the config (the typed spec, or JSON of their own) are
    # protected by the core's own checks.
    import dataclasses

    from camchain._core import Simulation

    spec = compile_drive(two_sprocket_drive(tensioned=True)).spec
    chain = dataclasses.replace(spec.chain, link_mass=math.nan)
    slider = dataclasses.replace(spec.sprockets[1].slider, damping=-1.0)
    sprockets = (spec.sprockets[0], dataclasses.replace(spec.sprockets[1], slider=slider))
    initial = dataclasses.replace(spec.initial, link_x=(math.inf, *spec.initial.link_x[1:]))
    for bad, words in [
        (dataclasses.replace(spec, chain=chain), "chain.link_mass = NaN: must be a finite"),
        (dataclasses.replace(spec, sprockets=sprockets), "sprockets[1].slider.damping = -1"),
        (dataclasses.replace(spec, initial=initial), "initial.link_x[0] = Infinity"),
        (dataclasses.replace(spec, gravity=(0.0, -math.inf)), "gravity[1] = -Infinity"),
    ]:
        with pytest.raises(ValueError) as err:
            Simulation(bad.to_json())
        assert words in str(err.value)


def test_a_refusal_by_the_core_is_bad_input_not_a_traceback(capsys, monkeypatch):
    # review5: the core's own checks of the assembled model (each the config
    # should repeat) reached the CLI as a ValueError traceback.
    import camchain.drive.compile as compile_module
    from camchain.cli import main

    def refuse(spec_json, *args, **kwargs):
        raise ValueError("chain.shape.flank_t_max = 1e-3: must exceed flank_t_min 2e-3")

    monkeypatch.setattr(compile_module, "Simulation", refuse)
    assert main(["simulate", "tw550", "--revs", "1"]) == 2
    err = capsys.readouterr().err
    assert "assembled model is refused" in err and "chain.shape.flank_t_max = 1e-3" in err
    assert "Traceback" not in err
