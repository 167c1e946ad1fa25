"""Onset speed of instability of the synchronous response (Floquet)."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._infra import bracket as _bracket
from .._analysis.eigen import eigvals_differentiable
from .._analysis.modal import state_matrix
from .._model.assembly import assemble
from .._infra.checks import check_speed_range
from .._infra.compile import compiled
from .._infra.implicit import implicit_scalar_root
from .._infra.results import RESULTS, AbstractResults, is_successful, throw_if_failed, where
from .floquet import whirl_frequency
from .shooting import ShootingSettings, differentiable_orbit, linear_guess, monodromy_map, shoot_orbit


class OnsetResults(AbstractResults):
    """Onset speed of instability ``w_s``: the lowest speed where ``max|mu| = 1``.

    - `speed`: ``w_s``, rad/s (``inf`` when not bracketed, the lower end when
      unstable there; see `result`).
    - `whirl_frequency`: the whirl frequency of the critical multiplier, rad/s.
    - `critical_multiplier`: that multiplier at ``w_s`` (complex, modulus 1).
    - `result`: a `RESULTS` item: `RESULTS.successful`, `RESULTS.not_bracketed`,
      `RESULTS.unstable_at_start`, `RESULTS.shooting_failed` (while bracketing) or
      `RESULTS.root_not_converged`; `success` and `message()` read it.
    - `bracket`: (2,) the bracketing speeds, rad/s.
    - `iterations`: root-finding steps after the bracket was found.
    - `grid_speeds`, `grid_modulus`: the bracketing grid and ``max|mu|`` on it
      (NaN past the first sign change, where the search stops evaluating it).
    """

    speed: Array
    whirl_frequency: Array
    critical_multiplier: Array
    result: RESULTS
    bracket: Array
    iterations: Array
    grid_speeds: Array
    grid_modulus: Array


def _modulus(rotor, speed, unbalance, settings, y, Phi0):
    """``(max|mu|, mu)`` at the converged orbit ``y`` (monodromy ``Phi0``), with exact
    first derivatives in rotor, speed and unbalance.

    The orbit carries its implicit-function derivative (`differentiable_orbit`);
    the monodromy at it comes from the tangent scan (`monodromy_map`), whose own
    derivative JAX takes forward or backward; the multiplier's derivative is
    the eigenvalue perturbation formula.
    """
    y = differentiable_orbit(rotor, speed, unbalance, settings, y, Phi0)
    _, Phi, _ = monodromy_map(rotor, speed, unbalance, settings)(y)
    mu = eigvals_differentiable(Phi)
    k = jnp.argmax(jax.lax.stop_gradient(jnp.abs(mu)))
    return jnp.abs(mu[k]), mu[k]


def _evaluate(rotor, speed, unbalance, settings, x0):
    """``(max|mu| - 1, mu, shooting result, orbit y, monodromy)`` at `speed` on stopped values:
    shooting already returns the monodromy at the orbit, so this is one shooting solve and one
    eigen-solve."""
    y, Phi, result, _, _ = shoot_orbit(rotor, speed, unbalance, settings, x0)
    mu = jnp.linalg.eigvals(Phi)
    k = jnp.argmax(jnp.abs(mu))
    return jnp.abs(mu[k]) - 1.0, mu[k], result, y, Phi


class _Search(eqx.Module):
    """The state of `_search`: the bracketing grid, then the bracket and the iterate."""

    k: Array  # evaluations done
    root_steps: Array  # of them, root-finding steps after the bracket was found
    g_grid: Array  # (n_bracket,) max|mu| - 1 on the grid (nan where not evaluated)
    a: Array
    b: Array
    ga: Array
    gb: Array
    w: Array  # the current iterate (the last evaluated speed, or the better bracket end)
    g: Array
    dg: Array  # secant slope of g at w
    side: Array  # which end the last root step replaced (-1 a, +1 b, 0 none)
    mu: Array
    y: Array  # (2 ndof,) the orbit at `w`
    Phi: Array  # (2 ndof, 2 ndof) its monodromy
    result: RESULTS  # successful while running; the failure otherwise
    bracketed: Array
    done: Array


def _next_speed(c, grid, n_bracket):
    """The grid while bracketing; then secant steps in the bracket, Illinois regula falsi when one
    would leave it."""
    root_step = _bracket.safeguarded(c.w - c.g / c.dg, c.a, c.b, c.ga, c.gb)
    return jnp.where(c.bracketed, root_step, grid[jnp.minimum(c.k, n_bracket - 1)])


def _update(c, w, g, mu, shot, y, Phi, grid, n_bracket, tol, max_iter):
    """Record one evaluation ``(g, dg)`` at `w` (`shot`: its shooting result) and decide what
    comes next."""
    grid_phase = ~c.bracketed  # the grid is evaluated in order until its first sign change
    failed = ~is_successful(shot)
    # Bracketing: the first grid interval where g turns non-negative.
    g_grid = jnp.where(grid_phase, c.g_grid.at[jnp.minimum(c.k, n_bracket - 1)].set(g), c.g_grid)
    crossed = grid_phase & (c.k > 0) & (c.g < 0) & (g >= 0)
    unstable_start = grid_phase & (c.k == 0) & (g >= 0)
    not_bracketed = grid_phase & (c.k == n_bracket - 1) & (g < 0)
    # Root finding: keep the sign change, Illinois halving of a stale end.
    dg = (g - c.g) / (w - c.w)  # secant slope through the previous iterate (or bracket end)
    a, b, ga, gb, side = _bracket.illinois_update(c.a, c.b, c.ga, c.gb, c.side, w, g, g < 0)
    # When the grid brackets the crossing, start from the end with the smaller |g|.
    start_b = jnp.abs(g) <= jnp.abs(c.g)
    a = jnp.where(crossed, c.w, jnp.where(grid_phase, c.a, a))
    b = jnp.where(crossed, w, jnp.where(grid_phase, c.b, b))
    ga = jnp.where(crossed, c.g, jnp.where(grid_phase, c.ga, ga))
    gb = jnp.where(crossed, g, jnp.where(grid_phase, c.gb, gb))
    side = jnp.where(grid_phase, 0, side)
    it_w = jnp.where(crossed & ~start_b, c.w, w)
    it_g = jnp.where(crossed & ~start_b, c.g, g)
    it_dg = dg  # the secant slope: through the bracket ends when the grid has just crossed
    keep_old = crossed & ~start_b
    it_mu, it_y, it_Phi = (jnp.where(keep_old, old, new) for old, new in ((c.mu, mu), (c.y, y), (c.Phi, Phi)))
    converged = ~grid_phase & ((jnp.abs(g / dg) <= tol * w) | ((b - a) <= tol * w))
    root_steps = c.root_steps + jnp.where(grid_phase, 0, 1)
    out_of_steps = ~grid_phase & (root_steps >= max_iter) & ~converged
    # unstable_start and not_bracketed end the grid phase, out_of_steps the root phase; a failed
    # shooting ends either.
    result = _bracket.crossing_result(unstable_start, ~not_bracketed, RESULTS.not_bracketed)
    result = where(failed, RESULTS.shooting_failed, where(out_of_steps, RESULTS.root_not_converged, result))
    done = failed | unstable_start | not_bracketed | converged | out_of_steps
    return _Search(k=c.k + 1, root_steps=root_steps, g_grid=g_grid, a=a, b=b, ga=ga, gb=gb, w=it_w,
                   g=it_g, dg=it_dg, side=side, mu=it_mu, y=it_y, Phi=it_Phi, result=result,
                   bracketed=c.bracketed | crossed, done=done)


def _search(rotor, unbalance, grid, settings, tol, max_iter):
    """Bracketing and root finding in one loop, so the costly evaluation is compiled once.

    The grid is evaluated in order and the search stops at its first sign change
    (later grid points cannot hold the lowest onset); secant steps, safeguarded by
    Illinois regula falsi, then refine the root. No derivative is compiled here:
    the exact slope ``d max|mu| / dw`` is needed only for the implicit-function
    derivative of ``w_s``, which computes it when differentiated.
    """
    n_bracket, m = grid.shape[0], 2 * rotor.ndof
    nan = jnp.full((), jnp.nan)
    init = _Search(k=jnp.asarray(0), root_steps=jnp.asarray(0), g_grid=jnp.full(n_bracket, jnp.nan),
                   a=grid[0], b=grid[-1], ga=nan, gb=nan, w=grid[0], g=nan, dg=nan, side=jnp.asarray(0),
                   mu=jnp.asarray(jnp.nan + 0j),
                   y=jnp.zeros(m), Phi=jnp.zeros((m, m)), result=RESULTS.successful,
                   bracketed=jnp.asarray(False), done=jnp.asarray(False))

    def body(c):
        w = _next_speed(c, grid, n_bracket)
        # Root steps start shooting from the last orbit (a nearby speed); the grid from the linear response.
        x0 = jnp.where(c.bracketed, c.y, linear_guess(rotor, w, unbalance))
        g, mu, shot, y, Phi = _evaluate(rotor, w, unbalance, settings, x0)
        return _update(c, w, g, mu, shot, y, Phi, grid, n_bracket, tol, max_iter)

    return jax.lax.while_loop(lambda c: ~c.done, body, init)


def _onset_residual(w, params):
    rotor, unbalance, settings, y, Phi = params
    return _modulus(rotor, w, unbalance, settings, y, Phi)[0] - 1.0


@compiled
def _onset_search(rotor, unbalance, lo, hi, n_bracket, settings, tol, max_iter):
    """The search on stopped values: ``(OnsetResults, orbit, monodromy)`` at ``w_s``."""
    grid = jnp.linspace(lo, hi, n_bracket)
    c = _search(rotor, unbalance, grid, settings, tol, max_iter)
    # The linear eigenvalues only pick the frequency branch (see `whirl_frequency`):
    # no mode shapes, and the hysteretic term's O(eta_h) shift cannot change the branch.
    sm = assemble(rotor, c.w)
    lam = jnp.linalg.eigvals(state_matrix(sm.M, sm.damping(), sm.stiffness(0.0)))
    freq, _ = whirl_frequency(c.mu, 2 * jnp.pi / c.w, c.w, lam)
    speed = jnp.where(is_successful(c.result), c.w,
                      jnp.where(c.result == RESULTS.unstable_at_start, lo, jnp.inf))
    res = OnsetResults(speed=speed, whirl_frequency=freq, critical_multiplier=c.mu, result=c.result,
                       bracket=jnp.stack([c.a, c.b]), iterations=c.root_steps,
                       grid_speeds=grid, grid_modulus=c.g_grid + 1.0)
    return res, c.y, c.Phi


def _onset(rotor, unbalance, lo, hi, n_bracket, settings, tol, max_iter):
    """`_onset_search` on gradient-stopped values (one compiled program, also under `jax.grad`),
    then the implicit-function derivative of ``w_s``: ``dw_s/dp = -(dg/dp) / (dg/dw)`` for
    ``g(w, p) = max|mu| - 1 = 0``, taken at the search's last orbit (no second shooting). The
    exact slope ``dg/dw`` and ``dg/dp`` come from one reverse pass, only when differentiated."""
    stopped = jax.lax.stop_gradient((rotor, unbalance, lo, hi))
    res, y, Phi = _onset_search(*stopped, n_bracket, settings, tol, max_iter)
    w = implicit_scalar_root(_onset_residual, res.speed, None, (rotor, unbalance, settings, y, Phi))
    return eqx.tree_at(lambda r: r.speed, res, jnp.where(is_successful(res.result), w, res.speed))


def onset_speed(rotor, unbalance, speed_range, *, n_bracket=6, settings=ShootingSettings(),
                tol=1e-9, max_iter=30, throw=True) -> OnsetResults:
    """The onset speed of instability ``w_s`` of the synchronous response.

    ``w_s`` is the lowest speed in `speed_range` where the largest Floquet
    multiplier of the periodic unbalance response reaches the unit circle. The
    largest modulus is evaluated on the `n_bracket`-point grid, in order, up to
    its first sign change (later points cannot hold the lowest onset; their
    `grid_modulus` is NaN); the root of ``max|mu|(w) - 1`` is then found by
    secant steps, safeguarded by Illinois regula falsi inside the bracket, each
    shooting solve starting from the last orbit. The loop compiles one
    evaluation (a shooting solve, whose Newton already gives the monodromy, and
    an eigen-solve) and no derivative. Gradients of ``w_s`` with respect to the
    model (seal length and radius, support stiffness, damping, geometry) come
    from the implicit function theorem at the onset orbit, not from the
    iterations: ``dw_s/dp = -(dg/dp) / (dg/dw)``, both from one reverse pass
    that only a derivative compiles. Use `jax.grad` (or `jax.jacfwd`) on a
    function that builds the rotor.

    **Arguments:**

    - `rotor`: a `Rotor` (seals as nonlinear forces).
    - `unbalance`: sequence of `Unbalance`.
    - `speed_range`: ``(lo, hi)``, rad/s.
    - `n_bracket`: bracketing grid size (static; >= 2).
    - `settings`: `ShootingSettings`.
    - `tol`: relative tolerance on ``w_s``; `max_iter`: root-find iterations.
    - `throw`: raise `RuntimeError` on failure, inside `jax.jit` too. Under
      `jax.vmap` one failing lane raises for the whole batch: pass
      ``throw=False`` there (as for a sweep) and inspect `result` per lane.

    **Returns:** `OnsetResults`.
    """
    if n_bracket < 2:
        raise ValueError(f"onset_speed: n_bracket={n_bracket} is invalid: use at least 2 speeds")
    check_speed_range(speed_range, "onset_speed")
    lo, hi = (jnp.asarray(v, dtype=float) for v in speed_range)
    res = _onset(rotor, tuple(unbalance), lo, hi, n_bracket, settings, tol, max_iter)
    return throw_if_failed(res, res.result, throw, lambda: (
        f"onset_speed on speed_range=({float(lo)}, {float(hi)}) rad/s: {res.message()} (grid "
        f"max|mu|: {[round(float(v), 6) for v in res.grid_modulus]})"))

