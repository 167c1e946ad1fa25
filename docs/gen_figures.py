"""The documentation site's figures, made at build time (docs/hooks.py runs this; ~1.5 min on 2 cores with a warm
compilation cache, 4-5 min cold):

    python docs/gen_figures.py OUTDIR

- ``first_rotor.png`` and ``first_rotor.txt``: docs/snippets/first_rotor.py run as it is shown on the
  "Getting started" page (its figure and its printed output);
- ``validation_*.png``: the validation page's comparison figures, each drawn from the model and the
  reference data of the tests it stands for (the tests' own modules are imported for their models and
  tables, so a figure cannot drift from its test), with ``measured.json``: the errors each figure
  shows, which the page quotes (``{{ measured.NAME }}``, filled in by docs/hooks.py). Panels are
  lettered (a), (b), ... as the page's "figure" column names them;
- ``validation_margins_K.png``: Figures M1-M6, each row's largest recorded share of its bound, from the
  suite's own record (docs/data/validation_margins.json, written by tests/margins.py).

The ROSS references are stored files (tests/data/*.json, docs/data/ross_campbell.json,
docs/data/ross_cylindrical.json): the build does not need ROSS. Every figure is computed with the
public API only (the tests' helpers, imported, may use more).
"""

import contextlib
import io
import json
import os
import re
import runpy
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the tests' models and reference tables

import rotorjax as rj  # noqa: E402  (before jax: it turns on float64)

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FIGURES = []
MEASURED = {}


def figure(fn):
    FIGURES.append(fn)
    return fn


def _test_constant(module, name):
    """A module-level constant of tests/MODULE.py, read without importing the module."""
    import ast

    tree = ast.parse((ROOT / "tests" / f"{module}.py").read_text())
    node = next(n.value for n in tree.body if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", None) == name)
    return eval(compile(ast.Expression(node), module, "eval"), {"dict": dict, "np": np})


def _rel(ours, ref):
    ours, ref = np.asarray(ours, float), np.asarray(ref, float)
    return np.abs(ours - ref) / np.abs(ref)


def _save(fig, out, name):
    fig.tight_layout()
    fig.savefig(out / name, dpi=110)
    plt.close(fig)


@figure
def first_rotor(out):
    """The getting-started snippets, run in OUTDIR as a reader runs them (the first writes campbell.png)."""
    printed = io.StringIO()
    cwd = os.getcwd()
    os.chdir(out)
    try:
        with contextlib.redirect_stdout(printed):
            names = runpy.run_path(str(ROOT / "docs" / "snippets" / "first_rotor.py"), run_name="__main__")
        (out / "first_rotor.txt").write_text(printed.getvalue())
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):  # the page's second snippet goes on from the first
            runpy.run_path(str(ROOT / "docs" / "snippets" / "first_rotor_grad.py"), init_globals=names,
                           run_name="__main__")
        (out / "first_rotor_grad.txt").write_text(printed.getvalue())
    finally:
        os.chdir(cwd)
    (out / "campbell.png").replace(out / "first_rotor.png")


@figure
def ross(out):
    """rotorjax against ROSS 2.3: the Campbell diagram of rotor_example and API 617 Level I's log-dec sweep."""
    ref = json.loads((ROOT / "docs" / "data" / "ross_campbell.json").read_text())
    speeds, ross_wd = np.asarray(ref["speeds"]), np.asarray(ref["wd"])
    rotor = rj.examples.rotor_example()
    ours = np.stack([np.sort(np.asarray(rj.modal(rotor, float(s), num_modes=12).wd))[: ross_wd.shape[1]]
                     for s in speeds])
    err = _rel(ours, ross_wd)
    MEASURED["ross_campbell_max"] = err.max()

    level1 = json.loads((ROOT / "tests" / "data" / "level1_ross.json").read_text())
    stage = _test_constant("test_level1", "STAGE")  # the test's impeller (its module imports ROSS)
    damped = rj.Rotor(rotor.shaft_elements, rotor.disk_elements,
                      [rj.BearingElement(n, kxx=1e6, kyy=0.8e6, cxx=level1["damping"]) for n in (0, 6)])
    res = rj.api_level1(damped, level1["node"], level1["speed"], [rj.Impeller(**stage)],
                        cross_coupling_range=tuple(level1["range"]), n_grid=level1["num"], throw=False)
    l1_ref = np.asarray(level1["damped"]["log_dec"])
    MEASURED["ross_level1_sweep"] = np.max(np.abs(np.asarray(res.log_dec) - l1_ref)) / np.max(np.abs(l1_ref))
    MEASURED["ross_level1_q0"] = abs(float(res.q0) / level1["damped"]["q0"] - 1)

    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    for j in range(ross_wd.shape[1]):
        ax[0].plot(speeds, ours[:, j], "-", color="C0", lw=1.2, label="rotorjax" if j == 0 else None)
        ax[0].plot(speeds, ross_wd[:, j], "o", mfc="none", color="C3", ms=5, label="ROSS 2.3" if j == 0 else None)
    ax[0].plot(speeds, speeds, "k--", lw=0.8, label="1x")
    ax[0].set(xlabel="rotor speed (rad/s)", ylabel="damped natural frequency (rad/s)",
              title="(a) Campbell diagram, rotor_example", ylim=(0, 1.05 * ross_wd.max()))
    ax[0].legend(fontsize=8)
    for j in range(ross_wd.shape[1]):
        ax[1].semilogy(speeds, np.maximum(err[:, j], 1e-17), ".-", lw=0.8, ms=4)
    ax[1].axhline(1e-8, color="k", ls="--", lw=1, label="tests' bound (1e-8)")
    ax[1].set(xlabel="rotor speed (rad/s)", ylabel="|rotorjax / ROSS - 1|",
              title=f"(b) relative difference, 8 modes (max {err.max():.1e})")
    ax[1].legend(fontsize=8)
    q = np.asarray(res.cross_coupling)
    ax[2].plot(q, res.log_dec, "-", color="C0", label="rotorjax api_level1")
    ax[2].plot(level1["damped"]["stiffness"], l1_ref, "o", mfc="none", color="C3", label="ROSS 2.3 run_level1")
    ax[2].axvline(level1["damped"]["q0"], color="C3", ls=":", label=f"ROSS Q_0 = {level1['damped']['q0']:.1f} N/m")
    ax[2].axhline(0.0, color="k", lw=0.6)
    ax[2].set(xlabel="cross-coupled stiffness Q (N/m)", ylabel="log dec, first forward mode",
              title="(c) API 617 Level I, rotor_example, 300 N s/m")
    ax[2].legend(fontsize=8)
    _save(fig, out, "validation_ross.png")


@figure
def closed_forms(out):
    """Closed forms: the Jeffcott threshold with internal damping, beam frequencies against the mesh."""
    import test_closed_forms as cf
    import test_linear_analyses as la

    c_i = 17 / 35 * la.J_ETA_V * la.J_L
    c_e = np.array([0.0, 10.0, 20.0, 40.0, 60.0, 80.0])
    threshold = lambda c: rj.stability_threshold(la.jeffcott(eta_v=la.J_ETA_V, c_e=c), (0.5 * la.J_WN, 4 * la.J_WN),
                                                 method=rj.GridBisection(n_grid=32)).speed
    ws = np.array([float(threshold(float(c))) for c in c_e])
    closed = la.J_WN * (1 + c_e / c_i)
    MEASURED["jeffcott_threshold_max"] = _rel(ws, closed).max()

    exact = cf.euler_frequencies()
    ns = np.array([5, 10, 20, 40])  # 20 and 40: the tests' meshes
    euler = np.stack([np.asarray(rj.modal(cf.simply_supported(int(n), **cf.EULER), 0.0, 8).wd)[::2] for n in ns])
    timo_exact = cf.timoshenko_frequencies(cf.KAPPA["cowper"])
    timo = np.stack([np.asarray(rj.modal(cf.simply_supported(int(n)), 0.0, 8).wd)[::2] for n in ns])
    MEASURED["euler_40"] = _rel(euler[-1], exact).max()
    MEASURED["timoshenko_40"] = _rel(timo[-1], timo_exact).max()

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    cc = np.linspace(0, 85, 50)
    ax[0].plot(cc / c_i, la.J_WN * (1 + cc / c_i), "k-", lw=1, label="closed form w_n (1 + c_e / c_i)")
    ax[0].plot(c_e / c_i, ws, "o", color="C0", label="rotorjax stability_threshold")
    ax[0].set(xlabel="external / internal damping c_e / c_i", ylabel="onset speed (rad/s)",
              title=f"(a) Jeffcott rotor, internal viscous damping (max error {_rel(ws, closed).max():.1e})")
    ax[0].legend(fontsize=8)
    h = 1.0 / ns
    for j in range(4):
        ax[1].loglog(h, _rel(euler[:, j], exact[j]), "o-", color=f"C{j}", ms=4,
                     label=f"Euler-Bernoulli, mode {j + 1}" if j in (0, 3) else None)
        ax[1].loglog(h, _rel(timo[:, j], timo_exact[j]), "s--", color=f"C{j}", ms=4,
                     label=f"Timoshenko, mode {j + 1}" if j in (0, 3) else None)
    ax[1].loglog(h, 0.5 * (h / h[0]) ** 4 * _rel(euler[0, 3], exact[3]), "k:", lw=1, label="slope 4")
    ax[1].loglog(h, 1.5 * (h / h[0]) ** 2 * _rel(timo[0, 3], timo_exact[3]), "k-.", lw=1, label="slope 2")
    ax[1].set(xlabel="element length / span", ylabel="relative frequency error",
              title="(b) pinned-pinned shaft against the closed forms")
    ax[1].legend(fontsize=7)
    _save(fig, out, "validation_closed_forms.png")


@figure
def published(out):
    """Published tables: Friswell et al. (2010) Ex. 5.9.1 and 5.9.2 against rotorjax's modal."""
    import test_literature as lit

    steel = rj.examples.steel()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    worst = 0.0
    for i, (table, kyy, label) in enumerate(((lit.EX_591, 1e6, "(a) Ex. 5.9.1 (isotropic)"),
                                             (lit.EX_592, 0.8e6, "(b) Ex. 5.9.2 (anisotropic)"))):
        for key, printed in sorted(table.items()):
            speed = key * lit.RPM if table is lit.EX_591 else key
            wd = np.asarray(rj.modal(lit.friswell_rotor(steel, kyy), float(speed), 12).wd)[: len(printed)]
            ref = np.array([float(p) for p in printed])
            half_unit = np.array([lit.PRINTED_HALF_UNIT * 10.0 ** -len(p.split(".")[1]) for p in printed])
            worst = max(worst, float(np.max(np.abs(wd - ref) / half_unit)))
            unit = "rpm" if table is lit.EX_591 else "rad/s"
            ax[i].plot(ref, np.maximum(np.abs(wd - ref), 1e-13), "o", ms=5, label=f"{key:g} {unit}")
        ax[i].axhline(5e-4 if table is lit.EX_591 else 5e-9, color="k", ls="--", lw=1,
                      label="half a unit of the last printed digit")
        ax[i].set_yscale("log")
        ax[i].set(xlabel="printed natural frequency (rad/s)", ylabel="|rotorjax - printed| (rad/s)", title=label)
        ax[i].legend(fontsize=7)
    MEASURED["friswell_worst_half_units"] = worst
    _save(fig, out, "validation_published.png")


@figure
def paper(out):
    """The paper's Table 3 (45 critical speeds with the seal) against the shipped turbopump model."""
    import test_calibration as cal

    table = cal._paper()["table3"]
    ks = np.array([r["k"] for r in table])
    expected = np.array([[r["wc1"], r["wc2"], r["wc3"]] for r in table])
    speed, converged = cal._table3_speeds(jnp.asarray(ks), cal._numeric(rj.examples.GEOMETRY))
    speed = np.asarray(speed)
    err = _rel(speed, expected)
    MEASURED["table3_max"] = err.max()
    MEASURED["table3_mean"] = err.mean()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for j in range(3):
        ax[0].plot(ks, expected[:, j], "o", mfc="none", color=f"C{j}", label=f"paper, w_c{j + 1}")
        ax[0].plot(ks, speed[:, j], "-", color=f"C{j}", label=f"rotorjax, w_c{j + 1}")
        ax[1].plot(ks, 100 * (speed[:, j] / expected[:, j] - 1), "o-", color=f"C{j}", ms=4, label=f"w_c{j + 1}")
    ax[0].set(xlabel="turbine-end support stiffness k (N/m)", ylabel="critical speed (rad/s)",
              title="(a) Table 3 of Bai, Xu & Wang, with the seal")
    ax[0].legend(fontsize=7, ncol=2)
    ax[1].axhline(100 * cal.TABLE3_RTOL, color="k", ls="--", lw=1, label="tests' bound (0.1 %)")
    ax[1].axhline(-100 * cal.TABLE3_RTOL, color="k", ls="--", lw=1)
    ax[1].set(xlabel="turbine-end support stiffness k (N/m)", ylabel="rotorjax / paper - 1 (%)",
              title=f"(b) relative error (max {100 * err.max():.3f} %, mean {100 * err.mean():.3f} %)")
    ax[1].legend(fontsize=8)
    _save(fig, out, "validation_paper.png")


@figure
def gradients(out):
    """Exact gradients against central differences: every parameter of rotor_example's first critical speed."""
    import test_sensitivities as ts

    rotor = rj.examples.rotor_example()
    quantity = lambda r: rj.critical_speeds(r, 1).speed[0]
    s = rj.sensitivities(quantity, rotor, "wc1")
    fd = []
    for name, p in zip(s.names, np.asarray(s.parameter)):
        h = ts.REL_STEP * abs(float(p)) if p else ts.REL_STEP
        d = [(float(quantity(ts._perturb(rotor, name, +k * h))) - float(quantity(ts._perturb(rotor, name, -k * h))))
             / (2 * k * h) for k in (1.0, 0.5)]
        fd.append((4 * d[1] - d[0]) / 3)  # Richardson: O(h^4)
    fd = np.asarray(fd)
    raw = np.asarray(s.raw)
    scale = np.abs(np.asarray(s.parameter)) / s.value
    big = np.abs(raw * scale) >= ts.SMALL * np.max(np.abs(raw * scale))
    err = np.abs(raw - fd) / np.maximum(np.abs(fd), 1e-300)
    MEASURED["gradient_max"] = err[big].max()
    MEASURED["gradient_count"] = int(big.sum())
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    order = np.argsort(-np.abs(np.asarray(s.normalised)))[: int(big.sum())]
    ax[0].barh(np.arange(len(order)), np.asarray(s.normalised)[order], color="C0", label="exact (jax.grad)")
    ax[0].plot((fd * scale)[order], np.arange(len(order)), "k|", ms=12, mew=2, label="central differences")
    ax[0].set_yticks(np.arange(len(order)), [s.names[i] for i in order], fontsize=6)
    ax[0].invert_yaxis()
    ax[0].set(xlabel="d ln wc1 / d ln p", title="(a) rotor_example: sensitivities of the first critical speed")
    ax[0].legend(fontsize=8)
    ax[1].semilogy(np.arange(len(order)), np.maximum(err[order], 1e-16), "o", ms=4)
    ax[1].axhline(ts.RTOL, color="k", ls="--", lw=1, label="tests' bound (1e-5)")
    ax[1].set(xlabel="parameter (rank)", ylabel="|exact / central difference - 1|",
              title=f"(b) relative difference (max {err[big].max():.1e})")
    ax[1].legend(fontsize=8)
    _save(fig, out, "validation_gradients.png")


def _floor(x, lo=1e-17):
    """Errors for a log axis: an exact zero drawn at `lo` (the axis' floor, said in each caption)."""
    return np.maximum(np.asarray(x, float), lo)


def _strip(ax, checks, title):
    """Each check's largest observed error (dot) against its test's bound (bar), one column each."""
    for i, (label, err, bound) in enumerate(checks):
        ax.semilogy([i], [max(float(err), 1e-17)], "o", color="C0", ms=7,
                    label="observed (largest)" if i == 0 else None)
        if bound is not None:  # None: shown for comparison, not a bound any test asserts
            ax.plot([i - 0.3, i + 0.3], [bound, bound], "k-", lw=2, label="tests' bound" if i == 0 else None)
    values = [max(float(c[1]), 1e-17) for c in checks] + [c[2] for c in checks if c[2] is not None]
    ax.set_xticks(range(len(checks)), [c[0] for c in checks], fontsize=7)
    ax.set_xlim(-0.6, len(checks) - 0.4)
    ax.set_ylim(min(values) / 30, max(values) * 3e3)  # room for the legend above the bars
    ax.set(ylabel="relative difference", title=title)
    ax.legend(fontsize=7, loc="upper center", ncol=2)


@figure
def second_linear(out):
    """Second methods, linear analyses: Campbell against `modal`, the unbalance response against a
    direct complex solve, the reduced model against the full one, and batched analyses against loops."""
    import equinox as eqx
    import test_linear_analyses as la
    import test_reduction as tr
    import test_sweep as tsw
    import test_sweep_throughput as st
    from random_rotors import random_rotor

    # (a), (c): rj.campbell against rj.modal at each speed (test_campbell_matches_modal)
    rotor = rj.examples.rotor_example()
    speeds = np.linspace(0.0, 1000.0, 21)
    camp = rj.campbell(rotor, speeds, 12)
    single = [rj.modal(rotor, float(s), 12) for s in speeds]
    wd = np.stack([np.asarray(m.wd) for m in single])
    ld = np.stack([np.asarray(m.log_dec) for m in single])
    camp_err = np.maximum(np.max(np.abs(np.asarray(camp.wd) - wd) / np.abs(wd), axis=1),
                          np.max(np.abs(np.asarray(camp.log_dec) - ld) / (1 + np.abs(ld)), axis=1))
    MEASURED["campbell_vs_modal"] = camp_err.max()

    # (b), (c): rj.unbalance_response against numpy's solve of the dynamic stiffness, the test's rotor
    import test_linear_analyses as tla
    cross = tla.cross_coupled_rotor(rj.examples.steel())
    node, me, phase = 4, 2e-4, 0.7
    w_all = np.linspace(10.0, 1000.0, 199)
    ours = np.asarray(rj.unbalance_response(cross, w_all, node, me, phase).response)
    pick = np.arange(0, w_all.size, 18)
    direct = np.asarray([tla.direct_unbalance_response(cross, w, node, me, phase) for w in w_all[pick]])
    unb_err = np.max(np.abs(ours[pick] - direct), axis=1) / np.max(np.abs(direct), axis=1)
    MEASURED["unbalance_vs_direct"] = unb_err.max()

    # (d), (e): the reduced model against the full one (test_reduction.py's rotors and basis)
    small = random_rotor(3, eta_v=1e-4)
    w_red = np.linspace(50.0, 2000.0, 40)
    unb = [rj.Unbalance(4, 1e-4, 0.3)]
    full = rj.unbalance_response(small, w_red, unbalance=unb, reduction=None)
    red = rj.unbalance_response(small, w_red, unbalance=unb, reduction=tr.SMALL)
    peak = np.max(np.abs(np.asarray(full.response)))
    red_err = np.max(np.abs(np.asarray(red.response) - np.asarray(full.response)), axis=1) / peak
    MEASURED["reduced_response"] = red_err.max()

    # (f): another threshold method and the sweep against the reference method and single calls (the
    # tests' own calls: the suite's compilation cache serves them)
    newton_err = 0.0
    for c_e in (20.0, 60.0):
        jeff = st.steel_jeffcott(c_e)
        ref = rj.stability_threshold(jeff, st.SPEED_RANGE, method=rj.GridBisection(n_grid=32))
        res = st.batch_threshold(jeff, st.SPEED_RANGE)
        newton_err = max(newton_err, abs(float(res.speed) / float(ref.speed) - 1))
    base = rj.examples.rotor_example()

    def fn(d):  # test_modal_sweep_equals_single_calls' function of one design
        r = eqx.tree_at(lambda r: r.bearing_elements[0].coefficients, base, replace_fn=lambda c: c * d["scale"])
        return rj.modal(r, d["speed"], num_modes=4)

    designs = {"scale": np.array([0.5, 1.0, 2.0, 4.0, 8.0]), "speed": np.linspace(0.0, 400.0, 5)}
    swept = rj.sweep(fn, designs, chunk_size=3, progress=False)
    sweep_err = 0.0
    for i in range(len(designs["scale"])):
        one = np.asarray(fn({k: v[i] for k, v in designs.items()}).evalues)
        sweep_err = max(sweep_err, float(np.max(np.abs(np.asarray(swept.values.evalues[i]) - one) / np.abs(one))))
    MEASURED["batch_newton"] = newton_err
    MEASURED["sweep_modal"] = sweep_err

    fig, ax = plt.subplots(2, 3, figsize=(15, 8.6))
    ax = ax.ravel()
    for j in range(8):
        ax[0].plot(speeds, np.asarray(camp.wd)[:, j], "-", color="C0", lw=1.2, label="rj.campbell" if j == 0 else None)
        ax[0].plot(speeds, wd[:, j], "o", mfc="none", color="C3", ms=4,
                   label="rj.modal, each speed" if j == 0 else None)
    ax[0].plot(speeds, speeds, "k--", lw=0.8, label="1x")
    ax[0].set(xlabel="rotor speed (rad/s)", ylabel="damped natural frequency (rad/s)",
              title="(a) Campbell diagram, rotor_example", ylim=(0, 1.05 * wd[:, 7].max()))
    ax[0].legend(fontsize=8)
    for k, (dof, name) in enumerate(((4 * node, "x"), (4 * node + 1, "y"))):
        ax[1].semilogy(w_all, np.abs(ours[:, dof]), "-", color=f"C{k}", lw=1.2, label=f"rj.unbalance_response, {name}")
        ax[1].semilogy(w_all[pick], np.abs(direct[:, dof]), "o", mfc="none", color=f"C{k + 2}", ms=4,
                       label=f"numpy solve of Z(w) Q = F, {name}")
    ax[1].set(xlabel="rotor speed (rad/s)", ylabel=f"|Q| at node {node} (m)",
              title="(b) unbalance response, cross-coupled bearings")
    ax[1].legend(fontsize=7)
    ax[2].semilogy(speeds, _floor(camp_err), "o-", ms=4, lw=0.8, label="(a) Campbell vs modal (wd, log dec)")
    ax[2].semilogy(w_all[pick], _floor(unb_err), "s-", ms=4, lw=0.8, label="(b) response vs direct solve")
    ax[2].axhline(la.BATCH_RTOL, color="k", ls="--", lw=1, label="tests' bound (1e-10)")
    ax[2].set(xlabel="rotor speed (rad/s)", ylabel="relative difference",
              title=f"(c) differences of (a), (b) (max {max(camp_err.max(), unb_err.max()):.1e})", ylim=(5e-18, 1e-8))
    ax[2].legend(fontsize=7)
    dof = 4 * 4
    ax[3].semilogy(w_red, np.abs(np.asarray(full.response)[:, dof]), "-", color="C0", lw=1.2, label="full model")
    ax[3].semilogy(w_red, np.abs(np.asarray(red.response)[:, dof]), "o", mfc="none", color="C3", ms=4,
                   label=f"reduced, {tr.SMALL.num_vectors} modes + attachment vectors")
    ax[3].set(xlabel="rotor speed (rad/s)", ylabel="|Q_x| at node 4 (m)",
              title=f"(d) reduced vs full unbalance response ({small.ndof} DOF)")
    ax[3].legend(fontsize=7)
    ax[4].semilogy(w_red, _floor(red_err), "o-", ms=3, lw=0.8, label="(d) |reduced - full| / peak")
    ax[4].semilogy(w_red, _floor(np.asarray(red.error)), ":", color="C0", lw=1, label="(d) its reported error estimate")
    ax[4].axhline(tr.REDUCED_RTOL, color="k", ls="--", lw=1, label="tests' bound (1e-6)")
    ax[4].set(xlabel="rotor speed (rad/s)", ylabel="|reduced - full| (relative)",
              title=f"(e) reduced vs full across speed (max {red_err.max():.1e})")
    ax[4].legend(fontsize=7)
    _strip(ax[5], [("BatchNewton vs\nGridBisection", newton_err, st.AGREE_RTOL),
                   ("rj.sweep(modal)\nvs single calls", sweep_err, tsw.MODAL_RTOL)],
           "(f) BatchNewton's threshold; rj.sweep")
    _save(fig, out, "validation_second_linear.png")


@figure
def second_nonlinear(out):
    """Second methods, nonlinear analyses: PDIM against the monolithic Newmark–Newton solve, a time
    response against `unbalance_response`, Floquet multipliers against the eigenvalues, harmonic
    balance against shooting."""
    import nonlinear_models as nm
    import test_harmonic_balance as thb
    import test_integrate as ti
    import test_periodic as tp
    import test_seal_time_domain as tsd

    # (a), (b): PDIM against the monolithic solve, rotor_example with a Muszynska seal (the test's run)
    seal_rotor = ti._rotor([ti._seal()])
    args = (seal_rotor, ti.SPEED, 0.2, 1e-4, [rj.Unbalance(ti.SEAL_NODE, 2e-3)])
    pdim = rj.time_response(*args, save_every=20, solver=rj.PDIM(**ti.NEWTON))
    mono = rj.time_response(*args, save_every=20, solver=rj.MonolithicNewmark(**ti.NEWTON))
    qp, qm = np.asarray(pdim.q), np.asarray(mono.q)
    dq = np.max(np.abs(qp - qm), axis=1) / np.max(np.abs(qm))
    dv = np.max(np.abs(np.asarray(pdim.qdot) - np.asarray(mono.qdot)), axis=1) / np.max(np.abs(np.asarray(mono.qdot)))
    MEASURED["pdim_vs_monolithic"] = max(dq.max(), dv.max())

    # (c): a linear time response started on the orbit against unbalance_response (the test's rotor)
    mat = rj.examples.steel()
    lin = rj.Rotor([rj.ShaftElement(0.25, 0.0, 0.05, mat) for _ in range(4)], [rj.DiskElement(2, 20.0, 0.1, 0.2)],
                   [rj.BearingElement(0, kxx=1e6, cxx=2000.0), rj.BearingElement(4, kxx=1e6, cxx=2000.0)])
    speed, unb = 150.0, [rj.Unbalance(2, 1e-3, 0.3)]
    Q = np.asarray(rj.unbalance_response(lin, [speed], unbalance=unb).response[0])
    dt = 2 * np.pi / speed / 400
    resp = rj.time_response(lin, speed, 4000 * dt, dt, unb, (np.real(Q), np.real(1j * speed * Q)), save_every=10)
    t = np.asarray(resp.t)
    steady = np.real(Q[None, :] * np.exp(1j * speed * t)[:, None])
    steady_err = np.max(np.abs(np.asarray(resp.q) - steady), axis=1) / np.max(np.abs(steady))
    MEASURED["steady_state"] = steady_err.max()

    # (d), (e), (f): Floquet multipliers of a linear rotor (test_periodic.py's)
    jr, w = tp.jeffcott_like(), 500.0
    T = 2 * np.pi / w
    lam = np.asarray(rj.modal(jr, w, 2, hysteretic="none").evalues)  # the first pair
    steps = (64, 256)
    orbits = {n: rj.periodic_response(jr, w, tp.UNBALANCE, settings=rj.ShootingSettings(steps_per_period=n))
              for n in steps}
    target = np.exp(lam * T)
    to_exp = {n: max(np.min(np.abs(np.asarray(orbits[n].multipliers) - z)) / abs(z) for z in target) for n in steps}
    big, M, C, K = tp.newmark_period_matrix(jr, w, tp.STEPS)
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    mu_map = np.linalg.eigvals(big[: 2 * n] @ np.vstack([np.eye(2 * n), np.hstack([-Minv @ K, -Minv @ C])]))
    mu64 = np.asarray(orbits[tp.STEPS].multipliers)
    map_err = np.max(np.abs(np.sort_complex(mu64) - np.sort_complex(mu_map)))
    MEASURED["floquet_vs_exp"] = to_exp[256]
    MEASURED["floquet_vs_map"] = map_err
    onset = rj.stability_threshold(jr, (50.0, 5000.0), hysteretic="none")
    w_scan = np.linspace(550.0, 950.0, 9)
    mu_max = [float(np.max(np.abs(np.asarray(rj.periodic_response(jr, float(s), tp.UNBALANCE,
                                                                   settings=tp.SETTINGS).multipliers))))
              for s in w_scan]
    eig_max = [float(np.exp(2 * np.pi / s * np.max(np.real(np.asarray(rj.modal(jr, float(s), 2, hysteretic="none")
                                                                     .evalues))))) for s in w_scan]

    # (g), (h): harmonic balance against Richardson-extrapolated shooting (test_harmonic_balance.py's aniso)
    rotor = thb.make_rotor(k3x=thb.K3X)
    sa, disk = thb.SPEED_ANISO, thb.DISK
    r_iso = nm.radii(sa, rotor=thb.make_rotor())[-1]
    hb3 = rj.harmonic_balance(rotor, sa, thb.UNB, harmonics=3, steps_per_period=thb.STEPS,
                              x0=thb.closed_form_start(rotor, sa, r_iso, 3))
    start9 = rj.HarmonicBalanceProblem(rotor, thb.UNB, 9).pack(
        jnp.zeros((10, 2), complex).at[:4].set(hb3.coefficients[:, 4 * disk:4 * disk + 2]))
    hb9 = rj.harmonic_balance(rotor, sa, thb.UNB, harmonics=9, steps_per_period=thb.STEPS, x0=start9, stability=False)
    shots = {k: rj.periodic_response(rotor, sa, thb.UNB, x0=hb9.x0, settings=rj.ShootingSettings(steps_per_period=k))
             for k in (thb.STEPS, 2 * thb.STEPS)}
    s1, s2 = (np.asarray(shots[k].x0) for k in (thb.STEPS, 2 * thb.STEPS))
    richardson = (4 * s2 - s1) / 3
    e3, e9 = (thb.relative(x, richardson) for x in (hb3.x0, hb9.x0))
    d = thb.relative(shots[thb.STEPS].x0, hb3.x0)
    gap = max(np.min(np.abs(np.asarray(shots[thb.STEPS].multipliers) - m)) for m in np.asarray(hb3.multipliers))
    MEASURED["hb_vs_shooting"] = e9
    # (i): harmonic balance on every branch of the Duffing-Jeffcott closed form (the test's H = 1 runs)
    duff = thb.make_rotor()
    w3 = thb.SPEED_THREE
    r3 = nm.radii(w3, rotor=duff)
    hb1 = [rj.harmonic_balance(duff, w3, thb.UNB, harmonics=1, steps_per_period=thb.STEPS, stability=False,
                               x0=thb.closed_form_start(duff, w3, r, 1, factor=1.01)) for r in r3]
    hb1_r = np.array([float(h.amplitude(disk)) for h in hb1])
    MEASURED["hb_closed_form"] = np.max(np.abs(hb1_r / r3 - 1))
    w_curve = np.linspace(300.0, 520.0, 221)
    branches = [(w_, r_) for w_ in w_curve for r_ in nm.radii(w_, rotor=duff)]
    MEASURED["hb_multipliers"] = gap / (4 * np.pi * d)

    fig, ax = plt.subplots(3, 3, figsize=(15, 12.6))
    ax = ax.ravel()
    c = float(ti._seal().clearance)
    sx, sy = 4 * ti.SEAL_NODE, 4 * ti.SEAL_NODE + 1
    tt = np.asarray(pdim.t)
    for k, (dof, name) in enumerate(((sx, "x"), (sy, "y"))):
        ax[0].plot(tt, qm[:, dof] / c, "-", color=f"C{k}", lw=3, alpha=0.4, label=f"monolithic Newmark-Newton, {name}")
        ax[0].plot(tt, qp[:, dof] / c, "--", color=f"C{k + 2}", lw=1, label=f"PDIM, {name}")
    ax[0].set(xlabel="time (s)", ylabel="seal node / clearance", ylim=(-0.6, 0.75),
              title=f"(a) rotor_example + seal from rest, {ti.SPEED:.0f} rad/s")
    ax[0].legend(fontsize=7, ncol=2, loc="upper left")
    ax[1].semilogy(tt, _floor(dq), "-", lw=1, label="q")
    ax[1].semilogy(tt, _floor(dv), "-", lw=1, label="q'")
    ax[1].axhline(ti.PDIM_VS_MONOLITHIC_RTOL, color="k", ls="--", lw=1, label="tests' bound (1e-9)")
    ax[1].set(xlabel="time (s)", ylabel="|PDIM - monolithic| / max |monolithic|",
              title=f"(b) difference of (a) over time (max {MEASURED['pdim_vs_monolithic']:.1e})", ylim=(1e-17, 1e-7))
    ax[1].legend(fontsize=7)
    ax[2].plot(t, 1e3 * np.asarray(resp.q)[:, 8], "-", color="C0", lw=2.5, alpha=0.5, label="time_response, x")
    ax[2].plot(t, 1e3 * steady[:, 8], "--", color="C3", lw=0.9, label="Re(Q e^{i w t}), unbalance_response")
    ax[2].set(xlabel="time (s)", ylabel="disk x (mm)", xlim=(t[-1] - 4 * np.pi / speed, t[-1]),
              ylim=(-1.6e3 * np.abs(steady[:, 8]).max(), 1.15e3 * np.abs(steady[:, 8]).max()),
              title=f"(c) steady state, last revolutions (max difference {steady_err.max():.1e})")
    ax2 = ax[2].twinx()
    ax2.semilogy(t, _floor(steady_err), ":", color="0.4", lw=0.8)
    ax2.axhline(tsd.STEADY_RTOL, color="k", ls="--", lw=1)
    ax2.set_ylabel("difference / max (dotted; bound dashed)", fontsize=8)
    ax2.set_ylim(1e-9, 1e-3)
    ax[2].legend(fontsize=7, loc="lower left")
    circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
    ax[3].plot(circle.real, circle.imag, "k-", lw=0.6)
    ax[3].plot(mu_map.real, mu_map.imag, "o", mfc="none", color="C2", ms=8,
               label="NumPy one-period Newmark map, 64 steps")
    ax[3].plot(mu64.real, mu64.imag, ".", color="C0", ms=5, label="rj.periodic_response, 64 steps")
    mu256 = np.asarray(orbits[256].multipliers)
    ax[3].plot(mu256.real, mu256.imag, "+", color="C1", ms=6, label="rj.periodic_response, 256 steps")
    ax[3].plot(target.real, target.imag, "kx", ms=9, mew=1.5, label="exp(lambda T), rj.modal (first pair)")
    ax[3].set_aspect("equal")
    ax[3].set(xlabel="Re mu", ylabel="Im mu", title=f"(d) Floquet multipliers, linear rotor, {w:.0f} rad/s")
    ax[3].legend(fontsize=6, loc="center")
    ns = np.array(steps, float)
    ax[4].loglog(ns, [to_exp[k] for k in steps], "o-", label="first pair vs exp(lambda T)")
    ax[4].loglog(ns, to_exp[64] * (ns / 64) ** -2, "k:", lw=1, label="slope -2 (Newmark)")
    ax[4].axhline(tp.CONTINUUM_RTOL, color="C0", ls="--", lw=1, label="tests' bound, 256 steps (2e-3)")
    ax[4].loglog([64], [max(map_err, 1e-17)], "s", color="C2", label="all vs the NumPy map, 64 steps (abs)")
    ax[4].axhline(tp.DISCRETE_MAP_ATOL, color="C2", ls="--", lw=1, label="tests' bound (1e-8 abs)")
    ax[4].set(xlabel="Newmark steps per period", ylabel="multiplier difference",
              title=f"(e) multipliers' differences (256 steps: {to_exp[256]:.1e})")
    ax[4].legend(fontsize=7)
    ax[5].plot(w_scan, mu_max, "o-", label="max |mu|, shooting (64 steps)")
    ax[5].plot(w_scan, eig_max, "x--", ms=8, label="exp(T max Re lambda), rj.modal")
    ax[5].axhline(1.0, color="k", lw=0.6)
    ax[5].axvline(float(onset.speed), color="C3", ls=":", label=f"stability_threshold {float(onset.speed):.1f} rad/s")
    ax[5].set(xlabel="rotor speed (rad/s)", ylabel="largest multiplier modulus",
              title="(f) Floquet onset = linear threshold")
    ax[5].legend(fontsize=7)
    tau = np.linspace(0.0, 2 * np.pi, 400)
    for H, hb, style in ((9, hb9, "-"), (3, hb3, "--")):
        Qd = np.asarray(hb.coefficients)[:, 4 * disk:4 * disk + 2]
        orbit_xy = np.real(np.exp(1j * np.outer(tau, np.arange(H + 1))) @ Qd)
        ax[6].plot(1e6 * orbit_xy[:, 0], 1e6 * orbit_xy[:, 1], style, lw=1.2, label=f"harmonic balance, H = {H}")
    ax[6].plot(1e6 * richardson[4 * disk], 1e6 * richardson[4 * disk + 1], "kx", ms=10, mew=1.5,
               label="shooting (Richardson 256/512), t = 0")
    ax[6].plot(1e6 * r_iso * np.cos(tau), 1e6 * r_iso * np.sin(tau), ":", color="0.5", lw=0.8,
               label="isotropic rotor's circle (closed form)")
    ax[6].set_aspect("equal", "datalim")
    ax[6].set(xlabel="disk x (um)", ylabel="disk y (um)", title=f"(g) elliptic orbit, cubic x-spring, {sa:.0f} rad/s")
    ax[6].legend(fontsize=7, loc="lower left")
    _strip(ax[7], [("HB H = 9 vs\nshooting", e9, thb.ORBIT_RTOL),
                   ("HB H = 3 vs\nshooting\n(truncation, unbounded)", e3, None),
                   ("HB multipliers\nvs shooting's", gap, 4 * np.pi * d)],
           "(h) orbit start (q, q') and multipliers vs shooting")
    wb, rb = np.array(branches).T
    ax[8].plot(wb, 1e6 * rb, ".", color="0.4", ms=2, label="closed form u |z_f + k3 u|^2 = |F|^2, NumPy roots")
    ax[8].plot([w3] * 3, 1e6 * hb1_r, "o", mfc="none", color="C3", ms=9, mew=1.5,
               label=f"harmonic balance (H = 1), the three roots at {w3:.0f} rad/s")
    ax[8].set(xlabel="rotor speed (rad/s)", ylabel="whirl radius at the disk (um)",
              title=f"(i) Duffing-Jeffcott branches (max error {MEASURED['hb_closed_form']:.1e})")
    ax[8].legend(fontsize=7, loc="upper left")
    _save(fig, out, "validation_second_nonlinear.png")


@figure
def journal_static_hopf(out):
    """Closed forms, continued: the short journal bearing's coefficients (Friswell's closed forms and
    ROSS's CylindricalBearing), the journal-centre locus (the Ocvirk equilibrium, `rj.static`), beams
    sagging under their weight, and the Hopf cycle of a Jeffcott rotor on cubic supports."""
    import test_hopf as th
    import test_journal_bearing as tjb
    import test_static as tst
    from scipy.optimize import root as scipy_root

    # (a)-(c): the journal bearing's 8 coefficients against Friswell's closed forms and ROSS
    ross = json.loads((ROOT / "docs" / "data" / "ross_cylindrical.json").read_text())
    w_ross = np.asarray(ross["speeds"])
    w_line = np.geomspace(w_ross.min(), w_ross.max(), 36)
    allw = np.concatenate([w_line, w_ross])
    load = jnp.array([0.0, -tjb.W])
    eq, K, C = jax.jit(jax.vmap(lambda s: rj.JournalBearing(0, **tjb.GEOM, load=load).linearise(s)))(jnp.asarray(allw))
    K, C, e_ours = np.asarray(K), np.asarray(C), np.asarray(eq.eccentricity)
    c, W = tjb.GEOM["c"], tjb.W
    e_cf = np.array([tjb._eccentricity(tjb._ocvirk(s)) for s in allw])
    cf = [tjb._friswell(e, W, c, s) for e, s in zip(e_cf, allw)]
    phi_cf = np.arctan(np.pi * np.sqrt(1 - e_cf**2) / (4 * e_cf))
    cf_err = np.array([max(tjb._rel(K[i], Kr), tjb._rel(C[i], Cr)) for i, (Kr, Cr) in enumerate(cf)])
    eq_err = np.maximum(np.abs(e_ours / e_cf - 1), np.abs(np.asarray(eq.attitude_angle) / phi_cf - 1))
    nl = w_line.size
    ross_err = np.array([max(tjb._rel(K[nl + i], ross["K"][i]), tjb._rel(C[nl + i], ross["C"][i]),
                             tjb._rel(e_ours[nl + i], ross["eccentricity"][i]),
                             tjb._rel(np.asarray(eq.sommerfeld)[nl + i], ross["sommerfeld"][i]),
                             tjb._rel(np.asarray(eq.modified_sommerfeld)[nl + i], ross["modified_sommerfeld"][i]))
                         for i in range(w_ross.size)])
    MEASURED["journal_closed_form"] = cf_err.max()
    MEASURED["journal_equilibrium"] = eq_err.max()
    MEASURED["journal_ross"] = ross_err.max()

    # (d): the journal-centre locus: rj.static's journals against the Ocvirk closed form and SciPy
    sym, w_sym = tst._journal_rotor(), 300.0
    sym_res = rj.static(sym, w_sym)
    half = float(sym.m) * tst.G / 2
    e_sym = tjb._eccentricity(tst.JB["mu"] * w_sym * tst.JB["D"] * tst.JB["L"] ** 3 / (8 * tst.C0**2 * half))
    sym_err = max(abs(float(j.eccentricity) / e_sym - 1) for j in sym_res.journals)
    nodes, w3 = (0, tst.N_EL // 2, tst.N_EL), 250.0
    three = tst._journal_rotor(nodes=nodes)
    res3 = rj.static(three, w3)
    sm = rj.assemble(three, w3, include_seals=False)
    Ks = np.asarray(sm.stiffness(-1.0))
    g = np.zeros(three.ndof)
    g[1::4] = -tst.G
    F = np.asarray(sm.M) @ g

    def residual(q):  # test_three_journal_bearings_agree_with_an_independent_root_find's equations
        f = np.zeros_like(q)
        for n in nodes:
            f[4 * n:4 * n + 2] += tst._short_static_force(q[4 * n:4 * n + 2], w3, tst.C0)
        return (Ks @ q - f - F) / np.abs(F).max()

    sol = scipy_root(residual, np.asarray(res3.displacement) * 0.9, method="hybr", tol=1e-14).x
    journal = np.concatenate([[4 * n, 4 * n + 1] for n in nodes])
    static_err = np.max(np.abs(np.asarray(res3.displacement)[journal] - sol[journal])) / tst.C0
    MEASURED["static_ocvirk"] = sym_err
    MEASURED["static_scipy"] = static_err

    # (e): sag of a simply supported shaft with a central disk, and of a shaft over three supports
    k_s, m_d = 1e9, 30.0
    ss = rj.Rotor(tst._beam(), [rj.DiskElement(tst.N_EL // 2, m=m_d, Id=0.0, Ip=0.0)],
                  tst._rigid_supports((0, tst.N_EL), k_s))
    y_ss = np.asarray(rj.static(ss, 100.0).displacement)[1::4]
    cont = rj.Rotor(tst._beam(2 * tst.N_EL, 2 * tst.SPAN), (), tst._rigid_supports((0, tst.N_EL, 2 * tst.N_EL)))
    cont_res = rj.static(cont, 50.0)
    y_cont = np.asarray(cont_res.displacement)[1::4]
    reactions = -np.asarray(cont_res.support_loads)[:, 1] / (tst.W_LINE * tst.SPAN)
    L, EI, wl, P = tst.SPAN, tst.EI, tst.W_LINE, m_d * tst.G

    def simply(x):  # Roark Table 8.1: uniform load plus a central point load, plus the supports' give
        xs = np.minimum(x, L - x)
        return -(wl * x * (L**3 - 2 * L * x**2 + x**3) / (24 * EI) + P * xs * (3 * L**2 - 4 * xs**2) / (48 * EI)
                 + (wl * L + P) / (2 * k_s))

    def continuous(x):  # two equal spans, uniform load: y = w x (L^3 - 3 L x^2 + 2 x^3) / (48 EI) on each
        xs = np.where(x <= L, x, 2 * L - x)
        return -wl * xs * (L**3 - 3 * L * xs**2 + 2 * xs**3) / (48 * EI)

    x_ss = np.linspace(0, L, tst.N_EL + 1)
    x_cont = np.linspace(0, 2 * L, 2 * tst.N_EL + 1)
    sag_err = np.max(np.abs(y_ss - simply(x_ss))) / np.max(np.abs(simply(x_ss)))
    # the closed form leaves out the supports' 1e13 N/m give: ~1e-6 of the sag (the test's bound, on the reactions)
    cont_err = np.max(np.abs(y_cont - continuous(x_cont))) / np.max(np.abs(continuous(x_cont)))
    reaction_err = np.max(np.abs(reactions / np.array([3 / 8, 10 / 8, 3 / 8]) - 1))
    MEASURED["static_sag"] = sag_err
    MEASURED["continuous_sag"] = cont_err
    MEASURED["three_moment"] = reaction_err

    # (f): the Hopf cycle of test_hopf.py's Jeffcott rotor, hardening and softening supports
    hopf = {k3: rj.hopf(th._jeffcott(k3), (10.0, 500.0), gravity=0.0) for k3 in (1e11, -1e11)}
    m = float(th._jeffcott(1e11).m)
    w_star = np.sqrt(2 * th.K / m) * (1 + th.CE / th.CI)
    hopf_err = max(max(abs(float(h.speed) / w_star - 1),
                       float(np.max(np.abs(np.asarray(h.radius) / np.sqrt(2 * th.K / (w_star * abs(k3))) - 1))))
                   for k3, h in hopf.items())
    MEASURED["hopf"] = hopf_err

    fig, ax = plt.subplots(2, 3, figsize=(15, 8.8))
    ax = ax.ravel()
    names = ("xx", "xy", "yx", "yy")
    order = np.argsort(e_ours[:nl])
    for a, (ours_m, sym_) in enumerate(((K, "k"), (C, "c"))):
        scale = np.full(allw.size, c / W) if a == 0 else c * allw / W  # k c / W and c c w / W
        ref_m = np.asarray(ross["K" if a == 0 else "C"])
        for j, (r, s) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
            ours = ours_m[:, r, s] * scale
            closed = np.array([cf[i][a][r, s] for i in range(allw.size)]) * scale
            ax[a].plot(e_ours[:nl][order], ours[:nl][order], "-", color=f"C{j}", lw=1.2,
                       label=f"{sym_}_{names[j]}: rotorjax")
            ax[a].plot(e_cf[:nl:3], closed[:nl:3], "o", mfc="none", color=f"C{j}", ms=5,
                       label="Friswell's closed form" if j == 0 else None)
            ax[a].plot(e_ours[nl:], ref_m[:, r, s] * scale[nl:], "k+", ms=7,
                       label="ROSS 2.3 CylindricalBearing" if j == 0 else None)
        ax[a].set_yscale("symlog", linthresh=1.0)
        ax[a].set(xlabel="eccentricity ratio e", xlim=(0, 1),
                  ylabel="k_ij c / W" if a == 0 else "c_ij c w / W",
                  title=("(a) stiffness" if a == 0 else "(b) damping") + " of the short journal bearing")
        ax[a].legend(fontsize=6.5, ncol=2, loc="center left")
    ax[2].semilogy(e_ours[:nl], _floor(cf_err[:nl]), "o", ms=4, label="coefficients vs closed form")
    ax[2].semilogy(e_ours[:nl], _floor(eq_err[:nl]), "^", ms=4, label="e and attitude angle vs closed form")
    ax[2].semilogy(e_ours[nl:], _floor(ross_err), "k+", ms=8, label="coefficients, e, S vs ROSS")
    ax[2].axhline(tjb.ROSS_RTOL, color="k", ls="--", lw=1, label="bound vs ROSS (1e-6)")
    ax[2].axhline(tjb.COEFF_RTOL, color="C0", ls="--", lw=1, label="bound, coefficients (1e-8)")
    ax[2].axhline(tjb.CLOSED_FORM_RTOL, color="C1", ls="--", lw=1, label="bound, e and angle (1e-10)")
    ax[2].set(xlabel="eccentricity ratio e", ylabel="relative difference", ylim=(1e-17, 1e-4),
              title=f"(c) differences of (a), (b) (max {max(cf_err.max(), eq_err.max(), ross_err.max()):.1e})")
    ax[2].legend(fontsize=6.5)
    ee = np.linspace(1e-3, 0.999, 300)
    ph = np.arctan(np.pi * np.sqrt(1 - ee**2) / (4 * ee))
    ax[3].plot(ee * np.sin(ph), -ee * np.cos(ph), "k-", lw=1, label="Ocvirk closed form (load along -y)")
    ax[3].plot(np.cos(np.linspace(0, 2 * np.pi, 200)), np.sin(np.linspace(0, 2 * np.pi, 200)), "-", color="0.7", lw=0.8)
    pos = np.asarray(eq.position)[:nl] / c
    ax[3].plot(pos[::2, 0], pos[::2, 1], ".", color="C0", ms=6, label="JournalBearing equilibria (a)")
    for k, j in enumerate(sym_res.journals):
        p = np.asarray(j.position) / tst.C0
        ax[3].plot(*p, "*", color="C1", ms=13, label="rj.static, symmetric rotor, 2 journals" if k == 0 else None)
    for k, n in enumerate(nodes):
        p = np.asarray(res3.displacement)[4 * n:4 * n + 2] / tst.C0
        ax[3].plot(*p, "s", mfc="none", color="C2", ms=9, label="rj.static, 3 journals" if k == 0 else None)
        ax[3].plot(*(sol[4 * n:4 * n + 2] / tst.C0), "x", color="C3", ms=8,
                   label="SciPy root, 3 journals" if k == 0 else None)
    ax[3].set_aspect("equal")
    ax[3].set(xlabel="x / c", ylabel="y / c", xlim=(-0.1, 1.05), ylim=(-1.05, 0.1),
              title="(d) journal-centre locus")
    ax[3].legend(fontsize=6.5, loc="upper right")
    xf = np.linspace(0, 2 * L, 200)
    ax[4].plot(xf[xf <= L], 1e6 * simply(xf[xf <= L]), "-", color="C0", lw=1, label="Roark: uniform + central load")
    ax[4].plot(x_ss, 1e6 * y_ss, "o", mfc="none", color="C0", ms=5, label="rj.static, simply supported, disk")
    ax[4].plot(xf, 1e6 * continuous(xf), "-", color="C3", lw=1, label="two equal spans (three-moment)")
    ax[4].plot(x_cont, 1e6 * y_cont, "s", mfc="none", color="C3", ms=4,
               label="rj.static, three supports: reactions " + ", ".join(f"{r:.4f}" for r in reactions) + " wL")
    ax[4].set(xlabel="axial position (m)", ylabel="static deflection y (um)",
              title="(e) static sag under gravity")
    ax[4].legend(fontsize=6.5, loc="lower right")
    for k, (k3, h) in enumerate(hopf.items()):
        r = np.linspace(0, 1.6e-4, 100)
        w_exact = np.sqrt(2 * (th.K + k3 * r**2) / m) * (1 + th.CE / th.CI)
        ax[5].plot(w_exact, 1e6 * r, "-", color=f"C{k}", lw=2.5, alpha=0.5,
                   label=f"exact circular whirl, k3 = {k3:+.0e}")
        dw = np.linspace(0, np.abs(w_exact[-1] - w_star), 50)
        ws = float(h.speed) + (1 if bool(h.supercritical) else -1) * dw
        ax[5].plot(ws, 1e6 * float(np.asarray(h.radius)[0]) * np.sqrt(dw), "--", color=f"C{k}", lw=1,
                   label=f"rj.hopf: {'super' if bool(h.supercritical) else 'sub'}critical, a sqrt|w - w*|")
    ax[5].axvline(w_star, color="k", ls=":", lw=0.8, label="w* = sqrt(2k/m)(1 + c_e/c_i)")
    ax[5].set(xlabel="rotor speed (rad/s)", ylabel="cycle radius (um)",
              title=f"(f) Hopf cycle, cubic supports (max error {hopf_err:.0e})")
    ax[5].legend(fontsize=6.5)
    _save(fig, out, "validation_closed_forms_2.png")


@figure
def journal_hopf(out):
    """Second methods, journal bearings: `rj.hopf`'s character and cycle against the independent
    normal form of `tests/test_journal_bearing.py` (the rigid rotor in two short bearings)."""
    import warnings

    import test_journal_bearing as tjb
    from scipy.integrate import IntegrationWarning

    warnings.filterwarnings("ignore", category=IntegrationWarning)  # as the test: quad's round-off notice
    # (a), (b): the character over the load, the reference's l1 of one journal; rj.hopf at two loads
    def growth(s, m, w):
        try:
            return tjb._reference_growth(s, W=w, m=m).real
        except ValueError:  # the closed-form root's polish outside its range (e ~ 1): not a crossing
            return np.nan

    def at_threshold(disk):
        """``(threshold, journal mass, its weight, eccentricity there)`` of `_rigid_rotor(disk)`."""
        m = tjb._journal_mass(disk)
        grid = np.geomspace(300.0, 2e4, 120)
        g = [growth(s, m, m * 9.81) for s in grid]
        i = next(i for i in range(len(g) - 1) if g[i] < 0 < g[i + 1])
        ws = tjb._reference_threshold(grid[i], grid[i + 1], W=m * 9.81, m=m)
        return ws, m, m * 9.81, np.hypot(*tjb._ocvirk_position(ws, m * 9.81))

    def l1_of(disk):
        ws, m, w, e = at_threshold(disk)
        return e, tjb._hopf_reference(ws, m, w, 1e-3)[0]

    disks = np.sort(np.concatenate([np.geomspace(2.0, 1500.0, 12), [8.0, 9.5, 11.0, 13.0]]))
    sweep = np.array([l1_of(d) for d in disks])
    a, b = 5.0, 20.0  # the character's change, bisected on the disk mass
    for _ in range(10):
        mid = 0.5 * (a + b)
        a, b = (mid, b) if l1_of(mid)[1] > 0 else (a, mid)
    e_change = at_threshold(0.5 * (a + b))[3]
    MEASURED["journal_hopf_change"] = e_change
    points, errors = [], []
    for disk in (tjb.M_DISK, 50.0):
        h = rj.hopf(tjb._rigid_rotor(disk, load=None), (600.0, 2000.0), gravity=9.81)
        ws, m, w, e = at_threshold(disk)
        radius, l1, crossing = tjb._reference_radius(ws, m, w)
        # rj.hopf normalises the critical vector over both journals, which move alike: its l1 is half
        # the one-journal l1 (the radius, a physical amplitude, is normalisation-free)
        points.append((e, 2 * float(h.lyapunov), bool(h.supercritical)))
        errors += [(f"threshold\n{disk:.0f} kg", abs(float(h.speed) / ws - 1), tjb.THRESHOLD_RTOL),
                   (f"crossing\n{disk:.0f} kg", abs(float(h.crossing) / crossing - 1), tjb.CROSSING_RTOL),
                   (f"radius\n{disk:.0f} kg", float(np.max(_rel(np.asarray(h.radius), radius))), tjb.HOPF_RADIUS_RTOL)]
    MEASURED["journal_hopf"] = max(err for label, err, _ in errors if label.startswith("radius"))

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.4))
    ax[0].plot(sweep[:, 0], sweep[:, 1], "k.-", lw=1, label="independent normal form (scipy.quad film)")
    for e, l1, sup in points:
        ax[0].plot([e], [l1], "s" if sup else "^", color="C2" if sup else "C3", ms=10,
                   label=f"rj.hopf: {'super' if sup else 'sub'}critical")
    ax[0].axhline(0.0, color="0.5", lw=0.8)
    ax[0].axvline(e_change, color="C1", ls="--", lw=1, label=f"character changes at e = {e_change:.3f}")
    ax[0].set_yscale("symlog", linthresh=10.0)
    ax[0].set(xlabel="journal eccentricity at the threshold", ylabel="first Lyapunov coefficient, one journal (1/s)",
              title="(a) sub- (l1 > 0) or supercritical (l1 < 0)")
    ax[0].legend(fontsize=7)
    _strip(ax[1], errors, "(b) rj.hopf against the closed form and the normal form")
    _save(fig, out, "validation_journal_hopf.png")


@figure
def raimondi_boyd(out):
    """The finite film (`rj.FiniteFilm`) against Raimondi & Boyd's tables, as the test compares them."""
    import test_finite_film as ff

    ld, eps, S_ref, phi_ref = ff._table_cases()
    (S, phi), (S0, phi0) = ff._static_curves([rj.FiniteFilm(groove_angle=0.5 * np.pi), rj.FiniteFilm()], ld, eps)
    dS, dphi = np.abs(S / S_ref - 1), np.abs(phi / phi_ref - 1)
    dS0, dphi0 = np.abs(S0 / S_ref - 1), np.abs(phi0 / phi_ref - 1)
    MEASURED["raimondi_boyd"] = max(dS.max(), dphi.max())
    short = ld <= 0.5
    MEASURED["raimondi_boyd_no_groove"] = max(dS0.max(), dphi0[short].max())

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    for j, (key, x) in enumerate(ff.LD.items()):
        k = ld == x
        ax[0].semilogy(eps[k], S[k], "-", color=f"C{j}", lw=1.2, label=f"L/D = {key}: FiniteFilm (fed at h_max)")
        ax[0].semilogy(eps[k], S_ref[k], "o", mfc="none", color=f"C{j}", ms=6,
                       label="Raimondi & Boyd (1958)" if j == 0 else None)
        ax[1].plot(eps[k], phi[k], "-", color=f"C{j}", lw=1.2, label=f"L/D = {key}")
        ax[1].plot(eps[k], phi_ref[k], "o", mfc="none", color=f"C{j}", ms=6)
        ax[1].plot(eps[k], phi0[k], ":", color=f"C{j}", lw=1, label="default film (no groove)" if j == 0 else None)
        ax[2].plot(eps[k], 100 * dS[k], "o-", color=f"C{j}", ms=4, lw=0.8, label=f"S, L/D = {key}")
        ax[2].plot(eps[k], 100 * dphi[k], "s--", color=f"C{j}", ms=4, lw=0.8, mfc="none",
                   label=f"attitude angle, L/D = {key}")
    ax[0].set(xlabel="eccentricity ratio e", ylabel="Sommerfeld number S = (R/c)^2 mu N L D / W",
              title="(a) Sommerfeld number, full 360 deg bearing")
    ax[0].legend(fontsize=7)
    ax[1].set(xlabel="eccentricity ratio e", ylabel="attitude angle (deg)", title="(b) attitude angle")
    ax[1].legend(fontsize=7)
    ax[2].axhline(100 * ff.RAIMONDI_BOYD_RTOL, color="k", ls="--", lw=1, label="tests' bound (2 %)")
    ax[2].set(xlabel="eccentricity ratio e", ylabel="|FiniteFilm / table - 1| (%)", ylim=(0, 3.3),
              title=f"(c) relative difference, fed at h_max (max {100 * MEASURED['raimondi_boyd']:.2f} %)")
    ax[2].legend(fontsize=6.5, ncol=2, loc="upper right")
    _save(fig, out, "validation_raimondi_boyd.png")


MARGINS = ROOT / "docs" / "data" / "validation_margins.json"
VALIDATION_PAGE = ROOT / "docs" / "validation.md"
MARGIN_FLOOR = 1e-17  # an exact check (no difference at all) is drawn here, hollow


def validation_rows():
    """``[(section, figure cell, [test keys])]``: every row of the validation page's tables, in order."""
    section, rows = None, []
    for line in VALIDATION_PAGE.read_text().splitlines():
        if line.startswith("## "):
            section = line[3:].strip()
        elif line.startswith("|") and "`tests/" in line:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows.append((section, cells[-2], re.findall(r"`(tests/\w+\.py::\w+)`", cells[-1])))
    return rows


@figure
def margins(out):
    """Figures M1, M2, ...: every row's largest recorded fraction of its bound, one figure per section.

    The record is the suite's (tests/margins.py, ``ROTORJAX_MARGINS``): docs/data/validation_margins.json,
    which .ci/run rewrites from CI's own run before the site is built. A row whose figure cell names
    ``Mk`` must have a record for at least one of its tests (the others may check a status or an
    identity): the build fails otherwise.
    """
    record = json.loads(MARGINS.read_text())
    tests = record["tests"]
    MEASURED["margins_written"] = record["written"]
    drawn = {}  # k -> [(label, fraction, checks, section, module)]
    missing = []
    for section, cell, keys in validation_rows():
        found = re.findall(r"\bM(\d+)\b", cell)
        if not found:
            continue
        k = int(found[0])
        recorded = [key for key in keys if key in tests]  # a row's other tests may check a status or an identity
        if not recorded:
            missing.append(f"{section}: {', '.join(keys)}")
            continue
        label = recorded[0].split("::")[1].removeprefix("test_")
        label = (label[:45] + "...") if len(label) > 48 else label
        if len(recorded) > 1:
            label += f" (+{len(recorded) - 1})"
        fraction = max(tests[key]["fraction"] for key in recorded)
        module = recorded[0].split("::")[0].removeprefix("tests/test_").removesuffix(".py")
        drawn.setdefault(k, []).append((label, fraction, sum(tests[key]["checks"] for key in recorded), section,
                                        module))
    if missing:
        raise SystemExit("gen_figures: validation rows name an M figure but the suite's record "
                         f"({MARGINS.relative_to(ROOT)}) has no checks of any of their tests: " + "; ".join(missing))
    for rows in drawn.values():  # a name two test files share: the file's name after it
        names = [row[0] for row in rows]
        for i, row in enumerate(rows):
            if names.count(row[0]) > 1:
                rows[i] = (f"{row[0]} [{row[4]}]",) + row[1:]
    every = [row for rows in drawn.values() for row in rows]
    MEASURED["margins_rows"] = len(every)
    MEASURED["margins_checks"] = sum(row[2] for row in every)
    MEASURED["margins_largest"] = max(row[1] for row in every)
    for k, rows in sorted(drawn.items()):
        n = len(rows)
        fig, ax = plt.subplots(figsize=(9.5, 1.5 + 0.2 * n))
        y = np.arange(n)[::-1]
        f = np.array([max(row[1], MARGIN_FLOOR) for row in rows])
        exact = np.array([row[1] == 0 for row in rows])
        ax.hlines(y, MARGIN_FLOOR, f, color="0.8", lw=1)
        ax.semilogx(f[~exact], y[~exact], "o", color="C0", ms=5, label="largest fraction of its bound used")
        ax.semilogx(f[exact], y[exact], "o", mfc="none", color="C0", ms=5, label="exact: no difference")
        ax.axvline(1.0, color="k", lw=1.5, label="the bound")
        for yi, row in zip(y, rows):
            ax.text(2.0, yi, f"{row[2]}", va="center", fontsize=6.5, color="0.35")
        ax.set_yticks(y, [row[0] for row in rows], fontsize=7)
        ax.set_xlim(MARGIN_FLOOR / 3, 30)
        ax.set_ylim(-0.7, n + 0.4)
        ax.text(2.0, n - 0.3, "checks", va="bottom", fontsize=6.5, color="0.35")
        ax.set_xlabel("largest |difference| / bound over the row's checks", fontsize=8)
        ax.set_title(f"M{k}. {rows[0][3]}: the margin of each row", fontsize=9, pad=22)
        ax.legend(fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, frameon=False)
        _save(fig, out, f"validation_margins_{k}.png")


def main(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    for fn in FIGURES:
        t = time.perf_counter()
        fn(out)
        print(f"gen_figures: {fn.__name__} {time.perf_counter() - t:.1f} s", file=sys.stderr)
    measured = {k: v if isinstance(v, str) else float(v) for k, v in MEASURED.items()}
    (out / "measured.json").write_text(json.dumps(measured, indent=1) + "\n")
    print(f"gen_figures: all {time.perf_counter() - start:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    jax.config.update("jax_enable_x64", True)  # rotorjax does it on import; said again for a reader
    main(sys.argv[1])
