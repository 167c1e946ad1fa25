"""Compilation at the public boundary.

Every public analysis is a pure function compiled once per rotor *structure*
(node count, element kinds, node indices) and static setting (``num_modes``, a
policy string, a step count). `equinox.filter_jit` treats every non-array leaf
as static, so a Python float would become part of the compiled program and a
new speed or stiffness would compile again. `compiled` therefore promotes
physical values (Python and NumPy floats and complex numbers) to arrays before
the compiled core; integers, booleans and strings
stay static. Inside a user's own `jax.jit`, `jax.vmap`, `jax.grad` or
`jax.jacfwd` the inner compilation is inlined, so nothing changes there.

A plain call (no tracer among the arguments) runs the core's *kept* program
when the persistent cache is on (`_infra/kept.py`): traced once per structure
and kept on disk by `jax.export`, so that a new process skips tracing too.
"""

import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import kept


def _promote_leaf(x, asarray=jnp.asarray):
    """`x` as an array (by `asarray`) where it is a float or complex value, else as it is."""
    if isinstance(x, (bool, np.bool_)):
        return x
    if isinstance(x, (float, complex, np.floating, np.complexfloating)):
        return asarray(x)
    if isinstance(x, np.ndarray) and x.dtype.kind in "fc":
        return asarray(x)
    return x


def _argument_leaf(x):
    """`_promote_leaf` for a compiled core's argument: a NumPy array, not a JAX one.

    The core takes NumPy arrays as its inputs at once (`jax.jit` transfers them at dispatch),
    and a 0-d NumPy array costs ~2 us where `jnp.asarray` of a Python float costs ~0.5 ms of
    eager dispatch on every call. Both are strong float64 (`jnp.asarray` of a Python float is
    weakly typed; under float64 that changes no dtype in rotorjax's cores).
    """
    return _promote_leaf(x, np.asarray)


def promote(tree):
    """`tree` with its float and complex leaves (Python, NumPy) as JAX arrays."""
    return jax.tree_util.tree_map(_promote_leaf, tree)


def compiled(fn):
    """`fn` compiled by `equinox.filter_jit`, its float arguments promoted to arrays first.

    Use on the pure core of a public analysis (argument checks that need
    concrete values, and ``throw``, stay outside in the public wrapper).
    """
    jitted = eqx.filter_jit(fn)

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        return kept.call(fn, jitted, args, kwargs, _argument_leaf)

    return wrapper
