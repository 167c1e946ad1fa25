"""The implicit-function derivatives of converged roots (`rotorjax._infra.implicit`).

Every fixed point of the package (critical speeds, the linear threshold, periodic
orbits, the Floquet onset speed, the Black–Childs axial velocity, the seal Newton
solve of each time step) gets its derivative from these two helpers, so they are
checked here once, thoroughly, on cheap pure-`jax.numpy` roots with closed-form
derivatives: forward mode (`jax.jvp`, `jax.jacfwd`), reverse mode (`jax.grad`,
`jax.jacrev`), under `jax.vmap` (of the root and of its gradient) and `jax.jit`,
scalar and vector roots, every way of handing over the Jacobian (given, a
diagonal computed by the rule, returned by the residual; a custom solve), and
parameters whose tangent is a symbolic zero.

Tolerances:
- `EXACT_RTOL` 1e-12 against the closed forms: the helpers return the exact
  implicit-function derivative at the root, so only round-off (a few ulp of a
  2x2 solve or a quotient) separates them.
- `FD_RTOL` 1e-7 against central differences with step `FD_STEP` 1e-5
  (relative): truncation ~h^2 = 1e-10, round-off of the converged root
  ~eps/h = 2e-11, so 1e-7 leaves margin without hiding a wrong derivative
  (an error in the rule shows as O(1)).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax  # noqa: F401  (enables float64)
from rotorjax._elements.black_childs import axial_velocity
from rotorjax._infra.implicit import implicit_root, implicit_scalar_root
from rotorjax._integrate.newmark import NewtonSettings, newton_solve, solve_small
from margins import assert_below

EXACT_RTOL = 1e-12
FD_RTOL = 1e-7
FD_STEP = 1e-5


def central_difference(f, p, h=FD_STEP):
    """Columns ``(f(p + h_i e_i) - f(p - h_i e_i)) / (2 h_i)``, ``h_i = h |p_i|`` (h where p_i = 0)."""
    p = np.asarray(p, dtype=float)
    cols = []
    for i in range(p.size):
        hi = h * (abs(p[i]) or 1.0)
        e = np.zeros_like(p)
        e[i] = hi
        cols.append((np.asarray(f(jnp.asarray(p + e))) - np.asarray(f(jnp.asarray(p - e)))) / (2 * hi))
    return np.stack(cols, axis=-1)


# ---- a scalar root: x^3 + a x - b = 0 ---------------------------------------

def cubic_residual(x, p):
    """``x^3 + a x - b = 0``: one real root for a > 0 (elementwise in x)."""
    a, b = p
    return x**3 + a * x - b


def cubic_newton(a, b):
    """Newton on stopped values from x = 1, converged far below round-off."""
    a0, b0 = jax.lax.stop_gradient((a, b))
    x = jnp.ones(jnp.broadcast_shapes(jnp.shape(a0), jnp.shape(b0)))
    for _ in range(60):
        x = x - cubic_residual(x, (a0, b0)) / (3 * x**2 + a0)
    return x, 3 * x**2 + a0


def cubic_root(a, b, which="scalar"):
    """The root, differentiated by each helper and each way of passing the slope."""
    x, slope = cubic_newton(a, b)
    if which == "scalar":
        return implicit_scalar_root(cubic_residual, x, slope, (a, b))
    if which == "scalar_no_slope":
        return implicit_scalar_root(cubic_residual, x, None, (a, b))
    if which == "vector_no_slope":  # diagonal computed by the rule
        return implicit_root(cubic_residual, x, None, (a, b))
    if which == "vector_solve":  # a custom solve
        return implicit_root(cubic_residual, x, slope, (a, b), solve=lambda J, r: r / J)
    return implicit_root(cubic_residual, x, slope, (a, b))


CUBIC_WAYS = ("scalar", "scalar_no_slope", "vector", "vector_no_slope", "vector_solve")


def exact_gradient(a, b):
    """dx/da = -x / (3 x^2 + a), dx/db = 1 / (3 x^2 + a) at the root."""
    x, d = cubic_newton(a, b)
    return jnp.stack([-x / d, 1.0 / d])


@pytest.mark.parametrize("which", CUBIC_WAYS)
def test_scalar_root_forward_reverse_and_finite_differences(which):
    a, b = 2.0, 5.0
    exact = np.asarray(exact_gradient(a, b))
    f = lambda p: cubic_root(p[0], p[1], which)
    p = jnp.array([a, b])
    assert float(f(p)) == float(cubic_newton(a, b)[0])  # the value is the root itself
    assert_below(abs(float(cubic_residual(f(p), (a, b)))), 1e-12)
    np.testing.assert_allclose(np.asarray(jax.grad(f)(p)), exact, rtol=EXACT_RTOL)  # reverse
    np.testing.assert_allclose(np.asarray(jax.jacrev(f)(p)), exact, rtol=EXACT_RTOL)
    np.testing.assert_allclose(np.asarray(jax.jacfwd(f)(p)), exact, rtol=EXACT_RTOL)  # forward
    v = jnp.array([0.3, -1.7])
    _, jv = jax.jvp(f, (p,), (v,))
    np.testing.assert_allclose(float(jv), float(exact @ np.asarray(v)), rtol=EXACT_RTOL)
    np.testing.assert_allclose(central_difference(f, p), exact, rtol=FD_RTOL)


@pytest.mark.parametrize("which", CUBIC_WAYS)
def test_scalar_root_under_vmap_and_jit(which):
    ps = jnp.array([[2.0, 5.0], [1.0, 0.5], [4.0, -3.0]])
    f = lambda p: cubic_root(p[0], p[1], which)
    exact = np.stack([np.asarray(exact_gradient(a, b)) for a, b in np.asarray(ps)])
    np.testing.assert_allclose(np.asarray(jax.jit(jax.vmap(jax.grad(f)))(ps)), exact, rtol=EXACT_RTOL)
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.jacfwd(f))(ps)), exact, rtol=EXACT_RTOL)
    # vmap of the root itself, differentiated outside the vmap
    g = jax.jacrev(lambda b: jax.vmap(lambda a, b: cubic_root(a, b, which))(ps[:, 0], b))(ps[:, 1])
    np.testing.assert_allclose(np.asarray(g), np.diag(exact[:, 1]), rtol=EXACT_RTOL, atol=0)


def test_only_differentiated_parameters_count():
    """Symbolic-zero tangents are closed over: the residual is not differentiated in `a`.

    With ``a = 0`` under a square root, a zero tangent of `a` pushed through
    ``sqrt`` would give ``0 * inf = nan``; the derivative in `b` alone stays the
    closed form, in forward and reverse mode and under `vmap`."""
    def residual(x, p):
        a, b = p
        return x**3 + x + jnp.sqrt(a) - b

    def root(b, which):
        a = jnp.asarray(0.0)
        x, slope = cubic_newton(1.0, b)
        if which == "scalar":
            return implicit_scalar_root(residual, x, slope, (a, b))
        return implicit_root(residual, x, None if which == "vector_no_slope" else slope, (a, b))

    b = 5.0
    exact = float(exact_gradient(1.0, b)[1])
    for which in ("scalar", "vector", "vector_no_slope"):
        np.testing.assert_allclose(float(jax.grad(root)(b, which)), exact, rtol=EXACT_RTOL)
        np.testing.assert_allclose(float(jax.jvp(lambda b: root(b, which), (b,), (1.0,))[1]), exact,
                                   rtol=EXACT_RTOL)
    grads = jax.vmap(jax.grad(lambda b: root(b, "vector")))(jnp.array([b, 2.0]))
    np.testing.assert_allclose(np.asarray(grads), [exact, float(exact_gradient(1.0, 2.0)[1])],
                               rtol=EXACT_RTOL)


# ---- vector roots -------------------------------------------------------------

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
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.jacrev(root, 1), (0, None))(batch, c)),
                               np.asarray(jax.vmap(jax.jacrev(direct, 1), (0, None))(batch, c)),
                               rtol=EXACT_RTOL)


def coupled_residual(x, p):
    """``g = (x0^3 + a x0 - b, x1 - k x0)`` and ``J = dg/dx`` (a Newton residual).

    Closed form: ``x0`` is the cubic's root and ``x1 = k x0``, so
    ``dx1/dp = k dx0/dp + x0 e_k``."""
    a, b, k = p
    g = jnp.stack([x[0] ** 3 + a * x[0] - b, x[1] - k * x[0]])
    J = jnp.array([[3 * x[0] ** 2 + a, 0.0], [-k, 1.0]])
    return g, J


def coupled_exact(p):
    a, b, k = (float(v) for v in p)
    dx0 = np.append(np.asarray(exact_gradient(a, b)), 0.0)
    x0 = float(cubic_newton(a, b)[0])
    return np.stack([dx0, k * dx0 + np.array([0.0, 0.0, x0])])


@pytest.mark.parametrize("how", ["given", "from_residual"])
def test_vector_root_with_its_jacobian_and_a_custom_solve(how):
    """The Jacobian passed in, or returned by the residual (``with_jacobian``), solved
    by `solve_small` (the time integrator's closed-form 2x2 inverse)."""
    def root(p):
        x0, _ = cubic_newton(p[0], p[1])
        x = jnp.stack([x0, jax.lax.stop_gradient(p[2]) * x0])
        if how == "given":
            J = coupled_residual(x, jax.lax.stop_gradient(p))[1]
            return implicit_root(lambda x, p: coupled_residual(x, p)[0], x, J, (p[0], p[1], p[2]),
                                 solve=solve_small)
        return implicit_root(coupled_residual, x, None, (p[0], p[1], p[2]), solve=solve_small,
                             with_jacobian=True)

    p = jnp.array([2.0, 5.0, -1.5])
    exact = coupled_exact(p)
    np.testing.assert_allclose(np.asarray(jax.jacfwd(root)(p)), exact, rtol=EXACT_RTOL)
    np.testing.assert_allclose(np.asarray(jax.jacrev(root)(p)), exact, rtol=EXACT_RTOL)
    np.testing.assert_allclose(central_difference(root, p), exact, rtol=FD_RTOL)
    ps = jnp.stack([p, jnp.array([1.0, 0.5, 3.0])])
    exacts = np.stack([coupled_exact(q) for q in ps])
    np.testing.assert_allclose(np.asarray(jax.jit(jax.vmap(jax.jacfwd(root)))(ps)), exacts, rtol=EXACT_RTOL)
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.grad(lambda p: root(p)[1]))(ps)), exacts[:, 1],
                               rtol=EXACT_RTOL)


def test_with_jacobian_takes_no_jacobian_argument():
    with pytest.raises(ValueError, match="jacobian=None"):
        implicit_root(coupled_residual, jnp.zeros(2), jnp.eye(2), (1.0, 1.0, 1.0), with_jacobian=True)


def test_newton_solve_root_and_its_derivatives():
    """`newton_solve` (the integrator's Newton): the value is the loop's root, the
    derivatives the closed form, forward and reverse, and under `vmap`."""
    settings = NewtonSettings(rtol=jnp.asarray(1e-14), atol=jnp.asarray(0.0), max_iter=50)

    def root(p):
        return newton_solve(coupled_residual, jnp.ones(2), (p[0], p[1], p[2]), settings, jnp.zeros(2))

    p = jnp.array([2.0, 5.0, -1.5])
    x, ok, _, _ = root(p)
    assert bool(ok)
    np.testing.assert_allclose(np.asarray(coupled_residual(x, p)[0]), 0.0, atol=1e-13)
    exact = coupled_exact(p)
    f = lambda p: root(p)[0]
    np.testing.assert_allclose(np.asarray(jax.jacfwd(f)(p)), exact, rtol=EXACT_RTOL)
    np.testing.assert_allclose(np.asarray(jax.jacrev(f)(p)), exact, rtol=EXACT_RTOL)
    ps = jnp.stack([p, jnp.array([1.0, 0.5, 3.0])])
    exacts = np.stack([coupled_exact(q) for q in ps])
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.jacfwd(f))(ps)), exacts, rtol=EXACT_RTOL)


# ---- a client: the Black–Childs axial velocity ----------------------------------

# The paper's Table 1 seal and the fluid assumed in tests/test_seal.py (L, c vary).
BC_SEAL = dict(R=0.0453, dP=5e6, rho=800.0, nu=1.093e-6, speed=4000.0, z=0.1, n0=0.079, m0=-0.25)


def velocity(p):
    """``V(L, c)`` of `axial_velocity`, m/s."""
    s = BC_SEAL
    return axial_velocity(p[0], s["R"], p[1], s["dP"], s["rho"], s["nu"], s["speed"], s["z"],
                          s["n0"], s["m0"])


def test_axial_velocity_derivatives_match_finite_differences():
    """dV/dL and dV/dc (the implicit derivative of the velocity solve), forward and
    reverse, vs central differences; under `vmap` equal to a loop."""
    p = jnp.array([0.021, 0.15e-3])
    fd = central_difference(velocity, p)
    np.testing.assert_allclose(np.asarray(jax.jacfwd(velocity)(p)), fd, rtol=FD_RTOL)
    np.testing.assert_allclose(np.asarray(jax.grad(velocity)(p)), fd, rtol=FD_RTOL)
    ps = p[None] * jnp.array([[1.0], [1.3], [0.7]])
    loop = np.stack([np.asarray(jax.grad(velocity)(q)) for q in ps])
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.grad(velocity))(ps)), loop, rtol=EXACT_RTOL)
