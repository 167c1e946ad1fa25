"""Time integration: PDIM, the monolithic Newmark-Newton reference, faults, post-processing.

Sources:
- Newmark average acceleration and the corrected PDIM statement: REFERENCE.md
  §5.1-5.2 (the target paper's eq. 14-22). PDIM is an exact Schur-complement
  rearrangement of the monolithic Newmark-Newton step, so the two agree to
  round-off.
- Energy conservation of average acceleration for linear undamped systems
  (the trapezoidal rule conserves quadratic invariants; gyroscopic forces do
  no work): Newmark (1959); Hughes, *The Finite Element Method* (1987) §9.3.
- Steady state vs the frequency-domain solution ``(K - w^2 M + i w C) Q = F``
  built here from `assemble`; the Newmark period error is ``(w dt)^2 / 12``.
- Muszynska seal: REFERENCE.md §3.1 (rotorjax._elements.seal).

Run: ``.venv/bin/python -m pytest tests/test_integrate.py``.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj  # enables float64
from rotorjax._model.dofs import translation_dofs
from rotorjax._elements.seal import MuszynskaSeal
from rotorjax._elements.unbalance import Unbalance, unbalance_amplitude
from rotorjax._integrate.monolithic import MonolithicNewmark
from rotorjax._integrate.newmark import NewmarkState, initial_state
from rotorjax._integrate.pdim import pdim_step
from rotorjax._integrate.time_response import (TimeResponseResults, integrate_period, integration_system,
                                               time_response)
from rotorjax._infra.results import RESULTS
from rotorjax._studies.post import amplitude_spectrum, orbit, peaks, poincare
from rotorjax._infra.tolerances import (NEWTON_ATOL_PER_CLEARANCE, NEWTON_MAX_ITER, NEWTON_RTOL,
                                  seal_newton_tolerances)
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# PDIM vs monolithic: the same equations solved to Newton rtol 1e-12; the
# remaining difference is round-off of two algebraically equal linear solves
# (observed ~2e-13 over 2000 steps). The brief asks for 1e-9.
PDIM_VS_MONOLITHIC_RTOL = 1e-9
# Newton settings of every nonlinear run: converged to ~1e4 ulp of q2, far
# below every other error in this file.
NEWTON = dict(rtol=1e-12, atol=1e-18, max_iter=20)
# Newmark average acceleration is second order: the fitted log-log slope of
# the error against dt must be 2 within this margin.
ORDER, ORDER_MARGIN = 2.0, 0.1
# Energy of a linear undamped rotor is conserved exactly by the scheme; what
# is left is round-off accumulated over 1e4 steps (~sqrt(n) * 1e2 ulp).
ENERGY_RTOL = 1e-10
# Steady state vs frequency domain: period error (w dt)^2/12 = 4.7e-6 at
# w dt = 7.5e-3 (the start-up transient is of that order too, see
# `_steady_state_error`); 1e-4 as the brief asks.
FREQUENCY_DOMAIN_RTOL = 1e-4
# Step-map Jacobian (implicit derivative of the seal Newton solve) vs central
# differences with relative step 1e-6: truncation ~1e-12, round-off ~1e-10.
FD_STEP, FD_RTOL = 1e-6, 1e-6
# Post-processing on synthetic signals: on-bin Hann amplitudes are exact up
# to leakage from the other on-bin lines (zero) and round-off; the Hermite
# Poincaré interpolation is 4th order: (h w)^4 / 384 ~ 1e-9 at h w = 0.03.
SPECTRUM_RTOL = 1e-10
POINCARE_RTOL = 1e-8

SPEED = 150.0  # rad/s, between the first (92-97 rad/s) and second (274-298 rad/s) modes
SEAL_NODE = 2


def _seal(**kw):
    """A Muszynska seal at node 2 sized for rotor_example (clearance 0.2 mm)."""
    values = dict(K0=2e5, D0=500.0, mf=0.5, tau0=0.45, b=0.5, n_exp=2.5, clearance=2e-4)
    return MuszynskaSeal(SEAL_NODE, **{**values, **kw})


def _rotor(seals=(), cxx=0.0):
    base = rj.examples.rotor_example()
    bearings = [rj.BearingElement(b.n, kxx=b.coefficient("kxx"), kyy=b.coefficient("kyy"), cxx=cxx)
                for b in base.bearing_elements]
    return rj.Rotor(base.shaft_elements, base.disk_elements, bearings, tuple(seals))


class CubicSeal(rj.AbstractNonlinearElement):
    """Stand-in nonlinear seal: ``F = -(k1 + k3 |q|^2) q - c q' - m q''`` on (x, y).

    A declared nonlinear element (a `Rotor` rejects any other object) with the
    seal's own fault measure and name.
    """

    k1: jax.Array
    k3: jax.Array
    c: jax.Array
    m: jax.Array
    clearance: jax.Array
    n: int = eqx.field(static=True)

    @property
    def length_scale(self):
        return self.clearance

    @property
    def fault_name(self):
        return "seal rub"

    def eccentricity(self, q2):
        return jnp.sqrt(jnp.sum(q2**2)) / self.clearance

    def matrices(self, speed):
        del speed
        return self.k1 * jnp.eye(2), self.c * jnp.eye(2), self.m * jnp.eye(2)

    def force(self, q2, q2dot, q2ddot, speed):
        del speed
        return -(self.k1 + self.k3 * jnp.sum(q2**2)) * q2 - self.c * q2dot - self.m * q2ddot

    def force_jacobians(self, q2, q2dot, q2ddot, speed):
        del q2dot, q2ddot, speed
        dq = -(self.k1 + self.k3 * jnp.sum(q2**2)) * jnp.eye(2) - 2 * self.k3 * jnp.outer(q2, q2)
        return dq, -self.c * jnp.eye(2), -self.m * jnp.eye(2)


def _cubic(node):
    f = lambda v: jnp.asarray(v, dtype=float)  # noqa: E731
    return CubicSeal(k1=f(1e5), k3=f(1e5 / (1e-4) ** 2), c=f(200.0), m=f(0.2), clearance=f(3e-4),
                     n=node)


def _frequency_domain(rotor, speed, unbalance, t):
    """Steady state ``Re(Q e^{i w t})`` (len(t), ndof) of the linear rotor, seals linearised."""
    s = rj.assemble(rotor, speed, include_seals=True)
    A = s.stiffness(0.0) - speed**2 * s.M + 1j * speed * s.damping()
    F = unbalance_amplitude(unbalance, rotor.ndof, speed)
    Q = np.linalg.solve(np.asarray(A), np.asarray(F))
    return np.real(Q[None, :] * np.exp(1j * speed * np.asarray(t))[:, None])


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(np.asarray(b))))


# ---- fixtures ----------------------------------------------------------------

@pytest.fixture(scope="module")
def seal_rotor():
    return _rotor([_seal()])


@pytest.fixture(scope="module")
def nonlinear_run(seal_rotor):
    """0.2 s from rest at 150 rad/s, seal eccentricity up to ~0.36: PDIM and monolithic."""
    args = (seal_rotor, SPEED, 0.2, 1e-4, [Unbalance(SEAL_NODE, 2e-3)])
    pdim = time_response(*args, save_every=20, solver=rj.PDIM(**NEWTON))
    mono = time_response(*args, save_every=20, solver=MonolithicNewmark(**NEWTON))
    return pdim, mono


# ---- PDIM vs the monolithic reference -------------------------------------

def test_pdim_matches_monolithic(nonlinear_run):
    pdim, mono = nonlinear_run
    e = np.hypot(pdim.q[:, 8], pdim.q[:, 9]) / 2e-4
    assert 0.3 < e.max() < 0.5  # the seal force is well into its nonlinear range
    assert bool(pdim.success) and bool(mono.success)
    assert_below(_rel(pdim.q, mono.q), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)
    assert_below(_rel(pdim.qdot, mono.qdot), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)


def test_pdim_matches_monolithic_two_seals():
    """Two seals (Muszynska at node 2, cubic stand-in at node 4): n2 = 4 coupled unknowns."""
    rotor = _rotor([_seal(), _cubic(4)])
    args = (rotor, SPEED, 0.05, 1e-4, [Unbalance(2, 2e-3), Unbalance(4, 1e-3, np.pi / 3)])
    pdim = time_response(*args, save_every=50, solver=rj.PDIM(**NEWTON))
    mono = time_response(*args, save_every=50, solver=MonolithicNewmark(**NEWTON))
    assert np.hypot(*pdim.q[:, translation_dofs(4)].T).max() / 1e-4 > 0.3  # cubic term ~10 %
    assert_below(_rel(pdim.q, mono.q), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)


def test_pdim_matches_monolithic_turbopump():
    """The paper's 44-DOF turbopump with its Black-Childs impeller seal, 4 revolutions at
    2000 rad/s, ~150x the paper's unbalance (0.01 mm of the calibrated impeller's mass)
    so that the seal eccentricity reaches ~0.5."""
    rotor = rj.examples.turbopump(seal=True)
    node, dt = rotor.seal_elements[0].n, 2 * np.pi / 2000.0 / 256
    args = (rotor, 2000.0, 1024 * dt, dt, [Unbalance(node, 1.0e-3)])
    pdim = time_response(*args, save_every=32, solver=rj.PDIM(**NEWTON))
    mono = time_response(*args, save_every=32, solver=MonolithicNewmark(**NEWTON))
    e = np.hypot(*pdim.q[:, translation_dofs(node)].T) / rotor.seal_elements[0].clearance
    assert 0.4 < e.max() < 0.9
    assert bool(pdim.success) and bool(mono.success)
    assert_below(_rel(pdim.q, mono.q), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)


def test_linear_pdim_matches_dense_solve():
    """No seal: PDIM reduces to a linear Newmark step; the monolithic one is a dense solve."""
    rotor = _rotor(cxx=500.0)
    args = (rotor, SPEED, 0.05, 1e-4, [Unbalance(2, 2e-3)])
    pdim = time_response(*args, save_every=50)
    mono = time_response(*args, save_every=50, solver=MonolithicNewmark())
    assert pdim.max_newton_iterations == 0
    assert_below(_rel(pdim.q, mono.q), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)


# ---- accuracy ----------------------------------------------------------------

def test_second_order_convergence(seal_rotor, nonlinear_run):
    """Error vs a fine reference over 2 ms from a nonlinear state (e ~ 0.36).

    The steps resolve the rotor's highest mode (52 000 rad/s: w dt <= 0.1), so
    the error is in its asymptotic O(dt^2) range.
    """
    pdim, _ = nonlinear_run
    x0, T, ub = (pdim.q[-1], pdim.qdot[-1]), 0.002, [Unbalance(SEAL_NODE, 2e-3)]

    def run(n):
        return time_response(seal_rotor, SPEED, T, T / n, ub, x0, save_every=n // 4, solver=rj.PDIM(**NEWTON)).q[1:]

    ref = run(64000)
    steps = np.array([2000, 4000, 8000])
    errors = [_rel(run(n), ref) for n in steps]
    slope = np.polyfit(np.log(T / steps), np.log(errors), 1)[0]
    assert_below(abs(slope - ORDER), ORDER_MARGIN, (slope, errors), or_equal=True)


@pytest.mark.parametrize("speed", [0.0, 300.0])
def test_energy_conserved_undamped_linear(speed):
    """Undamped rotor, no seal, no force: 1/2 q'M q' + 1/2 q K q is conserved over 1e4 steps.

    At 300 rad/s the gyroscopic forces act but do no work.
    """
    rotor = _rotor()
    rng = np.random.default_rng(0)
    x0 = (1e-4 * rng.standard_normal(rotor.ndof), 1e-2 * rng.standard_normal(rotor.ndof))
    resp = time_response(rotor, speed, 1.0, 1e-4, (), x0, save_every=100)
    s = rj.assemble(rotor, speed, include_seals=False)
    M, K = np.asarray(s.M), np.asarray(s.stiffness(0.0))
    q, qd = np.asarray(resp.q), np.asarray(resp.qdot)
    energy = 0.5 * np.einsum("ti,ij,tj->t", qd, M, qd) + 0.5 * np.einsum("ti,ij,tj->t", q, K, q)
    assert_below(np.max(np.abs(energy / energy[0] - 1)), ENERGY_RTOL, or_equal=True)


def _steady_state_error(rotor, magnitude, **newton):
    """Max relative error over the last two revolutions of a 3 s run.

    The run starts on the frequency-domain orbit: the rotor's high bending
    modes (~2e4 rad/s) get almost no damping from the bearings (decay rate
    0.1 1/s), so a start from rest would leave their transient (3e-4 of the
    response) forever. Any error of the integrator's steady state still shows:
    the damped low modes (decay rate >= 5.5 1/s) carry the response to it
    within the 3 s.
    """
    ub = [Unbalance(SEAL_NODE, magnitude)]
    T, dt = 3.0, 5e-5  # w dt = 7.5e-3
    Q = _frequency_domain(rotor, SPEED, ub, np.array([0.0, np.pi / (2 * SPEED)]))
    x0 = (Q[0], SPEED * Q[1])  # Re Q and Re(i w Q) = w Re(Q e^{i pi/2})
    resp = time_response(rotor, SPEED, T, dt, ub, x0, save_every=20, **newton)
    last = resp.t >= T - 4 * np.pi / SPEED
    return _rel(resp.q[last], _frequency_domain(rotor, SPEED, ub, resp.t[last]))


def test_linear_steady_state_matches_frequency_domain():
    assert_below(_steady_state_error(_rotor(cxx=3000.0), 2e-4), FREQUENCY_DOMAIN_RTOL, or_equal=True)


def test_tiny_unbalance_seal_matches_linearised_seal():
    """Eccentricity ~1e-5: the nonlinear seal acts as its linearisation (`matrices`)."""
    rotor = _rotor([_seal()], cxx=3000.0)
    assert_below(_steady_state_error(rotor, 1e-7, solver=rj.PDIM(**NEWTON)), FREQUENCY_DOMAIN_RTOL, or_equal=True)


# ---- faults ----------------------------------------------------------------

@pytest.fixture(scope="module")
def rub_args():
    # A soft seal (n_exp = 0.5) and a 0.05 kg m unbalance: the orbit exceeds the clearance.
    return (_rotor([_seal(n_exp=0.5)]), SPEED, 0.05, 1e-4, [Unbalance(SEAL_NODE, 5e-2)])


def test_rub_reported_and_state_frozen(rub_args):
    resp = time_response(*rub_args, save_every=10, throw=False, solver=rj.PDIM(**NEWTON))
    assert resp.result == RESULTS.seal_rub and not bool(resp.success)
    assert int(resp.fault_node) == SEAL_NODE and float(resp.fault_eccentricity) >= 1
    assert 0 < float(resp.fault_time) < 0.05
    assert np.all(np.isfinite(resp.q)) and np.all(np.isfinite(resp.qdot))
    after = np.asarray(resp.t) > float(resp.fault_time)
    assert np.all(resp.q[after] == resp.q[after][0])  # frozen at the last good step
    e_saved = np.hypot(resp.q[:, 8], resp.q[:, 9]) / 2e-4
    assert e_saved.max() < 1  # the saved (good) states never rub
    msg = resp.message()
    assert "seal rub" in msg and "node 2" in msg and f"step {int(resp.fault_step)}" in msg


def test_throw_raises_with_message(rub_args):
    with pytest.raises(RuntimeError, match=r"seal rub: the seal at node 2 .* at t = "):
        time_response(*rub_args, save_every=10, solver=rj.PDIM(**NEWTON))


def test_newton_failure_reported(seal_rotor):
    resp = time_response(seal_rotor, SPEED, 0.01, 1e-4, [Unbalance(SEAL_NODE, 2e-3)],
                         solver=rj.PDIM(rtol=1e-15, atol=0.0, max_iter=1), throw=False)
    assert resp.result == RESULTS.newton_failed
    assert int(resp.fault_step) == 0 and float(resp.fault_time) == pytest.approx(1e-4)
    assert np.isfinite(float(resp.fault_residual)) and float(resp.fault_residual) > 0
    assert np.all(resp.q == 0)  # frozen at the initial state
    assert "Newton failure" in resp.message() and "step 0" in resp.message()


def test_seal_newton_tolerances_default_to_the_policy(seal_rotor):
    """Seals no longer need explicit Newton tolerances: the defaults scale with the clearance."""
    assert seal_newton_tolerances(seal_rotor) == (NEWTON_RTOL, NEWTON_ATOL_PER_CLEARANCE * 2e-4,
                                                  NEWTON_MAX_ITER)
    assert seal_newton_tolerances(_rotor()) == (0.0, 0.0, 1)  # no seals: linear steps
    with pytest.raises(ValueError, match="PDIM.rtol"):
        time_response(seal_rotor, SPEED, 0.01, 1e-4, solver=rj.PDIM(rtol=-1.0))


# ---- transformations -------------------------------------------------------

def test_vmap_over_speeds_and_initial_states(seal_rotor):
    ub, T, dt = [Unbalance(SEAL_NODE, 2e-3)], 0.02, 1e-4
    speeds = jnp.array([120.0, SPEED])
    batched = jax.vmap(lambda w: time_response(seal_rotor, w, T, dt, ub, save_every=50, throw=False,
                                               solver=rj.PDIM(**NEWTON)))(speeds)
    for i, w in enumerate([120.0, SPEED]):
        single = time_response(seal_rotor, w, T, dt, ub, save_every=50, solver=rj.PDIM(**NEWTON))
        assert _rel(batched.q[i], single.q) <= PDIM_VS_MONOLITHIC_RTOL
    # Per-element status: the second initial state starts outside the clearance.
    q0 = jnp.zeros((2, seal_rotor.ndof)).at[1, 8].set(3e-4)
    out = jax.vmap(lambda q: time_response(seal_rotor, SPEED, T, dt, ub, (q, jnp.zeros_like(q)),
                                           save_every=50, throw=False, solver=rj.PDIM(**NEWTON)))(q0)
    assert out.success.tolist() == [True, False]
    assert np.asarray(out.result == RESULTS.seal_rub).tolist() == [False, True]
    assert out.fault_step.tolist() == [-1, -1] and "initial state" in out.message()[1]
    with pytest.raises(RuntimeError, match="seal eccentricity >= 1"):  # throw=True under vmap
        jax.vmap(lambda q: time_response(seal_rotor, SPEED, T, dt, ub, (q, jnp.zeros_like(q)),
                                         save_every=50, solver=rj.PDIM(**NEWTON)))(q0)


def test_step_map_jacobian_matches_finite_differences(seal_rotor):
    """`jax.jacfwd` of the PDIM step (shooting's building block) vs central differences."""
    n = seal_rotor.ndof

    @eqx.filter_jit
    def setup(rotor):
        system = integration_system(rotor, SPEED, 1e-4, [Unbalance(SEAL_NODE, 2e-3)], solver=rj.PDIM(**NEWTON))
        q0 = jnp.zeros(n).at[8].set(6e-5).at[9].set(-3e-5)
        state = initial_state(system.model, q0, jnp.zeros(n).at[8].set(1e-2), 0.0)
        return system, integrate_period(system, state, 0.0, 50)[0]

    system, state = setup(seal_rotor)

    def step(y, system=system):
        return jnp.concatenate(pdim_step(system, NewmarkState(*jnp.split(y, 3)), 0.005))

    y = jnp.concatenate(state)
    scale = jnp.repeat(jnp.array([jnp.abs(s).max() for s in state]), n)
    v = scale * jax.random.normal(jax.random.PRNGKey(1), y.shape)
    Jv = jax.jit(lambda y: jax.jacfwd(step)(y) @ v)(y)
    fd = jax.jit(lambda y: (step(y + FD_STEP * v) - step(y - FD_STEP * v)) / (2 * FD_STEP))(y)
    assert_below(_rel(Jv, fd), FD_RTOL, or_equal=True)


def test_gradient_through_time_response_matches_finite_differences(seal_rotor):
    """Reverse mode through the whole run (scan, checkpoint, implicit Newton) w.r.t. the seal K0."""
    ub = [Unbalance(SEAL_NODE, 2e-3)]

    def objective(K0):
        rotor = eqx.tree_at(lambda r: r.seal_elements[0].K0, seal_rotor, K0)
        resp = time_response(rotor, SPEED, 0.02, 1e-4, ub, save_every=50, throw=False, solver=rj.PDIM(**NEWTON))
        return jnp.sum((resp.q[:, 8:10] / 1e-4) ** 2)

    K0, h = 2e5, 2e5 * FD_STEP
    grad = jax.jit(jax.grad(objective))(K0)
    fd = (objective(K0 + h) - objective(K0 - h)) / (2 * h)
    assert_below(abs(grad - fd), FD_RTOL * abs(fd), or_equal=True)


# ---- post-processing -------------------------------------------------------

def _synthetic(t, q, qdot):
    z = jnp.asarray(0)
    return TimeResponseResults(t=jnp.asarray(t), q=jnp.asarray(q), qdot=jnp.asarray(qdot),
                        speed=jnp.asarray(SPEED), result=RESULTS.successful, fault_step=z - 1,
                        fault_time=jnp.asarray(0.0), fault_node=z - 1,
                        fault_residual=jnp.asarray(0.0), fault_eccentricity=jnp.asarray(0.0),
                        newton_iterations=z, max_newton_iterations=z, dt=jnp.asarray(t[1] - t[0]),
                        t_final=jnp.asarray(t[-1]), newton_max_iter=1)


def _whirl(t, ndof=8, node=1):
    """Forward synchronous circle (radius 2) + backward subsynchronous (0.4 at 0.4 w)."""
    w, ws = SPEED, 0.4 * SPEED
    q, qd = np.zeros((len(t), ndof)), np.zeros((len(t), ndof))
    x = 2 * np.cos(w * t) + 0.4 * np.cos(ws * t)
    y = 2 * np.sin(w * t) - 0.4 * np.sin(ws * t)
    q[:, 4 * node], q[:, 4 * node + 1] = x, y
    qd[:, 4 * node] = -2 * w * np.sin(w * t) - 0.4 * ws * np.sin(ws * t)
    qd[:, 4 * node + 1] = 2 * w * np.cos(w * t) - 0.4 * ws * np.cos(ws * t)
    return q, qd


def test_orbit_spectrum_and_peaks():
    n_rev, per_rev = 20, 64  # 20 revolutions: both lines fall on bins (0.4 * 20 = 8)
    t = np.arange(n_rev * per_rev) * (2 * np.pi / SPEED) / per_rev
    resp = _synthetic(t, *_whirl(t))
    x, y = orbit(resp, 1)
    assert _rel(np.hypot(x, y).max(), 2.4) <= SPECTRUM_RTOL
    omega, amp = amplitude_spectrum(resp, 1, "x")
    p = peaks(omega, amp, SPEED, band=2 * SPEED / n_rev)
    assert p.sync_frequency == pytest.approx(SPEED)
    assert p.sub_frequency == pytest.approx(0.4 * SPEED)
    assert abs(p.sync_amplitude - 2) <= 2 * SPECTRUM_RTOL
    assert abs(p.sub_amplitude - 0.4) <= 0.4 * SPECTRUM_RTOL
    with pytest.raises(ValueError, match="direction"):
        amplitude_spectrum(resp, 1, "z")


def test_poincare_section_of_synchronous_orbit():
    """Sampled once per revolution a synchronous circle is one point, between saved samples."""
    t = np.arange(0.0, 10 * 2 * np.pi / SPEED, 2e-4)  # 2e-4 s does not divide the period
    w, q, qd = SPEED, np.zeros((len(t), 8)), np.zeros((len(t), 8))
    q[:, 4], q[:, 5] = 2 * np.cos(w * t), 2 * np.sin(w * t)
    qd[:, 4], qd[:, 5] = -2 * w * np.sin(w * t), 2 * w * np.cos(w * t)
    tk, xk, yk = poincare(_synthetic(t, q, qd), 1, SPEED, t_start=1e-3)
    assert len(tk) == 10 and np.allclose(np.diff(tk), 2 * np.pi / w, rtol=0, atol=1e-12)
    assert np.max(np.abs(xk - 2 * np.cos(w * 1e-3))) <= 2 * POINCARE_RTOL
    assert np.max(np.abs(yk - 2 * np.sin(w * 1e-3))) <= 2 * POINCARE_RTOL
