"""Shooting / Floquet / onset-speed timings on the turbopump with its nonlinear seal.

Baselines in the same process:
- monodromy by the tangent scan (`monodromy_map`, what shooting uses) and by
  `jax.jacfwd` through the PDIM period map, each vs central finite
  differences of the same jitted map (2 x 88 period integrations);
- the gradient of w_s (`jax.grad`, implicit function theorem) vs one w_s;
- a 15-point k-sweep of w_s as one `jax.vmap` call vs a Python loop of the
  same jitted single-point function.
Compile times are reported separately; warm timings are the minimum of
`timeit.repeat(number=1)` over `jax.block_until_ready`.

Run: ``.venv/bin/python benchmarks/bench_shooting.py [--steps 64] [--repeat 3]``
"""

import argparse
import time
import timeit

import jax
import jax.numpy as jnp

import rotorjax as rj
from rotorjax._periodic.shooting import monodromy_map, period_map, solve_orbit


def timed(fn, *args, repeat):
    t0 = time.perf_counter()
    jax.block_until_ready(fn(*args))
    compile_s = time.perf_counter() - t0
    warm = min(timeit.repeat(lambda: jax.block_until_ready(fn(*args)), number=1, repeat=repeat))
    return compile_s, warm


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=64, help="Newmark steps per period")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sweep", type=int, default=15, help="k-sweep points")
    args = ap.parse_args()
    settings = rj.ShootingSettings(steps_per_period=args.steps)
    unb = tuple(rj.examples.turbopump_unbalance())
    rotor = rj.examples.turbopump(6.5e7, seal=True)
    speed = jnp.asarray(4000.0)
    rows = []

    y = solve_orbit(rotor, speed, unb, settings)[0]
    P = lambda v: period_map(rotor, speed, unb, settings)(v)[0]
    jac = jax.jit(jax.jacfwd(P))
    Pj = jax.jit(P)

    def fd(v):
        h = 1e-7 * jnp.maximum(jnp.abs(v), 1e-9)
        cols = [(Pj(v.at[i].add(h[i])) - Pj(v.at[i].add(-h[i]))) / (2 * h[i]) for i in range(v.shape[0])]
        return jnp.stack(cols, axis=1)

    tangent = jax.jit(lambda v: monodromy_map(rotor, speed, unb, settings)(v)[1])
    c0, w0 = timed(tangent, y, repeat=args.repeat)
    c1, w1 = timed(jac, y, repeat=args.repeat)
    Pj(y).block_until_ready()
    w2 = min(timeit.repeat(lambda: jax.block_until_ready(fd(y)), number=1, repeat=args.repeat))
    rows.append(("monodromy: tangent scan (used) vs central FD", w0, w2, c0))
    rows.append(("monodromy: jax.jacfwd vs central FD", w1, w2, c1))

    def ws(k):
        r = rj.examples.turbopump(k, seal=True)
        return rj.onset_speed(r, unb, (2500.0, 12000.0), n_bracket=5, settings=settings, throw=False).speed

    ws_j = jax.jit(ws)
    c3, w3 = timed(ws_j, 6.5e7, repeat=args.repeat)
    g_j = jax.jit(jax.grad(ws))
    c4, w4 = timed(g_j, 6.5e7, repeat=args.repeat)
    rows.append(("w_s gradient (jax.grad) vs one w_s", w4, w3, c4))

    ks = jnp.linspace(1.5e7, 7.5e7, args.sweep)
    sweep = jax.jit(jax.vmap(ws))
    c5, w5 = timed(sweep, ks, repeat=1)
    jax.block_until_ready(ws_j(ks[0]))  # an array argument is a new signature: compile it first
    w6 = min(timeit.repeat(lambda: [jax.block_until_ready(ws_j(k)) for k in ks], number=1, repeat=1))
    rows.append((f"{args.sweep}-point k-sweep: vmap vs loop", w5, w6, c5))

    print(f"\nturbopump + nonlinear seal, {args.steps} steps/period, {jax.devices()[0].platform}")
    print(f"one w_s at k = 6.5e7: {w3:.3f} s warm (compile {c3:.1f} s)")
    print(f"{'case':42s} {'rotorjax (s)':>13} {'baseline (s)':>13} {'ratio':>8} {'compile (s)':>12}")
    for name, a, b, c in rows:
        print(f"{name:42s} {a:13.4f} {b:13.4f} {a / b:8.3f} {c:12.1f}")


if __name__ == "__main__":
    main()
