"""Pseudo-modal reduction of the linear rotor, for eigen-analyses whose cost is that of the
modes asked for (`ModalReduction`).

**The basis.** ``V`` (ndof, m) spans the lowest undamped, non-gyroscopic modes of the
symmetric parts ``(M0, K0)`` of the mass and stiffness at a reference speed, found by block
subspace iteration on ``(K0 + sigma M0)^-1 M0`` (one LU of the full stiffness, then
triangular solves: no full eigen-solve), together with the static *attachment* vectors
``K0^-1 e_j`` of every support DOF (and of the unbalance DOFs for a forced response). The
attachments make the basis exact for static loads at those DOFs, so speed-dependent bearing
and seal coefficients, which act only there, are represented at every speed: this is the
residual-flexibility (static) correction of pseudo-modal reduction (Friswell et al. 2010,
ch. 6; ROSS 2.0's ``model_reduction.py`` keeps the modes only). The basis is rotated to the
Ritz vectors of ``(M0, K0)`` (M0-orthonormal), and gradients are stopped through it.

**Coupled attachments** (`ModalReduction.coupling_tol`). Each support DOF's attachment carries
the static response of the modes left out; what it contributes to the retained modes scales
with the support's coefficients times that residual flexibility. The attachments are rotated to
the eigenvectors of the dimensionless matrix ``W^1/2 G W^1/2`` (``G = E^T (K^-1 - P) E`` the
residual flexibility at the support DOFs, ``P`` the retained subspace's part; ``W`` the
supports' coefficient scale, ``|k| + w |c| + w^2 |m|`` at the reference speed, ``w`` the
frequency of the subspace's undamped mode as high as the modes asked for), whose eigenvalues
``s_i`` (`coupling_spectrum`) are the couplings: a direction with ``s_i`` far below 1 moves the
retained eigenvalues by ``O(s_i^2)`` after the second-order correction below. An analysis that
solves the reduced model at many speeds (`campbell`, `stability_threshold`) keeps the
directions with ``s_i > coupling_tol`` (computed at the call on concrete values,
`resolve_attachments`): on ROSS's compressor 6 to 8 of the 28 support directions (14 supports:
two bearings and twelve seals), which makes each reduced eigen-solve about 3x cheaper; the
error estimates below still check every
mode. A traced rotor (a user's `jax.vmap`/`jax.grad`) keeps every attachment.

**The reduced model.** The structural matrices (shafts, disks) do not depend on speed and
are projected once, ``V^T X V``; the supports act on a few DOFs and are projected at every
speed from their (2, 2) blocks. An analysis at a speed then costs an eigen-solve of size
``2 m`` instead of ``2 ndof`` and nothing of size ndof but a few products with ``V``.

**Error control.** The Galerkin (Ritz) eigenvalue of a mode is exact to second order in the
part of the mode outside the basis. For each returned mode the full model's residuals
``r = P(lambda) V z`` and ``s = P(lambda)^T V w`` (right and left Ritz vectors) give the
second-order estimate ``d lambda = s^T K^-1 r / (w^T P_r'(lambda) z)``: the complement of
the basis is stiffness-dominated (its modes lie far above the retained ones), so ``K^-1``
there approximates ``P(lambda)^-1``. `ModalResults.error` reports ``|d lambda| / |lambda|``
per mode; a forced response reports ``max |K^-1 (Z q - F)|`` relative to the peak of the
response over the analysed speeds. Where an estimate exceeds `ModalReduction.rtol` (a mode
outside the retained basis, a speed far from where it was built) the result's `result` is
`RESULTS.reduction_inaccurate`, never a silently wrong mode. The full model stays available
(``reduction=None``) and is what the tests compare with.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._model.assembly import SystemMatrices, assemble_structure, support_blocks, support_index
from .._infra.checks import concrete, has_tracer, replaced
from .._infra.compile import compiled
from .._model.dofs import translation_dofs

# Shift of the stiffness for the subspace iteration and the estimates, relative to
# ``trace K0 / trace M0`` (about the largest eigenvalue): it makes a free-free rotor's
# singular stiffness factorisable and moves nothing that matters (the modes of interest lie
# far below ``trace K0 / trace M0``).
SHIFT_RTOL = 1e-10
# Attachment directions whose coupling (module docstring, "Coupled attachments") is at most
# this are dropped by the analyses that solve the reduced model at many speeds: their effect on
# the retained eigenvalues after the second-order correction is O(coupling^2) = 1e-6, the
# default `ModalReduction.rtol` (on ROSS's compressor, for an 8-mode Campbell diagram, the
# couplings are 6.3e-2 ... 8.0e-3 for six directions, then 4.3e-4 and below).
COUPLING_TOL = 1e-3
# Below this many support DOFs every attachment is kept without computing the couplings: the
# reduced eigen-solve (size 2 (basis + attachments)) would shrink by little.
MIN_COUPLED_DOFS = 10
# Rotors with more DOFs than this are reduced by default (``reduction="auto"``); smaller ones
# are solved in full, where the full eigen-solve is as cheap as building a basis.
AUTO_NDOF = 120


class ModalReduction(eqx.Module):
    """Strategy: solve the eigen-analyses on a pseudo-modal reduced model (module docstring).

    - `num_vectors`: undamped-mode vectors in the basis (static int); ``None``: ``num_modes
      + 16`` for a modal analysis, a Campbell diagram and a stability threshold (16 modes
      examined by default there), ``2 num_modes + 22`` for critical speeds (the candidates
      of both whirls), 24 for a forced response. The attachment vectors (two per support and
      per unbalance node) come on top.
    - `iterations`: block subspace-iteration steps (static int): mode ``j`` converges as
      ``(w_j / w_m)^(2 iterations)``.
    - `rtol`: the accuracy check: a mode (or forced response) whose estimated relative error
      exceeds it is reported (`RESULTS.reduction_inaccurate`).
    - `attachments`: whether the supports' (and unbalance nodes') attachment vectors are in
      the basis (static bool).
    - `num_attachments`: how many of the supports' attachment directions, the most coupled
      first (module docstring, "Coupled attachments"), the basis keeps (static int); ``None``:
      every one, except that `campbell` and `stability_threshold` choose it at the call from
      `coupling_tol`. Unbalance nodes' attachments are always kept.
    - `coupling_tol`: the coupling below which `campbell` and `stability_threshold` drop an
      attachment direction (static float, default 1e-3); ``None`` keeps them all.
    """

    num_vectors: int | None = eqx.field(static=True, default=None)
    iterations: int = eqx.field(static=True, default=8)
    rtol: float = eqx.field(static=True, default=1e-6)
    attachments: bool = eqx.field(static=True, default=True)
    num_attachments: int | None = eqx.field(static=True, default=None)
    coupling_tol: float | None = eqx.field(static=True, default=COUPLING_TOL)

    def __check_init__(self):
        if self.num_vectors is not None and (not isinstance(self.num_vectors, int) or self.num_vectors < 1):
            raise ValueError(f"ModalReduction.num_vectors={self.num_vectors!r} is invalid: give an int >= 1 "
                             "or None (chosen from num_modes)")
        if not isinstance(self.iterations, int) or self.iterations < 1:
            raise ValueError(f"ModalReduction.iterations={self.iterations!r} is invalid: give an int >= 1")
        if not (isinstance(self.rtol, (int, float)) and self.rtol > 0):
            raise ValueError(f"ModalReduction.rtol={self.rtol!r} is invalid: give a float > 0")
        if self.num_attachments is not None and (isinstance(self.num_attachments, bool)
                                                 or not isinstance(self.num_attachments, int)
                                                 or self.num_attachments < 0):
            raise ValueError(f"ModalReduction.num_attachments={self.num_attachments!r} is invalid: give an "
                             "int >= 0 or None (every support's attachment, or chosen by coupling_tol)")
        if self.coupling_tol is not None and not (isinstance(self.coupling_tol, (int, float))
                                                  and 0 < self.coupling_tol < 1):
            raise ValueError(f"ModalReduction.coupling_tol={self.coupling_tol!r} is invalid: give a float in "
                             "(0, 1) or None (keep every attachment)")


def resolve(reduction, rotor, where):
    """The reduction an analysis uses: ``None`` (full model) or a `ModalReduction`.

    ``"auto"`` is `ModalReduction()` for a rotor of more than `AUTO_NDOF` DOFs without
    stiffness-proportional shaft damping (`_stiffness_damped`), else ``None``.
    """
    if isinstance(reduction, str) and reduction == "auto":
        return ModalReduction() if rotor.ndof > AUTO_NDOF and not _stiffness_damped(rotor) else None
    if reduction is None or isinstance(reduction, ModalReduction):
        return reduction
    raise ValueError(f"{where}: reduction={reduction!r} is invalid: pass None (the full model), "
                     "'auto' or rj.ModalReduction(...)")


def default_vectors(num_modes):
    """The default basis size of a modal analysis of `num_modes` modes (`ModalReduction.num_vectors`)."""
    return num_modes + 16


def resolve_attachments(reduction, rotor, speeds, num_modes, where="the reduced basis"):
    """`reduction` with `ModalReduction.num_attachments` chosen from its `coupling_tol` (module
    docstring, "Coupled attachments"), for the analysis `where` that solves the reduced model at
    many speeds with its basis built at the middle of `speeds`' range (rad/s; the same value as
    the analysis's own ``0.5 (min + max)``, computed here in NumPy and only where it is needed).

    The couplings are computed here, on concrete values, by a compiled program of their own; the
    count kept (rounded up to even: the x and y directions of a support come in pairs) is then a
    static setting of the analysis's program, which a new count compiles again (a new rotor's
    values leave it as it is unless they change its supports' coupling class). **Returns:**
    ``(reduction, prebuilt)``, `prebuilt` the basis's parts computed there (`coupling_spectrum`),
    for the analysis's `build` (``None`` where the count was not chosen here). ``None``, a
    `num_attachments` given, ``coupling_tol=None``, no attachments, fewer than
    `MIN_COUPLED_DOFS` support DOFs, or traced speeds or rotor (a user's
    `jax.vmap`/`jax.grad`): `reduction` as it is, every attachment kept.
    """
    if (reduction is None or reduction.num_attachments is not None or reduction.coupling_tol is None
            or not reduction.attachments):
        return reduction, None
    speeds = concrete(speeds)
    if speeds is None or has_tracer(rotor) or attachment_dofs(rotor).size < MIN_COUPLED_DOFS:
        return reduction, None
    from .._elements.journal_bearing import check_supports_here

    nv = reduction.num_vectors or default_vectors(num_modes)
    # the supports' run-time checks made here, at the reference speed, so that the couplings'
    # program holds no host callback and is kept on disk (`check_supports_here`)
    speed = 0.5 * (np.min(speeds) + np.max(speeds))
    checked = check_supports_here(rotor, speed, f"{where} (the reduced basis's reference speed)")
    s, prebuilt = _coupling_jit(checked, jnp.asarray(speed), nv, reduction.iterations, num_modes)
    s = np.asarray(s)
    count = int(np.sum(s > reduction.coupling_tol))
    count += count % 2
    if count >= s.size:
        return reduction, None
    return replaced(reduction, num_attachments=count), prebuilt


def _stiffness_damped(rotor):
    """Whether a shaft has stiffness-proportional damping (Rayleigh ``beta``, internal ``eta_v``)
    that is not a concrete zero. It damps a shaft's high-frequency FE modes in proportion to
    their frequency, so that some of them whirl slowly (small ``wd``) and sort among the
    lowest modes, while lying far outside any basis of low-frequency modes: ``"auto"`` solves
    such a rotor in full."""
    for e in rotor.shaft_elements:
        for v in (e.beta, e.eta_v):
            if v is not None and (concrete(v) is None or np.any(np.asarray(concrete(v)) != 0)):
                return True
    return False


class ReducedModel(eqx.Module):
    """The projected model: basis, speed-independent projections and what the estimates need.

    Shapes: ``n`` = ndof, ``m`` = basis size, ``s`` = supports.
    """

    V: Array  # (n, m) basis, M0-orthonormal Ritz vectors (gradient stopped)
    omega: Array  # (m,) their frequencies in (M0, K0), rad/s (a negative value: K0 indefinite)
    kdiag: Array  # (m,) V^T (K0 + sigma M0) V, diagonal (the Ritz vectors are M0-orthonormal)
    structure: SystemMatrices  # (m, m) V^T X V of the shafts and disks
    XV: SystemMatrices  # (n, m) X V (stopped), for the residuals
    XtV: SystemMatrices  # (n, m) X^T V (stopped), for the left residuals
    KhPf: Array  # (m, m) complex V^T K_h P_f V (the rotating-frame shift)
    full: SystemMatrices  # (n, n) the structural matrices (stopped), for the corrections
    Ks: Array  # (n, n) K0 + sigma M0 (stopped)
    Kinv: Array  # (n, n) its inverse (stopped): applied to many residuals at once, a product
    # batches (under jax.vmap over speeds) where a triangular solve would copy the factors
    support_dofs: tuple = eqx.field(static=True)  # (s, 2) support DOFs, as nested tuples (hashable)
    include_seals: bool = eqx.field(static=True)

    @property
    def index(self) -> np.ndarray:
        """(s, 2) the supports' (x, y) DOFs."""
        return np.array(self.support_dofs, dtype=int).reshape(-1, 2)

    @property
    def size(self):
        return self.V.shape[1]

    def at(self, rotor, speed) -> SystemMatrices:
        """The reduced `SystemMatrices` (m, m) of `rotor` at `speed` (rad/s)."""
        speed = jnp.asarray(speed, dtype=float)
        _, (k, c, mb) = support_blocks(rotor, speed, self.include_seals)
        Vs = self.V[self.index]  # (s, 2, m)
        proj = lambda b: jnp.einsum("sim,sij,sjn->mn", Vs, b, Vs)
        st = self.structure
        return SystemMatrices(M=st.M + proj(mb), C=st.C + proj(c), G=st.G, K=st.K + proj(k),
                              K_v=st.K_v, K_h=st.K_h, speed=speed)

    def pencil_residual(self, rotor, speed, lam, Z, sign, transpose=False):
        """``P(lam_k) V Z[:, k]`` (or with ``P^T``) of the full model, (n, k) complex, no gradients.

        ``P(lam) = lam^2 M + lam (C + speed G) + K + speed K_v - sign K_h``; `Z` (m, k).
        """
        X = self.XtV if transpose else self.XV
        return self._full_pencil(rotor, speed, lam, Z, X, sign, transpose, self.V[self.index])

    def apply(self, rotor, speed, lam, U, sign):
        """``P(lam_k) U[:, k]`` of the full model for full complex vectors `U` (n, k), no gradients."""
        return self._full_pencil(rotor, speed, lam, U, self.full, sign, False, None)

    def _full_pencil(self, rotor, speed, lam, U, X, sign, transpose, Vs):
        """The structural matrices `X` (n, p) applied as the pencil to `U` (p, k), plus the
        supports (`Vs` (s, 2, p) maps `U` to the support DOFs; ``None``: `U` is full)."""
        # Each matrix is applied, then scaled: forming ``C + speed G`` would, under jax.vmap over
        # speeds, build one (n, p) matrix per speed.
        mul = lambda A: A @ U.real + 1j * (A @ U.imag)
        l = lam[None, :]
        R = l**2 * mul(X.M) + l * (mul(X.C) + speed * mul(X.G)) + mul(X.K) + speed * mul(X.K_v)
        R = R - sign * mul(X.K_h) if sign != 0.0 else R
        _, (k, c, mb) = support_blocks(rotor, speed, self.include_seals)
        l = lam[:, None, None, None]
        blocks = l**2 * mb[None] + l * c[None] + k[None]  # (k, s, 2, 2)
        if transpose:
            blocks = jnp.swapaxes(blocks, -1, -2)
        Us = U[self.index] if Vs is None else jnp.einsum("sjp,pk->sjk", Vs, U)  # (s, 2, k)
        xs = jnp.einsum("ksij,sjk->sik", blocks, Us)
        return R.at[self.index].add(xs)

    def complement_flex(self, r):
        """``(K0 + sigma M0)^-1 R`` less its part in the basis: the static response of the
        modes left out, (n, k)."""
        Vr = self.V.T @ r.real + 1j * (self.V.T @ r.imag)
        Vr = Vr / self.kdiag[:, None]
        return self.flex(r) - (self.V @ Vr.real + 1j * (self.V @ Vr.imag))

    def flex(self, r):
        """``(K0 + sigma M0)^-1 R`` for complex `R` (n, k) (real and imaginary parts solved together)."""
        return self.Kinv @ r.real + 1j * (self.Kinv @ r.imag)


def attachment_dofs(rotor, include_seals=True, unbalance=()):
    """The DOFs that get a static attachment vector: supports' and unbalance nodes' (x, y)."""
    supports = rotor.bearing_elements + (rotor.nonlinear_forces if include_seals else ())
    dofs = [translation_dofs(b.n) for b in supports] + [translation_dofs(u.node) for u in unbalance]
    return np.unique(np.concatenate(dofs)) if dofs else np.zeros(0, int)


def _starts(n, b):
    """(n, b) fixed quasi-random start block (Weyl sequences), entries in (-0.5, 0.5)."""
    alpha = np.sqrt(np.arange(2, 2 + b) * 1.0 + np.pi)[None, :]
    return jnp.asarray(np.modf(alpha * np.arange(1, n + 1)[:, None] * 7.1)[0] - 0.5)


def _sym(a):
    return 0.5 * (a + a.T)


def _ritz(Q, M0, K0):
    """M0-orthonormal Ritz vectors of (M0, K0) in span Q (orthonormal columns), ascending, and
    their eigenvalues."""
    Mq, Kq = _sym(Q.T @ M0 @ Q), _sym(Q.T @ K0 @ Q)
    L = jnp.linalg.cholesky(Mq)
    Li = jax.scipy.linalg.solve_triangular(L, jnp.eye(L.shape[0]), lower=True)
    ev, U = jnp.linalg.eigh(_sym(Li @ Kq @ Li.T))
    return Q @ (Li.T @ U), ev


def _model0(rotor, speed, include_seals):
    """The undamped, non-gyroscopic model at the reference `speed`: ``(st, st0, index, M0, K0,
    sigma, blocks)``, ``blocks`` the supports' stopped ``(k, c, m)`` there."""
    stopped = jax.lax.stop_gradient(rotor)
    st = assemble_structure(rotor)
    st0 = jax.lax.stop_gradient(st)
    index = support_index(rotor, include_seals)
    speed0 = jax.lax.stop_gradient(speed)
    _, (k, c, mb) = support_blocks(stopped, speed0, include_seals)
    scatter = lambda X, b: X.at[index[:, :, None], index[:, None, :]].add(b)
    # the undamped, non-gyroscopic model at the reference speed (supports' direct parts)
    M0 = _sym(scatter(st0.M, mb))
    K0 = _sym(scatter(st0.K, k) + speed0 * st0.K_v)
    sigma = SHIFT_RTOL * jnp.trace(K0) / jnp.trace(M0)
    return st, st0, index, M0, K0, sigma, (k, c, mb)


def _subspace(rotor, speed, num_vectors, iterations, include_seals):
    """`_model0` and its lowest-mode subspace: ``(st, st0, index, M0, K0, sigma, solve, X,
    blocks)``, ``X`` (n, b) orthonormal after `iterations` block subspace-iteration steps."""
    st, st0, index, M0, K0, sigma, blocks = _model0(rotor, speed, include_seals)
    n = M0.shape[0]
    lu = jax.scipy.linalg.lu_factor(K0 + sigma * M0)
    solve = lambda b: jax.scipy.linalg.lu_solve(lu, b)
    b = min(num_vectors, n)

    def step(_, X):
        return jnp.linalg.qr(solve(M0 @ X))[0]

    X = jax.lax.fori_loop(0, iterations, step, jnp.linalg.qr(_starts(n, b))[0])
    return st, st0, index, M0, K0, sigma, solve, X, blocks


def _unit_loads(n, dofs):
    return jnp.zeros((n, dofs.size)).at[dofs, np.arange(dofs.size)].set(1.0)


def _coupled(X, M0, K0, solve, index, blocks, dofs, num_modes):
    """The supports' attachment directions, most coupled first: ``(s, D)``, ``s`` (p,) the
    couplings (descending) and ``D`` (n, p) the residual static responses along them (module
    docstring, "Coupled attachments"); `dofs` (p,) the supports' DOFs (`attachment_dofs`), the
    weights' frequency that of the `num_modes`-th undamped mode of the subspace."""
    n = M0.shape[0]
    A = solve(_unit_loads(n, dofs))
    # the retained subspace's part, removed M0-orthogonally: what is left is the residual flexibility
    R = A - X @ jnp.linalg.solve(_sym(X.T @ M0 @ X), X.T @ (M0 @ A))
    G = _sym(R[dofs])
    ev = _ritz(X, M0, K0)[1]
    w_top = jnp.sqrt(jnp.maximum(ev[min(num_modes, ev.shape[0]) - 1], 0.0))
    k, c, mb = (jnp.abs(b).sum(-1) for b in blocks)  # (s, 2): row sums of the (2, 2) blocks
    scale = jnp.zeros(n).at[index.ravel()].add((k + w_top * c + w_top**2 * mb).ravel())[dofs]
    h = jnp.sqrt(scale)
    s, U = jnp.linalg.eigh(_sym(h[:, None] * G * h[None, :]))
    s, U = s[::-1], U[:, ::-1]
    return s, R @ (h[:, None] * U)


def coupling_spectrum(rotor, speed, num_vectors, iterations, num_modes, include_seals=True):
    """The couplings ``s`` (p,) of the supports' attachment directions, descending (module
    docstring, "Coupled attachments"), with the basis `build` makes at `speed` (rad/s) for an
    analysis of `num_modes` modes, and the parts of that basis an analysis then takes as
    arguments instead of building them again (`build`'s `prebuilt`): ``(s, (X, D, Kinv))``,
    the subspace (n, b), the directions (n, p) in the couplings' order and the inverse of the
    shifted stiffness (n, n), all without gradients."""
    _, _, index, M0, K0, _, solve, X, blocks = _subspace(rotor, speed, num_vectors, iterations, include_seals)
    dofs = attachment_dofs(rotor, include_seals)
    s, D = _coupled(X, M0, K0, solve, index, blocks, dofs, num_modes)
    return jax.lax.stop_gradient((s, (X, D, solve(jnp.eye(M0.shape[0])))))


_coupling_jit = compiled(coupling_spectrum)


def build(rotor, speed, num_vectors, iterations, include_seals=True, unbalance=(), attachments=True,
          num_attachments=None, num_modes=None, prebuilt=None) -> ReducedModel:
    """The `ReducedModel` of `rotor`, its basis built at the reference `speed` (rad/s);
    `num_attachments`: the supports' attachment directions kept, the most coupled first for an
    analysis of `num_modes` modes (``None``: every support DOF's attachment); `prebuilt`: the
    ``(X, D, Kinv)`` of `coupling_spectrum` at that speed (no unbalance nodes), so that this
    program holds no second factorisation and subspace iteration."""
    if prebuilt is not None:
        st, st0, index, M0, K0, sigma, _ = _model0(rotor, speed, include_seals)
        X, D, Kinv = prebuilt
        return _finish(rotor, st, st0, index, M0, K0, sigma, X, D[:, :num_attachments], Kinv, include_seals)
    st, st0, index, M0, K0, sigma, solve, X, blocks = _subspace(rotor, speed, num_vectors, iterations,
                                                                 include_seals)
    n = M0.shape[0]
    supports = attachment_dofs(rotor, include_seals)
    if attachments and num_attachments is not None and num_attachments < supports.size:
        D = _coupled(X, M0, K0, solve, index, blocks, supports, num_modes or X.shape[1])[1][:, :num_attachments]
        extra = np.setdiff1d(attachment_dofs(rotor, include_seals, unbalance), supports)
        A = jnp.concatenate([D, solve(_unit_loads(n, extra))], axis=1) if extra.size else D
    else:
        dofs = attachment_dofs(rotor, include_seals, unbalance) if attachments else np.zeros(0, int)
        A = solve(_unit_loads(n, dofs)) if dofs.size else None
    return _finish(rotor, st, st0, index, M0, K0, sigma, X, A, solve(jnp.eye(n)), include_seals)


def _finish(rotor, st, st0, index, M0, K0, sigma, X, A, Kinv, include_seals):
    """`build`'s basis from the subspace `X` and the attachments `A` (``None``: none) on."""
    n = M0.shape[0]
    if A is not None and A.shape[1]:
        X = jnp.concatenate([X, A / jnp.linalg.norm(A, axis=0, keepdims=True)], axis=1)
    X = jnp.linalg.qr(X[:, : min(X.shape[1], n)])[0]
    V, ev = _ritz(X, M0, K0)
    V = jax.lax.stop_gradient(V)
    structure, KhPf = _project(V, st, rotor.has_hysteretic_damping)
    fields = _FIELDS
    XV = SystemMatrices(**{f: getattr(st0, f) @ V for f in fields}, speed=jnp.zeros(()))
    # M, C, K of shafts and disks are symmetric; G, K_v, K_h are not (skew)
    XtV = SystemMatrices(**{f: (getattr(st0, f).T @ V if f in ("G", "K_v", "K_h") else getattr(XV, f))
                            for f in fields}, speed=jnp.zeros(()))
    return ReducedModel(V=V, omega=jnp.sign(ev) * jnp.sqrt(jnp.abs(ev)), kdiag=jax.lax.stop_gradient(ev + sigma),
                        structure=structure, XV=XV,
                        XtV=XtV, KhPf=KhPf, full=st0, Ks=jax.lax.stop_gradient(K0 + sigma * M0),
                        Kinv=jax.lax.stop_gradient(Kinv),
                        support_dofs=tuple(map(tuple, index.tolist())),
                        include_seals=include_seals)


_FIELDS = ("M", "C", "G", "K", "K_v", "K_h")


def _project(V, st, hysteretic):
    """``(V^T X V for the structural matrices X, V^T K_h P_f V)`` of the basis `V` (n, m)."""
    structure = SystemMatrices(**{f: V.T @ getattr(st, f) @ V for f in _FIELDS}, speed=jnp.zeros(()))
    if hysteretic:
        Pf = forward_projector(V.shape[0] // 4)
        KhPf = V.T @ (st.K_h @ (Pf.real @ V)) + 1j * (V.T @ (st.K_h @ (Pf.imag @ V)))
    else:
        KhPf = jnp.zeros((V.shape[1], V.shape[1]), complex)
    return structure, KhPf


def reproject(model, rotor) -> ReducedModel:
    """`model` with its speed-independent projections taken from `rotor` (same structure):
    a basis built once on gradient-stopped values, with the derivatives of the projected
    matrices with respect to `rotor` (the residual of an implicit-function derivative)."""
    structure, KhPf = _project(model.V, assemble_structure(rotor), rotor.has_hysteretic_damping)
    return eqx.tree_at(lambda m: (m.structure, m.KhPf), model, (structure, KhPf))


def eigen_correction(model, rotor, speed, lam, z, w, sm_r, sign):
    """Corrections ``d lambda`` (k,) of Ritz pairs and the estimated size of the next term
    (module docstring). `lam` (k,) pencil eigenvalues, `z`, `w` (k, m) right and left reduced
    vectors; no gradients."""
    lam, z, w = (jax.lax.stop_gradient(a) for a in (lam, z, w))
    sm_r = jax.lax.stop_gradient(sm_r)
    rotor = jax.lax.stop_gradient(rotor)
    Z, W = z.T, w.T  # (m, k)
    R = model.pencil_residual(rotor, speed, lam, Z, sign)
    S = model.pencil_residual(rotor, speed, lam, W, sign, transpose=True)
    d = jnp.einsum("mk,mk->k", W, 2 * lam[None, :] * (sm_r.M @ Z) + sm_r.damping() @ Z)
    U = model.flex(R)
    t1 = jnp.einsum("nk,nk->k", S, U) / d
    # The next term of (K + B)^-1 = K^-1 - K^-1 B K^-1 + ..., B = P(lam) - K_sigma; the error
    # after it is estimated, conservatively, by the size of that last term (on the
    # compressor 10-40x the actual error; the ratio of the two terms, a sharper geometric
    # estimate, fell below the actual error by up to 10x on small random rotors).
    B = model.apply(rotor, speed, lam, U, sign) - (model.Ks @ U.real + 1j * (model.Ks @ U.imag))
    t2 = -jnp.einsum("nk,nk->k", S, model.flex(B)) / d
    return jax.lax.stop_gradient(t1 + t2), jax.lax.stop_gradient(jnp.abs(t2))


def forward_projector(n_nodes):
    """(ndof, ndof) projector onto the forward-whirling part of a complex shape.

    Per node, ``0.5 [[1, i], [-i, 1]]`` on (x, y) and on (alpha, beta): it keeps
    ``(1, -i)`` (forward circular, ``x + i y`` rotating with ``e^{i w t}``) and
    removes ``(1, i)`` (backward); the slopes ``(beta, -alpha)`` follow (x, y).
    """
    block = 0.5 * jnp.array([[1, 1j], [-1j, 1]])
    node = jnp.zeros((4, 4), complex).at[:2, :2].set(block).at[2:, 2:].set(block)
    return jnp.kron(jnp.eye(n_nodes), node)
