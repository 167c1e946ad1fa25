"""Periodic unbalance response by shooting on the period map of a time stepper.

The synchronous response of period ``T = 2 pi / speed`` is a fixed point of the
period map ``P: y0 = (q0, q0') -> y(T)`` of the Newmark integrator (the time stepper of
``ShootingSettings.solver``: `PDIM` by default, or `MonolithicNewmark`, or any
`AbstractTimeStepper`). Newton's method solves ``R(y0) = P(y0) - y0 = 0`` with the Jacobian
``Phi - I``. The monodromy matrix ``Phi = dP/dy0`` is carried through the same `lax.scan` as
the orbit by the stepper's own tangent map (`AbstractTimeStepper.step_tangent`; for PDIM the
condensed linear operator plus the seal Newton's implicit derivative,
`pdim.pdim_step_tangent`), so no automatic differentiation of the scan is compiled (it equals `jax.jacfwd` of
the period map to round-off; a test checks it). The problem is forced, not
autonomous: no phase condition, no trivial multiplier. Its eigenvalues are the
Floquet multipliers, all ``2 ndof`` of them (the paper's "44" is the DOF count;
the state has 88).

Gradients of the orbit with respect to the model and the speed come from the
implicit function theorem, ``dy0/dp = -(Phi - I)^-1 dP/dp``
(`rotorjax._infra.implicit.implicit_root`): the plain call does no extra work.

References: the target paper §3 (shooting + Floquet); Seydel, *Practical
Bifurcation and Stability Analysis* (2010) ch. 7; REFERENCE.md §5.3.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._infra.compile import compiled
from .._analysis.unbalance import unbalance_response_core
from .._infra.checks import check_speed
from .._infra.implicit import implicit_root
from .._integrate.newmark import NewmarkState, initial_state, initial_state_tangent
from .._integrate.pdim import PDIM
from .._integrate.stepper import AbstractTimeStepper, check_stepper
from .._integrate.time_response import (_initial_record, _unpack, advance_guarded, integrate_period,
                                        integration_system)
from .._infra.results import RESULTS, AbstractResults, is_successful, throw_if_failed, where
from .._elements.nonlinear import AbstractNonlinearElement
from .._model.dofs import translation_dofs
from .._integrate.time_response import integrate_saved
from .branch import AbstractBranchProblem


class ShootingSettings(eqx.Module):
    """Numerical settings of the period map and the shooting Newton.

    - `steps_per_period`: Newmark steps per period ``T`` (static).
    - `tol`: shooting tolerance on the scaled residual
      ``max(|R_q| / max|q|, |R_qdot| / max|qdot|)``.
    - `max_iter`: shooting Newton iteration cap (static).
    - `solver`: the time stepper of the period integration, holding the Newton settings of
      each step (static): `PDIM()` (default), `MonolithicNewmark()` or any
      `AbstractTimeStepper`; e.g. ``solver=PDIM(rtol=1e-10)``. Shooting calls its
      `step_tangent` for the monodromy.
    """

    steps_per_period: int = eqx.field(static=True, default=256)
    tol: float = eqx.field(static=True, default=1e-10)
    max_iter: int = eqx.field(static=True, default=12)
    solver: AbstractTimeStepper = eqx.field(static=True, default=PDIM())

    def __check_init__(self):
        check_stepper(self.solver, "ShootingSettings")


class PeriodicResults(AbstractResults):
    """A synchronous periodic orbit and its Floquet multipliers.

    - `speed`: rad/s; `period`: s.
    - `x0`: (2 ndof,) state ``(q, q')`` at t = 0 on the orbit (differentiable
      in the model and the speed, by the implicit function theorem).
    - `monodromy`: (2 ndof, 2 ndof) ``dy(T)/dy(0)`` (no derivatives).
    - `multipliers`: (2 ndof,) complex Floquet multipliers, by decreasing modulus.
    - `converged`: bool; `result`: a `RESULTS` item: `RESULTS.successful`,
      `RESULTS.shooting_not_converged` or `RESULTS.integration_failed`;
      `success` and `message()` read it.
    - `residual`: scaled residual at `x0`; `iterations`: shooting iterations.
    """

    speed: Array
    period: Array
    x0: Array
    monodromy: Array
    multipliers: Array
    converged: Array
    result: RESULTS
    residual: Array
    iterations: Array


def _system(rotor, speed, unbalance, settings):
    dt = 2 * jnp.pi / speed / settings.steps_per_period
    return integration_system(rotor, speed, dt, unbalance, solver=settings.solver)


def period_map(rotor, speed, unbalance, settings):
    """The map ``y0 -> (y(T), integration result)`` at `speed` (rad/s): the result is a
    `RESULTS` item (`IntegrationFault.result`)."""
    n = rotor.ndof
    system = _system(rotor, speed, unbalance, settings)

    def P(y):
        s0 = initial_state(system.model, y[:n], y[n:], 0.0)
        sT, st = integrate_period(system, s0, 0.0, settings.steps_per_period, settings.solver)
        return jnp.concatenate([sT.q, sT.qdot]), st.result

    return P


def monodromy_map(rotor, speed, unbalance, settings):
    """The map ``y0 -> (y(T), Phi = dy(T)/dy0, integration result)`` at `speed`.

    One `lax.scan` carries the state and its (ndof, 2 ndof) derivatives (the stepper's
    `AbstractTimeStepper.step_tangent`); faults are recorded and both are frozen after
    one by the guarded step of `time_response` (`advance_guarded`).
    """
    n = rotor.ndof
    system = _system(rotor, speed, unbalance, settings)

    def step(system, state_and_tangents, t):
        state, X = state_and_tangents
        new, info, X = settings.solver.step_tangent(system, state, t, X)
        return (new, X), info

    def F(y):
        s0, dqdd = initial_state_tangent(system.model, y[:n], y[n:], 0.0)
        eye = jnp.eye(2 * n)
        X0 = NewmarkState(q=eye[:n], qdot=eye[n:], qddot=dqdd)
        carry = ((s0, X0), *_initial_record(system.model, s0, 0.0))
        ((sT, XT), ints, floats), _ = jax.lax.scan(
            lambda c, k: (advance_guarded(step, system, 0.0, c, k), None), carry,
            jnp.arange(settings.steps_per_period))
        Phi = jnp.concatenate([XT.q, XT.qdot])
        return jnp.concatenate([sT.q, sT.qdot]), Phi, _unpack(system.model, ints, floats).result

    return F


def _scaled_residual(y, r, n):
    scale = lambda v: jnp.maximum(jnp.max(jnp.abs(v)), 1e-300)
    return jnp.maximum(jnp.max(jnp.abs(r[:n])) / scale(y[:n]), jnp.max(jnp.abs(r[n:])) / scale(y[n:]))


def shoot(F, y0, n, tol, max_iter):
    """Newton on ``P(y) - y = 0`` from `y0`: ``(y, Phi, integration result, residual, iterations)``.

    `F` is a `monodromy_map`; ``Phi`` is the monodromy at the returned ``y``.
    The first pass of the loop evaluates ``F(y0)`` without a step, so the
    period map is traced and compiled once.
    """
    m = y0.shape[0]
    eye = jnp.eye(m)

    def body(c):
        y, yT, J, fault, res, it = c
        y = jnp.where(it == 0, y, y - jnp.linalg.solve(J - eye, yT - y))
        yT, J, fault = F(y)
        return y, yT, J, fault, _scaled_residual(y, yT - y, n), it + 1

    def cond(c):
        _, _, _, fault, res, it = c
        return (it == 0) | ((it <= max_iter) & (res > tol) & is_successful(fault))

    init = (y0, y0, jnp.zeros((m, m)), RESULTS.successful, jnp.asarray(jnp.inf), jnp.asarray(0))
    y, yT, J, fault, res, it = jax.lax.while_loop(cond, body, init)
    return y, J, fault, res, it - 1


def linear_guess(rotor, speed, unbalance):
    """``(q, q')`` at t = 0 of the linear steady-state unbalance response (seals linearised),
    about the nonlinear elements' rest positions (a loaded journal bearing's equilibrium: the
    linearisation point of `matrices`; elements that keep the default centre add nothing)."""
    Q = unbalance_response_core(rotor, jnp.atleast_1d(speed), tuple(unbalance)).response[0]
    q = jnp.real(Q)
    for e in rotor.nonlinear_forces:
        if type(e).rest_position is not AbstractNonlinearElement.rest_position:
            q = q.at[translation_dofs(e.n)].add(e.rest_position(speed))
    return jnp.concatenate([q, jnp.real(1j * speed * Q)])


def shoot_orbit(rotor, speed, unbalance, settings, x0=None):
    """Shooting on gradient-stopped values: ``(y, Phi, result, residual, iterations)``,
    from `x0` or, by default, the linear unbalance response."""
    n = rotor.ndof
    r0, w0 = jax.lax.stop_gradient((rotor, speed))
    y0 = linear_guess(r0, w0, unbalance) if x0 is None else jax.lax.stop_gradient(x0)
    y, Phi, fault, res, it = shoot(monodromy_map(r0, w0, unbalance, settings), y0, n,
                                   settings.tol, settings.max_iter)
    result = where(~is_successful(fault), RESULTS.integration_failed,
                   where(res <= settings.tol, RESULTS.successful, RESULTS.shooting_not_converged))
    return y, Phi, result, res, it


def _orbit_residual(y, params):
    rotor, speed, unbalance, settings = params
    return period_map(rotor, speed, unbalance, settings)(y)[0] - y


def differentiable_orbit(rotor, speed, unbalance, settings, y, Phi, residual=_orbit_residual):
    """The converged orbit `y` (monodromy `Phi` there) with its implicit-function
    derivatives in `rotor`, `speed` and `unbalance`: `implicit_root` of
    ``P(y) - y = 0`` with the Jacobian ``Phi - I``; a plain call costs nothing
    and a derivative one forward pass of ``P``."""
    return implicit_root(residual, y, Phi - jnp.eye(Phi.shape[0]), (rotor, speed, unbalance, settings))


def solve_orbit(rotor, speed, unbalance, settings, x0=None):
    """`shoot_orbit`, then `differentiable_orbit`: the orbit with exact first
    derivatives in `rotor` and `speed`.

    **Returns:** ``(y, Phi, result, residual, iterations)`` with ``Phi`` the
    (stopped) monodromy at ``y``.
    """
    y, Phi, result, res, it = shoot_orbit(rotor, speed, unbalance, settings, x0)
    return differentiable_orbit(rotor, speed, unbalance, settings, y, Phi), Phi, result, res, it


def sorted_multipliers(Phi):
    mu = jnp.linalg.eigvals(Phi)
    return mu[jnp.argsort(-jnp.abs(mu))]


@compiled
def _periodic(rotor, speed, unbalance, settings, x0):
    y, Phi, result, res, it = shoot_orbit(rotor, speed, unbalance, settings, x0)
    return PeriodicResults(speed=speed, period=2 * jnp.pi / speed, x0=y, monodromy=Phi,
                           multipliers=sorted_multipliers(Phi), converged=is_successful(result),
                           result=result, residual=res, iterations=it)


def _orbit(rotor, speed, unbalance, settings, x0):
    """`_periodic` on gradient-stopped values (one compiled program, also under `jax.grad`), then
    the orbit's implicit-function derivative (its residual compiled on its own)."""
    res = _periodic(*jax.lax.stop_gradient((rotor, speed, unbalance)), settings, jax.lax.stop_gradient(x0))
    y = differentiable_orbit(rotor, speed, unbalance, settings, res.x0, res.monodromy, _orbit_residual_jit)
    return eqx.tree_at(lambda r: r.x0, res, y)


def periodic_response(rotor, speed, unbalance, *, settings=ShootingSettings(), x0=None,
                      throw=True) -> PeriodicResults:
    """The synchronous periodic response at `speed` (rad/s) by shooting.

    **Arguments:**

    - `rotor`: a `Rotor` (seals act as nonlinear forces).
    - `speed`: spin, rad/s (> 0).
    - `unbalance`: sequence of `Unbalance`.
    - `settings`: `ShootingSettings` (steps per period, tolerances).
    - `x0`: optional (2 ndof,) initial guess; default the linear unbalance response.
    - `throw`: raise `RuntimeError` if shooting fails, inside `jax.jit` too.
      Under `jax.vmap` one failing lane raises for the whole batch: pass
      ``throw=False`` there and inspect `result` per lane.

    **Returns:** `PeriodicResults` (orbit start, monodromy, multipliers, result).
    """
    check_speed(speed, "periodic_response", positive=True)
    res = _orbit(rotor, jnp.asarray(speed, dtype=float), tuple(unbalance), settings, x0)
    return throw_if_failed(res, res.result, throw, lambda: (
        f"periodic_response at speed={float(speed)} rad/s: {res.message()} (residual "
        f"{float(res.residual):.3g} after {int(res.iterations)} iterations)"))


_orbit_residual_jit = compiled(_orbit_residual)


# ---- the shooting corrector of `continuation` (beside the shooting it poses)


class ShootingProblem(AbstractBranchProblem):
    """Shooting on the period map of a time stepper (``settings.solver``) as an `AbstractBranchProblem`.

    The unknown is ``x = (q, q' / speed)`` at t = 0 (2 ndof,), both halves in
    the units of ``q`` (m, rad), so the arclength is balanced between
    displacements and velocities. ``R(x, speed) = (q(T) - q, q'(T) / speed -
    q' / speed)`` with ``(q(T), q'(T))`` the period map (`shooting.period_map`).

    ``R_x = S^-1 Phi S - I`` (``S = diag(I, speed I)``, ``Phi`` the monodromy
    of the tangent scan `shooting.monodromy_map`: no automatic differentiation
    of the scan in ``x``); ``R_speed`` is exact, by forward-mode `jax.jvp` of
    the period map in the speed (the period ``2 pi / speed``, the forcing and
    the speed-dependent matrices all move). `amplitude` integrates one period
    with every step saved (`time_response.integrate_saved`).

    **Arguments:** `rotor` (a `Rotor`), `unbalance` (sequence of `Unbalance`),
    `settings` (`ShootingSettings`; its `tol` and `max_iter` are not used here:
    the continuation's corrector has its own).
    """

    rotor: object
    unbalance: tuple
    settings: ShootingSettings

    def __init__(self, rotor, unbalance, settings=ShootingSettings()):
        self.rotor = rotor
        self.unbalance = tuple(unbalance)
        self.settings = settings

    @property
    def size(self) -> int:
        return 2 * self.rotor.ndof

    def state(self, x, speed):
        n = self.rotor.ndof
        return jnp.concatenate([x[:n], speed * x[n:]])

    def _reduce(self, y, speed):
        n = self.rotor.ndof
        return jnp.concatenate([y[:n], y[n:] / speed])

    def residual(self, x, speed):
        yT, _ = period_map(self.rotor, speed, self.unbalance, self.settings)(self.state(x, speed))
        return self._reduce(yT, speed) - x

    def linearise(self, x, speed):
        """``(R, R_x, R_speed, integration result)`` at ``(x, speed)``: one tangent scan and one
        forward-mode scan in the speed."""
        n = self.rotor.ndof
        yT, Phi, fault = monodromy_map(self.rotor, speed, self.unbalance, self.settings)(self.state(x, speed))
        s = jnp.concatenate([jnp.ones(n), jnp.full(n, speed)])
        R_x = Phi * s[None, :] / s[:, None] - jnp.eye(2 * n)
        _, R_w = jax.jvp(lambda w: self.residual(x, w), (speed,), (jnp.ones_like(speed),))
        return self._reduce(yT, speed) - x, R_x, R_w, fault

    def multipliers_at(self, x, speed, R_x):
        """The eigenvalues of ``R_x + I = S^-1 Phi S``: the monodromy's, no second scan."""
        del x, speed
        return _sorted(jnp.linalg.eigvals(R_x + jnp.eye(R_x.shape[0])))

    def initial(self, speed):
        return self._reduce(linear_guess(self.rotor, speed, self.unbalance), speed)

    def multipliers(self, x, speed):
        _, Phi, _ = monodromy_map(self.rotor, speed, self.unbalance, self.settings)(self.state(x, speed))
        return _sorted(jnp.linalg.eigvals(Phi))

    def amplitude(self, x, speed, node):
        n, N = self.rotor.ndof, self.settings.steps_per_period
        system = _system(self.rotor, speed, self.unbalance, self.settings)
        y = self.state(x, speed)
        _, _, (q, _) = integrate_saved(self.settings.solver, system, initial_state(system.model, y[:n], y[n:], 0.0),
                                       0.0, N, 1)
        d = translation_dofs(node)
        return jnp.max(jnp.hypot(q[:, d[0]], q[:, d[1]]))


def _sorted(mu):
    return mu[jnp.argsort(-jnp.abs(mu))]
