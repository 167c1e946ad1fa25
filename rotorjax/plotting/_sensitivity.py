"""Bar chart of a sensitivity table."""

import numpy as np

from ._linear import _finish, plt


def sensitivity_chart(results, n=20, path=None, title=None):
    """The `n` largest normalised sensitivities ``d ln y / d ln p`` of a
    `rotorjax.SensitivityResults` as horizontal bars (largest at the top).

    Parameters whose value is zero have no normalised sensitivity and are
    left out of the chart (the table lists them with their raw derivative).
    """
    keep = [i for i in range(len(results.names)) if results.parameter[i] != 0][:n]
    names = [results.names[i] for i in keep][::-1]
    vals = np.asarray(results.normalised)[keep][::-1]
    fig, ax = plt.subplots(figsize=(7, 0.3 * len(keep) + 1.4))
    ax.barh(np.arange(len(keep)), vals, color=np.where(vals >= 0, "tab:blue", "tab:red"))
    ax.set_yticks(np.arange(len(keep)), names, fontsize=8)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel(f"d ln({results.label}) / d ln(p)   (% change per % change of p)")
    ax.set_title(title or f"Sensitivities of {results.label} = {results.value:.6g}")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    return _finish(fig, path)
