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
"""

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
from jax.custom_derivatives import SymbolicZero


def implicit_root(residual, x_star, jacobian, params):
    """``x_star`` with the implicit-function derivative of ``residual(x, params) = 0``.

    **Arguments:**

    - `residual`: ``residual(x, params) -> r`` (same shape as `x`), traceable.
      It must not close over traced values (a custom-derivative rule cannot
      capture them): pass everything it reads that may be traced in `params`.
    - `x_star`: the converged root (its own tangent, if any, is ignored).
    - `jacobian`: ``dr/dx`` at the root: a matrix, or a scalar for a scalar root
      (its tangent is ignored: first derivatives only); None for a scalar root:
      then it is computed inside the derivative rule (one more forward pass of
      `residual`, only when differentiated).
    - `params`: pytree; its inexact-array leaves are differentiated.

    **Returns:** `x_star` (the same value).
    """
    dynamic, static = eqx.partition(params, eqx.is_inexact_array)
    x_star = jax.lax.stop_gradient(x_star)
    jacobian = jnp.full((), jnp.nan) if jacobian is None else jax.lax.stop_gradient(jacobian)
    return _root(lambda x, d: residual(x, eqx.combine(d, static)), x_star, jacobian, dynamic)


@partial(jax.custom_jvp, nondiff_argnums=(0,))
def _root(residual, x, jacobian, dynamic):
    del residual, jacobian, dynamic
    return x


def _solve(jacobian, r):
    return r / jacobian if jnp.ndim(jacobian) == 0 else jnp.linalg.solve(jacobian, r)


def _scalar_slope(residual, x, jacobian, dynamic):
    """`jacobian`, or (where it is NaN: not given) ``dr/dx`` by one forward pass."""
    if jnp.ndim(jacobian):
        return jacobian
    _, slope = jax.jvp(lambda v: residual(v, jax.lax.stop_gradient(dynamic)), (x,), (jnp.ones_like(x),))
    return jnp.where(jnp.isnan(jacobian), jax.lax.stop_gradient(slope), jacobian)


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


def _rule(residual, primals, tangents):
    x, jacobian, dynamic = primals
    leaves, treedef, dleaves, live = _live(dynamic, tangents[2])
    if not live:
        return x, jnp.zeros_like(x)

    def r_of(live_leaves):
        return residual(x, jax.tree_util.tree_unflatten(treedef, _replace(leaves, live, live_leaves)))

    _, dr = jax.jvp(r_of, ([leaves[i] for i in live],), ([dleaves[i] for i in live],))
    return x, -_solve(_scalar_slope(residual, x, jacobian, dynamic), dr)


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


@eqx.filter_jit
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
