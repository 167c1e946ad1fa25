"""Linear onset speed of instability from the eigenvalues."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._compile import compiled
from .modal import modal_core

# A Newton correction larger than this (relative) after the bisection
# means the growth rate jumps through zero instead of crossing it smoothly.
SMOOTH_CROSSING_RTOL = 1e-6
# Bisection stops when the bracket is this narrow (relative): 100x inside
# SMOOTH_CROSSING_RTOL, so the final Newton correction is applied and exact.
BRACKET_RTOL = 1e-8
# Status codes of `StabilityThresholdResults.status`.
STABLE_IN_RANGE, UNSTABLE_AT_START = 1, 2
MESSAGES = {
    0: "success",
    STABLE_IN_RANGE: "no instability in speed_range: every mode is stable up to its upper end; "
                     "widen speed_range if a threshold is expected",
    UNSTABLE_AT_START: "already unstable at the lower end of speed_range; lower its start",
}


class StabilityThresholdResults(eqx.Module):
    """Linear onset speed of instability.

    - `speed`: onset speed, rad/s (``inf`` if stable throughout the range,
      the lower bound if unstable there; see `status`).
    - `whirl_frequency`: damped frequency of the mode that loses stability, rad/s.
    - `whirl`: its whirl code (+1 forward, -1 backward, 0 mixed).
    - `status`: 0 success, 1 stable in the whole range, 2 unstable at its start.
    """

    speed: Array
    whirl_frequency: Array
    whirl: Array
    status: Array

    @property
    def success(self):
        return self.status == 0

    def message(self):
        return MESSAGES[int(self.status)]


def growth_rate(rotor, speed, num_modes, hysteretic):
    """Largest real part of the valid eigenvalues, 1/s, and the index of that mode."""
    res = modal_core(rotor, speed, num_modes, hysteretic)
    re = jnp.where(res.valid, res.evalues.real, -jnp.inf)
    j = jnp.argmax(jax.lax.stop_gradient(re))
    return re[j], res, j


def _threshold(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections):
    rate = lambda w: growth_rate(rotor, w, num_modes, hysteretic)[0]
    grid = jnp.linspace(lo, hi, n_grid)
    g = jax.vmap(rate)(grid)
    up = (g[:-1] < 0) & (g[1:] >= 0)
    i = jnp.argmax(up)

    def bisect(c):
        a, b, k = c
        m = 0.5 * (a + b)
        neg = rate(m) < 0
        return jnp.where(neg, m, a), jnp.where(neg, b, m), k + 1

    # Bisection until the bracket is BRACKET_RTOL narrow (then the implicit-function
    # correction of a smooth crossing is exact to round-off), or `bisections` steps.
    narrow = lambda c: (c[1] - c[0]) <= BRACKET_RTOL * jnp.abs(c[1])
    a, b, _ = jax.lax.while_loop(lambda c: (c[2] < bisections) & ~narrow(c), bisect,
                                 (grid[i], grid[i + 1], 0))
    status = jnp.where(g[0] >= 0, UNSTABLE_AT_START, jnp.where(jnp.any(up), 0, STABLE_IN_RANGE))
    return a, b, status


def stability_threshold(rotor, speed_range, n_grid=64, num_modes=None, hysteretic="rotating_frame",
                        bisections=60, throw=True) -> StabilityThresholdResults:
    """The lowest speed in `speed_range` where an eigenvalue crosses into Re > 0.

    The largest growth rate ``max Re lambda`` is evaluated on a grid of
    `n_grid` speeds (all at once) to bracket the first crossing, which is
    then refined by bisection to a relative width of `BRACKET_RTOL` (1e-8) and,
    at a smooth crossing, one Newton correction (exact to round-off).
    Gradients with respect to the model come from the implicit function
    theorem on ``Re lambda_j(w, p) = 0`` for the critical mode ``j``:
    ``dw/dp = -(dRe/dp) / (dRe/dw)``.

    Spurious instabilities of high-order FE modes are excluded on physical
    grounds, not by a cutoff: with the default ``hysteretic="rotating_frame"``
    the hysteretic loss acts with the sign of each mode's rotating-frame whirl
    (see `modal`), so forward modes whirling faster than the spin are damped by
    it, as they are physically.

    **Arguments:**

    - `rotor`: a `Rotor`.
    - `speed_range`: ``(lo, hi)``, rad/s.
    - `n_grid`: bracketing grid size (static).
    - `num_modes`: modes examined; default all of them (``ndof``).
    - `hysteretic`: policy as in `modal`.
    - `bisections`: most bisection steps after bracketing (they stop earlier,
      at a bracket of relative width 1e-8).
    - `throw`: raise `RuntimeError` when no crossing is bracketed (only when
      called outside jit/vmap; use ``throw=False`` there and read `status`).

    **Returns:** `StabilityThresholdResults`.
    """
    num_modes = rotor.ndof if num_modes is None else num_modes
    lo, hi = (jnp.asarray(v, dtype=float) for v in speed_range)
    res = _threshold_jit(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections)
    if throw and not isinstance(res.status, jax.core.Tracer) and int(res.status) != 0:
        raise RuntimeError(f"stability_threshold on speed_range=({float(lo)}, {float(hi)}) rad/s: "
                           + res.message())
    return res


@compiled
def _threshold_jit(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections):
    stopped = jax.lax.stop_gradient(rotor)
    a, b, status = _threshold(stopped, jax.lax.stop_gradient(lo), jax.lax.stop_gradient(hi),
                              n_grid, num_modes, hysteretic, bisections)
    w_star = jax.lax.stop_gradient(0.5 * (a + b))
    # The critical mode is read at the unstable end of the final bracket: where
    # the growth rate jumps (not a smooth crossing) the midpoint may be stable.
    _, res, j = growth_rate(stopped, jax.lax.stop_gradient(b), num_modes, hysteretic)

    def re_j(r, w):
        return modal_core(r, w, num_modes, hysteretic).evalues.real[j]

    # Implicit function theorem: one Newton correction with a stopped slope. It
    # is applied only at a smooth crossing (the correction is round-off small);
    # where the growth rate jumps through zero (e.g. the hysteretic term
    # changing sign at a critical speed) the onset is the jump itself and the
    # bisection value is returned, without a gradient.
    val, slope = jax.jvp(lambda w: re_j(rotor, w), (w_star,), (1.0,))
    delta = val / jax.lax.stop_gradient(slope)
    smooth = jnp.abs(jax.lax.stop_gradient(delta)) <= SMOOTH_CROSSING_RTOL * w_star
    speed = w_star - jnp.where(smooth, delta, 0.0)
    ok = status == 0
    speed = jnp.where(ok, speed, jnp.where(status == UNSTABLE_AT_START, lo, jnp.inf))
    return StabilityThresholdResults(speed=speed, whirl_frequency=res.wd[j], whirl=res.whirl[j],
                                     status=status)
