"""Complex modal analysis of the linear rotor at one speed."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._assembly import assemble
from .._dofs import DOF_PER_NODE

HYSTERETIC = ("rotating_frame", "constant", "none")
# A node takes part in the whirl classification when its orbit is larger than
# this fraction of the mode's largest orbit (smaller ones are numerically noise).
WHIRL_NODE_THRESHOLD = 1e-6
FORWARD, MIXED, BACKWARD = 1, 0, -1


class ModalResults(eqx.Module):
    """Modes at one speed, ``num_modes`` of them, sorted by damped frequency.

    - `speed`: rotor speed, rad/s.
    - `evalues`: (num_modes,) complex eigenvalues ``lambda`` with Im > 0.
    - `wn`: (num_modes,) natural frequencies ``|lambda|``, rad/s.
    - `wd`: (num_modes,) damped frequencies ``Im lambda``, rad/s.
    - `damping_ratio`: (num_modes,) ``-Re lambda / |lambda|``.
    - `log_dec`: (num_modes,) logarithmic decrement ``-2 pi Re lambda / Im lambda``.
    - `whirl`: (num_modes,) int, +1 forward, -1 backward, 0 mixed.
    - `forward_fraction`: (num_modes,) share of the orbit energy whirling forward.
    - `mode_shapes`: (num_modes, ndof) complex displacement shapes, scaled so
      that the largest translation is 1 (real).
    - `valid`: (num_modes,) False where the rotor has fewer oscillatory modes.
    """

    speed: Array
    evalues: Array
    wn: Array
    wd: Array
    damping_ratio: Array
    log_dec: Array
    whirl: Array
    forward_fraction: Array
    mode_shapes: Array
    valid: Array

    def whirl_direction(self):
        """``whirl`` as strings ("Forward", "Backward", "Mixed"), ROSS style."""
        names = {FORWARD: "Forward", MIXED: "Mixed", BACKWARD: "Backward"}
        return [names[int(w)] for w in jax.device_get(self.whirl)]


def state_matrix(M, C, K):
    """First-order form ``x' = A x`` with ``x = (q, q')``."""
    n = M.shape[0]
    MinvK = jnp.linalg.solve(M, K)
    MinvC = jnp.linalg.solve(M, C)
    return jnp.block([[jnp.zeros((n, n)), jnp.eye(n)], [-MinvK, -MinvC]])


def eig_differentiable(A):
    """Eigenvalues, right vectors V and left vectors W = V^-1; the eigenvalues
    carry exact first derivatives.

    ``jnp.linalg.eig`` cannot differentiate eigenvectors, so the decomposition is
    computed without gradients and the eigenvalues are re-attached to ``A``
    through the first-order perturbation formula
    ``d lambda_k = w_k^H dA v_k / (w_k^H v_k)`` (left vectors ``W = V^-1``), which
    is exact for simple eigenvalues and works under grad, jacfwd and vmap.
    """
    A0 = jax.lax.stop_gradient(A)
    lam, V = jnp.linalg.eig(A0)
    W = jnp.linalg.inv(V)
    dA = (A - A0).astype(V.dtype)
    lam = lam + jnp.einsum("ki,ij,jk->k", W, dA, V)
    return lam, V, W


def whirl_measures(shapes):
    """Per mode: forward fraction and whirl code from the nodal (x, y) orbits.

    For ``q = Re(phi e^{i w t})`` a node's orbit is a forward circle of radius
    ``|phi_x + i phi_y|/2`` plus a backward one of ``|phi_x - i phi_y|/2``.
    """
    x = shapes[..., 0::DOF_PER_NODE]
    y = shapes[..., 1::DOF_PER_NODE]
    f = jnp.abs(x + 1j * y) ** 2
    b = jnp.abs(x - 1j * y) ** 2
    frac = jnp.sum(f, -1) / jnp.sum(f + b, -1)
    significant = (f + b) > WHIRL_NODE_THRESHOLD * jnp.max(f + b, -1, keepdims=True)
    all_fwd = jnp.all(jnp.where(significant, f > b, True), -1)
    all_bwd = jnp.all(jnp.where(significant, b > f, True), -1)
    whirl = jnp.where(all_fwd, FORWARD, jnp.where(all_bwd, BACKWARD, MIXED))
    return frac, whirl


def _normalise(shapes):
    n = shapes.shape[-1]
    trans = jnp.zeros(n, bool).at[0::DOF_PER_NODE].set(True).at[1::DOF_PER_NODE].set(True)
    mag = jnp.where(trans, jnp.abs(shapes), 0.0)
    k = jnp.argmax(mag, -1)
    ref = jnp.take_along_axis(shapes, k[..., None], -1)
    return shapes / ref


def _candidates(sm, hysteretic_sign):
    """All eigenpairs of one linear system, unsorted, with left vectors."""
    lam, V, W = eig_differentiable(state_matrix(sm.M, sm.damping(), sm.stiffness(hysteretic_sign)))
    n = sm.M.shape[0]
    shapes = _normalise(jax.lax.stop_gradient(V[:n].T))
    frac, whirl = whirl_measures(shapes)
    return lam, V, W, shapes, frac, whirl


def forward_projector(n_nodes):
    """(ndof, ndof) projector onto the forward-whirling part of a complex shape.

    Per node, ``0.5 [[1, i], [-i, 1]]`` on (x, y) and on (alpha, beta): it keeps
    ``(1, -i)`` (forward circular, ``x + i y`` rotating with ``e^{i w t}``) and
    removes ``(1, i)`` (backward); the slopes ``(beta, -alpha)`` follow (x, y).
    """
    block = 0.5 * jnp.array([[1, 1j], [-1j, 1]])
    node = jnp.zeros((4, 4), complex).at[:2, :2].set(block).at[2:, 2:].set(block)
    return jnp.kron(jnp.eye(n_nodes), node)


def _fast_forward_shift(sm, lam, V, W):
    """First-order eigenvalue shift turning the constant-form hysteretic term
    (``s = -1``, solved exactly) into ``s = +1`` for the forward-whirling part of
    modes with ``wd > speed``: ``d lambda = 2 w^H [0; M^-1 K_h P_f] v`` there,
    zero elsewhere (error O(eta_h^2))."""
    n = sm.M.shape[0]
    P_f = forward_projector(n // 4)
    B = jnp.linalg.solve(sm.M, sm.K_h).astype(V.dtype) @ P_f
    d = jnp.einsum("ki,ij,jk->k", W[:, n:], B, V[:n])
    fast = jax.lax.stop_gradient(lam.imag) > jax.lax.stop_gradient(sm.speed)
    return jnp.where(fast, 2 * d, 0.0)


def modal(rotor, speed=0.0, num_modes=12, hysteretic="rotating_frame") -> ModalResults:
    """Complex eigenvalues and modes of `rotor` spinning at `speed`.

    Solves ``(lambda^2 M + lambda (C + speed G) + K_eff) phi = 0`` in first-order
    form and keeps the eigenvalues with positive imaginary part, sorted by
    ``wd = Im lambda``; always exactly ``num_modes`` of them (``valid`` marks
    padding when fewer exist).

    Hysteretic damping (``eta_h``) acts in the rotating frame, so the sign of
    its circulatory term is the sign ``s`` of the whirl frequency seen there
    : ``sign(wd - speed)`` for forward whirl, ``-1``
    for backward whirl. Policies:

    - ``"rotating_frame"`` (default): each mode gets its own ``s``. The
      constant form (``s = -1``) is solved exactly (its circulatory term also
      splits degenerate isotropic pairs into circular forward/backward modes);
      then the forward-whirling part of each mode with ``wd > speed`` is given
      ``s = +1`` by an exact first-order eigenvalue shift (error O(eta_h^2),
      ~1e-8 relative for the paper's eta_h = 1.5e-4). Forward modes whirling
      faster than the spin are damped by ``eta_h``, as they are physically; the
      constant form below would make high-order FE modes look unstable.
    - ``"constant"``: the paper's constant-coefficient form (eq. 9), ``s = -1``
      for every mode, solved exactly (what a time integration sees).
    - ``"none"``: drop the circulatory hysteretic term.

    **Arguments:**

    - `rotor`: a `Rotor`.
    - `speed`: rotor speed, rad/s.
    - `num_modes`: number of modes returned (static).
    - `hysteretic`: one of the policies above.

    **Returns:** a `ModalResults`.
    """
    if hysteretic not in HYSTERETIC:
        raise ValueError(f"modal(hysteretic={hysteretic!r}) is invalid: use one of {HYSTERETIC}")
    sm = assemble(rotor, speed)
    rotating = hysteretic == "rotating_frame" and rotor.has_hysteretic_damping
    sign = 0.0 if hysteretic == "none" or not rotor.has_hysteretic_damping else -1.0
    lam, V, W, shapes, frac, whirl = _candidates(sm, sign)
    if rotating:
        lam = lam + _fast_forward_shift(sm, lam, V, W)
    return _select(lam, shapes, frac, whirl, jnp.ones(lam.shape, bool), sm.speed, num_modes)


def _select(lam, shapes, frac, whirl, ok, speed, num_modes):
    wd0 = jax.lax.stop_gradient(lam.imag)
    # Keep Im > 0; a tiny relative threshold drops real (overdamped/rigid) roots.
    keep = ok & (wd0 > 1e-9 * jnp.max(jnp.abs(jax.lax.stop_gradient(lam))))
    key = jnp.where(keep, wd0, jnp.inf)
    order = jnp.argsort(key)[:num_modes]
    valid = keep[order]
    lam = lam[order]
    wn = jnp.abs(lam)
    return ModalResults(
        speed=speed,
        evalues=lam,
        wn=wn,
        wd=lam.imag,
        damping_ratio=-lam.real / wn,
        log_dec=-2 * jnp.pi * lam.real / lam.imag,
        whirl=whirl[order],
        forward_fraction=frac[order],
        mode_shapes=shapes[order],
        valid=valid,
    )
