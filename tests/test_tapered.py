"""Tapered (conical) shaft elements: ``ShaftElement(..., idr=, odr=)``.

Checked against ROSS 2.3 (petrobras/ross), whose tapered Timoshenko element
(Genta & Gugliotta, J. Sound Vib. 120 (1988) 175-182) rotorjax implements:
the lateral 8x8 blocks of the element matrices and the lateral eigenvalues of
small tapered rotors (ROSS ``run_modal(sparse=False)``). ROSS carries 6 DOF per
node (x, y, z, alpha, beta, theta); rotorjax's (x, y, alpha, beta) are ROSS's
DOFs 0, 1, 3, 4 of each node, same signs, and ROSS's lateral modes are selected
by their eigenvector share on those DOFs (exactly 0 or 1: the axial and
torsional DOFs are uncoupled). Also: convergence of a stepped (uniform-element)
model to the tapered one, the input checks, a gradient w.r.t. a right diameter,
and that uniform elements are untouched by the new arguments.

References: ROSS, https://github.com/petrobras/ross (Timbó et al., JOSS 2020);
Genta & Gugliotta (1988); Nelson, J. Mech. Des. 102 (1980) 793-803.
"""

import equinox as eqx
import jax
import numpy as np
import pytest
import scipy.linalg

import rotorjax as rj

rs = pytest.importorskip("ross")

# ---- tolerances (each named once) ------------------------------------------
# Element matrices: the same closed-form polynomial entries evaluated in two
# float64 codes; observed 2e-16 of the largest entry, the brief asks 1e-10.
# 1e-12 (a few thousand ulp) is tight enough to catch any wrong coefficient.
MATRIX_RTOL = 1e-12
# Natural frequencies and log decs vs ROSS: LAPACK on two different but
# equivalent state matrices (uniform rotors agree to ~1e-12, tests/test_ross.py);
# the brief asks 1e-6, which leaves about five orders of margin.
MODAL_RTOL = 1e-6
# Log decs are compared relative to the largest |log dec| at that speed (an
# undamped-ish mode's tiny log dec carries the absolute round-off of Re lambda).
LOG_DEC_RTOL = 1e-6
# A ROSS mode is lateral when this share of its displacement norm lies on
# (x, y, alpha, beta); the shares are exactly 0 or 1, so 0.5 is safe.
LATERAL_SHARE = 0.5
# Stepped model: the observed convergence order of the first three natural
# frequencies must exceed this (midpoint stepping of A(z), I(z) is O(h^2)).
MIN_ORDER = 1.5
# Finest stepped model (32 uniform elements) vs the tapered model with 64
# elements: the O(h^2) stepping error at N = 32 is 2.1e-4 relative here
# (observed; C / N^2 from the coarser meshes agrees), so 3e-4.
STEPPED_RTOL = 3e-4
# Tapered model with 64 elements vs the extrapolated limit: its own O(h^2)
# shear error is 7e-5 here (observed), so 1e-4.
TAPERED_LIMIT_RTOL = 1e-4
# Euler-Bernoulli tapered elements integrate A(z), I(z) exactly: order 4
# (observed 3.8-3.9); 3.5 separates it from the h^2 of the Timoshenko case.
EB_MIN_ORDER = 3.5
# Ritz integrals by 20-point Gauss quadrature (exact for these polynomials) vs
# the closed-form entries: round-off of the sums, a few ulp.
RITZ_RTOL = 1e-12
# Gradient vs central finite difference: the brief's 1e-6. With the step
# FD_STEP (relative) the truncation error is ~2.5e-8 (observed 2.5e-6 at 1e-3,
# scaling h^2) and the round-off of the eigenvalues (~1e-12 relative) over 2h
# is ~5e-8; observed agreement 5e-8.
GRAD_RTOL = 1e-6
FD_STEP = 1e-4

ROSS_DOF = 6
ROSS_LATERAL = np.array([0, 1, 3, 4])  # x, y, alpha, beta inside ROSS's 6 DOF per node
SPEEDS = (0.0, 400.0, 1000.0)          # rad/s
NUM_MODES = 8


def _lateral(n_nodes):
    return (ROSS_DOF * np.arange(n_nodes)[:, None] + ROSS_LATERAL).ravel()


def _nu():
    steel = rj.examples.steel()
    return steel.E / (2 * steel.G_s) - 1


# ---- element matrices -------------------------------------------------------

ELEMENTS = {
    "solid_cone": dict(L=0.25, idl=0.0, odl=0.05, idr=0.0, odr=0.08),
    "hollow": dict(L=0.3, idl=0.01, odl=0.05, idr=0.025, odr=0.07),
    "hollow_narrowing_bore_widening": dict(L=0.2, idl=0.03, odl=0.09, idr=0.01, odr=0.06),
    "euler_bernoulli": dict(L=0.3, idl=0.01, odl=0.05, idr=0.025, odr=0.07, shear_effects=False,
                            rotary_inertia=False),
    "no_rotary_inertia": dict(L=0.3, idl=0.01, odl=0.05, idr=0.025, odr=0.07, rotary_inertia=False),
    "only_odr": dict(L=0.25, idl=0.02, odl=0.05, odr=0.04),
    "hutchinson": dict(L=0.25, idl=0.01, odl=0.05, idr=0.02, odr=0.08, shear_method_calc="hutchinson"),
}


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_element_matrices_vs_ross(name):
    kw = ELEMENTS[name]
    ours = rj.ShaftElement(material=rj.examples.steel(), **kw)
    assert ours.tapered
    theirs = rs.ShaftElement(material=rs.materials.steel, **kw)
    if kw.get("shear_method_calc") == "hutchinson":
        # ROSS 2.3's Hutchinson kappa lacks a factor (1 + nu) (rotorjax uses the
        # correct Hutchinson 2001 coefficient, see tests/test_elements.py); its
        # matrices read only phi ~ 1/kappa, so correct phi and compare the rest.
        theirs.phi = theirs.phi / (1 + _nu())
    mats = ours.matrices()
    idx = _lateral(2)
    for key, ross_matrix in (("M", theirs.M()), ("K", theirs.K()), ("G", theirs.G())):
        expected = np.asarray(ross_matrix)[np.ix_(idx, idx)]
        np.testing.assert_allclose(np.asarray(mats[key]), expected, rtol=0,
                                   atol=MATRIX_RTOL * np.abs(expected).max(), err_msg=key)


def test_damping_matrices_of_tapered_element():
    """K = cos(g_h) K_b and K_h = sin(g_h) cross(K_b) with the tapered K_b;
    C_v, K_v = eta_v L times the uniform consistent pattern (module docstring)."""
    kw = dict(L=0.3, idl=0.01, odl=0.05, idr=0.025, odr=0.07)
    steel = rj.examples.steel()
    plain = rj.ShaftElement(material=steel, **kw).matrices()
    eta_h, eta_v = 0.05, 40.0
    damped = rj.ShaftElement(material=steel, eta_h=eta_h, eta_v=eta_v, **kw).matrices()
    sin_h, cos_h = eta_h / np.sqrt(1 + eta_h**2), 1 / np.sqrt(1 + eta_h**2)
    scale = np.abs(np.asarray(plain["K"])).max()
    np.testing.assert_allclose(np.asarray(damped["K"]), cos_h * np.asarray(plain["K"]), rtol=0,
                               atol=MATRIX_RTOL * scale)
    # cross(k) from sym(k): swap the planes of the column DOFs (x -> y, beta -> -alpha).
    swap = np.zeros((8, 8))
    for a, b, s in ((0, 1, 1.0), (1, 0, -1.0), (3, 2, -1.0), (2, 3, 1.0)):
        swap[a, b] = swap[a + 4, b + 4] = s
    k_cross = np.asarray(plain["K"]) @ swap
    np.testing.assert_allclose(np.asarray(damped["K_h"]), sin_h * k_cross, rtol=0, atol=MATRIX_RTOL * scale)
    # C_v, K_v: eta_v L times the uniform consistent pattern at the element's
    # mid-section shear parameter, which is that of the uniform element with the
    # mid diameters (same A_m, I_m and kappa): the same matrices up to round-off.
    mid = rj.ShaftElement(kw["L"], (kw["idl"] + kw["idr"]) / 2, (kw["odl"] + kw["odr"]) / 2, steel,
                          eta_v=eta_v).matrices()
    for key in ("C_v", "K_v"):
        expected = np.asarray(mid[key])
        np.testing.assert_allclose(np.asarray(damped[key]), expected, rtol=0,
                                   atol=MATRIX_RTOL * np.abs(expected).max(), err_msg=key)
    np.testing.assert_allclose(np.asarray(damped["K_v"]), np.asarray(damped["C_v"]) @ swap, rtol=0,
                               atol=MATRIX_RTOL * np.abs(np.asarray(mid["C_v"])).max())
    c_v = np.asarray(damped["C_v"])   # rigid translation: the whole eta_v L
    np.testing.assert_allclose(c_v[0, 0] + c_v[0, 4] + c_v[4, 0] + c_v[4, 4], eta_v * kw["L"], rtol=1e-12)


def test_mass_is_exact_frustum():
    steel = rj.examples.steel()
    L, idl, odl, idr, odr = 0.4, 0.01, 0.06, 0.03, 0.05
    rotor = rj.Rotor([rj.ShaftElement(L, idl, odl, steel, idr=idr, odr=odr),
                      rj.ShaftElement(0.1, 0.0, 0.05, steel)])
    frustum = np.pi * L / 12 * (odl**2 + odl * odr + odr**2 - (idl**2 + idl * idr + idr**2))
    cylinder = np.pi * (0.05**2) / 4 * 0.1
    np.testing.assert_allclose(float(rotor.m), steel.rho * (frustum + cylinder), rtol=1e-14)
    ross = rs.ShaftElement(L, idl, odl, idr=idr, odr=odr, material=rs.materials.steel)
    np.testing.assert_allclose(steel.rho * frustum, ross.m, rtol=1e-14)


# ---- tapered rotors vs ROSS run_modal ---------------------------------------

def _cone(n, od0, od1, id0=0.0, id1=0.0):
    """(idl, odl, idr, odr) of n equal elements of a linear taper."""
    od, i_d = np.linspace(od0, od1, n + 1), np.linspace(id0, id1, n + 1)
    return [(i_d[k], od[k], i_d[k + 1], od[k + 1]) for k in range(n)]


ROTORS = {
    # A solid cone Ø60 -> Ø40 mm, 5 x 0.2 m, a disk at node 2, lightly damped
    # anisotropic bearings.
    "cone": dict(L=0.2, geometry=_cone(5, 0.06, 0.04), disk=2,
                 bearing=dict(kxx=1e6, kyy=0.8e6, cxx=200.0, cyy=150.0)),
    # A hollow shaft: a tapered section, a uniform middle, a tapered end (mixed
    # tapered/uniform elements), cross-coupled damped bearings.
    "hollow_cross_coupled": dict(L=0.25, geometry=[(0.02, 0.05, 0.02, 0.07), (0.02, 0.07, 0.02, 0.07),
                                                   (0.02, 0.07, 0.02, 0.07), (0.02, 0.07, 0.01, 0.04)],
                                 disk=2, bearing=dict(kxx=1e6, kyy=0.8e6, kxy=2e5, kyx=-1.5e5,
                                                      cxx=300.0, cyy=250.0, cxy=20.0, cyx=-15.0)),
}


def _rj_rotor(L, geometry, disk, bearing):
    steel = rj.examples.steel()
    shaft = [rj.ShaftElement(L, idl, odl, steel, idr=idr, odr=odr) for idl, odl, idr, odr in geometry]
    disks = [rj.DiskElement.from_geometry(disk, steel, 0.07, 0.05, 0.28)]
    n = len(geometry)
    return rj.Rotor(shaft, disks, [rj.BearingElement(k, **bearing) for k in (0, n)])


def _ross_rotor(L, geometry, disk, bearing):
    steel = rs.materials.steel
    shaft = [rs.ShaftElement(L, idl, odl, idr=idr, odr=odr, material=steel) for idl, odl, idr, odr in geometry]
    disks = [rs.DiskElement.from_geometry(n=disk, material=steel, width=0.07, i_d=0.05, o_d=0.28)]
    n = len(geometry)
    return rs.Rotor(shaft, disks, [rs.BearingElement(k, **bearing) for k in (0, n)])


def _ross_lateral_evalues(rotor, speed):
    """ROSS's lateral eigenvalues (Im > 0, ascending) at `speed`.

    ``run_modal(speed, num_modes, sparse=False)`` returns exactly
    ``rotor._eigen(speed, num_modes=num_modes, sparse=False)`` (its evalues and
    evectors) wrapped in a ``ModalResults``, whose mode-shape post-processing is
    numba-compiled on first use (~20-30 s); the eigen-solve is called directly.
    """
    evalues, evectors = rotor._eigen(speed, num_modes=2 * rotor.ndof, sparse=False)
    shapes = evectors[: rotor.ndof]
    lat = _lateral(len(rotor.nodes))
    share = np.sum(np.abs(shapes[lat]) ** 2, 0) / np.sum(np.abs(shapes) ** 2, 0)
    lam = evalues[(share > LATERAL_SHARE) & (evalues.imag > 0)]
    return lam[np.argsort(lam.imag)]


@pytest.fixture(scope="module")
def rotors():
    return {k: _rj_rotor(**v) for k, v in ROTORS.items()}


@pytest.mark.parametrize("case", list(ROTORS))
def test_rotor_modal_vs_ross(rotors, case):
    ross_rotor = _ross_rotor(**ROTORS[case])
    rotor = rotors[case]
    assert any(e.tapered for e in rotor.shaft_elements)
    for speed in SPEEDS:
        ours = rj.modal(rotor, speed, num_modes=NUM_MODES)
        lam = _ross_lateral_evalues(ross_rotor, speed)[:NUM_MODES]
        assert bool(np.all(ours.valid))
        np.testing.assert_allclose(np.asarray(ours.wn), np.abs(lam), rtol=MODAL_RTOL, err_msg=f"wn @ {speed}")
        zeta = -lam.real / np.abs(lam)
        ross_log_dec = 2 * np.pi * zeta / np.sqrt(1 - zeta**2)   # ROSS run_modal's formula
        np.testing.assert_allclose(np.asarray(ours.log_dec), ross_log_dec, rtol=0,
                                   atol=LOG_DEC_RTOL * np.abs(ross_log_dec).max(), err_msg=f"log dec @ {speed}")
        assert np.abs(ross_log_dec).max() > 1e-3  # the bearings do damp these modes


# ---- stepped (uniform) model -> tapered model -------------------------------

TAPER = dict(L=1.2, od0=0.1, od1=0.05, id0=0.02, id1=0.02)  # a hollow cone, m
SUPPORT = 5e7                                               # N/m, both ends
STEPPED = (4, 8, 16, 32)                                    # uniform elements
TAPERED = (4, 8, 16, 32, 64, 128)                           # tapered elements
EULER_BERNOULLI = (4, 8, 16, 64)                            # tapered, shear_effects=False
PLANAR = np.array([0, 3, 4, 7])                             # x1, beta1, x2, beta2 of an element


def _taper_model(n, tapered, shear=True):
    steel, h = rj.examples.steel(), TAPER["L"] / n
    geometry = _cone(n, TAPER["od0"], TAPER["od1"], TAPER["id0"], TAPER["id1"])
    if tapered:
        return [rj.ShaftElement(h, idl, odl, steel, idr=idr, odr=odr, shear_effects=shear)
                for idl, odl, idr, odr in geometry]
    return [rj.ShaftElement(h, (idl + idr) / 2, (odl + odr) / 2, steel, shear_effects=shear)
            for idl, odl, idr, odr in geometry]


def _planar_frequencies(K_el, M_el, n_freq=3):
    """First natural frequencies (rad/s) of the xz plane of a shaft of these
    (n, 8, 8) element matrices on two end springs (the planes are uncoupled)."""
    n = len(K_el)
    K, M = np.zeros((2 * n + 2, 2 * n + 2)), np.zeros((2 * n + 2, 2 * n + 2))
    for j in range(n):
        K[2 * j:2 * j + 4, 2 * j:2 * j + 4] += K_el[j][np.ix_(PLANAR, PLANAR)]
        M[2 * j:2 * j + 4, 2 * j:2 * j + 4] += M_el[j][np.ix_(PLANAR, PLANAR)]
    K[0, 0] += SUPPORT
    K[-2, -2] += SUPPORT
    return np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, n_freq - 1]))


@pytest.fixture(scope="module")
def taper_frequencies():
    """First three frequencies of every mesh; all element matrices in one
    vectorised `shaft_matrices` call (a mixed tapered/uniform batch)."""
    from rotorjax._elements.shaft import shaft_matrices, stack_shafts

    models = {("stepped", n): _taper_model(n, False) for n in STEPPED}
    models |= {("tapered", n): _taper_model(n, True) for n in TAPERED}
    models |= {("euler_bernoulli", n): _taper_model(n, True, shear=False) for n in EULER_BERNOULLI}
    mats = shaft_matrices(**stack_shafts([e for m in models.values() for e in m]))
    K_all, M_all = np.asarray(mats["K"]), np.asarray(mats["M"])
    out, start = {}, 0
    for key, elements in models.items():
        out[key] = _planar_frequencies(K_all[start:start + len(elements)], M_all[start:start + len(elements)])
        start += len(elements)
    return out


def _order(errors):
    """Observed orders between successive meshes (N doubling)."""
    return np.log2(errors[:-1] / errors[1:])


def test_stepped_model_converges_to_tapered(taper_frequencies):
    f = taper_frequencies
    # The continuous-taper limit: the tapered Timoshenko element converges like
    # h^2 (see the next test), so Richardson-extrapolate its two finest meshes.
    limit = (4 * f["tapered", 128] - f["tapered", 64]) / 3
    errors = np.array([np.abs(f["stepped", n] / limit - 1) for n in STEPPED])
    assert np.all(np.diff(errors, axis=0) < 0), errors          # monotone, every mode
    assert np.all(_order(errors) > MIN_ORDER), _order(errors)  # ~ 1/N^2
    np.testing.assert_allclose(f["stepped", STEPPED[-1]], f["tapered", 64], rtol=STEPPED_RTOL)
    np.testing.assert_allclose(f["tapered", 64], limit, rtol=TAPERED_LIMIT_RTOL)


def test_tapered_element_convergence_order(taper_frequencies):
    """Euler-Bernoulli tapered elements (exact Hermite integrals) converge like
    h^4; with shear the uniform-element shape functions keep the shear strain
    constant in each element while the exact one varies with A(z): h^2, the
    Genta-Gugliotta / ROSS formulation's own rate."""
    f = taper_frequencies
    eb = np.array([np.abs(f["euler_bernoulli", n] / f["euler_bernoulli", 64] - 1) for n in EULER_BERNOULLI[:-1]])
    assert np.all(_order(eb) > EB_MIN_ORDER), _order(eb)
    limit = (4 * f["tapered", 128] - f["tapered", 64]) / 3
    timo = np.array([np.abs(f["tapered", n] / limit - 1) for n in TAPERED[2:-1]])
    assert np.all(np.diff(timo, axis=0) < 0), timo
    assert np.all(_order(timo) > MIN_ORDER), _order(timo)


def test_tapered_element_is_ritz_integral():
    """M, K of a tapered element are the exact Ritz integrals of Nelson's
    uniform-element shape functions (at the mid-section phi) against rho A(z),
    rho I(z), E I(z) and kappa G A(z) (20-point Gauss-Legendre, exact here)."""
    from rotorjax._elements.shaft import shear_coefficient

    steel, nu = rj.examples.steel(), _nu()
    L, idl, odl, idr, odr = 0.3, 0.01, 0.05, 0.025, 0.07
    x, w = np.polynomial.legendre.leggauss(20)
    x, w = (x + 1) / 2, w / 2
    d_in, d_out = idl + (idr - idl) * x, odl + (odr - odl) * x
    A, I = np.pi * (d_out**2 - d_in**2) / 4, np.pi * (d_out**4 - d_in**4) / 64
    A_m, I_m = np.pi * (((odl + odr) / 2) ** 2 - ((idl + idr) / 2) ** 2) / 4, \
        np.pi * (((odl + odr) / 2) ** 4 - ((idl + idr) / 2) ** 4) / 64
    kappa = float(shear_coefficient((idl + idr) / (odl + odr), nu, 0.0))
    p = 12 * steel.E * I_m / (kappa * steel.G_s * A_m * L**2)
    one, zero = np.ones_like(x), np.zeros_like(x)
    # (x1, beta1, x2, beta2): deflection N, rotation P, their z-derivatives
    N = np.array([1 - 3 * x**2 + 2 * x**3 + p * (1 - x), L * (x - 2 * x**2 + x**3 + p * (x - x**2) / 2),
                  3 * x**2 - 2 * x**3 + p * x, L * (-(x**2) + x**3 + p * (x**2 - x) / 2)]) / (1 + p)
    dN = np.array([-6 * x + 6 * x**2 - p, L * (1 - 4 * x + 3 * x**2 + p * (1 - 2 * x) / 2),
                   6 * x - 6 * x**2 + p, L * (-2 * x + 3 * x**2 + p * (2 * x - 1) / 2)]) / ((1 + p) * L)
    P = np.array([6 * (x**2 - x) / L, 1 - 4 * x + 3 * x**2 + p * (1 - x), -6 * (x**2 - x) / L,
                  -2 * x + 3 * x**2 + p * x]) / (1 + p)
    dP = np.array([6 * (2 * x - 1) / L, -4 + 6 * x - p * one, -6 * (2 * x - 1) / L, -2 + 6 * x + p + zero]) / (
        (1 + p) * L)
    gauss = lambda c, a, b: L * np.einsum("q,q,iq,jq->ij", w, c, a, b)
    m_t = gauss(steel.rho * A, N, N)
    m_r = gauss(steel.rho * I, P, P)
    k = gauss(steel.E * I, dP, dP) + gauss(kappa * steel.G_s * A, dN - P, dN - P)
    full = rj.ShaftElement(L, idl, odl, steel, idr=idr, odr=odr).matrices()
    no_ri = rj.ShaftElement(L, idl, odl, steel, idr=idr, odr=odr, rotary_inertia=False).matrices()
    plane = lambda m: np.asarray(m)[np.ix_(PLANAR, PLANAR)]
    for name, ours, exact in (("m_t", plane(no_ri["M"]), m_t), ("m_r", plane(full["M"]) - plane(no_ri["M"]), m_r),
                              ("k", plane(full["K"]), k)):
        np.testing.assert_allclose(ours, exact, rtol=0, atol=RITZ_RTOL * np.abs(exact).max(), err_msg=name)


# ---- input checks ------------------------------------------------------------

@pytest.mark.parametrize("kwargs, field", [
    (dict(idr=0.06, odr=0.05), "ShaftElement.(idr, odr)"),
    (dict(idr=0.05, odr=0.05), "ShaftElement.(idr, odr)"),
    (dict(idr=-0.01, odr=0.05), "ShaftElement.idr"),
    (dict(odr=0.0), "ShaftElement.odr"),
    (dict(odr=-0.04), "ShaftElement.odr"),
    (dict(idr=0.07), "ShaftElement.(idr, odr)"),    # odr defaults to odl = 0.05 < idr
])
def test_invalid_right_diameters(kwargs, field):
    with pytest.raises(ValueError, match=field.replace("(", r"\(").replace(")", r"\)") + "=.* is invalid"):
        rj.ShaftElement(0.2, 0.01, 0.05, rj.examples.steel(), **kwargs)


# ---- gradient ----------------------------------------------------------------

def test_gradient_of_first_frequency_wrt_odr(rotors):
    rotor = rotors["cone"]
    where = lambda r: r.shaft_elements[2].odr
    odr0 = float(where(rotor))

    def wn0(odr):
        return rj.modal(eqx.tree_at(where, rotor, odr), 400.0, num_modes=NUM_MODES).wn[0]

    grad = float(jax.grad(wn0)(jax.numpy.asarray(odr0)))
    h = FD_STEP * odr0
    fd = (float(wn0(odr0 + h)) - float(wn0(odr0 - h))) / (2 * h)
    assert abs(grad) > 0
    np.testing.assert_allclose(grad, fd, rtol=GRAD_RTOL)


# ---- uniform elements are unchanged -------------------------------------------

@pytest.mark.parametrize("extra", [dict(), dict(eta_v=30.0, eta_h=0.02, shear_method_calc="hutchinson")])
def test_uniform_with_explicit_right_diameters(extra):
    steel = rj.examples.steel()
    plain = rj.ShaftElement(0.25, 0.01, 0.05, steel, **extra)
    explicit = rj.ShaftElement(0.25, 0.01, 0.05, steel, idr=0.01, odr=0.05, **extra)
    only_odr = rj.ShaftElement(0.25, 0.01, 0.05, steel, odr=0.05, **extra)
    for el in (plain, explicit, only_odr):
        assert el.tapered is False and el.idr is None and el.odr is None
    assert jax.tree_util.tree_structure(explicit) == jax.tree_util.tree_structure(plain)
    a, b = plain.matrices(), explicit.matrices()
    for key in a:
        assert np.array_equal(np.asarray(a[key]), np.asarray(b[key])), key
    # A mixed shaft leaves its uniform elements' matrices bit-identical.
    tapered = rj.ShaftElement(0.25, 0.01, 0.05, steel, idr=0.02, odr=0.07)
    from rotorjax._elements.shaft import shaft_matrices, stack_shafts
    mixed = shaft_matrices(**stack_shafts([plain, tapered, plain]))
    for key in a:
        assert np.array_equal(np.asarray(mixed[key][0]), np.asarray(a[key])), key
        assert np.array_equal(np.asarray(mixed[key][2]), np.asarray(a[key])), key
        assert np.all(np.isfinite(np.asarray(mixed[key][1]))), key
