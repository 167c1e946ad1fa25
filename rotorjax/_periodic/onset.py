"""Onset speed of instability of the synchronous response (Floquet)."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._compile import compiled
from .._analysis.modal import eig_differentiable, modal_core
from .._checks import concrete
from .floquet import whirl_frequency
from .shooting import SHOOTING_OK, ShootingSettings, solve_orbit

ONSET_OK, NOT_BRACKETED, UNSTABLE_AT_START, SHOOTING_FAILED, ROOT_NOT_CONVERGED = range(5)
MESSAGES = {
    ONSET_OK: "success",
    NOT_BRACKETED: "no onset in speed_range: the largest Floquet multiplier stays inside the unit "
                   "circle; widen speed_range (raise its upper end)",
    UNSTABLE_AT_START: "already unstable at the lower end of speed_range: lower its start",
    SHOOTING_FAILED: "shooting failed at a bracketing speed (see periodic_response there)",
    ROOT_NOT_CONVERGED: "the root find on max|mu| = 1 did not converge within max_iter",
}


class OnsetResults(eqx.Module):
    """Onset speed of instability ``w_s``: the lowest speed where ``max|mu| = 1``.

    - `speed`: ``w_s``, rad/s (``inf`` when not bracketed; see `status`).
    - `whirl_frequency`: the whirl frequency of the critical multiplier, rad/s.
    - `critical_multiplier`: that multiplier at ``w_s`` (complex, modulus 1).
    - `status`: 0 success; 1 not bracketed; 2 unstable at the lower end;
      3 shooting failed while bracketing; 4 root find not converged.
    - `bracket`: (2,) the bracketing speeds, rad/s.
    - `iterations`: root-finding iterations.
    - `grid_speeds`, `grid_modulus`: the bracketing grid and ``max|mu|`` on it.
    """

    speed: Array
    whirl_frequency: Array
    critical_multiplier: Array
    status: Array
    bracket: Array
    iterations: Array
    grid_speeds: Array
    grid_modulus: Array

    @property
    def success(self):
        return self.status == ONSET_OK

    def message(self):
        return MESSAGES[int(self.status)]


def max_multiplier(rotor, speed, unbalance, settings):
    """``(max|mu|, mu, period-orbit status)`` with exact first derivatives in rotor and speed.

    The orbit carries its implicit-function derivative (`solve_orbit`); the
    monodromy is `jax.jacfwd` of the differentiable period map at it; the
    multiplier's derivative is the eigenvalue perturbation formula.
    """
    y, _, status, _, _, P = solve_orbit(rotor, speed, unbalance, settings)
    Phi = jax.jacfwd(lambda v: P(v)[0])(y)
    mu, _, _ = eig_differentiable(Phi)
    k = jnp.argmax(jax.lax.stop_gradient(jnp.abs(mu)))
    return jnp.abs(mu[k]), mu[k], status


def _g_and_slope(rotor, speed, unbalance, settings):
    f = lambda w: max_multiplier(rotor, w, unbalance, settings)
    (rho, mu, status), (drho, _, _) = jax.jvp(f, (speed,), (jnp.ones_like(speed),))
    return rho - 1.0, drho, mu, status


def _root(rotor, unbalance, a, b, ga, gb, settings, tol, max_iter):
    """Safeguarded Newton in the bracket [a, b] (g(a) < 0 <= g(b)); regula falsi
    (Illinois) steps whenever Newton would leave the bracket."""

    def body(c):
        a, b, ga, gb, w, g, dg, it, side = c
        newton = w - g / dg
        inside = (newton > a) & (newton < b) & jnp.isfinite(newton)
        falsi = (a * gb - b * ga) / (gb - ga)
        w_new = jnp.where(inside, newton, falsi)
        g_new, dg_new, _, _ = _g_and_slope(rotor, w_new, unbalance, settings)
        neg = g_new < 0
        # Illinois: halve the stale end's value when the same end is kept twice.
        ga2 = jnp.where(neg, g_new, jnp.where(side == 1, 0.5 * ga, ga))
        gb2 = jnp.where(neg, jnp.where(side == -1, 0.5 * gb, gb), g_new)
        a2, b2 = jnp.where(neg, w_new, a), jnp.where(neg, b, w_new)
        return a2, b2, ga2, gb2, w_new, g_new, dg_new, it + 1, jnp.where(neg, -1, 1)

    def cond(c):
        a, b, _, _, w, g, dg, it, _ = c
        step = jnp.abs(g / dg)
        return (it < max_iter) & (step > tol * w) & ((b - a) > tol * w)

    w0 = (a * gb - b * ga) / (gb - ga)
    g0, dg0, _, _ = _g_and_slope(rotor, w0, unbalance, settings)
    init = (a, b, ga, gb, w0, g0, dg0, 0, 0)
    a, b, ga, gb, w, g, dg, it, _ = jax.lax.while_loop(cond, body, init)
    converged = (jnp.abs(g / dg) <= tol * w) | ((b - a) <= tol * w)
    return w, converged, it


@compiled
def _onset(rotor, unbalance, lo, hi, n_bracket, settings, tol, max_iter):
    r0 = jax.lax.stop_gradient(rotor)
    grid = jnp.linspace(lo, hi, n_bracket)
    rho, _, st = jax.vmap(lambda w: max_multiplier(r0, w, unbalance, settings))(grid)
    g = rho - 1.0
    up = (g[:-1] < 0) & (g[1:] >= 0)
    i = jnp.argmax(up)
    w, conv, it = _root(r0, unbalance, grid[i], grid[i + 1], g[i], g[i + 1], settings, tol, max_iter)
    w = jax.lax.stop_gradient(w)
    status = jnp.where(jnp.any(st != SHOOTING_OK), SHOOTING_FAILED,
             jnp.where(g[0] >= 0, UNSTABLE_AT_START,
             jnp.where(~jnp.any(up), NOT_BRACKETED,
             jnp.where(conv, ONSET_OK, ROOT_NOT_CONVERGED))))
    # Implicit function theorem on g(w, p) = max|mu| - 1 = 0: one Newton
    # correction with a stopped slope carries dw_s/dp = -(dg/dp)/(dg/dw).
    _, slope, _, _ = _g_and_slope(r0, w, unbalance, settings)
    rho_p, mu, _ = max_multiplier(rotor, w, unbalance, settings)
    speed = w - (rho_p - 1.0) / jax.lax.stop_gradient(slope)
    period = 2 * jnp.pi / w
    lam = modal_core(r0, w, rotor.ndof).evalues
    freq, _ = whirl_frequency(jax.lax.stop_gradient(mu), period, w, lam)
    speed = jnp.where(status == ONSET_OK, speed, jnp.where(status == UNSTABLE_AT_START, lo, jnp.inf))
    return OnsetResults(speed=speed, whirl_frequency=freq, critical_multiplier=mu, status=status,
                        bracket=jnp.stack([grid[i], grid[i + 1]]), iterations=it,
                        grid_speeds=grid, grid_modulus=rho)


def onset_speed(rotor, unbalance, speed_range, *, n_bracket=6, settings=ShootingSettings(),
                tol=1e-9, max_iter=30, throw=True) -> OnsetResults:
    """The onset speed of instability ``w_s`` of the synchronous response.

    ``w_s`` is the lowest speed in `speed_range` where the largest Floquet
    multiplier of the periodic unbalance response reaches the unit circle. The
    largest modulus is evaluated on `n_bracket` speeds (all at once, vmapped)
    to bracket the first crossing; the root of ``max|mu|(w) - 1`` is then
    found by Newton's method with the exact derivative ``d max|mu| / dw``
    (forward mode through the shooting fixed point and the monodromy),
    safeguarded by Illinois regula-falsi steps inside the bracket. Gradients
    of ``w_s`` with respect to the model (seal length and radius, support
    stiffness, damping, geometry) come from the implicit function theorem, not
    from the iterations: use `jax.grad` on a function that builds the rotor.

    **Arguments:**

    - `rotor`: a `Rotor` (seals as nonlinear forces).
    - `unbalance`: sequence of `Unbalance`.
    - `speed_range`: ``(lo, hi)``, rad/s.
    - `n_bracket`: bracketing grid size (static; >= 2).
    - `settings`: `ShootingSettings`.
    - `tol`: relative tolerance on ``w_s``; `max_iter`: root-find iterations.
    - `throw`: raise `RuntimeError` on failure (outside jit/vmap only).

    **Returns:** `OnsetResults`.
    """
    if n_bracket < 2:
        raise ValueError(f"onset_speed: n_bracket={n_bracket} is invalid: use at least 2 speeds")
    lo, hi = (jnp.asarray(v, dtype=float) for v in speed_range)
    clo, chi = concrete(lo), concrete(hi)
    if clo is not None and chi is not None and not 0 < clo < chi:
        raise ValueError(f"onset_speed: speed_range=({float(clo)}, {float(chi)}) is invalid: "
                         "need 0 < lo < hi (rad/s)")
    res = _onset(rotor, tuple(unbalance), lo, hi, n_bracket, settings, tol, max_iter)
    if throw and concrete(res.status) is not None and int(res.status) != ONSET_OK:
        raise RuntimeError(f"onset_speed on speed_range=({float(lo)}, {float(hi)}) rad/s: "
                           f"{res.message()} (grid max|mu|: "
                           f"{[round(float(v), 6) for v in res.grid_modulus]})")
    return res
