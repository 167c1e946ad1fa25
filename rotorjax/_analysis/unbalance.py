"""Steady-state synchronous unbalance response."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._model.assembly import assemble
from .._infra.checks import check_speeds
from .._infra.compile import compiled
from .._elements.probe import check_probe_nodes
from .._elements.unbalance import Unbalance, check_unbalances, unbalance_amplitude
from .._infra.results import RESULTS, AbstractResults
from . import reduction as _reduction
from .._elements.journal_bearing import check_supports_here


class ForcedResponseResults(AbstractResults):
    """Steady harmonic response ``q(t) = Re(response[s] e^{i f t})`` at each speed.

    - `speeds`: (n_speeds,) rotor speeds, rad/s.
    - `frequencies`: (n_speeds,) excitation frequencies ``f``, rad/s (the speeds themselves for
      an unbalance or any synchronous response).
    - `response`: (n_speeds, n_dof) complex amplitudes, m and rad.
    - `error`: (n_speeds,) estimated error of `response` against the full model, relative to
      the peak ``max |response|`` over all speeds and DOFs (0 for the full model;
      `ModalReduction`).
    - `result`: `RESULTS.successful`, or `RESULTS.reduction_inaccurate` where an `error`
      exceeds `ModalReduction.rtol`.
    """

    speeds: Array
    frequencies: Array
    response: Array
    error: Array
    result: RESULTS

    def magnitude(self, dof):
        """|response| of one global DOF over speed."""
        return jnp.abs(self.response[:, dof])

    def phase(self, dof):
        """Phase angle (rad) of one global DOF over speed."""
        return jnp.angle(self.response[:, dof])

    def at(self, probe) -> "ProbeResponse":
        """The response read at `probe` (a `Probe`), as a vibration engineer reads it.

        **Raises:** `ValueError` if the probe's node is off the shaft.
        """
        check_probe_nodes((probe,), self.response.shape[-1] // 4, "ForcedResponseResults.at")
        a = self.response @ probe.direction(self.response.shape[-1]).astype(self.response.dtype)
        return ProbeResponse(speeds=self.speeds, frequencies=self.frequencies, amplitude=a, peak=jnp.abs(a),
                             peak_to_peak=2 * jnp.abs(a), phase=jnp.mod(-jnp.angle(a), 2 * jnp.pi), tag=probe.tag)


class ProbeResponse(eqx.Module):
    """A response read at a `Probe` (ROSS's ``data_magnitude`` / ``data_phase`` conventions).

    - `speeds`, `frequencies`: (n_speeds,) rad/s, as the response's.
    - `amplitude`: (n_speeds,) complex ``a = Q_x cos(angle) + Q_y sin(angle)``, m: the probe's
      signal is ``Re(a e^{i f t})``.
    - `peak`: (n_speeds,) ``|a|``, m (0-peak: ROSS's default amplitude).
    - `peak_to_peak`: (n_speeds,) ``2 |a|``, m (ROSS's ``"m pkpk"``).
    - `phase`: (n_speeds,) phase lag ``mod(-arg a, 2 pi)`` in ``[0, 2 pi)``, rad: the angle by
      which the signal's maximum lags ``f t = 0`` (ROSS's ``2 pi - mod(arg a, 2 pi)``, the same
      angle modulo ``2 pi``).
    - `tag`: the probe's tag.
    """

    speeds: Array
    frequencies: Array
    amplitude: Array
    peak: Array
    peak_to_peak: Array
    phase: Array
    tag: str = eqx.field(static=True)


def unbalance_response(rotor, speeds, node=None, magnitude=None, phase=0.0, unbalance=None,
                       reduction="auto"):
    """Steady-state response to rotating unbalance, all speeds at once.

    Solves ``(K_eff(w) - w^2 M + i w (C + w G)) Q = F(w)`` at each speed with a
    forward-rotating force ``F = m e w^2 e^{i phase} (1, -i)`` on (x, y) of
    `node`. Synchronous whirl is static in the rotating frame, so the internal
    damping forces of a forward circular orbit vanish and the hysteretic
    circulatory term is left out (``s = 0``; its loss factor only scales K).

    **Arguments:**

    - `rotor`: a `Rotor`.
    - `speeds`: (n_speeds,) rad/s.
    - `node`, `magnitude` (kg m), `phase` (rad): one unbalance; or
    - `unbalance`: a sequence of `Unbalance` (instead of node/magnitude/phase).
    - `reduction`: ``None`` solves the full model at each speed; a `ModalReduction` solves a
      pseudo-modal model (one basis, with static attachment vectors at the supports and the
      unbalance nodes) and corrects each response by the full model's residual, reporting
      the estimated error (`ForcedResponseResults.error`); ``"auto"`` (default): reduced for
      rotors of more than 120 DOFs.

    **Returns:** `ForcedResponseResults` with `response` of shape (n_speeds, n_dof).

    **Raises:** `ValueError` for non-finite or non-1-D `speeds`, a missing or
    bad unbalance (as `Unbalance`), or an unbalance node outside the rotor.
    """
    check_speeds(speeds, "unbalance_response")
    if unbalance is None:
        if node is None or magnitude is None:
            raise ValueError("unbalance_response: give node and magnitude, or unbalance=[Unbalance(...)]")
        unbalance = [Unbalance(node, magnitude, phase)]
    unbalance = check_unbalances(unbalance, rotor.n_nodes, "unbalance_response")
    reduction = _reduction.resolve(reduction, rotor, "unbalance_response")
    rotor = check_supports_here(rotor, speeds, "unbalance_response")
    return _unbalance_jit(rotor, jnp.atleast_1d(jnp.asarray(speeds, dtype=float)), tuple(unbalance), reduction)


# Undamped-mode vectors of a forced response's basis when ModalReduction.num_vectors is None.
FORCED_VECTORS = 24


def dynamic_stiffness(sm, frequency):
    """``Z = K_eff(speed) - f^2 M + i f (C + speed G)`` at excitation frequency `frequency` (rad/s)
    of `SystemMatrices` `sm` (full or reduced), the hysteretic circulatory term left out (``s = 0``:
    exact for synchronous whirl, the unbalance response's case; module `modal`'s policy)."""
    return sm.stiffness(0.0) - frequency**2 * sm.M + 1j * frequency * sm.damping()


def harmonic_core(rotor, speeds, frequencies, force, loaded, reduction=None):
    """Steady harmonic response ``Z(f; w) Q = F(w, f)`` at each (speed, frequency) pair.

    `force(w, f)` returns the (ndof, k) complex loads (``f(t) = Re(F e^{i f t})``); `loaded` is a
    tuple of objects with a ``node`` (the loaded nodes, for the reduced basis's attachment
    vectors). **Returns:** ``(response (n, ndof, k), error (n,), result)``, as
    `ForcedResponseResults`' fields.
    """
    if reduction is not None:
        return _reduced_response(rotor, speeds, frequencies, force, loaded, reduction)

    def one(w, f):
        return jnp.linalg.solve(dynamic_stiffness(assemble(rotor, w), f), force(w, f))

    response = jax.vmap(one)(speeds, frequencies)
    return response, jnp.zeros(speeds.shape), RESULTS.successful


def unbalance_response_core(rotor, speeds, unbalance, reduction=None) -> ForcedResponseResults:
    """`unbalance_response` as a traceable function (`unbalance` a tuple of `Unbalance`)."""
    force = lambda w, f: unbalance_amplitude(unbalance, rotor.ndof, w)[:, None]
    response, error, result = harmonic_core(rotor, speeds, speeds, force, unbalance, reduction)
    return ForcedResponseResults(speeds=speeds, frequencies=speeds, response=response[..., 0], error=error,
                                 result=result)


# Refinement steps of a reduced forced response (module `_reduced_response`).
REFINE_STEPS = 3


def _reduced_response(rotor, speeds, frequencies, force, loaded, reduction):
    """The response on the reduced model, refined against the full model.

    Galerkin response ``Q = V Z_r^-1 V^T F``, then `REFINE_STEPS` steps of residual
    refinement ``Q <- Q - (V Z_r^-1 V^T + K_c^-1) (Z Q - F)`` with the full model's ``Z``:
    the reduced solve corrects the retained modes, ``K_c^-1`` (the static flexibility of the
    modes left out, `ReducedModel.complement_flex`) the rest, which the basis leaves
    stiffness-dominated. The refinement carries no gradient (the Galerkin response does);
    the error is estimated, conservatively, by the size of the last step (the error of the
    iterate before it).
    """
    from .campbell import reference_speed  # local: campbell imports modal, which imports this

    nv = reduction.num_vectors or FORCED_VECTORS
    model = _reduction.build(rotor, reference_speed(speeds), nv, reduction.iterations, unbalance=loaded,
                             attachments=reduction.attachments, num_attachments=reduction.num_attachments)
    stopped = jax.lax.stop_gradient(rotor)
    V = model.V
    vmul = lambda A, x: A @ x.real + 1j * (A @ x.imag)

    def one(w, f):
        Z = dynamic_stiffness(model.at(rotor, w), f)
        F = force(w, f)
        Q = vmul(V, jnp.linalg.solve(Z, vmul(V.T, F)))
        lu = jax.scipy.linalg.lu_factor(jax.lax.stop_gradient(Z))
        lam, F0 = jnp.full(F.shape[1], 1j * f), jax.lax.stop_gradient(F)
        x, steps = jax.lax.stop_gradient(Q), []
        for _ in range(REFINE_STEPS):
            r = model.apply(stopped, w, lam, x, 0.0) - F0
            dx = vmul(V, jax.scipy.linalg.lu_solve(lu, vmul(V.T, r))) + model.complement_flex(r)
            x = x - dx
            steps.append(jnp.max(jnp.abs(dx)))
        return Q + jax.lax.stop_gradient(x - Q), jax.lax.stop_gradient(steps[-1])

    response, rest = jax.vmap(one)(speeds, frequencies)
    peak = jnp.max(jnp.abs(jax.lax.stop_gradient(response)))
    error = rest / peak
    result = RESULTS.where(jnp.any(~(error <= reduction.rtol)), RESULTS.reduction_inaccurate, RESULTS.successful)
    return response, error, result


_unbalance_jit = compiled(unbalance_response_core)
