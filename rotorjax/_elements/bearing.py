"""Linear supports: the interface (`AbstractLinearSupport`) and the 8-coefficient bearing."""

import abc

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._infra.checks import concrete, node_index, replaced, require

EXTRAPOLATION = ("raise", "hold")
# The one table of the 8 coefficient names, in the row order of `BearingElement.coefficients`
# (ROSS's names); model files, from_ross/to_ross and sensitivities read it from here.
COEFFICIENT_NAMES = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


class AbstractLinearSupport(eqx.Module):
    """A linear support at node ``n``: what `Rotor.bearing_elements` holds.

    The assembly adds ``matrices(speed) = (K, C, M)``, each (2, 2) on the node's
    (x, y) translations (N/m, N s/m, kg), to the rotor's matrices at every
    speed; ``n`` is the node (a static int). `BearingElement` is the built-in
    one; a seal is not a linear support but an `AbstractNonlinearElement`
    (the linear analyses use its linearisation, `AbstractNonlinearElement.matrices`).
    """

    n: eqx.AbstractVar[int]

    @abc.abstractmethod
    def matrices(self, speed):
        """``(K, C, M)``, each (2, 2), on the node's (x, y) at ``speed`` (rad/s)."""


class BearingElement(AbstractLinearSupport):
    """A linear support at node ``n``: stiffness and damping on (x, y).

    Reaction force ``f = -[[kxx, kxy], [kyx, kyy]] q - [[cxx, cxy], [cyx, cyy]] q'``
    on the node's translations (the paper's eq. 10). An external damper is a
    bearing with zero stiffness.

    **Arguments:**

    - `n`: node index (0-based).
    - `kxx`, `kxy`, `kyx`, `kyy`: stiffness coefficients, N/m (finite; a
      negative direct stiffness is allowed, e.g. an uncontrolled magnetic bearing).
    - `cxx`, `cxy`, `cyx`, `cyy`: damping coefficients, N s/m (finite; the
      direct ``cxx``, ``cyy`` >= 0). ``kyy`` defaults to ``kxx`` and ``cyy`` to ``cxx``.
    - `frequency`: rotor speeds (rad/s, strictly increasing) at which the
      coefficients are tabulated; then each coefficient is a scalar (constant)
      or an array of the same length, linearly interpolated in speed.
    - `extrapolation`: what happens at a speed outside the table:
      ``"raise"`` (default) raises at run time (`eqx.error_if`), ``"hold"``
      holds the end values constant. (ROSS extrapolates silently.)
    - `tag`: a label.

    **Raises:** `ValueError` for a bad node index, a non-finite coefficient or
    speed, a negative direct damping, table lengths that do not match
    `frequency`, an empty, non-1-D or non-increasing `frequency`, or an unknown
    policy (`rotorjax._infra.checks.InputTypeError`, also a `ValueError`, for a
    string or complex value).
    """

    coefficients: Array  # (8, n_freq): kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy
    frequency: Array | None
    n: int = eqx.field(static=True)
    extrapolation: str = eqx.field(static=True, default="raise")
    tag: str | None = eqx.field(static=True, default=None)

    def __init__(self, n, kxx, cxx, kyy=None, kxy=0.0, kyx=0.0, cyy=None, cxy=0.0, cyx=0.0,
                 frequency=None, extrapolation="raise", tag=None):
        n = node_index(n, "BearingElement.n")
        if extrapolation not in EXTRAPOLATION:
            raise ValueError(f"BearingElement.extrapolation={extrapolation!r} is invalid: "
                             f"use one of {EXTRAPOLATION}")
        kyy = kxx if kyy is None else kyy
        cyy = cxx if cyy is None else cyy
        values = dict(kxx=kxx, kxy=kxy, kyx=kyx, kyy=kyy, cxx=cxx, cxy=cxy, cyx=cyx, cyy=cyy)
        n_freq = 1
        if frequency is not None:
            require(None, frequency, "BearingElement.frequency", "tabulated speeds are finite (rad/s)",
                    shape=None)
            frequency = jnp.atleast_1d(jnp.asarray(frequency, dtype=float))
            if frequency.ndim != 1 or frequency.shape[0] == 0:
                raise ValueError(f"BearingElement.frequency has shape {frequency.shape}: give a "
                                 "non-empty 1-D table of speeds (rad/s)")
            n_freq = frequency.shape[0]
            require(lambda v: np.all(np.diff(v) > 0), frequency, "BearingElement.frequency",
                    "tabulated speeds must be strictly increasing (rad/s)", shape=None)
        rows = []
        for name in COEFFICIENT_NAMES:
            require(None, values[name], f"BearingElement.{name}",
                    "coefficients are finite (N/m, N s/m)", shape=None)
            v = jnp.atleast_1d(jnp.asarray(values[name], dtype=float))
            if v.ndim != 1 or v.shape[0] not in (1, n_freq):
                got = f"{v.shape[0]} values" if v.ndim == 1 else f"shape {v.shape}"
                raise ValueError(
                    f"BearingElement.{name} has {got} but frequency has {n_freq}: "
                    "give a scalar or one value per tabulated speed")
            rows.append(jnp.broadcast_to(v, (n_freq,)))
        self.coefficients = jnp.stack(rows)
        for name, row in zip(("cxx", "cyy"), (rows[4], rows[7])):
            require(lambda v: v >= 0, row, f"BearingElement.{name}", "direct damping must be >= 0 (N s/m)",
                    shape=None)
        self.frequency = frequency
        self.n = n
        self.extrapolation = extrapolation
        self.tag = tag

    def coefficient(self, name):
        """One coefficient by ROSS name (``"kxx"``, ..., ``"cyy"``): a scalar, or
        the tabulated values when `frequency` is given."""
        row = self.coefficients[COEFFICIENT_NAMES.index(name)]
        return row[0] if self.frequency is None else row

    def matrices(self, speed):
        """``(K, C, M)``: 2x2 stiffness, damping and mass on (x, y) at ``speed`` (rad/s)."""
        if self.frequency is None:
            c = self.coefficients[:, 0]
        else:
            f = self.frequency
            c = interp_rows(speed, f, self.coefficients)
            if self.extrapolation == "raise":
                c = _error_outside(c, speed, f, self.n)
        K = c[:4].reshape(2, 2)
        C = c[4:].reshape(2, 2)
        return K, C, jnp.zeros((2, 2))


def interp_rows(x, xp, fp):
    """``jnp.interp(x, xp, row)`` for every row of `fp` (m, len(xp)) at a scalar `x`, at once.

    The same formula as `jax.numpy.interp` (end values held outside `xp`; a
    zero-width interval takes its left value), so values and derivatives are
    bit-identical to it, but with one `searchsorted` and one gather for all the
    rows: eight separate `jnp.interp` calls made a tabulated bearing ~800 traced
    operations per evaluation, and the compile time of a rotor with many
    tabulated supports (ROSS's compressor: 14) grew with them.
    """
    x = jnp.asarray(x, dtype=float)
    i = jnp.clip(jnp.searchsorted(xp, x, side="right"), 1, xp.shape[0] - 1)
    lo, hi = fp[:, i - 1], fp[:, i]
    dx = xp[i] - xp[i - 1]
    dx0 = jnp.abs(dx) <= np.spacing(np.finfo(xp.dtype).eps)  # as jnp.interp: no NaN gradient
    f = jnp.where(dx0, lo, lo + ((x - xp[i - 1]) / jnp.where(dx0, 1.0, dx)) * (hi - lo))
    f = jnp.where(x < xp[0], fp[:, 0], f)
    return jnp.where(x > xp[-1], fp[:, -1], f)


def tabulated_group_key(bearing):
    """The structure `tabulated_blocks` interpolates together: tabulated `BearingElement`s of one
    table length share one interpolation (None for any other support)."""
    if type(bearing) is not BearingElement or bearing.frequency is None:
        return None
    return bearing.frequency.shape[0]


def tabulated_blocks(bearings, speed):
    """``matrices(speed)`` of tabulated `BearingElement`s of one table length, together.

    One vectorised interpolation for the whole group (its tables stacked), then each
    bearing's own range check; returns ``(K, C, M)``, each (len(bearings), 2, 2), equal
    to stacking the bearings' `matrices`. A model converted from ROSS has a dozen such
    tables (the compressor: 14), and one interpolation per bearing made most of its
    traced program.
    """
    import jax  # local: keep the module namespace small

    xp = jnp.stack([b.frequency for b in bearings])
    c = jax.vmap(interp_rows, in_axes=(None, 0, 0))(speed, xp, jnp.stack([b.coefficients for b in bearings]))
    raising = [i for i, b in enumerate(bearings) if b.extrapolation == "raise"]
    if raising:
        c = c.at[np.array(raising)].set(jnp.stack([_error_outside(c[i], speed, xp[i], bearings[i].n)
                                                   for i in raising]))
    return c[:, :4].reshape(-1, 2, 2), c[:, 4:].reshape(-1, 2, 2), jnp.zeros((len(bearings), 2, 2))


def _error_outside(c, speed, f, n):
    import equinox as eqx  # local: keep the module namespace small

    bad = (speed < f[0]) | (speed > f[-1])
    lo, hi = concrete(f[0]), concrete(f[-1])
    table = "of its `frequency`" if lo is None else f"[{lo}, {hi}] rad/s"  # traced inside jit
    return eqx.error_if(c, bad, _outside_message(n, table))


def _outside_message(n, table, at=""):
    """The one message for a speed outside bearing `n`'s table (`table`: its range, as text;
    `at`: where and at which speed, where known)."""
    return (f"BearingElement at node {n}: speed outside the tabulated range {table}{at}; "
            "extend `frequency` or pass extrapolation='hold'")


_HOLD_TEMPLATES = {}


def _held(b):
    """`b` with ``extrapolation="hold"``: its leaves in the structure of a held bearing.

    Unflattening keeps the arrays as they are (no constructor, no eager operations): the
    structure of a held bearing of the same node, table length and tag is built once.
    """
    import jax  # local: keep the module namespace small

    key = (b.n, b.frequency.shape[0], b.tag)
    if key not in _HOLD_TEMPLATES:
        nf = b.frequency.shape[0]
        template = BearingElement(b.n, kxx=np.ones(nf), cxx=np.ones(nf), frequency=np.arange(nf, dtype=float),
                                  extrapolation="hold", tag=b.tag)
        _HOLD_TEMPLATES[key] = jax.tree_util.tree_structure(template)
    return jax.tree_util.tree_unflatten(_HOLD_TEMPLATES[key], jax.tree_util.tree_leaves(b))


def check_tables_here(rotor, speeds, where):
    """`rotor` with its tabulated bearings' range checks made here, on the concrete `speeds`.

    A tabulated `BearingElement` with ``extrapolation="raise"`` checks its range inside the
    compiled program (`equinox.error_if`, a host callback that `jax.export` cannot keep on
    disk). An analysis whose speeds are all known before it runs (`modal`, `campbell`,
    `unbalance_response`) checks them here instead, with the same message and the speed that
    failed, and runs the bearing as ``"hold"``: identical inside its table, where every
    speed now is. Traced speeds or tables (a user's `jax.jit`/`vmap`) leave `rotor` as it is.

    **Raises:** `RuntimeError` naming the bearing's node, its range and the speed outside it.
    """
    bearings = rotor.bearing_elements
    raising = [i for i, b in enumerate(bearings)
               if type(b) is BearingElement and b.frequency is not None and b.extrapolation == "raise"]
    if not raising:
        return rotor
    s = concrete(speeds)
    tables = [concrete(bearings[i].frequency) for i in raising]
    if s is None or any(f is None for f in tables):
        return rotor
    s = np.atleast_1d(np.asarray(s, dtype=float)).ravel()
    new = list(bearings)
    for i, f in zip(raising, tables):
        outside = s[(s < f[0]) | (s > f[-1])]
        if outside.size:
            raise RuntimeError(_outside_message(bearings[i].n, f"[{f[0]}, {f[-1]}] rad/s",
                                                f" ({where} at {outside[0]} rad/s)"))
        new[i] = _held(bearings[i])
    return replaced(rotor, bearing_elements=tuple(new))
