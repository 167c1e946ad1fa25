"""Periodic unbalance response by shooting on the PDIM period map.

The synchronous response of period ``T = 2 pi / speed`` is a fixed point of the
period map ``P: y0 = (q0, q0') -> y(T)`` of the Newmark/PDIM integrator. Newton's
method solves ``R(y0) = P(y0) - y0 = 0`` with the Jacobian ``Phi - I``; the
monodromy matrix ``Phi = dP/dy0`` comes from `jax.jacfwd` through every step of
the `lax.scan` (the seal Newton solves carry implicit derivatives). The
problem is forced, not autonomous: no phase condition, no trivial multiplier.
Its eigenvalues are the Floquet multipliers, all ``2 ndof`` of them (the
paper's "44" is the DOF count; the state has 88).

Gradients of the orbit with respect to the model come from the implicit
function theorem, ``dy0/dp = -(Phi - I)^-1 dP/dp``, applied as one Newton
correction with a stopped Jacobian at the converged orbit.

References: the target paper §3 (shooting + Floquet); Seydel, *Practical
Bifurcation and Stability Analysis* (2010) ch. 7; REFERENCE.md §5.3.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._compile import compiled
from .._analysis.unbalance import unbalance_response
from .._checks import concrete
from .._integrate.newmark import initial_state
from .._integrate.time_response import integrate_period, integration_system

SHOOTING_OK, SHOOTING_NOT_CONVERGED, INTEGRATION_FAILED = 0, 1, 2
MESSAGES = {
    SHOOTING_OK: "converged",
    SHOOTING_NOT_CONVERGED: "shooting Newton did not converge within max_iter: raise max_iter, "
                            "loosen tol, or start closer (x0)",
    INTEGRATION_FAILED: "the time integration over one period failed (seal rub, seal Newton "
                        "failure or non-finite state): see TimeResponse for details",
}


class ShootingSettings(eqx.Module):
    """Numerical settings of the period map and the shooting Newton.

    - `steps_per_period`: Newmark steps per period ``T`` (static).
    - `tol`: shooting tolerance on the scaled residual
      ``max(|R_q| / max|q|, |R_qdot| / max|qdot|)``.
    - `max_iter`: shooting Newton iteration cap (static).
    - `newton_rtol`, `newton_atol` (m), `newton_max_iter`: the seal Newton of
      each PDIM step.
    """

    steps_per_period: int = eqx.field(static=True, default=256)
    tol: float = eqx.field(static=True, default=1e-10)
    max_iter: int = eqx.field(static=True, default=12)
    newton_rtol: float = eqx.field(static=True, default=1e-12)
    newton_atol: float = eqx.field(static=True, default=1e-16)
    newton_max_iter: int = eqx.field(static=True, default=30)


class PeriodicResponse(eqx.Module):
    """A synchronous periodic orbit and its Floquet multipliers.

    - `speed`: rad/s; `period`: s.
    - `x0`: (2 ndof,) state ``(q, q')`` at t = 0 on the orbit.
    - `monodromy`: (2 ndof, 2 ndof) ``dy(T)/dy(0)``.
    - `multipliers`: (2 ndof,) complex Floquet multipliers, by decreasing modulus.
    - `converged`: bool; `status`: 0 ok, 1 shooting not converged, 2 integration failed.
    - `residual`: scaled residual at `x0`; `iterations`: shooting iterations.
    """

    speed: Array
    period: Array
    x0: Array
    monodromy: Array
    multipliers: Array
    converged: Array
    status: Array
    residual: Array
    iterations: Array

    def message(self):
        return MESSAGES[int(self.status)]


def period_map(rotor, speed, unbalance, settings):
    """The map ``y0 -> (y(T), integration status code)`` at `speed` (rad/s)."""
    n = rotor.ndof
    dt = 2 * jnp.pi / speed / settings.steps_per_period
    system = integration_system(rotor, speed, dt, unbalance, newton_rtol=settings.newton_rtol,
                                newton_atol=settings.newton_atol,
                                newton_max_iter=settings.newton_max_iter)

    def P(y):
        s0 = initial_state(system.model, y[:n], y[n:], 0.0)
        sT, st = integrate_period(system, s0, 0.0, settings.steps_per_period)
        return jnp.concatenate([sT.q, sT.qdot]), st.code

    return P


def _scaled_residual(y, r, n):
    scale = lambda v: jnp.maximum(jnp.max(jnp.abs(v)), 1e-300)
    return jnp.maximum(jnp.max(jnp.abs(r[:n])) / scale(y[:n]), jnp.max(jnp.abs(r[n:])) / scale(y[n:]))


def _value_and_monodromy(P, y):
    jac, (yT, code) = jax.jacfwd(lambda v: (lambda out: (out[0], out))(P(v)), has_aux=True)(y)
    return yT, jac, code


def shoot(P, y0, n, tol, max_iter):
    """Newton on ``P(y) - y = 0`` from `y0`: ``(y, Phi, code, residual, iterations)``."""
    eye = jnp.eye(y0.shape[0])

    def body(c):
        y, yT, J, code, res, it = c
        y = y - jnp.linalg.solve(J - eye, yT - y)
        yT, J, code = _value_and_monodromy(P, y)
        return y, yT, J, code, _scaled_residual(y, yT - y, n), it + 1

    def cond(c):
        _, _, _, code, res, it = c
        return (it < max_iter) & (res > tol) & (code == 0)

    yT, J, code = _value_and_monodromy(P, y0)
    init = (y0, yT, J, code, _scaled_residual(y0, yT - y0, n), 0)
    y, yT, J, code, res, it = jax.lax.while_loop(cond, body, init)
    return y, J, code, res, it


def linear_guess(rotor, speed, unbalance):
    """``(q, q')`` at t = 0 of the linear steady-state unbalance response (seals linearised)."""
    Q = unbalance_response(rotor, jnp.atleast_1d(speed), unbalance=unbalance).response[0]
    return jnp.concatenate([jnp.real(Q), jnp.real(1j * speed * Q)])


def solve_orbit(rotor, speed, unbalance, settings, x0=None):
    """Converged orbit on a gradient-stopped model, then the implicit-function
    correction that gives `y` its exact first derivatives in `rotor` and `speed`.

    **Returns:** ``(y, Phi, status, residual, iterations, P)`` with ``Phi`` the
    (stopped) monodromy at ``y`` and ``P`` the differentiable period map.
    """
    n = rotor.ndof
    r0, w0 = jax.lax.stop_gradient(rotor), jax.lax.stop_gradient(speed)
    y0 = linear_guess(r0, w0, unbalance) if x0 is None else jax.lax.stop_gradient(x0)
    y, Phi, code, res, it = shoot(period_map(r0, w0, unbalance, settings), y0, n,
                                  settings.tol, settings.max_iter)
    y, Phi = jax.lax.stop_gradient(y), jax.lax.stop_gradient(Phi)
    status = jnp.where(code != 0, INTEGRATION_FAILED,
                       jnp.where(res <= settings.tol, SHOOTING_OK, SHOOTING_NOT_CONVERGED))
    P = period_map(rotor, speed, unbalance, settings)
    y = y - jnp.linalg.solve(Phi - jnp.eye(2 * n), P(y)[0] - y)
    return y, Phi, status, res, it, P


def sorted_multipliers(Phi):
    mu = jnp.linalg.eigvals(Phi)
    return mu[jnp.argsort(-jnp.abs(mu))]


@compiled
def _periodic(rotor, speed, unbalance, settings, x0):
    y, Phi, status, res, it, _ = solve_orbit(rotor, speed, unbalance, settings, x0)
    return PeriodicResponse(speed=speed, period=2 * jnp.pi / speed, x0=y, monodromy=Phi,
                            multipliers=sorted_multipliers(Phi), converged=status == SHOOTING_OK,
                            status=status, residual=res, iterations=it)


def periodic_response(rotor, speed, unbalance, *, settings=ShootingSettings(), x0=None,
                      throw=True) -> PeriodicResponse:
    """The synchronous periodic response at `speed` (rad/s) by shooting.

    **Arguments:**

    - `rotor`: a `Rotor` (seals act as nonlinear forces).
    - `speed`: spin, rad/s (> 0).
    - `unbalance`: sequence of `Unbalance`.
    - `settings`: `ShootingSettings` (steps per period, tolerances).
    - `x0`: optional (2 ndof,) initial guess; default the linear unbalance response.
    - `throw`: raise `RuntimeError` if shooting fails (outside jit/vmap only;
      under vmap pass ``throw=False`` and read `status`).

    **Returns:** `PeriodicResponse` (orbit start, monodromy, multipliers, status).
    """
    w = concrete(speed)
    if w is not None and not w > 0:
        raise ValueError(f"periodic_response: speed={float(w)} is invalid: the spin must be > 0 rad/s")
    res = _periodic(rotor, jnp.asarray(speed, dtype=float), tuple(unbalance), settings, x0)
    if throw and concrete(res.status) is not None and int(res.status) != SHOOTING_OK:
        raise RuntimeError(f"periodic_response at speed={float(speed)} rad/s: {res.message()} "
                           f"(residual {float(res.residual):.3g} after {int(res.iterations)} "
                           "iterations)")
    return res
