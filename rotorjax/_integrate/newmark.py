"""Newmark average-acceleration building blocks shared by PDIM and the monolithic reference.

Equation of motion of a rotor at a fixed spin ``speed`` (rad/s), seals applied
as nonlinear forces at their nodes (REFERENCE.md §5.1; the paper's eq. 14)::

    M q'' + C q' + K q = f(t) + E2 F_s(q2, q2', q2'')     q2 = E2^T q

with ``C = C + speed G`` and ``K = K + speed K_v`` (the hysteretic circulatory
term is dropped in the time domain, see `HYSTERETIC_SIGN`), ``f(t) = Re(F e^{i speed t})``
the forward-rotating unbalance force and ``E2`` the selection of the seal
nodes' (x, y) DOFs.

Newmark's average-acceleration rule (alpha = 1/4, delta = 1/2; second order,
unconditionally stable, no numerical damping; the paper's eq. 17-18)::

    q''_{n+1} = a0 (q_{n+1} - q_n) - a2 q'_n - a3 q''_n
    q'_{n+1}  = a1 (q_{n+1} - q_n) + a4 q'_n + a5 dt q''_n

turns each step into ``Kbar q_{n+1} = f_{n+1} + E2 F_s + known-history load``
with ``Kbar = K + a0 M + a1 C``. It is solved in incremental form for
``dq = q_{n+1} - q_n``::

    Kbar dq = f_{n+1} + E2 F_s + H s_n,   H = [-K, a2 M - a4 C, a3 M - a5 dt C]

with ``s_n = (q_n, q'_n, q''_n)``. The two forms are algebraically equal, but
the total form carries ``a0 M q_n ~ q_n / dt^2`` on both sides: its rounding,
``eps a0 M``, acts like a stiffness error of relative size ``eps / (w dt)^2``
and spoils the small-step results (1e-5 relative at dt ~ 1e-7 s and 100 rad/s).
The increment form has no such cancellation.

**References:** N. M. Newmark, J. Eng. Mech. Div. 85 (1959) 67-94; the target
paper's §3; REFERENCE.md §5.1.
"""

from typing import NamedTuple

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np
from jax import Array

from .._model.assembly import assemble
from .._model.dofs import translation_dofs
from .._elements.seal import BlackChildsSeal
from .._elements.unbalance import unbalance_amplitude
from .._infra.implicit import implicit_root

ALPHA = 0.25  # Newmark "beta": average acceleration
DELTA = 0.5  # Newmark "gamma": no numerical damping
# Hysteretic circulatory term in the time domain. A linear time-domain model
# cannot follow the rotating-frame whirl sign of each mode (see rotorjax.modal),
# and the paper's constant-coefficient form (eq. 9, sign -1) makes the
# turbopump's high-order FE modes grow (Floquet |mu| = 1.0005 at 2000 rad/s,
# a forward mode near 4.9e5 rad/s), which would put the onset speed at the
# bottom of any range. So time integration keeps the loss factor's cos(g_h)
# stiffness reduction and drops the circulatory sin(g_h) term (sign 0), like
# `unbalance_response`; for the paper's eta_h = 1.5e-4 its effect on the onset
# of the physical modes is below 0.1 % (compare `stability_threshold` with
# hysteretic="rotating_frame" and "none"); the package policy is in rotorjax._analysis.modal's docstring.
HYSTERETIC_SIGN = 0.0


class NewmarkState(NamedTuple):
    """The integrator state at one instant (each (ndof,), SI: m and rad)."""

    q: Array  # (ndof,) displacements
    qdot: Array  # (ndof,) velocities
    qddot: Array  # (ndof,) accelerations


class NewmarkCoefficients(eqx.Module):
    """The Newmark constants ``a0 .. a5`` for step `dt` (s); see the module docstring."""

    dt: Array
    a0: Array  # 1 / (alpha dt^2), 1/s^2
    a1: Array  # delta / (alpha dt), 1/s
    a2: Array  # 1 / (alpha dt), 1/s
    a3: Array  # 1 / (2 alpha) - 1
    a4: Array  # 1 - delta / alpha
    a5: Array  # 1 - delta / (2 alpha)

    def __init__(self, dt):
        dt = jnp.asarray(dt, dtype=float)
        self.dt = dt
        self.a0 = 1 / (ALPHA * dt**2)
        self.a1 = DELTA / (ALPHA * dt)
        self.a2 = 1 / (ALPHA * dt)
        self.a3 = jnp.asarray(1 / (2 * ALPHA) - 1)
        self.a4 = jnp.asarray(1 - DELTA / ALPHA)
        self.a5 = jnp.asarray(1 - DELTA / (2 * ALPHA))


class NewtonSettings(eqx.Module):
    """Newton stopping rule: ``max|dx| <= atol + rtol max|q|`` within `max_iter` iterations.

    ``dx`` is the Newton correction and ``q`` the new displacement of the
    unknowns (the seal DOFs for PDIM, all DOFs for the monolithic solve).

    - `rtol`: relative tolerance (dimensionless).
    - `atol`: absolute tolerance, m.
    - `max_iter`: iteration cap (static int).
    """

    rtol: Array
    atol: Array
    max_iter: int = eqx.field(static=True)


class StepInfo(NamedTuple):
    """What one step's nonlinear solve did (scalars)."""

    converged: Array  # bool: Newton met its tolerance
    residual: Array  # max |g| at the returned iterate, N
    iterations: Array  # int: Newton iterations (0 for a linear step)
    eccentricity: Array  # largest seal eccentricity ratio at the new state (0 without seals)
    seal: Array  # int: index of the seal with that eccentricity


class LinearModel(eqx.Module):
    """The linear rotor at one speed plus its seals as nonlinear forces.

    - `M`, `C`, `K`: (ndof, ndof) mass, damping ``C + speed G`` and stiffness
      ``K + speed K_v`` (no hysteretic circulatory term, see
      `HYSTERETIC_SIGN`); the seals are not in them.
    - `force_re`, `force_im`: (ndof,) unbalance amplitude ``F``, N, so that
      ``f(t) = force_re cos(speed t) - force_im sin(speed t)``.
    - `speed`: spin, rad/s.
    - `seals`: the rotor's nonlinear elements, its seals first
      (`AbstractNonlinearElement`: ``n``, ``force``, ``force_jacobians``,
      ``eccentricity``).
    - `seal_dofs`: (n2,) static global indices of the nonlinear nodes' (x, y),
      one pair per distinct node in order of first appearance (the "seal
      DOFs" of PDIM: every nonlinear element's node is treated like a seal's).
    - `slots`: static, for each element the index of its node's pair in
      `seal_dofs`.
    - `force_static`: (ndof,) a constant load, N (gravity's weight, static loads), or None
      (none: the default, and the programs without one are unchanged).
    """

    M: Array
    C: Array
    K: Array
    force_re: Array
    force_im: Array
    speed: Array
    seals: tuple
    seal_dofs: tuple = eqx.field(static=True)
    slots: tuple = eqx.field(static=True, default=())
    force_static: Array | None = None

    @property
    def ndof(self) -> int:
        return self.M.shape[0]

    def external_force(self, t):
        """Unbalance force plus the constant load (ndof,) at time `t` (s), N."""
        w = self.speed * t
        f = self.force_re * jnp.cos(w) - self.force_im * jnp.sin(w)
        return f if self.force_static is None else f + self.force_static

    def _slot_parts(self, q2, qd2, qdd2):
        return [_pair(k, q2, qd2, qdd2) for k in self.slots]

    @property
    def _one_per_node(self) -> bool:
        return self.slots == tuple(range(len(self.seals)))

    def seal_force(self, q2, qd2, qdd2):
        """Nonlinear forces (n2,) on the nonlinear DOFs, N, from their (n2,) motion (the forces of
        elements sharing a node add)."""
        parts = [s.force(*p, self.speed) for s, p in zip(self.seals, self._slot_parts(q2, qd2, qdd2))]
        if self._one_per_node:
            return jnp.concatenate(parts)
        out = jnp.zeros_like(q2)
        for k, f in zip(self.slots, parts):
            out = out.at[2 * k:2 * k + 2].add(f)
        return out

    def seal_jacobian(self, q2, qd2, qdd2, cq, cqd, cqdd):
        """``cq dF/dq + cqd dF/dq' + cqdd dF/dq''`` (n2, n2), block diagonal per node."""
        jq, jqd, jqdd = self.seal_jacobians(q2, qd2, qdd2)
        return cq * jq + cqd * jqd + cqdd * jqdd

    def seal_jacobians(self, q2, qd2, qdd2):
        """``(dF/dq, dF/dq', dF/dq'')``, each (n2, n2), block diagonal per node: every element's
        `force_jacobians` evaluated once."""
        blocks = [[None] * (len(self.seal_dofs) // 2) for _ in range(3)]
        for k, s, p in zip(self.slots, self.seals, self._slot_parts(q2, qd2, qdd2)):
            for out, b in zip(blocks, s.force_jacobians(*p, self.speed)):
                out[k] = b if out[k] is None else out[k] + b
        return tuple(jsl.block_diag(*b) for b in blocks)

    def take_seal(self, v):
        """The seal-DOF entries (n2,) of a DOF vector `v` (ndof,).

        A static slice when the seal DOFs are contiguous (one seal: x, y), which
        XLA fuses; a gather otherwise.
        """
        a, b = self.seal_dofs[0], self.seal_dofs[-1] + 1
        if self.seal_dofs == tuple(range(a, b)):
            return v[a:b]
        return v[np.asarray(self.seal_dofs)]

    def eccentricity(self, q2):
        """(n_elements,) fault measure of every nonlinear element (a seal's eccentricity ratio)
        from the nonlinear DOFs (n2,)."""
        return jnp.stack([s.eccentricity(q2[2 * k:2 * k + 2]) for k, s in zip(self.slots, self.seals)])


def _pair(i, *vectors):
    return tuple(v[2 * i:2 * i + 2] for v in vectors)


def _at_speed(seal, speed):
    """`seal` with speed-dependent coefficients frozen at `speed` (rad/s).

    The spin is constant during a run, so a `BlackChildsSeal` (whose every
    force call would re-solve Childs' axial-flow equation) is replaced once by
    the equal `MuszynskaSeal` from ``at_speed``; differentiable in the seal
    geometry and the speed.
    """
    return seal.at_speed(speed) if isinstance(seal, BlackChildsSeal) else seal


def nonlinear_nodes(rotor) -> list:
    """The distinct nodes of `rotor`'s nonlinear forces, in order of first appearance: the
    order of `LinearModel.seal_dofs` (one (x, y) pair per node)."""
    return list(dict.fromkeys(e.n for e in rotor.nonlinear_forces))


def linear_model(rotor, speed, unbalance=(), static_force=None) -> LinearModel:
    """The `LinearModel` of `rotor` at `speed` (rad/s) with `unbalance` (`Unbalance` sequence)
    and the constant load `static_force` ((ndof,), N, or None)."""
    mats = assemble(rotor, speed, include_seals=False)
    F = unbalance_amplitude(tuple(unbalance), rotor.ndof, mats.speed)
    elements = rotor.nonlinear_forces
    nodes = nonlinear_nodes(rotor)
    dofs = tuple(int(i) for n in nodes for i in translation_dofs(n))
    seals = tuple(_at_speed(s, mats.speed) for s in elements)
    return LinearModel(M=mats.M, C=mats.damping(), K=mats.stiffness(HYSTERETIC_SIGN),
                       force_re=jnp.real(F), force_im=jnp.imag(F), speed=mats.speed,
                       seals=seals, seal_dofs=dofs, slots=tuple(nodes.index(e.n) for e in elements),
                       force_static=static_force)


def effective_stiffness(model, c):
    """``Kbar = K + a0 M + a1 C`` (ndof, ndof)."""
    return model.K + c.a0 * model.M + c.a1 * model.C


def history_operator(model, c):
    """``H`` (ndof, 3 ndof): the incremental history load is ``H @ concat(q_n, q'_n, q''_n)``."""
    M, C = model.M, model.C
    return jnp.concatenate([-model.K, c.a2 * M - c.a4 * C, c.a3 * M - c.a5 * c.dt * C], axis=1)


def kinematics(c, dq, qdot, qddot):
    """``(q'_{n+1}, q''_{n+1})`` from the increment ``dq`` and the old rates (matching shapes)."""
    qddot_new = c.a0 * dq - c.a2 * qdot - c.a3 * qddot
    qdot_new = c.a1 * dq + c.a4 * qdot + c.a5 * c.dt * qddot
    return qdot_new, qddot_new


def advance(c, state, dq):
    """The new `NewmarkState` from the old one and the increment ``dq`` (ndof,)."""
    return NewmarkState(state.q + dq, *kinematics(c, dq, state.qdot, state.qddot))


def predictor(c, qdot, qddot):
    """Newton's starting increment ``dt q'_n + dt^2/2 q''_n``."""
    return c.dt * qdot + 0.5 * c.dt**2 * qddot


def _initial_equation(model, q0, qdot0, t0):
    """``(A, rhs, (F_q, F_q'))`` of the equation of motion at `t0` solved for ``q''``: ``A q'' = rhs``
    with ``A = M - E2 F_q'' E2^T``, and the seal Jacobians in ``q`` and ``q'`` (n2, n2; None
    without seals), all at ``q'' = 0``. Exact for the acceleration because seal forces are
    affine in it (the Muszynska fluid inertia ``m_f`` is constant), so none of the Jacobians
    depends on it."""
    rhs = model.external_force(t0) - model.C @ qdot0 - model.K @ q0
    A, jac = model.M, None
    if model.seal_dofs:
        i2 = np.asarray(model.seal_dofs)
        q2, qd2, z2 = q0[i2], qdot0[i2], jnp.zeros(len(i2))
        rhs = rhs.at[i2].add(model.seal_force(q2, qd2, z2))
        jq, jqd, jqdd = model.seal_jacobians(q2, qd2, z2)
        A, jac = A.at[np.ix_(i2, i2)].add(-jqdd), (jq, jqd)
    return A, rhs, jac


def initial_state(model, q0, qdot0, t0) -> NewmarkState:
    """The state at `t0` (s) with ``q''`` from the equation of motion.

    Solves ``M q'' - E2 F_s(q2, q2', q2'') = f(t0) - C q' - K q`` by one Newton
    step from ``q'' = 0``, which is exact because seal forces are affine in the
    acceleration (the Muszynska fluid inertia ``m_f`` is constant).
    """
    A, rhs, _ = _initial_equation(model, q0, qdot0, t0)
    return NewmarkState(q=q0, qdot=qdot0, qddot=jnp.linalg.solve(A, rhs))


def initial_state_tangent(model, q0, qdot0, t0):
    """`initial_state` and the derivative of its ``q''`` with respect to ``(q0, q0')``,
    ``(state, dq''/d(q0, q0'))`` with the second (ndof, 2 ndof).

    The equation of motion ``M q'' + C q' + K q - E2 F_s(q2, q2', q2'') = f(t0)`` gives
    ``A dq'' = -(K - E2 F_q E2^T) dq0 - (C - E2 F_q' E2^T) dq0'`` with ``A = M - E2 F_q'' E2^T``,
    the Jacobians at the initial state: one solve with ``A`` for the state and the 2 ndof columns.
    Written out rather than by `jax.jacfwd` of `initial_state`, whose tangent of ``A`` is an
    (ndof, ndof) array per column (2 ndof^3 numbers, the largest buffer of a batched shooting).
    """
    A, rhs, jac = _initial_equation(model, q0, qdot0, t0)
    dq, dqd = -model.K, -model.C
    if jac is not None:
        i2 = np.ix_(*(2 * [np.asarray(model.seal_dofs)]))
        dq, dqd = dq.at[i2].add(jac[0]), dqd.at[i2].add(jac[1])
    X = jnp.linalg.solve(A, jnp.concatenate([rhs[:, None], dq, dqd], axis=1))
    return NewmarkState(q=q0, qdot=qdot0, qddot=X[:, 0]), X[:, 1:]


def solve_small(J, g):
    """``J^-1 g``; closed form for 2x2 (one seal: the PDIM hot path), LU otherwise."""
    if J.shape == (2, 2):
        det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
        return jnp.stack([J[1, 1] * g[0] - J[0, 1] * g[1], J[0, 0] * g[1] - J[1, 0] * g[0]]) / det
    return jnp.linalg.solve(J, g)


def newton_solve(fun, x0, params, settings, offset):
    """Newton's method for ``g(x, params) = 0``, differentiated implicitly.

    The iteration is a `lax.while_loop` on gradient-stopped values; its
    derivative is not taken through the loop but from the implicit function
    theorem at the returned root, ``dx = -J^-1 (dg/dparams) dparams``
    (`rotorjax._infra.implicit.implicit_root`, ``J`` from the same evaluation of
    `fun` at the root and solved by `solve_small`), so `jax.jacfwd` (shooting's
    monodromy matrix) and reverse mode see the converged root and the primal
    costs nothing extra. The starting guess carries no derivative.

    **Arguments:**

    - `fun`: ``fun(x, params) -> (g, J)``, residual (n,) and Jacobian (n, n);
      a module-level function (it must not close over traced values).
    - `x0`: (n,) starting guess.
    - `params`: pytree of arrays the residual depends on.
    - `settings`: `NewtonSettings`.
    - `offset`: (n,) the tolerance scale is ``max|offset + x|`` (the unknown
      is an increment of ``offset``, e.g. ``q_{n+1} - q_n``).

    **Returns:** ``(x, converged, residual, iterations)``; `residual` is
    ``max|g|`` at the last iterate where ``g`` was evaluated (the one before
    `x`).
    """
    stopped = jax.lax.stop_gradient((settings.rtol, settings.atol, x0, params, offset))
    x, done, res, it = _newton(fun, settings.max_iter, *stopped)
    return implicit_root(fun, x, None, params, solve=solve_small, with_jacobian=True), done, res, it


def _newton(fun, max_iter, rtol, atol, x0, params, offset):
    def cond(carry):
        _, it, done, _ = carry
        return (it < max_iter) & ~done

    def body(carry):
        x, it, _, _ = carry
        g, J = fun(x, params)
        x_new = x - solve_small(J, g)
        done = jnp.max(jnp.abs(x_new - x)) <= atol + rtol * jnp.max(jnp.abs(offset + x_new))
        return x_new, it + 1, done, jnp.max(jnp.abs(g))

    init = (x0, jnp.asarray(0), jnp.asarray(False), jnp.zeros((), dtype=x0.dtype))
    x, it, done, res = jax.lax.while_loop(cond, body, init)
    return x, done, res, it
