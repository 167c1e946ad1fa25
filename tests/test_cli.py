"""The command-line program on model files (`rotorjax paper --quick` end to end: test_paper_conclusions.py)."""

import json

import equinox as eqx
import jax
import numpy as np
import pytest

import rotorjax as rj
from rotorjax.cli import main


# ---- rotorjax analyse / onset / export-example on model files ---------------------------------

def _random_sealed_rotor(seed):
    """A small random rotor with a Muszynska seal: unstable above a speed inside the sweep."""
    rng = np.random.default_rng(seed)
    steel = rj.Material(rho=7810.0, E=rng.uniform(2.0e11, 2.1e11), Poisson=0.3, name="steel")
    shaft = [rj.ShaftElement(rng.uniform(0.2, 0.3), 0.0, rng.uniform(0.045, 0.055), steel, eta_v=100.0)
             for _ in range(4)]
    disks = [rj.DiskElement(2, rng.uniform(15, 25), 0.08, 0.15)]
    bearings = [rj.BearingElement(n, kxx=rng.uniform(1e6, 2e6), cxx=rng.uniform(300, 600)) for n in (0, 4)]
    seal = rj.MuszynskaSeal(3, K0=rng.uniform(2e5, 4e5), D0=800.0, mf=0.2, tau0=0.45, b=0.5, n_exp=2.5,
                            clearance=3e-4)
    return rj.Rotor(shaft, disks, bearings, [seal])


def _run(capsys, argv):
    status = main(argv)
    return status, capsys.readouterr()


def test_analyse_and_onset_on_a_saved_random_rotor(tmp_path, capsys):
    rotor = _random_sealed_rotor(3)
    model = tmp_path / "model.toml"
    rj.save(rotor, model)
    d = tmp_path / "d"
    status, _ = _run(capsys, ["analyse", str(model), "--unbalance", "2:1e-4:0", "--out", str(d),
                              "--json", str(d / "a.json")])
    assert status == 0
    a = json.loads((d / "a.json").read_text())
    assert {p.name for p in d.glob("*.png")} == {"campbell.png", "mode_shapes.png", "unbalance_bode.png"}
    # The printed numbers are the public functions' on the loaded rotor.
    crit = rj.critical_speeds(rj.load(model), 3)
    np.testing.assert_allclose([c["speed"] for c in a["critical_speeds"]], np.asarray(crit.speed), rtol=1e-12)
    thr = a["stability_threshold"]
    assert thr["success"], thr["message"]
    lo, hi = 0.8 * thr["speed"], 1.3 * thr["speed"]

    status, out = _run(capsys, ["onset", str(model), "--unbalance", "2:1e-5:0", "--range", str(lo), str(hi),
                                "--n-bracket", "3", "--out", str(d), "--json", str(d / "o.json")])
    assert status == 0
    o = json.loads((d / "o.json").read_text())
    ref = rj.onset_speed(rotor, [rj.Unbalance(2, 1e-5)], (lo, hi), n_bracket=3)
    assert o["speed"] == pytest.approx(float(ref.speed), rel=1e-12)
    # Small unbalance, nearly centred orbit: the Floquet onset is close to the linear threshold.
    assert o["speed"] == pytest.approx(thr["speed"], rel=0.05)
    assert abs(complex(*o["critical_multiplier"])) == pytest.approx(1.0, abs=1e-6)
    names = [p["name"] for p in o["sensitivities"]["parameters"]]
    assert {"seal[0].K0", "bearing[0].cxx", "disk[0].m"} <= set(names)
    # The printed dw_s/dm of the disk (the implicit-function gradient, its reverse pass a kept
    # program) against a central difference (h = 1e-4 relative; the onset's root tolerance 1e-9
    # leaves the difference ~1e-5 relative, so 1e-3 bounds it with margin).
    raw = next(p["raw"] for p in o["sensitivities"]["parameters"] if p["name"] == "disk[0].m")
    m, h = float(rotor.disk_elements[0].m), 1e-4
    ws = [float(rj.onset_speed(eqx.tree_at(lambda r: r.disk_elements[0].m, rotor, m * (1 + s)),
                               [rj.Unbalance(2, 1e-5)], (lo, hi), n_bracket=3).speed) for s in (h, -h)]
    assert raw == pytest.approx((ws[0] - ws[1]) / (2 * h * m), rel=1e-3)
    assert "Sensitivities of w_s" in out.out and (d / "onset_sensitivities.png").exists()


def test_export_and_analyse_the_turbopump(tmp_path, capsys):
    model = tmp_path / "turbopump.json"
    assert main(["export-example", "turbopump", str(model)]) == 0
    loaded = rj.load(model)
    built = rj.examples.turbopump(6.5e7, seal=True)
    for x, y in zip(jax.tree_util.tree_leaves(loaded), jax.tree_util.tree_leaves(built)):
        assert np.array_equal(np.asarray(x), np.asarray(y))
    d = tmp_path / "d"
    status, out = _run(capsys, ["analyse", str(model), "--unbalance", "3:1e-4:0", "--out", str(d),
                                "--json", str(d / "a.json")])
    assert status == 0
    a = json.loads((d / "a.json").read_text())
    np.testing.assert_allclose([c["speed"] for c in a["critical_speeds"]],
                               np.asarray(rj.critical_speeds(built, 3).speed), rtol=1e-12)
    status, out = _run(capsys, ["onset", str(model), "--unbalance", "3:1e-5:0", "--range", "3000", "9000",
                                "--no-sensitivities", "--out", str(d), "--json", str(d / "o.json")])
    assert status == 0
    o = json.loads((d / "o.json").read_text())
    assert 3000 < o["speed"] < 9000 and "Onset speed of instability" in out.out


@pytest.mark.parametrize("argv, fragment", [
    (["analyse", "{bad}"], "shaft[0]"),
    (["analyse", "{missing}"], "missing.toml"),
    (["analyse", "{model}", "--unbalance", "9:1e-4:0"], "node 9 is out of range"),
    (["analyse", "{model}", "--unbalance", "x:1e-4"], "NODE:ME[:PHASE]"),
    (["onset", "{model}", "--range", "100", "200"], "--unbalance"),
    (["onset", "{model}", "--unbalance", "1:1e-4", "--range", "200", "100"], "0 < LO < HI"),
    (["analyse", "{model}", "--k", "1e7"], "--k applies to the built-in turbopump"),
])
def test_bad_input_is_one_line_not_a_traceback(tmp_path, capsys, argv, fragment):
    model = tmp_path / "model.toml"
    rj.save(rj.examples.rotor_example(), model)
    bad = tmp_path / "bad.toml"
    bad.write_text(model.read_text().replace("odl =", "odl_typo =", 1))
    files = dict(model=model, bad=bad, missing=tmp_path / "missing.toml")
    with pytest.raises(SystemExit) as exc:
        main([a.format(**files) for a in argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err
