"""The paper study: the onset speed against the seal geometry (Fig. 12), and the
Floquet onset point that Table 2 and Fig. 11 share with it.

Fig. 12: ``w_s`` (Floquet, `onset_speed`) against seal length for several seal
radii at constant clearance/radius, at both stiffnesses. Each point is one
unbatched `onset_speed` call with Table 2's bracket and grid size, so all
points (and Table 2 and Fig. 11) share one compiled function: the compile (~100 s
here) dwarfs the ~0.5 s run of a point, and a vmapped version would compile
anew (~150 s) for no run-time gain worth having.

Public rotorjax functions only; plain NumPy/matplotlib on concrete results.
"""

import numpy as np

import rotorjax as rj

from . import turbopump as tp
from .figures import KS, json_safe, pyplot

# Fig. 12: seal radii (m) and lengths (multiples of the Table 1 length, 21 mm).
RADII = {True: (0.030, 0.045, 0.060), False: (0.030, 0.040, 0.050, 0.060)}
LENGTH_FACTORS = {True: np.linspace(0.5, 1.5, 4), False: np.linspace(0.5, 1.5, 7)}
# Table 2's onset bracket around the linearised-seal threshold, and its grid size
# (kept identical so that the compiled onset_speed is shared with Table 2).
BRACKET, N_BRACKET, WIDE_BRACKET = (0.7, 1.6), 4, (2000.0, 16000.0)
ONSET_RANGE = (500.0, 20000.0)  # rad/s, the linear thresholds' search range


def onset_point(k, L, R, settings):
    """w_s (rad/s), whirl (rad/s), success, message and bracket of one seal geometry."""
    rotor = tp.turbopump(k, seal=True, seal_length=L, seal_radius=R)
    unb = tp.turbopump_unbalance()
    lin = float(rj.stability_threshold(rotor, ONSET_RANGE, throw=False).speed)
    bracket = (BRACKET[0] * lin, BRACKET[1] * lin) if np.isfinite(lin) else WIDE_BRACKET
    o = rj.onset_speed(rotor, unb, bracket, n_bracket=N_BRACKET, settings=settings, throw=False)
    if not bool(o.success) and bracket != WIDE_BRACKET:  # one retry on the wide bracket
        bracket = WIDE_BRACKET
        o = rj.onset_speed(rotor, unb, bracket, n_bracket=N_BRACKET, settings=settings, throw=False)
    return dict(ws=float(o.speed), whirl=float(o.whirl_frequency), success=bool(o.success),
                message=o.message(), bracket=list(bracket), ws_linearised_seal=lin)


def seal_geometry_figure(out, quick, progress, settings):
    """Fig. 12: the onset speed w_s against seal length for several seal radii.

    Clearance/radius fixed at Table 1's; lengths `LENGTH_FACTORS` times the
    Table 1 length (21 mm), radii `RADII`; k = 6.5e7 (a) and 1.5e7 N/m (b).

    **Arguments:** `out`, `quick`, `progress` as `response_figures`;
    `settings`: the `ShootingSettings` of Table 2 (sharing its compiled
    `onset_speed`).

    **Returns:** a JSON-able dict: ``lengths`` (m), ``radii`` (m), ``table1``
    {L, R} and ``k`` {"6.5e+07", "1.5e+07"}: {``points``: [radius][length] and
    ``table1``, each {``ws``, ``whirl`` (rad/s), ``success``, ``message``
    (`OnsetResults.message`), ``bracket``, ``ws_linearised_seal``}}; an onset
    not found has ``ws`` None.
    """
    plt = pyplot()
    L0, R0 = tp.SEAL_LENGTH, tp.SEAL_RADIUS
    lengths = [float(L0 * f) for f in LENGTH_FACTORS[bool(quick)]]
    radii = RADII[bool(quick)]
    result = dict(lengths=lengths, radii=list(radii), table1=dict(L=L0, R=R0), k={})
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, k, tag, trend in zip(axes, KS, "ab", ("rises", "falls")):
        progress(f"Fig. 12({tag}): k = {k:.2g}, {len(radii)} radii x {len(lengths)} lengths")
        grid = [[onset_point(k, L, R, settings) for L in lengths] for R in radii]
        ref = onset_point(k, L0, R0, settings)
        result["k"][f"{k:.1e}"] = dict(points=grid, table1=ref)
        _fig12_panel(ax, lengths, radii, grid, ref, L0, R0)
        ax.set_title(f"({tag}) k = {k:.2g} N/m (paper: ω_s {trend} with L and R)", fontsize=9)
    fig.suptitle("Fig. 12: onset speed of instability ω_s (Floquet, nonlinear seal) vs seal length, "
                 f"clearance/radius = {tp.SEAL_CLEARANCE / R0:.2e} fixed", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "fig12_onset_vs_seal_geometry.png", dpi=120)
    plt.close(fig)
    return json_safe(result)


def _fig12_panel(ax, lengths, radii, grid, ref, L0, R0):
    for R, row in zip(radii, grid):
        ws = [p["ws"] if p["success"] else np.nan for p in row]
        ax.plot(1e3 * np.asarray(lengths), ws, "o-", ms=4, label=f"R = {1e3 * R:.0f} mm")
        for L, p in zip(lengths, row):
            if not p["success"]:
                ax.annotate("no onset", (1e3 * L, ax.get_ylim()[0]), fontsize=6, color="red")
    ax.plot(1e3 * L0, ref["ws"], "k*", ms=10, label=f"Table 1 seal (R = {1e3 * R0:.1f} mm): {ref['ws']:.1f} rad/s")
    ax.set(xlabel="seal length L (mm)", ylabel="ω_s (rad/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
