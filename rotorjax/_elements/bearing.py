"""Linear 8-coefficient support (bearing, flexible support, external damper)."""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._checks import concrete, require

EXTRAPOLATION = ("raise", "hold")
_NAMES = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


class BearingElement(eqx.Module):
    """A linear support at node ``n``: stiffness and damping on (x, y).

    Reaction force ``f = -[[kxx, kxy], [kyx, kyy]] q - [[cxx, cxy], [cyx, cyy]] q'``
    on the node's translations (the paper's eq. 10). An external damper is a
    bearing with zero stiffness.

    **Arguments:**

    - `n`: node index (0-based).
    - `kxx`, `kxy`, `kyx`, `kyy`: stiffness coefficients, N/m.
    - `cxx`, `cxy`, `cyx`, `cyy`: damping coefficients, N s/m.
      ``kyy`` defaults to ``kxx`` and ``cyy`` to ``cxx``.
    - `frequency`: rotor speeds (rad/s, strictly increasing) at which the
      coefficients are tabulated; then each coefficient is a scalar (constant)
      or an array of the same length, linearly interpolated in speed.
    - `extrapolation`: what happens at a speed outside the table:
      ``"raise"`` (default) raises at run time (`eqx.error_if`), ``"hold"``
      holds the end values constant. (ROSS extrapolates silently.)
    - `tag`: a label.

    **Raises:** `ValueError` for a bad node index, table lengths that do not
    match `frequency`, a non-increasing `frequency`, or an unknown policy.
    """

    coefficients: Array  # (8, n_freq): kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy
    frequency: Array | None
    n: int = eqx.field(static=True)
    extrapolation: str = eqx.field(static=True, default="raise")
    tag: str | None = eqx.field(static=True, default=None)

    def __init__(self, n, kxx, cxx, kyy=None, kxy=0.0, kyx=0.0, cyy=None, cxy=0.0, cyx=0.0,
                 frequency=None, extrapolation="raise", tag=None):
        if int(n) != n or n < 0:
            raise ValueError(f"BearingElement.n={n!r} is invalid: a node index is an integer >= 0")
        if extrapolation not in EXTRAPOLATION:
            raise ValueError(f"BearingElement.extrapolation={extrapolation!r} is invalid: "
                             f"use one of {EXTRAPOLATION}")
        kyy = kxx if kyy is None else kyy
        cyy = cxx if cyy is None else cyy
        values = dict(kxx=kxx, kxy=kxy, kyx=kyx, kyy=kyy, cxx=cxx, cxy=cxy, cyx=cyx, cyy=cyy)
        n_freq = 1
        if frequency is not None:
            frequency = jnp.atleast_1d(jnp.asarray(frequency, dtype=float))
            n_freq = frequency.shape[0]
            require(lambda v: np.all(np.diff(v) > 0), frequency, "BearingElement.frequency",
                    "tabulated speeds must be strictly increasing (rad/s)")
        rows = []
        for name in _NAMES:
            v = jnp.atleast_1d(jnp.asarray(values[name], dtype=float))
            if v.ndim != 1 or v.shape[0] not in (1, n_freq):
                raise ValueError(
                    f"BearingElement.{name} has {v.shape[0]} values but frequency has {n_freq}: "
                    "give a scalar or one value per tabulated speed")
            rows.append(jnp.broadcast_to(v, (n_freq,)))
        self.coefficients = jnp.stack(rows)
        for name, row in zip(("cxx", "cyy"), (rows[4], rows[7])):
            require(lambda v: v >= 0, row, f"BearingElement.{name}", "direct damping must be >= 0 (N s/m)")
        self.frequency = frequency
        self.n = int(n)
        self.extrapolation = extrapolation
        self.tag = tag

    def coefficient(self, name):
        """One coefficient by ROSS name (``"kxx"``, ..., ``"cyy"``): a scalar, or
        the tabulated values when `frequency` is given."""
        row = self.coefficients[_NAMES.index(name)]
        return row[0] if self.frequency is None else row

    def matrices(self, speed):
        """``(K, C, M)``: 2x2 stiffness, damping and mass on (x, y) at ``speed`` (rad/s)."""
        if self.frequency is None:
            c = self.coefficients[:, 0]
        else:
            f = self.frequency
            c = jnp.stack([jnp.interp(speed, f, row) for row in self.coefficients])
            if self.extrapolation == "raise":
                c = _error_outside(c, speed, f, self.n)
        K = c[:4].reshape(2, 2)
        C = c[4:].reshape(2, 2)
        return K, C, jnp.zeros((2, 2))


def _error_outside(c, speed, f, n):
    import equinox as eqx  # local: keep the module namespace small

    bad = (speed < f[0]) | (speed > f[-1])
    lo, hi = concrete(f[0]), concrete(f[-1])
    msg = (f"BearingElement at node {n}: speed outside the tabulated range "
           f"[{lo}, {hi}] rad/s; extend `frequency` or pass extrapolation='hold'")
    return eqx.error_if(c, bad, msg)
