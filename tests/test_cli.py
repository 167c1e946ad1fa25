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
