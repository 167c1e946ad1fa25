"""After the onset: is the turbopump's Neimark–Sacker bifurcation super- or subcritical?

Not a timing: a study by long PDIM runs on both sides of ``w_s``, at both
support stiffnesses of the paper (k = 6.5e7 and 1.5e7 N/m), with the seal.

For each k:

1. ``w_s`` by `onset_speed` (Floquet, the same steps per revolution as the runs
   below, so the runs and the shooting see the same discrete system).
2. **Up**: at speeds ``r w_s`` with ``r > 1`` each run starts at the synchronous
   periodic orbit (`periodic_response`) plus a small perturbation, so its whirl
   grows towards the saturated amplitude from below.
3. **Down-sweep**: from the end of the largest up-run, a quasi-static sweep down
   through the same speeds and on below ``w_s``, each run starting where the
   previous one ended; above ``w_s`` its whirl approaches the saturated
   amplitude from above, so the two runs bracket it.
4. The **whirl amplitude** at each speed: the largest distance, over the last
   `TAIL_REVS` revolutions, of the disk node's once-per-revolution (Poincaré)
   samples from the synchronous orbit's fixed point, at the seal node (0 on a stable synchronous
   orbit; the radius of the invariant circle around it after a Neimark–Sacker
   bifurcation).

Reading the figure: a **supercritical** bifurcation grows a small whirl
continuously from zero, ``A ~ sqrt(w - w_s)``, and the down-sweep lands on the
same curve, with no whirl below ``w_s``. A **subcritical** one jumps to a
large whirl at ``w_s``, and the down-sweep keeps it below ``w_s`` (hysteresis).

Usage::

    .venv/bin/python benchmarks/onset_criticality.py [--out DIR] [--revs N]

Writes ``onset_criticality.png`` and ``onset_criticality.json`` to DIR
(default ``rotorjax_out/``) and prints the table and the verdict. About 8 min
on 2 cores.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

import rotorjax as rj

KS = (6.5e7, 1.5e7)
STEPS_PER_REV = 32
UP = (1.002, 1.005, 1.01, 1.02, 1.04)  # from the perturbed synchronous orbit
DOWN = (1.04, 1.02, 1.01, 1.005, 1.002, 0.998, 0.995, 0.99, 0.98)  # each from the previous end state
TAIL_REVS = 300
T0 = time.perf_counter()


def progress(msg):
    print(f"[{time.perf_counter() - T0:7.1f} s] {msg}", flush=True)


def run(rotor, unb, speed, revs, x0):
    """`revs` revolutions at `speed`, saved once per revolution (t = n T exactly)."""
    T = 2 * np.pi / speed
    n = rotor.ndof
    return rj.time_response(rotor, speed, revs * T, T / STEPS_PER_REV, unb, (x0[:n], x0[n:]),
                            save_every=STEPS_PER_REV, throw=False)


def whirl_amplitude(resp, fixed_point, node):
    """``(A_end, A_mid)``: max over the last TAIL_REVS Poincaré samples of |q_node(nT) - q*_node|
    (m), and the same over the TAIL_REVS samples ending half-way through the run; their ratio says
    whether the whirl is still growing, decaying or saturated."""
    i = [4 * node, 4 * node + 1]
    d = np.linalg.norm(np.asarray(resp.q)[:, i] - np.asarray(fixed_point)[i], axis=1)
    half = len(d) // 2
    return float(np.max(d[-TAIL_REVS:])), float(np.max(d[half - TAIL_REVS:half]))


def one(rotor, unb, settings, ws, r, revs, start, sweep, node, clearance):
    """One run at ``r w_s`` from `start` (None: the perturbed synchronous orbit)."""
    w = r * ws
    n = rotor.ndof
    orbit = rj.periodic_response(rotor, w, unb, settings=settings, throw=False)
    x0 = np.asarray(orbit.x0)
    if start is None:
        start = x0 + 1e-3 * np.max(np.abs(x0[:n])) * np.sign(np.arange(2 * n) % 3 - 1)
    resp = run(rotor, unb, w, revs, start)
    A, A_mid = whirl_amplitude(resp, x0, node) if bool(resp.success) else (np.nan, np.nan)
    row = dict(sweep=sweep, ratio=r, speed=w, amplitude=A, amplitude_mid=A_mid, eccentricity=A / clearance,
               success=bool(resp.success), message=resp.message())
    progress(f"  {sweep:4s} {r:.3f} w_s = {w:8.1f} rad/s: whirl {A * 1e6:9.3f} um = {A / clearance:6.3f} c "
             f"(half-way {A_mid * 1e6:9.3f} um)  {resp.message()[:24]}")
    end = np.concatenate([np.asarray(resp.q[-1]), np.asarray(resp.qdot[-1])]) if bool(resp.success) else None
    return row, end


def study(k, revs):
    rotor = rj.examples.turbopump(k, seal=True)
    unb = tuple(rj.examples.turbopump_unbalance())
    settings = rj.ShootingSettings(steps_per_period=STEPS_PER_REV)
    lin = float(rj.stability_threshold(rotor, (500.0, 20000.0)).speed)
    ws = float(rj.onset_speed(rotor, unb, (0.7 * lin, 1.6 * lin), n_bracket=4, settings=settings).speed)
    seal = rotor.seal_elements[0]
    node, clearance = seal.n, float(seal.clearance)
    progress(f"k = {k:.2g} N/m: w_s = {ws:.2f} rad/s (Floquet, {STEPS_PER_REV} steps/rev); whirl at the "
             f"seal, node {node}, clearance {clearance * 1e6:.0f} um")
    rows, end = [], None
    for r in UP:
        row, end = one(rotor, unb, settings, ws, r, revs, None, "up", node, clearance)
        rows.append(row)
    if end is None:
        return dict(k=k, ws=ws, node=node, rows=rows, verdict="undetermined (the largest up-sweep run faulted)")
    for r in DOWN:  # quasi-static down-sweep: each run starts where the previous one ended
        row, new = one(rotor, unb, settings, ws, r, revs, end, "down", node, clearance)
        rows.append(row)
        end = end if new is None else new
    return dict(k=k, ws=ws, node=node, clearance=clearance, rows=rows, verdict=verdict(rows))


def verdict(rows):
    """Subcritical: below w_s a large whirl neither decays nor is small (a stable large cycle
    coexists with the stable synchronous orbit: hysteresis). Supercritical: every whirl below w_s
    decays, and above w_s it saturates at an amplitude that vanishes as w -> w_s (A^2 linear in
    w - w_s through zero)."""
    ok = [r for r in rows if np.isfinite(r["amplitude"])]
    A_big = max(r["amplitude"] for r in ok)
    below = [r for r in ok if r["sweep"] == "down" and r["ratio"] < 1]
    survives = [r["ratio"] for r in below
                if r["amplitude"] > 0.05 * A_big and r["amplitude"] >= 0.9 * r["amplitude_mid"]]
    if survives:
        return f"subcritical (hysteresis: the whirl survives down to {min(survives):.3f} w_s)"
    # Above w_s the up-run (growing) and the down-run (shrinking) bracket the saturated whirl.
    up = {r["ratio"]: r["amplitude"] for r in ok if r["sweep"] == "up"}
    down = {r["ratio"]: r["amplitude"] for r in ok if r["sweep"] == "down" and r["ratio"] > 1}
    both = sorted(set(up) & set(down))
    brackets = ", ".join(f"{r:.3f}: {1e6 * min(up[r], down[r]):.0f}-{1e6 * max(up[r], down[r]):.0f} um"
                         for r in both)
    return (f"supercritical (every whirl started below w_s decays, down to {min(r['ratio'] for r in below):.3f} "
            f"w_s, so no large whirl coexists with the stable synchronous orbit; above w_s the whirl "
            f"saturates, bracketed by the up- and down-sweeps at w/w_s = {brackets})")


def figure(results, path):
    """Whirl amplitude against speed / w_s: up-runs (circles) and the down-sweep (triangles);
    filled where the run ended saturated (last and half-way amplitudes within 5 %), hollow
    where it was still growing or decaying (its end amplitude bounds the steady whirl)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(5.8 * len(results), 4.2))
    for ax, res in zip(np.atleast_1d(axes), results):
        c = res.get("clearance", np.nan)
        for sweep, marker, colour in (("up", "o", "C0"), ("down", "v", "C1")):
            rr = [r for r in res["rows"] if r["sweep"] == sweep and np.isfinite(r["amplitude"])]
            x = np.array([r["ratio"] for r in rr])
            A = np.array([1e6 * r["amplitude"] for r in rr])
            sat = np.array([abs(r["amplitude"] - r["amplitude_mid"]) <= 0.05 * max(r["amplitude"], 1e-30)
                            for r in rr])
            start = "from the perturbed synchronous orbit" if sweep == "up" else "quasi-static down-sweep"
            ax.plot(x, A, "-" if sweep == "up" else "--", color=colour, lw=1, label=f"{sweep}: {start}")
            ax.plot(x[sat], A[sat], marker, color=colour, ms=7)
            ax.plot(x[~sat], A[~sat], marker, color=colour, ms=7, mfc="none")
        ax.plot([], [], "ko", mfc="none", label="hollow: still growing / decaying at the end")
        ax.axvline(1.0, color="k", lw=0.8)
        ax.set_ylim(bottom=0)
        ax.text(1.0, ax.get_ylim()[1] * 0.97, " w_s", va="top")
        ax.set_xlabel("speed / w_s")
        ax.set_ylabel("whirl amplitude at the seal (um)")
        if np.isfinite(c):
            sec = ax.secondary_yaxis("right", functions=(lambda a, c=c: a / (1e6 * c), lambda e, c=c: e * 1e6 * c))
            sec.set_ylabel("seal eccentricity ratio")
        ax.set_title(f"k = {res['k']:.2g} N/m, w_s = {res['ws']:.1f} rad/s: {res['verdict'].split(' (')[0]}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="rotorjax_out")
    p.add_argument("--revs", type=int, default=20000, help="revolutions per run (default 20000)")
    a = p.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    results = [study(k, a.revs) for k in KS]
    for res in results:
        print(f"k = {res['k']:.2g} N/m, w_s = {res['ws']:.2f} rad/s: {res['verdict']}")
    figure(results, out / "onset_criticality.png")
    (out / "onset_criticality.json").write_text(json.dumps(results, indent=1, default=float))
    progress(f"wrote {out / 'onset_criticality.png'} and .json")


if __name__ == "__main__":
    main()
