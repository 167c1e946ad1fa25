"""`rj.hopf`: the character of the Hopf bifurcation at a whirl threshold.

References: the Hopf normal form itself and the van der Pol oscillator (closed forms); a
Jeffcott rotor with internal (rotating) damping and hardening or softening cubic supports,
whose circular whirl orbits are exact: a cycle of radius r exists at the speed
``W(r) = sqrt((k + k3 r^2) / m) (1 + c_e / c_i)`` (the linear threshold with the stiffness the
cubic spring has on a circle of radius r), so near the threshold ``W*`` its radius is
``sqrt(2 k (W - W*) / (W* k3))``: above ``W*`` (supercritical) for ``k3 > 0``, below for
``k3 < 0``.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax._periodic.hopf import _critical_pair, first_lyapunov


def _l1(f, dim):
    x0 = jnp.zeros(dim)
    A = jax.jacfwd(f)(x0)
    lam, q, p = _critical_pair(A)
    return lam, q, first_lyapunov(f, x0, A, q, p, jnp.imag(lam))


@pytest.mark.parametrize("s", [0.3, -0.7])
def test_normal_form(s):
    """``x' = -y + s x r^2, y' = x + s y r^2`` is ``r' = s r^3``; with ``q = (1, -i)/sqrt 2``,
    ``|x| = sqrt 2 |z|``, so ``l1 = 2 s`` exactly (round-off)."""
    lam, _, l1 = _l1(lambda x: jnp.array([-x[1] + s * x[0] * (x @ x), x[0] + s * x[1] * (x @ x)]), 2)
    np.testing.assert_allclose(complex(lam), 1j, rtol=0, atol=1e-14)
    np.testing.assert_allclose(float(l1), 2 * s, rtol=1e-12)


def test_van_der_pol_cycle_amplitude():
    """``x'' - (mu - x^2) x' + x = 0``: at small mu the cycle is ``x = 2 sqrt(mu) cos t``; the
    normal form's ``|z|^2 = Re lambda' mu / (-l1)`` with ``Re lambda' = 1/2`` gives that
    amplitude ``2 |z| |q_x|`` (round-off)."""
    lam, q, l1 = _l1(lambda x: jnp.array([x[1], -(x[0] ** 2) * x[1] - x[0]]), 2)
    assert float(l1) < 0
    amplitude_per_sqrt_mu = 2 * np.sqrt(0.5 / -float(l1)) * abs(complex(q[0]))
    np.testing.assert_allclose(amplitude_per_sqrt_mu, 2.0, rtol=1e-12)


K, CE, CI = 1e5, 20.0, 60.0  # each support: N/m, N s/m; the rotating damping, N s/m


def _rotating_damping(q, v, speed, p):
    """Internal viscous damping at a node, fixed frame: ``-c (w' - i speed w)``, ``w = x + i y``."""
    return -p["c"] * (v[0] + speed * q[1]), -p["c"] * (v[1] - speed * q[0])


def _jeffcott(k3):
    """A short, stiff shaft (a rigid body: its bending 1e-5 of the supports' compliance) on a
    cubic spring, an external damper and rotating damping at each end."""
    steel = rj.examples.steel()
    nonlinear = [e for n in (0, 1) for e in (rj.CubicSpring(n, k3, k1=K),
                                             rj.NodalForce(n, _rotating_damping, {"c": CI}))]
    return rj.Rotor([rj.ShaftElement(L=0.2, idl=0.0, odl=0.1, material=steel)], (),
                    [rj.BearingElement(n, kxx=0.0, cxx=CE) for n in (0, 1)], nonlinear_elements=nonlinear)


@pytest.mark.parametrize("k3", [1e11, -1e11])
def test_jeffcott_cycle_matches_the_exact_circular_whirl(k3):
    """Threshold ``sqrt(2k/m)(1 + c_e/c_i)``, whirl ratio ``1 / (1 + c_e/c_i)``, the character
    from the sign of k3 and the cycle's radius coefficient ``sqrt(2 (2k) / (W* 2 k3))`` at both
    nodes (1e-4: the shaft's own bending and the rotary inertia's coupling)."""
    rotor = _jeffcott(k3)
    h = rj.hopf(rotor, (10.0, 500.0), gravity=0.0)
    m = float(rotor.m)
    w_star = np.sqrt(2 * K / m) * (1 + CE / CI)
    assert float(h.speed) == pytest.approx(w_star, rel=1e-4)
    assert float(h.whirl_ratio) == pytest.approx(1 / (1 + CE / CI), rel=1e-6)
    assert bool(h.supercritical) == (k3 > 0)
    np.testing.assert_allclose(np.asarray(h.radius), np.sqrt(2 * K / (w_star * abs(k3))), rtol=1e-4)


def test_journal_bearing_with_its_own_load_is_refused():
    rotor = rj.Rotor([rj.ShaftElement(L=0.2, idl=0.0, odl=0.05, material=rj.examples.steel())],
                     nonlinear_elements=[rj.JournalBearing(n, 0.05, 0.02, 50e-6, 0.02, load=50.0) for n in (0, 1)])
    with pytest.raises(ValueError, match="applies its own load"):
        rj.hopf(rotor, (10.0, 1000.0))


def test_acceleration_dependent_force_is_refused():
    """The state equations carry no acceleration-dependent force: a seal with fluid inertia
    (mf > 0) would be silently wrong, so it is refused by name."""
    rotor = _jeffcott(1e11)
    seal = rj.MuszynskaSeal(0, K0=1e4, D0=10.0, mf=0.5, tau0=0.5, b=0.1, n_exp=1.0, clearance=1e-3)
    rotor = rj.Rotor(rotor.shaft_elements, (), rotor.bearing_elements, [seal], rotor.nonlinear_elements)
    with pytest.raises(ValueError, match="depends on the acceleration"):
        rj.hopf(rotor, (10.0, 500.0), gravity=0.0)
