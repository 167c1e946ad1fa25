"""Complex modal analysis of the linear rotor at one speed, and the hysteretic-damping policy.

**The hysteretic policy** (one for the whole package; `HYSTERETIC` lists it).
A shaft's hysteretic loss factor ``eta_h`` gives a stiffness ``cos(g_h) K``
and a circulatory term ``-s sin(g_h) K_c`` (``rotorjax._elements.shaft``).
The loss is rate-independent and acts in the rotating frame, so its sign
``s`` is the sign of the whirl frequency seen there, which differs from mode
to mode and is zero for synchronous whirl. An analysis that takes a
``hysteretic`` argument accepts:

- ``"rotating_frame"`` (`HYSTERETIC_DEFAULT`): each mode gets its own ``s``
  (the constant form solved exactly, then an exact first-order shift of the
  forward modes faster than the spin to ``s = +1``; see `modal`);
- ``"constant"``: ``s = -1`` for every mode, the paper's constant-coefficient
  form (eq. 9), what a linear time-domain model with that term would see;
- ``"none"``: ``s = 0``, the circulatory term dropped (``cos(g_h) K`` stays).

Defaults, and why they differ:

- `modal`, `campbell`, `stability_threshold`, `floquet`: ``"rotating_frame"``
  (physical for every mode; the ``"constant"`` form makes high-order FE forward
  modes look unstable). In `floquet` it only picks the frequency branch of the
  critical multiplier, which an ``O(eta_h)`` shift cannot change.
- `critical_speeds`: ``"none"``. A critical speed is a root of ``wd_k(w) = w``;
  there the mode whirls synchronously, its deflection is frozen in the rotating
  frame and ``s`` is zero, so the physical hysteretic contribution at the root
  is nil. ``"rotating_frame"`` would reach that limit only through a sign flip
  of ``s`` exactly at the root (``wd - speed`` changes sign there), a jump in
  ``wd_k(w) - w`` that Newton cannot converge across. Only this circulatory
  term is dropped: viscous (bearing, internal ``eta_v``, Rayleigh) damping
  stays in ``wd``, so the critical speed is the damped synchronous crossing,
  not the undamped one.
- `unbalance_response`: ``s = 0``, fixed (not an argument): the synchronous
  forced orbit is static in the rotating frame, for the same reason.
- The time domain (`time_response`, `periodic_response`, `onset_speed`,
  `harmonic_balance`, `continuation`): ``s = 0``, fixed
  (`rotorjax._integrate.newmark.HYSTERETIC_SIGN`): a linear time-domain model
  cannot follow each mode's rotating-frame sign, and the constant form makes
  the turbopump's high-order modes grow, which would put the onset at the
  bottom of any range; the effect of ``s`` on the physical modes' onset is
  below 0.1 % for the paper's ``eta_h = 1.5e-4``.

With ``eta_h = 0`` (every element) the three policies coincide.
"""

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._model.assembly import assemble
from .._infra.checks import check_num_modes, check_speed, concrete
from .._infra.compile import compiled
from .._model.dofs import DOF_PER_NODE
from .._infra.results import RESULTS
from . import reduction as _reduction
from .reduction import forward_projector
from .eigen import eig_right, eig_stopped, eigvals_differentiable, first_order, pencil_vectors
from .._elements.journal_bearing import check_supports_here

HYSTERETIC = ("rotating_frame", "constant", "none")  # the policies (module docstring)
HYSTERETIC_DEFAULT = "rotating_frame"  # all but critical_speeds (module docstring: why)


# The rotating-frame policy on a rotor whose loss factors are known nonzero (`effective_hysteretic`):
# the eigenvectors' first-order shift, without the run-time branch on ``K_h = 0``.
SHIFTED = "rotating_frame, eta_h nonzero"


def check_hysteretic(hysteretic, where: str):
    """One of `HYSTERETIC` (or the internal `SHIFTED`, which `effective_hysteretic` gives)."""
    if not isinstance(hysteretic, str) or hysteretic not in HYSTERETIC + (SHIFTED,):
        raise ValueError(f"{where}: hysteretic={hysteretic!r} is invalid: use one of {HYSTERETIC} "
                         "(see rotorjax.modal)")


def effective_hysteretic(rotor, hysteretic, where: str):
    """`hysteretic`, checked, specialised at the public boundary where the rotor's loss factors
    ``eta_h`` are concrete (not traced by a transform): ``"none"`` when every one is zero (then all
    three policies are the same arithmetic: ``K_h = 0``), `SHIFTED` for ``"rotating_frame"`` when
    one is not. Inside the compiled analysis ``eta_h`` is traced, so without this the rotating-frame
    policy compiles both of `_modes`'s branches and picks one at run time; the specialised policy
    compiles the one it would pick (the same values). A traced ``eta_h`` (a derivative or a batch
    in it) keeps the run-time branch, whose derivative in ``eta_h`` at 0 is not zero."""
    check_hysteretic(hysteretic, where)
    values = [concrete(e.eta_h) for e in rotor.shaft_elements]
    if any(v is None for v in values):
        return hysteretic
    if not any(np.any(v != 0) for v in values):
        return "none"
    return SHIFTED if hysteretic == "rotating_frame" else hysteretic
# A node takes part in the whirl classification when its orbit is larger than
# this fraction of the mode's largest orbit (smaller ones are numerically noise).
WHIRL_NODE_THRESHOLD = 1e-6
FORWARD, MIXED, BACKWARD = 1, 0, -1
# Mode shapes are scaled by their largest translation; translations this close
# (relative) to it count as equal and the first one is taken.
NORMALISE_TIE_RTOL = 1e-9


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
    - `error`: (num_modes,) estimated relative error ``|d lambda| / |lambda|`` of each
      eigenvalue against the full model (0 for the full model itself; `ModalReduction`).
    - `result`: `RESULTS.successful`, or `RESULTS.reduction_inaccurate` where a valid mode's
      `error` exceeds `ModalReduction.rtol` (a mode outside the retained basis).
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
    error: Array
    result: RESULTS

    def whirl_direction(self):
        """``whirl`` as strings ("Forward", "Backward", "Mixed"), ROSS style."""
        names = {FORWARD: "Forward", MIXED: "Mixed", BACKWARD: "Backward"}
        return [names[int(w)] for w in jax.device_get(self.whirl)]


def state_matrix(M, C, K):
    """First-order form ``x' = A x`` with ``x = (q, q')``."""
    n = M.shape[0]
    # One LU of M for both right-hand sides: two `jnp.linalg.solve` calls traced two LUs, each
    # with its custom-linear-solve rules, in every copy of this in a compiled analysis.
    MinvKC = jax.scipy.linalg.lu_solve(jax.scipy.linalg.lu_factor(M), jnp.concatenate([K, C], axis=1))
    return jnp.block([[jnp.zeros((n, n)), jnp.eye(n)], [-MinvKC[:, :n], -MinvKC[:, n:]]])


def eig_differentiable(A):
    """Eigenvalues, right vectors V and left vectors W = V^-1; the eigenvalues
    carry exact first derivatives.

    ``jnp.linalg.eig`` cannot differentiate eigenvectors, so the vectors carry
    no gradients and the eigenvalues get the first-order perturbation formula
    ``d lambda_k = w_k^H dA v_k / (w_k^H v_k)`` (a `jax.custom_jvp`, see
    `eigen.eig_right`), which is exact for simple eigenvalues and works under
    grad, jacfwd and vmap. ``W`` costs nothing where it is unused (XLA drops it).
    """
    lam, V = eig_right(A)
    V = jax.lax.stop_gradient(V)
    return lam, V, jnp.linalg.inv(V)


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
    # First translation within a rounding tolerance of the largest: symmetric
    # rotors have ties, which rounding alone must not decide.
    k = jnp.argmax(mag >= (1 - NORMALISE_TIE_RTOL) * jnp.max(mag, -1, keepdims=True), -1)
    ref = jnp.take_along_axis(shapes, k[..., None], -1)
    return shapes / ref


def _shapes(V_q):
    """Normalised displacement shapes (m, ndof) and their whirl measures."""
    shapes = _normalise(jax.lax.stop_gradient(V_q))
    frac, whirl = whirl_measures(shapes)
    return shapes, frac, whirl


def _modes_by_pencil(sm, sign, num_modes, unshifted=False, khpf=None):
    """Eigenvalues without vectors, then inverse iteration for the selected modes only.

    ``unshifted``: the rotating-frame policy on a rotor whose ``eta_h`` is
    traced but zero at run time; the shift is zero, its derivative is not.
    Returns ``(lam, valid, vectors, shift)`` (``shift`` zero here).
    """
    M, D, K = sm.M, sm.damping(), sm.stiffness(sign)
    A = state_matrix(M, D, K)
    lam = (_eigvals_unshifted(A, _shift_matrix(sm, khpf), sm.speed) if unshifted
           else eigvals_differentiable(A))
    order, valid = _order(lam, num_modes)
    lam = lam[order]
    return lam, valid, pencil_vectors(M, D, K, lam), jnp.zeros_like(lam)


def _modes_by_eig(sm, num_modes, khpf=None):
    """All right and left vectors: the rotating-frame hysteretic shift needs them.
    Returns ``(lam, valid, vectors, shift)``, ``lam`` including the ``shift``."""
    lam, V, W = eig_differentiable(state_matrix(sm.M, sm.damping(), sm.stiffness(-1.0)))
    shift = _fast_forward_shift(sm, lam, V, W, khpf)
    lam = lam + shift
    order, valid = _order(lam, num_modes)
    return lam[order], valid, V[: sm.M.shape[0], order].T, shift[order]


def _shift_matrix(sm, khpf=None):
    """``B = M^-1 K_h P_f``: the rotating-frame shift is ``2 w^H [0; B] v``. `khpf`: ``K_h P_f``
    when given (a reduced model's ``V^T K_h P_f V``)."""
    if khpf is not None:
        return jnp.linalg.solve(sm.M.astype(complex), khpf)
    n = sm.M.shape[0]
    return jnp.linalg.solve(sm.M, sm.K_h).astype(complex) @ forward_projector(n // 4)


def _faster_than_spin(lam, speed):
    return jax.lax.stop_gradient(lam.imag) > jax.lax.stop_gradient(speed)


def _fast_forward_shift(sm, lam, V, W, khpf=None):
    """First-order eigenvalue shift turning the constant-form hysteretic term
    (``s = -1``, solved exactly) into ``s = +1`` for the forward-whirling part of
    modes with ``wd > speed``: ``d lambda = 2 w^H [0; M^-1 K_h P_f] v`` there,
    zero elsewhere (error O(eta_h^2))."""
    n = sm.M.shape[0]
    d = first_order(W[:, n:], _shift_matrix(sm, khpf), V[:n])
    return jnp.where(_faster_than_spin(lam, sm.speed), 2 * d, 0.0)


@jax.custom_jvp
def _eigvals_unshifted(A, B, speed):
    """Eigenvalues of `A` plus the rotating-frame shift, for ``B = 0`` at run time.

    The shift is then zero, so only ``geev`` without vectors runs; the JVP is
    that of `_modes_by_eig` at ``B = 0``: the perturbation formula in ``dA``
    plus the shift's term in ``dB`` (its terms in ``B`` vanish).
    """
    del B, speed
    return jnp.linalg.eigvals(A)


@_eigvals_unshifted.defjvp
def _eigvals_unshifted_jvp(primals, tangents):
    (A, B, speed), (dA, dB, _) = primals, tangents
    lam, V, W, A0 = eig_stopped(A)
    n = B.shape[0]
    fast = _faster_than_spin(lam, speed)
    shift = lambda B: jnp.where(fast, 2 * first_order(W[:, n:], B, V[:n]), 0.0)
    # Primal value ``lam``, first-order in A and B for an enclosing derivative (see eigen.py).
    return lam + first_order(W, A - A0, V) + shift(B), first_order(W, dA, V) + shift(dB)


def modal(rotor, speed=0.0, num_modes=12, hysteretic=HYSTERETIC_DEFAULT, reduction="auto") -> ModalResults:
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

    Numerics: the eigenvalues come from LAPACK ``geev`` without vectors and
    the shapes of the ``num_modes`` selected modes from inverse iteration on
    ``lambda^2 M + lambda D + K`` (`eigen.pencil_vectors`), about half the cost
    of ``geev`` with vectors. The rotating-frame shift needs every right and
    left vector, so that policy solves for them on a rotor with ``eta_h > 0``;
    where ``eta_h`` is traced (a rotor passed through `jax.jit`) the choice is
    made at run time (`jax.lax.cond`). Eigenvalue derivatives are the
    first-order perturbation formula (exact for simple eigenvalues) on every path.

    **Arguments:**

    - `rotor`: a `Rotor`.
    - `speed`: rotor speed, rad/s (finite; negative is the reverse spin).
    - `num_modes`: number of modes returned (static int, ``1 .. 2 ndof``;
      past the rotor's oscillatory modes, at most ``ndof``, they are padding
      with ``valid`` False).
    - `hysteretic`: one of the policies above (the package's policy: module
      docstring of ``rotorjax._analysis.modal``).
    - `reduction`: ``None`` solves the full model; a `ModalReduction` solves a
      pseudo-modal reduced model whose cost is that of the modes asked for, with
      each mode's estimated error in `ModalResults.error` and a mode outside the
      basis reported in `ModalResults.result`
      (``rotorjax._analysis.reduction``); ``"auto"`` (default): `ModalReduction()`
      for rotors of more than 120 DOFs, the full model otherwise.

    **Returns:** a `ModalResults`.

    **Raises:** `ValueError` for a non-finite or non-scalar `speed`, a bad
    `num_modes` or an unknown `hysteretic`, before anything compiles.

    Compiled once per rotor structure, `num_modes` and `hysteretic`; a new
    speed or parameter value reuses the compiled program, except that a rotor
    whose loss factors ``eta_h`` are all zero and one with a nonzero one get a
    program each (`effective_hysteretic`: each compiles only the eigen-solve
    its policy needs, as Rayleigh damping is present or absent by structure).
    """
    check_speed(speed, "modal")
    check_num_modes(num_modes, rotor, "modal")
    hysteretic = effective_hysteretic(rotor, hysteretic, "modal")
    reduction = _reduction.resolve(reduction, rotor, "modal")
    rotor = check_supports_here(rotor, speed, "modal")
    return _modal_jit(rotor, speed, num_modes, hysteretic, reduction)


def modal_core(rotor, speed, num_modes=12, hysteretic="rotating_frame", reduction=None) -> ModalResults:
    """`modal` as a traceable function, for use inside other compiled analyses
    (`reduction`: ``None`` or a `ModalReduction`)."""
    check_hysteretic(hysteretic, "modal")
    if reduction is not None:
        model = build_basis(rotor, speed, num_modes, reduction)
        return reduced_modal(model, rotor, speed, num_modes, hysteretic, reduction.rtol)
    sm = assemble(rotor, speed)
    lam, valid, vectors, _, _ = _modes(sm, rotor, num_modes, hysteretic)
    shapes, frac, whirl = _shapes(vectors)
    return _results(lam, valid, shapes, frac, whirl, sm.speed, jnp.zeros(lam.shape), RESULTS.successful)


def _modes(sm, rotor, num_modes, hysteretic, khpf=None):
    """``(lam, valid, vectors, shift, sign)`` of the pencil `sm` (full or reduced) under a policy:
    ``lam - shift`` are eigenvalues of the pencil with hysteretic sign ``sign``."""
    if hysteretic == SHIFTED:
        return *_modes_by_eig(sm, num_modes, khpf), -1.0
    if hysteretic != "rotating_frame" or not rotor.has_hysteretic_damping:
        sign = 0.0 if hysteretic == "none" or not rotor.has_hysteretic_damping else -1.0
        return *_modes_by_pencil(sm, sign, num_modes, khpf=khpf), sign
    if all(concrete(e.eta_h) is not None for e in rotor.shaft_elements):
        return *_modes_by_eig(sm, num_modes, khpf), -1.0
    # eta_h traced (e.g. the rotor is an argument of jit): decide at run time
    out = jax.lax.cond(jnp.any(sm.K_h != 0), partial(_modes_by_eig, num_modes=num_modes, khpf=khpf),
                       partial(_modes_by_pencil, sign=-1.0, num_modes=num_modes, unshifted=True, khpf=khpf),
                       sm)
    return *out, -1.0


def build_basis(rotor, speed, num_modes, reduction, unbalance=(), prebuilt=None):
    """The `ReducedModel` of `rotor` for `num_modes` modes, built at `speed` (rad/s) (`prebuilt`:
    as `reduction.build`'s)."""
    nv = reduction.num_vectors or _reduction.default_vectors(num_modes)
    return _reduction.build(rotor, speed, nv, reduction.iterations, unbalance=unbalance,
                            attachments=reduction.attachments, num_attachments=reduction.num_attachments,
                            num_modes=num_modes, prebuilt=prebuilt)


def reduced_modal(model, rotor, speed, num_modes, hysteretic, rtol) -> ModalResults:
    """`modal_core` on the reduced model `model` (a `ReducedModel`), with error estimates."""
    speed = jnp.asarray(speed, dtype=float)
    sm = model.at(rotor, speed)
    k = min(num_modes, 2 * model.size)
    lam, valid, z, shift, sign = _modes(sm, rotor, k, hysteretic, model.KhPf)
    lam_p = jax.lax.stop_gradient(lam - shift)
    s0 = jax.lax.stop_gradient(sm)
    w = pencil_vectors(s0.M.T, s0.damping().T, s0.stiffness(sign).T, lam_p)
    dlam, rest = _reduction.eigen_correction(model, rotor, speed, lam_p, z, w, s0, sign)
    lam = lam + dlam
    error = rest / jnp.abs(lam)
    vectors = z @ model.V.T.astype(z.dtype)
    if k < num_modes:  # more modes asked for than the basis has: padding, reported invalid
        pad = num_modes - k
        lam = jnp.concatenate([lam, jnp.full(pad, jnp.nan + 0j)])
        valid = jnp.concatenate([valid, jnp.zeros(pad, bool)])
        vectors = jnp.concatenate([vectors, jnp.ones((pad, vectors.shape[1]), vectors.dtype)])
        error = jnp.concatenate([error, jnp.full(pad, jnp.inf)])
    shapes, frac, whirl = _shapes(vectors)
    bad = jnp.any(valid & ~(error <= rtol)) | (k < num_modes)
    result = RESULTS.where(bad, RESULTS.reduction_inaccurate, RESULTS.successful)
    return _results(lam, valid, shapes, frac, whirl, speed, error, result)


def _order(lam, num_modes):
    """Indices of the `num_modes` eigenvalues with the smallest Im > 0, and validity."""
    wd0 = jax.lax.stop_gradient(lam.imag)
    # Keep Im > 0; a tiny relative threshold drops real (overdamped/rigid) roots.
    keep = wd0 > 1e-9 * jnp.max(jnp.abs(jax.lax.stop_gradient(lam)))
    order = jnp.argsort(jnp.where(keep, wd0, jnp.inf))[:num_modes]
    return order, keep[order]


def _results(lam, valid, shapes, frac, whirl, speed, error, result):
    wn = jnp.abs(lam)
    return ModalResults(
        speed=speed,
        evalues=lam,
        wn=wn,
        wd=lam.imag,
        damping_ratio=-lam.real / wn,
        log_dec=-2 * jnp.pi * lam.real / lam.imag,
        whirl=whirl,
        forward_fraction=frac,
        mode_shapes=shapes,
        valid=valid,
        error=error,
        result=result,
    )


_modal_jit = compiled(modal_core)
