"""Forward synchronous critical speeds, differentiable by the implicit function theorem."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._compile import compiled
from .modal import modal_core

# Two forward roots closer than this (relative) are one degenerate pair
# (isotropic rotor without gyroscopic or circulatory splitting).
DEGENERATE_RTOL = 1e-7
# Speed (rad/s) at which the first guesses are read: small, but non-zero so that
# gyroscopic splitting separates forward from backward whirl.
GUESS_SPEED = 1.0
# Largest Newton step, relative to the current speed.
MAX_STEP = 0.2


class CriticalSpeedResults(eqx.Module):
    """Forward synchronous critical speeds.

    - `speed`: (num_modes,) rad/s, ascending; the roots of ``wd_k(w) = w``.
    - `converged`: (num_modes,) bool; False where Newton did not reach `rtol`
      (e.g. a disk with Ip > Id has no forward critical for that mode).
    - `residual`: (num_modes,) ``|wd_k(w) - w| / w`` at the returned speed.
    """

    speed: Array
    converged: Array
    residual: Array


def forward_wd(rotor, speed, k, num_candidates, hysteretic="rotating_frame"):
    """Damped frequency (rad/s) of the ``k``-th forward mode at `speed`."""
    res = modal_core(rotor, speed, num_candidates, hysteretic)
    wd0 = jax.lax.stop_gradient(res.wd)
    fwd = res.valid & (res.forward_fraction > 0.5)
    # Drop the second member of a degenerate pair (planar modes split 50/50).
    prev = jnp.concatenate([jnp.array([-jnp.inf]), wd0[:-1]])
    dup = jnp.abs(wd0 - prev) <= DEGENERATE_RTOL * wd0
    half = jnp.abs(res.forward_fraction - 0.5) < 1e-3
    fwd = fwd | (half & res.valid & ~(dup & half))
    key = jnp.where(fwd, wd0, jnp.inf)
    idx = jnp.argsort(key)[k]
    return res.wd[idx]


def _solve(rotor, num_modes, rtol, max_iter, hysteretic):
    """Newton on ``g(w) = wd_k(w) - w`` for each mode, from the mode's frequency
    at `GUESS_SPEED`. A step is limited to `MAX_STEP` of the current speed: far
    from the root (a stiff gyroscopic mode whose frequency rises with spin) a
    full step can jump past a crossing of two modes, where ``g`` of the sorted
    k-th mode jumps, and Newton then cycles."""
    n_cand = min(2 * num_modes + 6, rotor.ndof)
    ks = jnp.arange(num_modes)

    def g_and_slope(w):
        one = lambda wk, k: jax.jvp(lambda s: forward_wd(rotor, s, k, n_cand, hysteretic) - s,
                                    (wk,), (jnp.ones_like(wk),))
        return jax.vmap(one)(w, ks)

    def cond(state):
        w, val, _, it = state
        return (it < max_iter) & jnp.any(jnp.abs(val) / w > rtol)

    def body(state):
        w, val, slope, it = state
        w = w + jnp.clip(-val / slope, -MAX_STEP * w, MAX_STEP * w)
        val, slope = g_and_slope(w)
        return w, val, slope, it + 1

    w0 = jax.vmap(lambda k: forward_wd(rotor, GUESS_SPEED, k, n_cand, hysteretic))(ks)
    w, val, _, _ = jax.lax.while_loop(cond, body, (w0, *g_and_slope(w0), 0))
    return w, jnp.abs(val) / w


def critical_speeds(rotor, num_modes=3, rtol=1e-10, max_iter=50, hysteretic="none"):
    """The first `num_modes` forward synchronous critical speeds of `rotor` (rad/s).

    A critical speed is a root of ``wd_k(w) = w``: the damped frequency of the
    k-th forward mode equals the spin. Each root is found by Newton's method
    on ``g(w) = wd_k(w) - w`` (eigenvalue derivative from the exact
    perturbation formula) on a gradient-stopped copy of the rotor. Gradients
    with respect to the model then come from the implicit function theorem,
    ``dw/dp = -(dg/dp) / (dg/dw)``, applied by one Newton correction at the
    converged root with a stopped denominator; this has the converged value and
    exactly the implicit-function first derivatives, with no differentiation
    through the iterations. Works under `jax.grad`, `jax.jacfwd` and `jax.vmap`.

    **Arguments:**

    - `rotor`: a `Rotor` (its parameters may be traced).
    - `num_modes`: number of forward critical speeds (static).
    - `rtol`: relative tolerance on ``|g(w)| / w``.
    - `max_iter`: Newton iteration cap.
    - `hysteretic`: hysteretic-damping policy, as in `modal`. Default
      ``"none"``: at a synchronous critical speed the shaft's deflection is
      frozen in the rotating frame, so the hysteretic (rate-independent) loss
      is zero; the ``"rotating_frame"`` policy reaches that limit only with a
      sign flip exactly at the root, which Newton cannot converge across.

    **Returns:** `CriticalSpeedResults`. Compiled once per rotor structure
    and setting.
    """
    return _critical_jit(rotor, num_modes, rtol, max_iter, hysteretic)


@compiled
def _critical_jit(rotor, num_modes, rtol, max_iter, hysteretic):
    w_star, err = _solve(jax.lax.stop_gradient(rotor), num_modes, rtol, max_iter, hysteretic)
    w_star = jax.lax.stop_gradient(w_star)
    n_cand = min(2 * num_modes + 6, rotor.ndof)
    stopped = jax.lax.stop_gradient(rotor)

    def corrected(w, k):
        val = forward_wd(rotor, w, k, n_cand, hysteretic) - w
        _, slope = jax.jvp(lambda s: forward_wd(stopped, s, k, n_cand, hysteretic) - s, (w,), (1.0,))
        return w - val / jax.lax.stop_gradient(slope)

    speed = jax.vmap(corrected)(w_star, jnp.arange(num_modes))
    return CriticalSpeedResults(speed=speed, converged=err <= rtol, residual=err)
