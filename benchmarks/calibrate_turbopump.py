"""Calibrate the unpublished turbopump geometry against the paper's tables.

Bai, Xu & Wang (turbopump-flexible-support.txt) give the critical speeds of
their turbopump model (Table 3: w_c1, w_c2, w_c3 at 15 turbine-end support
stiffnesses k = 0.5..7.5e7 N/m, computed with the seal in place) and the
linear onset speed of instability (Table 2: w_s = 3666.1 rad/s at k = 6.5e7
with internal damping only), but not the shaft geometry, the material, the
disk data or the seal's pressure drop. This script fits them, from the first
guess that was shipped before calibration:

Parameters: 10 element lengths, 10 diameters, impeller and turbine mass /
outer radius / axial width (Ip = m r^2/2, Id = Ip/2 + m t^2/12), Young's
modulus (steel density fixed unless --fit-rho), the seal's pressure drop dP
and inlet loss z, and eta_v_factor (the paper's eta_v = 1700 N s/m^2 times
it). All are bounded log-parameters (a logistic map between physical
bounds) with a weak prior towards a plausible turbopump (total shaft length
0.3 m). Residuals: relative errors of the 45 Table 3 numbers (with the seal),
of Table 2's two no-seal w_c1 (weight --no-seal-weight: they fix the seal's
w_c1 shift, +1.3 rad/s at 6.5e7 and +10.4 at 1.5e7 in the paper) and of w_s.

1. Multistart Levenberg-Marquardt on a cheap surrogate: the undamped forward
   synchronous critical speeds, which for an axisymmetric rotor are the
   eigenvalues of the real symmetric 22 x 22 problem
   ``K_r phi = w^2 (M_r - G_r) phi`` (the forward circular-whirl projection of
   ``K q = w^2 (M - iG) q``), with the seal's real synchronous stiffness
   ``K0 - mf (1 - tau0)^2 w^2`` at node 3 by fixed-point iteration.
2. eta_v_factor by Newton on log(factor) (jax.grad through
   `rotorjax.stability_threshold`) so that w_s(6.5e7) = 3666.1 rad/s.
3. Defect correction: the full damped model (the package's rotors; damped
   forward critical speeds ``wd(w) = w``) is evaluated and its difference
   from the surrogate (external, internal and seal damping) is added to the
   surrogate's residual for another surrogate fit.
4. Levenberg-Marquardt on the full model, geometry, seal and eta_v_factor
   together (w_s in the residual); exact Jacobians by jax.jacfwd through the
   implicit-function-theorem critical speeds and onset speed, Broyden updates
   between them.
5. Rounding to the written digits, a last Newton polish of eta_v_factor, and
   the predicted w_s at k = 1.5e7 with the paper's design-2 damping changes
   (external x2.5, internal x0.26).

Writes ``rotorjax/data/turbopump.json`` and prints the 45-number table from
the public `rotorjax.critical_speeds` on `rotorjax.examples.turbopump` built
from the written file.

Run from the repository root (about 2-4 min on 2 shared cores)::

    .venv/bin/python benchmarks/calibrate_turbopump.py
"""

import argparse
import importlib
import json
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import rotorjax as rj
from rotorjax import examples as ex
from rotorjax._analysis.critical_speeds import forward_wd
from rotorjax._assembly import assemble

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "rotorjax" / "data"
PAPER = ex.paper_tables()
T3 = PAPER["table3"]
KS = np.array([r["k"] for r in T3])
W3 = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in T3])
ROW2 = {(r["k"], r["case"]): r for r in PAPER["table2"]}
K2 = np.array([1.5e7, 6.5e7])
W2 = np.array([[ROW2[(k, "internal damping")][w] for w in ("wc1", "wc2")] for k in K2])
WS_TARGET = ROW2[(6.5e7, "internal damping")]["ws"]
WS_DESIGN2 = ROW2[(1.5e7, "internal damping")]["ws"]

# The first guess (the values shipped before calibration).
FIRST_GUESS = dict(
    lengths=[0.025, 0.025, 0.030, 0.030, 0.040, 0.040, 0.030, 0.030, 0.025, 0.025],
    diameters=[0.025, 0.025, 0.030, 0.035, 0.035, 0.035, 0.035, 0.030, 0.030, 0.030],
    impeller=dict(m=1.5, r=0.055, t=0.025), turbine=dict(m=3.0, r=0.065, t=0.020),
    E=211e9, rho=7810.0, dP=5e6, z=0.1)

POISSON = 0.3         # E is fitted, G_s = E / (2 (1 + POISSON))
STEEL_RHO = 7810.0    # kg/m^3, rotorjax.examples.steel(); the default, fixed shaft density
LENGTH_TOTAL, LENGTH_TOTAL_SIGMA = 0.30, 0.05   # m, relative
PRIOR_WEIGHT = 3e-4   # prior residuals (in units of sigma) against relative errors
NO_SEAL_WEIGHT = 0.3  # weight of Table 2's no-seal critical speeds (the seal shift) against Table 3
NO_SEAL_MODES = 1     # fit Table 2's no-seal w_c1 (1) or w_c1 and w_c2 (2)
FIT_RHO, FIXED_RHO = False, STEEL_RHO
WS_WEIGHT = 1.0       # weight of Table 2's w_s at k = 6.5e7 (relative error) in the full-model fit
# name, lower bound, upper bound, prior centre, prior sigma (log); "lin" = linear bounds
SPEC = ([(f"L{i}", 0.008, 0.08, 0.03, 0.7, "log") for i in range(10)]
        + [(f"D{i}", 0.015, 0.060, 0.030, 0.5, "log") for i in range(10)]
        + [("m_imp", 0.5, 10.0, 2.5, 0.7, "log"), ("r_imp", 0.035, 0.09, 0.055, 0.3, "log"),
           ("t_imp", 0.005, 0.06, 0.025, 0.7, "log"),
           ("m_tur", 0.5, 10.0, 3.0, 0.7, "log"), ("r_tur", 0.035, 0.09, 0.065, 0.3, "log"),
           ("t_tur", 0.005, 0.06, 0.020, 0.7, "log"),
           ("E", 100e9, 220e9, 200e9, 0.2, "log"), ("rho", 4400.0, 8000.0, 7810.0, 0.3, "log"),
           ("dP", 1e5, 3e7, 5e6, 2.0, "log"), ("z", 0.0, 0.5, 0.1, 0.5, "lin")])
NAMES = [s[0] for s in SPEC]
IS_LOG = np.array([s[5] == "log" for s in SPEC])
_t = lambda v: np.where(IS_LOG, np.log(np.maximum(v, 1e-300)), v)
LO, HI = _t(np.array([s[1] for s in SPEC])), _t(np.array([s[2] for s in SPEC]))
NOM, SIG = _t(np.array([s[3] for s in SPEC])), np.array([s[4] for s in SPEC])
N_CAND = 12           # modes examined per critical speed (as rotorjax.critical_speeds)


# ---- parameters ----------------------------------------------------------------
def transformed(u):
    """Unconstrained u -> log (or linear) parameter inside its bounds."""
    return LO + (HI - LO) * jax.nn.sigmoid(u)


def values(u):
    t = transformed(u)
    return jnp.where(IS_LOG, jnp.exp(t), t)


def to_u(v):
    s = (_t(np.asarray(v, float)) - LO) / (HI - LO)
    s = np.clip(s, 1e-6, 1 - 1e-6)
    return np.log(s / (1 - s))


def first_guess_u():
    g = FIRST_GUESS
    v = (g["lengths"] + g["diameters"]
         + [g["impeller"][n] for n in "mrt"] + [g["turbine"][n] for n in "mrt"] + [g["E"], g["rho"], g["dP"], g["z"]])
    return to_u(v)


def disk(m, r, t):
    """A disk of mass m, outer radius r, axial width t: Ip = m r^2/2, Id = Ip/2 + m t^2/12."""
    Ip = m * r**2 / 2
    return dict(m=m, Id=Ip / 2 + m * t**2 / 12, Ip=Ip)


def model_data(u):
    v = dict(zip(NAMES, values(u)))
    return dict(lengths=[v[f"L{i}"] for i in range(10)], diameters=[v[f"D{i}"] for i in range(10)],
                impeller=disk(v["m_imp"], v["r_imp"], v["t_imp"]),
                turbine=disk(v["m_tur"], v["r_tur"], v["t_tur"]),
                material=dict(rho=v["rho"], E=v["E"], G_s=v["E"] / (2 * (1 + POISSON))),
                dP=v["dP"], z=v["z"])


def geometry(d, eta_v_factor=1.0):
    """`model_data` in the format of ``rotorjax/data/turbopump.json`` (the
    `geometry` argument of `rotorjax.examples.turbopump`)."""
    return dict(lengths=d["lengths"], diameters=d["diameters"], impeller=d["impeller"], turbine=d["turbine"],
                material=d["material"], eta_v_factor=eta_v_factor, seal=dict(dP=d["dP"], z=d["z"]))


def build(d, k, seal, eta_v_factor=1.0):
    """`rotorjax.examples.turbopump(k, seal)` for the data `d`."""
    return ex.turbopump(k, seal=seal, geometry=geometry(d, eta_v_factor))


# ---- surrogate: undamped forward synchronous critical speeds ----------------------
def _projection(n_nodes):
    """Forward circular whirl: y = -i x, -alpha = -i beta (44 x 22)."""
    P = np.zeros((4 * n_nodes, 2 * n_nodes), complex)
    for n in range(n_nodes):
        P[4 * n, 2 * n], P[4 * n + 1, 2 * n] = 1, -1j
        P[4 * n + 3, 2 * n + 1], P[4 * n + 2, 2 * n + 1] = 1, 1j
    return jnp.asarray(P)


P_FWD = _projection(11)
SEAL_X = 2 * ex.SEAL_NODE  # the seal node's translation in the projected coordinates


def _sync(Kr, Br):
    """The three lowest w > 0 of ``Kr phi = w^2 Br phi`` (Kr SPD, Br indefinite).

    Solved on stopped matrices (Cholesky of Kr, symmetric eigh); values and
    first derivatives by the generalised Rayleigh quotient at the stopped
    eigenvector, ``1/w^2 = phi^T Br phi / phi^T Kr phi``.
    """
    K0, B0 = jax.lax.stop_gradient(Kr), jax.lax.stop_gradient(Br)
    Li = jax.scipy.linalg.solve_triangular(jnp.linalg.cholesky(K0), jnp.eye(K0.shape[0]), lower=True)
    nu0, V = jnp.linalg.eigh(Li @ B0 @ Li.T)
    phi = (Li.T @ V)[:, jnp.argsort(-nu0)[:3]]
    nu = jnp.einsum("ik,ij,jk->k", phi, Br, phi) / jnp.einsum("ik,ij,jk->k", phi, Kr, phi)
    return 1 / jnp.sqrt(nu)


def seal_sync(w, d):
    """The linearised seal in forward synchronous whirl at `w`: the real part
    of its complex stiffness is ``K0 - mf (1 - tau0)^2 w^2`` (returned as the
    stiffness K0 and the mass mf (1 - tau0)^2)."""
    c = rj.black_childs(ex.SEAL_LENGTH, ex.SEAL_RADIUS, ex.SEAL_CLEARANCE, d["dP"], ex.SEAL_RHO,
                        ex.SEAL_NU, w, d["z"], 0.079, -0.25)
    return c.K0, c.mf * (1 - ex.SEAL_TAU0) ** 2


def surrogate(d, k, seal, passes=2):
    S = assemble(build(d, k, False), 0.0)
    Kr = jnp.real(P_FWD.conj().T @ S.K @ P_FWD)
    Br = jnp.real(P_FWD.conj().T @ (S.M - 1j * S.G) @ P_FWD)
    w = _sync(Kr, Br)
    if not seal:
        return w
    for _ in range(passes):
        ws = []
        for i in range(3):
            ks, ms = seal_sync(w[i], d)  # projected coordinates carry a factor 2
            ws.append(_sync(Kr.at[SEAL_X, SEAL_X].add(2 * ks), Br.at[SEAL_X, SEAL_X].add(2 * ms))[i])
        w = jnp.stack(ws)
    return w


def surrogate_speeds(u):
    d = model_data(u)
    a = jax.vmap(lambda k: surrogate(d, k, True))(jnp.asarray(KS))
    b = jax.vmap(lambda k: surrogate(d, k, False)[:NO_SEAL_MODES])(jnp.asarray(K2))
    return jnp.concatenate([(a / W3 - 1).ravel(), NO_SEAL_WEIGHT * (b / W2[:, :NO_SEAL_MODES] - 1).ravel()])


def prior(u):
    t = transformed(u)
    total = jnp.log(jnp.sum(jnp.exp(t[:10])) / LENGTH_TOTAL) / LENGTH_TOTAL_SIGMA
    return PRIOR_WEIGHT * jnp.concatenate([(t - NOM) / SIG, total[None]])


def residuals(u, defect):
    return jnp.concatenate([surrogate_speeds(u) + defect, prior(u)])


residuals_jit = jax.jit(residuals)
jacobian_jit = jax.jit(jax.jacfwd(residuals))


def levenberg_marquardt(u, defect, iters, lam=1e-3, label=""):
    """Levenberg-Marquardt with Marquardt's diagonal scaling on `residuals`."""
    r = np.asarray(residuals_jit(u, defect))
    cost = r @ r
    for it in range(iters):
        J = np.asarray(jacobian_jit(u, defect))
        A, g = J.T @ J, J.T @ r
        while True:
            un = u - np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-15), g)
            rn = np.asarray(residuals_jit(un, defect))
            cn = rn @ rn
            if np.isfinite(cn) and cn < cost:
                lam = max(lam / 3, 1e-10)
                break
            lam *= 5
            if lam > 1e6:
                return u, cost
        done = cost - cn < 1e-5 * cost
        u, r, cost = un, rn, cn
        if it % 10 == 9 or done:
            fit = np.abs(r[:45 + 2 * NO_SEAL_MODES])
            print(f"    {label} it {it + 1:3d}: cost {cost:.3e}, max|rel| {fit.max():.2e}, mean {fit.mean():.2e}",
                  flush=True)
        if done:
            break
    return u, cost


# ---- the full model: damped forward critical speeds wd(w) = w ---------------------
def critical_from(rotor, guesses, iters):
    """Forward critical speeds of `rotor` by Newton from `guesses` (the same
    root ``wd_k(w) = w`` as `rotorjax.critical_speeds`, here warm-started; the
    hysteretic term is dropped because its rotating-frame sign is undefined
    exactly at synchronous whirl). Newton runs on the stopped rotor; one final
    correction with a stopped slope gives the implicit-function derivatives.
    Returns speeds and relative residuals."""
    stopped = jax.lax.stop_gradient(rotor)

    def one(w0, k):
        g = lambda r, w: forward_wd(r, w, k, N_CAND, "none") - w

        def step(_, w):
            val, slope = jax.jvp(lambda s: g(stopped, s), (w,), (jnp.ones_like(w),))
            return w + jnp.clip(-val / slope, -0.05 * w, 0.05 * w)

        w = jax.lax.stop_gradient(jax.lax.fori_loop(0, iters, step, jax.lax.stop_gradient(w0)))
        val = g(rotor, w)
        _, slope = jax.jvp(lambda s: g(stopped, s), (w,), (1.0,))
        return w - val / jax.lax.stop_gradient(slope), jnp.abs(jax.lax.stop_gradient(val)) / w

    return jax.vmap(one)(guesses, jnp.arange(guesses.shape[0]))


def onset(d, k, eta_v_factor, speed_range=(1000.0, 20000.0)):
    """Linear onset speed of instability of the rotor without the seal."""
    return rj.stability_threshold(build(d, k, False, eta_v_factor), speed_range, throw=False)


def full_relative(x, g3, g2, iters=4):
    """Residuals of the full model at ``x = (u, log eta_v_factor)``: relative
    errors of the 45 Table 3 speeds (with the seal), of Table 2's no-seal
    speeds (weighted) and of w_s at k = 6.5e7; critical speeds by Newton from
    the warm-start guesses. Speeds, Newton residual and w_s as aux."""
    d, fac = model_data(x[:-1]), jnp.exp(x[-1])
    a, ra = jax.vmap(lambda k, g: critical_from(build(d, k, True, fac), g, iters))(jnp.asarray(KS), g3)
    b, rb = jax.vmap(lambda k, g: critical_from(build(d, k, False, fac), g, iters))(jnp.asarray(K2), g2)
    ws = onset(d, 6.5e7, fac).speed
    r = jnp.concatenate([(a / W3 - 1).ravel(),
                         NO_SEAL_WEIGHT * (b[:, :NO_SEAL_MODES] / W2[:, :NO_SEAL_MODES] - 1).ravel(),
                         WS_WEIGHT * (ws / WS_TARGET - 1)[None]])
    return r, (a, b, jnp.maximum(ra.max(), rb.max()), ws)


full_relative_jit = jax.jit(full_relative, static_argnums=3)
full_jacobian_jit = jax.jit(jax.jacfwd(full_relative, has_aux=True))


def prior_x(x):
    return prior(x[:-1])


prior_jacobian_jit = jax.jit(jax.jacfwd(prior_x))


def cold():
    return jnp.asarray(W3), jnp.asarray(W2)


def full_residual(x, guess):
    r, (a, b, res, ws) = full_relative_jit(x, *guess)
    if not float(res) < 1e-8:  # not converged from the warm start: more iterations from the table
        r, (a, b, res, ws) = full_relative_jit(x, *cold(), 12)
    return np.asarray(r), (a, b, float(ws)), float(res)


def levenberg_marquardt_full(x, guess, iters, lam=1e-3):
    """Levenberg-Marquardt on the full model: exact Jacobian (jax.jacfwd, implicit
    function theorem) at the start and after a rejected step, Broyden rank-one
    updates after accepted ones."""
    r_m, speeds, res = full_residual(x, guess)
    guess = (speeds[0], speeds[1])
    J_m, fresh = None, False
    r = np.concatenate([r_m, np.asarray(prior_x(x))])
    cost = r @ r
    for it in range(iters):
        if J_m is None:
            J_m, _ = full_jacobian_jit(x, *guess)
            J_m, fresh = np.asarray(J_m), True
        J = np.concatenate([J_m, np.asarray(prior_jacobian_jit(x))])
        A, g = J.T @ J, J.T @ r
        step = -np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-15), g)
        rn_m, sp, res = full_residual(x + step, guess)
        rn = np.concatenate([rn_m, np.asarray(prior_x(x + step))])
        cn = rn @ rn
        if np.isfinite(cn) and cn < cost:
            J_m = J_m + np.outer(rn_m - r_m - J_m @ step, step) / (step @ step)  # Broyden
            fresh, lam = False, max(lam / 3, 1e-10)
            done = cost - cn < 1e-4 * cost
            x, r, r_m, cost, guess = x + step, rn, rn_m, cn, (sp[0], sp[1])
            print(f"    full LM it {it + 1:2d}: cost {cost:.3e}, Table 3 max|rel| {np.abs(r_m[:45]).max():.2e},"
                  f" mean {np.abs(r_m[:45]).mean():.2e}; w_s {sp[2]:.1f}, eta_v_factor {np.exp(x[-1]):.4f}"
                  f" (Newton residual {res:.0e})", flush=True)
            if done:
                break
        else:
            lam *= 5
            if fresh and lam > 1e6:
                break
            if not fresh:
                J_m = None
    return x, r_m, guess


# ---- internal damping: eta_v_factor from w_s ------------------------------------
def calibrate_eta_v(d, factor=1.0, iters=8, tol=1e-7):
    log_ws = jax.jit(jax.value_and_grad(lambda lf: jnp.log(onset(d, 6.5e7, jnp.exp(lf)).speed)))
    lf = np.log(factor)
    for it in range(iters):
        val, slope = log_ws(lf)
        print(f"    eta_v_factor {np.exp(lf):.5f}: w_s(6.5e7) = {np.exp(float(val)):.2f} rad/s", flush=True)
        if abs(float(val) - np.log(WS_TARGET)) < tol:
            break
        lf = lf - (float(val) - np.log(WS_TARGET)) / float(slope)
    return float(np.exp(lf))


# ---- main ------------------------------------------------------------------------
def to_json(u, eta_v_factor, source):
    d = jax.tree_util.tree_map(float, model_data(u))
    r = lambda x, n=6: float(f"{x:.{n}g}")
    return {
        "source": source,
        "lengths": [r(x) for x in d["lengths"]],
        "diameters": [r(x) for x in d["diameters"]],
        "impeller": {k: r(v) for k, v in d["impeller"].items()},
        "turbine": {k: r(v) for k, v in d["turbine"].items()},
        "material": {k: (FIXED_RHO if k == "rho" and not FIT_RHO else r(v)) for k, v in d["material"].items()},
        "eta_v_factor": r(eta_v_factor),
        "external_damping_factor_design2": 2.5,
        "internal_damping_factor_design2": 0.26,
        "seal": {"dP": r(d["dP"]), "z": r(d["z"])},
    }


def rounded_u(u):
    """u of the parameters as written (6 significant digits), so that the
    reported residuals are those of the shipped file."""
    v = np.asarray(values(u))
    return to_u([float(f"{x:.6g}") for x in v])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--starts", type=int, default=4, help="multistart count for stage 1")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--outer", type=int, default=3, help="defect-correction iterations")
    ap.add_argument("--full-iters", type=int, default=12, help="full-model Levenberg-Marquardt iterations")
    ap.add_argument("--no-write", action="store_true", help="do not write rotorjax/data/turbopump.json")
    ap.add_argument("--no-seal-weight", type=float, default=NO_SEAL_WEIGHT)
    ap.add_argument("--no-seal-modes", type=int, default=NO_SEAL_MODES, choices=(1, 2))
    ap.add_argument("--rho", type=float, default=STEEL_RHO, help="shaft density, kg/m^3 (default: steel)")
    ap.add_argument("--fit-rho", action="store_true", help="fit the density too (within its bounds)")
    ap.add_argument("--save-u", default=None, help="save the fitted unconstrained parameters (.npy)")
    args = ap.parse_args()
    globals()["NO_SEAL_WEIGHT"] = args.no_seal_weight
    globals()["NO_SEAL_MODES"] = args.no_seal_modes
    if not args.fit_rho:  # fixed density; before anything is traced (the bounds are read at trace time)
        i = NAMES.index("rho")
        LO[i], HI[i], NOM[i] = np.log(args.rho * (1 - 1e-6)), np.log(args.rho * (1 + 1e-6)), np.log(args.rho)
    globals()["FIT_RHO"], globals()["FIXED_RHO"] = args.fit_rho, args.rho
    t_start = time.time()
    rng = np.random.default_rng(args.seed)
    zero = jnp.zeros(45 + 2 * NO_SEAL_MODES)

    print(f"stage 1: surrogate fit, {args.starts} starts from the first guess", flush=True)
    u0 = first_guess_u()
    best = None
    for s in range(args.starts):
        us = u0 if s == 0 else u0 + rng.normal(0.0, 0.5, u0.shape)
        us, cost = levenberg_marquardt(us, zero, 150, label=f"start {s}")
        print(f"  start {s}: cost {cost:.3e} ({time.time() - t_start:.0f} s)", flush=True)
        if best is None or cost < best[1]:
            best = (us, cost)
    u = best[0]

    print("stage 2: internal damping level (eta_v_factor) from w_s = "
          f"{WS_TARGET} rad/s at k = 6.5e7 for the stage-1 geometry", flush=True)
    factor = calibrate_eta_v(model_data(u))
    x = np.concatenate([u, [np.log(factor)]])
    n_fit = 45 + 2 * NO_SEAL_MODES

    print("stage 3: defect correction with the full damped model", flush=True)
    r_full, speeds, res = full_residual(x, cold())
    for it in range(args.outer):
        defect = jnp.asarray(r_full[:n_fit] - np.asarray(surrogate_speeds(x[:-1])))
        print(f"  outer {it}: full model Table 3 max|rel| {np.abs(r_full[:45]).max():.2e}"
              f" mean {np.abs(r_full[:45]).mean():.2e}, w_s {speeds[2]:.1f} (Newton residual {res:.1e});"
              f" surrogate defect max {np.abs(defect).max():.2e} ({time.time() - t_start:.0f} s)", flush=True)
        un, _ = levenberg_marquardt(x[:-1], defect, 60, label=f"outer {it}")
        xn = np.concatenate([un, x[-1:]])
        rn, sp, res = full_residual(xn, (speeds[0], speeds[1]))
        if not rn @ rn < r_full @ r_full:
            break
        x, r_full, speeds = xn, rn, sp
    print("stage 4: Levenberg-Marquardt on the full model (geometry, seal and eta_v_factor; "
          f"w_s in the residual) ({time.time() - t_start:.0f} s)", flush=True)
    x, r_full, speeds = levenberg_marquardt_full(x, (speeds[0], speeds[1]), args.full_iters)

    print("stage 5: round to the written digits, polish eta_v_factor", flush=True)
    u = rounded_u(x[:-1])
    d = model_data(u)
    factor = float(f"{calibrate_eta_v(d, float(np.exp(x[-1])), tol=1e-9):.6g}")
    x = np.concatenate([u, [np.log(factor)]])
    r_full, speeds, res = full_residual(x, (speeds[0], speeds[1]))
    print(f"  final: Table 3 max|rel| {np.abs(r_full[:45]).max():.2e} mean {np.abs(r_full[:45]).mean():.2e}"
          f" ({time.time() - t_start:.0f} s)", flush=True)

    print("parameters (value, bounds; * = within 1 % of a bound in the transformed scale):")
    t, v = np.asarray(transformed(u)), np.asarray(values(u))
    for n, xv, ti, lo, hi, spec in zip(NAMES, v, t, LO, HI, SPEC):
        edge = "*" if min(ti - lo, hi - ti) < 0.01 * (hi - lo) else ""
        print(f"  {n:6s} {xv:12.5g}  [{spec[1]:.3g}, {spec[2]:.3g}] {edge}")
    print(f"  eta_v_factor {factor}")
    if args.save_u:
        np.save(args.save_u, x)

    d2 = onset(d, 1.5e7, factor)
    d1 = onset(d, 6.5e7, factor)
    a, b = np.asarray(speeds[0]), np.asarray(speeds[1])[:, 0]
    rel3 = np.abs(a / W3 - 1)
    shift = [float(a[list(KS).index(k), 0] - b[i]) for i, k in enumerate(K2)]
    dd = jax.tree_util.tree_map(float, d)
    source = (
        "Calibrated by benchmarks/calibrate_turbopump.py against Bai, Xu & Wang (turbopump-flexible-support.txt): "
        f"geometry, E{', rho' if FIT_RHO else ''} and the seal's dP, z fitted to the 45 Table 3 critical speeds "
        "(with the seal; "
        f"max |rel. error| {rel3.max():.1e}, mean {rel3.mean():.1e}) and, with weight {NO_SEAL_WEIGHT}, to "
        f"Table 2's w_c1 without the seal (seal shift of w_c1: {shift[1]:+.1f} rad/s at k = 6.5e7, paper +1.3; "
        f"{shift[0]:+.1f} at 1.5e7, paper +10.4); eta_v_factor jointly from Table 2's w_s = {WS_TARGET} rad/s "
        f"at k = 6.5e7 (internal damping, no seal; model {float(d1.speed):.1f}); predicted w_s at 1.5e7 with "
        f"external x2.5, internal x0.26: {float(d2.speed):.1f} rad/s (paper {WS_DESIGN2}). "
        "Disks: Ip = m r^2/2, Id = Ip/2 + m t^2/12 with fitted m, r, t. Poisson 0.3"
        f"{'' if FIT_RHO else f', density {FIXED_RHO} kg/m^3 (steel)'}. "
        f"Seal fluid rho = {ex.SEAL_RHO} kg/m^3 (rotorjax.examples): its Black-Childs added mass shifts w_c2 "
        f"by {float(a[list(KS).index(1.5e7), 1] - np.asarray(speeds[1])[0, 1]):+.0f} rad/s at "
        "k = 1.5e7 (paper -2.1), so Table 2's no-seal w_c2 is not reproduced. "
        f"Total shaft length {sum(dd['lengths']):.4f} m. SI units.")
    out = to_json(u, factor, source)
    if not args.no_write:
        (DATA / "turbopump.json").write_text(json.dumps(out, indent=1) + "\n")
        print(f"wrote {DATA / 'turbopump.json'}")
    print(json.dumps(out, indent=1))

    # Check with the public API on the shipped model.
    importlib.reload(ex) if not args.no_write else None
    crit = jax.jit(jax.vmap(lambda k: rj.critical_speeds(ex.turbopump(k, seal=True), 3)))
    res = crit(jnp.asarray(KS)) if not args.no_write else None
    w = np.asarray(res.speed) if res is not None else a
    conv = np.asarray(res.converged) if res is not None else np.ones_like(a, bool)
    print("\nTable 3 (paper) vs rotorjax.critical_speeds(turbopump(k, seal=True)), rad/s")
    print(f"{'k 1e7 N/m':>9} | {'wc1 paper':>9} {'model':>9} {'rel':>8} | {'wc2 paper':>9} {'model':>9} {'rel':>8}"
          f" | {'wc3 paper':>9} {'model':>9} {'rel':>8}")
    for i, k in enumerate(KS):
        cells = " | ".join(f"{W3[i, j]:9.2f} {w[i, j]:9.2f} {w[i, j] / W3[i, j] - 1:+8.1e}"
                           + ("" if conv[i, j] else "*") for j in range(3))
        print(f"{k / 1e7:9.1f} | {cells}")
    rel = np.abs(w / W3 - 1)
    print(f"max |rel| {rel.max():.2e}, mean |rel| {rel.mean():.2e} (per mode max {rel.max(0)})"
          + ("" if conv.all() else "; * = rotorjax.critical_speeds reports not converged"))
    if not conv.all():
        print("WARNING: rotorjax.critical_speeds did not converge for the entries marked *; this fit's own "
              "solver (critical_from, warm-started) has the values above in the stage-5 line. Try another "
              "--seed or weight.")
    print(f"seal shift of w_c1: {shift[1]:+.2f} rad/s at 6.5e7 (paper +1.3), {shift[0]:+.2f} at 1.5e7 (paper +10.4)")
    b2 = np.asarray(speeds[1])
    for i, k in enumerate(K2):
        j = list(KS).index(k)
        print(f"no seal, k = {k:.1e}: w_c1 {b2[i, 0]:.2f} (paper {W2[i, 0]}), w_c2 {b2[i, 1]:.2f} (paper {W2[i, 1]});"
              f" seal shift of w_c2 {a[j, 1] - b2[i, 1]:+.2f} (paper {W3[j, 1] - W2[i, 1]:+.2f})")
    print(f"w_s(6.5e7) = {float(d1.speed):.2f} rad/s (paper {WS_TARGET}), whirl {float(d1.whirl_frequency):.1f} "
          f"rad/s (paper Omega {ROW2[(6.5e7, 'internal damping')]['Omega']})")
    print(f"w_s(1.5e7) = {float(d2.speed):.2f} rad/s predicted (paper {WS_DESIGN2}), whirl "
          f"{float(d2.whirl_frequency):.1f} rad/s (paper Omega {ROW2[(1.5e7, 'internal damping')]['Omega']})")
    print(f"total {time.time() - t_start:.0f} s")


if __name__ == "__main__":
    main()
