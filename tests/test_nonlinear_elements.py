"""Built-in nonlinear laws (CubicSpring, RubContact, SqueezeFilmDamper), NodalForce, contact state.

Sources:
- PDIM is an exact Schur-complement rearrangement of the monolithic
  Newmark–Newton step (REFERENCE.md §5.1-5.2), whatever the nonlinear force,
  so the two trajectories agree to round-off (tests/test_integrate.py does the
  seals' version).
- Short squeeze-film damper, circular centred orbit (CCO), pi-film:
  ``F_r = -mu R L^3/c^2 2 e^2 psi'/(1 - e^2)^2``,
  ``F_t = -mu R L^3/c^2 pi e psi'/(2 (1 - e^2)^(3/2))``; 2pi-film ``F_r = 0``
  and twice ``F_t``; centred damping ``pi mu R L^3/(2 c^3)`` (pi) and
  ``pi mu R L^3/c^3`` (2pi). Vance, Zeidan & Murphy, *Machinery Vibration and
  Rotordynamics* (2010) §5; L. San Andrés, *Squeeze Film Dampers*, Texas A&M
  notes 13 (2010) eq. (13)-(16). (Re-derived: the integrals
  ``int_0^pi sin cos/(1 - e cos)^3 = 2e/(1-e^2)^2`` and
  ``int_0^pi sin^2/(1 - e cos)^3 = pi/(2 (1-e^2)^(3/2))``.)
- The film quadrature against `scipy.integrate.quad` of the same integrand.
- Jacobians against central differences of `force`.

Run: ``.venv/bin/python -m pytest tests/test_nonlinear_elements.py``.
"""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad

import rotorjax as rj  # enables float64
from rotorjax._model.dofs import translation_dofs
from rotorjax._elements.nonlinear import CubicSpring, NodalForce
from rotorjax._elements.nonlinear_laws import (ContactState, RubContact, SqueezeFilmDamper,
                                               contact_state)
from rotorjax._elements.unbalance import Unbalance
from rotorjax._integrate.monolithic import MonolithicNewmark
from rotorjax._integrate.time_response import time_response
from rotorjax._infra.results import RESULTS
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# PDIM vs monolithic: the same equations to Newton rtol 1e-12; what remains is
# the round-off of two algebraically equal linear solves (observed ~1e-14).
PDIM_VS_MONOLITHIC_RTOL = 1e-9
NEWTON = dict(rtol=1e-12, atol=1e-18, max_iter=30)
# Jacobians vs central differences with steps chosen per state (below): the
# truncation (h/scale)^2 ~ 1e-8 and round-off ~ eps F/(h F') ~ 1e-9 bound it.
FD_RTOL = 1e-6
# CubicSpring's analytic Jacobian vs jax.jacfwd: the same expression, round-off.
JACFWD_RTOL = 1e-12
# SFD closed forms and centred damping: the quadrature error (below 1e-13 up to
# e = 0.9, see SFD_QUAD_RTOL) plus round-off.
CLOSED_FORM_RTOL = 1e-12
# The SFD quadrature vs scipy.integrate.quad (epsrel 1e-13) over random states,
# worst case relative to max|F|: the measured errors of nonlinear_laws's table
# (e <= 0.9: 3e-14; e = 0.95: 1e-9 pi, 1e-14 2pi) with ~5x margin.
SFD_QUAD_RTOL = {(0.5, "pi"): 1e-12, (0.9, "pi"): 2e-13, (0.95, "pi"): 5e-9,
                 (0.5, "2pi"): 1e-12, (0.9, "2pi"): 2e-13, (0.95, "2pi"): 1e-13}
# Rub: far from contact the softplus tail w exp(delta/w) is < 1e-12 k c (the
# brief's bound); deep in contact s(delta) - delta = w log(1 + exp(-delta/w)),
# exp(-200) here: round-off only.
RUB_FAR_ATOL_PER_KC = 1e-12
RUB_DEEP_RTOL = 1e-13

SPEED = 300.0  # rad/s, below the first critical (~360 rad/s) of the test rotor
DT, T_END, SAVE = 1e-4, 0.04, 10  # 400 steps, 1.4 revolutions
C_RUB, C_SFD = 3e-5, 1e-4  # m


def law(q, v, speed, p):
    """The NodalForce: a saturating spring and a displacement-dependent damper."""
    del speed
    return -p["k"] * p["a"] * jnp.tanh(q / p["a"]) - p["c"] * v * jnp.sum(q**2) / p["a"] ** 2


def _elements(c_sfd=C_SFD):
    return [SqueezeFilmDamper(0, R=0.05, L=0.015, c=c_sfd, mu=0.003, tag="sfd left"),
            SqueezeFilmDamper(4, R=0.05, L=0.015, c=c_sfd, mu=0.003, cavitation="2pi"),
            RubContact(2, clearance=C_RUB, k_contact=2e7, mu=0.2, radius=0.015, tag="rub"),
            CubicSpring(1, 2e15),
            NodalForce(3, law, dict(k=1e6, a=2e-5, c=100.0))]


def _rotor(elements):
    """4 shaft elements, an 8 kg disk at node 2, bearings at 0 and 4: the one structure."""
    mat = rj.Material(rho=7810.0, E=2.1e11, G_s=8.1e10, name="steel")
    shaft = [rj.ShaftElement(0.15, 0.0, 0.03, mat) for _ in range(4)]
    disks = [rj.DiskElement(2, 8.0, 0.02, 0.035)]
    bearings = [rj.BearingElement(0, kxx=2e6, cxx=60.0), rj.BearingElement(4, kxx=2e6, cxx=60.0)]
    return rj.Rotor(shaft, disks, bearings, nonlinear_elements=elements)


def _unbalance(me_left):
    # The same three unbalances every run (one compiled structure); the left one drives the SFD.
    return [Unbalance(2, 3e-4), Unbalance(0, me_left), Unbalance(4, 3e-3, 1.0)]


def _radius(resp, node):
    return np.hypot(*np.asarray(resp.q[:, translation_dofs(node)]).T)


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(np.asarray(b))))


@pytest.fixture(scope="module")
def rotor():
    return _rotor(_elements())


@pytest.fixture(scope="module")
def runs(rotor):
    args = (rotor, SPEED, T_END, DT, _unbalance(3e-3))
    pdim = time_response(*args, save_every=SAVE, solver=rj.PDIM(**NEWTON))
    mono = time_response(*args, save_every=SAVE, solver=MonolithicNewmark(**NEWTON))
    return pdim, mono


# ---- PDIM vs the monolithic reference, every law at once -------------------

def test_pdim_matches_monolithic_every_law(runs):
    pdim, mono = runs
    assert bool(pdim.success) and bool(mono.success)
    # Every law is well into its nonlinear range during the run:
    assert _radius(pdim, 0).max() / C_SFD > 0.2  # pi-film SFD: (1 - e^2)^-2 > 1.09
    assert _radius(pdim, 4).max() / C_SFD > 0.2  # 2pi-film SFD
    assert _radius(pdim, 2).max() - C_RUB > 0.02 * C_RUB  # rub: real contact, > 600 smoothing widths
    assert 2e15 * _radius(pdim, 1).max() ** 2 > 0.5e6  # cubic term > 25 % of the bearing stiffness
    assert _radius(pdim, 3).max() > 2e-5  # NodalForce: past its tanh knee a
    assert_below(_rel(pdim.q, mono.q), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)
    assert_below(_rel(pdim.qdot, mono.qdot), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)


def test_contact_state_of_a_touching_run(rotor, runs):
    pdim, _ = runs
    (state,) = contact_state(rotor, pdim)
    assert isinstance(state, ContactState) and state.n == 2 and state.index == 2
    # Independent reference: the disk node's radius from the saved q, minus the clearance.
    delta = _radius(pdim, 2) - C_RUB
    np.testing.assert_allclose(np.asarray(state.penetration), delta, rtol=0, atol=1e-20)
    np.testing.assert_array_equal(np.asarray(state.in_contact), delta > 0)
    assert 0 < float(state.contact_fraction) < 1
    assert float(state.contact_fraction) == np.mean(delta > 0)
    assert float(state.first_contact_time) == float(pdim.t[np.argmax(delta > 0)])


# ---- SFD bottoming: a fault, with its name and node ------------------------

@pytest.fixture(scope="module")
def bottoming(rotor):
    # Same structure (no recompile): a 10x larger left unbalance pushes the pi-film damper through c.
    return time_response(rotor, SPEED, T_END, DT, _unbalance(3e-2), save_every=SAVE, throw=False,
                         solver=rj.PDIM(**NEWTON))


def test_sfd_bottoming_reported(rotor, bottoming):
    resp = bottoming
    assert resp.result == RESULTS.seal_rub and int(resp.fault_node) == 0
    assert float(resp.fault_eccentricity) >= 1
    msg = resp.message()
    assert "squeeze-film damper bottoming" in msg and "node 0" in msg
    assert f"step {int(resp.fault_step)}" in msg
    # The rub never touched in this short run: no contact, NaN first time.
    (state,) = contact_state(rotor, resp)
    assert float(state.contact_fraction) == 0 and np.isnan(float(state.first_contact_time))
    with pytest.raises(RuntimeError, match="squeeze-film damper bottoming: .* node 0"):
        time_response(rotor, SPEED, T_END, DT, _unbalance(3e-2), save_every=SAVE, solver=rj.PDIM(**NEWTON))


# ---- Jacobians ------------------------------------------------------------------

def _fd_jacobians(el, q, v, a, speed, hq, hv):
    """Central differences of `force` in q (step hq) and q' (step hv); dF/dq'' by step 1."""
    f = lambda *x: np.asarray(el.force(*(jnp.asarray(y) for y in x), speed))  # noqa: E731
    out = []
    for i, h in ((0, hq), (1, hv), (2, 1.0)):
        cols = []
        for k in range(2):
            e = np.zeros(2)
            e[k] = h
            args_p, args_m = [q, v, a], [q, v, a]
            args_p[i], args_m[i] = args_p[i] + e, args_m[i] - e
            cols.append((f(*args_p) - f(*args_m)) / (2 * h))
        out.append(np.stack(cols, axis=1))
    return out


# (element, q, q', step in q, step in q'): states off the centre, in and out of contact.
_RUB = RubContact(2, clearance=C_RUB, k_contact=2e7, mu=0.3, radius=0.01)
_RUB_SLOW = RubContact(2, clearance=C_RUB, k_contact=2e7, mu=0.3, slip_velocity=1e-4)
_W = float(_RUB.smoothing)
JACOBIAN_CASES = [
    ("rub deep", _RUB, C_RUB * 1.2 * np.array([0.6, 0.8]), np.array([0.01, -0.02]), 1e-4 * _W, 1e-4),
    ("rub touching", _RUB, (C_RUB + _W) * np.array([0.8, -0.6]), np.array([0.01, -0.02]), 1e-4 * _W, 1e-4),
    # v_rel ~ slip_velocity: the friction's tanh is in its linear-to-saturating range
    ("rub sliding reversal", _RUB_SLOW, C_RUB * 1.1 * np.array([1.0, 0.0]), np.array([0.3, 0.8e-4]),
     1e-4 * _W, 1e-8),
    ("sfd pi", SqueezeFilmDamper(0, 0.05, 0.015, C_SFD, 0.003), 0.6 * C_SFD * np.array([0.6, -0.8]),
     np.array([0.02, 0.01]), 1e-5 * C_SFD, 1e-5 * 0.02),
    ("sfd 2pi", SqueezeFilmDamper(0, 0.05, 0.015, C_SFD, 0.003, "2pi"), 0.7 * C_SFD * np.array([-0.6, 0.8]),
     np.array([0.005, 0.02]), 1e-5 * C_SFD, 1e-5 * 0.02),
    ("cubic", CubicSpring(1, 2e15, 3e5), np.array([2e-5, -1e-5]), np.array([0.01, 0.0]), 1e-10, 1e-4),
    ("nodal force", NodalForce(3, law, dict(k=1e6, a=2e-5, c=100.0)), np.array([1.5e-5, 2.5e-5]),
     np.array([0.01, -0.004]), 1e-10, 1e-6),
]


@pytest.mark.parametrize("name, el, q, v, hq, hv", JACOBIAN_CASES, ids=[c[0] for c in JACOBIAN_CASES])
def test_force_jacobians_match_central_differences(name, el, q, v, hq, hv):
    a = np.array([3.0, -1.0])
    got = [np.asarray(j) for j in el.force_jacobians(jnp.asarray(q), jnp.asarray(v), jnp.asarray(a), SPEED)]
    ref = _fd_jacobians(el, q, v, a, SPEED, hq, hv)
    for g, r, what in zip(got, ref, ("dF/dq", "dF/dq'", "dF/dq''")):
        scale = max(np.max(np.abs(r)), 1e-300)
        assert_below(np.max(np.abs(g - r)), FD_RTOL * scale + 1e-300, f"{name} {what}: {g} vs {r}", or_equal=True)


def test_cubic_spring_analytic_jacobian_matches_jacfwd():
    el = CubicSpring(1, 2e15, 3e5)
    q, v, a = jnp.array([2e-5, -1e-5]), jnp.array([0.01, 0.0]), jnp.zeros(2)
    ref = jax.jacfwd(lambda x: el.force(x, v, a, SPEED))(q)
    np.testing.assert_allclose(el.force_jacobians(q, v, a, SPEED)[0], ref, rtol=JACFWD_RTOL)


# ---- squeeze-film damper: closed forms and quadrature ----------------------

SFD = dict(R=0.05, L=0.015, c=C_SFD, mu=0.003)


@pytest.mark.parametrize("cavitation", ["pi", "2pi"])
@pytest.mark.parametrize("e", [0.3, 0.8])
def test_sfd_circular_centred_orbit_closed_form(cavitation, e):
    el = SqueezeFilmDamper(0, **SFD, cavitation=cavitation)
    R, L, c, mu = SFD["R"], SFD["L"], SFD["c"], SFD["mu"]
    psi, rate = 0.7, 250.0  # whirl angle (rad) and forward whirl rate (rad/s)
    er, et = np.array([np.cos(psi), np.sin(psi)]), np.array([-np.sin(psi), np.cos(psi)])
    F = np.asarray(el.force(jnp.asarray(e * c * er), jnp.asarray(e * c * rate * et), jnp.zeros(2), SPEED))
    k = mu * R * L**3 / c**2
    Ft = -k * np.pi * e * rate / (2 * (1 - e**2) ** 1.5)
    Fr = -k * 2 * e**2 * rate / (1 - e**2) ** 2
    if cavitation == "2pi":
        Fr, Ft = 0.0, 2 * Ft
    scale = np.hypot(Fr, Ft)
    assert_below(abs(F @ er - Fr), CLOSED_FORM_RTOL * scale, or_equal=True)
    assert_below(abs(F @ et - Ft), CLOSED_FORM_RTOL * scale, or_equal=True)


@pytest.mark.parametrize("cavitation, factor", [("pi", 0.5), ("2pi", 1.0)])
def test_sfd_centred_linear_damping(cavitation, factor):
    el = SqueezeFilmDamper(0, **SFD, cavitation=cavitation)
    K, C, M = (np.asarray(m) for m in el.matrices(SPEED))
    C_ref = factor * np.pi * SFD["mu"] * SFD["R"] * SFD["L"] ** 3 / SFD["c"] ** 3
    np.testing.assert_allclose(C, C_ref * np.eye(2), rtol=0, atol=CLOSED_FORM_RTOL * C_ref)
    assert np.all(K == 0) and np.all(M == 0)  # a squeeze film has no stiffness or inertia at the centre
    assert float(el.centred_damping()) == pytest.approx(C_ref, rel=CLOSED_FORM_RTOL)
    # At rest the force is zero and its Jacobians finite (the safe velocity direction).
    q = jnp.array([0.3, -0.2]) * SFD["c"]
    assert np.all(np.asarray(el.force(q, jnp.zeros(2), jnp.zeros(2), SPEED)) == 0)
    assert all(np.all(np.isfinite(j)) for j in el.force_jacobians(q, jnp.zeros(2), jnp.zeros(2), SPEED))


def _quad_force(q, v, cavitation):
    R, L, c, mu = SFD["R"], SFD["L"], SFD["c"], SFD["mu"]

    def P(t):
        return mu * L**3 * (v[0] * np.cos(t) + v[1] * np.sin(t)) / (c - q[0] * np.cos(t) - q[1] * np.sin(t)) ** 3

    phi = np.arctan2(v[1], v[0])
    a, b = (phi - np.pi / 2, phi + np.pi / 2) if cavitation == "pi" else (0.0, 2 * np.pi)
    kw = dict(epsabs=0, epsrel=1e-13, limit=1000)
    return -R * np.array([quad(lambda t: P(t) * np.cos(t), a, b, **kw)[0],
                          quad(lambda t: P(t) * np.sin(t), a, b, **kw)[0]])


# quad flags round-off near its epsrel = 1e-13 target; the comparison itself bounds the error.
@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("cavitation", ["pi", "2pi"])
@pytest.mark.parametrize("e", [0.5, 0.9, 0.95])
def test_sfd_quadrature_matches_scipy_quad(cavitation, e):
    el = SqueezeFilmDamper(0, **SFD, cavitation=cavitation)
    force = jax.jit(lambda q, v: el.force(q, v, jnp.zeros(2), SPEED))
    rng = np.random.default_rng(7)
    for _ in range(6):  # general motion: position and velocity directions at random
        ang = rng.uniform(0, 2 * np.pi)
        q = e * SFD["c"] * np.array([np.cos(ang), np.sin(ang)])
        v = rng.normal(size=2) * 0.01
        ref = _quad_force(q, v, cavitation)
        got = np.asarray(force(jnp.asarray(q), jnp.asarray(v)))
        assert_below(np.max(np.abs(got - ref)), SFD_QUAD_RTOL[(e, cavitation)] * np.max(np.abs(ref)), or_equal=True)


def test_sfd_fault_measure():
    el = SqueezeFilmDamper(0, **SFD)
    assert float(el.eccentricity(jnp.array([0.6, 0.8]) * SFD["c"])) == pytest.approx(1.0, rel=1e-15)
    assert el.fault_name == "squeeze-film damper bottoming" and float(el.length_scale) == SFD["c"]
    # Past the clearance the force stays finite (the clipped film: a stiff wall).
    assert np.all(np.isfinite(el.force(jnp.array([1.2 * SFD["c"], 0.0]), jnp.array([0.01, 0.0]),
                                       jnp.zeros(2), SPEED)))


# ---- rub contact: the force law -----------------------------------------------

def test_rub_no_force_inside_the_clearance():
    el = _RUB
    kc = float(el.k_contact) * C_RUB
    for r in (0.0, 0.5 * C_RUB, 0.97 * C_RUB):  # 0.97 c: delta = -30 smoothing widths
        q = jnp.array([0.6, 0.8]) * r
        F = np.asarray(el.force(q, jnp.array([0.01, -0.02]), jnp.zeros(2), SPEED))
        assert_below(np.max(np.abs(F)), RUB_FAR_ATOL_PER_KC * kc, or_equal=True)
        assert not bool(el.in_contact(q))
    # At the centre (|q| = 0) the Jacobians exist (safe norm) and vanish; so do `matrices`.
    jac = el.force_jacobians(jnp.zeros(2), jnp.zeros(2), jnp.zeros(2), SPEED)
    assert all(np.all(np.asarray(j) == 0) for j in jac)
    assert all(np.all(np.asarray(m) == 0) for m in el.matrices(SPEED))
    assert float(el.eccentricity(jnp.array([1.0, 0.0]))) == 0  # a rub is not a fault


@pytest.mark.parametrize("v_t", [0.05, -0.05, -0.5])  # tangential whirl velocity, m/s (v_rel = v_t + 3 m/s ...)
def test_rub_deep_contact_normal_force_and_friction(v_t):
    el = _RUB
    n = np.array([0.6, 0.8])
    t = np.array([-0.8, 0.6])  # the x -> y tangent
    delta = 0.2 * C_RUB  # 200 smoothing widths deep
    q = (C_RUB + delta) * n
    speed = -60.0 if v_t == -0.5 else SPEED  # backward spin: radius speed = -0.6 m/s, v_rel < 0
    v = v_t * t + 0.003 * n  # a radial component does not slide
    F = np.asarray(el.force(jnp.asarray(q), jnp.asarray(v), jnp.zeros(2), speed))
    Fn_ref = float(el.k_contact) * delta
    np.testing.assert_allclose(-F @ n, Fn_ref, rtol=RUB_DEEP_RTOL)  # toward the centre, k delta
    assert float(el.penetration(jnp.asarray(q))) == pytest.approx(delta, rel=1e-12)
    assert bool(el.in_contact(jnp.asarray(q)))
    v_rel = v_t + float(el.radius) * speed
    # Friction opposes the sliding velocity; |v_rel| >> v_s, so tanh = sign to round-off.
    assert np.sign(F @ t) == -np.sign(v_rel)
    np.testing.assert_allclose(abs(F @ t), float(el.mu) * Fn_ref, rtol=RUB_DEEP_RTOL)


def test_rub_default_smoothing_and_slip_scale():
    el = RubContact(0, clearance=2e-4, k_contact=1e7)
    assert float(el.smoothing) == 1e-3 * 2e-4
    assert float(el.slip_scale(500.0)) == pytest.approx(2e-7 * 500.0, rel=1e-15)
    assert float(el.slip_scale(0.0)) == pytest.approx(2e-7 * 1.0, rel=1e-15)  # the 1 rad/s floor
    # At first touch the smoothed force is k w log 2 (the kink of max(0, delta) rounded off).
    F = el.normal_force(jnp.array([2e-4, 0.0]))
    assert float(F) == pytest.approx(1e7 * 2e-7 * np.log(2), rel=1e-14)


# ---- constructor errors -------------------------------------------------------

@pytest.mark.parametrize("build, names", [
    (lambda: RubContact(1, clearance=0.0, k_contact=1e6), ("RubContact.clearance", "0.0", "> 0")),
    (lambda: RubContact(1, clearance=1e-4, k_contact=-1.0), ("RubContact.k_contact", "-1.0")),
    (lambda: RubContact(1, clearance=1e-4, k_contact=1e6, mu=-0.1), ("RubContact.mu", ">= 0")),
    (lambda: RubContact(1.5, clearance=1e-4, k_contact=1e6), ("RubContact.n", "1.5")),
    (lambda: SqueezeFilmDamper(0, R=0.05, L=0.0, c=1e-4, mu=0.01), ("SqueezeFilmDamper.L", "> 0")),
    (lambda: SqueezeFilmDamper(0, R=0.05, L=0.01, c=1e-4, mu=float("nan")), ("SqueezeFilmDamper.mu", "nan")),
    (lambda: SqueezeFilmDamper(0, R=0.05, L=0.01, c=1e-4, mu=0.01, cavitation="half"),
     ("SqueezeFilmDamper.cavitation", "'half'", '"pi"', '"2pi"')),
], ids=["rub_clearance", "rub_k", "rub_mu", "rub_node", "sfd_L", "sfd_mu", "sfd_cavitation"])
def test_constructor_errors(build, names):
    with pytest.raises(ValueError) as info:
        build()
    for name in names:
        assert name in str(info.value)


def test_contact_state_errors(runs):
    pdim, _ = runs
    no_rub = _rotor([CubicSpring(1, 1e15)])
    with pytest.raises(ValueError, match="no RubContact"):
        contact_state(no_rub, pdim)
    shaft = [rj.ShaftElement(0.1, 0.0, 0.03, no_rub.shaft_elements[0].material)] * 8  # 9 nodes
    bigger = rj.Rotor(shaft, nonlinear_elements=[RubContact(1, 1e-4, 1e6)])
    with pytest.raises(ValueError, match="ndof=36"):
        contact_state(bigger, pdim)


# ---- model files and ROSS -------------------------------------------------------

def _assert_identical(a, b):
    assert jax.tree_util.tree_structure(a) == jax.tree_util.tree_structure(b)
    for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b), strict=True):
        x, y = np.asarray(x), np.asarray(y)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


def _savable():
    els = _elements()[:4] + [RubContact(3, 1.7e-5, 3.3e6, mu=0.15, radius=0.02, smoothing=3e-9,
                                        slip_velocity=2e-3)]
    return _rotor(els)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_load_round_trip(tmp_path, suffix):
    rotor = _savable()
    path = tmp_path / f"rotor{suffix}"
    rj.save(rotor, path)
    loaded = rj.load(path)
    _assert_identical(loaded, rotor)
    assert [type(e).__name__ for e in loaded.nonlinear_elements] == [
        "SqueezeFilmDamper", "SqueezeFilmDamper", "RubContact", "CubicSpring", "RubContact"]
    assert loaded.nonlinear_elements[1].cavitation == "2pi" and loaded.nonlinear_elements[0].tag == "sfd left"


def test_save_refuses_nodal_force(tmp_path, rotor):
    with pytest.raises(ValueError, match=r"nonlinear_elements\[4\]=NodalForce .* Python function"):
        rj.save(rotor, tmp_path / "r.toml")
    assert not list(tmp_path.iterdir())


def _bad_file(tmp_path, edit):
    path = tmp_path / "r.json"
    rj.save(_savable(), path)
    data = json.loads(path.read_text())
    edit(data["nonlinear"])
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("edit, expected", [
    (lambda t: t[0].update(kind="rubb"),
     ("nonlinear[0].kind='rubb'", "did you mean 'rub'", "cubic_spring, rub, squeeze_film_damper")),
    (lambda t: t[2].pop("k_contact"), ("nonlinear[2]", "missing required field 'k_contact'")),
    (lambda t: t[0].update(cavitation="full"), ("nonlinear[0]", "SqueezeFilmDamper.cavitation='full'")),
    (lambda t: t[3].update(n=9), ("nonlinear[3].n=9", "past the shaft")),
], ids=["unknown_kind", "missing_field", "bad_value", "bad_node"])
def test_bad_nonlinear_table(tmp_path, edit, expected):
    with pytest.raises(ValueError) as info:
        rj.load(_bad_file(tmp_path, edit))
    for text in expected:
        assert text in str(info.value)


def test_to_ross_refuses_nonlinear_elements():
    pytest.importorskip("ross")
    with pytest.raises(NotImplementedError) as info:
        rj.to_ross(_savable())
    msg = str(info.value)
    assert "5 problem(s)" in msg and "nonlinear_elements[2]" in msg and "no ROSS equivalent" in msg
