"""`rotorjax paper --quick` end to end, and the paper's five conclusions decided on its outputs.

Bai, Xu & Wang, "Effects of flexible support stiffness on the nonlinear dynamic
characteristics and stability of a turbopump rotor system", section 5
(conclusions 1-5), Tables 2-3 and Figs. 2-12 (shared/paper). The job runs once
for this module (`job`; the module's tests share one xdist worker); every test
reads its printed output and JSON, as a reader of the job would.

Each conclusion's test re-derives its claims from the JSON numbers with its own
arithmetic and checks (a) that the printed conclusions table agrees and (b) the
verdict itself: the claims that hold are asserted to hold; the claims rotorjax
does not reproduce (the README's "Reproduction" section says why) are asserted
not to, so that a change of verdict is a test failure, never a silent one.
"""

import contextlib
import io
import json

import numpy as np
import pytest

import rotorjax as rj
from rotorjax.cli import main
from rotorjax.paper import conclusions as cc
from rotorjax.paper import paper_tables
from margins import assert_below

pytestmark = pytest.mark.xdist_group("paper_job")  # one worker (loadfile keeps a file together anyway)

# Table 3 within 0.05 % (the acceptance; the fit reaches 0.042 %).
TABLE3_RTOL = 5e-4


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    js = out / "paper.json"
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(["paper", "--quick", "--out", str(out), "--json", str(js)]) == 0
    return out, json.loads(js.read_text()), text.getvalue()


def _claims(data, n):
    return {r["claim"]: r for r in data["conclusions"] if r["conclusion"] == n}


def test_paper_quick_writes_tables_and_figures(job):
    out, data, _ = job
    assert len(data["table3"]) == 15 and len(data["table2"]) == 4
    for row in data["table2"]:
        assert set(row) >= {"k", "case", "wc1", "wc2", "ws", "Omega"}
        assert row["case"] in ("internal damping", "seal and internal damping")
    # The printed numbers are what the public functions give.
    row = data["table3"][12]
    ref = rj.critical_speeds(rj.examples.turbopump(row["k"], seal=True), 3).speed
    np.testing.assert_allclose([row["wc1"], row["wc2"], row["wc3"]], np.asarray(ref), rtol=1e-9)
    names = {p.name for p in out.glob("*.png")}
    assert {"fig08_critical_speed_variation.png", "fig11_onset_vs_k.png", "fig12_onset_vs_seal_geometry.png"} <= names
    assert any(n.startswith("fig09") for n in names) and any(n.startswith("fig10") for n in names)
    for n in ("02", "03", "04", "05", "06", "07"):
        assert any(name.startswith(f"fig{n}") for name in names), n
    # Table 3 (Bai, Xu & Wang): every critical speed within 0.05 % of the paper, through the command.
    paper = paper_tables()
    got = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in data["table3"]])
    ref3 = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in paper["table3"]])
    np.testing.assert_allclose(got, ref3, rtol=TABLE3_RTOL)


def test_conclusion_1_agreement_with_test_data_and_the_effect_of_k(job):
    _, data, _ = job
    c = _claims(data, 1)
    test = {r["k"]: r for r in paper_tables()["table2"] if r["case"] == "test data"}
    seal = {r["k"]: r for r in data["table2"] if r["case"] == "seal and internal damping"}
    wc1_err = [abs(seal[k]["wc1"] / test[k]["wc1"] - 1) for k in (6.5e7, 1.5e7)]
    assert_below(max(wc1_err), 0.02)  # w_c1 within 2 % of the measured (1a)
    assert c["a"]["holds"]
    # 1b: w_s above the measured lower bound 3800 at 6.5e7, but 1.5e7's is far above the measured 6910
    assert seal[6.5e7]["ws"] > 3800.0
    assert seal[1.5e7]["ws"] / 6910.0 - 1 > cc.TEST_RTOL and not c["b"]["holds"]
    w = np.array([[r["wc1"] for r in data["table3"]]])
    assert w[0, -1] / w[0, 0] > 2 and seal[1.5e7]["ws"] / seal[6.5e7]["ws"] > 1.5 and c["c"]["holds"]


def _ratio(data, k, side, node):
    run = next(r for r in data["figs2_7"]["runs"] if r["k"] == k and r["side"] == side)
    s = run["supports"][str(node)]
    return (s["sub_amplitude_um"] or 0.0) / s["sync_amplitude_um"]


def test_conclusion_2_the_motion_at_each_support_from_the_spectra(job):
    _, data, _ = job
    c = _claims(data, 2)
    sig = cc.SUBSYNC_SIGNIFICANT
    below = [_ratio(data, k, "below", n) for k in (6.5e7, 1.5e7) for n in (4, 7)]
    assert_below(max(below), 1e-3)  # synchronous below w_s: no subsynchronous peak at all
    assert c["a"]["holds"]
    assert min(_ratio(data, 6.5e7, "above", n) for n in (4, 7)) >= sig and c["b"]["holds"]
    assert _ratio(data, 1.5e7, "above", 7) >= sig and c["c"]["holds"]
    row = next(r for r in data["table2"] if r["k"] == 1.5e7 and r["case"] == "seal and internal damping")
    assert 0 < row["Omega"] < 0.45 * row["ws"]  # a complex critical multiplier: Neimark-Sacker
    # 2d does not hold: at 1.5e7 the pump end carries the whirl too (far weaker than the turbine end)
    pump, turbine = _ratio(data, 1.5e7, "above", 4), _ratio(data, 1.5e7, "above", 7)
    assert pump >= sig and pump < 0.1 * turbine and not c["d"]["holds"]


def test_conclusion_3_critical_speeds_and_mode_shapes_against_k(job):
    _, data, _ = job
    c = _claims(data, 3)
    k = np.array([r["k"] for r in data["table3"]])
    w = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in data["table3"]])
    # 3a: w_c1 is concave in k (a stiffening support): above its chord everywhere inside
    chord = w[0, 0] + (w[-1, 0] - w[0, 0]) * (k - k[0]) / (k[-1] - k[0])
    assert np.all(w[1:-1, 0] > chord[1:-1]) and w[-1, 0] / w[0, 0] - 1 > cc.SIGNIFICANT and c["a"]["holds"]
    assert_below(abs(w[-1, 1] / w[0, 1] - 1), cc.SLIGHT)
    assert c["b"]["holds"]
    for j in (1, 2):
        resid = w[:, j] - np.polyval(np.polyfit(k, w[:, j], 1), k)
        assert 1 - resid @ resid / np.sum((w[:, j] - w[:, j].mean()) ** 2) >= cc.LINEAR_R2
    assert c["c"]["holds"]
    # 3d does not hold: the model's forward modes 2 and 3 keep their shapes between the designs
    mac = data["mode_shapes"]["mac"]
    assert len(mac) == 3 and all(0 <= m <= 1 + 1e-12 for m in mac)
    assert mac[0] >= cc.MAC_SAME and min(mac[1:]) >= cc.MAC_SAME and not c["d"]["holds"]


def test_conclusion_4_onset_speed_against_k(job):
    _, data, _ = job
    c = _claims(data, 4)
    f = data["fig11"]
    for key, claim in (("ws_internal", "a"), ("ws_seal", "b")):
        y = np.asarray(f[key], float)
        i = int(np.argmax(y))
        assert 0 < i < len(y) - 1 and c[claim]["holds"]  # rises, then falls
    ws = {(r["k"], r["case"]): r["ws"] for r in data["table2"]}
    d = {k: ws[(k, "seal and internal damping")] - ws[(k, "internal damping")] for k in (1.5e7, 6.5e7)}
    assert d[1.5e7] < 0 < d[6.5e7] and c["c"]["holds"]
    # 4d: the seal's effect is the larger at low k (the paper: -654 at 1.5e7 against +217 at 6.5e7)
    assert abs(d[1.5e7]) > abs(d[6.5e7]) and c["d"]["holds"]


def test_conclusion_5_seal_length_and_radius_both_flow_conventions(job):
    _, data, _ = job
    c = _claims(data, 5)
    fig = data["fig12"]
    for conv in ("paper", "pressure"):
        for key, panel in fig["conventions"][conv].items():
            w = np.array([[p["ws"] for p in row] for row in panel["points"]], float)
            assert np.isfinite(w).all(), (conv, key)
            np.testing.assert_allclose(panel["trends"]["dL"], w[:, -1] - w[:, 0], rtol=1e-12)
            np.testing.assert_allclose(panel["trends"]["dR"], w[-1, :] - w[0, :], rtol=1e-12)
    # The paper's convention (Re_a and dP held): every statement of conclusion 5 on the grid.
    paper = fig["conventions"]["paper"]
    hi, lo = paper["6.5e+07"]["trends"], paper["1.5e+07"]["trends"]
    assert np.all(np.asarray(hi["dL"]) > 0) and np.all(np.asarray(hi["dR"]) > 0)
    assert np.all(np.asarray(lo["dL"]) < 0) and np.all(np.asarray(lo["dR"]) < 0)
    for t in (hi, lo):
        assert t["mean_abs_dL"] > t["mean_abs_dR"]
    assert all(c[x]["holds"] for x in "abcde")
    # At the Table 1 seal both conventions are the same model: the same w_s.
    for key in ("6.5e+07", "1.5e+07"):
        np.testing.assert_allclose(paper[key]["table1"]["ws"], fig["conventions"]["pressure"][key]["table1"]["ws"],
                                   rtol=1e-6)
    # The self-consistent convention, as computed: the length trends as the paper, the radius trend not.
    p = fig["conventions"]["pressure"]
    assert np.all(np.asarray(p["6.5e+07"]["trends"]["dL"]) > 0) and np.all(np.asarray(p["1.5e+07"]["trends"]["dL"]) < 0)
    assert EXPECTED_PRESSURE_DR == {k: [bool(v > 0) for v in p[k]["trends"]["dR"]] for k in p}
    assert not c["f"]["holds"]


# Signs (True: w_s rises with R) of the self-consistent convention's radius trend at each of the
# quick grid's lengths (10.5, 21, 31.5 mm), as computed (README, "Fig. 12 both ways").
EXPECTED_PRESSURE_DR = {"6.5e+07": [True, False, False], "1.5e+07": [False, True, True]}


def test_the_job_prints_the_conclusions_operating_point_and_band(job):
    _, data, text = job
    assert "The paper's conclusions (section 5)" in text
    for r in data["conclusions"]:
        assert f"{r['conclusion']}{r['claim']}  {r['statement']}" in text
    assert {r["conclusion"] for r in data["conclusions"]} == {1, 2, 3, 4, 5}
    # the seal's operating point beside Table 1's Re_a
    op = data["seal_operating_point"]
    assert op["table1"]["Re_a"] == 3e5 and "Re_a" in text and "Table 1" in text
    for d in op["designs"].values():
        assert 1e3 < d["Re_a"] < 3e4 and d["sigma"] > 1 and d["leakage"] > 0
    # the band: one statement, with the calibrated model's prediction inside it
    b = data["band"]
    assert "is a prediction, not a fit" in text and "The paper's 7727.4" in text
    assert b["lo"] <= b["prediction"] <= b["hi"] and "inside its band" in text
    assert b["lo"] < b["hi"]
