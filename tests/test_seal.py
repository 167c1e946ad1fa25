"""Muszynska seal and Black–Childs coefficients.

Sources:
- Black–Childs intermediates: REFERENCE.md §4.5 table [own], an independent
  NumPy computation of Childs (1983), "Dynamic analysis of turbulent annular
  seals based on Hirs' lubrication equation", J. Lubr. Technol. 105:429–436,
  for the target paper's Table 1 seal (Re_a = 3e5 prescribed, z = 0.1,
  m0 = -0.25).
- Linear threshold of a Jeffcott rotor with a Muszynska seal: REFERENCE.md
  §3.2 (Muszynska 1986), closed form and eigenvalue values [own].
- Force law: REFERENCE.md §3.1 (paper eq. 12–13 with the omega^2 correction).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import brentq

import rotorjax  # noqa: F401  (enables float64)
from rotorjax._elements.black_childs import (
    NEWTON_ITERATIONS,
    _log_residual,
    black_childs,
    black_childs_from_reynolds,
)
from rotorjax._elements.seal import E_CLIP, BlackChildsSeal, MuszynskaSeal
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# Table values are compared to half a unit of their last printed digit (the
# rounding error of the table itself), computed per entry from the string.
PRINTED_HALF_UNIT = 0.5
# Our Newton solve vs an independent scipy brentq (xtol 1e-15 relative): both
# converge to rounding, so agreement is limited by ~100 ulp of log/pow chains.
SOLVER_RTOL = 1e-12
# Residual of the velocity equation in log form after NEWTON_ITERATIONS:
# a converged root in float64 leaves a few ulp of the O(10) log terms.
RESIDUAL_ATOL = 1e-13
# Autodiff vs central differences with relative step 1e-5: truncation
# ~h^2 = 1e-10, roundoff ~eps/h = 2e-11; 1e-6 as the brief asks, with margin.
FD_STEP = 1e-5
FD_RTOL = 1e-6
# Hand-written Jacobians vs jax.jacfwd, and identities that are exact algebra:
# both are the same float64 expressions reordered, so ~10 ulp of the largest term.
ALGEBRA_RTOL = 1e-12
# First-order check: the linearisation error must scale as eps^2; the fitted
# log-log slope over eps = 1e-3..1e-5 (times c) must be 2 within this margin.
SLOPE_MARGIN = 0.05
# Threshold speeds are printed to 4 decimals (half unit 5e-5 rad/s); the
# bisection runs to 1e-9 rad/s, so 1e-4 rad/s covers the printed rounding.
THRESHOLD_ATOL = 1e-4

# Paper Table 1 seal and an assumed fluid (ΔP and rho are not in the paper).
L, R, C = 0.021, 0.0453, 0.15e-3
NU = 1.093e-6
RE_A = 3e5
Z, M0 = 0.1, -0.25
DP, RHO = 5e6, 800.0


# ---- Black–Childs -----------------------------------------------------------

# REFERENCE.md §4.5 [own], the Childs-E columns, as printed.
TABLE_4_5 = [
    # n0,   omega,  Re_v,      lam,        sigma,     B,         E,         mu0,       mu1,       mu2
    ("0.079", "4000", "24867.3", "0.003384", "0.47379", "1.74488", "0.28546", "0.07824", "0.21860", "0.10462"),
    ("0.079", "7000", "43517.8", "0.003402", "0.47628", "1.73454", "0.28555", "0.07890", "0.21921", "0.10493"),
    ("0.066", "4000", "24867.3", "0.002827", "0.39583", "1.74488", "0.30715", "0.06360", "0.19702", "0.09915"),
]
TABLE_FIELDS = ("Re_v", "lam", "sigma", "B", "E", "mu0", "mu1", "mu2")


def _half_unit(printed: str) -> float:
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return PRINTED_HALF_UNIT * 10.0**-decimals


@pytest.mark.parametrize("row", TABLE_4_5, ids=lambda r: f"n0={r[0]}-w={r[1]}")
def test_childs_table_4_5(row):
    n0, omega, *values = row
    d = black_childs_from_reynolds(RE_A, L, R, C, NU, float(omega), Z, float(n0), M0)
    for name, printed in zip(TABLE_FIELDS, values):
        got = float(getattr(d, name))
        assert_below(abs(got - float(printed)), _half_unit(printed), (name, got, printed), or_equal=True)


def _numpy_childs(L, R, c, dP, rho, nu, omega, z, n0, m0):
    """Independent plain-NumPy Childs solve (brentq on V), for cross-checking."""

    def friction(V):
        Re_a, Re_v = 2 * V * c / nu, R * c * omega / nu
        return n0 * Re_a**m0 * (1 + (Re_v / Re_a) ** 2) ** ((1 + m0) / 2), Re_a, Re_v

    def residual(V):
        lam = friction(V)[0]
        return (1 + z + 2 * lam * L / c) * rho * V**2 / 2 - dP

    V = brentq(residual, 1e-6, np.sqrt(2 * dP / (rho * (1 + z))) * 1.01, xtol=1e-300, rtol=1e-15)
    lam, Re_a, Re_v = friction(V)
    sigma = lam * L / c
    B = 1 + (1 + m0) / (1 + (Re_v / Re_a) ** 2)
    E = (1 + z) / (2 * (1 + z + B * sigma))
    den = 1 + z + 2 * sigma
    mu0 = 2 * sigma**2 * E * (1 - m0) / den
    mu1 = 2 * sigma**2 / den * (E / sigma + B / 2 * (1 / 6 + E))
    mu2 = sigma * (1 / 6 + E) / den
    mu3 = np.pi * R * dP / lam
    T = L / V
    return dict(V=V, K0=mu3 * mu0, D0=mu3 * mu1 * T, mf=mu3 * mu2 * T**2)


@pytest.mark.parametrize("omega", [0.0, 4000.0])
def test_velocity_solve_matches_numpy(omega):
    ref = _numpy_childs(L, R, C, DP, RHO, NU, omega, Z, 0.079, M0)
    got = black_childs(L, R, C, DP, RHO, NU, omega, Z, 0.079, M0)
    for name, value in ref.items():
        np.testing.assert_allclose(float(getattr(got, name)), value, rtol=SOLVER_RTOL, err_msg=name)


def test_velocity_solve_converges():
    dP = jnp.array([1.0, 1e3, 1e6, 1e9])[:, None]
    omega = jnp.array([0.0, 1e3, 1e4, 1e5])[None, :]
    r = black_childs(L, R, C, dP, RHO, NU, omega, Z, 0.079, M0)
    res = jax.vmap(jax.vmap(lambda V, p, w: _log_residual(jnp.log(V), L, R, C, p, RHO, NU, w, Z, 0.079, M0)))(
        r.V, jnp.broadcast_to(dP, r.V.shape), jnp.broadcast_to(omega, r.V.shape))
    assert NEWTON_ITERATIONS > 0
    assert np.all(np.abs(res) < RESIDUAL_ATOL), res


def test_black_childs_gradients_vs_finite_differences():
    x0 = np.array([L, R, C, DP, 4000.0])  # L, R, c, dP, speed

    @jax.jit
    def coeffs(x):
        r = black_childs(x[0], x[1], x[2], x[3], RHO, NU, x[4], Z, 0.079, M0)
        return jnp.stack([r.K0, r.D0, r.mf])

    jac = np.asarray(jax.jacfwd(coeffs)(jnp.asarray(x0)))
    for j in range(x0.size):
        h = FD_STEP * x0[j]
        e = np.zeros_like(x0)
        e[j] = h
        fd = (np.asarray(coeffs(jnp.asarray(x0 + e))) - np.asarray(coeffs(jnp.asarray(x0 - e)))) / (2 * h)
        np.testing.assert_allclose(jac[:, j], fd, rtol=FD_RTOL, err_msg=f"input {j}")
    # reverse mode gives the same K0 gradient
    grad = jax.grad(lambda x: coeffs(x)[0])(jnp.asarray(x0))
    np.testing.assert_allclose(grad, jac[0], rtol=ALGEBRA_RTOL)


def test_black_childs_jit_vmap():
    speeds = jnp.linspace(0.0, 8000.0, 5)
    fn = jax.jit(jax.vmap(lambda w: black_childs(L, R, C, DP, RHO, NU, w, Z, 0.079, M0).K0))
    loop = [float(black_childs(L, R, C, DP, RHO, NU, w, Z, 0.079, M0).K0) for w in speeds]
    np.testing.assert_allclose(fn(speeds), loop, rtol=ALGEBRA_RTOL)


def test_seal_builds_and_differentiates_under_jit():
    # the constructors' checks are skipped for tracers, so a seal can be built
    # inside jit/grad from traced geometry
    def k0(length):
        return MuszynskaSeal.from_geometry(0, length, R, C, DP, RHO, NU, speed=4000.0).K0

    direct = black_childs(L, R, C, DP, RHO, NU, 4000.0, Z, 0.079, M0)
    np.testing.assert_allclose(jax.jit(k0)(L), direct.K0, rtol=ALGEBRA_RTOL)
    g = jax.jit(jax.grad(k0))(L)
    g_ref = jax.grad(lambda x: black_childs(x, R, C, DP, RHO, NU, 4000.0, Z, 0.079, M0).K0)(L)
    np.testing.assert_allclose(g, g_ref, rtol=ALGEBRA_RTOL)


def test_tau_half_recovers_childs_coefficients():
    # REFERENCE §3.1: with tau0 = 1/2 and e = 0 the Muszynska linearisation is
    # Childs' K = mu3(mu0 - mu2 w^2 T^2/4), k = mu3 mu1 w T/2, C = mu3 mu1 T,
    # c = mu3 mu2 w T^2, M = mu3 mu2 T^2.
    w = 4000.0
    seal = BlackChildsSeal(0, L, R, C, DP, RHO, NU, tau0=0.5)
    r = seal.childs(w)
    K, Cm, M = seal.matrices(w)
    T, mu3 = r.T, r.mu3
    expected = {
        "K": (K[0, 0], mu3 * (r.mu0 - r.mu2 * w**2 * T**2 / 4)),
        "k": (K[0, 1], mu3 * r.mu1 * w * T / 2),
        "C": (Cm[0, 0], mu3 * r.mu1 * T),
        "c": (Cm[0, 1], mu3 * r.mu2 * w * T**2),
        "M": (M[0, 0], mu3 * r.mu2 * T**2),
    }
    for name, (got, want) in expected.items():
        np.testing.assert_allclose(got, want, rtol=ALGEBRA_RTOL, err_msg=name)


def test_from_geometry_is_frozen_black_childs():
    w = 4000.0
    live = BlackChildsSeal(2, L, R, C, DP, RHO, NU)
    frozen = MuszynskaSeal.from_geometry(2, L, R, C, DP, RHO, NU, speed=w)
    assert isinstance(frozen, MuszynskaSeal) and frozen.n == 2
    for a, b in zip(live.matrices(w), frozen.matrices(w)):
        np.testing.assert_allclose(a, b, rtol=ALGEBRA_RTOL)
    # away from the design speed only the live seal's K0, D0, mf change
    assert float(frozen.coefficients(7000.0)[0]) == float(frozen.K0)
    assert float(live.coefficients(7000.0)[0]) != float(frozen.K0)


# ---- Muszynska force ----------------------------------------------------------

SEAL = MuszynskaSeal(0, K0=1e7, D0=2000.0, mf=0.8, tau0=0.45, b=0.5, n_exp=2.5, clearance=1e-4)
SPEED = 1500.0


def _seals():
    return [SEAL, BlackChildsSeal(0, L, R, C, DP, RHO, NU)]


def _state(seal, e, key):
    """A random (q, q', q'') with |q| = e c; q' and q'' of orbit-like size."""
    k1, k2, k3 = jax.random.split(jax.random.PRNGKey(key), 3)
    d = jax.random.normal(k1, (2,))
    q = e * seal.clearance * d / jnp.linalg.norm(d)
    v = 50.0 * seal.clearance * jax.random.normal(k2, (2,))
    a = 1e4 * seal.clearance * jax.random.normal(k3, (2,))
    return q, v, a


def test_cross_coupling_drives_forward_whirl():
    K, Cm, _ = SEAL.matrices(SPEED)
    # a displacement +x produces a force +y (x -> y), i.e. forward whirl:
    f = -K @ jnp.array([1.0, 0.0])
    assert f[1] > 0
    # power of the circulatory force on a forward circular orbit is positive
    t = jnp.linspace(0.0, 2 * jnp.pi, 65)[:-1]
    q = jnp.stack([jnp.cos(t), jnp.sin(t)])
    v = jnp.stack([-jnp.sin(t), jnp.cos(t)])
    Kskew = (K - K.T) / 2
    assert float(jnp.sum(-(Kskew @ q) * v)) > 0


def test_force_matches_linearisation_to_first_order():
    K, Cm, M = SEAL.matrices(SPEED)
    q, v, a = _state(SEAL, 1.0, 0)  # a direction in state space, scaled below
    eps = np.array([1e-3, 1e-4, 1e-5])
    err = []
    for s in eps:
        f = SEAL.force(s * q, s * v, s * a, SPEED)
        lin = -(K @ (s * q) + Cm @ (s * v) + M @ (s * a))
        err.append(float(jnp.linalg.norm(f - lin)))
    slope = np.polyfit(np.log(eps), np.log(err), 1)[0]
    assert_below(abs(slope - 2.0), SLOPE_MARGIN, (slope, err))


@pytest.mark.parametrize("e", [0.0, 0.3, 0.9, 1.2])
@pytest.mark.parametrize("seal_index", [0, 1])
def test_force_jacobians_match_jacfwd(e, seal_index):
    seal = _seals()[seal_index]
    for key in range(3):
        q, v, a = _state(seal, e, key)
        auto = jax.jacfwd(seal.force, argnums=(0, 1, 2))(q, v, a, SPEED)
        hand = seal.force_jacobians(q, v, a, SPEED)
        for name, x, y in zip(("dq", "dqdot", "dqddot"), hand, auto):
            assert np.all(np.isfinite(x)), name
            scale = float(jnp.max(jnp.abs(y))) + 1e-300
            np.testing.assert_allclose(x, y, rtol=0, atol=ALGEBRA_RTOL * scale, err_msg=name)


@pytest.mark.parametrize("seal_index", [0, 1])
def test_jacfwd_at_centre_is_the_linearisation(seal_index):
    seal = _seals()[seal_index]
    zero = jnp.zeros(2)
    K, Cm, M = seal.matrices(SPEED)
    auto = jax.jacfwd(seal.force, argnums=(0, 1, 2))(zero, zero, zero, SPEED)
    for name, x, y in zip(("K", "C", "M"), auto, (K, Cm, M)):
        assert np.all(np.isfinite(x)), name
        np.testing.assert_allclose(-x, y, rtol=ALGEBRA_RTOL, err_msg=name)
    # z = 0 with z' != 0: finite, and the convention de/dq = 0 gives -K
    _, v, a = _state(seal, 0.0, 1)
    dq = jax.jacfwd(seal.force)(zero, v, a, SPEED)
    np.testing.assert_allclose(-dq, K, rtol=ALGEBRA_RTOL)


def test_rub_is_finite_and_reported():
    q = jnp.array([1.5 * SEAL.clearance, 0.0])
    f = SEAL.force(q, jnp.zeros(2), jnp.zeros(2), SPEED)
    assert np.all(np.isfinite(f))
    assert float(SEAL.eccentricity(q)) == pytest.approx(1.5)
    # beyond the clip the laws are frozen at E_CLIP: the force is linear in q there
    f2 = SEAL.force(2 * q, jnp.zeros(2), jnp.zeros(2), SPEED)
    np.testing.assert_allclose(f2, 2 * f, rtol=ALGEBRA_RTOL)
    assert E_CLIP < 1


def test_eccentricity_gradient_safe_at_zero():
    g = jax.grad(SEAL.eccentricity)(jnp.zeros(2))
    assert np.all(np.isfinite(g)) and np.all(g == 0)


# ---- Jeffcott rotor + seal: linear threshold (REFERENCE §3.2) -----------------

def _max_real_eig(seal, speed, M, K_r, D_r):
    Ks, Cs, Ms = (np.asarray(x) for x in seal.matrices(speed))
    Mt, Ct, Kt = M * np.eye(2) + Ms, D_r * np.eye(2) + Cs, K_r * np.eye(2) + Ks
    Mi = np.linalg.inv(Mt)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ Kt, -Mi @ Ct]])
    return np.linalg.eigvals(A).real.max()


@pytest.mark.parametrize("D_r, expected", [(300.0, 1979.1686), (0.0, 1721.3259)])
def test_jeffcott_threshold(D_r, expected):
    M, K_r, K, D, mf, tau = 50.0, 2e7, 1e7, 2000.0, 0.8, 0.45
    seal = MuszynskaSeal(0, K, D, mf, tau, 0.5, 2.5, 1e-4)
    lo, hi = 100.0, 5000.0
    assert _max_real_eig(seal, lo, M, K_r, D_r) < 0 < _max_real_eig(seal, hi, M, K_r, D_r)
    while hi - lo > 1e-9:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _max_real_eig(seal, mid, M, K_r, D_r) < 0 else (lo, mid)
    rho = D / (D + D_r)
    closed = np.sqrt((K_r + K) / (M * rho**2 + mf * (1 - rho) ** 2)) / tau
    assert_below(abs(lo - expected), THRESHOLD_ATOL)
    assert_below(abs(closed - expected), THRESHOLD_ATOL)


def test_assembly_adds_linearised_seal():
    from rotorjax._model.dofs import translation_dofs

    steel = rotorjax.Material(rho=7810.0, E=211e9, G_s=81.2e9)
    shafts = [rotorjax.ShaftElement(0.25, 0.0, 0.05, steel) for _ in range(3)]
    rotor = rotorjax.Rotor(shafts, seal_elements=[MuszynskaSeal(2, 1e7, 2000.0, 0.8, 0.45, 0.5, 2.5, 1e-4)])
    with_seal = rotorjax.assemble(rotor, SPEED)
    without = rotorjax.assemble(rotor, SPEED, include_seals=False)
    i = np.ix_(translation_dofs(2), translation_dofs(2))
    K, Cm, M = SEAL.matrices(SPEED)
    np.testing.assert_allclose((with_seal.K - without.K)[i], K, rtol=ALGEBRA_RTOL)
    np.testing.assert_allclose((with_seal.C - without.C)[i], Cm, rtol=ALGEBRA_RTOL)
    np.testing.assert_allclose((with_seal.M - without.M)[i], M, rtol=ALGEBRA_RTOL)


# ---- input checks ----------------------------------------------------------------

GOOD_MUSZYNSKA = dict(n=0, K0=1e7, D0=2000.0, mf=0.8, tau0=0.45, b=0.5, n_exp=2.5, clearance=1e-4)
GOOD_CHILDS = dict(n=0, L=L, R=R, c=C, dP=DP, rho=RHO, nu=NU)


@pytest.mark.parametrize("field, value", [
    ("n", -1), ("n", 1.5), ("K0", -1.0), ("D0", -1.0), ("mf", -0.1),
    ("tau0", 0.0), ("tau0", 0.6), ("b", 0.0), ("b", 1.0), ("n_exp", 0.4), ("n_exp", 3.5),
    ("clearance", 0.0), ("clearance", -1e-4),
])
def test_muszynska_bad_input(field, value):
    with pytest.raises(ValueError, match=rf"MuszynskaSeal\.{field}="):
        MuszynskaSeal(**{**GOOD_MUSZYNSKA, field: value})


@pytest.mark.parametrize("field, value", [
    ("n", -2), ("L", 0.0), ("R", -1.0), ("c", 0.0), ("dP", -1.0), ("dP", 0.0), ("rho", 0.0),
    ("nu", -1e-6), ("z", -0.1), ("n0", 0.0), ("m0", -1.0), ("m0", 0.1),
    ("tau0", 0.51), ("b", 1.2), ("n_exp", 0.0), ("Re_a", 0.0), ("Re_a", np.nan), ("V", -3.0), ("V", np.inf),
])
def test_black_childs_bad_input(field, value):
    with pytest.raises(ValueError, match=rf"BlackChildsSeal\.{field}="):
        BlackChildsSeal(**{**GOOD_CHILDS, field: value})
    with pytest.raises(ValueError, match=rf"BlackChildsSeal\.{field}="):
        MuszynskaSeal.from_geometry(**{**GOOD_CHILDS, field: value}, speed=1000.0)


def test_prescribed_flow_both_at_once_is_refused():
    with pytest.raises(ValueError, match=r"BlackChildsSeal\.Re_a=.*BlackChildsSeal\.V=.*both given"):
        BlackChildsSeal(**GOOD_CHILDS, Re_a=RE_A, V=30.0)


# ---- the two flow conventions -------------------------------------------------------

def test_prescribed_reynolds_is_the_table1_convention():
    """With Re_a prescribed (the paper's Table 1 convention) the seal's dimensionless
    coefficients are the REFERENCE.md §4.5 values (the same as `black_childs_from_reynolds`),
    V = Re_a nu / (2 c), mu3 = pi R dP / lam with dP independent, and K0, D0, mf are
    Childs' products (paper eq. 23), all by hand here."""
    w = 4000.0
    seal = BlackChildsSeal(0, L, R, C, DP, RHO, NU, z=Z, Re_a=RE_A)
    r, d = seal.childs(w), black_childs_from_reynolds(RE_A, L, R, C, NU, w, Z, 0.079, M0)
    for name in ("Re_a", "Re_v", "lam", "sigma", "B", "E", "mu0", "mu1", "mu2"):
        np.testing.assert_allclose(getattr(r, name), getattr(d, name), rtol=ALGEBRA_RTOL, err_msg=name)
    np.testing.assert_allclose(float(r.sigma), 0.47379, atol=PRINTED_HALF_UNIT * 1e-5)  # §4.5, n0 = 0.079, 4000
    V = RE_A * NU / (2 * C)
    T, mu3 = L / V, np.pi * R * DP / float(d.lam)
    np.testing.assert_allclose([r.V, r.T, r.mu3], [V, T, mu3], rtol=ALGEBRA_RTOL)
    np.testing.assert_allclose([r.K0, r.D0, r.mf],
                               [mu3 * float(d.mu0), mu3 * float(d.mu1) * T, mu3 * float(d.mu2) * T**2],
                               rtol=ALGEBRA_RTOL)
    np.testing.assert_allclose(seal.leakage(w), RHO * V * 2 * np.pi * R * C, rtol=ALGEBRA_RTOL)
    # a prescribed velocity is the same seal
    same = BlackChildsSeal(0, L, R, C, DP, RHO, NU, z=Z, V=V).childs(w)
    np.testing.assert_allclose([same.K0, same.D0, same.mf], [r.K0, r.D0, r.mf], rtol=ALGEBRA_RTOL)


def test_conventions_agree_at_the_operating_point_and_differ_in_the_flow_law():
    """Prescribing the pressure-driven seal's own Re_a gives the same coefficients at that
    speed; changing the clearance, the pressure-driven flow rises with c while a prescribed
    Re_a makes V fall as 1/c (the paper's convention is not self-consistent)."""
    w = 4000.0
    driven = BlackChildsSeal(0, L, R, C, DP, RHO, NU, z=Z)
    ref = driven.childs(w)
    fixed = BlackChildsSeal(0, L, R, C, DP, RHO, NU, z=Z, Re_a=float(ref.Re_a))
    got = fixed.childs(w)
    np.testing.assert_allclose([got.K0, got.D0, got.mf, got.V], [ref.K0, ref.D0, ref.mf, ref.V], rtol=SOLVER_RTOL)
    wide_d = BlackChildsSeal(0, L, R, 1.2 * C, DP, RHO, NU, z=Z).childs(w)
    wide_f = BlackChildsSeal(0, L, R, 1.2 * C, DP, RHO, NU, z=Z, Re_a=float(ref.Re_a)).childs(w)
    assert float(wide_d.V) > float(ref.V)
    np.testing.assert_allclose(float(wide_f.V), float(ref.V) / 1.2, rtol=ALGEBRA_RTOL)


@pytest.mark.parametrize("flow", ["pressure", "Re_a", "V"])
def test_both_conventions_are_differentiable(flow):
    """K0, D0, mf and the leakage of each flow convention: jacfwd and grad against central
    differences (relative step 1e-5) in every seal parameter, the flow parameter included."""
    w = 4000.0
    names = ["L", "R", "c", "dP", "rho", "nu", "z"] + ([] if flow == "pressure" else [flow])
    x0 = np.array([L, R, C, DP, RHO, NU, Z] + ([] if flow == "pressure" else [{"Re_a": 6000.0, "V": 25.0}[flow]]))

    def out(x):
        kw = {} if flow == "pressure" else {flow: x[7]}
        seal = BlackChildsSeal(0, *x[:6], z=x[6], **kw)
        r = seal.childs(w)
        return jnp.stack([r.K0, r.D0, r.mf, seal.leakage(w)])

    fn = jax.jit(out)
    jac = np.asarray(jax.jacfwd(fn)(jnp.asarray(x0)))
    for j, name in enumerate(names):
        e = np.zeros_like(x0)
        e[j] = FD_STEP * x0[j]
        fd = (np.asarray(fn(jnp.asarray(x0 + e))) - np.asarray(fn(jnp.asarray(x0 - e)))) / (2 * e[j])
        np.testing.assert_allclose(jac[:, j], fd, rtol=FD_RTOL, atol=1e-12 * np.abs(fd).max(), err_msg=name)
    np.testing.assert_allclose(jax.grad(lambda x: fn(x)[1])(jnp.asarray(x0)), jac[1], rtol=ALGEBRA_RTOL)
