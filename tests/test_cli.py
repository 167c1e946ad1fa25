"""The command-line program: `rotorjax paper --quick --json` end to end."""

import json

import numpy as np

import rotorjax as rj
from rotorjax.cli import main


def test_paper_quick_writes_tables_and_figures(tmp_path):
    out, js = tmp_path / "figs", tmp_path / "paper.json"
    assert main(["paper", "--quick", "--out", str(out), "--json", str(js)]) == 0
    data = json.loads(js.read_text())
    assert len(data["table3"]) == 15 and len(data["table2"]) == 4
    for row in data["table2"]:
        assert set(row) >= {"k", "case", "wc1", "wc2", "ws", "Omega"}
        assert row["case"] in ("internal damping", "seal and internal damping")
    # The printed numbers are what the public functions give.
    row = data["table3"][12]
    ref = rj.critical_speeds(rj.examples.turbopump(row["k"], seal=True), 3).speed
    np.testing.assert_allclose([row["wc1"], row["wc2"], row["wc3"]], np.asarray(ref), rtol=1e-9)
    names = {p.name for p in out.glob("*.png")}
    assert {"fig08_critical_speed_variation.png", "fig11_onset_vs_k.png"} <= names
    assert any(n.startswith("fig09") for n in names) and any(n.startswith("fig10") for n in names)
    for n in ("02", "03", "04", "05", "06", "07", "12"):
        assert any(name.startswith(f"fig{n}") for name in names), n

    # The calibration acceptance, through the command a user runs: every Table 3
    # critical speed within 0.1 % of the paper (Bai, Xu & Wang, Table 3).
    paper = rj.examples.paper_tables()
    got = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in data["table3"]])
    ref3 = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in paper["table3"]])
    np.testing.assert_allclose(got, ref3, rtol=1e-3)
    # The paper's Table 2 finding: the seal raises w_s at k = 6.5e7 and lowers it at 1.5e7.
    ws = {(r["k"], r["case"]): r["ws"] for r in data["table2"]}
    assert ws[(6.5e7, "seal and internal damping")] > ws[(6.5e7, "internal damping")]
    assert ws[(1.5e7, "seal and internal damping")] < ws[(1.5e7, "internal damping")]
    # Figs. 2-7: above w_s a subsynchronous whirl appears at the turbine-end support (node 7).
    runs = data["figs2_7"]["runs"]
    for k in (6.5e7, 1.5e7):
        below = next(r for r in runs if r["k"] == k and r["side"] == "below")
        above = next(r for r in runs if r["k"] == k and r["side"] == "above")
        sub_below = below["supports"]["7"]["sub_amplitude_um"] or 0.0  # None: no subsynchronous peak
        assert above["supports"]["7"]["sub_amplitude_um"] > 10 * sub_below
