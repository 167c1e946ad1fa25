"""Seal design on the turbopump: optax on exact gradients of w_s vs a brute-force grid.

Maximises the onset speed of instability w_s (shooting + Floquet, nonlinear
Black–Childs seal) over the impeller seal's length L and radius R (clearance
scaled with R, as in the paper's Fig. 12) with a leakage limit, in three
problems on the same design box:

- k = 6.5e7 N/m (the paper's design 1): maximise w_s;
- k = 1.5e7 N/m (design 2): maximise w_s;
- both: maximise the soft-min margin over the two stiffnesses (worst case).

One `seal_grid` over the two-stiffness problem solves every grid point at both
stiffnesses at once (and one more with the linear onset speed, `EigenvalueOnset`,
to compare); the single-stiffness grids are its columns (the objective
of one stiffness is w_s - w_op exactly, see `SealDesignProblem`). The grid
time is therefore that of both stiffnesses together. Each optimiser
evaluation is one w_s and its gradient per stiffness.

Run: ``.venv/bin/python benchmarks/seal_design.py [--steps 64] [--n 8] [--max-steps 20]
[--batch N] [--warm-grid] [--out seal_design.png] [--linear]`` (``--linear``: the linear onset
speed throughout, a quick check of the script in a few minutes).
"""

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

import rotorjax as rj

KS = (6.5e7, 1.5e7)
OPERATING_SPEED = 3500.0  # rad/s: below the paper's w_s = 3883 at k = 6.5e7 (not published)
SPEED_RANGE = (2500.0, 16000.0)
# Relative tolerance of the onset speed (FloquetOnset's default tol): two solves of
# the same design agree to about this, so a tie is judged within it.
TIE_RTOL = 1e-9


def timed(fn):
    t0 = time.perf_counter()
    out = jax.block_until_ready(fn())
    return out, time.perf_counter() - t0


def plot(path, grid, runs, problem):
    import matplotlib.pyplot as plt

    # The leakage limit as the minimum length of each radius (closed form, vmapped).
    Rf = np.linspace(*problem.radius_bounds, 120)
    Lmin = np.clip(np.asarray(jax.vmap(problem.minimum_length)(jnp.asarray(Rf))), *problem.length_bounds)
    q_max = float(problem.leakage_limit)
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 4.4), squeeze=False)
    for ax, (name, g, res) in zip(axes[0], runs):
        cs = ax.contourf(1e3 * grid["L"], 1e3 * grid["R"], g["objective"].T + OPERATING_SPEED, 20,
                         cmap="viridis")
        fig.colorbar(cs, ax=ax, label="objective + w_op (rad/s)")
        ax.plot(1e3 * Lmin, 1e3 * Rf, "w-", lw=2)
        ax.fill_betweenx(1e3 * Rf, 1e3 * problem.length_bounds[0], 1e3 * Lmin, facecolor="none", hatch="//",
                         edgecolor="0.85", lw=0)
        LL, RR = np.meshgrid(1e3 * grid["L"], 1e3 * grid["R"], indexing="ij")
        f = grid["feasible"]
        ax.plot(LL[f], RR[f], "k.", ms=6, clip_on=False)
        ax.plot(LL[~f], RR[~f], "x", color="0.7", ms=4, clip_on=False)
        ax.plot(1e3 * g["best"][0], 1e3 * g["best"][1], "*", color="orange", ms=16, mec="k", clip_on=False,
                label=f"grid best {g['best'][2] + OPERATING_SPEED:.0f}")
        pl, pr = 1e3 * np.asarray(res.path_length), 1e3 * np.asarray(res.path_radius)
        ax.plot(pl, pr, "r.-", lw=1.5, clip_on=False, label=f"optimiser path ({res.iterations} iterates)")
        ax.plot(1e3 * float(res.length), 1e3 * float(res.radius), "o", mfc="none", mec="r", ms=12,
                mew=2, clip_on=False, label=f"optimum {float(res.objective) + OPERATING_SPEED:.0f}")
        ax.set_xlabel("seal length L (mm)")
        ax.set_ylabel("seal radius R (mm)")
        ax.set_title(name, fontsize=10)
        ax.legend(fontsize=7, loc="upper right", framealpha=0.85)
    fig.suptitle(f"Turbopump seal design: w_s on the grid; leakage limit {q_max:.3f} kg/s at "
                 f"{OPERATING_SPEED:.0f} rad/s, L = L_min(R) (white line; hatched: over it)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=64, help="Newmark steps per period")
    ap.add_argument("--n", type=int, default=8, help="grid points per axis")
    ap.add_argument("--max-steps", type=int, default=20, help="optimiser iterates")
    ap.add_argument("--batch", type=int, default=None, help="grid points solved together")
    ap.add_argument("--out", default="seal_design.png", help="figure path")
    ap.add_argument("--warm-grid", action="store_true", help="time the grid a second time, warm")
    ap.add_argument("--linear", action="store_true",
                    help="use the linear onset speed (EigenvalueOnset) throughout: a quick check")
    args = ap.parse_args()

    if args.linear:
        onset = rj.EigenvalueOnset((500.0, 20000.0))
    else:
        onset = rj.FloquetOnset(tuple(rj.examples.turbopump_unbalance()), SPEED_RANGE, n_bracket=5,
                                settings=rj.ShootingSettings(steps_per_period=args.steps))
    paper_seal = rj.examples.turbopump_seal()  # Table 1: L = 21 mm, R = 45.3 mm
    q_max = 0.5 * float(paper_seal.leakage(OPERATING_SPEED))
    problem = lambda ks: rj.examples.turbopump_seal_problem(onset, leakage_limit=q_max,
                                                            operating_speed=OPERATING_SPEED, stiffnesses=ks)
    both = problem(KS)
    print(f"leakage limit: half the paper seal's {2 * q_max:.4f} kg/s = {q_max:.4f} kg/s at "
          f"{OPERATING_SPEED} rad/s; box L {both.length_bounds} m, R {both.radius_bounds} m; "
          f"{'linear onset speed' if args.linear else f'Floquet, {args.steps} steps/period'}; "
          f"{jax.devices()[0].platform}", flush=True)

    g, t_grid = timed(lambda: rj.seal_grid(both, args.n, args.n, batch_size=args.batch))
    print(f"grid {args.n}x{args.n} x {len(KS)} stiffnesses: {g.evaluations} w_s solves, "
          f"{t_grid:.1f} s (compile included)", flush=True)
    t_warm = None
    if args.warm_grid:
        _, t_warm = timed(lambda: rj.seal_grid(both, args.n, args.n, batch_size=args.batch))
        print(f"grid again (warm): {t_warm:.1f} s", flush=True)
    w, feas = np.asarray(g.onset), np.asarray(g.feasible)
    grid = dict(L=np.asarray(g.lengths), R=np.asarray(g.radii), feasible=feas)
    np.set_printoptions(linewidth=160)
    for j, k in enumerate(KS):
        print(f"w_s (rad/s) at k = {k:.2g}, rows L = {np.round(1e3 * grid['L'], 2)} mm, "
              f"columns R = {np.round(1e3 * grid['R'], 2)} mm:\n{np.round(w[..., j], 1)}")
    print(f"leakage (kg/s):\n{np.round(np.asarray(g.leakage), 3)}", flush=True)
    worst = np.argmin(w, axis=-1)
    print("worst stiffness (index into k = " + ", ".join(f"{k:.2g}" for k in KS) + f") on the grid:\n{worst}")
    if not args.linear:
        linear = rj.examples.turbopump_seal_problem(rj.EigenvalueOnset((500.0, 20000.0)), leakage_limit=q_max,
                                                    operating_speed=OPERATING_SPEED, stiffnesses=KS)
        gl, t_lin = timed(lambda: rj.seal_grid(linear, args.n, args.n))
        rel = np.asarray(gl.onset) / w - 1
        for j, k in enumerate(KS):
            print(f"linearised seal (EigenvalueOnset) vs Floquet at k = {k:.2g}: w_s differs by "
                  f"{100 * rel[..., j].min():+.2f} .. {100 * rel[..., j].max():+.2f} %")
        print(f"linear grid: {t_lin:.1f} s (compile included)", flush=True)

    q_ok = np.asarray(g.leakage) <= q_max * (1 + rj._design.LEAKAGE_RTOL)
    ok = np.asarray(g.ok)

    def grid_best(J, feas):
        i = np.unravel_index(np.argmax(np.where(feas, J, -np.inf)), J.shape)
        return dict(objective=J, best=(grid["L"][i[0]], grid["R"][i[1]], J[i], np.asarray(g.leakage)[i]))

    cases = [(f"k = {KS[0]:.2g} N/m: max w_s", problem(KS[:1]),
              grid_best(w[..., 0] - OPERATING_SPEED, q_ok & ok[..., 0])),
             (f"k = {KS[1]:.2g} N/m: max w_s", problem(KS[1:]),
              grid_best(w[..., 1] - OPERATING_SPEED, q_ok & ok[..., 1])),
             ("both k: max soft-min margin", both, grid_best(np.asarray(g.objective), feas))]
    runs, rows = [], []
    for name, prob, gb in cases:
        # A one-iterate run first: it compiles (once per problem structure) and its
        # time is reported separately, so the timed run is warm.
        _, t_first = timed(lambda: rj.optimise_seal(prob, max_steps=1))
        res, t_opt = timed(lambda: rj.optimise_seal(prob, max_steps=args.max_steps))
        runs.append((name, gb, res))
        rows.append((name, gb, res, t_opt))
        print(f"{name}: {res.message()}, {res.iterations} iterates, {t_opt:.1f} s warm "
              f"(first iterate with compile {t_first:.1f} s)", flush=True)
        for it, (L, R, J, q) in enumerate(zip(res.path_length, res.path_radius, res.path_objective,
                                              res.path_leakage)):
            print(f"   {it:2d}  L {1e3 * float(L):7.3f} mm  R {1e3 * float(R):7.3f} mm  "
                  f"J + w_op {float(J) + OPERATING_SPEED:8.2f} rad/s  Q {float(q):.4f} kg/s")

    print(f"\n{'problem':30s} {'':9s} {'L (mm)':>8} {'R (mm)':>8} {'J+w_op':>9} {'Q (kg/s)':>9} "
          f"{'w_s solves':>10} {'time (s)':>9}")
    per_k = g.evaluations // len(KS)
    for name, gb, res, t_opt in rows:
        L, R, J, q = gb["best"]
        n_grid = g.evaluations if res.path_onset.shape[1] == 2 else per_k
        print(f"{name:30s} {'grid':9s} {1e3 * L:8.3f} {1e3 * R:8.3f} {J + OPERATING_SPEED:9.2f} {q:9.4f} "
              f"{n_grid:10d} {'(shared)':>9}")
        print(f"{'':30s} {'optimiser':9s} {1e3 * float(res.length):8.3f} {1e3 * float(res.radius):8.3f} "
              f"{float(res.objective) + OPERATING_SPEED:9.2f} {float(res.leakage):9.4f} "
              f"{res.evaluations:10d} {t_opt:9.1f}")
        # A tie (the same corner design) differs by the rounding of the two onset
        # solves; "at least as good" allows the onset tolerance.
        better = float(res.objective) >= J - TIE_RTOL * (J + OPERATING_SPEED) and res.evaluations < n_grid
        print(f"{'':30s} optimiser >= grid best with fewer solves: {better} "
              f"(gain {float(res.objective) - J:+.3g} rad/s)")
    print(f"grid time (both stiffnesses together): {t_grid:.1f} s with compile"
          + (f", {t_warm:.1f} s warm" if t_warm is not None else ""))
    plot(args.out, grid, runs, both)
    print(f"figure: {args.out}")


if __name__ == "__main__":
    main()
