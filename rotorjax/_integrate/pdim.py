"""Partitioned direct integration (PDIM): Newmark with Newton on the seal coordinates only.

Split ``q = (q1, q2)`` into the linear coordinates ``q1`` and the seal nodes'
(x, y), ``q2`` (n2 = 2 per seal). The Newmark step ``Kbar dq = Fbar + E2 F_s``
(incremental form, see `newmark`) is condensed exactly onto ``dq2``
(REFERENCE.md §5.2, the corrected statement of the paper's eq. 19-22)::

    P = Kbar11^-1 Kbar12                    (n1, n2)
    S = Kbar22 - Kbar21 P                   (n2, n2) Schur complement
    y = Kbar11^-1 Fbar1,  r = Fbar2 - Kbar21 y
    S dq2 - r - F_s(q2, q2'(q2), q2''(q2)) = 0    (Newton, n2 unknowns)
    dq1 = y - P dq2

``Kbar11`` is nonsymmetric (gyroscopic, circulatory and cross-coupled terms),
so it is LU-factorised, once per (rotor, speed, dt). The known-history load
``Fbar = f_{n+1} + H s_n`` is linear in the old state ``s_n`` and in
``(cos, sin)(speed t_{n+1})``, so ``y`` and ``r`` are pushed through the
factorisation once for the columns of ``H`` and of the force amplitude, when
the system is built: a step then costs one (ndof + n2, 3 ndof + 2) mat-vec,
the n2-unknown Newton and the Newmark updates; no triangular solves. This is the
same algebra as solving ``y = Kbar11^-1 Fbar1`` every step, applied to the
operators instead of the vectors. With no seal (n2 = 0) a step is a plain
linear Newmark step.

**References:** the target paper's §3 (Bai, Xu & Wang); REFERENCE.md §5.2.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np
from jax import Array

from .newmark import (LinearModel, NewmarkCoefficients, NewmarkState, NewtonSettings, StepInfo,
                      advance, effective_stiffness, history_operator, kinematics, newton_solve,
                      predictor, solve_small)
from .stepper import AbstractTimeStepper, max_iter_field, tolerance_field


class PDIMSystem(eqx.Module):
    """Everything a PDIM step needs, factorised once.

    - `model`: the `LinearModel` (matrices, unbalance, seals).
    - `coeffs`: `NewmarkCoefficients` for the step ``dt``.
    - `newton`: `NewtonSettings` of the seal solve.
    - `operator`: (ndof + n2, 3 ndof + 2) maps
      ``concat(q_n, q'_n, q''_n, cos(speed t_{n+1}), sin(speed t_{n+1}))`` to
      ``(E1 y, r)``.
    - `schur`: (n2, n2) the Schur complement ``S``, N/m.
    - `coupling`: (ndof, n2) ``E2 - E1 P``: ``dq = E1 y + coupling dq2``.
    """

    model: LinearModel
    coeffs: NewmarkCoefficients
    newton: NewtonSettings
    operator: Array
    schur: Array
    coupling: Array


# XLA:CPU hands a triangular solve with more than ~1000 matrix entries to its
# thread pool; on a loaded 2-core machine each such call then costs ~12 ms instead
# of ~10 us (measured with jax 0.8.3). The ~3 ndof load columns are therefore
# condensed in chunks below that size, which keeps the build at ~1 ms.
TRSM_CHUNK_ENTRIES = 512


def _lu_solve_columns(lu, X):
    """``Kbar11^-1 X`` for the (n1, m) `X`, in column chunks of at most TRSM_CHUNK_ENTRIES."""
    n, m = X.shape
    chunk = max(1, min(m, TRSM_CHUNK_ENTRIES // n))
    n_chunks = -(-m // chunk)
    blocks = jnp.pad(X, ((0, 0), (0, n_chunks * chunk - m))).reshape(n, n_chunks, chunk)
    Y = jax.lax.map(lambda b: jsl.lu_solve(lu, b), blocks.transpose(1, 0, 2))
    return Y.transpose(1, 0, 2).reshape(n, n_chunks * chunk)[:, :m]


def _partition(model):
    i2 = np.asarray(model.seal_dofs, dtype=int)
    i1 = np.setdiff1d(np.arange(model.ndof), i2)
    return i1, i2


def pdim_system(model, dt, newton) -> PDIMSystem:
    """Factorise the PDIM operators of `model` for step `dt` (s).

    **Arguments:** `model`: a `LinearModel`; `dt`: time step, s; `newton`:
    `NewtonSettings` for the seal coordinates.
    """
    c = NewmarkCoefficients(dt)
    Kb = effective_stiffness(model, c)
    i1, i2 = _partition(model)
    n, n2 = model.ndof, len(i2)
    lu = jsl.lu_factor(Kb[np.ix_(i1, i1)])
    P = _lu_solve_columns(lu, Kb[np.ix_(i1, i2)]) if n2 else jnp.zeros((len(i1), 0))
    K21 = Kb[np.ix_(i2, i1)]

    def condense(X):  # loads (ndof, m) -> (E1 y, r) stacked (ndof + n2, m)
        y = _lu_solve_columns(lu, X[i1])
        r = X[i2] - K21 @ y
        return jnp.concatenate([jnp.zeros((n, X.shape[1])).at[i1].set(y), r])

    columns = [history_operator(model, c), model.force_re[:, None], -model.force_im[:, None]]
    if model.force_static is not None:  # a constant load: one more column, times 1
        columns.append(model.force_static[:, None])
    loads = jnp.concatenate(columns, axis=1)
    coupling = jnp.zeros((n, n2)).at[i1].set(-P).at[i2].set(jnp.eye(n2))
    return PDIMSystem(model=model, coeffs=c, newton=newton, operator=condense(loads),
                      schur=Kb[np.ix_(i2, i2)] - K21 @ P, coupling=coupling)


def _seal_residual(d2, params):
    """``g = S dq2 - r - F_s`` and its Jacobian ``S - dF/dq - a1 dF/dq' - a0 dF/dq''``."""
    S, r, (q2n, qd2n, qdd2n), model, c = params
    q2 = q2n + d2
    qd2, qdd2 = kinematics(c, d2, qd2n, qdd2n)
    g = jnp.sum(S * d2, axis=1) - r - model.seal_force(q2, qd2, qdd2)  # fuses, unlike a dot
    J = S - model.seal_jacobian(q2, qd2, qdd2, 1.0, c.a1, c.a0)
    return g, J


def linear_info(model) -> StepInfo:
    """The `StepInfo` of a step without seals."""
    zero = jnp.zeros((), dtype=model.M.dtype)
    return StepInfo(converged=jnp.asarray(True), residual=zero, iterations=jnp.asarray(0),
                    eccentricity=zero, seal=jnp.asarray(0))


def seal_info(model, q2, converged, residual, iterations) -> StepInfo:
    """The `StepInfo` of a nonlinear step whose seal DOFs ended at `q2`."""
    ecc = model.eccentricity(q2)
    return StepInfo(converged=converged, residual=residual, iterations=iterations,
                    eccentricity=jnp.max(ecc), seal=jnp.argmax(ecc))


def _step(system: PDIMSystem, state: NewmarkState, t):
    """The PDIM step's pieces: ``(D, info, Y, r, old2, d2)`` with ``D`` the increment ``dq``."""
    m, c = system.model, system.coeffs
    w = m.speed * (t + c.dt)
    phase = [jnp.cos(w), jnp.sin(w)] + ([jnp.ones_like(w)] if m.force_static is not None else [])
    z = system.operator @ jnp.concatenate([*state, jnp.stack(phase)])
    Y, r = z[:m.ndof], z[m.ndof:]
    if not m.seal_dofs:
        return Y, linear_info(m), Y, r, None, None
    old2 = tuple(m.take_seal(v) for v in state)
    guess = predictor(c, old2[1], old2[2])
    d2, ok, res, it = newton_solve(_seal_residual, guess, (system.schur, r, old2, m, c),
                                   system.newton, offset=old2[0])
    info = seal_info(m, old2[0] + d2, ok, res, it)
    return Y + system.coupling @ d2, info, Y, r, old2, d2


def pdim_step_info(system: PDIMSystem, state: NewmarkState, t):
    """One PDIM step from time `t` (s) to ``t + dt``: ``(new state, StepInfo)``.

    Pure and traceable: it can be `jax.jacfwd`-ed (the seal Newton solve carries
    its implicit derivative, see `newton_solve`) and `jax.vmap`-ed.
    """
    D, info = _step(system, state, t)[:2]
    return advance(system.coeffs, state, D), info


def pdim_step_tangent(system: PDIMSystem, state: NewmarkState, t, X: NewmarkState):
    """A PDIM step and its tangent map: ``(new state, StepInfo, new X)``.

    `X` holds the derivatives of the state with respect to some k initial
    values (each field (ndof, k)); the step is linear in the old state except
    through the seal force, so the new derivatives are the condensed operator
    applied to `X` plus the seal Newton's implicit derivative,
    ``dd2 = J^-1 (dr + F_q dq2 + (a4 F_q' - a2 F_q'') dq2' + (a5 dt F_q' - a3 F_q'') dq2'')``
    with ``J = S - F_q - a1 F_q' - a0 F_q''`` at the converged step (the
    derivative of ``g = S d2 - r - F_s(q2_n + d2, q2'(d2), q2''(d2)) = 0``).
    This carries the monodromy matrix through the same scan as the orbit, with
    no automatic differentiation of the scan.
    """
    m, c = system.model, system.coeffs
    n = m.ndof
    D, info, _, _, old2, d2 = _step(system, state, t)
    # One product per block of the history columns: concatenating X into one (3 ndof, k) operand
    # first is a copy as costly as the product (measured: 1.3x the period's tangent scan).
    op = system.operator
    dZ = op[:, :n] @ X.q + op[:, n:2 * n] @ X.qdot + op[:, 2 * n:3 * n] @ X.qddot
    dD = dZ[:n]
    if m.seal_dofs:
        q2 = old2[0] + d2
        qd2, qdd2 = kinematics(c, d2, old2[1], old2[2])
        jq, jqd, jqdd = m.seal_jacobians(q2, qd2, qdd2)
        J = system.schur - (jq + c.a1 * jqd + c.a0 * jqdd)
        X2 = tuple(m.take_seal(x) for x in X)
        rhs = (dZ[n:] + jq @ X2[0] + (c.a4 * jqd - c.a2 * jqdd) @ X2[1]
               + (c.a5 * c.dt * jqd - c.a3 * jqdd) @ X2[2])
        dD = dD + system.coupling @ solve_small(J, rhs)
    return advance(c, state, D), info, advance(c, X, dD)


def pdim_step(system: PDIMSystem, state: NewmarkState, t) -> NewmarkState:
    """The PDIM step map ``state(t) -> state(t + dt)`` (see `pdim_step_info`)."""
    return pdim_step_info(system, state, t)[0]


class PDIM(AbstractTimeStepper):
    """The PDIM time-stepping strategy (the default of `time_response` and of shooting).

    **Arguments:** `rtol` (dimensionless), `atol` (m), `max_iter`: the seal Newton of each
    step stops when ``max|dq2| <= atol + rtol max|q2|`` within `max_iter` iterations; None
    (default) takes the policy of `rotorjax._infra.tolerances`: ``rtol = 1e-12``, ``atol = 1e-12 x``
    the smallest seal clearance, 30 iterations.

    **Raises:** `ValueError` for a negative or non-finite tolerance, or a `max_iter` that is
    not an integer >= 1.
    """

    rtol: float | None = tolerance_field()
    atol: float | None = tolerance_field()
    max_iter: int | None = max_iter_field()

    def build(self, model, dt, newton) -> PDIMSystem:
        return pdim_system(model, dt, newton)

    def step(self, system, state, t):
        return pdim_step_info(system, state, t)

    def step_tangent(self, system, state, t, X):
        return pdim_step_tangent(system, state, t, X)
