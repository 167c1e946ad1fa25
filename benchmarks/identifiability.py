"""Is the paper's k = 1.5e7 onset speed determined by the data it publishes? `rj.prediction_band`.

The calibration (`rotorjax.paper.calibration`, run by `calibrate_turbopump.py`)
fits the unpublished turbopump geometry to the paper's Table 3 (45 critical
speeds) and the internal-damping level to Table 2's w_s = 3666.1 rad/s at
k = 6.5e7, then *predicts* w_s at k = 1.5e7 (paper 7727.4 rad/s; internal
damping, no seal: a linear rotor, so the eigenvalue threshold is its Floquet
onset) with the paper's design-2 damping changes. This script asks how much
that prediction is worth: `rotorjax.paper.calibration.onset_band` refits the
calibration from the shipped model (`rj.calibrate`) and returns
`rj.prediction_band` of w_s(1.5e7): its range over every model whose cost is
at most 1.1 times the best (the sigmas are weights, so "as well" is relative),
found by pinned refits. Each end model is checked with the public API.

``--pins`` instead refits with the prediction pinned at given values
(`rj.prediction_profile`); ``--write`` saves those refits as
``tests/data/turbopump_pinned_<w>.json`` for
`tests/test_calibration.py::test_design2_prediction_not_identified`;
``--check`` only checks the written files. ``--profile-from FILE ...`` adds
points to the stored band record (``rotorjax/paper/data/onset_band.json``, what
`rotorjax paper` prints): a refit pinned at each model's own w_s(1.5e7), started
from that model (the cost profile has several local minima; the band's own
refits from the fit may not reach a far pin).

Run from the repository root::

    .venv/bin/python benchmarks/identifiability.py            # the band (tens of minutes on 2 cores)
    .venv/bin/python benchmarks/identifiability.py --quick    # fewer refits, a looser end
    .venv/bin/python benchmarks/identifiability.py --pins 7000 7727.4 9500 --write
    .venv/bin/python benchmarks/identifiability.py --check    # the written refits only, ~1 min
    .venv/bin/python benchmarks/identifiability.py --quick --start tests/data/turbopump_pinned_9500.json --write-band
    .venv/bin/python benchmarks/identifiability.py --profile-from tests/data/turbopump_pinned_7727.json \
        tests/data/turbopump_pinned_7000.json                 # the shipped record: both, ~25 min
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

import rotorjax as rj
from rotorjax.paper import calibration as tc
from rotorjax.paper.tables import paper_tables

ROOT = Path(__file__).resolve().parents[1]
TEST_DATA = ROOT / "tests" / "data"
PAPER_WS = 7727.4  # Table 2, internal damping, k = 1.5e7


def report(rows):
    ws65 = next(r["ws"] for r in paper_tables()["table2"] if r["k"] == 6.5e7 and r["case"] == "internal damping")
    print(f"\npublic-API check (rotorjax.paper.turbopump.turbopump(k, geometry=...)); paper: Table 3, "
          f"w_s(6.5e7) = {ws65}, w_s(1.5e7) = {PAPER_WS} rad/s")
    print(f"{'model':>16} | {'Table 3 max|err|':>16} | {'w_s(6.5e7)':>10} | {'w_s(1.5e7)':>10} | {'vs paper':>8}")
    for name, g in rows:
        rel, (w1, w2) = tc.check(g)
        print(f"{name:>16} | {100 * np.nanmax(np.abs(rel)):15.3f}% | {w1:10.1f} | {w2:10.1f} | "
              f"{100 * (w2 / PAPER_WS - 1):+7.1f}%")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer refits and a looser end (rtol 0.25)")
    ap.add_argument("--tolerance", type=float, default=0.1, help="band: cost <= cost_min (1 + tolerance)")
    ap.add_argument("--pins", type=float, nargs="+", default=None, help="pinned refits at these w_s(1.5e7), rad/s")
    ap.add_argument("--write", action="store_true", help="with --pins: write tests/data/turbopump_pinned_<w>.json")
    ap.add_argument("--start", type=Path, default=None,
                    help="band: refit from this geometry file (turbopump.json format) instead of the shipped model")
    ap.add_argument("--write-band", action="store_true",
                    help="write the band to rotorjax/paper/data/onset_band.json (what `rotorjax paper` prints)")
    ap.add_argument("--profile-from", type=Path, nargs="+", default=None,
                    help="add pinned refits started from these models to rotorjax/paper/data/onset_band.json")
    ap.add_argument("--check", action="store_true", help="no refits: check tests/data/turbopump_pinned_*.json")
    args = ap.parse_args()
    t0 = time.perf_counter()
    progress = lambda e: print(f"  {e} ({time.perf_counter() - t0:.0f} s)", flush=True)
    rows = [("shipped", dict(tc.GEOMETRY))]
    if args.check:
        rows += [(f"pinned {p.stem.rsplit('_', 1)[1]}", json.loads(p.read_text()))
                 for p in sorted(TEST_DATA.glob("turbopump_pinned_*.json"))]
    elif args.profile_from:
        path = ROOT / "rotorjax" / "paper" / "data" / "onset_band.json"
        rec = json.loads(path.read_text())
        points = rec.setdefault("profile_from_models", [])
        for f in args.profile_from:
            g = json.loads(f.read_text())
            start = rj.calibrate(**tc.calibration_problem(start=tc.parameters(g)), max_steps=0, throw=False)
            _, (_, pin) = tc.check(g)
            P, cost, params = rj.prediction_profile(start, tc.design2_prediction(), [pin], pin_sigma=1e-4 * pin,
                                                    max_steps=25, ftol=1e-6)
            rel, _ = tc.check(tc.to_json(params[0], ""))
            points.append(dict(model=f.name, start_cost=float(start.cost), P=float(P[0]), cost=float(cost[0]),
                               table3_max_rel=float(np.nanmax(np.abs(rel)))))
            print(f"{f.name}: pinned at {pin:.1f}: cost {start.cost:.4f} -> {float(cost[0]):.4f} "
                  f"(c_min {rec['cost_min']:.4f}, threshold {rec['threshold']:.4f}), Table 3 max "
                  f"{100 * points[-1]['table3_max_rel']:.3f} %", flush=True)
        path.write_text(json.dumps(rec, indent=1) + "\n")
        print(f"wrote {path.relative_to(ROOT)}")
    elif args.pins:
        cal = rj.calibrate(**tc.calibration_problem(), max_steps=30, ftol=tc.FTOL, throw=False)
        sigma = 1e-4 * float(np.mean(args.pins))  # the pin: 1e-4 relative
        P, cost, params = rj.prediction_profile(cal, tc.design2_prediction(), args.pins, pin_sigma=sigma)
        for pin, p, c, q in zip(args.pins, P, cost, params):
            print(f"pinned {pin}: w_s(1.5e7) {p:.1f}, cost {c:.4e} (fit {cal.cost:.4e})")
            g = tc.to_json(q, f"benchmarks/identifiability.py: rotorjax.paper.calibration.calibration_problem refitted "
                           f"(rj.prediction_profile) with the k = 1.5e7 onset speed pinned to {pin} rad/s, "
                           "from the shipped rotorjax/paper/data/turbopump.json.")
            rows.append((f"pinned {pin:.0f}", g))
            if args.write:
                path = TEST_DATA / f"turbopump_pinned_{pin:.0f}.json"
                path.write_text(json.dumps(g, indent=1) + "\n")
                print(f"  wrote {path.relative_to(ROOT)}")
    else:
        start = "shipped" if args.start is None else tc.parameters(json.loads(args.start.read_text()))
        band, cal = tc.onset_band(quick=args.quick, tolerance=args.tolerance, callback=progress, start=start)
        print(f"\nrefit: {cal.message()}, cost {cal.cost:.4e}, Table 3 max|rel| "
              f"{np.abs(np.asarray(cal.relative_errors[:45])).max():.2e}")
        print(f"w_s(1.5e7) band (cost <= {band.threshold:.4e} = cost_min x {1 + args.tolerance}): "
              f"[{band.lo:.1f}, {band.hi:.1f}] rad/s, best fit {band.value:.1f}; {band.message()}; "
              f"{band.refits} refits; ends at a bound: {band.lo_bounded}, {band.hi_bounded}")
        print(f"paper's {PAPER_WS} {'IS' if band.contains(PAPER_WS) else 'is NOT'} in the band")
        rows += [("band low end", tc.to_json(band.lo_params, "")), ("band high end", tc.to_json(band.hi_params, ""))]
        if args.write_band:
            rec = tc.band_record(band, cal, f"benchmarks/identifiability.py{' --quick' if args.quick else ''}"
                                 f"{'' if args.start is None else ' --start ' + args.start.name} "
                                 f"--tolerance {args.tolerance}, {time.strftime('%Y-%m-%d')}", args.tolerance)
            path = ROOT / "rotorjax" / "paper" / "data" / "onset_band.json"
            path.write_text(json.dumps(rec, indent=1) + "\n")
            print(f"wrote {path.relative_to(ROOT)}")
    report(rows)
    print(f"total {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
