"""Linear onset speed of instability from the eigenvalues: one verb, `stability_threshold`, and
its methods (`GridBisection`, the default; `BatchNewton`, fixed work for batches).

**Neutral is not unstable.** An undamped mode has ``Re lambda = 0`` exactly, but LAPACK's
``geev`` returns it with a round-off real part of either sign. The error of a computed
eigenvalue of the first-order matrix ``A`` (balanced, then reduced by a backward-stable QR
iteration) is ``|d lambda_j| <= p(n) eps ||A|| / s_j`` (LAPACK Users' Guide, 3rd ed., §4.8),
``s_j`` the reciprocal condition number of ``lambda_j``, ``n = 2 ndof``. The verdicts here
take ``||A||`` as the spectral radius ``rho = max_k |lambda_k|`` of the returned modes (what the
balanced matrix's norm approaches), ``p(n) = n`` and ``s_j = 1`` (the rotor's modes are
semisimple and well conditioned after balancing), with a safety factor `NEUTRAL_EPS_MULTIPLE`:
a growth rate ``|Re lambda| <= NEUTRAL_EPS_MULTIPLE n eps rho`` (`neutral_band`) is *neutral*,
neither stable nor unstable. Measured on four undamped rotors (28 to 244 DOFs, 0 to 10^4
rad/s) the round-off real parts stay below ``0.11 n eps rho``, so the factor 10 leaves about a
hundredfold margin; the band is a log dec of ``2 pi band / wd``, about 4e-10 for the README's
first mode. A mode with a physical loss or gain lies far outside it: 1e-3 N s/m of bearing
damping on that rotor puts its least-damped mode 240 times below it (`tests/test_everyday.py`).
On a reduced model (`ModalReduction`) ``n`` is ``2 m``, the size of the reduced first-order
matrix that is solved, and ``rho`` the largest of its examined modes.
"""

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._infra import bracket as _bracket
from .._infra.compile import compiled
from .._infra.implicit import implicit_root, implicit_scalar_root
from .._infra.results import RESULTS, AbstractResults, is_successful, throw_if_failed
from .._model.assembly import assemble
from .._infra.checks import InputTypeError, check_count, check_num_modes, check_speed_range
from .._infra.results import where
from .eigen import pencil_vectors
from . import reduction as _reduction
from .modal import (SHIFTED, _modes, _normalise, _order, build_basis, effective_hysteretic, forward_projector,
                    modal_core, reduced_modal, state_matrix, whirl_measures)

# A Newton correction larger than this (relative) after the bisection
# means the growth rate jumps through zero instead of crossing it smoothly.
SMOOTH_CROSSING_RTOL = 1e-6
# Bisection stops when the bracket is this narrow (relative): 100x inside
# SMOOTH_CROSSING_RTOL, so the final Newton correction is applied and exact.
BRACKET_RTOL = 1e-8
# The neutral band's safety factor over the round-off estimate n eps rho (module docstring).
NEUTRAL_EPS_MULTIPLE = 10.0
# Modes examined by default on a reduced model (`ModalReduction`): the lowest ones, which a
# basis of low-frequency modes holds (the full model examines all ``ndof``).
REDUCED_THRESHOLD_MODES = 16


def neutral_band(evalues, valid, n):
    """The round-off band of ``Re lambda``, 1/s: ``NEUTRAL_EPS_MULTIPLE n eps max|lambda|`` over
    the `valid` eigenvalues (module docstring), `n` the size of the first-order matrix."""
    rho = jnp.max(jnp.where(valid, jnp.abs(jax.lax.stop_gradient(evalues)), 0.0), axis=-1)
    return NEUTRAL_EPS_MULTIPLE * n * jnp.finfo(rho.dtype).eps * rho


class AbstractThresholdMethod(eqx.Module):
    """How `stability_threshold` finds the first crossing of ``max Re lambda`` through zero.

    Both methods bracket it on a grid of `n_grid` speeds and differ in the refinement:
    `GridBisection` (the default; a `while_loop`, the fewest eigen-solves for one rotor) and
    `BatchNewton` (a fixed amount of work per lane, for batches of designs under `jax.vmap`).
    Each holds its own settings (static).
    """

    n_grid: eqx.AbstractVar[int]

    def __check_init__(self):
        check_count(self.n_grid, type(self).__name__, "n_grid", 2)

    @abc.abstractmethod
    def solve(self, rotor, lo, hi, num_modes, hysteretic, reduction=None,
              prebuilt=None) -> "StabilityThresholdResults":
        """The threshold of `rotor` in ``(lo, hi)`` rad/s (arrays), compiled; `reduction`: ``None``
        (the full model) or a `ModalReduction`; `prebuilt`: ``None`` or the reduced basis's parts
        that `stability_threshold` computed at the call (``rotorjax._analysis.reduction``,
        "Coupled attachments")."""


class GridBisection(AbstractThresholdMethod):
    """Bracket on a grid, bisect, then one Newton correction (the default method).

    The largest growth rate ``max Re lambda`` is evaluated on a grid of `n_grid` speeds (all
    at once) to bracket the first crossing, which is then refined by bisection to a relative
    width of `BRACKET_RTOL` (1e-8) and, at a smooth crossing, one Newton correction (exact to
    round-off).

    **Arguments:** `n_grid`: bracketing grid size (static, >= 2); `bisections`: most
    bisection steps after bracketing (they stop earlier, at a bracket of relative width 1e-8).
    """

    n_grid: int = eqx.field(static=True, default=64)
    bisections: int = eqx.field(static=True, default=60)

    def solve(self, rotor, lo, hi, num_modes, hysteretic, reduction=None, prebuilt=None):
        return _threshold_jit(rotor, lo, hi, self.n_grid, num_modes, hysteretic, self.bisections, reduction,
                              prebuilt)


class BatchNewton(AbstractThresholdMethod):
    """The threshold in a fixed amount of work: the method for batches of designs.

    Under `jax.vmap` (a sweep over support stiffness, seal length, ...) every lane costs the
    same and the batch costs one lane's work, where `GridBisection`'s bisection (a
    `while_loop`) makes every lane pay for the slowest one. The steps:

    1. The growth rate ``max Re lambda`` on a coarse grid of `n_grid` speeds, from eigenvalues
       only (LAPACK ``geev`` without vectors). With the ``"rotating_frame"`` policy and
       hysteretic damping it is the constant form's (``s = -1``), an upper bound of the
       rotating-frame growth rate (the two differ only for forward modes whirling faster than
       the spin, which the shift damps): a grid speed stable in it is stable.
    2. `max_iter` Newton steps (all of them, in every lane: a `fori_loop`) on
       ``Re lambda_j(w) = 0`` for the critical mode ``j`` of the grid's first unstable speed,
       safeguarded by Illinois regula falsi inside the grid's bracket. Each step tracks that
       one eigenpair by bordered Newton corrections on the quadratic pencil (an LU of size
       ``ndof + 1``, no eigen-solve) and takes the exact slope ``d lambda / dw`` from the
       perturbation formula; a converged lane stops changing.
    3. One eigenvalue-only solve at the root certifies it: the tracked eigenvalue is one of
       the eigenvalues there and every other mode is stable.

    On a reduced model (`stability_threshold`'s `reduction`) the three steps run on the
    reduced pencil (size ``m``: LUs of size ``m + 1``), and the certified root then takes one
    Newton step on the tracked mode's eigenvalue corrected by the full model's residual, whose
    error estimate is returned (`StabilityThresholdResults.error`, `speed_error`).

    Where the grid is fine enough for both, it gives `GridBisection`'s root (to round-off,
    ~1e-12 relative) and its gradient (the implicit function theorem on the critical
    eigenvalue, `rotorjax._infra.implicit.implicit_root`). A coarse grid can step over an instability
    window narrower than its spacing, as any grid can: raise `n_grid` where thresholds come
    and go. A lane whose steps did not converge to `rtol`, whose tracked mode left the grid's
    bracket or is not the critical one at the root (another mode is unstable there), or whose
    constant-form bound is inconclusive (the rotating-frame mode at the grid's unstable end is
    stable) is marked `RESULTS.threshold_unconfirmed`, never returned as a threshold: rerun those
    few with `GridBisection`. A growth rate that jumps through zero (the hysteretic term
    switching sign at a critical speed) does not converge either.

    **Arguments:**

    - `n_grid`: coarse grid size (static, >= 2); each grid speed is one eigenvalue-only solve,
      the main cost.
    - `max_iter`: Newton steps (static, >= 1; all are taken).
    - `rtol`: the steps have converged when the Newton correction is below ``rtol * w``
      (the last correction is applied, so the root is exact to round-off for a smooth crossing).
    """

    n_grid: int = eqx.field(static=True, default=8)
    max_iter: int = eqx.field(static=True, default=8)
    rtol: float = eqx.field(static=True, default=1e-8)

    def __check_init__(self):
        check_count(self.max_iter, "BatchNewton", "max_iter", 1)

    def solve(self, rotor, lo, hi, num_modes, hysteretic, reduction=None, prebuilt=None):
        return _threshold_batch_jit(rotor, lo, hi, self.n_grid, num_modes, hysteretic, self.max_iter,
                                    float(self.rtol), reduction, prebuilt)


class StabilityThresholdResults(AbstractResults):
    """Linear onset speed of instability.

    - `speed`: onset speed, rad/s (``inf`` if stable throughout the range,
      the lower bound if unstable there, ``inf`` if only neutral; see `result`).
    - `whirl_frequency`: damped frequency of the mode that loses stability, rad/s.
    - `whirl`: its whirl code (+1 forward, -1 backward, 0 mixed).
    - `error`: on a reduced model (`ModalReduction`), the estimated relative error
      ``|d lambda| / |lambda|`` of the critical eigenvalue where the verdict is decided: at the
      threshold; at the lower bound when unstable there; at the grid speed of the largest growth
      rate when nothing crosses. 0 on the full model.
    - `speed_error`: what that error makes of the threshold, ``|d lambda| / (|d Re lambda / dw| w)``
      (relative; 0 where no threshold is returned and on the full model).
    - `result`: a `RESULTS` item: `RESULTS.successful`, `RESULTS.stable_in_range`,
      `RESULTS.neutral_in_range` (no mode unstable beyond round-off, but one neutral: module
      docstring), `RESULTS.unstable_at_start`, or `RESULTS.reduction_inaccurate` where `error`
      or `speed_error` exceeds `ModalReduction.rtol`; `success` and `message()` read it.
    """

    speed: Array
    whirl_frequency: Array
    whirl: Array
    error: Array
    speed_error: Array
    result: RESULTS


def _modes_at(rotor, speed, num_modes, hysteretic, model=None, reduction=None):
    """`modal_core` of the full model (`model` None) or of the reduced `model` (a `ReducedModel`
    built once per call, with `reduction`'s `rtol`: the corrected eigenvalues, their errors)."""
    if model is None:
        return modal_core(rotor, speed, num_modes, hysteretic)
    return reduced_modal(model, rotor, speed, num_modes, hysteretic, reduction.rtol)


def growth_rate(rotor, speed, num_modes, hysteretic, model=None, reduction=None):
    """Largest real part of the valid eigenvalues, 1/s, and the index of that mode (on the
    reduced `model` when given: its corrected eigenvalues)."""
    res = _modes_at(rotor, speed, num_modes, hysteretic, model, reduction)
    re = jnp.where(res.valid, res.evalues.real, -jnp.inf)
    j = jnp.argmax(jax.lax.stop_gradient(re))
    return re[j], res, j


def _excess(rotor, w, num_modes, hysteretic):
    """``(g - band, g + band)``: the growth rate beyond the neutral band (positive: unstable) and
    within it (negative: stable), 1/s."""
    g, res, _ = growth_rate(rotor, w, num_modes, hysteretic)
    band = neutral_band(res.evalues, res.valid, 2 * rotor.ndof)
    return g - band, g + band


def _galerkin_excess(rotor, w, num_modes, hysteretic, model):
    """`_excess` of the reduced `model`'s own (Galerkin, uncorrected) eigenvalues: eigenvalues
    only, a ``2 m`` square solve; the search's bracket, which the corrected Newton steps refine."""
    lam, valid, *_ = _modes(model.at(rotor, w), rotor, min(num_modes, 2 * model.size), hysteretic, model.KhPf)
    g = jnp.max(jnp.where(valid, lam.real, -jnp.inf))
    band = neutral_band(lam, valid, 2 * model.size)
    return g - band, g + band


def _threshold(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections, excess=None, only_crossed=False):
    """``(a, b, result, w_worst, r_last)``: the final bracket, the `RESULTS` item of the search,
    the speed deciding the verdict when nothing crosses (the lower bound when unstable there,
    else the grid speed of the largest growth rate) and the rate at the last bisection point.
    `excess`: the growth rate's function of the speed (default `_excess` of the full model);
    `only_crossed`: no bisection where the grid brackets no crossing (its bracket is then unused).

    The grid and the bisection are one `while_loop` whose body evaluates `excess` once, at the
    grid speed or the bracket's midpoint its phase selects: one compiled copy of the
    eigen-solve for the whole search, where a grid (`lax.map`) and a bisection loop compiled
    two (the same evaluations in the same order; the loop is sequential either way)."""
    if excess is None:
        excess = lambda w: _excess(rotor, w, num_modes, hysteretic)
    grid = jnp.linspace(lo, hi, n_grid)
    narrow = lambda a, b: (b - a) <= BRACKET_RTOL * jnp.abs(b)
    GRID, BISECT, DONE = 0, 1, 2

    def body(c):
        phase, k, a, b, r_last, g, g_stable = c
        on_grid = phase == GRID
        w = jnp.where(on_grid, grid[jnp.minimum(k, n_grid - 1)], _bracket.midpoint(a, b))
        r, r_stable = excess(w)
        # the grid: record the value; after its last point, bracket the first crossing
        g = jnp.where(on_grid, g.at[k].set(r), g)
        g_stable = jnp.where(on_grid, g_stable.at[k].set(r_stable), g_stable)
        i, crossed = _bracket.first_crossing(g)
        a_grid, b_grid = grid[i], grid[i + 1]
        grid_done = on_grid & (k == n_grid - 1)
        # the bisection: halve the bracket on the sign at its midpoint
        a_bis, b_bis = _bracket.bisect(a, b, r < 0)
        a = jnp.where(on_grid, jnp.where(grid_done, a_grid, a), a_bis)
        b = jnp.where(on_grid, jnp.where(grid_done, b_grid, b), b_bis)
        r_last = jnp.where(on_grid, jnp.where(grid_done, g[i + 1], r_last), r)
        k = k + 1
        bisected = jnp.where(on_grid, 0, k - n_grid)
        # Bisection until the bracket is BRACKET_RTOL narrow (then the implicit-function
        # correction of a smooth crossing is exact to round-off), or `bisections` steps.
        go = (crossed if only_crossed else True) & (bisected < bisections) & ~narrow(a, b)
        phase = jnp.where(on_grid & ~grid_done, GRID, jnp.where(go, BISECT, DONE))
        return phase, k, a, b, r_last, g, g_stable

    zeros = jnp.zeros(n_grid, dtype=grid.dtype)
    init = (jnp.asarray(GRID), jnp.asarray(0), grid[0], grid[1], jnp.zeros((), grid.dtype), zeros, zeros)
    _, _, a, b, r_last, g, g_stable = jax.lax.while_loop(lambda c: c[0] != DONE, body, init)
    crossed = _bracket.first_crossing(g)[1]
    nothing = where(jnp.any(g_stable >= 0), RESULTS.neutral_in_range, RESULTS.stable_in_range)
    result = _bracket.crossing_result(g[0] >= 0, crossed, nothing)
    return a, b, result, jnp.where(g[0] >= 0, grid[0], grid[jnp.argmax(g)]), r_last


def _checked(rotor, speed_range, num_modes, hysteretic, analysis, reduction="auto"):
    """The arguments both methods share, checked: ``(num_modes, lo, hi, hysteretic, reduction)``
    (default modes: every mode of the full model, the lowest `REDUCED_THRESHOLD_MODES` of a reduced
    one; the policy specialised by `effective_hysteretic`)."""
    check_speed_range(speed_range, analysis, positive=False)
    if num_modes is not None:
        check_num_modes(num_modes, rotor, analysis)
    hysteretic = effective_hysteretic(rotor, hysteretic, analysis)
    reduction = _reduction.resolve(reduction, rotor, analysis)
    lo, hi = (jnp.asarray(v, dtype=float) for v in speed_range)
    if num_modes is None:
        num_modes = rotor.ndof if reduction is None else min(REDUCED_THRESHOLD_MODES, rotor.ndof)
    # the basis's reference speed (`_reference_basis`): the middle of the range
    reduction, prebuilt = _reduction.resolve_attachments(reduction, rotor, speed_range, num_modes, analysis)
    return num_modes, lo, hi, hysteretic, reduction, prebuilt


def stability_threshold(rotor, speed_range, *, method=GridBisection(), num_modes=None,
                        hysteretic="rotating_frame", throw=True, reduction="auto") -> StabilityThresholdResults:
    """The lowest speed in `speed_range` where an eigenvalue crosses into Re > 0.

    The largest growth rate ``max Re lambda`` is evaluated on a grid of speeds to bracket the
    first crossing out of the neutral band (round-off: a growth rate within it is neutral, not
    unstable; module docstring), which `method` then refines: `GridBisection` (default) by
    bisection and one Newton correction, `BatchNewton` by a fixed number of Newton steps (the
    same work in every lane of a `jax.vmap` batch). Gradients with respect to the model come from the implicit function
    theorem on ``Re lambda_j(w, p) = 0`` for the critical mode ``j``
    (`rotorjax._infra.implicit.implicit_scalar_root`): ``dw/dp = -(dRe/dp) / (dRe/dw)``.

    Spurious instabilities of high-order FE modes are excluded on physical
    grounds, not by a cutoff: with the default ``hysteretic="rotating_frame"``
    the hysteretic loss acts with the sign of each mode's rotating-frame whirl
    (see `modal`), so forward modes whirling faster than the spin are damped by
    it, as they are physically.

    **Reduced model.** With a `ModalReduction` (the default ``"auto"`` for rotors of more than
    120 DOFs) one basis is built per call, at the middle of `speed_range` (the threshold may lie
    anywhere in the range; the middle halves the largest distance from the reference to any
    speed, and the attachment vectors represent the supports at the other speeds), and every
    speed of the grid, the bisection and the Newton steps is solved on it. The threshold is the
    first crossing of the largest growth rate of the retained modes' *corrected* eigenvalues
    (`modal`'s residual correction); `StabilityThresholdResults.error` is the critical
    eigenvalue's estimated error there and `speed_error` its effect on the speed, and where
    either exceeds `ModalReduction.rtol` the result is `RESULTS.reduction_inaccurate`.
    Only the `num_modes` lowest modes are examined (default 16): an instability of a mode
    above what the basis holds is not seen by the reduced model; pass ``reduction=None`` to
    examine every mode of the full model. Gradients are the implicit-function derivative of
    the reduced threshold (the basis held, the projected matrices differentiated).

    **Arguments:**

    - `rotor`: a `Rotor`.
    - `speed_range`: ``(lo, hi)``, rad/s.
    - `method`: an `AbstractThresholdMethod` holding its settings: ``GridBisection(n_grid=64,
      bisections=60)`` (default) or ``BatchNewton(n_grid=8, max_iter=8, rtol=1e-8)``.
    - `num_modes`: modes examined; default all of them (``ndof``) on the full model, the
      lowest 16 on a reduced one.
    - `hysteretic`: policy as in `modal`; the default ``"rotating_frame"`` is the package's
      policy (`rotorjax._analysis.modal`): forward modes faster than the spin are damped by
      ``eta_h``, as they are physically.
    - `throw`: raise `RuntimeError` when no crossing is bracketed, inside
      `jax.jit` too. Under `jax.vmap` one failing lane raises for the whole
      batch: pass ``throw=False`` there and inspect `result` per lane.
    - `reduction`: ``None`` (the full model), ``"auto"`` (default: `ModalReduction()` above
      120 DOFs) or a `ModalReduction` (its `num_vectors` default: ``num_modes + 16``).

    **Returns:** `StabilityThresholdResults`.
    """
    if not isinstance(method, AbstractThresholdMethod):
        raise InputTypeError(f"stability_threshold: method={method!r} is invalid: pass a threshold method, "
                             "rotorjax.GridBisection() (the default) or rotorjax.BatchNewton()")
    num_modes, lo, hi, hysteretic, reduction, prebuilt = _checked(rotor, speed_range, num_modes, hysteretic,
                                                                  "stability_threshold", reduction)
    res = method.solve(rotor, lo, hi, num_modes, hysteretic, reduction, prebuilt)
    return throw_if_failed(res, res.result, throw, lambda: (
        f"stability_threshold on speed_range=({float(lo)}, {float(hi)}) rad/s: " + res.message()))


def _critical_mode(w, params):
    """``(Re lambda_j(w), (error_j, |lambda_j|, j, wd_j, whirl_j, band))`` of the critical mode ``j``
    (carried as a float in `params`, so that the residual closes over no traced value) and the
    neutral band at `w` (`neutral_band` of the matrix solved); on a reduced model its
    projections are taken from the rotor in `params` (`reduction.reproject`), so that they
    carry its derivatives."""
    rotor, j, num_modes, hysteretic, model, reduction = params
    if model is not None:
        model = _reduction.reproject(model, rotor)
    res = _modes_at(rotor, w, num_modes, hysteretic, model, reduction)
    # j < 0: the mode of the largest growth rate (the search's first evaluation finds it)
    re = jax.lax.stop_gradient(jnp.where(res.valid, res.evalues.real, -jnp.inf))
    j = jnp.where(j < 0, jnp.argmax(re), j.astype(int))
    band = neutral_band(res.evalues, res.valid, 2 * (rotor.ndof if model is None else model.size))
    return res.evalues.real[j], (res.error[j], jnp.abs(res.evalues[j]), j, res.wd[j], res.whirl[j], band)


def _critical_growth(w, params):
    """``Re lambda_j(w)`` of the critical mode (`_critical_mode`): the threshold's residual."""
    return _critical_mode(w, params)[0]


def _reference_basis(stopped, lo, hi, num_modes, reduction, prebuilt=None):
    """The call's one `ReducedModel` (``None`` for the full model), built at the middle of the
    range (`stability_threshold`: why)."""
    if reduction is None:
        return None
    ref = jax.lax.stop_gradient(0.5 * (lo + hi))
    return build_basis(stopped, ref, num_modes, reduction, prebuilt=prebuilt)


def _verdict(result, error, speed_error, reduction):
    """`result`, or `RESULTS.reduction_inaccurate` where an estimate exceeds the reduction's rtol."""
    if reduction is None:
        return result
    bad = ~(error <= reduction.rtol) | ~(speed_error <= reduction.rtol)
    return where(bad, RESULTS.reduction_inaccurate, result)


@compiled
def _threshold_jit(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections, reduction=None, prebuilt=None):
    if reduction is not None:
        return _threshold_reduced(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections, reduction, prebuilt)
    stopped = jax.lax.stop_gradient(rotor)
    a, b, result, _, _ = _threshold(stopped, jax.lax.stop_gradient(lo), jax.lax.stop_gradient(hi),
                                 n_grid, num_modes, hysteretic, bisections)
    w_star = jax.lax.stop_gradient(0.5 * (a + b))

    # One loop of three evaluations of the critical mode and its speed derivative (one compiled
    # copy of the eigen-solve and its derivative): first at the unstable end of the final
    # bracket, which picks the critical mode (where the growth rate jumps, not a smooth
    # crossing, the midpoint may be stable) and the neutral band; then a Newton correction on
    # stopped values from the bracket's midpoint, and the implicit function theorem where it
    # lands (`implicit_scalar_root`, the slope stopped). It is applied only at a smooth crossing
    # (the correction is round-off small); where the growth rate jumps through zero (e.g. the
    # hysteretic term changing sign at a critical speed) the onset is the jump itself and the
    # bisection value is returned, without a gradient (the slope is set infinite there, so
    # reverse mode gets 0, not 0 / slope).
    # The bisection converged on g = band (the edge of the neutral band): the crossing is smooth
    # when g - band is round-off small at w_star. The Newton step then goes on to g = 0 (a step
    # of band / slope, up to ~1e-4 relative on stiffly supported rotors, whose large max|lambda|
    # widens the band), and the implicit-function derivative is taken there.
    def newton(carry, it):
        w, j, band, smooth = carry
        val, slope, (_, _, j_w, wd, whirl, band_w) = jax.jvp(
            lambda v: _critical_mode(v, (stopped, j, num_modes, hysteretic, None, None)), (w,), (jnp.ones_like(w),),
            has_aux=True)
        j = jnp.where(it == 0, j_w.astype(float), j)
        band = jnp.where(it == 0, band_w, band)
        smooth = jnp.where(it == 1, jnp.abs((val - band) / slope) <= SMOOTH_CROSSING_RTOL * w_star, smooth)
        w_next = jnp.where(it == 0, w_star, jnp.where(it == 1, jnp.where(smooth, w - val / slope, w), w))
        return (jax.lax.stop_gradient(w_next), j, band, smooth), (val, slope, wd, whirl)

    init = (jax.lax.stop_gradient(b), jnp.asarray(-1.0), jnp.zeros(()), jnp.array(False))
    (w_one, j, _, smooth), (vals, slopes, wds, whirls) = jax.lax.scan(newton, init, jnp.arange(3))
    wd_b, whirl_b = wds[0], whirls[0]
    val, slope = vals[2], slopes[2]
    delta = val / slope
    # implicit_scalar_root: its rule is a dot product with a separately compiled gradient of
    # the growth rate, so reverse mode through a vmapped threshold needs no transpose of the
    # eigen-solve's forward derivative (implicit_root's jvp-based rule cannot be transposed
    # through the stop_gradient calls of a Black-Childs seal under vmap).
    root = implicit_scalar_root(_critical_growth, w_one, jnp.where(smooth, slope, jnp.inf),
                                (rotor, j, num_modes, hysteretic, None, None))
    speed = jnp.where(smooth, root - delta, w_star)
    ok = is_successful(result)
    speed = jnp.where(ok, speed, jnp.where(result == RESULTS.unstable_at_start, lo, jnp.inf))
    zero = jnp.zeros(())
    return StabilityThresholdResults(speed=speed, whirl_frequency=wd_b, whirl=whirl_b, error=zero, speed_error=zero,
                                     result=result)


def _threshold_reduced(rotor, lo, hi, n_grid, num_modes, hysteretic, bisections, reduction, prebuilt=None):
    """`_threshold_jit` on the call's one reduced model (`stability_threshold`, "Reduced model").

    The grid and the bisection bracket the crossing on the reduced model's own eigenvalues
    (eigenvalues only, ``2 m`` square; no bisection where nothing is bracketed). One loop of
    three corrected evaluations follows (one compiled copy of the corrected analysis): the
    critical mode at the bracket's unstable end (or, without a threshold, at the speed that
    decides the verdict, whose error is then reported), then two Newton steps on its *corrected*
    eigenvalue, which move the root onto the corrected growth rate's zero (the first from the
    edge of the neutral band, the second round-off small); the implicit-function derivative is
    taken there, as on the full model."""
    stopped = jax.lax.stop_gradient(rotor)
    lo0, hi0 = jax.lax.stop_gradient(lo), jax.lax.stop_gradient(hi)
    model = _reference_basis(stopped, lo0, hi0, num_modes, reduction, prebuilt)
    excess = lambda w: _galerkin_excess(stopped, w, num_modes, hysteretic, model)
    a, b, result, w_worst, r_last = _threshold(stopped, lo0, hi0, n_grid, num_modes, hysteretic, bisections,
                                               excess, only_crossed=True)
    ok = is_successful(result)
    w_star = jax.lax.stop_gradient(0.5 * (a + b))

    def step(carry, it):
        w, j, smooth = carry
        params = (stopped, j, num_modes, hysteretic, model, reduction)
        val, slope, aux = jax.jvp(lambda v: _critical_mode(v, params), (w,), (jnp.ones_like(w),), has_aux=True)
        # The crossing is smooth when the bisection's last rate is round-off small (at a jump
        # of the growth rate it is not, and the bisection value is returned; see _threshold_jit)
        smooth = jnp.where(it == 1, jnp.abs(r_last / slope) <= SMOOTH_CROSSING_RTOL * w_star, smooth)
        w_next = jnp.where(it == 0, w_star, jnp.where(smooth, w - val / slope, w))
        j = jnp.where(it == 0, aux[2].astype(float), j)
        return (jax.lax.stop_gradient(w_next), j, smooth), (val, slope, aux)

    w0 = jax.lax.stop_gradient(jnp.where(ok, b, w_worst))
    (_, j, smooth), (vals, slopes, aux) = jax.lax.scan(step, (w0, jnp.asarray(-1.0), jnp.asarray(True)),
                                                       jnp.arange(3))
    errs, mags, _, wds, whirls, _ = aux
    w_one = jnp.where(smooth, w_star - vals[1] / slopes[1], w_star)
    val, slope = vals[2], slopes[2]
    delta = val / slope
    root = implicit_scalar_root(_critical_growth, jax.lax.stop_gradient(w_one), jnp.where(smooth, slope, jnp.inf),
                                (rotor, j, num_modes, hysteretic, model, reduction))
    speed = jnp.where(smooth, root - delta, w_star)
    speed = jnp.where(ok, speed, jnp.where(result == RESULTS.unstable_at_start, lo, jnp.inf))
    # the critical eigenvalue's error at the threshold (at w_one, a round-off step from it), or
    # where the verdict is decided without one
    error = jnp.where(ok, errs[2], errs[0])
    speed_error = jnp.where(ok, errs[2] * mags[2] / (jnp.abs(slope) * jnp.abs(jax.lax.stop_gradient(speed))), 0.0)
    return StabilityThresholdResults(speed=speed, whirl_frequency=wds[0], whirl=whirls[0],
                                     error=error, speed_error=speed_error,
                                     result=_verdict(result, error, speed_error, reduction))


# ---- the fixed-step formulation for batches (BatchNewton) ---------------------------------------
#
# Every lane of a `jax.vmap` does the same work: a coarse grid of eigenvalue-only solves
# (LAPACK ``geev`` without vectors), then `max_iter` safeguarded Newton steps on the critical
# mode's ``Re lambda(w) = 0`` in a `fori_loop` (a fixed trip count), each tracking that one
# eigenpair on the quadratic pencil by a bordered Newton solve (an LU of size ndof + 1, no
# eigen-solve), then one eigenvalue-only solve at the root that certifies it.

# Bordered-Newton corrections of the tracked eigenpair per speed step.
EIGEN_CORRECTIONS = 2
# The tracked eigenpair counts as converged when ``|P(lambda) v| <= EIGEN_RESIDUAL_RTOL |P| |v|``
# (``|P| = |lambda|^2 |M| + |lambda| |D| + |K|``, max-abs norms); round-off gives ~1e-15.
EIGEN_RESIDUAL_RTOL = 1e-10
# The tracked eigenvalue must be one of the root's eigenvalues to this relative distance.
EIGEN_MATCH_RTOL = 1e-6


class _Track(eqx.Module):
    """The state of the Newton steps: the speed, the tracked eigenpair and the bracket."""

    w: Array  # the speed of the next evaluation
    lam: Array  # the tracked eigenvalue, predicted at `w`
    v: Array  # (ndof,) its right vector (complex), largest entry of modulus 1
    a: Array
    b: Array
    ga: Array
    gb: Array
    side: Array  # which end the last step replaced (-1 a, +1 b, 0 none)
    root: Array  # the last Newton-corrected root estimate
    slope: Array  # d Re(lambda) / dw there
    lam_root: Array  # the eigenvalue extrapolated to `root`
    y: Array  # (ndof,) left vector, normalised y^H P'(lambda) v = 1
    g0: Array  # the growth rate of the first evaluation (at the grid's unstable end)
    converged: Array


def _pencil_sign(rotor, hysteretic):
    """The hysteretic sign of the pencil that the grid solves (static), and whether the
    rotating-frame shift applies (the constant form, ``s = -1``, is then solved and shifted)."""
    shifted = hysteretic in ("rotating_frame", SHIFTED) and rotor.has_hysteretic_damping
    sign = 0.0 if hysteretic == "none" or not rotor.has_hysteretic_damping else -1.0
    return sign, shifted


def _pencil(rotor, w, sign, model=None):
    """``(M, D, K)`` at speed `w` (the stiffness with hysteretic sign `sign`), of the full model or
    of the reduced `model` (size m)."""
    sm = assemble(rotor, w) if model is None else model.at(rotor, w)
    return sm.M, sm.damping(), sm.stiffness(sign)


def _grid_spectrum(rotor, w, sign, num_modes, model=None):
    """``(lam, valid)``: every eigenvalue (2 ndof,) at `w`, no vectors, and which are the
    `num_modes` oscillatory modes that `modal` keeps."""
    M, D, K = _pencil(rotor, w, sign, model)
    lam = jnp.linalg.eigvals(state_matrix(M, D, K))
    order, valid = _order(lam, num_modes)
    return lam, jnp.zeros(lam.shape, bool).at[order].set(valid)


def _bordered(P, dP, v, lam, u):
    """The LU of the bordered Jacobian ``[[P, P' v], [u^T, 0]]`` of ``(P(lam) v, u^T v - 1)``."""
    n = v.shape[0]
    J = jnp.zeros((n + 1, n + 1), P.dtype).at[:n, :n].set(P).at[:n, n].set(dP @ v).at[n, :n].set(u)
    return jax.scipy.linalg.lu_factor(J)


def _correct(M, D, K, lam, v):
    """`EIGEN_CORRECTIONS` bordered Newton steps on ``(lam, v)``, then the left vector ``y``
    (``y^H P(lam) = 0``, ``y^H P'(lam) v = 1``) from the last factorisation, and the relative
    residual."""
    n = v.shape[0]
    u = jnp.conj(v) / jnp.vdot(v, v)  # u^T v = 1
    for _ in range(EIGEN_CORRECTIONS):
        P, dP = lam**2 * M + lam * D + K, 2 * lam * M + D
        lu = _bordered(P, dP, v, lam, u)
        step = jax.scipy.linalg.lu_solve(lu, -jnp.concatenate([P @ v, (u @ v - 1)[None]]))
        v, lam = v + step[:n], lam + step[n]
    z = jax.scipy.linalg.lu_solve(lu, jnp.zeros(n + 1, v.dtype).at[n].set(1.0), trans=2)
    y = z[:n] / jnp.conj(jnp.vdot(z[:n], (2 * lam * M + D) @ v))
    scale = jnp.max(jnp.abs(v))
    size = jnp.abs(lam) ** 2 * jnp.max(jnp.abs(M)) + jnp.abs(lam) * jnp.max(jnp.abs(D)) + jnp.max(jnp.abs(K))
    residual = jnp.max(jnp.abs((lam**2 * M + lam * D + K) @ v)) / (size * scale)
    return lam, v / scale, y * scale, residual


def _rotating_shift(rotor, M, v, y, lam, w, model=None):
    """The rotating-frame shift of the tracked mode, ``2 w2^H M^-1 K_h P_f v`` for a mode
    whirling faster than the spin (``w2^H = y^H M``; see `modal._fast_forward_shift`), with
    `modal`'s first derivative (vectors and `M` held, ``M(p)^-1 K_h(p)`` differentiated)."""
    if model is None:
        sm = assemble(rotor, w)
        B = jnp.linalg.solve(sm.M, sm.K_h).astype(complex) @ forward_projector(rotor.ndof // 4)
    else:
        B = jnp.linalg.solve(model.at(rotor, w).M.astype(complex), model.KhPf)
    return jnp.where(lam.imag > w, 2 * (jnp.conj(y) @ M) @ B @ v, 0.0)


def _shift_operator(rotor, shifted, model=None):
    """``K_h P_f`` (speed-independent): the shift's value is ``2 y^H K_h P_f v``, no solve."""
    if not shifted:
        return None
    if model is not None:
        return model.KhPf
    return assemble(rotor, 0.0).K_h.astype(complex) @ forward_projector(rotor.ndof // 4)


def _newton_step(rotor, sign, KhPf, rtol, c, model=None):
    """Evaluate the tracked mode at ``c.w`` and take one safeguarded Newton step on its growth
    rate; a converged lane keeps its state."""
    (M, D, K), (dM, dD, dK) = jax.jvp(lambda w: _pencil(rotor, w, sign, model), (c.w,), (jnp.ones_like(c.w),))
    lam, v, y, residual = _correct(M, D, K, c.lam, c.v)
    dlam = -jnp.conj(y) @ ((lam**2 * dM + lam * dD + dK) @ v)  # d lambda / dw (perturbation formula)
    g = lam.real if KhPf is None else (lam + jnp.where(lam.imag > c.w, 2 * jnp.conj(y) @ (KhPf @ v), 0.0)).real
    slope = dlam.real
    delta = g / slope
    first = c.side == 0
    a, b, ga, gb, side = _bracket.illinois_update(c.a, c.b, c.ga, c.gb, c.side, c.w, g, g < 0)
    w_next = _bracket.safeguarded(c.w - delta, a, b, ga, gb)
    converged = (jnp.abs(delta) <= rtol * jnp.abs(c.w)) & (residual <= EIGEN_RESIDUAL_RTOL)
    new = _Track(w=w_next, lam=lam + dlam * (w_next - c.w), v=v, a=a, b=b, ga=ga, gb=gb,
                 side=side, root=c.w - delta, slope=slope,
                 lam_root=lam - dlam * delta, y=y, g0=jnp.where(first, g, c.g0), converged=converged)
    return jax.tree_util.tree_map(lambda old, nw: jnp.where(c.converged, old, nw), c, new)


def _batch_search(rotor, lo, hi, n_grid, num_modes, hysteretic, max_iter, rtol, model=None):
    """The fixed-step search on stopped values: ``(StabilityThresholdResults, tracked state)``
    (on the reduced `model`'s Galerkin eigenvalues when given)."""
    sign, shifted = _pencil_sign(rotor, hysteretic)
    grid = jnp.linspace(lo, hi, n_grid)
    lam, valid = jax.vmap(lambda w: _grid_spectrum(rotor, w, sign, num_modes, model))(grid)
    growth = jnp.max(jnp.where(valid, lam.real, -jnp.inf), axis=1)
    band = neutral_band(lam, valid, 2 * (rotor.ndof if model is None else model.size))
    # The first grid speed with a growth rate beyond the neutral band, its critical eigenvalue,
    # and the bracket below it (with the rotating-frame shift, the constant form's growth rate
    # bounds it from above, so a stable grid speed is stable; `_certify` checks the unstable end).
    i = jnp.argmax(growth > band)
    unstable = jnp.any(growth > band)
    neutral = jnp.any(growth >= -band)
    lam_b = lam[i, jnp.argmax(jnp.where(valid[i], lam[i].real, -jnp.inf))]
    b = grid[i]
    a = jnp.where(i > 0, grid[jnp.maximum(i - 1, 0)], b)
    M, D, K = _pencil(rotor, b, sign, model)
    v = pencil_vectors(M, D, K, lam_b[None])[0]
    nan = jnp.full((), jnp.nan)
    init = _Track(w=b, lam=lam_b, v=v, a=a, b=b, ga=growth[jnp.maximum(i - 1, 0)], gb=growth[i],
                  side=jnp.asarray(0), root=nan, slope=nan, lam_root=jnp.asarray(nan + 0j),
                  y=jnp.zeros_like(v), g0=nan, converged=jnp.asarray(False))
    KhPf = _shift_operator(rotor, shifted, model)
    c = jax.lax.fori_loop(0, max_iter, lambda _, c: _newton_step(rotor, sign, KhPf, rtol, c, model), init)
    result = _certify(rotor, c, i, unstable, neutral, band[i], sign, num_modes, model)
    return result, c, init


def _certify(rotor, c, i, unstable, neutral, band, sign, num_modes, model=None):
    """The `RESULTS` item of the search. A root counts only if the steps converged inside the
    grid's bracket, the tracked eigenvalue is one of the root's eigenvalues (an eigenvalue-only
    solve there) and every other kept mode is stable there: else the lane is marked failed
    (`RESULTS.threshold_unconfirmed`), never returned as a threshold."""
    lam, valid = _grid_spectrum(rotor, jnp.where(jnp.isfinite(c.root), c.root, c.b), sign, num_modes, model)
    k = jnp.argmin(jnp.abs(lam - c.lam_root))
    matched = jnp.abs(lam[k] - c.lam_root) <= EIGEN_MATCH_RTOL * jnp.abs(c.lam_root)
    others_stable = jnp.all(jnp.where(valid & (jnp.arange(lam.shape[0]) != k), lam.real <= band, True))
    found = c.converged & (c.g0 >= 0) & matched & valid[k] & others_stable & (c.root >= c.a) & (c.root <= c.b)
    at_start = unstable & (i == 0)
    nothing = where(neutral, RESULTS.neutral_in_range, RESULTS.stable_in_range)
    return where(~unstable, nothing,
                 where(at_start & (c.g0 > band), RESULTS.unstable_at_start,
                       where(~at_start & found, RESULTS.successful, RESULTS.threshold_unconfirmed)))


def _batch_residual(w, params):
    """``Re lambda`` of the tracked mode to first order about its converged pair: the eigenvalue
    perturbation formula ``-y^H P(lambda; w, p) v`` (plus the rotating-frame shift), for the
    implicit-function derivative of the root."""
    rotor, lam, v, y, sign, shifted, model = params
    if model is not None:
        model = _reduction.reproject(model, rotor)
    M, D, K = _pencil(rotor, w, sign, model)
    r = lam - jnp.conj(y) @ ((lam**2 * M + lam * D + K) @ v)
    if shifted:
        M0 = jax.lax.stop_gradient(M)
        r = r + _rotating_shift(rotor, M0, v, y, lam, w, model)
    return r.real


@compiled
def _threshold_batch_jit(rotor, lo, hi, n_grid, num_modes, hysteretic, max_iter, rtol, reduction=None,
                         prebuilt=None):
    stopped = jax.lax.stop_gradient(rotor)
    model = _reference_basis(stopped, lo, hi, num_modes, reduction, prebuilt)
    result, c, start = _batch_search(stopped, jax.lax.stop_gradient(lo), jax.lax.stop_gradient(hi), n_grid,
                                     num_modes, hysteretic, max_iter, rtol, model)
    sign, shifted = _pencil_sign(rotor, hysteretic)
    ok = is_successful(result)
    # Failed lanes: finite placeholders (zero vectors, an infinite slope), so that their
    # derivative is 0 and not NaN in a batched gradient.
    w_star = jnp.where(ok, c.root, lo)
    lam, v, y = (jnp.where(ok, x, jnp.zeros_like(x)) for x in (c.lam_root, c.v, c.y))
    error = speed_error = jnp.zeros(())
    if model is not None:
        # the corrected root (a failed lane keeps its placeholders; its result says it failed)
        out = _corrected_root(stopped, model, c.root, c.lam_root, c.v, c.y, c.slope, sign, shifted)
        w_star, lam, v, y, error, speed_error = (jnp.where(ok, x, p) for x, p in zip(
            out, (w_star, lam, v, y, jnp.zeros(()), jnp.zeros(()))))
    root = implicit_root(_batch_residual, w_star, jnp.where(ok, c.slope, jnp.inf),
                         (rotor, lam, v, y, sign, shifted, model))
    speed = jnp.where(ok, root, jnp.where(result == RESULTS.unstable_at_start, lo, jnp.inf))
    # The critical mode: at the root, or at the grid's first unstable speed where none was found.
    shape = jnp.where(ok, c.v, start.v)
    _, whirl = whirl_measures(_normalise((shape if model is None else model.V @ shape)[None]))
    return StabilityThresholdResults(speed=speed, whirl_frequency=jnp.where(ok, c.lam_root, start.lam).imag,
                                     whirl=whirl[0], error=error, speed_error=speed_error,
                                     result=_verdict(result, error, speed_error, reduction))


def _corrected_root(rotor, model, w, lam, v, y, slope, sign, shifted):
    """The root of the reduced model's *corrected* growth rate from the Galerkin root `w` (a
    tracked pair ``lam, v, y`` there): the pair is made exact at `w` (`_correct`), its eigenvalue
    corrected by the full model's residual (`reduction.eigen_correction`) and the root moved by
    one Newton step on the correction (``Re d lambda / slope``, round-off small next to the
    Galerkin root's own error). **Returns:** ``(root, lam, v, y, error, speed_error)``, the pair
    that of `w`."""
    M, D, K = _pencil(rotor, w, sign, model)
    lam, v, y, _ = _correct(M, D, K, lam, v)
    sm = jax.lax.stop_gradient(model.at(rotor, w))
    dlam, rest = _reduction.eigen_correction(model, rotor, w, lam[None], v[None], jnp.conj(y)[None], sm, sign)
    root = jax.lax.stop_gradient(w - dlam[0].real / slope)
    total = lam + dlam[0]
    if shifted:
        total = total + _rotating_shift(rotor, M, v, y, lam, w, model)
    error = rest[0] / jnp.abs(total)
    return root, lam, v, y, error, rest[0] / (jnp.abs(slope) * jnp.abs(root))
