"""Cost of the eigen-analyses against model size, rotorjax (default: reduced above 120 DOF) and
ROSS 2.3 beside it where ROSS runs (issue 22).

Models: ``rj.examples.rotor_example()`` (28 DOF; ROSS ``rotor_example``), the paper's turbopump
(44 DOF; no ROSS model), ROSS's ``compressor_example`` through ``rj.from_ross`` (224 DOF) and a
generated uniform rotor of 249 elements (1000 DOF; no ROSS run: minutes per call). Calls, warm
(compiled, the minimum of ``--repeat`` calls, ``jax.block_until_ready``):

- ``modal(r, w, num_modes=16)`` vs ROSS ``run_modal(w, num_modes=32)`` (ROSS counts both signs);
- ``campbell(r, 60 speeds, num_modes=8)`` vs ``run_campbell(speeds, frequencies=8)``;
- ``unbalance_response(r, 400 speeds)`` vs ``run_unbalance_response``;
- the compressor's ``stability_threshold`` on 420-1150 rad/s as its own rows: the default
  (reduced, ``reduction="auto"``) and the full model (``reduction=None``) as the baseline, each
  warm and its first call (compile included; run first in this process).

Prints one row per (analysis, model) with the ratio to ROSS, the log-log slope of rotorjax's
cost against DOF (least squares over the models), and writes ``docs/figures/scaling.png``.

    python benchmarks/bench_scaling.py [--repeat 3] [--no-ross] [--max-ndof 1000] [--threshold-only]

``--threshold-only``: only the compressor's threshold rows (a fresh process, no ROSS calls).
"""

import argparse
import contextlib
import io
import time
import warnings
from pathlib import Path

import jax
import numpy as np

import rotorjax as rj

FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "scaling.png"


def _quiet(fn):
    def run():
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            return fn()
    return run


def best(fn, repeat):
    """Warm time: one call to compile, then the minimum of `repeat` calls, s."""
    jax.block_until_ready(fn())
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - t)
    return min(times)


def generated(n_el=249):
    """A uniform steel rotor, `n_el` elements (4 (n_el + 1) DOF), three disks, two bearings."""
    steel = rj.Material(rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rj.ShaftElement(0.02, idl=0.0, odl=0.08, material=steel) for _ in range(n_el)]
    disks = [rj.DiskElement.from_geometry(n=n, material=steel, width=0.05, i_d=0.08, o_d=0.35)
             for n in (n_el // 4, n_el // 2, 3 * n_el // 4)]
    bearings = [rj.BearingElement(n, kxx=5e7, kyy=7e7, cxx=5e3) for n in (0, n_el)]
    return rj.Rotor(shaft, disks, bearings)


def models(max_ndof, with_ross):
    """(name, rotor, ross rotor or None, speeds: modal speed, speed range)."""
    out = [("rotor_example", rj.examples.rotor_example(), "rotor_example", 500.0, (0.0, 1000.0)),
           ("turbopump", rj.examples.turbopump(6.5e7), None, 4000.0, (0.0, 8000.0))]
    rs = None
    if with_ross:
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            import ross as rs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import ross as _r
        comp = rj.from_ross(_r.compressor_example())
    out.append(("compressor_example", comp, "compressor_example", 1101.0, (420.0, 1150.0)))
    if max_ndof >= 1000:
        out.append(("generated", generated(), None, 500.0, (0.0, 3000.0)))
    return [(n, r, (getattr(rs, ross)() if rs and ross else None), w, rng) for n, r, ross, w, rng in out]


def threshold_rows(rotor, speed_range, repeat):
    """The compressor's threshold rows: the default (reduced) path, then the full model."""
    for label, reduction in (("default (reduced)", "auto"), ("full model", None)):
        fn = lambda: rj.stability_threshold(rotor, speed_range, throw=False, reduction=reduction)
        t0 = time.perf_counter()
        res = jax.block_until_ready(fn())
        first = time.perf_counter() - t0
        t = best(fn, repeat)
        print(f"{'stability_threshold':<20}{'compressor_example':<20}{rotor.ndof:>6}{t * 1e3:10.1f}ms"
              f"   {label}, first call {first:.1f} s; speed {float(res.speed):.6g} rad/s, "
              f"error estimate {float(res.error):.1e}: {res.message()[:40]}", flush=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--no-ross", action="store_true")
    p.add_argument("--max-ndof", type=int, default=1000)
    p.add_argument("--threshold-only", action="store_true")
    args = p.parse_args(argv)
    if args.threshold_only:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import ross
            threshold_rows(rj.from_ross(ross.compressor_example()), (420.0, 1150.0), args.repeat)
        return []
    rows = []
    print(f"{'analysis':<20}{'model':<20}{'ndof':>6}{'rotorjax':>12}{'ROSS 2.3':>12}{'ratio':>9}")
    for name, rotor, rrotor, w, (lo, hi) in models(args.max_ndof, not args.no_ross):
        camp, unb = np.linspace(lo, hi, 60), np.linspace(max(lo, 1.0), hi, 400)
        node = rotor.n_nodes // 2
        ours = {"modal": lambda: rj.modal(rotor, w, num_modes=16),
                "campbell": lambda: rj.campbell(rotor, camp, num_modes=8),
                "unbalance_response": lambda: rj.unbalance_response(rotor, unb, node=node, magnitude=1e-4)}
        theirs = {}
        if rrotor is not None:
            def clear(fn):
                def run():
                    rrotor.run_modal.cache_clear()
                    rrotor._run_freq_response.cache_clear()
                    return fn()
                return run
            theirs = {"modal": clear(_quiet(lambda: rrotor.run_modal(speed=w, num_modes=32))),
                      "campbell": clear(_quiet(lambda: rrotor.run_campbell(camp, frequencies=8))),
                      "unbalance_response": clear(_quiet(lambda: rrotor.run_unbalance_response(
                          node, 1e-4, 0.0, unb)))}
        for analysis, fn in ours.items():
            t = best(fn, args.repeat)
            tr = best(theirs[analysis], 1) if analysis in theirs else None
            rows.append((analysis, name, rotor.ndof, t, tr))
            ratio = f"{tr / t:8.1f}x" if tr else ""
            ross_s = f"{tr * 1e3:10.1f}ms" if tr else ""
            print(f"{analysis:<20}{name:<20}{rotor.ndof:>6}{t * 1e3:10.1f}ms{ross_s:>12}{ratio:>9}", flush=True)
        if name == "compressor_example":
            threshold_rows(rotor, (lo, hi), args.repeat)
    slopes = {}
    for analysis in ("modal", "campbell", "unbalance_response"):
        pts = np.array([(n, t) for a, _, n, t, _ in rows if a == analysis])
        slopes[analysis] = np.polyfit(np.log(pts[:, 0]), np.log(pts[:, 1]), 1)[0]
        print(f"slope d log(cost) / d log(ndof), {analysis}: {slopes[analysis]:.2f}")
    _figure(rows, slopes)
    return rows


def _figure(rows, slopes):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for (analysis, color) in zip(("modal", "campbell", "unbalance_response"), ("C0", "C1", "C2")):
        pts = np.array([(n, t) for a, _, n, t, _ in rows if a == analysis])
        ax.loglog(pts[:, 0], pts[:, 1], "o-", color=color,
                  label=f"rotorjax {analysis} (slope {slopes[analysis]:.2f})")
        rp = np.array([(n, tr) for a, _, n, _, tr in rows if a == analysis and tr])
        if rp.size:
            ax.loglog(rp[:, 0], rp[:, 1], "s--", color=color, alpha=0.6, label=f"ROSS 2.3 {analysis}")
    ax.set_xlabel("lateral DOF")
    ax.set_ylabel("warm call, s")
    ax.set_title("Eigen-analyses: cost against model size (2-core CPU)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=120)
    print(f"figure: {FIGURE}")


if __name__ == "__main__":
    main()
