"""Command-line entry point: ``rotorjax [analyse] [--k K] [--out DIR]``.

``analyse`` (the default) runs the linear analyses of the built-in turbopump:
a modal table at a few speeds, the forward critical speeds, a Campbell diagram,
mode shapes and the critical-speed map against the turbine-end support
stiffness, compared with the paper's Table 3.
"""

import argparse
import sys
import time
from pathlib import Path


def _progress(msg):
    print(f"[rotorjax] {msg}", file=sys.stderr, flush=True)


def analyse(k, out, num_modes=8):
    import jax
    import numpy as np

    import rotorjax as rj
    from rotorjax import plotting

    out.mkdir(parents=True, exist_ok=True)
    rotor = rj.examples.turbopump(k)
    t0 = time.perf_counter()
    _progress(f"turbopump, k = {k:.3g} N/m: {rotor.n_nodes} nodes, {rotor.ndof} DOF")

    print(f"\nModes of the turbopump (k = {k:.3g} N/m)")
    print(f"{'speed':>8} {'mode':>4} {'wn':>10} {'wd':>10} {'zeta':>9} {'log_dec':>9}  whirl")
    for speed in (0.0, 2000.0, 4000.0):
        m = rj.modal(rotor, speed, num_modes=6)
        for j, w in enumerate(m.whirl_direction()):
            print(f"{speed:8.0f} {j + 1:4d} {float(m.wn[j]):10.2f} {float(m.wd[j]):10.2f} "
                  f"{float(m.damping_ratio[j]):9.5f} {float(m.log_dec[j]):9.5f}  {w}")

    _progress("critical speeds")
    crit = rj.critical_speeds(rotor, num_modes=3)
    print("\nForward critical speeds (rad/s): " + ", ".join(f"{float(w):.2f}" for w in crit.speed))

    _progress("Campbell diagram (60 speeds)")
    speeds = np.linspace(0.0, 1.2 * float(crit.speed[-1]), 60)
    camp = rj.campbell(rotor, speeds, num_modes=num_modes)
    plotting.campbell_diagram(camp, crit, path=out / "campbell.png",
                              title=f"Turbopump Campbell diagram, k = {k:.3g} N/m")
    m = rj.modal(rotor, float(crit.speed[0]), num_modes=6)
    fwd = [j for j in range(6) if int(m.whirl[j]) == 1][:3]
    plotting.mode_shapes(rotor, m, modes=fwd, path=out / "mode_shapes.png",
                         title="Turbopump forward modes")

    _progress("critical-speed map over the turbine-end stiffness (vmapped)")
    table3 = rj.examples.paper_tables()["table3"]
    ks = np.array([row["k"] for row in table3])
    crit_k = jax.jit(jax.vmap(lambda kk: rj.critical_speeds(rj.examples.turbopump(kk), 3).speed))
    w = np.asarray(crit_k(ks))
    ref = np.array([[row["wc1"], row["wc2"], row["wc3"]] for row in table3])
    plotting.critical_speed_map(ks, w, path=out / "critical_speed_map.png",
                                reference=(np.repeat(ks, 3), ref.ravel()),
                                title="Forward critical speeds vs turbine-end stiffness (x: paper Table 3)")
    print("\nCritical speeds vs k, rotorjax | paper Table 3 (rad/s)")
    print(f"{'k (N/m)':>10} " + " ".join(f"{'wc' + str(i + 1):>9} {'paper':>9} {'err %':>7}" for i in range(3)))
    for i, kk in enumerate(ks):
        cells = " ".join(f"{w[i, j]:9.1f} {ref[i, j]:9.1f} {100 * (w[i, j] / ref[i, j] - 1):7.2f}"
                         for j in range(3))
        print(f"{kk:10.3g} {cells}")
    _progress(f"done in {time.perf_counter() - t0:.1f} s; figures in {out}/")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="rotorjax", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command")
    a = sub.add_parser("analyse", help="linear analyses of the built-in turbopump (default)")
    for p in (parser, a):
        p.add_argument("--k", type=float, default=6.5e7, help="turbine-end support stiffness, N/m")
        p.add_argument("--out", type=Path, default=Path("rotorjax_out"), help="folder for the figures")
    pp = sub.add_parser("paper", help="the paper's Tables 2-3 and Figs. 8-11 (reduced with --quick)")
    pp.add_argument("--out", type=Path, default=Path("paper_out"), help="folder for the figures")
    pp.add_argument("--quick", action="store_true", help="reduced sizes (CI)")
    pp.add_argument("--json", type=Path, default=None, help="write every printed number here")
    args = parser.parse_args(argv)
    if args.command == "paper":
        from ._paper import paper

        paper(args.out, quick=args.quick, json_path=args.json)
        return 0
    if args.k <= 0:
        parser.error(f"--k={args.k} is invalid: the support stiffness must be positive (N/m)")
    analyse(args.k, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
