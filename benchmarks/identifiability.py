"""Is the paper's k = 1.5e7 onset speed identified by the data it publishes?

The calibration (`calibrate_turbopump.py`) fits the unpublished turbopump
geometry to the paper's Table 3 (45 critical speeds) and the internal-damping
level to Table 2's w_s = 3666.1 rad/s at k = 6.5e7, then *predicts* w_s at
k = 1.5e7 (paper 7727.4 rad/s) with the paper's design-2 damping changes. This
script asks how much that prediction is worth: it refits the same parameters
(same bounds, same prior, same residuals) with one extra residual that pins
the k = 1.5e7 prediction to a chosen value, starting from the shipped model.
If every pinned refit still reproduces Table 3 and w_s(6.5e7) as well as the
shipped one does, the data do not determine the prediction, and no calibration
can predict it to better than the spread of the pinned values.

Each refit is Levenberg-Marquardt on exact `jax.jacfwd` Jacobians (the
calibration's full-model residual plus the pin), 16 iterations of about 10 s
on 2 shared cores. The result is checked with the public API on
`rotorjax.examples.turbopump(k, geometry=...)` and, with ``--write``, saved as
``tests/data/turbopump_pinned_<w>.json`` for
`tests/test_calibration.py::test_design2_prediction_not_identified`.

Run from the repository root (about 10 min for the three default pins)::

    .venv/bin/python benchmarks/identifiability.py --write
    .venv/bin/python benchmarks/identifiability.py --check   # the written refits only, ~1 min
"""

import argparse
import json
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import calibrate_turbopump as cal
import rotorjax as rj
from rotorjax import examples as ex

ROOT = Path(__file__).resolve().parents[1]
TEST_DATA = ROOT / "tests" / "data"
PIN_WEIGHT = 1.0  # weight of the pin (relative error of w_s(1.5e7)) against the relative errors of Table 3


def fix_density(rho=cal.STEEL_RHO):
    """The calibration's fixed shaft density (as its main() does before tracing)."""
    i = cal.NAMES.index("rho")
    cal.LO[i], cal.HI[i], cal.NOM[i] = np.log(rho * (1 - 1e-6)), np.log(rho * (1 + 1e-6)), np.log(rho)


def shipped_x():
    """The shipped model as the calibration's parameter vector (u, log eta_v_factor)."""
    g = ex._GEOMETRY

    def disk(d):  # invert cal.disk: Ip = m r^2 / 2, Id = Ip / 2 + m t^2 / 12
        m = d["m"]
        return [m, np.sqrt(2 * d["Ip"] / m), np.sqrt(max(12 * (d["Id"] - d["Ip"] / 2) / m, 1e-12))]

    v = (g["lengths"] + g["diameters"] + disk(g["impeller"]) + disk(g["turbine"])
         + [g["material"]["E"], g["material"]["rho"], g["seal"]["dP"], g["seal"]["z"]])
    return np.concatenate([cal.to_u(v), [np.log(g["eta_v_factor"])]])


def log_design2(x):
    return jnp.log(cal.onset(cal.model_data(x[:-1]), 1.5e7, jnp.exp(x[-1])).speed)


log_design2_grad = jax.jit(jax.value_and_grad(log_design2))


def residual(x, pin, guess):
    r, (a, b, res, ws) = cal.full_relative_jit(x, *guess, 12)
    lw, _ = log_design2_grad(jnp.asarray(x))
    full = np.concatenate([np.asarray(r), np.asarray(cal.prior_x(x)), [PIN_WEIGHT * (float(lw) - np.log(pin))]])
    return full, (a, b, float(ws), float(np.exp(lw)), float(res))


def pinned_fit(x, pin, iters, t0):
    """Levenberg-Marquardt (Marquardt scaling, fresh exact Jacobian each step)."""
    guess, lam = cal.cold(), 1e-3
    r, aux = residual(x, pin, guess)
    cost = r @ r
    for it in range(iters):
        J, _ = cal.full_jacobian_jit(x, aux[0], aux[1])
        _, g = log_design2_grad(jnp.asarray(x))
        J = np.concatenate([np.asarray(J), np.asarray(cal.prior_jacobian_jit(x)), PIN_WEIGHT * np.asarray(g)[None]])
        A, grad = J.T @ J, J.T @ r
        while True:
            xn = x - np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-15), grad)
            rn, auxn = residual(xn, pin, (aux[0], aux[1]))
            if np.isfinite(rn @ rn) and rn @ rn < cost:
                lam = max(lam / 3, 1e-9)
                break
            lam *= 5
            if lam > 1e6:
                return x
        done = cost - rn @ rn < 1e-4 * cost
        x, r, aux, cost = xn, rn, auxn, rn @ rn
        print(f"  pin {pin:.1f}, it {it + 1:2d}: Table 3 max|rel| {np.abs(r[:45]).max():.2e}, "
              f"w_s(6.5e7) {aux[2]:.1f}, w_s(1.5e7) {aux[3]:.1f} ({time.time() - t0:.0f} s)", flush=True)
        if done:
            break
    return x


@jax.jit
def _table3(ks, geometry):
    """Table 3's critical speeds of `geometry` (numbers only: one compile for every geometry)."""
    return jax.vmap(lambda k: rj.critical_speeds(ex.turbopump(k, seal=True, geometry=geometry), 3))(ks)


def check(geometry):
    """Table 3 max relative error (NaN if a critical speed did not converge), w_s at
    both designs: public API only."""
    geometry = {k: v for k, v in geometry.items() if k != "source"}
    res = _table3(jnp.asarray([r["k"] for r in cal.T3]), geometry)
    w = np.where(np.asarray(res.converged), np.asarray(res.speed), np.nan)  # not converged: reported as NaN
    ws = [float(rj.stability_threshold(ex.turbopump(k, geometry=geometry), (1000.0, 20000.0)).speed)
          for k in (6.5e7, 1.5e7)]
    return float(np.abs(w / cal.W3 - 1).max()), ws


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pins", type=float, nargs="+", default=[7000.0, 7727.4, 9500.0],
                    help="pinned values of the k = 1.5e7 prediction, rad/s")
    ap.add_argument("--iters", type=int, default=16)
    ap.add_argument("--write", action="store_true", help="write tests/data/turbopump_pinned_<w>.json")
    ap.add_argument("--check", action="store_true",
                    help="no refits: check the written tests/data/turbopump_pinned_*.json")
    args = ap.parse_args()
    fix_density()
    t0 = time.time()
    x0 = shipped_x()
    rows = [("shipped", None, ex._GEOMETRY)]
    if args.check:
        for path in sorted(TEST_DATA.glob("turbopump_pinned_*.json")):
            pin = float(path.stem.rsplit("_", 1)[1])
            rows.append((f"pinned {pin:.0f}", pin, json.loads(path.read_text())))
    for pin in [] if args.check else args.pins:
        print(f"refit with w_s(1.5e7) pinned to {pin} rad/s, from the shipped model", flush=True)
        x = pinned_fit(x0.copy(), pin, args.iters, t0)
        u, fac = cal.rounded_u(x[:-1]), float(f"{np.exp(x[-1]):.6g}")
        g = cal.to_json(u, fac, f"benchmarks/identifiability.py: the calibration of benchmarks/calibrate_turbopump.py "
                                f"(same parameters, bounds, prior and residuals) with the k = 1.5e7 onset speed "
                                f"pinned to {pin} rad/s, started from the shipped rotorjax/data/turbopump.json.")
        rows.append((f"pinned {pin:.0f}", pin, g))
        v, v0 = np.asarray(cal.values(x[:-1])), np.asarray(cal.values(x0[:-1]))
        moved = [f"{n} {a / b - 1:+.0%}" for n, a, b in zip(cal.NAMES, v, v0) if abs(a / b - 1) > 0.05]
        print("  changed by > 5 %:", ", ".join(moved), f"eta_v_factor {np.exp(x[-1] - x0[-1]) - 1:+.0%}")
        if args.write:
            TEST_DATA.mkdir(exist_ok=True)
            path = TEST_DATA / f"turbopump_pinned_{pin:.0f}.json"
            path.write_text(json.dumps(g, indent=1) + "\n")
            print(f"  wrote {path.relative_to(ROOT)}")

    ws_paper = cal.ROW2[(1.5e7, "internal damping")]["ws"]
    print(f"\npublic-API check (rotorjax.examples.turbopump(k, geometry=...)); paper: Table 3, "
          f"w_s(6.5e7) = {cal.WS_TARGET}, w_s(1.5e7) = {ws_paper} rad/s")
    print(f"{'model':>14} | {'Table 3 max|err|':>16} | {'w_s(6.5e7)':>10} | {'w_s(1.5e7)':>10} | {'vs paper':>8}")
    for name, _, g in rows:
        e3, (w1, w2) = check(g)
        print(f"{name:>14} | {100 * e3:15.3f}% | {w1:10.1f} | {w2:10.1f} | {100 * (w2 / ws_paper - 1):+7.1f}%")
    print(f"total {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
