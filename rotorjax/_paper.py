"""`rotorjax paper`: the paper's Tables 2-3 and Figures 2-12.

Everything is computed by the public functions a user calls. Reduced with
``quick`` (fewer stiffness points and steps per period) so that CI can run it.
"""

import json
import sys
import time

import numpy as np

TABLE2_KS = (6.5e7, 1.5e7)


def _progress(msg):
    print(f"[rotorjax paper] {msg}", file=sys.stderr, flush=True)


def _err(a, b):
    return 100.0 * (a / b - 1.0)


def table3(rj, jax, tables):
    ks = np.array([row["k"] for row in tables["table3"]])
    fn = jax.jit(jax.vmap(lambda k: rj.critical_speeds(rj.examples.turbopump(k, seal=True), 3).speed))
    w = np.asarray(fn(ks))
    rows = [dict(k=float(k), wc1=float(a), wc2=float(b), wc3=float(c)) for k, (a, b, c) in zip(ks, w)]
    return ks, w, rows


def table2(rj, jax, settings, quick):
    rows = []
    unb = rj.examples.turbopump_unbalance()
    for k in TABLE2_KS:
        r0 = rj.examples.turbopump(k)
        c0 = rj.critical_speeds(r0, 2).speed
        s0 = rj.stability_threshold(r0, (500.0, 20000.0), throw=False)
        rows.append(dict(k=k, case="internal damping", wc1=float(c0[0]), wc2=float(c0[1]),
                         ws=float(s0.speed), Omega=float(s0.whirl_frequency), method="eigenvalues"))
        r1 = rj.examples.turbopump(k, seal=True)
        c1 = rj.critical_speeds(r1, 2).speed
        lin = rj.stability_threshold(r1, (500.0, 20000.0), throw=False)
        hi = 1.6 * float(lin.speed)
        o = rj.onset_speed(r1, unb, (0.7 * float(lin.speed), hi), n_bracket=4, settings=settings,
                           throw=False)
        rows.append(dict(k=k, case="seal and internal damping", wc1=float(c1[0]), wc2=float(c1[1]),
                         ws=float(o.speed), Omega=float(o.whirl_frequency), method="Floquet",
                         ws_linearised_seal=float(lin.speed), status=int(o.status)))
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


def figures(rj, jax, out, ks, w3, tables, quick):
    from . import plotting
    import matplotlib.pyplot as plt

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
    for k, name in ((6.5e7, "fig09"), (1.5e7, "fig10")):
        r = rj.examples.turbopump(k, seal=True)
        m = rj.modal(r, float(rj.critical_speeds(r, 1).speed[0]), num_modes=8)
        fwd = [j for j in range(8) if int(m.whirl[j]) == 1][:3]
        plotting.mode_shapes(r, m, modes=fwd, path=out / f"{name}_mode_shapes_k{k:.1e}.png",
                             title=f"Forward modes, k = {k:.2g} N/m")
    plt.close("all")


def onset_sweep(rj, jax, settings, quick):
    import jax.numpy as jnp

    # the paper's range of k; quick: the two designs, both ends and the middle
    ks = jnp.asarray([0.5e7, 1.5e7, 4e7, 6.5e7, 7.5e7]) if quick else jnp.linspace(0.5e7, 7.5e7, 15)
    unb = tuple(rj.examples.turbopump_unbalance())
    lin = jax.jit(jax.vmap(lambda k: rj.stability_threshold(rj.examples.turbopump(k), (500.0, 20000.0),
                                                            throw=False).speed))(ks)
    seal = jax.jit(jax.vmap(lambda k: rj.onset_speed(rj.examples.turbopump(k, seal=True), unb,
                                                     (2500.0, 16000.0), n_bracket=5,
                                                     settings=settings, throw=False).speed))(ks)
    return np.asarray(ks), np.asarray(lin), np.asarray(seal)


def paper(out, quick=True, json_path=None):
    import jax

    import rotorjax as rj
    from ._paper_figures import response_figures, seal_geometry_figure

    t0 = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    tables = rj.examples.paper_tables()
    settings = rj.ShootingSettings(steps_per_period=32 if quick else 128)
    _progress("Table 3 (15 stiffnesses, vmapped critical speeds)")
    ks, w3, t3_rows = table3(rj, jax, tables)
    _progress("Table 2 (eigenvalue and Floquet onset speeds)")
    t2 = table2(rj, jax, settings, quick)
    print_tables(t2, t3_rows, tables)
    _progress("figure 12: onset speed vs seal length and radius (Floquet, both designs)")
    fig12 = seal_geometry_figure(rj, out, quick, _progress, settings)
    ws = {r["k"]: r["ws"] for r in t2 if r["case"] == "seal and internal damping"}
    _progress("figures 2-7: orbits, spectra and Poincare maps below / above w_s (PDIM)")
    responses = response_figures(rj, out, quick, _progress, ws)
    _progress("figures 8-10")
    figures(rj, jax, out, ks, w3, tables, quick)
    _progress("figure 11: onset speed vs k with and without the seal")
    kk, lin, seal = onset_sweep(rj, jax, settings, quick)
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(kk, lin, "o-", label="internal damping (eigenvalues)")
    ax.plot(kk, seal, "s-", label="seal + internal damping (Floquet)")
    ax.set_xlabel("k (N/m)")
    ax.set_ylabel("onset speed w_s (rad/s)")
    ax.grid(alpha=0.3)
    ax.set_title("Fig. 11: onset speed vs turbine-end support stiffness")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig11_onset_vs_k.png", dpi=120)
    result = dict(table2=t2, table3=t3_rows, figs2_7=responses, fig12=fig12,
                  fig11=dict(k=kk.tolist(), ws_internal=lin.tolist(), ws_seal=seal.tolist()))
    if json_path is not None:
        json_path.write_text(json.dumps(result, indent=1))
    _progress(f"done in {time.perf_counter() - t0:.0f} s; figures in {out}/")
    return result
