"""Nelson (1980) Timoshenko shaft element with internal rotor damping.

Per node DOF order (x, y, alpha, beta), see ``rotorjax._dofs``. Each element
matrix is built from planar 4x4 matrices acting on the xz-plane vector
``(x1, beta1, x2, beta2)`` and the yz-plane vector ``(y1, -alpha1, y2, -alpha2)``
(``beta = dx/dz``, ``-alpha = dy/dz``)::

    X = Txz^T x Txz + Tyz^T x Tyz            (symmetric matrices M, K, C_v)
    Xc = Txz^T x Tyz - Tyz^T x Txz           (skew "cross-plane" matrices)

Equation of motion of the assembled rotor spinning at ``speed`` (rad/s)::

    M q'' + (C + C_v + speed G) q' + (cos(g_h) K + speed K_v - s sin(g_h) K_c) q = f

- ``G = 2 (Txz^T m_r Tyz - Tyz^T m_r Txz)``: gyroscopic matrix, ROSS sign
  (Nelson's G is its negative); forward whirl stiffens with speed.
- Internal viscous damping, Gunter's distributed form (the paper's eq. 4 and 7
  with ``[N_t]`` in place of the misprinted ``[N_r]``): a force per unit length
  ``-eta_v (v_rel)`` on the translation measured in the rotating frame, i.e.
  ``f = -eta_v (w' - i speed w)`` in complex form ``w = x + i y``. It gives
  ``C_v = (eta_v / rho A) m_t`` (consistent-mass pattern) and the circulatory
  ``K_v = (eta_v / rho A) m_t`` cross-plane matrix. Its sign is the standard one
  (it destabilises forward whirl above the critical speed); the paper's eq. 4
  prints the opposite sign (see REFERENCE.md section 2.3).
- Hysteretic damping (Hashish & Sankar 1984 loss-angle form, paper eq. 5-6):
  the moment-curvature relation rotated by the loss angle g_h,
  ``sin g_h = eta_h / sqrt(1 + eta_h^2)``. In the fixed frame it gives
  ``cos(g_h) K`` and the circulatory ``sin(g_h) K_c`` with ``K_c`` the
  cross-plane bending stiffness, in the same sense as ``K_v``. ``s`` is the
  sign of the whirl frequency seen in the rotating frame; ``s = -1`` is the
  paper's constant-coefficient form (eq. 9). How analyses choose ``s`` is documented in
  ``rotorjax.modal``.

References: Nelson, J. Mech. Des. 102 (1980) 793-803; Friswell et al.,
*Dynamics of Rotating Machines* (2010) ch. 5; Zorzi & Nelson (1977);
Hashish & Sankar (1984); Cowper, J. Appl. Mech. 33 (1966) 335-340;
Hutchinson, J. Appl. Mech. 68 (2001) 87-92.
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._checks import require
from .._material import Material

SHEAR_METHODS = ("cowper", "hutchinson")


class ShaftElement(eqx.Module):
    """A uniform Timoshenko beam element between nodes ``n`` and ``n + 1``.

    **Arguments:**

    - `L`: element length, m.
    - `idl`, `odl`: inner and outer diameter, m (``0 <= idl < odl``).
    - `material`: a `rotorjax.Material`.
    - `n`: index of the element's left node; ``None`` lets `Rotor` number the
      elements in the order given (element ``i`` joins nodes ``i`` and ``i+1``).
    - `shear_effects`, `rotary_inertia`, `gyroscopic`: switch the Timoshenko
      shear, the rotary inertia and the gyroscopic terms (ROSS's flags).
    - `shear_method_calc`: ``"cowper"`` (ROSS's default) or ``"hutchinson"``
      (the correct Hutchinson 2001 hollow-circle coefficient, which ROSS 2.3 gets
      wrong by a factor (1 + nu)).
    - `eta_v`: internal viscous damping coefficient, N s/m^2 (force per unit
      length per unit relative velocity); default 0.
    - `eta_h`: hysteretic loss factor, dimensionless; default 0.
    - `tag`: a label.

    **Raises:** `ValueError` for non-positive length, ``idl >= odl``, negative
    diameters or damping, or an unknown shear method.
    """

    L: Array
    idl: Array
    odl: Array
    material: Material
    eta_v: Array
    eta_h: Array
    n: int | None = eqx.field(static=True, default=None)
    shear_effects: bool = eqx.field(static=True, default=True)
    rotary_inertia: bool = eqx.field(static=True, default=True)
    gyroscopic: bool = eqx.field(static=True, default=True)
    shear_method_calc: str = eqx.field(static=True, default="cowper")
    tag: str | None = eqx.field(static=True, default=None)

    def __init__(self, L, idl, odl, material, n=None, shear_effects=True,
                 rotary_inertia=True, gyroscopic=True, shear_method_calc="cowper",
                 eta_v=0.0, eta_h=0.0, tag=None):
        require(lambda v: v > 0, L, "ShaftElement.L", "element length must be positive (m)")
        require(lambda v: v >= 0, idl, "ShaftElement.idl", "inner diameter must be >= 0 (m)")
        require(lambda v: v > 0, odl, "ShaftElement.odl", "outer diameter must be positive (m)")
        require(lambda v: v[0] < v[1], jnp.stack([jnp.asarray(idl, float), jnp.asarray(odl, float)]),
                "ShaftElement.(idl, odl)", "inner diameter must be smaller than outer diameter")
        require(lambda v: v >= 0, eta_v, "ShaftElement.eta_v",
                "internal viscous damping must be >= 0 (N s/m^2)")
        require(lambda v: v >= 0, eta_h, "ShaftElement.eta_h", "hysteretic loss factor must be >= 0")
        if not isinstance(material, Material):
            raise ValueError(f"ShaftElement.material={material!r} is invalid: pass a rotorjax.Material")
        if shear_method_calc not in SHEAR_METHODS:
            raise ValueError(f"ShaftElement.shear_method_calc={shear_method_calc!r} is invalid: "
                             f"use one of {SHEAR_METHODS}")
        if n is not None and (int(n) != n or n < 0):
            raise ValueError(f"ShaftElement.n={n!r} is invalid: a node index is an integer >= 0")
        self.L = jnp.asarray(L, dtype=float)
        self.idl = jnp.asarray(idl, dtype=float)
        self.odl = jnp.asarray(odl, dtype=float)
        self.material = material
        self.eta_v = jnp.asarray(eta_v, dtype=float)
        self.eta_h = jnp.asarray(eta_h, dtype=float)
        self.n = None if n is None else int(n)
        self.shear_effects = bool(shear_effects)
        self.rotary_inertia = bool(rotary_inertia)
        self.gyroscopic = bool(gyroscopic)
        self.shear_method_calc = shear_method_calc
        self.tag = tag

    def matrices(self):
        """This element's 8x8 matrices (see `shaft_matrices`), local DOF order
        (x1, y1, alpha1, beta1, x2, y2, alpha2, beta2)."""
        batch = stack_shafts([self])
        return {k: v[0] for k, v in shaft_matrices(**batch).items()}


def stack_shafts(elements) -> dict:
    """Parameters of several elements as arrays over elements (for vectorised assembly)."""
    f = lambda get: jnp.stack([jnp.asarray(get(e), dtype=float) for e in elements])
    return dict(
        L=f(lambda e: e.L), idl=f(lambda e: e.idl), odl=f(lambda e: e.odl),
        rho=f(lambda e: e.material.rho), E=f(lambda e: e.material.E),
        G_s=f(lambda e: e.material.G_s), eta_v=f(lambda e: e.eta_v), eta_h=f(lambda e: e.eta_h),
        shear=f(lambda e: float(e.shear_effects)), rotary=f(lambda e: float(e.rotary_inertia)),
        gyro=f(lambda e: float(e.gyroscopic)),
        hutchinson=f(lambda e: float(e.shear_method_calc == "hutchinson")),
    )


def shear_coefficient(r, nu, hutchinson):
    """Shear coefficient kappa of a hollow circle, diameter ratio ``r = idl/odl``.

    Cowper (1966): 6(1+nu)(1+r^2)^2 / [(7+6nu)(1+r^2)^2 + (20+12nu) r^2].
    Hutchinson (2001): 6(1+nu)^2(1+r^2)^2 / [(7+12nu+4nu^2)(1+r^2)^2 + 4(5+6nu+2nu^2) r^2].
    """
    s = (1 + r**2) ** 2
    cowper = 6 * (1 + nu) * s / ((7 + 6 * nu) * s + (20 + 12 * nu) * r**2)
    hutch = 6 * (1 + nu) ** 2 * s / ((7 + 12 * nu + 4 * nu**2) * s + 4 * (5 + 6 * nu + 2 * nu**2) * r**2)
    return jnp.where(hutchinson > 0.5, hutch, cowper)


# Selection matrices: local 8-DOF vector -> planar (w1, slope1, w2, slope2).
_T_XZ = np.zeros((4, 8))
_T_XZ[[0, 1, 2, 3], [0, 3, 4, 7]] = 1.0
_T_YZ = np.zeros((4, 8))
_T_YZ[[0, 1, 2, 3], [1, 2, 5, 6]] = [1.0, -1.0, 1.0, -1.0]


def _symmetric(x):
    return jnp.einsum("ai,...ab,bj->...ij", _T_XZ, x, _T_XZ) + jnp.einsum("ai,...ab,bj->...ij", _T_YZ, x, _T_YZ)


def _cross(x):
    return jnp.einsum("ai,...ab,bj->...ij", _T_XZ, x, _T_YZ) - jnp.einsum("ai,...ab,bj->...ij", _T_YZ, x, _T_XZ)


def shaft_matrices(L, idl, odl, rho, E, G_s, eta_v, eta_h, shear, rotary, gyro, hutchinson):
    """Element matrices for arrays of elements (leading axis = element).

    **Returns:** dict of (n_el, 8, 8) arrays: ``M`` (translational + rotary
    inertia), ``K`` (bending stiffness times cos g_h), ``G`` (gyroscopic, ROSS
    sign), ``C_v`` (internal viscous damping), ``K_v`` (its circulatory matrix per
    unit speed, rad/s) and ``K_h`` (hysteretic circulatory matrix ``sin g_h K_c``).
    """
    A = jnp.pi * (odl**2 - idl**2) / 4
    I = jnp.pi * (odl**4 - idl**4) / 64
    nu = E / (2 * G_s) - 1
    kappa = shear_coefficient(idl / odl, nu, hutchinson)
    phi = shear * 12 * E * I / (kappa * G_s * A * L**2)
    L_, p = L[:, None, None], phi[:, None, None]
    one = jnp.ones_like(L_)

    # fmt: off
    m1 = 312 + 588 * p + 280 * p**2
    m2 = (44 + 77 * p + 35 * p**2) * L_
    m3 = 108 + 252 * p + 140 * p**2
    m4 = -(26 + 63 * p + 35 * p**2) * L_
    m5 = (8 + 14 * p + 7 * p**2) * L_**2
    m6 = -(6 + 14 * p + 7 * p**2) * L_**2
    mt_pattern = jnp.concatenate([
        jnp.concatenate([m1, m2, m3, m4], -1),
        jnp.concatenate([m2, m5, -m4, m6], -1),
        jnp.concatenate([m3, -m4, m1, -m2], -1),
        jnp.concatenate([m4, m6, -m2, m5], -1)], -2) / (840 * (1 + p) ** 2)
    r2 = (3 - 15 * p) * L_
    r3 = (4 + 5 * p + 10 * p**2) * L_**2
    r4 = (-1 - 5 * p + 5 * p**2) * L_**2
    mr_pattern = jnp.concatenate([
        jnp.concatenate([36 * one, r2, -36 * one, r2], -1),
        jnp.concatenate([r2, r3, -r2, r4], -1),
        jnp.concatenate([-36 * one, -r2, 36 * one, -r2], -1),
        jnp.concatenate([r2, r4, -r2, r3], -1)], -2) / (30 * L_ * (1 + p) ** 2)
    kb_pattern = jnp.concatenate([
        jnp.concatenate([12 * one, 6 * L_, -12 * one, 6 * L_], -1),
        jnp.concatenate([6 * L_, (4 + p) * L_**2, -6 * L_, (2 - p) * L_**2], -1),
        jnp.concatenate([-12 * one, -6 * L_, 12 * one, -6 * L_], -1),
        jnp.concatenate([6 * L_, (2 - p) * L_**2, -6 * L_, (4 + p) * L_**2], -1)], -2) / ((1 + p) * L_**3)
    # fmt: on

    m_t = (rho * A * L)[:, None, None] * mt_pattern      # consistent translational mass
    m_r = (rho * I)[:, None, None] * mr_pattern           # rotary inertia
    k_b = (E * I)[:, None, None] * kb_pattern
    sin_h = eta_h / jnp.sqrt(1 + eta_h**2)
    cos_h = 1 / jnp.sqrt(1 + eta_h**2)
    c_t = (eta_v * L)[:, None, None] * mt_pattern        # eta_v/(rho A) * m_t
    return dict(
        M=_symmetric(m_t) + rotary[:, None, None] * _symmetric(m_r),
        K=cos_h[:, None, None] * _symmetric(k_b),
        G=gyro[:, None, None] * 2 * _cross(m_r),
        C_v=_symmetric(c_t),
        K_v=_cross(c_t),
        K_h=sin_h[:, None, None] * _cross(k_b),
    )
