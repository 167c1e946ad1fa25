"""The implicit-function derivatives of converged roots (`rotorjax._implicit`).

Every fixed point of the package (critical speeds, periodic orbits, the Floquet
onset speed) gets its derivative from these two helpers, so they are checked
here once, on roots with closed-form derivatives: forward mode, reverse mode,
under `jax.vmap`, and against central finite differences. Tolerance 1e-12
against the closed forms: the helpers return the exact implicit-function
derivative at the root, so only round-off separates them; 1e-7 against central
differences (step 1e-5, truncation ~1e-10, plus round-off).
"""

import jax
import jax.numpy as jnp
import numpy as np

from rotorjax._implicit import implicit_root, implicit_scalar_root

EXACT_RTOL = 1e-12
FD_RTOL = 1e-7


def cubic_residual(x, p):
    """``x^3 + a x - b = 0``: one real root for a > 0."""
    a, b = p
    return x**3 + a * x - b


def cubic_root(a, b, which="scalar"):
    """The root by Newton on stopped values, then the implicit derivative."""
    a0, b0 = jax.lax.stop_gradient((a, b))
    x = jnp.asarray(1.0)
    for _ in range(60):  # plain Newton, converged far below round-off
        x = x - cubic_residual(x, (a0, b0)) / (3 * x**2 + a0)
    slope = 3 * x**2 + a0
    if which == "scalar":
        return implicit_scalar_root(cubic_residual, x, slope, (a, b))
    if which == "scalar_no_slope":
        return implicit_scalar_root(cubic_residual, x, None, (a, b))
    return implicit_root(cubic_residual, x, slope, (a, b))


def exact_gradient(a, b):
    """dx/da = -x / (3 x^2 + a), dx/db = 1 / (3 x^2 + a) at the root."""
    x = cubic_root(a, b)
    d = 3 * x**2 + a
    return jnp.stack([-x / d, 1.0 / d])


def test_scalar_root_value_and_derivatives():
    a, b = 2.0, 5.0
    exact = np.asarray(exact_gradient(a, b))
    for which in ("scalar", "scalar_no_slope", "vector"):
        f = lambda p: cubic_root(p[0], p[1], which)
        p = jnp.array([a, b])
        assert abs(float(cubic_residual(f(p), (a, b)))) < 1e-12
        np.testing.assert_allclose(np.asarray(jax.grad(f)(p)), exact, rtol=EXACT_RTOL)  # reverse
        np.testing.assert_allclose(np.asarray(jax.jacfwd(f)(p)), exact, rtol=EXACT_RTOL)  # forward
        h = 1e-5
        fd = [(f(p.at[i].add(h)) - f(p.at[i].add(-h))) / (2 * h) for i in range(2)]
        np.testing.assert_allclose(np.asarray(fd), exact, rtol=FD_RTOL)


def test_scalar_root_under_vmap_and_jit():
    ps = jnp.array([[2.0, 5.0], [1.0, 0.5], [4.0, -3.0]])
    for which in ("scalar", "vector"):
        f = lambda p: cubic_root(p[0], p[1], which)
        grads = jax.jit(jax.vmap(jax.grad(f)))(ps)
        exact = np.stack([np.asarray(exact_gradient(a, b)) for a, b in np.asarray(ps)])
        np.testing.assert_allclose(np.asarray(grads), exact, rtol=EXACT_RTOL)


def test_only_differentiated_parameters_count():
    """A derivative in `b` alone does not touch `a` (symbolic-zero tangents are closed over)."""
    a = 2.0
    g = jax.grad(lambda b: cubic_root(jnp.asarray(a), b))(5.0)
    np.testing.assert_allclose(float(g), float(exact_gradient(a, 5.0)[1]), rtol=EXACT_RTOL)


def linear_residual(x, p):
    """``A(p) x - c = 0`` with ``A = [[p0, 1], [1, 3]]``: the root is ``A^-1 c``."""
    A = jnp.array([[p[0], 1.0], [1.0, 3.0]])
    return A @ x - p[1]


def test_vector_root_matches_the_closed_form():
    def root(p0, c):
        A = jnp.array([[p0, 1.0], [1.0, 3.0]])
        x = jax.lax.stop_gradient(jnp.linalg.solve(A, c))
        return implicit_root(linear_residual, x, jax.lax.stop_gradient(A), (p0, c))

    direct = lambda p0, c: jnp.linalg.solve(jnp.array([[p0, 1.0], [1.0, 3.0]]), c)
    p0, c = 4.0, jnp.array([1.0, -2.0])
    for argnums in (0, 1):
        np.testing.assert_allclose(np.asarray(jax.jacfwd(root, argnums)(p0, c)),
                                   np.asarray(jax.jacfwd(direct, argnums)(p0, c)), rtol=EXACT_RTOL)
        np.testing.assert_allclose(np.asarray(jax.jacrev(root, argnums)(p0, c)),
                                   np.asarray(jax.jacrev(direct, argnums)(p0, c)), rtol=EXACT_RTOL)
    batch = jnp.array([3.0, 4.0, 5.0])
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.jacfwd(root), (0, None))(batch, c)),
                               np.asarray(jax.vmap(jax.jacfwd(direct), (0, None))(batch, c)), rtol=EXACT_RTOL)
