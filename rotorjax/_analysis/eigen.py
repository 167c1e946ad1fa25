"""Eigen-solvers behind `modal`: eigenvalues with exact first derivatives, and
right vectors of selected modes by inverse iteration on the quadratic pencil.

Why two paths: LAPACK ``geev`` costs about twice as much with right vectors as
without (accumulating the Schur vectors and back-substitution), and a Campbell
diagram needs the vectors of only the ``num_modes`` selected modes. Left vectors
are needed only for derivatives, so they are computed only in the JVP rules.
"""

import jax
import jax.numpy as jnp
import numpy as np

# Adjacent selected eigenvalues closer than this (relative) are one degenerate
# cluster (e.g. an isotropic rotor at rest); their vectors are made orthogonal so
# that they span the eigenspace instead of repeating one direction.
CLUSTER_RTOL = 1e-8
# Number of distinct right-hand sides cycled over the modes: adjacent members of
# a cluster of up to this many start from different vectors.
N_STARTS = 3


def eig_stopped(A):
    """``(lam, V, W = V^-1, A0)`` of ``A0 = stop_gradient(A)``."""
    A0 = jax.lax.stop_gradient(A)
    lam, V = jnp.linalg.eig(A0)
    return lam, V, jnp.linalg.inv(V), A0


def first_order(W, dA, V):
    """``w_k^H dA v_k`` for every k (``W = V^-1``): the eigenvalue change to first order."""
    return jnp.einsum("ki,ij,jk->k", W, dA.astype(V.dtype), V)


# The JVP rules below return as primal ``lam + first_order(W, A - A0, V)``: the
# same value, but first-order in ``A`` for an enclosing differentiation (a
# gradient through a function that itself calls `jax.jvp`, as the implicit
# corrections of critical_speeds and stability_threshold do).


@jax.custom_jvp
def eigvals_differentiable(A):
    """Eigenvalues of the real or complex square matrix `A`, LAPACK ``geev``
    without vectors; the JVP is the first-order perturbation formula (it solves
    for the right vectors and inverts them only when differentiated)."""
    return jnp.linalg.eigvals(A)


@eigvals_differentiable.defjvp
def _eigvals_jvp(primals, tangents):
    (A,), (dA,) = primals, tangents
    lam, V, W, A0 = eig_stopped(A)
    return lam + first_order(W, A - A0, V), first_order(W, dA, V)


@jax.custom_jvp
def eig_right(A):
    """Eigenvalues and right vectors of `A`; the eigenvalues carry exact first
    derivatives (perturbation formula), the vectors none (zero tangent)."""
    lam, V = jnp.linalg.eig(A)
    return lam, V


@eig_right.defjvp
def _eig_right_jvp(primals, tangents):
    (A,), (dA,) = primals, tangents
    lam, V, W, A0 = eig_stopped(A)
    return (lam + first_order(W, A - A0, V), V), (first_order(W, dA, V), jnp.zeros_like(V))


def _starts(n):
    """(N_STARTS, n) fixed, positive, quasi-random real start vectors."""
    alpha = np.sqrt(np.array([2.0, 3.0, 5.0, 7.0, 11.0]))[:N_STARTS, None]
    return jnp.asarray(0.5 + np.modf(alpha * np.arange(1, n + 1))[0])


def _unit(x):
    return x / jnp.linalg.norm(x, axis=-1, keepdims=True)


def pencil_vectors(M, D, K, lam):
    """Right null vectors ``x_k`` of ``Q_k = lam_k^2 M + lam_k D + K`` (no gradients).

    `lam` (m,) are eigenvalues of the pencil (as accurate as ``geev``'s); the
    vectors (m, n) have unit norm. Inverse iteration, as LAPACK's ``hsein``:
    the LU factors ``P Q = L U`` of the numerically singular ``Q`` give
    ``x = U^-1 b`` (``L^-1 P b`` is as arbitrary as ``b``), refined by one full
    solve ``Q x' = x``; exact zero pivots are replaced by a tiny one. Real start
    vectors keep the vectors of an undamped, non-gyroscopic problem real (planar
    modes), as ``geev`` does. Degenerate clusters: see `CLUSTER_RTOL`.
    """
    lam = jax.lax.stop_gradient(lam)
    M, D, K = (jax.lax.stop_gradient(a) for a in (M, D, K))
    m, n = lam.shape[0], M.shape[0]
    l = lam[:, None, None]
    Q = l**2 * M + l * D + K
    lu, _, perm = jax.lax.linalg.lu(Q)
    diag = jnp.diagonal(lu, axis1=-2, axis2=-1)
    tiny = jnp.finfo(float).eps * jnp.max(jnp.abs(lu), axis=(-2, -1), keepdims=True)[..., 0]
    lu = jnp.where(jnp.eye(n, dtype=bool), jnp.where(jnp.abs(diag) > 0, diag, tiny)[:, None, :], lu)
    upper = lambda b: jax.lax.linalg.triangular_solve(lu, b[..., None], left_side=True, lower=False)[..., 0]
    lower = lambda b: jax.lax.linalg.triangular_solve(lu, b[..., None], left_side=True, lower=True,
                                                      unit_diagonal=True)[..., 0]
    b = _starts(n)[jnp.arange(m) % N_STARTS].astype(Q.dtype)
    x = _unit(upper(b))
    x = _unit(upper(lower(jnp.take_along_axis(x, perm, axis=-1))))
    return _orthogonalise_clusters(lam, x)


def _orthogonalise_clusters(lam, x):
    """Make each vector orthogonal to its predecessor when their eigenvalues coincide."""
    prev = jnp.roll(x, 1, axis=0)
    close = jnp.abs(lam - jnp.roll(lam, 1)) <= CLUSTER_RTOL * jnp.abs(lam)
    close = close.at[0].set(False)
    proj = jnp.sum(jnp.conj(prev) * x, -1, keepdims=True) * prev
    return jnp.where(close[:, None], _unit(x - proj), x)
