"""Harmonic balance (AFT, linear coordinates condensed out) and the stability of its orbit.

Independent references:
- the closed-form single-harmonic response of the Duffing-Jeffcott rotor
  (`tests/nonlinear_models.py`: ``u |z_f + k3 u|^2 = |F_c|^2`` by NumPy's
  polynomial roots); its whirl is exactly circular, so the single-harmonic
  solution is the exact periodic orbit and HB's higher harmonics vanish;
- shooting on the PDIM period map (`periodic_response`), Richardson-extrapolated
  in the step: Newmark average acceleration has an O(dt^2) error with an even
  expansion in dt, so ``(4 S_2N - S_N) / 3`` removes its leading term and leaves
  O(dt^4), while HB with enough harmonics is the continuous orbit itself;
- the same PDIM monodromy at the same step count for the multipliers;
- central finite differences for the implicit-function derivatives.

All tests use one rotor structure: the Duffing-Jeffcott rotor plus an
anisotropic cubic spring ``F_x = -k3x x^3`` at the disk (a `NodalForce`), with
``k3x = 0`` for the closed-form tests; so the harmonic orders H = 1, 3, 9 and
the two shooting step counts are the only compiled structures.
"""

import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from jax import monitoring

import rotorjax as rj
from rotorjax._periodic.harmonic_balance import HarmonicBalanceProblem, harmonic_balance
from rotorjax._infra.results import RESULTS

sys.path.insert(0, str(Path(__file__).parent))
import nonlinear_models as nm  # noqa: E402
from margins import assert_below

# Closed-form radius vs HB: the closed form is exact for the circular whirl; HB
# stops at a scaled residual <= 1e-10 (one length scale 1e-3 m of motion through
# |S_1|), i.e. a displacement error ~1e-13 m on radii >= 4e-6 m after Newton's
# quadratic last step: 1e-8 relative (the contract) holds with margin.
CLOSED_FORM_RTOL = 1e-8
# HB's non-synchronous harmonics of a circular whirl are exactly zero; they come
# out at round-off of the converged Newton: 1e-10 of the synchronous amplitude.
ZERO_HARMONIC_RTOL = 1e-10
# HB vs Richardson-extrapolated shooting on the orbit start (q, q'), relative to its
# largest entry (the contract). The remaining O(dt^4) shooting error at
# 256/512 steps and HB's truncation at H = 9 add up to 6e-8 here.
ORBIT_RTOL = 1e-6
# Gradient vs central differences (h = 1e-5 relative): truncation O(h^2) ~1e-10,
# Newton noise ~1e-13 / 2e-5 ~ 1e-8 relative: 1e-6.
GRADIENT_RTOL = 1e-6
FD_STEP = 1e-5

K3X = 1e14  # N/m^3: the x-only cubic term, half the isotropic k3
# rad/s, on the upper (resonant, hardened) branch, where the x-only term makes the whirl
# elliptic (radius 5.3e-5 m, third harmonic ~4e-3 of the first at the disk).
SPEED_ANISO = 420.0
SPEED_THREE = 380.0  # rad/s, inside the three-solution range (radii 1.6e-6, 2.93e-5, 3.06e-5 m)
STEPS = 256  # Newmark steps per period of the monodromy (and shooting's N)
DISK = nm.DISK_NODE
UNB = nm.unbalance()


def cubic_x(q, v, speed, p):
    """``(-k3x x^3, 0)``: a hardening spring acting along x only (N)."""
    del v, speed
    return (-p["k3x"] * q[0] ** 3, 0.0 * q[1])


def make_rotor(k3=nm.K3, kb=2e6, k3x=0.0):
    """`nonlinear_models.duffing_jeffcott` with the x-only cubic term added at the disk."""
    base = nm.duffing_jeffcott(k3, kb)
    extra = rj.NodalForce(DISK, cubic_x, {"k3x": k3x}, length_scale=1e-4)
    return rj.Rotor(base.shaft_elements, base.disk_elements, base.bearing_elements,
                    nonlinear_elements=base.nonlinear_elements + (extra,))


def closed_form_start(rotor, speed, radius, harmonics, factor=1.0):
    """HB unknowns of the circular forward whirl of `radius` at the disk (its closed-form
    phase), times `factor`."""
    z_f, F_c = nm._condensed(rotor, speed, nm.UNBALANCE_ME)
    X = F_c / (z_f + nm.K3 * radius**2)  # (z_f + k3 r^2) X = F_c on the forward whirl
    Q2 = jnp.zeros((harmonics + 1, 2), complex).at[1].set(factor * X * jnp.array([1.0, -1j]))
    return HarmonicBalanceProblem(rotor, UNB, harmonics).pack(Q2)


def relative(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(np.asarray(b))))


# ---- HB vs shooting on a genuinely nonlinear, anisotropic orbit
@pytest.fixture(scope="module")
def aniso():
    rotor = make_rotor(k3x=K3X)
    r_iso = nm.radii(SPEED_ANISO, rotor=make_rotor())[-1]  # upper branch of the isotropic rotor
    hb3 = harmonic_balance(rotor, SPEED_ANISO, UNB, harmonics=3, steps_per_period=STEPS,
                           x0=closed_form_start(rotor, SPEED_ANISO, r_iso, 3))
    start9 = HarmonicBalanceProblem(rotor, UNB, 9).pack(
        jnp.zeros((10, 2), complex).at[:4].set(hb3.coefficients[:, 4 * DISK:4 * DISK + 2]))
    # H = 9 only for the orbit: its multipliers (a one-period monodromy integration, the
    # costliest program to compile) are compared at H = 3.
    hb9 = harmonic_balance(rotor, SPEED_ANISO, UNB, harmonics=9, steps_per_period=STEPS, x0=start9,
                           stability=False)
    shots = {n: rj.periodic_response(rotor, SPEED_ANISO, UNB, x0=hb9.x0,
                                     settings=rj.ShootingSettings(steps_per_period=n))
             for n in (STEPS, 2 * STEPS)}
    return rotor, hb3, hb9, shots


def test_hb_equals_extrapolated_shooting(aniso):
    _, hb3, hb9, shots = aniso
    s1, s2 = (np.asarray(shots[n].x0) for n in (STEPS, 2 * STEPS))
    richardson = (4 * s2 - s1) / 3
    # Shooting alone is off by its O(dt^2) error (~1e-4 at 512 steps); extrapolated, it is not.
    assert relative(s2, richardson) > 10 * ORBIT_RTOL
    e3, e9 = relative(hb3.x0, richardson), relative(hb9.x0, richardson)
    assert_below(e9, ORBIT_RTOL, e9, or_equal=True)
    # The truncation error falls fast with H (smooth orbit): ~1e-4 at H = 3.
    assert e3 > 100 * e9, (e3, e9)
    # The orbit really has higher harmonics: the third is ~4e-3 of the first at the disk.
    Q = np.abs(np.asarray(hb9.coefficients[:, 4 * DISK:4 * DISK + 2]))
    assert Q[3].max() > 1e-3 * Q[1].max()


def test_hb_multipliers_equal_shooting_multipliers(aniso):
    _, hb3, hb9, shots = aniso
    shot = shots[STEPS]
    # The same PDIM monodromy (256 steps), started from two states that differ by
    # d = |x_hb - x_shoot| / |x| (~5e-4: HB's truncation at H = 3 plus shooting's O(dt^2)
    # error). The critical multipliers belong to the whirl modes resonating with the spin on
    # this hardened branch (|Im lambda| T ~ 2 pi); the cubic springs' tangent stiffness
    # moves by ~2 d relative, the modes' frequency by ~d, so mu = exp(lambda T) moves by
    # ~2 pi d (measured: ~3 d): allow 4 pi d (d is a max-norm over all DOFs, not the disk's).
    d = relative(shot.x0, hb3.x0)
    mu, ref = np.asarray(hb3.multipliers), np.asarray(shot.multipliers)
    gap = max(np.min(np.abs(ref - m)) for m in mu)
    assert_below(gap, 4 * np.pi * d, (gap, d), or_equal=True)
    assert bool(hb3.stable) == bool(np.max(np.abs(ref)) < 1)
    np.testing.assert_allclose(np.abs(mu), np.sort(np.abs(mu))[::-1])  # decreasing modulus
    assert np.all(np.isnan(np.asarray(hb9.multipliers))) and not bool(hb9.stable)  # not computed


# ---- HB vs the closed-form Duffing-Jeffcott response
@pytest.fixture(scope="module")
def three_branches():
    rotor = make_rotor()
    radii = nm.radii(SPEED_THREE, rotor=rotor)
    assert radii.size == 3
    # Multipliers at H = 3 only (the program `aniso` compiled); H = 1 checks the orbit.
    out = {H: [harmonic_balance(rotor, SPEED_THREE, UNB, harmonics=H, steps_per_period=STEPS,
                                x0=closed_form_start(rotor, SPEED_THREE, r, H, factor=1.01),
                                stability=H == 3)
               for r in radii] for H in (1, 3)}
    return rotor, radii, out


@pytest.mark.parametrize("harmonics", [1, 3])
def test_hb_reaches_every_closed_form_branch(three_branches, harmonics):
    _, radii, out = three_branches
    for r, res in zip(radii, out[harmonics]):
        assert bool(res.success)
        np.testing.assert_allclose(float(res.amplitude(DISK)), r, rtol=CLOSED_FORM_RTOL)
        Q = np.abs(np.asarray(res.coefficients))
        others = np.delete(Q, 1, axis=0)
        assert_below(others.max(), ZERO_HARMONIC_RTOL * Q[1].max(), or_equal=True)
        # Circular forward whirl: y = -i x at the disk.
        Qx, Qy = np.asarray(res.coefficients[1, 4 * DISK:4 * DISK + 2])
        np.testing.assert_allclose(Qy, -1j * Qx, rtol=0, atol=ZERO_HARMONIC_RTOL * abs(Qx))
    if harmonics == 3:
        # The middle branch (between the folds) is unstable, the outer two stable.
        assert [bool(res.stable) for res in out[harmonics]] == [True, False, True]


def test_default_start_is_the_linear_response():
    # Below the three-solution range the response is unique: from the default start
    # (the linear response, the cubic springs linearised at the centre: k1 = 0) HB
    # reaches the closed-form radius.
    rotor = make_rotor()
    speed = 340.0
    (r,) = nm.radii(speed, rotor=rotor)
    res = harmonic_balance(rotor, speed, UNB, harmonics=1, stability=False)
    np.testing.assert_allclose(float(res.amplitude(DISK)), r, rtol=CLOSED_FORM_RTOL)


# ---- derivatives (implicit function theorem)
def test_amplitude_gradient_matches_finite_differences(aniso):
    _, hb3, _, _ = aniso
    x0 = hb3.unknowns

    def amp(k3x, kb, speed):
        res = harmonic_balance(make_rotor(kb=kb, k3x=k3x), speed, UNB, harmonics=3,
                               steps_per_period=STEPS, x0=x0)
        return res.amplitude(DISK)

    p = (K3X, 2e6, SPEED_ANISO)
    grad = jax.grad(amp, argnums=(0, 1, 2))(*p)
    for i, g in enumerate(grad):
        h = FD_STEP * p[i]
        up = list(p); up[i] += h  # noqa: E702
        dn = list(p); dn[i] -= h  # noqa: E702
        fd = (amp(*up) - amp(*dn)) / (2 * h)
        np.testing.assert_allclose(float(g), float(fd), rtol=GRADIENT_RTOL)


# ---- compilation, errors and status
_traces = []
monitoring.register_event_duration_secs_listener(
    lambda name, duration, **kw: _traces.append(name)
    if name == "/jax/core/compile/jaxpr_trace_duration" else None)


def test_new_speed_does_not_retrace(three_branches):
    rotor, radii, out = three_branches
    x0 = out[1][0].unknowns
    start = len(_traces)
    res = harmonic_balance(rotor, SPEED_THREE + 7.0, UNB, harmonics=1, steps_per_period=STEPS, x0=x0,
                           stability=False)
    jax.block_until_ready(res.x0)
    assert len(_traces) == start


def test_bad_arguments():
    rotor = make_rotor()
    with pytest.raises(ValueError, match="harmonics=0"):
        harmonic_balance(rotor, 500.0, UNB, harmonics=0)
    with pytest.raises(ValueError, match="n_time=6"):
        harmonic_balance(rotor, 500.0, UNB, harmonics=3, n_time=6)
    for w in (0.0, -1.0):
        with pytest.raises(ValueError, match="speed"):
            harmonic_balance(rotor, w, UNB, harmonics=1)
    with pytest.raises(ValueError, match="x0 has shape"):
        harmonic_balance(rotor, 500.0, UNB, harmonics=1, x0=jnp.zeros(4))
    linear = rj.Rotor(rotor.shaft_elements, rotor.disk_elements, rotor.bearing_elements)
    with pytest.raises(ValueError, match="no seal or nonlinear element"):
        harmonic_balance(linear, 500.0, UNB)


def test_non_convergence_is_reported(three_branches):
    rotor, radii, _ = three_branches
    x0 = closed_form_start(rotor, SPEED_THREE, radii[-1], 1, factor=1.01)
    kwargs = dict(harmonics=1, steps_per_period=STEPS, x0=x0, max_iter=0, stability=False)
    res = harmonic_balance(rotor, SPEED_THREE, UNB, throw=False, **kwargs)
    assert res.result == RESULTS.hb_not_converged and float(res.residual) > 1e-10
    assert "did not converge" in res.message()
    with pytest.raises(RuntimeError, match="did not converge"):
        harmonic_balance(rotor, SPEED_THREE, UNB, **kwargs)
