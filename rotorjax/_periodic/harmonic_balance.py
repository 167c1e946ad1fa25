"""Periodic unbalance response by harmonic balance, the linear coordinates condensed out.

The synchronous response of period ``T = 2 pi / speed`` is sought as a
truncated Fourier series of ``H`` harmonics of the spin,
``q(t) = Re sum_{k=0..H} Q_k e^{i k speed t}`` (``Q_0`` real). With the
linear rotor of `linear_model` (``M``, ``C`` incl. ``speed G``, ``K``; the
nonlinear elements are not in it) each harmonic obeys

    Z_k Q_k = F_k + E2 F_nl,k,     Z_k = K - (k speed)^2 M + i k speed C,

with ``F_1`` the unbalance amplitude (``f(t) = Re(F_1 e^{i speed t})``; no
other harmonic is forced) and ``F_nl,k`` the harmonics of the nonlinear forces
on the nonlinear nodes' (x, y) DOFs (``model.seal_dofs``, "2"; the others are
"1"). The linear coordinates are condensed out exactly, per harmonic:
``Q1_k = Z11^-1 (F1_k - Z12 Q2_k)``, which leaves

    R_k = S_k Q2_k - F~_k - F_nl,k(Q2) = 0,   S_k = Z22 - Z21 Z11^-1 Z12,
    F~_k = F2_k - Z21 Z11^-1 F1_k,

in the Fourier coefficients of the nonlinear DOFs only (``n2 (2H + 1)`` real
unknowns). ``F_nl,k`` comes from the alternating frequency/time scheme (AFT):
``q2, q2', q2''`` sampled at ``n_time`` equally spaced instants by
`jnp.fft.irfft` (velocities and accelerations from the ``i k speed`` factors,
so laws depending on ``q''``, the seal's fluid inertia, are exact), the forces
evaluated there, and their harmonics taken back by `jnp.fft.rfft`. Newton on
the exact Jacobian (`jax.jacfwd`; the system is small) solves ``R = 0``.

**Unknown layout** (real vector ``x``, length ``n2 (2H + 1)``)::

    x = [Q2_0 (n2,) | Re Q2_1 (n2,), Im Q2_1 (n2,) | ... | Re Q2_H, Im Q2_H]

with ``n2 = 2 x`` the number of distinct nonlinear nodes, in the order of
``model.seal_dofs`` (the nodes' first appearance in ``rotor.nonlinear_forces``).

**Residual scaling.** ``R`` (N) is divided by ``sigma = ||S_1||_F / sqrt(n2)
x l``: the typical entry of the condensed dynamic stiffness at the spin times
``l``, the smallest `length_scale` of the nonlinear elements (m). The scaled
residual is dimensionless: the force imbalance as a share of the force that
one length scale of motion takes through ``S_1``.

**Time samples (aliasing).** A law that is a polynomial of degree ``p`` in
``(q, q', q'')`` turns ``H`` harmonics into ``p H``; sampled at ``N`` points,
harmonic ``m`` aliases onto ``N - m``, so the retained harmonics ``k <= H``
are exact iff ``N > (p + 1) H``. The default ``N = 8 (H + 1)`` is exact for
polynomial laws up to degree 7 (cubic springs, the cubic terms of the seal
force), and for smooth non-polynomial laws (the Muszynska seal's
``(1 - e^2)^-n``) leaves only the alias of harmonics above ``7 H``. At least
``N = 2H + 1`` points are required (below, the harmonics alias onto each other
and the Jacobian is singular).

**Stability.** The Floquet multipliers are those of the reconstructed orbit:
the eigenvalues of the monodromy matrix of the PDIM/Newmark time integration
over one period started from the HB state ``x0 = (q(0), q'(0))``
(`shooting.monodromy_map` with ``steps_per_period`` steps; it carries the
Newmark discretisation error ``O((speed dt)^2)`` of that step count). This is
the "Floquet multipliers of the reconstructed orbit" option; Hill's method on
the full system would be a ``2 ndof (2H + 1)``-dimensional eigenproblem.

**Derivatives.** The orbit carries exact first derivatives in the rotor's
parameters, the unbalance and the speed by the implicit function theorem
(`rotorjax._infra.implicit.implicit_root` on ``R(x, speed) = 0``, Jacobian
``dR/dx`` at the root); the multipliers carry none.

**References:** Cameron & Griffin, J. Appl. Mech. 56 (1989) 149-154 (AFT);
Krack & Gross, *Harmonic Balance for Nonlinear Vibration Problems* (2019)
ch. 2-3; Nayfeh & Mook, *Nonlinear Oscillations* (1979) §4.1 (Duffing).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._infra.checks import check_speed, concrete, has_tracer
from .._infra.compile import compiled
from .._elements.nonlinear import AbstractNonlinearElement
from .._model.dofs import translation_dofs
from .._infra.implicit import implicit_root
from .._integrate.newmark import linear_model, nonlinear_nodes
from .._infra.results import RESULTS, AbstractResults, is_successful, messages, throw_if_failed, where
from .branch import AbstractBranchProblem
from .._integrate.pdim import PDIM
from .._integrate.stepper import AbstractTimeStepper, check_stepper
from .shooting import ShootingSettings, monodromy_map, sorted_multipliers

# Newton iterations that refine the sampled maximum of |q(t)| of `amplitude` (each doubles the
# correct digits; the grid maximum of AMPLITUDE_SAMPLES_PER_HARMONIC (H + 1) samples is within
# ~(pi / 32)^2 of the peak in phase^2, so three are plenty).
AMPLITUDE_REFINEMENTS = 3
AMPLITUDE_SAMPLES_PER_HARMONIC = 32


def default_n_time(harmonics: int) -> int:
    """The default number of AFT time samples, ``8 (H + 1)`` (see the module docstring)."""
    return 8 * (harmonics + 1)


class _Operators(eqx.Module):
    """The condensed linear operators at one speed (see the module docstring)."""

    model: object  # LinearModel
    S: Array  # (H + 1, n2, n2) complex Schur complements, N/m
    Ft: Array  # (H + 1, n2) complex condensed unbalance, N
    G: Array  # (H + 1, n1, n2 + 1) complex: Z11^-1 [Z12, F1_k]
    scale: Array  # sigma, N


class HarmonicBalanceProblem(AbstractBranchProblem):
    """Harmonic balance of one rotor and unbalance, as a branch problem for `continuation`.

    ``x`` is the real vector of the nonlinear DOFs' Fourier coefficients (layout
    in the module docstring); every method is a pure, `jax.jacfwd`-able JAX
    function of ``(x, speed)`` that assembles the linear rotor at `speed`
    itself (gyroscopics, speed-dependent bearings and seals).

    **Arguments:**

    - `rotor`: a `Rotor` with at least one seal or nonlinear element.
    - `unbalance`: sequence of `Unbalance`.
    - `harmonics`: ``H``, the highest harmonic of the spin kept (static int >= 1).
    - `n_time`: AFT time samples per period (static int >= 2H + 1; None:
      `default_n_time`, ``8 (H + 1)``).
    - `steps_per_period`: Newmark steps of the monodromy integration for the
      multipliers (static int >= 1).
    - `solver`: the time stepper of that integration (`PDIM()`, the default, or any
      `AbstractTimeStepper`, with its Newton settings).

    **Raises:** `ValueError` for a rotor without nonlinear elements, ``harmonics < 1``,
    ``n_time < 2 harmonics + 1`` or ``steps_per_period < 1``.
    """

    rotor: object
    unbalance: tuple
    harmonics: int = eqx.field(static=True)
    n_time: int = eqx.field(static=True)
    steps_per_period: int = eqx.field(static=True)
    solver: AbstractTimeStepper = eqx.field(static=True)

    def __init__(self, rotor, unbalance, harmonics=5, n_time=None, steps_per_period=256, solver=PDIM()):
        check_stepper(solver, "HarmonicBalanceProblem")
        if not rotor.nonlinear_forces:
            raise ValueError("HarmonicBalanceProblem.rotor has no seal or nonlinear element: "
                             "harmonic balance needs one; use unbalance_response for a linear rotor")
        if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 1:
            raise ValueError(f"harmonics={harmonics!r} is invalid: keep at least the synchronous "
                             "harmonic (an integer >= 1)")
        n_time = default_n_time(harmonics) if n_time is None else n_time
        if isinstance(n_time, bool) or not isinstance(n_time, int) or n_time < 2 * harmonics + 1:
            raise ValueError(f"n_time={n_time!r} is invalid for harmonics={harmonics}: the AFT needs "
                             f"at least 2*harmonics+1 = {2 * harmonics + 1} time samples (default "
                             f"{default_n_time(harmonics)}, exact for polynomial laws of degree <= 7)")
        if isinstance(steps_per_period, bool) or not isinstance(steps_per_period, int) \
                or steps_per_period < 1:
            raise ValueError(f"steps_per_period={steps_per_period!r} is invalid: the monodromy "
                             "integration needs an integer >= 1 of Newmark steps per period")
        self.rotor = rotor
        self.unbalance = tuple(unbalance)
        self.harmonics = harmonics
        self.n_time = n_time
        self.steps_per_period = steps_per_period
        self.solver = solver

    # ---- layout
    @property
    def nonlinear_dofs(self) -> tuple:
        """The (n2,) global DOF indices of the nonlinear nodes' (x, y), in ``x``'s order."""
        return tuple(int(i) for n in nonlinear_nodes(self.rotor) for i in translation_dofs(n))

    @property
    def size(self) -> int:
        return len(self.nonlinear_dofs) * (2 * self.harmonics + 1)

    def pack(self, Q2):
        """The unknown vector ``x`` (size,) from complex harmonics `Q2` (H + 1, n2), m
        (the imaginary part of ``Q2[0]`` is dropped)."""
        return jnp.concatenate([jnp.real(Q2[0]), jnp.stack([jnp.real(Q2[1:]), jnp.imag(Q2[1:])],
                                                             axis=1).reshape(-1)])

    def unpack(self, x):
        """The complex harmonics (H + 1, n2), m, of the unknown vector `x` (size,)."""
        n2 = len(self.nonlinear_dofs)
        ri = x[n2:].reshape(self.harmonics, 2, n2)
        return jnp.concatenate([x[None, :n2].astype(complex), (ri[:, 0] + 1j * ri[:, 1])])

    # ---- linear part
    def operators(self, speed) -> _Operators:
        """The condensed operators ``S_k``, ``F~_k``, ``Z11^-1 [Z12, F1_k]`` and ``sigma`` at `speed`."""
        model = linear_model(self.rotor, speed, self.unbalance)
        d2 = np.asarray(model.seal_dofs)
        d1 = np.setdiff1d(np.arange(model.ndof), d2)
        w = jnp.arange(self.harmonics + 1) * model.speed
        Z = (model.K[None] - (w**2)[:, None, None] * model.M[None]
             + 1j * w[:, None, None] * model.C[None])
        F = jnp.zeros((self.harmonics + 1, model.ndof), complex).at[1].set(
            model.force_re + 1j * model.force_im)
        Z11, Z12 = Z[:, d1][:, :, d1], Z[:, d1][:, :, d2]
        Z21, Z22 = Z[:, d2][:, :, d1], Z[:, d2][:, :, d2]
        G = jnp.linalg.solve(Z11, jnp.concatenate([Z12, F[:, d1, None]], axis=-1))
        S = Z22 - Z21 @ G[..., :-1]
        Ft = F[:, d2] - jnp.einsum("kij,kj->ki", Z21, G[..., -1])
        ell = jnp.min(jnp.stack([e.length_scale for e in model.seals]))
        scale = jnp.sqrt(jnp.sum(jnp.abs(S[1]) ** 2) / d2.size) * ell
        return _Operators(model=model, S=S, Ft=Ft, G=G, scale=scale)

    def coefficients(self, ops, x):
        """The full-DOF complex harmonics (H + 1, ndof), m, of orbit `x` (``Q1`` reconstructed)."""
        Q2 = self.unpack(x)
        Q1 = ops.G[..., -1] - jnp.einsum("kij,kj->ki", ops.G[..., :-1], Q2)
        d2 = np.asarray(ops.model.seal_dofs)
        d1 = np.setdiff1d(np.arange(ops.model.ndof), d2)
        Q = jnp.zeros((self.harmonics + 1, ops.model.ndof), complex)
        return Q.at[:, d1].set(Q1).at[:, d2].set(Q2)

    # ---- AFT
    def samples(self, Q, speed):
        """``(q, q', q'')``, each (n_time, m), at ``t_j = j T / n_time`` from harmonics `Q` (H + 1, m)."""
        N = self.n_time
        k = jnp.arange(self.harmonics + 1)
        weight = jnp.where(k == 0, N, N / 2)[:, None]
        pad = jnp.zeros((N // 2 + 1 - (self.harmonics + 1), Q.shape[1]), complex)
        ik = (1j * k * speed)[:, None]

        def series(c):
            return jnp.fft.irfft(jnp.concatenate([weight * c, pad]), n=N, axis=0)

        return series(Q), series(ik * Q), series(ik**2 * Q)

    def nonlinear_harmonics(self, ops, Q2):
        """``F_nl,k`` (H + 1, n2), N, by AFT, and the elements' fault measures (n_time, n_el)."""
        q, qd, qdd = self.samples(Q2, ops.model.speed)
        f = jax.vmap(ops.model.seal_force)(q, qd, qdd)
        c = jnp.fft.rfft(f, axis=0)[: self.harmonics + 1]
        k = jnp.arange(self.harmonics + 1)[:, None]
        return jnp.where(k == 0, 1.0, 2.0) * c / self.n_time, jax.vmap(ops.model.eccentricity)(q)

    def residual_at(self, ops, x):
        """The scaled residual (size,) at the operators `ops` of one speed."""
        Q2 = self.unpack(x)
        Fnl, _ = self.nonlinear_harmonics(ops, Q2)
        R = jnp.einsum("kij,kj->ki", ops.S, Q2) - ops.Ft - Fnl
        return self.pack(R) / ops.scale

    # ---- AbstractBranchProblem
    def residual(self, x, speed):
        return self.residual_at(self.operators(speed), x)

    def initial(self, speed):
        """The linear response at harmonic 1, the nonlinear elements linearised about their rest
        positions (`AbstractNonlinearElement.rest_position`: the centre, or a loaded journal
        bearing's equilibrium), which are the static term."""
        ops = self.operators(speed)
        n2 = len(ops.model.seal_dofs)
        w = ops.model.speed
        Zl = jnp.zeros((n2, n2), complex)
        Q0 = jnp.zeros(n2, complex)
        for slot, e in zip(ops.model.slots, ops.model.seals):
            Ke, Ce, Me = e.matrices(w)
            Zl = Zl.at[2 * slot:2 * slot + 2, 2 * slot:2 * slot + 2].add(Ke - w**2 * Me + 1j * w * Ce)
            if type(e).rest_position is not AbstractNonlinearElement.rest_position:
                Q0 = Q0.at[2 * slot:2 * slot + 2].add(e.rest_position(w))
        Q2 = jnp.zeros((self.harmonics + 1, n2), complex).at[1].set(
            jnp.linalg.solve(ops.S[1] + Zl, ops.Ft[1])).at[0].set(Q0)
        return self.pack(Q2)

    def state_of(self, Q, speed):
        """``(q(0), q'(0))`` (2 ndof,) of the harmonics `Q` (H + 1, ndof)."""
        k = jnp.arange(self.harmonics + 1)[:, None]
        return jnp.concatenate([jnp.real(jnp.sum(Q, axis=0)),
                                jnp.real(jnp.sum(1j * k * speed * Q, axis=0))])

    def state(self, x, speed):
        return self.state_of(self.coefficients(self.operators(speed), x), speed)

    def monodromy(self, y0, speed):
        """``(Phi, result)``: the monodromy (of `solver`'s steps) over one period from state `y0` and the
        integration's `RESULTS` item."""
        settings = ShootingSettings(steps_per_period=self.steps_per_period, solver=self.solver)
        _, Phi, fault = monodromy_map(self.rotor, speed, self.unbalance, settings)(y0)
        return Phi, fault

    def multipliers(self, x, speed):
        Phi, fault = self.monodromy(self.state(x, speed), speed)
        return jnp.where(is_successful(fault), sorted_multipliers(Phi), jnp.nan)

    def amplitude(self, x, speed, node):
        return peak_radius(self.coefficients(self.operators(speed), x), node)


def peak_radius(Q, node):
    """``max_t sqrt(x(t)^2 + y(t)^2)`` of `node` (static int) from the harmonics `Q` (H + 1, ndof), m.

    The grid maximum of ``r^2`` is refined by `AMPLITUDE_REFINEMENTS` Newton
    steps on ``d r^2 / d theta = 0`` (a step is taken only where ``r^2`` is
    concave; a circular whirl needs none). The peak phase is gradient-stopped:
    at a stationary point the derivative of the maximum is that of ``r^2`` at
    the fixed phase (envelope theorem).
    """
    ix, iy = (int(i) for i in translation_dofs(node))
    XY = jax.lax.stop_gradient(Q[:, jnp.array([ix, iy])])
    k = jnp.arange(Q.shape[0])

    def derivs(theta):
        e = jnp.exp(1j * k * theta)
        v = [jnp.real(jnp.sum(((1j * k) ** p * e)[:, None] * XY, axis=0)) for p in (0, 1, 2)]
        return jnp.sum(v[0] * v[1]) * 2, 2 * jnp.sum(v[1] ** 2 + v[0] * v[2])

    n = AMPLITUDE_SAMPLES_PER_HARMONIC * Q.shape[0]
    grid = 2 * jnp.pi * jnp.arange(n) / n
    r2 = jnp.sum(jnp.real(jnp.exp(1j * k[None, :] * grid[:, None]) @ XY) ** 2, axis=1)
    theta = grid[jnp.argmax(r2)]
    for _ in range(AMPLITUDE_REFINEMENTS):
        d1, d2 = derivs(theta)
        concave = d2 < 0
        step = jnp.where(concave, -d1 / jnp.where(concave, d2, -1.0), 0.0)
        theta = theta + jnp.clip(step, -2 * jnp.pi / n, 2 * jnp.pi / n)
    e = jnp.exp(1j * k * jax.lax.stop_gradient(theta))
    x = jnp.real(jnp.sum(e * Q[:, ix]))
    y = jnp.real(jnp.sum(e * Q[:, iy]))
    return jnp.sqrt(x**2 + y**2)


_peak_radius_jit = compiled(peak_radius)


class HarmonicBalanceResults(AbstractResults):
    """A synchronous periodic orbit by harmonic balance, and its Floquet multipliers.

    - `speed`: spin, rad/s; `harmonics`: ``H`` (static).
    - `coefficients`: (H + 1, ndof) complex full-DOF harmonics, m:
      ``q(t) = Re sum_k Q_k e^{i k speed t}`` (differentiable, by the IFT).
    - `unknowns`: (n2 (2H + 1),) the HB unknown vector (module docstring; pass
      it as `x0` at a nearby speed).
    - `x0`: (2 ndof,) state ``(q, q')`` at t = 0 (m, m/s; differentiable).
    - `multipliers`: (2 ndof,) complex Floquet multipliers of the reconstructed
      orbit, by decreasing modulus (NaN where `result` is
      `RESULTS.stability_failed` or ``stability=False``).
    - `stable`: bool, ``max |mu| < 1``.
    - `residual`: the largest scaled residual at the solution; `iterations`:
      Newton steps taken; `max_eccentricity`: the largest fault measure of the
      nonlinear elements over the sampled period.
    - `result`: a `RESULTS` item: `RESULTS.successful`, `RESULTS.hb_not_converged`,
      `RESULTS.eccentricity_exceeded` (on the orbit), `RESULTS.hb_nonfinite` or
      `RESULTS.stability_failed` (the monodromy integration); `success` reads it and
      `message()` says what to change.
    """

    speed: Array
    coefficients: Array
    unknowns: Array
    x0: Array
    multipliers: Array
    stable: Array
    residual: Array
    iterations: Array
    max_eccentricity: Array
    result: RESULTS
    harmonics: int = eqx.field(static=True)

    @property
    def period(self):
        return 2 * jnp.pi / self.speed

    def message(self):
        """What happened and what to change (str; a list for a batched result)."""
        return messages(self.result)

    def orbit(self, node, n_points=256):
        """``(t, x, y)``, each (n_points,): one period of the whirl of `node`, s and m."""
        t = self.period * jnp.arange(n_points) / n_points
        e = jnp.exp(1j * jnp.arange(self.harmonics + 1)[None, :] * self.speed * t[:, None])
        ix, iy = (int(i) for i in translation_dofs(node))
        return t, jnp.real(e @ self.coefficients[:, ix]), jnp.real(e @ self.coefficients[:, iy])

    def amplitude(self, node):
        """The largest radial displacement of `node` over the period, m (differentiable)."""
        return _peak_radius_jit(self.coefficients, node)


def newton(f, x0, tol, max_iter):
    """Newton on ``f(x) = 0`` from `x0` with ``jax.jacfwd``: ``(x, J, max|f|, steps)``.

    The first pass evaluates ``f(x0)`` without a step, so ``f`` is traced once;
    ``J`` is the Jacobian at the returned ``x``. Stops at ``max|f| <= tol``,
    after `max_iter` steps (traced), or at a non-finite residual.
    """
    m = x0.shape[0]

    def body(c):
        x, r, J, res, it = c
        x = jnp.where(it == 0, x, x - jnp.linalg.solve(J, r))
        r, J = f(x), jax.jacfwd(f)(x)
        return x, r, J, jnp.max(jnp.abs(r)), it + 1

    def cond(c):
        _, _, _, res, it = c
        return (it == 0) | ((it <= max_iter) & (res > tol) & jnp.isfinite(res))

    init = (x0, x0, jnp.zeros((m, m)), jnp.asarray(jnp.inf), jnp.asarray(0))
    x, _, J, res, it = jax.lax.while_loop(cond, body, init)
    return x, J, res, it - 1


@compiled
def _solve(problem, speed, x0, tol, max_iter, stability):
    """Newton, result, multipliers and the orbit on gradient-stopped values (one compiled
    program; the orbit without derivatives)."""
    ops = problem.operators(speed)
    x0 = problem.initial(speed) if x0 is None else x0
    x, J, res, it = newton(lambda v: problem.residual_at(ops, v), x0, tol, max_iter)
    _, ecc = problem.nonlinear_harmonics(ops, problem.unpack(x))
    ecc = jnp.max(ecc)
    finite = jnp.all(jnp.isfinite(x)) & jnp.isfinite(res)
    result = where(~finite, RESULTS.hb_nonfinite, where(
        res > tol, RESULTS.hb_not_converged,
        where(ecc >= 1, RESULTS.eccentricity_exceeded, RESULTS.successful)))
    Q = problem.coefficients(ops, x)
    y0 = problem.state_of(Q, speed)
    if stability:
        Phi, fault = problem.monodromy(y0, speed)
        mu = jnp.where(is_successful(fault), sorted_multipliers(Phi), jnp.nan)
        result = where(is_successful(result) & ~is_successful(fault), RESULTS.stability_failed, result)
    else:
        mu = jnp.full(2 * problem.rotor.ndof, jnp.nan, complex)
    return x, J, res, it, ecc, result, mu, Q, y0


def _hb_residual(x, params):
    problem, speed = params
    return problem.residual(x, speed)


@compiled
def _finish(problem, speed, x, J):
    """The orbit with its implicit-function derivatives: ``(x, coefficients, x0)``."""
    x = implicit_root(_hb_residual, x, J, (problem, speed))
    Q = problem.coefficients(problem.operators(speed), x)
    return x, Q, problem.state_of(Q, speed)


def harmonic_balance(rotor, speed, unbalance, *, harmonics=5, n_time=None, x0=None, tol=1e-10,
                     max_iter=30, steps_per_period=256, stability=True,
                     throw=True) -> HarmonicBalanceResults:
    """The synchronous periodic response at `speed` by harmonic balance (AFT, linear DOFs condensed).

    See the module docstring for the formulation, the unknown layout, the
    residual scaling, the aliasing rule for `n_time` and the stability method.
    Compiled once per rotor structure, `harmonics`, `n_time`,
    `steps_per_period`, `stability` and whether `x0` is given; a new speed,
    parameter value, `tol` or `max_iter` does not retrace.

    **Arguments:**

    - `rotor`: a `Rotor` with at least one seal or nonlinear element.
    - `speed`: spin, rad/s (> 0); the period is ``2 pi / speed``.
    - `unbalance`: sequence of `Unbalance`.
    - `harmonics`: ``H``, harmonics of the spin kept (int >= 1; 0 is the static term).
    - `n_time`: AFT samples per period (int >= 2H + 1; default ``8 (H + 1)``).
    - `x0`: optional starting unknown vector (n2 (2H + 1),), m (layout in the
      module docstring; `HarmonicBalanceProblem.pack` builds one from complex
      harmonics, `HarmonicBalanceResults.unknowns` is one); default the linear
      response at harmonic 1 with the nonlinear elements linearised.
    - `tol`: Newton tolerance on the largest scaled residual (dimensionless, > 0).
    - `max_iter`: Newton step cap (int >= 0).
    - `steps_per_period`: Newmark steps of the monodromy integration for the
      Floquet multipliers (int >= 1).
    - `stability`: compute the multipliers (the one-period monodromy
      integration dominates the cost; False leaves them NaN).
    - `throw`: raise `RuntimeError` unless `result` is `RESULTS.successful`,
      inside `jax.jit` too. Under `jax.vmap` one failing lane raises for the
      whole batch: pass ``throw=False`` there and inspect `result` per lane.

    **Returns:** `HarmonicBalanceResults`.

    **Raises:** `ValueError` for ``speed <= 0``, ``harmonics < 1``, ``n_time < 2H + 1``,
    ``tol <= 0``, ``max_iter < 0``, a bad `steps_per_period`, an `x0` of the wrong
    shape or a rotor without nonlinear elements; `RuntimeError` (``throw=True``)
    when the result is not successful.
    """
    check_speed(speed, "harmonic_balance", positive=True)
    t = concrete(tol)
    if t is not None and not (t.shape == () and float(t) > 0):
        raise ValueError(f"harmonic_balance: tol={tol!r} is invalid: pass a residual tolerance > 0")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 0:
        raise ValueError(f"harmonic_balance: max_iter={max_iter!r} is invalid: pass an integer >= 0")
    problem = HarmonicBalanceProblem(rotor, unbalance, harmonics, n_time, steps_per_period)
    if x0 is not None and jnp.shape(x0) != (problem.size,):
        raise ValueError(f"harmonic_balance: x0 has shape {jnp.shape(x0)}: it must be the unknown "
                         f"vector of shape ({problem.size},) = n2 (2 harmonics + 1) (see "
                         "HarmonicBalanceProblem.pack)")
    speed = jnp.asarray(speed, dtype=float)
    stopped = jax.lax.stop_gradient((problem, speed))
    x, J, res, it, ecc, result, mu, Q, y0 = _solve(
        *stopped, None if x0 is None else jax.lax.stop_gradient(jnp.asarray(x0, dtype=float)),
        jnp.asarray(tol, dtype=float), jnp.asarray(max_iter), bool(stability))
    if has_tracer((problem, speed)):
        # Under jax.grad / jacfwd / jit / vmap: the orbit again, carrying its IFT derivatives
        # (a plain call has nothing to differentiate and skips this second program).
        x, Q, y0 = _finish(problem, speed, x, J)
    out = HarmonicBalanceResults(speed=speed, coefficients=Q, unknowns=x, x0=y0, multipliers=mu,
                                 stable=jnp.max(jnp.abs(mu)) < 1, residual=res, iterations=it,
                                 max_eccentricity=ecc, result=result, harmonics=harmonics)
    return throw_if_failed(out, result, throw, lambda: (
        f"harmonic_balance at speed={float(speed)} rad/s: {out.message()} (scaled residual "
        f"{float(res):.3g} after {int(it)} Newton steps, max eccentricity {float(ecc):.3g})"))
