"""Steady-state synchronous unbalance response."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._assembly import assemble
from .._checks import check_speeds, check_type, sequence
from .._compile import compiled
from .._elements.unbalance import Unbalance, unbalance_amplitude


class ForcedResponseResults(eqx.Module):
    """Synchronous response ``q(t) = Re(response[s] e^{i w t})`` at each speed.

    - `speeds`: (n_speeds,) rad/s.
    - `response`: (n_speeds, n_dof) complex amplitudes, m and rad.
    """

    speeds: Array
    response: Array

    def magnitude(self, dof):
        """|response| of one global DOF over speed."""
        return jnp.abs(self.response[:, dof])

    def phase(self, dof):
        """Phase angle (rad) of one global DOF over speed."""
        return jnp.angle(self.response[:, dof])


def unbalance_response(rotor, speeds, node=None, magnitude=None, phase=0.0, unbalance=None):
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

    **Returns:** `ForcedResponseResults` with `response` of shape (n_speeds, n_dof).

    **Raises:** `ValueError` for non-finite or non-1-D `speeds`, a missing or
    bad unbalance (as `Unbalance`), or an unbalance node outside the rotor.
    """
    check_speeds(speeds, "unbalance_response")
    if unbalance is None:
        if node is None or magnitude is None:
            raise ValueError("unbalance_response: give node and magnitude, or unbalance=[Unbalance(...)]")
        unbalance = [Unbalance(node, magnitude, phase)]
    unbalance = sequence(unbalance, "unbalance_response: unbalance")
    for j, u in enumerate(unbalance):
        check_type(u, Unbalance, f"unbalance_response: unbalance[{j}]", "pass Unbalance(node, magnitude, phase)")
        if u.node >= rotor.n_nodes:
            raise ValueError(f"Unbalance.node={u.node} is out of range: the rotor has nodes "
                             f"0..{rotor.n_nodes - 1}")
    return _unbalance_jit(rotor, jnp.atleast_1d(jnp.asarray(speeds, dtype=float)), tuple(unbalance))


def unbalance_response_core(rotor, speeds, unbalance) -> ForcedResponseResults:
    """`unbalance_response` as a traceable function (`unbalance` a tuple of `Unbalance`)."""

    def one(w):
        sm = assemble(rotor, w)
        Z = sm.stiffness(0.0) - w**2 * sm.M + 1j * w * sm.damping()
        return jnp.linalg.solve(Z, unbalance_amplitude(unbalance, rotor.ndof, w))

    return ForcedResponseResults(speeds=speeds, response=jax.vmap(one)(speeds))


_unbalance_jit = compiled(unbalance_response_core)
