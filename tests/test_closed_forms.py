"""Closed-form beam and rotor frequencies vs the finite-element model.

Sources (REFERENCE.md §6.3, values [own], cross-checked there with ROSS):
- Simply supported uniform shaft, k_n = n pi / L: Euler–Bernoulli
  omega_n = k_n^2 sqrt(EI / rho A); Timoshenko frequency equation
  rho^2 I/(kappa G) w^4 - [rho A + rho I k^2 + EI rho A k^2/(kappa G A)] w^2 + EI k^4 = 0
  (Timoshenko 1921; e.g. Friswell et al., *Dynamics of Rotating Machines*,
  CUP 2010, ch. 5), with Cowper (1966) or Hutchinson (2001) kappa;
  spinning Timoshenko shaft (polar inertia 2 rho I), forward/backward:
  (rho A w^2 - kGA k^2)(rho I (w^2 -/+ 2 Omega w) - EI k^2 - kGA) - (kGA k)^2 = 0.
- Rigid disk on a massless cantilever (Friswell et al. 2010 §3.5-type
  two-DOF model): (k11 - m w^2)(k22 - Id w^2 + Ip Omega w) - k12^2 = 0,
  k11 = 12EI/L^3, k12 = -6EI/L^2, k22 = 4EI/L, w signed (> 0 forward).

Boundary conditions by penalty: pins are bearings of 1e15 N/m (the element
stiffness near a support is ~12EI/h^3 ~ 5e10 N/m, the first modal stiffness
~3e6 N/m). The cantilever clamp is a short (0.1 m) rigid-ish steel element of
diameter 1 m, Euler–Bernoulli, pinned at both of its nodes by 1e15 N/m
bearings: BearingElement acts on translations only, so the root rotation is
held by the clamp element (3 E I_c / 0.1 = 1.9e11 N m/rad against the
cantilever's 4EI/L = 1.3e4) and the penalty couple (k_p (0.1 m)^2 / 2 = 5e12
N m/rad).
"""

import numpy as np
import pytest

import rotorjax as rj
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# Printed reference values: half a unit of the last printed digit.
PRINTED_HALF_UNIT = 0.5
# Euler–Bernoulli, 40 elements: consistent cubic elements converge as h^4; the
# 4th mode's error is (4 pi / 40)^4 / 720-ish ~ 7e-6 (observed 6.7e-6), and the
# 1e15 N/m pins add ~ k_modal / k_p ~ 1e-9. 1e-5 bounds both.
EB_MESH_RTOL = 1e-5
# Timoshenko, 40 elements (Phi = 8.8 per element): shear-dominated elements
# interpolate the shear deformation nearly linearly, so the error falls as
# h^2 only; the 4th mode is 2.7e-4 high (REFERENCE's own 40-element check,
# 9805.748 vs 9803.068, shows the same). 5e-4 bounds the first four modes.
TIMOSHENKO_MESH_RTOL = 5e-4
# Observed convergence orders from 20 to 40 elements: 4 for Euler–Bernoulli
# (and Rayleigh), 2 for shear-dominated Timoshenko; each within this margin.
ORDER_MARGIN = 0.3
# Disk on a massless cantilever: residual shaft mass (rho = 1e-3 kg/m^3, 1.6e-7
# kg against 10 kg), clamp compliance (~1e-7 of the root rotation stiffness)
# and penalty give ~2e-8 observed; 1e-6 leaves a wide margin.
CANTILEVER_RTOL = 1e-6

E, G, RHO = 211e9, 81.2e9, 7810.0
D, SPAN = 0.05, 1.0
A, I = np.pi * D**2 / 4, np.pi * D**4 / 64
NU = E / (2 * G) - 1
KAPPA = {"cowper": 6 * (1 + NU) / (7 + 6 * NU),
         "hutchinson": 6 * (1 + NU) ** 2 / (7 + 12 * NU + 4 * NU**2)}
K_N = np.arange(1, 5) * np.pi / SPAN
PIN = 1e15


def _assert_printed(actual, printed):
    for a, p in zip(np.atleast_1d(actual), printed):
        tol = PRINTED_HALF_UNIT * 10.0 ** -len(p.split(".")[1])
        assert_below(abs(a - float(p)), tol, f"{a!r} vs printed {p}", or_equal=True)


def euler_frequencies():
    return K_N**2 * np.sqrt(E * I / (RHO * A))


def timoshenko_frequencies(kappa, spin=0.0, sign=-1):
    """Lowest positive root for each k_n; sign -1 forward, +1 backward whirl."""
    kGA = kappa * G * A
    out = []
    for k in K_N:
        a, b, c, d, e = RHO * A, kGA * k**2, RHO * I, E * I * k**2 + kGA, (kGA * k) ** 2
        poly = [a * c, 2 * sign * a * c * spin, -(a * d + b * c), -2 * sign * b * c * spin, b * d - e]
        r = np.roots(poly)
        r = np.real(r[(np.abs(r.imag) < 1e-9 * np.abs(r)) & (r.real > 0)])
        out.append(r.min())
    return np.array(out)


def simply_supported(n, **flags):
    mat = rj.Material(rho=RHO, E=E, G_s=G)
    shaft = [rj.ShaftElement(SPAN / n, 0.0, D, mat, **flags) for _ in range(n)]
    return rj.Rotor(shaft, [], [rj.BearingElement(0, kxx=PIN, cxx=0.0),
                                rj.BearingElement(n, kxx=PIN, cxx=0.0)])


EULER = dict(shear_effects=False, rotary_inertia=False, gyroscopic=False)


@pytest.fixture(scope="module")
def euler_fe(modal_fn):
    """Planar frequencies (one of each degenerate pair) for 20 and 40 elements."""
    return {n: np.asarray(modal_fn(simply_supported(n, **EULER), 0.0, 8).wd)[::2] for n in (20, 40)}


@pytest.fixture(scope="module")
def timoshenko_fe(modal_fn):
    return {n: np.asarray(modal_fn(simply_supported(n), 0.0, 8).wd)[::2] for n in (20, 40)}


def _order(fe, exact):
    return np.log2(np.abs(fe[20] / exact - 1) / np.abs(fe[40] / exact - 1))


# ---- simply supported Euler–Bernoulli beam ---------------------------------


def test_euler_closed_form_matches_reference():
    _assert_printed(euler_frequencies(), ["641.2472", "2564.9887", "5771.2246", "10259.9549"])


def test_euler_fe(euler_fe):
    exact = euler_frequencies()
    np.testing.assert_allclose(euler_fe[40], exact, rtol=EB_MESH_RTOL)
    # REFERENCE's independent 20-element FE (same element), printed to 3 decimals.
    _assert_printed(euler_fe[20], ["641.247", "2565.006", "5771.421", "10261.053"])


def test_euler_mesh_convergence_order(euler_fe):
    exact = euler_frequencies()
    # Consistent mass bounds the frequencies from above; the 1e15 N/m pins soften
    # them by ~1e-9, which also hides mode 1's own mesh error (4e-9 at 40 elements),
    # so the order is read from modes 2-4.
    assert np.all(euler_fe[40] >= exact * (1 - 1e-8))
    np.testing.assert_allclose(_order(euler_fe, exact)[1:], 4.0, atol=ORDER_MARGIN)


# ---- simply supported Timoshenko beam --------------------------------------


def test_timoshenko_closed_form_matches_reference():
    _assert_printed(timoshenko_frequencies(KAPPA["cowper"]), ["639.3141", "2534.5729", "5621.3481", "9803.0683"])
    _assert_printed(timoshenko_frequencies(KAPPA["hutchinson"]), ["639.3742", "2535.5047", "5625.8381", "9816.3595"])


def test_timoshenko_fe(timoshenko_fe):
    np.testing.assert_allclose(timoshenko_fe[40], timoshenko_frequencies(KAPPA["cowper"]),
                               rtol=TIMOSHENKO_MESH_RTOL)
    _assert_printed(timoshenko_fe[40], ["639.315", "2534.620", "5621.857", "9805.748"])


def test_timoshenko_mesh_convergence_order(timoshenko_fe):
    exact = timoshenko_frequencies(KAPPA["cowper"])
    np.testing.assert_allclose(_order(timoshenko_fe, exact), 2.0, atol=ORDER_MARGIN)


# ---- spinning Timoshenko shaft, Omega = 1000 rad/s ---------------------------

SPIN = 1000.0


def test_spinning_closed_form_matches_reference():
    _assert_printed(timoshenko_frequencies(KAPPA["cowper"], SPIN, -1)[:3], ["640.8419", "2540.4967", "5634.0258"])
    _assert_printed(timoshenko_frequencies(KAPPA["cowper"], SPIN, +1)[:3], ["637.7899", "2528.6620", "5608.6944"])


def test_spinning_timoshenko_split(modal_fn):
    res = modal_fn(simply_supported(40), SPIN, 8)
    wd, whirl = np.asarray(res.wd), np.asarray(res.whirl)
    np.testing.assert_array_equal(whirl, [-1, 1] * 4)  # backward below forward, every pair
    fwd, bwd = wd[whirl == 1], wd[whirl == -1]
    np.testing.assert_allclose(fwd, timoshenko_frequencies(KAPPA["cowper"], SPIN, -1), rtol=TIMOSHENKO_MESH_RTOL)
    np.testing.assert_allclose(bwd, timoshenko_frequencies(KAPPA["cowper"], SPIN, +1), rtol=TIMOSHENKO_MESH_RTOL)
    _assert_printed(fwd[:3], ["640.843", "2540.544", "5634.538"])
    _assert_printed(bwd[:3], ["637.791", "2528.709", "5609.200"])


# ---- rigid disk on a massless cantilever -----------------------------------

C_E, C_D, C_L = 211e9, 0.02, 0.5
C_M, C_ID, C_IP = 10.0, 0.05, 0.1
C_EI = C_E * np.pi * C_D**4 / 64
K11, K12, K22 = 12 * C_EI / C_L**3, -6 * C_EI / C_L**2, 4 * C_EI / C_L


def cantilever_roots(spin):
    """Signed whirl roots (rad/s), ascending; > 0 forward."""
    poly = [C_M * C_ID, -C_M * C_IP * spin, -(K11 * C_ID + C_M * K22), K11 * C_IP * spin, K11 * K22 - K12**2]
    r = np.roots(poly)
    return np.sort(np.real(r[np.abs(r.imag) < 1e-9 * np.abs(r)]))


def cantilever_synchronous(inertia):
    """Positive roots w of (k11 - m w^2)(k22 - inertia w^2) = k12^2 (w = spin)."""
    r = np.roots([C_M * inertia, -(K11 * inertia + C_M * K22), K11 * K22 - K12**2])
    r = np.real(r[(np.abs(r.imag) < 1e-12) & (r.real > 0)])
    return np.sort(np.sqrt(r))


@pytest.fixture(scope="module")
def cantilever():
    clamp = rj.Material(rho=7810.0, E=C_E, Poisson=0.3)
    light = rj.Material(rho=1e-3, E=C_E, Poisson=0.3)   # near-massless shaft
    shaft = [rj.ShaftElement(0.1, 0.0, 1.0, clamp, shear_effects=False),
             rj.ShaftElement(C_L, 0.0, C_D, light, shear_effects=False)]  # EB: exact statics
    bearings = [rj.BearingElement(0, kxx=PIN, cxx=0.0), rj.BearingElement(1, kxx=PIN, cxx=0.0)]
    return rj.Rotor(shaft, [rj.DiskElement(2, C_M, C_ID, C_IP)], bearings)


def test_cantilever_closed_form_matches_reference():
    _assert_printed(cantilever_roots(0.0)[2:], ["61.6734", "526.5509"])
    _assert_printed(cantilever_roots(500.0), ["-259.4176", "-41.0472", "81.2279", "1219.2369"])
    _assert_printed(cantilever_roots(1000.0), ["-191.0873", "-27.7153", "93.7011", "2125.1015"])
    _assert_printed(cantilever_synchronous(C_ID - C_IP), ["64.5107"])
    _assert_printed(cantilever_synchronous(C_ID + C_IP), ["59.0521", "317.4986"])


@pytest.mark.parametrize("spin", [0.0, 500.0, 1000.0])
def test_cantilever_whirl_roots(modal_fn, cantilever, spin):
    res = modal_fn(cantilever, spin, 4)
    exact = cantilever_roots(spin)
    if spin == 0.0:  # degenerate pairs: compare magnitudes only
        np.testing.assert_allclose(np.sort(np.asarray(res.wd)), np.repeat(exact[2:], 2), rtol=CANTILEVER_RTOL)
        return
    signed = np.asarray(res.wd) * np.asarray(res.whirl)
    assert set(np.asarray(res.whirl).tolist()) == {-1, 1}
    np.testing.assert_allclose(np.sort(signed), exact, rtol=CANTILEVER_RTOL)


def test_cantilever_forward_critical(critical_speeds_fn, cantilever):
    res = critical_speeds_fn(cantilever, num_modes=1)
    assert bool(res.converged[0])
    np.testing.assert_allclose(float(res.speed[0]), cantilever_synchronous(C_ID - C_IP)[0], rtol=CANTILEVER_RTOL)


@pytest.mark.parametrize("k", [0, 1])
def test_cantilever_backward_synchronous(modal_fn, cantilever, k):
    """At the backward synchronous speed a backward mode whirls at the spin."""
    spin = cantilever_synchronous(C_ID + C_IP)[k]
    res = modal_fn(cantilever, spin, 4)
    bwd = np.asarray(res.wd)[np.asarray(res.whirl) == -1]
    np.testing.assert_allclose(bwd[k], spin, rtol=CANTILEVER_RTOL)
