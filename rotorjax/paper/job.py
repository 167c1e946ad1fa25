"""The paper job (`rotorjax paper`): the paper's Tables 2-3 and Figures 2-12.

Everything is computed by the public functions a user calls. Reduced with
``quick`` (fewer stiffness points and steps per period) so that CI can run it.
"""

import json
import sys
import time

import jax
import numpy as np

import rotorjax as rj

from . import turbopump as tp
from .figures import json_safe, pyplot, response_figures
from .seal import ONSET_RANGE, onset_point, seal_geometry_figure
from .tables import load, paper_tables

TABLE2_KS = (6.5e7, 1.5e7)


def _progress(msg):
    print(f"[rotorjax paper] {msg}", file=sys.stderr, flush=True)


def _err(a, b):
    return 100.0 * (a / b - 1.0)


def table3(tables):
    """Table 3: the forward critical speeds with the seal at the paper's 15 stiffnesses (vmapped)."""
    ks = np.array([row["k"] for row in tables["table3"]])
    fn = jax.jit(jax.vmap(lambda k: rj.critical_speeds(tp.turbopump(k, seal=True), 3)))
    res = fn(ks)
    w, ok = np.asarray(res.speed), np.asarray(res.converged)
    if not ok.all():
        _progress(f"WARNING: critical speeds not converged at k = {ks[~ok.all(1)].tolist()} N/m")
    rows = [dict(k=float(k), wc1=float(a), wc2=float(b), wc3=float(c), converged=bool(o.all()))
            for k, (a, b, c), o in zip(ks, w, ok)]
    return ks, w, rows


def _threshold(k):
    """Table 2's internal-damping case: the linear onset speed without the seal."""
    return rj.stability_threshold(tp.turbopump(k), ONSET_RANGE, throw=False)


def table2(settings, ks3, w3):
    """Table 2. The Floquet points are `seal.onset_point` calls, the
    function Figs. 11 and 12 use, so one compiled `onset_speed` serves all three;
    the critical speeds with the seal are Table 3's (`ks3`, `w3`): the same model."""
    rows = []
    for k in TABLE2_KS:
        c1 = w3[list(ks3).index(k)]
        c0 = rj.critical_speeds(tp.turbopump(k), 2).speed
        s0 = _threshold(k)
        rows.append(dict(k=k, case="internal damping", wc1=float(c0[0]), wc2=float(c0[1]),
                         ws=float(s0.speed), Omega=float(s0.whirl_frequency), method="eigenvalues"))
        o = onset_point(k, tp.SEAL_LENGTH, tp.SEAL_RADIUS, settings)
        rows.append(dict(k=k, case="seal and internal damping", wc1=float(c1[0]), wc2=float(c1[1]),
                         ws=o["ws"], Omega=o["whirl"], method="Floquet",
                         ws_linearised_seal=o["ws_linearised_seal"], success=o["success"],
                         message=o["message"]))
        _progress(f"Table 2 at k = {k:.2g} done")
    return rows


def print_tables(t2, t3_rows, tables):
    print("\nTable 3: forward critical speeds (rad/s), rotorjax vs paper (with the seal)")
    print(f"{'k (N/m)':>10} " + " ".join(f"{'wc' + str(i):>9} {'paper':>9} {'err %':>7}" for i in (1, 2, 3)))
    errs = []
    for row, ref in zip(t3_rows, tables["table3"]):
        cells = []
        for key in ("wc1", "wc2", "wc3"):
            e = _err(row[key], ref[key])
            errs.append(abs(e))
            cells.append(f"{row[key]:9.2f} {ref[key]:9.2f} {e:7.3f}")
        print(f"{row['k']:10.3g} " + " ".join(cells))
    print(f"max |error| {max(errs):.3f} %, mean {np.mean(errs):.3f} %")
    print("\nTable 2 (rad/s), rotorjax vs paper")
    paper = {(r["k"], r["case"]): r for r in tables["table2"]}
    for row in t2:
        ref = paper[(row["k"], row["case"])]
        lo, hi = ref["Omega"]
        print(f"k = {row['k']:.2g}, {row['case']:26s}: wc1 {row['wc1']:8.1f} ({ref['wc1']:.1f}, "
              f"{_err(row['wc1'], ref['wc1']):+.2f} %)  wc2 {row['wc2']:8.1f} ({ref['wc2']:.1f}, "
              f"{_err(row['wc2'], ref['wc2']):+.2f} %)  ws {row['ws']:8.1f} ({ref['ws']:.1f}, "
              f"{_err(row['ws'], ref['ws']):+.2f} %)  Omega {row['Omega']:7.1f} (paper {lo}-{hi})")


def figures(out, ks, w3, tables):
    """Figs. 8-10: the critical-speed variation with k and the forward mode shapes at both designs."""
    from rotorjax import plotting

    plt = pyplot()
    rel = w3 / w3[0] - 1.0
    fig, ax = plt.subplots(figsize=(6, 4))
    ref = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in tables["table3"]])
    for j in range(3):
        ax.plot(ks, 100 * rel[:, j], "-", label=f"w_c{j + 1} rotorjax")
        ax.plot(ks, 100 * (ref[:, j] / ref[0, j] - 1), "x", color=f"C{j}", label=f"w_c{j + 1} paper")
    ax.set_xlabel("k (N/m)")
    ax.set_ylabel("relative change from k = 5e6 (%)")
    ax.set_title("Fig. 8: critical-speed variation with support stiffness")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fig08_critical_speed_variation.png", dpi=120)
    for k, name in ((6.5e7, "fig09"), (1.5e7, "fig10")):  # at w_c1, from Table 3
        r = tp.turbopump(k, seal=True)
        m = rj.modal(r, float(w3[list(ks).index(k), 0]), num_modes=8)
        fwd = [j for j in range(8) if int(m.whirl[j]) == 1][:3]
        plotting.mode_shapes(r, m, modes=fwd, path=out / f"{name}_mode_shapes_k{k:.1e}.png",
                             title=f"Forward modes, k = {k:.2g} N/m")
    plt.close("all")


def onset_sweep(settings, quick, t2):
    """Fig. 11's points. Unbatched calls of the functions Table 2 and Fig. 12
    already compiled (a vmapped sweep would compile anew, ~100 s on 2 cores,
    against ~1 s per point to run); Table 2's two designs are reused."""
    # the paper's range of k; quick: the two designs, both ends and the middle
    ks = [0.5e7, 1.5e7, 4e7, 6.5e7, 7.5e7] if quick else [float(k) for k in np.linspace(0.5e7, 7.5e7, 15)]
    done = {(r["k"], r["case"]): r for r in t2}
    lin, seal, success = [], [], []
    for k in ks:
        row = done.get((k, "internal damping"))
        lin.append(row["ws"] if row else float(_threshold(k).speed))
        row = done.get((k, "seal and internal damping"))
        o = row if row else onset_point(k, tp.SEAL_LENGTH, tp.SEAL_RADIUS, settings)
        seal.append(o["ws"] if o["success"] else np.nan)
        success.append(o["success"])
    return np.asarray(ks), np.asarray(lin), np.asarray(seal), success


def fig11(out, kk, lin, seal, tables):
    """Fig. 11: w_s against k with and without the seal, with the paper's Table 2
    points and test data (its "> 3800" drawn as a lower bound)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(kk, lin, "o-", label="internal damping (eigenvalues)")
    ax.plot(kk, seal, "s-", label="seal + internal damping (Floquet)")
    styles = {"internal damping": ("x", "C0"), "seal and internal damping": ("+", "C1"), "test data": ("*", "k")}
    labelled = set()
    for r in tables["table2"]:
        ws, marker = r["ws"], styles[r["case"]][0]
        if isinstance(ws, str):
            ws, marker = float(ws.lstrip("> ")), "^"
        key = (r["case"], marker)
        label = None if key in labelled else f"paper, {r['case']}" + (" (a lower bound)" if marker == "^" else "")
        labelled.add(key)
        ax.plot(r["k"], ws, marker, color=styles[r["case"]][1], ms=10, mew=2, ls="none", label=label)
    ax.set_xlabel("k (N/m)")
    ax.set_ylabel("onset speed w_s (rad/s)")
    ax.grid(alpha=0.3)
    ax.set_title("Fig. 11: onset speed vs turbine-end support stiffness")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig11_onset_vs_k.png", dpi=120)
    plt.close(fig)


PAPER_WS_DESIGN2 = 7727.4  # Table 2, internal damping, k = 1.5e7 N/m (rad/s)


def onset_band_record(recompute=False, quick=True):
    """The prediction band of w_s at k = 1.5e7 (internal damping) as a dict.

    Stored: ``data/onset_band.json``, written by ``benchmarks/identifiability.py
    --write-band`` (tens of minutes: a refit of the whole calibration, then pinned
    refits at each end). `recompute`: run `rotorjax.paper.calibration.onset_band`
    now instead (`quick` as for the job).
    """
    if not recompute:
        return load("onset_band.json")
    from .calibration import band_record, onset_band

    band, cal = onset_band(quick=quick, callback=lambda e: _progress(f"band: {e}"))
    return band_record(band, cal, "rotorjax paper --band" + (" --quick" if quick else ""))


def band_verdict(rec, value=PAPER_WS_DESIGN2):
    """What the stored band record says of `value`: a dict with ``inside`` (True, False, or None
    when the record cannot tell), ``known`` (the range of refits below the threshold) and the
    cost ``c_value`` of the refit pinned nearest `value` (None if there is none)."""
    points = list(zip(rec["profile_values"], rec["profile_costs"]))
    points += [(q["P"], q["cost"]) for q in rec.get("profile_from_models", [])]
    inside = [P for P, c in points if c <= rec["threshold"]]
    near = [(abs(P - value), c) for P, c in points if abs(P - value) <= 1e-3 * value]
    c_value = min(near)[1] if near else None
    if rec["success"]:
        verdict = rec["lo"] <= value <= rec["hi"]
    elif c_value is not None:
        verdict = c_value <= rec["threshold"]
    else:
        verdict = None
    return dict(inside=verdict, known=(min(inside), max(inside)) if inside else None, c_value=c_value)


def print_band(rec):
    v = band_verdict(rec)
    cmin, thr = rec["cost_min"], rec["threshold"]
    print(f"\nw_s at k = 1.5e7 (internal damping) is a prediction, not a fit. Its band: every model that fits "
          f"Table 3 and w_s(6.5e7) as well as the calibration (cost <= {thr:.4g} = c_min {cmin:.4g} x "
          f"{1 + rec['tolerance']:g}; {rec['source']}):")
    if rec["success"]:
        print(f"  [{rec['lo']:.1f}, {rec['hi']:.1f}] rad/s, best fit {rec['value']:.1f}")
    else:
        known = "none" if v["known"] is None else f"[{v['known'][0]:.1f}, {v['known'][1]:.1f}]"
        print(f"  ends not located (the farthest pinned refits stayed above the threshold: upper bounds of "
              f"the cost profile only); refits inside it span {known} rad/s, "
              f"best fit {rec['value']:.1f}")
    if v["c_value"] is not None:
        print(f"  a refit pinned at the paper's {PAPER_WS_DESIGN2} reaches cost {v['c_value']:.4g} "
              f"= c_min x {v['c_value'] / cmin:.3f}")
    said = {True: "inside the band", False: "OUTSIDE the band (its best pinned refit stays above the threshold)",
            None: "not decided by this record"}[v["inside"]]
    print(f"  the paper's {PAPER_WS_DESIGN2} rad/s is {said}")


def run(out, quick=True, json_path=None, band=False):
    """The paper job: print Tables 2-3 against the paper's, write Figs. 2-12 into `out`.

    **Arguments:** `out`: output folder (a `pathlib.Path`, created if missing);
    `quick`: reduced sizes (fewer stiffness points and steps per period, for
    CI); `json_path`: where to write every printed number as JSON (None: nowhere);
    `band`: recompute the w_s(1.5e7) prediction band (`onset_band_record`)
    instead of printing the stored one.

    **Returns:** the numbers, a dict: ``table2``, ``table3``, ``band``, ``figs2_7``
    (`response_figures`), ``fig12`` (`seal_geometry_figure`) and ``fig11``.
    """
    t0 = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    tables = paper_tables()
    settings = rj.ShootingSettings(steps_per_period=32 if quick else 128)
    _progress("Table 3 (15 stiffnesses, vmapped critical speeds)")
    ks, w3, t3_rows = table3(tables)
    _progress("Table 2 (eigenvalue and Floquet onset speeds)")
    t2 = table2(settings, ks, w3)
    print_tables(t2, t3_rows, tables)
    if band:
        _progress("the w_s(1.5e7) prediction band (refit and pinned refits: tens of minutes)")
    band_rec = onset_band_record(recompute=band, quick=quick)
    print_band(band_rec)
    _progress("figure 12: onset speed vs seal length and radius (Floquet, both designs)")
    fig12 = seal_geometry_figure(out, quick, _progress, settings)
    ws = {r["k"]: r["ws"] for r in t2 if r["case"] == "seal and internal damping"}
    _progress("figures 2-7: orbits, spectra and Poincare maps below / above w_s (PDIM)")
    responses = response_figures(out, quick, _progress, ws)
    _progress("figures 8-10")
    figures(out, ks, w3, tables)
    _progress("figure 11: onset speed vs k with and without the seal")
    kk, lin, seal, success = onset_sweep(settings, quick, t2)
    fig11(out, kk, lin, seal, tables)
    result = dict(table2=t2, table3=t3_rows, band=band_rec, figs2_7=responses, fig12=fig12,
                  fig11=dict(k=kk.tolist(), ws_internal=lin.tolist(),
                            ws_seal=[None if not np.isfinite(v) else float(v) for v in seal],
                            success_seal=success))
    if json_path is not None:
        json_path.write_text(json.dumps(json_safe(result), indent=1))
    _progress(f"done in {time.perf_counter() - t0:.0f} s; figures in {out}/")
    return result
