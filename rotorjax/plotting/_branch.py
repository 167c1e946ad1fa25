"""Figures of a continued branch: the nonlinear response curve and the multipliers' path."""

import numpy as np

from ._linear import _finish, plt

_MARKERS = {"fold": ("s", "C3", "fold"), "neimark_sacker": ("*", "C2", "Neimark-Sacker"),
            "period_doubling": ("D", "C4", "period doubling")}


def _points(branch):
    n = int(branch.n_points)
    return n, np.asarray(branch.speed)[:n], np.asarray(branch.stable)[:n]


def _runs(stable):
    """``[(start, stop, stable)]``: maximal runs of equal stability (stop inclusive of the joint)."""
    runs, s = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[s]:
            runs.append((s, min(i + 1, len(stable)), bool(stable[s])))
            s = i
    return runs


def response_curve(branch, node=None, *, reference=None, ax=None, path=None, title=None):
    """Amplitude against speed along a `continuation` branch: stable solid, unstable dashed,
    bifurcations marked (fold squares, Neimark-Sacker stars, period doubling diamonds).

    **Arguments:**

    - `branch`: `ContinuationResults`.
    - `node`: which of `branch.nodes` to plot (default the first).
    - `reference`: optional ``(speeds, amplitudes, label)`` drawn as dots (e.g. a closed form
      or time-integration results), m.
    - `ax`, `path`, `title`: an axes to draw on, a file to save, a title.

    **Returns:** the matplotlib Figure.
    """
    j = 0 if node is None else list(branch.nodes).index(node)
    n, w, stable = _points(branch)
    A = np.asarray(branch.amplitude)[:n, j]
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(6.5, 4.2))
    labelled = set()
    for a, b, st in _runs(stable):
        lab = "stable" if st else "unstable"
        ax.plot(w[a:b], 1e6 * A[a:b], "-" if st else "--", color="C0" if st else "C1",
                label=None if lab in labelled else lab)
        labelled.add(lab)
    for bif in branch.bifurcations:
        m, c, lab = _MARKERS[bif.kind]
        ax.plot(float(bif.speed), 1e6 * float(np.asarray(bif.amplitude)[j]), m, color=c, ms=9,
                label=None if lab in labelled else lab, zorder=5)
        labelled.add(lab)
    if reference is not None:
        rw, ra, rl = reference
        ax.plot(rw, 1e6 * np.asarray(ra), ".", color="k", ms=3, label=rl, zorder=4)
    ax.set_xlabel("speed (rad/s)")
    ax.set_ylabel(f"peak radial amplitude at node {branch.nodes[j]} (um)")
    ax.set_title(title or "Nonlinear unbalance response")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _finish(fig, path)


def multiplier_path(branch, *, count=6, ax=None, path=None, title=None):
    """The path of the `count` largest Floquet multipliers along a branch in the complex plane,
    with the unit circle; colour runs with the speed, bifurcation multipliers are marked.

    **Returns:** the matplotlib Figure.
    """
    n, w, _ = _points(branch)
    mu = np.asarray(branch.multipliers)[:n, :count]
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(5, 5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
    sc = None
    for k in range(mu.shape[1]):
        sc = ax.scatter(mu[:, k].real, mu[:, k].imag, c=w, s=6, cmap="viridis")
    for bif in branch.bifurcations:
        m, c, lab = _MARKERS[bif.kind]
        z = complex(bif.multiplier)
        ax.plot([z.real, z.real], [z.imag, -z.imag], m, color=c, ms=9, label=lab)
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="speed (rad/s)")
    ax.set_aspect("equal")
    ax.set_xlabel("Re mu")
    ax.set_ylabel("Im mu")
    ax.set_title(title or "Floquet multipliers along the branch")
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        uniq = dict(zip(labels, handles))
        ax.legend(uniq.values(), uniq.keys(), fontsize=8)
    return _finish(fig, path)
