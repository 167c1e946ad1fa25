"""Command-line program: ``rotorjax {analyse,onset,audit,export-example,paper}``.

- ``rotorjax analyse [MODEL]``: the linear analyses of any rotor (a model
  file, `rotorjax.load`) — modal table, forward critical speeds, Campbell
  diagram, mode shapes, unbalance Bode plot (``--unbalance NODE:ME:PHASE``,
  repeatable) and the linear stability threshold. With no MODEL, the built-in
  turbopump (``--k`` sets its turbine-end support stiffness) and its critical
  speeds against the paper's Table 3. ``rotorjax`` alone is ``rotorjax analyse``.
- ``rotorjax onset [MODEL] --unbalance ... --range LO HI``: the Floquet onset
  speed of instability of the periodic unbalance response, its whirl
  frequency and critical multiplier, and the sensitivity of w_s to every
  physical parameter (`rotorjax.sensitivities`). With no MODEL, the built-in
  turbopump with its seal and the paper's impeller unbalance.
- ``rotorjax audit MODEL --range NMIN NMAX``: the design audit (`rotorjax.audit`: undamped
  critical speed map, API 617 Level I with ``--impellers FILE``, amplification factors and
  separation margins, clearances with ``--clearance NODE:METRES``) as ``audit.html`` (readable
  in a browser, figures embedded) and ``audit.json`` in ``--out``. Speeds in rad/s.
- ``rotorjax export-example {turbopump,rotor_example} FILE``: a built-in model
  as a model file (.toml or .json) to start from.
- ``rotorjax paper [--quick]``: the paper's Tables 2-3 and Figs. 2-12.

A bad model file or argument ends the program with a one-line error (exit
status 2), not a traceback; a failed analysis (nothing bracketed, not
converged) is reported in the output and gives exit status 1.
"""

import argparse
import json
import sys
import time
from pathlib import Path

EXAMPLES = ("turbopump", "rotor_example")


_START = time.perf_counter()


def _progress(msg):
    print(f"[rotorjax {time.perf_counter() - _START:6.1f} s] {msg}", file=sys.stderr, flush=True)


class _UsageError(Exception):
    """A bad argument or model file: one line on stderr, exit status 2."""


def _unbalance(text):
    """``NODE:ME:PHASE`` (phase optional, rad) -> (node, magnitude, phase)."""
    parts = text.split(":")
    try:
        if len(parts) not in (2, 3):
            raise ValueError
        node, me = int(parts[0]), float(parts[1])
        phase = float(parts[2]) if len(parts) == 3 else 0.0
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--unbalance {text!r} is invalid: write NODE:ME[:PHASE], e.g. 3:1e-4:0 "
            "(node index, unbalance m*e in kg m, phase in rad)") from None
    return node, me, phase


def _load_rotor(args, seal):
    import rotorjax as rj

    if args.model is None:
        if args.k <= 0:
            raise _UsageError(f"--k={args.k} is invalid: the support stiffness must be positive (N/m)")
        return rj.examples.turbopump(args.k, seal=seal), f"built-in turbopump, k = {args.k:.3g} N/m"
    if args.k_given:
        raise _UsageError("--k applies to the built-in turbopump only; edit the support in the model file")
    try:
        return rj.load(args.model), str(args.model)
    except (ValueError, OSError) as err:
        raise _UsageError(str(err)) from None


def _unbalances(rotor, specs):
    import rotorjax as rj

    out = []
    for node, me, phase in specs:
        if not 0 <= node < rotor.n_nodes:
            raise _UsageError(f"--unbalance node {node} is out of range: this rotor has nodes 0..{rotor.n_nodes - 1}")
        try:
            out.append(rj.Unbalance(node, me, phase))
        except ValueError as err:
            raise _UsageError(f"--unbalance {node}:{me}:{phase}: {err}") from None
    return out


def _write_json(path, data):
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(data, indent=1))
        _progress(f"numbers written to {path}")


def _modal_table(rotor, speeds, num_modes):
    import rotorjax as rj

    rows = []
    print(f"\n{'speed':>9} {'mode':>4} {'wn':>11} {'wd':>11} {'zeta':>9} {'log_dec':>9}  whirl")
    for speed in speeds:
        m = rj.modal(rotor, float(speed), num_modes=num_modes)
        for j, w in enumerate(m.whirl_direction()):
            row = dict(speed=float(speed), mode=j + 1, wn=float(m.wn[j]), wd=float(m.wd[j]),
                       damping_ratio=float(m.damping_ratio[j]), log_dec=float(m.log_dec[j]), whirl=w)
            rows.append(row)
            print(f"{speed:9.1f} {j + 1:4d} {row['wn']:11.3f} {row['wd']:11.3f} {row['damping_ratio']:9.5f} "
                  f"{row['log_dec']:9.5f}  {w}")
    return rows


def analyse(args):
    """The linear analyses of one rotor; returns the exit status."""
    import numpy as np

    import rotorjax as rj
    from rotorjax import plotting

    rotor, what = _load_rotor(args, seal=False)
    unbalance = _unbalances(rotor, args.unbalance)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    num_modes = min(args.modes, rotor.ndof)
    _progress(f"{what}: {rotor.n_nodes} nodes, {rotor.ndof} DOF")
    data = dict(model=what, n_nodes=rotor.n_nodes, ndof=rotor.ndof)

    _progress(f"{args.critical} forward critical speeds")
    crit = rj.critical_speeds(rotor, num_modes=args.critical)
    ok = np.asarray(crit.converged)
    data["critical_speeds"] = [dict(speed=float(w), converged=bool(c)) for w, c in zip(crit.speed, ok)]
    print("\nForward critical speeds (rad/s): " + ", ".join(
        f"{float(w):.2f}" + ("" if c else " (not converged)") for w, c in zip(crit.speed, ok)))
    if not bool(crit.success) and bool(np.all(ok)):  # e.g. a reduced model's estimate above its rtol
        print(f"  {crit.message()}")
    finite = np.asarray(crit.speed)[ok & np.isfinite(np.asarray(crit.speed))]
    top = args.max_speed or (1.2 * float(finite.max()) if finite.size else 1000.0)
    data["max_speed"] = top

    print(f"\nModes ({what})", end="")
    data["modal"] = _modal_table(rotor, (0.0, top / 2, top), num_modes)

    _progress("Campbell diagram (60 speeds)")
    camp = rj.campbell(rotor, np.linspace(0.0, top, 60), num_modes=num_modes)
    plotting.campbell_diagram(camp, crit, path=out / "campbell.png", title=f"Campbell diagram: {what}")
    m = rj.modal(rotor, float(finite[0]) if finite.size else top / 2, num_modes=num_modes)
    fwd = [j for j in range(num_modes) if int(m.whirl[j]) == 1][:3] or [0]
    plotting.mode_shapes(rotor, m, modes=fwd, path=out / "mode_shapes.png", title=f"Forward modes: {what}")

    if unbalance:
        _progress("unbalance response (400 speeds)")
        speeds = np.linspace(top / 400, top, 400)
        resp = rj.unbalance_response(rotor, speeds, unbalance=unbalance)
        dofs = sorted({4 * u.node for u in unbalance})
        plotting.unbalance_bode(resp, dofs, labels=[f"x at node {d // 4}" for d in dofs],
                                path=out / "unbalance_bode.png", title=f"Unbalance response: {what}")
        amp = np.abs(np.asarray(resp.response))
        data["unbalance"] = dict(
            cases=[dict(node=u.node, magnitude=float(u.magnitude), phase=float(u.phase)) for u in unbalance],
            peaks=[dict(node=d // 4, dof="x", speed=float(speeds[np.argmax(amp[:, d])]),
                        amplitude=float(amp[:, d].max())) for d in dofs])
        for p in data["unbalance"]["peaks"]:
            print(f"Unbalance response, x at node {p['node']}: peak {p['amplitude']:.4g} m at {p['speed']:.1f} rad/s")

    _progress("linear stability threshold")
    thr = rj.stability_threshold(rotor, (max(top / 1000, 1e-3), 2 * top), throw=False)
    data["stability_threshold"] = dict(speed=float(thr.speed), whirl_frequency=float(thr.whirl_frequency),
                                       success=bool(thr.success), message=thr.message())
    if bool(thr.success):
        print(f"\nLinear stability threshold: {float(thr.speed):.2f} rad/s "
              f"(whirl {float(thr.whirl_frequency):.2f} rad/s)")
    else:
        print(f"\nLinear stability threshold up to {2 * top:.1f} rad/s: {thr.message()}")

    if args.model is None:
        data["table3"] = _table3(out)
    _write_json(args.json, data)
    _progress(f"done in {time.perf_counter() - t0:.1f} s; figures in {out}/")
    return 0


def _table3(out):
    """The built-in turbopump's critical speeds against the paper's Table 3."""
    import jax
    import numpy as np

    import rotorjax as rj
    from rotorjax.paper import paper_tables
    from rotorjax import plotting

    _progress("critical-speed map over the turbine-end stiffness (vmapped)")
    table3 = paper_tables()["table3"]
    ks = np.array([row["k"] for row in table3])
    w = np.asarray(jax.vmap(lambda kk: rj.critical_speeds(rj.examples.turbopump(kk), 3).speed)(ks))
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
    return [dict(k=float(kk), wc=[float(x) for x in w[i]], paper=[float(x) for x in ref[i]])
            for i, kk in enumerate(ks)]


def onset(args):
    """Floquet onset speed and its sensitivities; returns the exit status."""
    import rotorjax as rj
    from rotorjax import plotting

    rotor, what = _load_rotor(args, seal=True)
    if args.unbalance:
        unbalance = _unbalances(rotor, args.unbalance)
    elif args.model is None:
        unbalance = list(rj.examples.turbopump_unbalance())
    else:
        raise _UsageError("onset needs the excitation: give --unbalance NODE:ME[:PHASE] (repeatable)")
    lo, hi = args.range if args.range else ((3000.0, 9000.0) if args.model is None else (None, None))
    if lo is None:
        raise _UsageError("onset needs the speed range to search: give --range LO HI (rad/s)")
    if not 0 < lo < hi:
        raise _UsageError(f"--range {lo} {hi} is invalid: give 0 < LO < HI (rad/s)")
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    _progress(f"{what}: Floquet onset speed in [{lo:g}, {hi:g}] rad/s ({args.n_bracket}-point bracketing grid)")
    search = lambda r: rj.onset_speed(r, unbalance, (lo, hi), n_bracket=args.n_bracket, throw=False)
    res = search(rotor)
    data = dict(model=what, range=[lo, hi], success=bool(res.success), message=res.message(),
                speed=float(res.speed), whirl_frequency=float(res.whirl_frequency),
                critical_multiplier=[float(res.critical_multiplier.real), float(res.critical_multiplier.imag)])
    if not bool(res.success):
        print(f"\nNo onset speed: {res.message()}")
        _write_json(args.json, data)
        return 1
    mu = complex(res.critical_multiplier)
    print(f"\nOnset speed of instability w_s = {float(res.speed):.4f} rad/s\n"
          f"whirl frequency {float(res.whirl_frequency):.4f} rad/s "
          f"({float(res.whirl_frequency) / float(res.speed):.4f} x speed), "
          f"critical multiplier {mu.real:+.6f}{mu.imag:+.6f}i (|mu| = {abs(mu):.8f})")
    if args.sensitivities:
        _progress("sensitivities of w_s to every parameter (one reverse pass)")
        sens = rj.sensitivities(lambda r: search(r).speed, rotor, "w_s (rad/s)")
        print("\n" + sens.table(args.top))
        plotting.sensitivity_chart(sens, n=args.top, path=args.out / "onset_sensitivities.png",
                                   title=f"Sensitivity of w_s: {what}")
        data["sensitivities"] = sens.to_dict()
    _write_json(args.json, data)
    _progress(f"done in {time.perf_counter() - t0:.1f} s; figures in {args.out}/")
    return 0


def _clearance(text):
    """``NODE:METRES`` -> (node, radial clearance)."""
    try:
        node, c = text.split(":")
        return int(node), float(c)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--clearance {text!r} is invalid: write NODE:METRES, e.g. 7:120e-6 "
                                         "(node index, radial clearance in m)") from None


def _impellers(path):
    import rotorjax as rj

    try:
        stages = json.loads(Path(path).read_text())
        return [rj.Impeller(**s) for s in stages]
    except (OSError, ValueError, TypeError) as err:
        raise _UsageError(f"--impellers {path}: {err}; give a JSON list of stages, each "
                          '{"power": W, "speed": rad/s, "diameter": m, "width": m, "density_suction": kg/m3, '
                          '"density_discharge": kg/m3, "tag": "stage 1"}') from None


def audit(args):
    """The design audit of one model file as audit.html and audit.json; returns the exit status."""
    import numpy as np

    import rotorjax as rj

    try:
        rotor = rj.load(args.model)
    except (ValueError, OSError) as err:
        raise _UsageError(str(err)) from None
    lo, hi = args.range
    if not 0 < lo <= hi:
        raise _UsageError(f"--range {lo} {hi} is invalid: give 0 < NMIN <= NMAX (rad/s)")
    unbalance = _unbalances(rotor, args.unbalance) or None
    if args.api_unbalance is not None:
        if not 0 <= args.api_unbalance < rotor.n_nodes:
            raise _UsageError(f"--api-unbalance node {args.api_unbalance} is out of range: this rotor has nodes "
                              f"0..{rotor.n_nodes - 1}")
        unbalance = (unbalance or []) + [rj.api_unbalance(args.api_unbalance, float(rotor.m), hi)]
    speeds = None
    if args.speeds is not None:
        first, last, n = args.speeds
        speeds = np.linspace(first, last, int(n))
    t0 = time.perf_counter()
    _progress(f"{args.model}: {rotor.n_nodes} nodes, {rotor.ndof} DOF: audit over {lo:g}..{hi:g} rad/s")
    try:
        res = rj.audit(rotor, (lo, hi), unbalance=unbalance, impellers=_impellers(args.impellers) if args.impellers
                       else None, level1_node=args.level1_node, clearances=dict(args.clearance) or None,
                       speeds=speeds, path=args.out, model_name=args.model.name)
    except ValueError as err:
        raise _UsageError(str(err)) from None
    print(f"\nDesign audit of {args.model}: {'pass' if res.passes else 'FAIL'}")
    for name, section in res.sections.items():
        print(f"  {name:<19} {section.verdict:<10} {section.reason}")
    if args.json is not None:
        _write_json(args.json, json.loads((args.out / "audit.json").read_text()))
    _progress(f"done in {time.perf_counter() - t0:.1f} s; report in {args.out / 'audit.html'}")
    return 1 if any(s.verdict == "incomplete" for s in res.sections.values()) else 0


def export_example(args):
    import rotorjax as rj

    if args.k <= 0:
        raise _UsageError(f"--k={args.k} is invalid: the support stiffness must be positive (N/m)")
    rotor = (rj.examples.turbopump(args.k, seal=args.seal) if args.name == "turbopump"
             else rj.examples.rotor_example())
    try:
        rj.save(rotor, args.file)
    except (ValueError, OSError) as err:
        raise _UsageError(str(err)) from None
    _progress(f"{args.name} written to {args.file}")
    return 0


def _mb(n):
    return f"{n / 2**20:.1f} MB"


def cache(args):
    """``rotorjax cache info`` / ``rotorjax cache clear``."""
    from rotorjax._infra.cache import CACHE_ENV, cache_clear, cache_info
    from rotorjax._infra.kept import MAX_ENV

    if args.action == "clear":
        files, size = cache_clear()
        print(f"rotorjax cache cleared: {files} files, {_mb(size)}")
        return 0
    info = cache_info()
    if info["directory"] is None:
        print(f"rotorjax cache: off ({CACHE_ENV})")
        return 0
    print(f"rotorjax cache: {info['directory']} (${CACHE_ENV} moves it; {CACHE_ENV}=off turns it off)")
    print(f"  this machine and JAX version: {info['host']}")
    print(f"    compiled programs (XLA): {info['compiled_files']} files, {_mb(info['compiled_bytes'])}")
    print(f"    kept traced programs (jax.export): {info['kept']}, {_mb(info['kept_bytes'])} of the "
          f"{_mb(info['max_bytes'])} bound ({MAX_ENV}); {info['not_kept']} structures not keepable")
    print(f"  other machines and JAX versions: {info['other_folders']} folders, {_mb(info['other_bytes'])}")
    return 0


def _parser():
    parser = argparse.ArgumentParser(prog="rotorjax", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command")
    a = sub.add_parser("analyse", help="linear analyses of a model file, or the built-in turbopump")
    o = sub.add_parser("onset", help="Floquet onset speed of instability and its sensitivities")
    for p in (parser, a, o):
        p.add_argument("--k", type=float, default=None,
                       help="built-in turbopump only: turbine-end support stiffness, N/m (6.5e7)")
        p.add_argument("--out", type=Path, default=Path("rotorjax_out"), help="folder for the figures")
        p.add_argument("--json", type=Path, default=None, help="write every printed number here")
        p.add_argument("--unbalance", type=_unbalance, action="append", default=[], metavar="NODE:ME:PHASE",
                       help="an unbalance m*e (kg m) at a node, phase in rad; repeatable")
    for p in (a, o):
        p.add_argument("model", nargs="?", type=Path, default=None, help="model file (.toml or .json)")
    for p in (parser, a):
        p.add_argument("--critical", type=int, default=3, help="number of forward critical speeds (3)")
        p.add_argument("--modes", type=int, default=8, help="modes in the tables and the Campbell diagram (8)")
        p.add_argument("--max-speed", type=float, default=None,
                       help="top speed of the sweeps, rad/s (default 1.2 x the highest critical speed)")
    o.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"), default=None,
                   help="speed range searched for w_s, rad/s (built-in turbopump: 3000 9000)")
    o.add_argument("--n-bracket", type=int, default=6, help="points of the bracketing grid (6)")
    o.add_argument("--no-sensitivities", dest="sensitivities", action="store_false",
                   help="skip the sensitivity table of w_s")
    o.add_argument("--top", type=int, default=20, help="rows of the sensitivity table and chart (20)")
    au = sub.add_parser("audit", help="design audit (UCS, Level I, separation margins, clearances) as HTML + JSON",
                        description="All speeds in rad/s (rpm x 0.10472). Defaults: module docstring of "
                                    "rotorjax._studies.audit (listed in the report).")
    au.add_argument("model", type=Path, help="model file (.toml or .json)")
    au.add_argument("--range", type=float, nargs=2, metavar=("NMIN", "NMAX"), required=True,
                    help="operating range: minimum and maximum continuous speed, rad/s")
    au.add_argument("--unbalance", type=_unbalance, action="append", default=[], metavar="NODE:ME:PHASE",
                    help="an unbalance m*e (kg m) at a node, phase in rad; repeatable "
                         "(default: API 617's U = 6350 W/N at mid-span)")
    au.add_argument("--api-unbalance", type=int, default=None, metavar="NODE",
                    help="API 617's U = 6350 W/N at NODE (W the rotor mass, N = NMAX)")
    au.add_argument("--speeds", type=float, nargs=3, metavar=("FIRST", "LAST", "N"), default=None,
                    help="unbalance-response speeds, rad/s (default 400 from NMAX/40 to 1.3125 NMAX)")
    au.add_argument("--impellers", type=Path, default=None,
                    help="JSON list of stages for API Level I (SI units; without it Level I is skipped)")
    au.add_argument("--level1-node", type=int, default=None, help="node of Level I's cross-coupling "
                                                                   "(default: the unbalance node)")
    au.add_argument("--clearance", type=_clearance, action="append", default=[], metavar="NODE:METRES",
                    help="radial clearance at a node, m; repeatable (default: the seals' own clearances)")
    au.add_argument("--out", type=Path, default=Path("rotorjax_out"), help="folder for audit.html, audit.json")
    au.add_argument("--json", type=Path, default=None, help="also write the report's numbers here")
    e = sub.add_parser("export-example", help="write a built-in model as a model file to start from")
    e.add_argument("name", choices=EXAMPLES)
    e.add_argument("file", type=Path, help="the file to write (.toml or .json)")
    e.add_argument("--k", type=float, default=6.5e7, help="turbopump: turbine-end support stiffness, N/m")
    e.add_argument("--no-seal", dest="seal", action="store_false", help="turbopump: leave the seal out")
    c = sub.add_parser("cache", help="what the compilation cache and the kept programs hold, or empty them",
                       description="The cache: $ROTORJAX_CACHE_DIR, else $XDG_CACHE_HOME/rotorjax, else "
                                   "~/.cache/rotorjax (README, 'Speed').")
    c.add_argument("action", choices=("info", "clear"))
    pp = sub.add_parser("paper", help="the paper's Tables 2-3 and Figs. 2-12 (reduced with --quick)")
    pp.add_argument("--out", type=Path, default=Path("paper_out"), help="folder for the figures")
    pp.add_argument("--quick", action="store_true", help="reduced sizes (CI)")
    pp.add_argument("--json", type=Path, default=None, help="write every printed number here")
    pp.add_argument("--band", action="store_true",
                    help="recompute the w_s(1.5e7) prediction band (a traced profile: an hour), not the stored one")
    return parser


def main(argv=None):
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "paper":
        from rotorjax import paper

        paper.run(args.out, quick=args.quick, json_path=args.json, recompute_band=args.band)
        return 0
    if args.command in (None, "analyse", "onset"):
        if args.command is None:
            args.model = None
        args.k_given = args.k is not None
        args.k = 6.5e7 if args.k is None else args.k
    run = {None: analyse, "analyse": analyse, "onset": onset, "audit": audit,
           "export-example": export_example, "cache": cache}[args.command]
    try:
        return run(args)
    except _UsageError as err:
        parser.exit(2, f"rotorjax: error: {err}\n")


if __name__ == "__main__":
    sys.exit(main())
