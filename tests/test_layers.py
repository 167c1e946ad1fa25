"""Parallel shaft layers and shaft Rayleigh damping (``ShaftElement(alpha, beta)``).

- A layered rotor (a sleeve over part of the shaft) assembles to the hand-summed
  element matrices, and two layers of one material (a solid core and a tube
  over it) equal one solid element of the outer diameter. That identity is
  exact only for Euler-Bernoulli elements (``shear_effects=False``): A, I and
  so M, K, G add over the layers, but the Timoshenko shear parameter
  ``phi = 12 E I / (kappa G A L^2)`` of each layer differs from the combined
  section's, so with shear the sum is a different (ROSS's) model.
- Bad layer inputs (a gap, unequal L, decreasing n) raise naming the elements.
- Rayleigh damping: the global C of a rotor with no other damping is
  ``alpha M_shaft + beta K_shaft``; with mass-proportional damping only and
  undamped supports, every mode at zero speed (no gyroscopic coupling) has
  the damping ratio ``alpha / (2 wn)`` (C = alpha M diagonalises with M and K).
"""

import equinox as eqx
import jax
import numpy as np
import pytest

import rotorjax as rj
from rotorjax import BearingElement, ShaftElement

# Sums of the same element matrices in another order: round-off of a few ulp
# of the largest entry.
SUM_RTOL = 1e-14
# A(d2) = A(d1) + A(d1..d2) and the same for I: exact in reals, a few ulp in floats.
COMBINED_RTOL = 1e-13
# Damping ratio from a 4N x 4N eigenproblem vs the closed form alpha / (2 wn).
ZETA_RTOL = 1e-9
L = 0.2            # m, element length
D_CORE, D_SLEEVE = 0.05, 0.08  # m, shaft and sleeve outer diameters
KEYS = ("M", "K", "G", "C", "K_v", "K_h")


@pytest.fixture(scope="module")
def steel():
    return rj.examples.steel()


def _layered(steel, **sleeve):
    """Five shaft positions, a sleeve over positions 1 and 2 (the sleeve element
    at 2 is tapered and internally damped)."""
    core = [ShaftElement(L, 0.0, D_CORE, steel, eta_v=50.0, tag=f"core{i}") for i in range(5)]
    sleeves = [ShaftElement(L, D_CORE, D_SLEEVE, steel, n=1, tag="sleeve1", **sleeve),
               ShaftElement(L, D_CORE, D_SLEEVE, steel, n=2, odr=0.07, eta_h=0.01, tag="sleeve2", **sleeve)]
    shaft = [core[0], core[1], sleeves[0], core[2], sleeves[1], core[3], core[4]]
    bearings = [BearingElement(0, kxx=1e7, kyy=8e6, cxx=100.0), BearingElement(5, kxx=1e7, cxx=100.0)]
    return rj.Rotor(shaft, [rj.DiskElement(3, 20.0, 0.1, 0.2)], bearings)


def _hand_assembled(rotor, speed=0.0):
    """Global matrices summed element by element in NumPy (shaft at its n, then
    disks and bearings), from each element's own `matrices()`."""
    n = rotor.ndof
    out = {k: np.zeros((n, n)) for k in KEYS}
    for e in rotor.shaft_elements:
        el = {k: np.asarray(v) for k, v in e.matrices().items()}
        i = 4 * e.n + np.arange(8)
        for k in ("M", "K", "G", "K_v", "K_h"):
            out[k][np.ix_(i, i)] += el[k]
        out["C"][np.ix_(i, i)] += el["C_v"] + el.get("C_r", 0.0)
    for d in rotor.disk_elements:
        dm, dg = (np.asarray(a) for a in d.matrices())
        i = 4 * d.n + np.arange(4)
        out["M"][np.ix_(i, i)] += dm
        out["G"][np.ix_(i, i)] += dg
    for b in rotor.bearing_elements:
        bk, bc, _ = (np.asarray(a) for a in b.matrices(speed))
        i = 4 * b.n + np.arange(2)
        out["K"][np.ix_(i, i)] += bk
        out["C"][np.ix_(i, i)] += bc
    return out


def _assert_close(ours, expected, rtol, what):
    scale = np.abs(expected).max()
    np.testing.assert_allclose(np.asarray(ours), expected, rtol=0, atol=rtol * scale, err_msg=what)


@pytest.mark.parametrize("rayleigh", [{}, dict(alpha=3.0, beta=2e-5)], ids=["plain", "rayleigh"])
def test_layers_assemble_to_the_hand_sum(steel, rayleigh):
    rotor = _layered(steel, **rayleigh)
    assert rotor.has_layers and rotor.n_nodes == 6
    assert [e.n for e in rotor.shaft_elements] == [0, 1, 1, 2, 2, 3, 4]
    np.testing.assert_array_equal(np.asarray(rotor.nodes_pos), L * np.arange(6))
    sm = rj.assemble(rotor, 300.0)
    expected = _hand_assembled(rotor, 300.0)
    for k in KEYS:
        _assert_close(getattr(sm, k), expected[k], SUM_RTOL, k)
    # The sleeve adds stiffness where it sits: positions 1 and 2 only.
    bare = rj.Rotor([e for e in rotor.shaft_elements if not e.tag.startswith("sleeve")], rotor.disk_elements,
                    rotor.bearing_elements)
    diff = np.abs(np.asarray(sm.K - rj.assemble(bare, 300.0).K)).sum(0).reshape(-1, 4).sum(1)
    assert np.all(diff[[1, 2, 3]] > 0) and np.all(diff[[0, 4, 5]] == 0)


def test_two_layers_equal_the_combined_section_without_shear(steel):
    """Euler-Bernoulli (shear_effects=False): core 0..d1 plus tube d1..d2 = solid d2."""
    kw = dict(shear_effects=False)
    core = [ShaftElement(L, 0.0, D_CORE, steel, **kw) for _ in range(4)]
    layered = rj.Rotor([core[0], core[1], ShaftElement(L, D_CORE, D_SLEEVE, steel, n=1, **kw), core[2], core[3]],
                       bearing_elements=[BearingElement(0, kxx=1e7, cxx=0.0), BearingElement(4, kxx=1e7, cxx=0.0)])
    solid = rj.Rotor([core[0], ShaftElement(L, 0.0, D_SLEEVE, steel, **kw), core[2], core[3]],
                     bearing_elements=layered.bearing_elements)
    a, b = rj.assemble(layered, 500.0), rj.assemble(solid, 500.0)
    for k in ("M", "K", "G"):
        _assert_close(getattr(a, k), np.asarray(getattr(b, k)), COMBINED_RTOL, k)
    assert float(layered.m) == pytest.approx(float(solid.m), rel=COMBINED_RTOL)


def test_consecutive_rotor_is_unchanged(steel):
    """Explicit consecutive n, n=None and a mix build the same rotor (no layers)."""
    plain = rj.Rotor([ShaftElement(L, 0.0, D_CORE, steel) for _ in range(3)])
    explicit = rj.Rotor([ShaftElement(L, 0.0, D_CORE, steel, n=i) for i in range(3)])
    mixed = rj.Rotor([ShaftElement(L, 0.0, D_CORE, steel), ShaftElement(L, 0.0, D_CORE, steel, n=1),
                      ShaftElement(L, 0.0, D_CORE, steel)])
    assert not plain.has_layers and plain.n_nodes == 4
    assert bool(eqx.tree_equal(plain, explicit)) and bool(eqx.tree_equal(plain, mixed))


@pytest.mark.parametrize("shaft, names", [
    (lambda s: [ShaftElement(L, 0.0, D_CORE, s), ShaftElement(L, 0.0, D_CORE, s, n=2)],
     ["shaft_elements[1].n=2", "shaft_elements[0].n=0", "nodes 1..2", "gap"]),
    (lambda s: [ShaftElement(L, 0.0, D_CORE, s, n=1)], ["shaft_elements[0].n=1", "nodes 0..1"]),
    (lambda s: [ShaftElement(L, 0.0, D_CORE, s, tag="core"), ShaftElement(0.1, D_CORE, D_SLEEVE, s, n=0, tag="sl")],
     ["shaft_elements[1].L=0.1 (tag 'sl')", "shaft_elements[0].L=0.2 (tag 'core')", "same length"]),
    (lambda s: [ShaftElement(L, 0.0, D_CORE, s), ShaftElement(L, 0.0, D_CORE, s),
                ShaftElement(L, D_CORE, D_SLEEVE, s, n=0)],
     ["shaft_elements[2].n=0", "shaft_elements[1].n=1", "non-decreasing"]),
], ids=["gap", "no_start", "unequal_L", "decreasing_n"])
def test_bad_layers_raise(steel, shaft, names):
    with pytest.raises(ValueError) as info:
        rj.Rotor(shaft(steel))
    for name in names:
        assert name in str(info.value)


# ---- Rayleigh damping -----------------------------------------------------------


def test_rayleigh_arguments(steel):
    zero = ShaftElement(L, 0.0, D_CORE, steel, alpha=0.0, beta=0.0)
    assert zero.alpha is None and zero.beta is None  # a zero is no leaf: the tree of an undamped element
    assert bool(eqx.tree_equal(zero, ShaftElement(L, 0.0, D_CORE, steel)))
    assert "C_r" not in zero.matrices()
    e = ShaftElement(L, 0.0, D_CORE, steel, alpha=2.0, beta=1e-5)
    assert e.alpha.dtype == np.float64 and float(e.alpha) == 2.0 and float(e.beta) == 1e-5
    m = e.matrices()
    np.testing.assert_array_equal(np.asarray(m["C_r"]), np.asarray(2.0 * m["M"] + 1e-5 * m["K"]))
    for field in ("alpha", "beta"):
        with pytest.raises(ValueError, match=rf"ShaftElement\.{field}=-1\.0 is invalid"):
            ShaftElement(L, 0.0, D_CORE, steel, **{field: -1.0})
    # Traced values are leaves too (a zero included), and differentiable.
    grad = jax.grad(lambda a: rj.assemble(rj.Rotor([ShaftElement(L, 0.0, D_CORE, steel, alpha=a)])).C[0, 0])(0.0)
    assert float(grad) == float(e.matrices()["M"][0, 0])


def test_rayleigh_global_damping_is_alpha_m_plus_beta_k(steel):
    alpha, beta = 4.0, 3e-5
    shaft = [ShaftElement(L, 0.0, D_CORE, steel, alpha=alpha, beta=beta) for _ in range(4)]
    supports = [BearingElement(0, kxx=1e7, cxx=0.0), BearingElement(4, kxx=1e7, cxx=0.0)]
    damped = rj.assemble(rj.Rotor(shaft, bearing_elements=supports))
    bare = rj.assemble(rj.Rotor([ShaftElement(L, 0.0, D_CORE, steel) for _ in range(4)]))
    _assert_close(damped.C, np.asarray(alpha * bare.M + beta * bare.K), SUM_RTOL, "C")
    for k in ("M", "G", "K_v", "K_h"):
        np.testing.assert_array_equal(np.asarray(getattr(damped, k)), np.asarray(getattr(bare, k)))


def test_mass_proportional_damping_ratio_at_zero_speed(steel):
    alpha = 6.0  # 1/s
    shaft = [ShaftElement(L, 0.0, D_CORE, steel, alpha=alpha) for _ in range(5)]
    supports = [BearingElement(0, kxx=2e6, cxx=0.0), BearingElement(5, kxx=5e6, cxx=0.0)]
    res = rj.modal(rj.Rotor(shaft, bearing_elements=supports), 0.0, num_modes=6)
    assert bool(np.all(res.valid))
    np.testing.assert_allclose(np.asarray(res.damping_ratio), alpha / (2 * np.asarray(res.wn)), rtol=ZETA_RTOL)
