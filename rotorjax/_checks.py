"""Construction-time input checks that stay silent under tracing.

Models can be built inside ``jax.jit``/``jax.grad`` from traced parameters; a
traced value cannot be tested in Python, so checks run only on concrete values
(the usual case of a user building a model) and are skipped for tracers.
"""

import jax
import numpy as np


def concrete(x):
    """``x`` as a NumPy array, or ``None`` when it is (or contains) a tracer."""
    leaves = jax.tree_util.tree_leaves(x)
    if any(isinstance(leaf, jax.core.Tracer) for leaf in leaves):
        return None
    return np.asarray(x)


def require(ok_fn, value, field: str, fix: str):
    """Raise ``ValueError`` naming ``field`` and ``value`` if ``ok_fn(value)`` fails.

    ``ok_fn`` receives a NumPy array; the check is skipped for traced values.
    """
    v = concrete(value)
    if v is None:
        return
    if not np.all(ok_fn(v)):
        shown = v.item() if v.ndim == 0 else v.tolist()
        raise ValueError(f"{field}={shown!r} is invalid: {fix}")
