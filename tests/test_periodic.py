"""Shooting, Floquet multipliers and the onset speed of instability.

Independent references:
- the one-period Newmark map of a linear rotor built here from the assembled
  matrices with NumPy (not through the integrator): its eigenvalues are the
  exact discrete Floquet multipliers;
- ``exp(lambda T)`` from `modal` (the continuous-time limit);
- the linear onset speed from the eigenvalues (`stability_threshold`): Newmark
  average acceleration maps Re(lambda) = 0 exactly onto |mu| = 1 (Cayley
  transform), so the crossing speed does not depend on the step;
- central finite differences for the monodromy and for gradients of w_s.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax._model.assembly import assemble
from rotorjax._periodic.shooting import period_map
from rotorjax._infra.results import RESULTS, is_successful
from margins import assert_below

# Eigenvalues of the same one-period map computed two ways agree to round-off
# accumulated over 64 steps of an 8x8 ... 28-DOF system (cond ~1e4): 1e-8.
DISCRETE_MAP_ATOL = 1e-8
# Newmark's multiplier error is O((w dt)^2) (period error (w dt)^2/12); with the
# first mode (w ~ 600 rad/s) over one period (w T ~ 7.5 rad) and 256 steps the
# phase error w T (w dt)^2/12 is ~5e-4.
CONTINUUM_RTOL = 2e-3
# Issue contract: w_s by Floquet vs by eigenvalues within 0.5 %; the method is
# exact up to the root tolerance, so a much tighter 1e-6 is asserted.
ONSET_RTOL = 1e-6
# Central differences of an affine map (linear rotor): only round-off, 1e-6.
MONODROMY_RTOL = 1e-6
# Gradient vs central finite differences of w_s (each solved to 1e-12):
# truncation O(h^2) with h = 1e-4 relative plus root noise: 1e-5.
GRADIENT_RTOL = 1e-5

STEPS = 64


def jeffcott_like(kb=1e7, eta_v=60.0):
    """A 6-element shaft with a central disk, external and internal viscous damping."""
    mat = rj.examples.steel()
    shaft = [rj.ShaftElement(0.1, 0.0, 0.04, mat, eta_v=eta_v) for _ in range(6)]
    disks = [rj.DiskElement(3, 10.0, 0.02, 0.03)]
    bearings = [rj.BearingElement(0, kxx=kb, cxx=50.0), rj.BearingElement(6, kxx=kb, cxx=50.0)]
    return rj.Rotor(shaft, disks, bearings)


UNBALANCE = (rj.Unbalance(3, 1e-5, 0.0),)
SETTINGS = rj.ShootingSettings(steps_per_period=STEPS)
# The onset crossing does not depend on the step count (see the docstring), so
# the onset tests use few steps per period to stay fast.
ONSET_SETTINGS = rj.ShootingSettings(steps_per_period=16)


def newmark_period_matrix(rotor, speed, n_steps):
    """The linear one-period map of Newmark average acceleration on (q, q', q''), NumPy."""
    sm = assemble(rotor, speed)
    M, C, K = (np.asarray(a) for a in (sm.M, sm.damping(), sm.stiffness(0.0)))
    n = M.shape[0]
    dt = 2 * np.pi / speed / n_steps
    a0, a1 = 4 / dt**2, 2 / dt
    Kb = K + a0 * M + a1 * C
    # q_{n+1} from Kb q_{n+1} = M(a0 q + 4/dt q' + q'') + C(a1 q + q')  (free response)
    Hq = np.linalg.solve(Kb, a0 * M + a1 * C)
    Hv = np.linalg.solve(Kb, 4 / dt * M + C)
    Ha = np.linalg.solve(Kb, M)
    I, Z = np.eye(n), np.zeros((n, n))
    Q = np.hstack([Hq, Hv, Ha])
    V = 2 / dt * (Q - np.hstack([I, Z, Z])) - np.hstack([Z, I, Z])
    A = 4 / dt**2 * (Q - np.hstack([I, Z, Z])) - 4 / dt * np.hstack([Z, I, Z]) - np.hstack([Z, Z, I])
    step = np.vstack([Q, V, A])
    return np.linalg.matrix_power(step, n_steps), M, C, K


@pytest.fixture(scope="module")
def linear_orbit():
    rotor = jeffcott_like()
    return rotor, rj.periodic_response(rotor, 500.0, UNBALANCE, settings=SETTINGS)


def test_multipliers_equal_discrete_newmark_map(linear_orbit):
    rotor, orbit = linear_orbit
    big, M, C, K = newmark_period_matrix(rotor, 500.0, STEPS)
    n = M.shape[0]
    # Reduce the (q, q', q'') map to (q, q'): q'' = M^-1(f - C q' - K q) on the free part.
    Minv = np.linalg.inv(M)
    lift = np.vstack([np.eye(2 * n), np.hstack([-Minv @ K, -Minv @ C])])
    reduced = big[: 2 * n] @ lift
    mu_ref = np.linalg.eigvals(reduced)
    mu = np.asarray(orbit.multipliers)
    np.testing.assert_allclose(np.sort_complex(mu), np.sort_complex(mu_ref), atol=DISCRETE_MAP_ATOL)
    assert orbit.converged


def test_multipliers_approach_exp_lambda_T():
    rotor = jeffcott_like()
    speed = 500.0
    T = 2 * np.pi / speed
    lam = np.asarray(rj.modal(rotor, speed, 2, hysteretic="none").evalues)  # the first pair
    errors = []
    for steps in (64, 256):
        orbit = rj.periodic_response(rotor, speed, UNBALANCE, settings=rj.ShootingSettings(steps_per_period=steps))
        mu = np.asarray(orbit.multipliers)
        target = np.exp(lam * T)
        errors.append(max(np.min(np.abs(mu - t)) / np.abs(t) for t in target))
    assert_below(errors[1], CONTINUUM_RTOL)
    assert errors[1] < errors[0] / 10  # second order: 4x the steps, ~16x smaller


def test_monodromy_equals_finite_differences(linear_orbit):
    rotor, orbit = linear_orbit
    P = jax.jit(lambda y: period_map(rotor, jnp.asarray(500.0), UNBALANCE, SETTINGS)(y)[0])
    y = orbit.x0
    scale = np.maximum(np.abs(np.asarray(y)), 1e-9)
    cols = []
    for i in range(0, y.shape[0], 7):  # every 7th column keeps the test fast
        h = 1e-3 * scale[i]
        e = jnp.zeros_like(y).at[i].set(h)
        cols.append((i, (P(y + e) - P(y - e)) / (2 * h)))
    Phi = np.asarray(orbit.monodromy)
    for i, col in cols:
        np.testing.assert_allclose(np.asarray(col), Phi[:, i], rtol=MONODROMY_RTOL,
                                   atol=MONODROMY_RTOL * np.abs(Phi).max())


@pytest.fixture(scope="module")
def onset_fn():
    def ws(kb):
        rotor = jeffcott_like(kb)
        return rj.onset_speed(rotor, UNBALANCE, (420.0, 1100.0), n_bracket=4, settings=ONSET_SETTINGS,
                              tol=1e-12, throw=False)
    return jax.jit(ws)


def test_onset_equals_linear_threshold(onset_fn):
    res = onset_fn(1e7)
    lin = rj.stability_threshold(jeffcott_like(1e7), (50.0, 5000.0), hysteretic="none")
    assert bool(res.success)
    np.testing.assert_allclose(float(res.speed), float(lin.speed), rtol=ONSET_RTOL)
    # Its whirl frequency is that of the mode that loses stability, up to
    # Newmark's O((w dt)^2) frequency error.
    # Newmark's relative frequency error is (w dt)^2/12 = 0.0078 at 16 steps per
    # period (w dt = 582 * 2 pi / 748 / 16 = 0.31): allow 1e-2.
    np.testing.assert_allclose(float(res.whirl_frequency), float(lin.whirl_frequency), rtol=1e-2)
    assert_below(abs(abs(complex(res.critical_multiplier)) - 1), 1e-9)


def test_onset_gradient_matches_finite_differences(onset_fn):
    kb = 1e7
    grad = jax.grad(lambda k: onset_fn(k).speed)(kb)
    h = 1e-4 * kb
    fd = (onset_fn(kb + h).speed - onset_fn(kb - h).speed) / (2 * h)
    np.testing.assert_allclose(float(grad), float(fd), rtol=GRADIENT_RTOL)


def test_unbracketed_onset_reports_status(onset_fn):
    rotor = jeffcott_like()
    res = rj.onset_speed(rotor, UNBALANCE, (100.0, 300.0), n_bracket=3, settings=ONSET_SETTINGS,
                         throw=False)
    assert res.result == RESULTS.not_bracketed and np.isinf(float(res.speed))
    with pytest.raises(RuntimeError, match="no onset in speed_range"):
        rj.onset_speed(rotor, UNBALANCE, (100.0, 300.0), n_bracket=3, settings=ONSET_SETTINGS)


def test_shooting_non_convergence_is_reported():
    rotor = jeffcott_like()
    bad = rj.ShootingSettings(steps_per_period=STEPS, max_iter=0)
    res = rj.periodic_response(rotor, 500.0, UNBALANCE, settings=bad, throw=False)
    assert res.result == RESULTS.shooting_not_converged and not bool(res.converged)
    with pytest.raises(RuntimeError, match="did not converge"):
        rj.periodic_response(rotor, 500.0, UNBALANCE, settings=bad)


def test_sweep_with_one_bad_point(onset_fn):
    # A very soft support puts w_s below the range: that point alone reports
    # "unstable at the lower end"; the others are unaffected.
    ks = jnp.array([1e7, 1.2e7, 1e5])
    res = jax.vmap(onset_fn)(ks)
    assert np.asarray(res.success).tolist() == [True, True, False]
    # linear w_s there: 407.4 rad/s
    assert res.message()[2] == RESULTS[RESULTS.unstable_at_start] and float(res.speed[2]) == 420.0
    single = onset_fn(1.2e7)
    np.testing.assert_allclose(float(res.speed[1]), float(single.speed), rtol=1e-10)


def test_bad_arguments():
    rotor = jeffcott_like()
    with pytest.raises(ValueError, match="speed_range"):
        rj.onset_speed(rotor, UNBALANCE, (500.0, 100.0))
    with pytest.raises(ValueError, match="speed"):
        rj.periodic_response(rotor, -1.0, UNBALANCE)


# The tangent scan (`monodromy_map`) and jax.jacfwd of the period map differentiate the
# same discrete map, one by hand and one automatically: round-off only.
TANGENT_RTOL = 1e-10


def test_tangent_scan_monodromy_equals_jacfwd_with_a_seal():
    """With a nonlinear seal the step's tangent includes the seal Newton's implicit
    derivative; compare it with automatic forward differentiation of the period map,
    and with central differences, at an orbit where the seal eccentricity is large."""
    from rotorjax._periodic.shooting import monodromy_map

    seal = rj.MuszynskaSeal(3, K0=2e5, D0=300.0, mf=0.2, tau0=0.45, b=0.5, n_exp=2.0, clearance=5e-5)
    base = jeffcott_like()
    rotor = rj.Rotor(base.shaft_elements, base.disk_elements, base.bearing_elements, [seal])
    settings = rj.ShootingSettings(steps_per_period=32)
    unbalance = (rj.Unbalance(3, 8e-5, 0.0),)
    speed = jnp.asarray(500.0)
    orbit = rj.periodic_response(rotor, 500.0, unbalance, settings=settings)
    ecc = np.hypot(orbit.x0[12], orbit.x0[13]) / 5e-5
    assert ecc > 0.1, ecc  # the seal force is far from linear there
    F = jax.jit(lambda y: monodromy_map(rotor, speed, unbalance, settings)(y))
    P = jax.jit(lambda y: period_map(rotor, speed, unbalance, settings)(y)[0])
    yT, Phi, fault = F(orbit.x0)
    assert bool(is_successful(fault))
    np.testing.assert_allclose(np.asarray(yT), np.asarray(P(orbit.x0)), rtol=0,
                               atol=1e-10 * float(jnp.max(jnp.abs(yT))))
    auto = jax.jit(jax.jacfwd(lambda y: period_map(rotor, speed, unbalance, settings)(y)[0]))(orbit.x0)
    scale = float(jnp.max(jnp.abs(auto)))
    np.testing.assert_allclose(np.asarray(Phi), np.asarray(auto), rtol=0, atol=TANGENT_RTOL * scale)
    np.testing.assert_allclose(np.asarray(orbit.monodromy), np.asarray(Phi), rtol=0, atol=1e-8 * scale)
    # Central differences of the nonlinear map: truncation O(h^2), h = 1e-4 of the state's size.
    y = np.asarray(orbit.x0)
    for i in (12, 13, 40):
        h = 1e-4 * max(abs(y[i]), np.abs(y[:28] if i < 28 else y[28:]).max())
        e = jnp.zeros_like(orbit.x0).at[i].set(h)
        col = (P(orbit.x0 + e) - P(orbit.x0 - e)) / (2 * h)
        np.testing.assert_allclose(np.asarray(col), np.asarray(Phi[:, i]), rtol=0, atol=1e-5 * scale)
