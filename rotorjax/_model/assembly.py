"""Global matrices: element matrices computed vectorised and scattered."""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jax import Array

from .dofs import node_dofs, translation_dofs
from .._elements.bearing import tabulated_blocks, tabulated_group_key
from .._elements.journal_bearing import journal_blocks, journal_group_key
from .._elements.shaft import shaft_matrices, stack_shafts


# (group key, rule) of the supports `support_blocks` evaluates together: the key is None for a
# support outside the kind, and supports with one key share one evaluation of the rule.
_GROUPED = ((tabulated_group_key, tabulated_blocks), (journal_group_key, journal_blocks))


class SystemMatrices(eqx.Module):
    """The assembled linear model at one speed (all arrays ``(ndof, ndof)``).

    Equation of motion at spin ``speed`` (rad/s)::

        M q'' + (C + speed G) q' + (K + speed K_v - s K_h) q = f

    - `M`: mass (shaft, disks, seal fluid inertia).
    - `C`: damping (supports, external dampers, internal viscous ``C_v``, shaft
      Rayleigh damping ``C_r``, disk mass-proportional damping, seals).
    - `G`: gyroscopic matrix (skew), multiplied by the speed.
    - `K`: stiffness (shaft ``cos g_h K_b``, supports, linearised seals at `speed`).
    - `K_v`: circulatory matrix of internal viscous damping per unit speed.
    - `K_h`: hysteretic circulatory matrix (same sense as ``K_v``: it feeds
      forward whirl); ``s`` is the sign of the whirl frequency seen in the
      rotating frame. ``s = -1`` (supercritical forward or backward whirl) is the
      paper's constant-coefficient form (eq. 9); ``s = +1`` (forward whirl
      faster than the spin) reverses the term, which then damps.
    - `speed`: the speed the speed-dependent coefficients were evaluated at.
    """

    M: Array
    C: Array
    G: Array
    K: Array
    K_v: Array
    K_h: Array
    speed: Array

    def damping(self):
        """``C + speed G``."""
        return self.C + self.speed * self.G

    def stiffness(self, hysteretic_sign=-1.0):
        """``K + speed K_v - s K_h`` (``s = -1``: the paper's constant form)."""
        return self.K + self.speed * self.K_v - hysteretic_sign * self.K_h


def _shaft_index(positions) -> np.ndarray:
    """(n_el, 8) global DOF indices of each element's two nodes, element k at
    nodes ``positions[k]`` and ``positions[k] + 1`` (parallel layers share them)."""
    return np.stack([np.concatenate([node_dofs(n), node_dofs(n + 1)]) for n in positions])


def _scatter(target, index, blocks):
    return target.at[index[:, :, None], index[:, None, :]].add(blocks)


def assemble(rotor, speed=0.0, include_seals=True) -> SystemMatrices:
    """Assemble the global matrices of `rotor` at `speed` (rad/s).

    Speed enters through tabulated support coefficients and the linearised seal
    coefficients; the gyroscopic and circulatory terms are returned per unit
    speed and combined by `SystemMatrices.damping` / `.stiffness`.

    **Arguments:**

    - `rotor`: a `Rotor`.
    - `speed`: rotor speed, rad/s (a scalar; may be traced).
    - `include_seals`: add the seals and the other nonlinear elements,
      linearised about the centred position (``False`` when a nonlinear
      integrator applies their forces itself).
    """
    speed = jnp.asarray(speed, dtype=float)
    sm = assemble_structure(rotor)
    index, (bk, bc, bm) = support_blocks(rotor, speed, include_seals)
    K, C, M = (_scatter(x, index, b) for x, b in ((sm.K, bk), (sm.C, bc), (sm.M, bm)))
    return SystemMatrices(M=M, C=C, G=sm.G, K=K, K_v=sm.K_v, K_h=sm.K_h, speed=speed)


def assemble_structure(rotor) -> SystemMatrices:
    """The speed-independent part of `assemble`: shafts and disks, no supports (``speed`` 0)."""
    n = rotor.ndof
    zeros = jnp.zeros((n, n))
    idx = _shaft_index([e.n for e in rotor.shaft_elements])
    el = shaft_matrices(**stack_shafts(rotor.shaft_elements))
    M, K, G = (_scatter(zeros, idx, el[k]) for k in ("M", "K", "G"))
    C, K_v, K_h = (_scatter(zeros, idx, el[k]) for k in ("C_v", "K_v", "K_h"))
    if "C_r" in el:  # shaft Rayleigh damping (absent when no element has any)
        C = _scatter(C, idx, el["C_r"])
    for d in rotor.disk_elements:
        dm, dg = d.matrices()
        i = node_dofs(d.n)
        M = M.at[np.ix_(i, i)].add(dm)
        G = G.at[np.ix_(i, i)].add(dg)
        if d.alpha is not None:  # the disk's mass-proportional (Rayleigh) damping
            C = C.at[np.ix_(i, i)].add(d.alpha * dm)
    return SystemMatrices(M=M, C=C, G=G, K=K, K_v=K_v, K_h=K_h, speed=jnp.zeros(()))


def support_index(rotor, include_seals=True) -> np.ndarray:
    """(n_sup, 2) the (x, y) global DOFs of each support, in `support_blocks` order."""
    supports = rotor.bearing_elements + (rotor.nonlinear_forces if include_seals else ())
    return np.array([translation_dofs(b.n) for b in supports], dtype=int).reshape(-1, 2)


def support_blocks(rotor, speed, include_seals=True):
    """The speed-dependent part of `assemble`: ``(index, (K, C, M))``, `index` (n_sup, 2) the
    (x, y) DOFs of each support (NumPy) and each of K, C, M (n_sup, 2, 2) at `speed` (rad/s).
    A rotor without supports gives empty arrays (n_sup = 0)."""
    supports = rotor.bearing_elements + (rotor.nonlinear_forces if include_seals else ())
    index = support_index(rotor, include_seals)
    if not supports:
        z = jnp.zeros((0, 2, 2))
        return index, (z, z, z)
    # Supports of one structure are evaluated together by their kind's rule: tabulated bearings
    # of one table length (one interpolation), journal bearings (one vectorised equilibrium).
    groups = {}
    for i, b in enumerate(supports):
        for kind, (key, _) in enumerate(_GROUPED):
            if (k := key(b)) is not None:
                groups.setdefault((kind, k), []).append(i)
    groups = {k: g for k, g in groups.items() if len(g) > 1}
    grouped = {i for g in groups.values() for i in g}
    blocks = [None if i in grouped else tuple(jnp.asarray(m, dtype=float) for m in b.matrices(speed))
              for i, b in enumerate(supports)]
    for (kind, _), g in groups.items():
        for i, *kcm in zip(g, *_GROUPED[kind][1]([supports[i] for i in g], speed)):
            blocks[i] = kcm
    return index, tuple(jnp.stack([b[k] for b in blocks]) for k in range(3))


assemble_jit = eqx.filter_jit(assemble)
