"""Implicit-function derivatives of converged roots, at no primal cost.

A root ``x*`` of ``r(x, p) = 0`` found by iterations on gradient-stopped
values gets its derivative from the implicit function theorem,
``dx* = -J^-1 (dr/dp) dp`` with ``J = dr/dx`` at the root. `implicit_root`
returns ``x*`` itself (no extra work in a plain call: the residual is only
evaluated inside the derivative rule) with that derivative as a
`jax.custom_jvp`, which also serves reverse mode (JAX transposes the rule's
linear tangent map) and `jax.vmap`. Parameters whose tangent is a symbolic
zero are closed over, so a derivative in one parameter (the speed, say) does
not differentiate the residual in all the others.

This module is the package's only derivative rule of a root: every fixed point
(critical speeds, the linear threshold, the onset speed, shooting and
harmonic-balance orbits, the Black–Childs axial velocity, the seal Newton solve
of each time step) is found on stopped values and handed to `implicit_root` or
`implicit_scalar_root`. The other custom rules of the package
(`rotorjax._analysis.eigen`, `rotorjax._analysis.modal`) are eigenvalue
perturbation formulas, not roots. Derivatives are first order: the rule's own
derivative (a second derivative of the root) is not exact.
"""

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
from jax.custom_derivatives import SymbolicZero

from .compile import compiled

# Where the rule gets ``J = dr/dx`` (static): passed in, a diagonal computed by
# one forward pass of an elementwise residual, or the residual's second output.
_GIVEN, _DIAGONAL, _FROM_RESIDUAL = "given", "diagonal", "from_residual"


def implicit_root(residual, x_star, jacobian, params, *, solve=None, with_jacobian=False):
    """``x_star`` with the implicit-function derivative of ``residual(x, params) = 0``.

    **Arguments:**

    - `residual`: ``residual(x, params) -> r`` (same shape as `x`), traceable;
      with `with_jacobian`, ``residual(x, params) -> (r, J)``. It must not close
      over traced values (a custom-derivative rule cannot capture them): pass
      everything it reads that may be traced in `params`.
    - `x_star`: the converged root (its own tangent, if any, is ignored).
    - `jacobian`: ``J = dr/dx`` at the root (its tangent is ignored: first
      derivatives only): a matrix, or a scalar for a scalar root; or None:
      then ``r`` must be elementwise in ``x`` (a scalar root, or independent
      scalar roots of one array) and the rule computes the diagonal of ``J``
      by one forward pass of `residual` (only when differentiated), or, with
      `with_jacobian`, takes ``J`` from the residual evaluation that gives
      ``dr/dp``.
    - `params`: pytree; its inexact-array leaves are differentiated.
    - `solve`: ``solve(J, b) -> J^-1 b`` for ``b`` shaped like `x`; default
      division for a scalar or diagonal ``J``, `jax.numpy.linalg.solve`
      otherwise. Pass one that exploits ``J``'s structure (a closed-form 2x2
      inverse, a diagonal stored as a vector: ``lambda d, b: b / d``). Under
      `jax.jacfwd` it is mapped over the tangents with ``J`` fixed, so a
      factorisation of ``J`` is computed once for all of them.
    - `with_jacobian`: `residual` returns ``(r, J)`` (as a Newton solver's
      residual does); `jacobian` must then be None. One evaluation of
      `residual` per derivative gives both ``dr/dp`` and ``J``; a plain call
      evaluates nothing.

    **Returns:** `x_star` (the same value).
    """
    if with_jacobian and jacobian is not None:
        raise ValueError("implicit_root: with_jacobian=True takes J from `residual`; pass jacobian=None")
    source = _FROM_RESIDUAL if with_jacobian else _DIAGONAL if jacobian is None else _GIVEN
    dynamic, static = eqx.partition(params, eqx.is_inexact_array)
    x_star = jax.lax.stop_gradient(x_star)
    jacobian = jnp.zeros(()) if jacobian is None else jax.lax.stop_gradient(jacobian)
    fixed = (lambda x, d: residual(x, eqx.combine(d, static)), solve, source)
    return _root(fixed, x_star, jacobian, dynamic)


@partial(jax.custom_jvp, nondiff_argnums=(0,))
def _root(fixed, x, jacobian, dynamic):
    del fixed, jacobian, dynamic
    return x


def _divide(diagonal, r):
    return r / diagonal


def _default_solve(jacobian, r):
    return r / jacobian if jnp.ndim(jacobian) == 0 else jnp.linalg.solve(jacobian, r)


def _diagonal(residual, x, dynamic):
    """``dr_i/dx_i`` of an elementwise residual by one forward pass (stopped)."""
    _, slope = jax.jvp(lambda v: residual(v, jax.lax.stop_gradient(dynamic)), (x,), (jnp.ones_like(x),))
    return jax.lax.stop_gradient(slope)


def _live(dynamic, tangent):
    """``(leaves, treedef, tangent leaves, indices of the leaves whose tangent is not a symbolic zero)``."""
    leaves, treedef = jax.tree_util.tree_flatten(dynamic)
    dleaves = treedef.flatten_up_to(tangent)
    return leaves, treedef, dleaves, tuple(i for i, t in enumerate(dleaves) if not isinstance(t, SymbolicZero))


def _replace(leaves, live, values):
    merged = list(leaves)
    for i, v in zip(live, values):
        merged[i] = v
    return merged


def _rule(fixed, primals, tangents):
    residual, solve, source = fixed
    x, jacobian, dynamic = primals
    leaves, treedef, dleaves, live = _live(dynamic, tangents[2])
    if not live:
        return x, jnp.zeros_like(x)

    def r_of(live_leaves):  # (r, aux): aux is J where the residual returns it
        out = residual(x, jax.tree_util.tree_unflatten(treedef, _replace(leaves, live, live_leaves)))
        return out if source == _FROM_RESIDUAL else (out, None)

    _, dr, J = jax.jvp(r_of, ([leaves[i] for i in live],), ([dleaves[i] for i in live],), has_aux=True)
    if source == _GIVEN:
        J = jacobian
    elif source == _DIAGONAL:
        J = _diagonal(residual, x, dynamic)
    else:
        J = jax.lax.stop_gradient(J)
    if solve is None:
        solve = _divide if source == _DIAGONAL else _default_solve
    return x, -solve(J, dr)


_root.defjvp(_rule, symbolic_zeros=True)


def implicit_scalar_root(residual, x_star, slope, params):
    """`implicit_root` of a scalar root, its derivative by one reverse pass.

    The rule computes ``dr/dp`` for every differentiated parameter at once
    (`jax.grad` of `residual`, compiled on its own) and returns
    ``-(dr/dp . dp) / slope``: a dot product, so reverse mode (`jax.grad` of
    the root) compiles one forward-and-backward program of the residual and no
    transposition of its forward derivative, and forward mode serves any number
    of tangent directions with the same gradient. For residuals that are
    expensive to trace and differentiate (the Floquet onset speed).

    `residual` must be a module-level function (it keys the compiled gradient)
    that does not close over traced values; `slope` is ``dr/dx`` at the root,
    or None: then the same reverse pass gives it (``dr/dx`` is one more input of
    the gradient), so the search that found the root needs no derivative at all.
    """
    dynamic, static = eqx.partition(params, eqx.is_inexact_array)
    x_star = jax.lax.stop_gradient(x_star)
    slope = jnp.full((), jnp.nan) if slope is None else jax.lax.stop_gradient(slope)
    return _scalar_root((residual, static), x_star, slope, dynamic)


@partial(jax.custom_jvp, nondiff_argnums=(0,))
def _scalar_root(fixed, x, slope, dynamic):
    del fixed, slope, dynamic
    return x


@compiled
def _residual_gradient(residual, static, treedef, live, x, leaves):
    """``(d residual / dx, [d residual / d leaves[i] for i in live])`` at `x` (`live` static)."""

    def r_of(x, live_leaves):
        dynamic = jax.tree_util.tree_unflatten(treedef, _replace(leaves, live, live_leaves))
        return residual(x, eqx.combine(dynamic, static))

    return jax.grad(r_of, argnums=(0, 1))(x, [leaves[i] for i in live])


def _scalar_rule(fixed, primals, tangents):
    residual, static = fixed
    x, slope, dynamic = primals
    leaves, treedef, dleaves, live = _live(dynamic, tangents[2])
    if not live:
        return x, jnp.zeros_like(x)
    dr_dx, grads = _residual_gradient(residual, static, treedef, live, x, leaves)
    dr = sum(jnp.sum(g * dleaves[i]) for g, i in zip(grads, live))
    return x, -dr / jnp.where(jnp.isnan(slope), dr_dx, slope)


_scalar_root.defjvp(_scalar_rule, symbolic_zeros=True)
