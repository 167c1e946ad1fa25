"""JournalBearing: the short-bearing (Ocvirk) pi-film journal bearing, its equilibrium and coefficients.

Sources (independent of the element's code path):
- Static film force, ``q' = 0``, eccentricity ratio ``e``, ``k = mu speed R L^3 / c^2``:
  ``F_r = -k e^2 / (1 - e^2)^2`` (towards the centre), ``F_t = (k / 4) pi e / (1 - e^2)^(3/2)``
  (in the spin direction); Childs, *Turbomachinery Rotordynamics* (1993) ch. 3; Friswell et al.,
  *Dynamics of Rotating Machines* (2010) §5.5. (Re-derived from the integrals over the pi-film
  ``int_0^pi sin cos / (1 - e cos)^3 = 2e / (1 - e^2)^2`` and ``int_0^pi sin^2 / (1 - e cos)^3 =
  pi / (2 (1 - e^2)^(3/2))``. Note: the task brief wrote ``F_r`` with ``1/(2 c^2)``; that is a
  factor 2 low: it contradicts its own ``tan phi = pi sqrt(1 - e^2) / (4 e)`` and ROSS's Ocvirk
  quartic, both of which the ``1/c^2`` form satisfies.)
- Circular centred orbit at whirl rate ``w``: the squeeze-film closed form with rate ``w - speed/2``
  (Childs 1993 ch. 3): ``F_r = -2 k e^2 |w - speed/2| / (1 - e^2)^2``,
  ``F_t = -k pi e (w - speed/2) / (2 (1 - e^2)^(3/2))``.
- General motion: `scipy.integrate.quad` of the short-bearing Reynolds pressure
  ``P = -mu L^3 ((speed/2) dh/dtheta + dh/dt) / h^3`` where it is positive (the sign changes found
  on a grid and refined by `scipy.optimize.brentq`).
- Equilibrium: ``e`` from the real root in (0, 1) of ROSS's quartic in ``e^2`` (numpy's polynomial
  roots) for the Ocvirk number ``S_s = mu speed D L^3 / (8 c^2 W)``; ``tan phi = pi sqrt(1 -
  e^2) / (4 e)``; Sommerfeld ``S = S_s (D / L)^2 / pi``.
- The 8 coefficients: Friswell et al. (2010) §5.5, p. 177 (the dimensionless a_uu ... b_vv, u
  horizontal, v vertical, the load along -v), transcribed here; and ROSS 2.3's
  ``ross.CylindricalBearing`` run on the same geometry, load and speed (same axes: its ``weight``
  acts along -y, spin x -> y; checked: the coefficients agree entry by entry with no change of
  frame). ROSS's ``attitude_angle`` is not compared: it evaluates ``arctan(pi sqrt(1 - e^2) / 4 *
  e)`` (operator precedence), not ``/(4 e)``.
- Rigid symmetric rotor in two identical bearings: the cylindrical whirl is ``m q'' + C q' + K q =
  0`` per bearing (``m`` the mass per bearing); its threshold is where the largest real part of
  the 4x4 first-order system's eigenvalues (numpy) crosses zero (`scipy.optimize.brentq`), with
  the closed-form coefficients at the closed-form eccentricity: an independent path. The test
  rotor makes that exact: a massless-in-practice shaft (rho = 1e-3 kg/m^3, its mass m_s/2 per node
  added to the reference) between two disks at the bearing nodes, so a rigid translation strains
  nothing; Ip = 2 Id so the conical mode is gyroscopically stiffer than the cylindrical one.
- ROSS 2.3's ``PlainJournal`` (its finite-volume film, ``tests/data/plain_journal_ross.json``,
  written by ``tests/data/make_plain_journal_ross.py``): its film force (ROSS's ``_forces``) at its
  equilibria and at general positions and motions, and its central differences there, for the
  isothermal bearing that ``from_ross(journal_bearings="geometric")`` converts to the
  half-Sommerfeld `FiniteFilm` on ROSS's grid.
- PDIM is an exact rearrangement of the monolithic Newmark-Newton step (REFERENCE.md §5.2).
- Newmark's average acceleration (the trapezoidal rule) maps the imaginary axis onto the unit
  circle, so a Floquet multiplier of the equilibrium crosses |mu| = 1 exactly where the linear
  eigenvalue crosses Re = 0 (REFERENCE.md §5.3).

Run: ``PYTHONPATH=. .venv/bin/python -m pytest tests/test_journal_bearing.py``.
"""

import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import rotorjax as rj  # enables float64
from bad_input import raises_naming
from rotorjax._infra.results import RESULTS
from rotorjax._integrate.monolithic import MonolithicNewmark
from rotorjax._model.dofs import translation_dofs
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# Closed-form film forces, equilibrium e and phi: the 256-node quadrature is at round-off up to
# e = 0.99 (error ~ exp(-256 acosh(1/e)) < 1e-15); the brief's bound (measured: force 2.1e-14,
# e 3.6e-16, phi 1.2e-15).
CLOSED_FORM_RTOL = 1e-10
# scipy.quad (epsrel 1e-13) of the Reynolds pressure vs the quadrature, relative to |F|
# (measured 3.7e-15; quad's own target is 1e-13).
QUAD_RTOL = 1e-11
# The 8 coefficients vs Friswell's closed forms: autodiff of a round-off-exact force at an
# equilibrium exact to Newton's 1e-13 c; the brief's bound (measured 4.5e-15).
COEFF_RTOL = 1e-8
# vs ROSS: the same closed forms through ROSS's quartic root; the brief's bound (measured 2.4e-15).
ROSS_RTOL = 1e-6
# Central differences of the force with relative steps 1e-5 (q) and 1e-5 (q'): truncation
# ~1e-10, round-off ~1e-11; the brief's bound (measured 1.3e-9).
FD_RTOL = 1e-6
# jax.jacrev through the implicit equilibrium, and jax.grad of the rigid rotor's threshold, vs
# central differences (relative step 1e-5: truncation ~1e-10; measured 4e-10 and 2.5e-9).
GRAD_RTOL = 1e-5
# Rigid-rotor threshold speed and whirl ratio vs the numpy/brentq reference; the brief's bound
# (both bisect to ~1e-14; what is left is the shaft's second-order mass coupling, ~1e-14;
# measured: speed 2.4e-15, whirl ratio 4.5e-9, the latter read at the bracket's unstable end).
THRESHOLD_RTOL = 1e-6
# At light load (e ~ 0.075 at threshold) the whirl ratio is 1/2 + O(e): 0.5017 here.
HALF_WHIRL_ATOL = 0.005
# PDIM vs monolithic: the same equations to Newton rtol 1e-12 (measured 6.4e-15 in q, 9.7e-14
# in q').
PDIM_VS_MONOLITHIC_RTOL = 1e-9
# ROSS's PlainJournal film (48 x 10 cell-centred finite volumes) vs the converted half-Sommerfeld
# FiniteFilm on ROSS's grid (48 nodes around, 5 intervals on the half length): two second-order
# discretisations of the same film, relative to |F| (measured 0.35 %, at e = 0.3-0.8 and moving
# journals; the Swift-Stieber film is up to 12.7 % off). Their coefficients, ROSS's central
# differences (steps 1e-4 c) against autodiff at ROSS's equilibria, relative to the largest of K
# or C: measured 2.9 % and 3.2 %, the two grids' derivatives of the clipped pressure.
PLAIN_FILM_RTOL = 5e-3
PLAIN_COEFF_RTOL = 5e-2
# ROSS's table against its own central differences: its step dE = 1e-3 c (measured 0.4 %).
ROSS_TABLE_RTOL = 1e-2

# ROSS's CylindricalBearing doctest bearing: D = 100 mm, L = 30 mm, c = 0.1 mm, 0.1 Pa s, 525 N.
GEOM = dict(D=0.1, L=0.03, c=1e-4, mu=0.1)
W = 525.0
RPM = np.pi / 30


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _bearing(load=W, **kw):
    return rj.JournalBearing(0, **{**GEOM, **kw}, load=load)


def _ocvirk(speed, w=W, D=GEOM["D"], L=GEOM["L"], c=GEOM["c"], mu=GEOM["mu"]):
    return mu * abs(speed) * D * L**3 / (8 * c**2 * w)


def _eccentricity(Ss):
    """The real root in (0, 1) of ROSS's quartic in e^2 (numpy), as e, polished by brentq on the
    unsquared relation ``S_s e sqrt(pi^2 (1 - e^2) + 16 e^2) = (1 - e^2)^2``: near e = 1 the
    quartic's root is ill-conditioned (1.1e-12 off at e = 0.968), the relation's is not."""
    roots = np.polynomial.Polynomial([1, -(4 + np.pi**2 * Ss**2), 6 - Ss**2 * (16 - np.pi**2), -4, 1]).roots()
    (x,) = [r.real for r in roots if abs(r.imag) < 1e-12 and 0 < r.real < 1]
    e = np.sqrt(x)

    def g(e):
        return Ss * e * np.sqrt(np.pi**2 * (1 - e**2) + 16 * e**2) - (1 - e**2) ** 2

    return brentq(g, e * (1 - 1e-9), min(e * (1 + 1e-9), 1.0), xtol=1e-17, rtol=8.9e-16)


def _friswell(e, w, c, speed):
    """Friswell et al. (2010) §5.5 short-bearing K (N/m), C (N s/m): u = x, v = y, load along -y."""
    p, s = np.pi, np.sqrt(1 - e**2)
    h0 = 1 / (p**2 * (1 - e**2) + 16 * e**2) ** 1.5
    # fmt: off
    a = h0 * np.array([
        [4 * (p**2 * (2 - e**2) + 16 * e**2), p * (p**2 * (1 - e**2) ** 2 - 16 * e**4) / (e * s)],
        [-p * (p**2 * (1 - e**2) * (1 + 2 * e**2) + 32 * e**2 * (1 + e**2)) / (e * s),
         4 * (p**2 * (1 + 2 * e**2) + 32 * e**2 * (1 + e**2) / (1 - e**2))]])
    b = h0 * np.array([
        [2 * p * s * (p**2 * (1 + 2 * e**2) - 16 * e**2) / e, -8 * (p**2 * (1 + 2 * e**2) - 16 * e**2)],
        [-8 * (p**2 * (1 + 2 * e**2) - 16 * e**2), 2 * p * (p**2 * (1 - e**2) ** 2 + 48 * e**2) / (e * s)]])
    # fmt: on
    return w / c * a, w / (c * abs(speed)) * b


# ---- the film force -----------------------------------------------------------

@pytest.fixture(scope="module")
def film():
    """The film force, jitted and vmapped over states: one compiled program for every check."""
    el = _bearing()
    return jax.jit(jax.vmap(el.film_force))


def _polar(psi):
    return np.array([np.cos(psi), np.sin(psi)]), np.array([-np.sin(psi), np.cos(psi)])


def test_static_and_orbit_forces_closed_form(film):
    R, L, c, mu = GEOM["D"] / 2, GEOM["L"], GEOM["c"], GEOM["mu"]
    rng = np.random.default_rng(3)
    cases = []  # (e, psi, speed, whirl rate)
    for e in (0.1, 0.3, 0.6, 0.9, 0.99):
        for speed in (1500 * RPM, -4000 * RPM):
            cases += [(e, rng.uniform(0, 2 * np.pi), speed, 0.0)]
    for e in (0.5, 0.8):
        for ratio in (0.2, 0.8):  # whirl slower and faster than half the spin
            cases += [(e, rng.uniform(0, 2 * np.pi), 1500 * RPM, ratio * 1500 * RPM)]
    q = np.array([e * c * _polar(p)[0] for e, p, _, _ in cases])
    v = np.array([e * c * w * _polar(p)[1] for e, p, _, w in cases])
    speeds = np.array([s for _, _, s, _ in cases])
    F = np.asarray(film(jnp.asarray(q), jnp.asarray(v), jnp.asarray(speeds)))
    worst = 0.0
    for (e, psi, speed, w), f in zip(cases, F):
        er, et = _polar(psi)
        k = mu * abs(speed) * R * L**3 / c**2
        rate = w - 0.5 * speed  # the effective whirl rate of the squeeze film
        Fr = -2 * k * e**2 * abs(rate) / abs(speed) / (1 - e**2) ** 2
        Ft = -k * np.pi * e * rate / abs(speed) / (2 * (1 - e**2) ** 1.5)
        if w == 0:  # the static closed forms of Childs / Friswell, as written there
            assert Fr == pytest.approx(-k * e**2 / (1 - e**2) ** 2, rel=1e-14)
            assert Ft == pytest.approx(np.sign(speed) * k / 4 * np.pi * e / (1 - e**2) ** 1.5, rel=1e-14)
        err = max(abs(f @ er - Fr), abs(f @ et - Ft)) / np.hypot(Fr, Ft)
        worst = max(worst, err)
    assert_below(worst, CLOSED_FORM_RTOL, worst, or_equal=True)
    # A journal whirling at exactly half the spin on a centred orbit feels no force (v_eff = 0).
    speed = 1500 * RPM
    er, et = _polar(0.4)
    F0 = film(jnp.asarray([0.7 * c * er]), jnp.asarray([0.7 * c * 0.5 * speed * et]), jnp.asarray([speed]))
    assert_below(np.abs(np.asarray(F0)), 1e-12 * mu * speed * R * L**3 / c**2, or_equal=True)


def _quad_force(q, v, speed, geo=GEOM):
    """scipy.quad of the positive part of the axially integrated Reynolds pressure."""
    R, L, c, mu = geo["D"] / 2, geo["L"], geo["c"], geo["mu"]

    def P(t):
        h = c - q[0] * np.cos(t) - q[1] * np.sin(t)
        dh_dtheta = q[0] * np.sin(t) - q[1] * np.cos(t)
        dh_dt = -(v[0] * np.cos(t) + v[1] * np.sin(t))
        return -mu * L**3 * (0.5 * speed * dh_dtheta + dh_dt) / h**3

    grid = np.linspace(0, 2 * np.pi, 2001)
    vals = P(grid)
    ends = [0.0] + [brentq(P, a, b, xtol=1e-15) for a, b, pa, pb in
                    zip(grid[:-1], grid[1:], vals[:-1], vals[1:]) if pa * pb < 0] + [2 * np.pi]
    kw = dict(epsabs=0, epsrel=1e-13, limit=500)
    F = np.zeros(2)
    for a, b in zip(ends[:-1], ends[1:]):
        if P(0.5 * (a + b)) > 0:
            F -= R * np.array([quad(lambda t: P(t) * np.cos(t), a, b, **kw)[0],
                               quad(lambda t: P(t) * np.sin(t), a, b, **kw)[0]])
    return F


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_general_motion_matches_reynolds_quadrature(film):
    rng = np.random.default_rng(11)
    c, speed = GEOM["c"], 1500 * RPM
    cases = []
    for e in (0.3, 0.7, 0.9):
        for _ in range(3):
            ang = rng.uniform(0, 2 * np.pi)
            cases.append((e * c * np.array([np.cos(ang), np.sin(ang)]), rng.normal(size=2) * c * speed))
    q, v = (np.array(x) for x in zip(*cases))
    F = np.asarray(film(jnp.asarray(q), jnp.asarray(v), jnp.full(len(cases), speed)))
    worst = max(_rel(f, _quad_force(qi, vi, speed)) for f, qi, vi in zip(F, q, v))
    assert_below(worst, QUAD_RTOL, worst, or_equal=True)


# ---- equilibrium ----------------------------------------------------------------

# (load vector, speed rad/s): light, moderate and heavy loads, a load off the vertical, a reversed
# spin. The first two are ROSS's doctest bearing at 4000 and 1500 rpm (test_coefficients_match_ross).
EQUILIBRIUM_CASES = [((0.0, -W), 4000 * RPM), ((0.0, -W), 1500 * RPM), ((0.0, -8 * W), 1500 * RPM),
                     ((0.0, -200 * W), 300 * RPM), ((300.0, -200.0), 2500 * RPM), ((0.0, -W), -1500 * RPM)]
AT_REST = ((0.0, -W), 0.0)  # no equilibrium: a loaded journal at rest has no film to carry it


@pytest.fixture(scope="module")
def equilibria():
    """``(equilibrium, K, C)`` per case of EQUILIBRIUM_CASES + [AT_REST], one compiled program
    (`linearise`, which never raises, vmapped over loads and speeds)."""
    cases = EQUILIBRIUM_CASES + [AT_REST]
    loads = jnp.array([c[0] for c in cases])
    speeds = jnp.array([c[1] for c in cases])
    one = lambda load, speed: rj.JournalBearing(0, **GEOM, load=load).linearise(speed)  # noqa: E731
    return jax.jit(jax.vmap(one))(loads, speeds)


def test_equilibrium_closed_form(equilibria):
    eq, _, _ = equilibria
    assert np.all(np.asarray(eq.success)[:-1])
    for i, (load, speed) in enumerate(EQUILIBRIUM_CASES):
        w = np.hypot(*load)
        Ss = _ocvirk(speed, w)
        e = _eccentricity(Ss)
        phi = np.arctan(np.pi * np.sqrt(1 - e**2) / (4 * e))
        assert_below(abs(float(eq.eccentricity[i]) - e), CLOSED_FORM_RTOL * e, or_equal=True)
        assert_below(abs(float(eq.attitude_angle[i]) - phi), CLOSED_FORM_RTOL * phi, or_equal=True)
        assert float(eq.min_film_thickness[i]) == pytest.approx(GEOM["c"] * (1 - e), rel=CLOSED_FORM_RTOL)
        assert float(eq.modified_sommerfeld[i]) == pytest.approx(Ss, rel=1e-14)
        assert float(eq.sommerfeld[i]) == pytest.approx(Ss * (GEOM["D"] / GEOM["L"]) ** 2 / np.pi, rel=1e-14)
        # The position: displaced towards the load, turned by phi in the spin direction.
        u = np.asarray(load) / w
        ang = np.sign(speed) * phi
        rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
        np.testing.assert_allclose(eq.position[i], e * GEOM["c"] * rot @ u, rtol=0,
                                   atol=CLOSED_FORM_RTOL * GEOM["c"])
    # The cases span the load range: light to heavy.
    assert float(eq.eccentricity[0]) < 0.2 and float(eq.eccentricity[3]) > 0.95


def test_coefficients_closed_form(equilibria):
    eq, K, C = equilibria
    worst = 0.0
    for i, (load, speed) in enumerate(EQUILIBRIUM_CASES):
        w = np.hypot(*load)
        Kr, Cr = _friswell(_eccentricity(_ocvirk(speed, w)), w, GEOM["c"], speed)
        # Friswell's frame has the load along -y: turn it onto this load (beta from -y) ...
        beta = np.arctan2(load[0], -load[1])
        T = np.array([[np.cos(beta), -np.sin(beta)], [np.sin(beta), np.cos(beta)]])
        if speed < 0:  # ... and mirror it across the load line for a reversed spin
            T = T @ np.diag([-1.0, 1.0])
        Kr, Cr = T @ Kr @ T.T, T @ Cr @ T.T
        worst = max(worst, _rel(K[i], Kr), _rel(C[i], Cr))
    assert_below(worst, COEFF_RTOL, worst, or_equal=True)


def test_coefficients_match_ross(equilibria):
    ross = pytest.importorskip("ross")
    eq, K, C = equilibria
    speeds = [EQUILIBRIUM_CASES[i][1] for i in (0, 1)]  # ROSS's bearing, 4000 and 1500 rpm
    ref = ross.CylindricalBearing(0, speed=speeds, weight=W, bearing_length=GEOM["L"],
                                  journal_diameter=GEOM["D"], radial_clearance=GEOM["c"],
                                  oil_viscosity=GEOM["mu"])
    worst = 0.0
    for i, speed in enumerate(speeds):
        worst = max(worst, _rel(K[i], ref.K(speed)[:2, :2]), _rel(C[i], ref.C(speed)[:2, :2]),
                    _rel(eq.eccentricity[i], ref.eccentricity[i]), _rel(eq.sommerfeld[i], ref.sommerfeld[i]),
                    _rel(eq.modified_sommerfeld[i], ref.modified_sommerfeld[i]))
    assert_below(worst, ROSS_RTOL, worst, or_equal=True)


def test_coefficients_match_central_differences(equilibria):
    eq, K, C = equilibria
    i, speed = 2, EQUILIBRIUM_CASES[2][1]  # e ~ 0.7
    el = _bearing(load=EQUILIBRIUM_CASES[2][0])
    q0 = np.asarray(eq.position[i])
    f = jax.jit(lambda q, v, w: el.film_force(q, v, w))
    hq, hv = 1e-5 * GEOM["c"], 1e-5 * GEOM["c"] * speed
    for k in range(2):
        d = np.zeros(2)
        d[k] = 1.0
        z = jnp.zeros(2)
        dq = (np.asarray(f(q0 + hq * d, z, speed)) - np.asarray(f(q0 - hq * d, z, speed))) / (2 * hq)
        dv = (np.asarray(f(q0, hv * d, speed)) - np.asarray(f(q0, -hv * d, speed))) / (2 * hv)
        assert_below(np.max(np.abs(-dq - K[i][:, k])), FD_RTOL * np.max(np.abs(K[i])), or_equal=True)
        assert_below(np.max(np.abs(-dv - C[i][:, k])), FD_RTOL * np.max(np.abs(C[i])), or_equal=True)


def _design(p):
    """(e, phi, h_min, Kxy, Kyy, Cxx) of the bearing at p = (c, L, mu, speed)."""
    c, L, mu, speed = p
    el = rj.JournalBearing(0, D=GEOM["D"], L=L, c=c, mu=mu, load=W)
    eq = el.equilibrium(speed)
    K, C, _ = el.matrices(speed)
    return jnp.stack([eq.eccentricity, eq.attitude_angle, eq.min_film_thickness, K[0, 1], K[1, 1], C[0, 0]])


def test_gradients_match_central_differences():
    p = np.array([GEOM["c"], GEOM["L"], GEOM["mu"], 1500 * RPM])
    jac = np.asarray(jax.jit(jax.jacrev(_design))(jnp.asarray(p)))  # reverse mode, as jax.grad
    h = 1e-5 * p
    steps = np.concatenate([np.diag(h), -np.diag(h), np.zeros((1, 4))])
    f = np.asarray(jax.jit(jax.vmap(_design))(jnp.asarray(p + steps)))  # one program for all points
    fd = ((f[:4] - f[4:8]) / (2 * h[:, None])).T  # (output, parameter)
    scale = np.abs(f[8])[:, None] / np.abs(p)[None, :]  # each output's own scale per parameter
    err = np.abs(jac - fd) / np.maximum(np.abs(fd), 1e-3 * scale)
    assert_below(err.max(), GRAD_RTOL, (err.max(), jac, fd), or_equal=True)


def test_unloaded_bearing_linearises_about_the_centre():
    el = _bearing(load=None)
    speed = 1500 * RPM

    @jax.jit
    def everything(speed):
        return el.matrices(speed), el.equilibrium(speed), el.force(jnp.zeros(2), jnp.zeros(2), jnp.zeros(2), speed)

    (K, C, M), eq, F = everything(speed)
    R, L, c, mu = GEOM["D"] / 2, GEOM["L"], GEOM["c"], GEOM["mu"]
    k0, c0 = np.pi * mu * speed * R * L**3 / (4 * c**3), np.pi * mu * R * L**3 / (2 * c**3)
    np.testing.assert_allclose(K, k0 * np.array([[0.0, 1.0], [-1.0, 0.0]]), rtol=0, atol=1e-12 * k0)
    np.testing.assert_allclose(C, c0 * np.eye(2), rtol=0, atol=1e-12 * c0)
    assert np.all(np.asarray(M) == 0)
    assert bool(eq.success) and float(eq.eccentricity) == 0 and float(eq.min_film_thickness) == c
    assert np.all(np.asarray(F) == 0)  # no load: the film's force alone, zero at the centre at rest


def test_equilibrium_failure_is_reported(equilibria):
    eq, K, _ = equilibria
    failed = jax.tree.map(lambda x: x[-1], eq)  # AT_REST
    assert failed.result == RESULTS.journal_equilibrium_failed and not bool(failed.success)
    assert "static equilibrium was not found" in failed.message()
    # `matrices` raises there: see test_rigid_rotor_modal (modal at speed 0).


def test_load_in_force_and_fault_measure():
    el = _bearing()
    c = GEOM["c"]
    assert float(el.eccentricity(jnp.array([0.6, 0.8]) * c)) == pytest.approx(1.0, rel=1e-15)
    assert el.fault_name == "journal bearing wall contact" and float(el.length_scale) == c
    # force = film + load (apply_load, the default); the scalar load is (0, -W).
    q, v, speed = jnp.array([0.2, -0.5]) * c, jnp.array([0.01, 0.0]), 1500 * RPM
    np.testing.assert_array_equal(np.asarray(el.force(q, v, jnp.zeros(2), speed)),
                                  np.asarray(el.film_force(q, v, speed) + jnp.array([0.0, -W])))
    off = rj.JournalBearing(0, **GEOM, load=W, apply_load=False)
    np.testing.assert_array_equal(np.asarray(off.force(q, v, jnp.zeros(2), speed)),
                                  np.asarray(el.film_force(q, v, speed)))
    # Past the wall the film is clipped: finite.
    assert np.all(np.isfinite(el.force(jnp.array([1.2 * c, 0.0]), v, jnp.zeros(2), speed)))


# ---- rotors in journal bearings -----------------------------------------------

RIGID = dict(D=0.05, L=0.015, c=5e-5, mu=0.02)
M_DISK, RHO, L_SHAFT, D_SHAFT = 5.0, 1e-3, 0.2, 0.05
M_PER_BEARING = M_DISK + 0.5 * RHO * np.pi / 4 * D_SHAFT**2 * L_SHAFT
W_RIGID = M_PER_BEARING * 9.81
SHAFT_BETA = 4e-6  # s: a damping ratio beta w / 2 ~ 0.05 for the 24 400 rad/s bending mode


def _rigid_rotor(disk=M_DISK, load=W_RIGID, **geometry):
    """A rigid symmetric rotor: a `disk` kg disk at each bearing node, a nearly massless stiff shaft;
    the bearings' geometry RIGID, or as given (c, L, mu: traced for the threshold gradient), each
    carrying `load` (None: the weight comes from gravity, as `rj.hopf` takes it)."""
    mat = rj.Material(rho=RHO, E=2.1e11, G_s=8.1e10)
    disks = [rj.DiskElement(n, disk, 1e-3, 2e-3) for n in (0, 1)]
    geo = {**RIGID, **geometry}
    bearings = [rj.JournalBearing(n, **geo, load=load, tag=f"journal {n}") for n in (0, 1)]
    # Stiffness-proportional shaft damping: zero on a rigid translation (the cylindrical whirl's
    # reference is unchanged), it damps the bending mode (24 400 rad/s), which is otherwise
    # undamped and puts a Floquet multiplier on the unit circle at every speed.
    shaft = rj.ShaftElement(L_SHAFT, 0.0, D_SHAFT, mat, beta=SHAFT_BETA)
    return rj.Rotor([shaft], disks, [], nonlinear_elements=bearings)


def _reference_growth(speed, W=W_RIGID, m=M_PER_BEARING, **geometry):
    """The cylindrical whirl's least stable eigenvalue (numpy), closed-form coefficients: a journal
    of mass m under load W (default the rigid rotor's)."""
    geo = {**RIGID, **geometry}
    K, C = _friswell(_eccentricity(_ocvirk(speed, W, **geo)), W, geo["c"], speed)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K / m, -C / m]])
    lam = np.linalg.eigvals(A)
    return lam[np.argmax(lam.real)]


def _reference_threshold(lo=600.0, hi=2000.0, **model):
    """The speed in (lo, hi) where `_reference_growth` (of `model`: W, m, geometry) crosses zero."""
    return brentq(lambda w: _reference_growth(w, **model).real, lo, hi, xtol=1e-13, rtol=1e-15)


def _journal_mass(disk):
    """The mass one journal of `_rigid_rotor(disk)` carries, kg."""
    return disk + M_PER_BEARING - M_DISK


def _newmark_multiplier(speed, steps):
    """The cylindrical whirl's closed-form eigenvalue ``lam`` at `speed` through Newmark's
    (average-acceleration, i.e. trapezoidal) map over one period of `steps` steps,
    ``|(1 + lam h / 2) / (1 - lam h / 2)|^N``, h = T / N: the largest Floquet multiplier of the
    rigid rotor's orbit at a vanishing unbalance."""
    lam, h = _reference_growth(speed), 2 * np.pi / speed / steps
    return abs((1 + lam * h / 2) / (1 - lam * h / 2)) ** steps


def _ocvirk_position(speed, w):
    """The short bearing's closed-form equilibrium under a load w along -y (spin > 0), in
    clearances: ``e (sin phi, -cos phi)``, as in test_equilibrium_closed_form."""
    e = _eccentricity(_ocvirk(speed, w, **RIGID))
    phi = np.arctan(np.pi * np.sqrt(1 - e**2) / (4 * e))
    return e * np.array([np.sin(phi), -np.cos(phi)])


def _threshold(p):
    res = rj.stability_threshold(_rigid_rotor(c=p[0], L=p[1], mu=p[2]), (600.0, 2000.0))
    return res.speed, res


def test_rigid_rotor_threshold_closed_form():
    p = np.array([RIGID["c"], RIGID["L"], RIGID["mu"]])
    # The threshold and its gradient in (c, L, mu) in one compiled program (implicit function
    # theorem on the growth rate, through the implicit equilibrium of each bearing).
    (speed, res), grad = jax.value_and_grad(_threshold, has_aux=True)(jnp.asarray(p))
    ref = _reference_threshold()
    ratio_ref = abs(_reference_growth(ref).imag) / ref
    assert_below(abs(float(speed) - ref), THRESHOLD_RTOL * ref, or_equal=True)
    ratio = float(res.whirl_frequency) / float(res.speed)
    assert abs(ratio - ratio_ref) <= THRESHOLD_RTOL * ratio_ref and int(res.whirl) == 1
    assert_below(abs(ratio - 0.5), HALF_WHIRL_ATOL, or_equal=True)  # oil whirl at light load: half the spin
    assert _eccentricity(_ocvirk(ref, W_RIGID, **RIGID)) < 0.1  # it is light load
    # d(threshold)/d(c, L, mu) vs central differences of the numpy reference (relative step 1e-5).
    for k, name in enumerate(("c", "L", "mu")):
        h = 1e-5 * p[k]
        fd = (_reference_threshold(**{name: p[k] + h}) - _reference_threshold(**{name: p[k] - h})) / (2 * h)
        assert_below(abs(float(grad[k]) - fd), GRAD_RTOL * abs(fd), (name, float(grad[k]), fd), or_equal=True)


def test_rigid_rotor_modal():
    rotor = _rigid_rotor()
    res = rj.modal(rotor, 1000.0, num_modes=4)
    ref = _reference_growth(1000.0)
    got = np.asarray(res.evalues)
    j = np.argmin(np.abs(got - ref))
    assert_below(abs(got[j] - ref), COEFF_RTOL * abs(ref), or_equal=True)
    # At rest the loaded bearings have no equilibrium: the analysis raises, never NaN: before its
    # program at a concrete speed (`check_journals_here`), and inside it where the speed is traced
    # (the check inside the program, which a user's own jax.jit keeps).
    with pytest.raises(RuntimeError, match="modal at 0.0 rad/s: journal bearing 'journal 0': a journal "
                                           "bearing's static equilibrium was not found"):
        rj.modal(rotor, 0.0, num_modes=4)
    with pytest.raises(Exception, match="journal bearing's static equilibrium was not found"):
        jax.block_until_ready(jax.jit(lambda w: rj.modal(rotor, w, num_modes=4).evalues)(0.0))


def test_floquet_onset_equals_linear_threshold():
    """The nonlinear model (film force plus load) rests at the equilibrium that `matrices`
    linearises about, and Newmark's average acceleration maps Re lambda = 0 onto |mu| = 1 at any
    step (16 a period here): so the Floquet onset of a vanishing unbalance is the linear threshold.
    The unbalance (1e-8 kg m, an orbit of ~1e-9 m = 2e-5 c) shifts it by O(amplitude^2); the
    shooting tolerance is loosened to 1e-8 because the orbit's velocity scale is that small."""
    res = rj.onset_speed(_rigid_rotor(), [rj.Unbalance(0, 1e-8)], (1100.0, 1300.0),
                         settings=rj.ShootingSettings(steps_per_period=16, tol=1e-8))
    ref = _reference_threshold()
    assert_below(abs(float(res.speed) - ref), THRESHOLD_RTOL * ref, (float(res.speed), ref), or_equal=True)


def test_harmonic_balance_branch_loses_stability_at_the_linear_threshold():
    """Harmonic balance continued in speed with journal bearings, against the closed forms. With a
    vanishing unbalance (1e-8 kg m: an orbit of ~2e-5 c) the synchronous orbit sits at the static
    equilibrium and its monodromy is the linearised rotor's, so at the branch's first speed
    - HB's static term is the journals' closed-form (Ocvirk) equilibrium, and its largest Floquet
      multiplier the cylindrical whirl's eigenvalue ``lam`` through Newmark's map over one period,
      ``|(1 + lam h / 2) / (1 - lam h / 2)|^N`` (h = T / N, N = 64 steps; the average-acceleration
      rule is the trapezoidal rule, whose map of a linear mode this is exactly; ``e^{lam T}`` is
      3e-5 away): both to 1e-6, the orbit's second-order effect being ~(2e-5)^2 (measured 4e-9
      and 2e-9);
    - the branch is stable up to one Neimark-Sacker point, at the linear threshold (the Hopf point
      of the equilibrium): THRESHOLD_RTOL (measured 1.4e-8)."""
    rotor, steps = _rigid_rotor(), 64
    problem = rj.HarmonicBalanceProblem(rotor, (rj.Unbalance(0, 1e-8),), harmonics=2, steps_per_period=steps)
    lo, hi = 1150.0, 1280.0
    branch = rj.continuation(problem, (lo, hi), h0=0.3, h_max=0.5, max_points=12)
    n = int(branch.n_points)
    speeds, stable = np.asarray(branch.speed)[:n], np.asarray(branch.stable)[:n]
    assert speeds[0] == lo
    q_eq = np.tile(RIGID["c"] * _ocvirk_position(lo, W_RIGID), 2)  # nodes 0, 1: (x, y)
    assert_below(_rel(np.asarray(branch.x)[0, :4], q_eq), 1e-6, or_equal=True)  # x = [Q2_0 | Re Q2_1, Im Q2_1 | ...]
    mu_ref = _newmark_multiplier(lo, steps)
    mu = float(np.max(np.abs(np.asarray(branch.multipliers)[0])))
    assert_below(abs(mu - mu_ref), 1e-6 * mu_ref, (mu, mu_ref), or_equal=True)
    ns = [b for b in branch.bifurcations if b.kind == "neimark_sacker"]
    assert len(ns) == 1 and bool(ns[0].converged)
    ref = _reference_threshold()
    assert_below(abs(float(ns[0].speed) - ref), THRESHOLD_RTOL * ref, (float(ns[0].speed), ref), or_equal=True)
    np.testing.assert_array_equal(stable, speeds < float(ns[0].speed))


def test_periodic_response_floquet_and_harmonic_balance_at_the_whirl_eigenvalue():
    """The plain periodic analyses with journal bearings, below the threshold (1000 rad/s): at a
    vanishing unbalance the orbit is the equilibrium and its largest Floquet multiplier the
    cylindrical whirl's closed-form eigenvalue ``lam`` through Newmark's map over one period,
    ``|(1 + lam h / 2) / (1 - lam h / 2)|^N`` (N = 16 steps, h = T / N; the HB continuation test
    derives it), from `periodic_response` + `floquet` (measured 6e-10) and from
    `harmonic_balance`'s own time integration (1.9e-8): both to 1e-6, the orbit's second-order
    effect being ~(2e-5)^2."""
    rotor, speed, steps = _rigid_rotor(), 1000.0, 16
    unbalance = [rj.Unbalance(0, 1e-8)]
    mu_ref = _newmark_multiplier(speed, steps)
    per = rj.periodic_response(rotor, speed, unbalance, settings=rj.ShootingSettings(steps_per_period=steps, tol=1e-8))
    assert bool(per.success)
    mu = float(rj.floquet(per, rotor).modulus)
    assert_below(abs(mu - mu_ref), 1e-6 * mu_ref, (mu, mu_ref), or_equal=True)
    hb = rj.harmonic_balance(rotor, speed, unbalance, harmonics=2, steps_per_period=steps)
    mu_hb = float(np.max(np.abs(np.asarray(hb.multipliers))))
    assert_below(abs(mu_hb - mu_ref), 1e-6 * mu_ref, (mu_hb, mu_ref), or_equal=True)


def test_shooting_branch_and_bifurcation_speed_at_the_linear_threshold():
    """Shooting continued in speed with journal bearings, and `bifurcation_speed` of its
    Neimark-Sacker point for another clearance. At a vanishing unbalance the orbit sits at the
    equilibrium, so the branch loses stability where the equilibrium does (Newmark maps
    Re lam = 0 onto |mu| = 1 at any step: 16 a period here, as the Floquet onset test):
    - the branch has one Neimark-Sacker point, at the closed-form linear threshold (measured 3.5e-8);
    - `bifurcation_speed`, given a rotor whose bearings have a 2 % larger clearance, relocates that
      point from the record at that rotor's own closed-form threshold, 1.0 % lower (measured
      3.2e-8), in the same compiled program (a new clearance is a new value, not a new structure).
    Both to THRESHOLD_RTOL."""
    settings = rj.ShootingSettings(steps_per_period=16, tol=1e-8)  # tol: as the Floquet onset test
    unbalance = (rj.Unbalance(0, 1e-8),)
    branch = rj.continuation(rj.ShootingProblem(_rigid_rotor(), unbalance, settings), (1150.0, 1280.0),
                             h0=0.3, h_max=0.5, max_points=12)
    ns = [b for b in branch.bifurcations if b.kind == "neimark_sacker"]
    assert len(ns) == 1 and bool(ns[0].converged), [b.kind for b in branch.bifurcations]
    ref = _reference_threshold()
    assert_below(abs(float(ns[0].speed) - ref), THRESHOLD_RTOL * ref, (float(ns[0].speed), ref), or_equal=True)
    c = 1.02 * RIGID["c"]
    moved = float(rj.bifurcation_speed(rj.ShootingProblem(_rigid_rotor(c=c), unbalance, settings), ns[0]))
    ref_c = _reference_threshold(c=c)
    assert abs(ref_c / ref - 1) > 100 * THRESHOLD_RTOL  # the point has moved: a relocation, not the record
    assert_below(abs(moved - ref_c), THRESHOLD_RTOL * ref_c, (moved, ref_c), or_equal=True)


@pytest.fixture(scope="module")
def runs():
    """PDIM and the monolithic reference from the equilibrium, with a small unbalance (stable:
    1000 rad/s is below the 1218 rad/s threshold), and PDIM with none (same compiled program)."""
    rotor = _rigid_rotor()
    speed = 1000.0
    q0 = np.zeros(rotor.ndof)
    for n in (0, 1):
        q0[translation_dofs(n)] = RIGID["c"] * _ocvirk_position(speed, W_RIGID)
    x0 = (jnp.asarray(q0), jnp.zeros(rotor.ndof))
    newton = dict(rtol=1e-12, atol=1e-18, max_iter=30)
    args = dict(save_every=10, x0=x0)
    unb = lambda me: [rj.Unbalance(0, me), rj.Unbalance(1, me, 0.5)]  # noqa: E731
    pdim = rj.time_response(rotor, speed, 0.02, 1e-4, unb(2e-5), solver=rj.PDIM(**newton), **args)
    mono = rj.time_response(rotor, speed, 0.02, 1e-4, unb(2e-5), solver=MonolithicNewmark(**newton), **args)
    rest = rj.time_response(rotor, speed, 0.02, 1e-4, unb(0.0), solver=rj.PDIM(**newton), **args)
    return q0, pdim, mono, rest


def test_pdim_matches_monolithic(runs):
    q0, pdim, mono, rest = runs
    assert bool(pdim.success) and bool(mono.success)
    ecc = np.hypot(*np.asarray(pdim.q[:, translation_dofs(0)]).T) / RIGID["c"]
    assert ecc.max() - ecc.min() > 0.05  # the unbalance moves the journal well off its equilibrium
    assert_below(_rel(pdim.q, mono.q), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)
    assert_below(_rel(pdim.qdot, mono.qdot), PDIM_VS_MONOLITHIC_RTOL, or_equal=True)
    # With no unbalance the rotor rests at the equilibrium that `matrices` linearises about.
    assert_below(np.max(np.abs(np.asarray(rest.q) - q0)), 1e-10 * RIGID["c"], or_equal=True)


# ---- the Hopf bifurcation at the threshold ----------------------------------------

# The cycle's radius coefficient from rj.hopf against the independent normal form below: its
# third derivatives are central differences (steps 1e-3 and 5e-4 of the clearance, Richardson-
# extrapolated: the two differ by 1e-4, the extrapolation's residue is ~1e-7) and the rigid
# rotor's 4-state model leaves out the shaft's bending (1e-5 of the supports' compliance):
# measured 3.5e-8 and 6.5e-8 (the light and the heavy load).
HOPF_RADIUS_RTOL = 1e-4
# Re lambda' by central differences of the closed-form growth rate (relative step 1e-4:
# truncation ~1e-8; measured 1.5e-9 and 6e-10).
CROSSING_RTOL = 1e-6


def _hopf_reference(speed, m, w, h):
    """``(l1, q, crossing)`` of one journal of the rigid rotor (mass m, load w along -y) in its short
    bearing at `speed`: Kuznetsov's (2004, eq. 3.20 times the frequency) first Lyapunov coefficient
    of the 4-state system in the state ``(q / c, q' / (c speed))``, with the film force by
    `_quad_force` (scipy.quad between brentq's cavitation ends) and its second and third
    derivatives by central differences of step h along real directions, made multilinear by
    polarisation; A from Friswell's closed-form coefficients; ``Re lambda'`` by central
    differences of `_reference_growth`'s closed form with the equilibrium moving with the speed."""
    c = RIGID["c"]
    u0 = np.concatenate([_ocvirk_position(speed, w), [0.0, 0.0]])
    e = np.hypot(*u0[:2])

    def f(u):
        force = _quad_force(c * u[:2], c * speed * u[2:], speed, RIGID) - np.array([0.0, w])
        return np.concatenate([speed * u[2:], force / (m * c * speed)])

    K, C = _friswell(e, w, c, speed)
    A = np.block([[np.zeros((2, 2)), speed * np.eye(2)], [-K / (m * speed), -C / m]])
    lam, V = np.linalg.eig(A)
    upper = np.flatnonzero(lam.imag > 0)
    j = upper[np.argmin(np.abs(lam[upper].real))]  # the critical pair's upper member
    omega, q = lam[j].imag, V[:, j] / np.linalg.norm(V[:, j])
    lam_t, W_t = np.linalg.eig(A.T)
    p = W_t[:, np.argmin(np.abs(lam_t + 1j * omega))]
    p = p / np.conj(np.vdot(p, q))  # <p, q> = conj(p) . q = 1

    def d2(a):
        return (f(u0 + h * a) - 2 * f(u0) + f(u0 - h * a)) / h**2

    def d3(a):
        return (f(u0 + 2 * h * a) - 2 * f(u0 + h * a) + 2 * f(u0 - h * a) - f(u0 - 2 * h * a)) / (2 * h**3)

    def parts(z):
        return ((z.real, 1.0), (z.imag, 1j))

    def B(x, y):
        return sum(s * t * (d2(a + b) - d2(a - b)) / 4 for a, s in parts(x) for b, t in parts(y))

    def C3(x, y, z):
        return sum(s * t * r * (d3(a + b + g) - d3(a + b - g) - d3(a - b + g) + d3(a - b - g)) / 24
                   for a, s in parts(x) for b, t in parts(y) for g, r in parts(z))

    qb = np.conj(q)
    l1 = 0.5 * np.real(np.vdot(p, C3(q, q, qb)) - 2 * np.vdot(p, B(q, np.linalg.solve(A, B(q, qb))))
                       + np.vdot(p, B(qb, np.linalg.solve(2j * omega * np.eye(4) - A, B(q, q)))))
    d = 1e-4 * speed
    crossing = (_reference_growth(speed + d, W=w, m=m).real - _reference_growth(speed - d, W=w, m=m).real) / (2 * d)
    return l1, q, crossing


def _reference_radius(speed, m, w):
    """The journal orbit's radius coefficient ``2 sigma_max([Re q_xy, -Im q_xy]) c sqrt(|Re lambda'
    / l1|)`` (invariant under the eigenvector's scaling), Richardson-extrapolated in h; l1's sign."""
    out = []
    for h in (1e-3, 5e-4):
        l1, q, crossing = _hopf_reference(speed, m, w, h)
        sigma = np.linalg.svd(np.stack([q[:2].real, -q[:2].imag], axis=1), compute_uv=False)[0]
        out.append(2 * sigma * RIGID["c"] * np.sqrt(abs(crossing / l1)))
    return out[1] + (out[1] - out[0]) / 3, l1, crossing


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_hopf_character_and_cycle_match_an_independent_normal_form():
    """`rj.hopf` of the rigid symmetric rotor in two short bearings under gravity (the journals carry
    no load of their own): its threshold and whirl ratio are the closed form's; its crossing rate,
    character and cycle radius are those of the independent normal form `_hopf_reference`, at a
    light load (eccentricity 0.075 at the threshold: subcritical, l1 > 0) and a heavy one (50 kg a
    journal, 0.47: supercritical). The same compiled analysis serves both (new values only).
    By the same reference the character changes at an eccentricity of 0.141 at the threshold
    (bisection of its l1 over the disk mass: at its threshold a rigid rotor in short bearings is a
    one-parameter family), and the threshold's eccentricity tends to ~0.75 as the load grows (0.753
    at 1500 kg a journal), the short-bearing rigid rotor's stability limit. Threshold and whirl
    ratio: THRESHOLD_RTOL (measured 4e-15 and 2e-15)."""
    for disk, e_expected, supercritical in ((M_DISK, 0.075, False), (50.0, 0.47, True)):
        h = rj.hopf(_rigid_rotor(disk, load=None), (600.0, 2000.0), gravity=9.81)
        m = _journal_mass(disk)
        w, speed = m * 9.81, float(h.speed)
        ref_speed = _reference_threshold(W=w, m=m)
        assert_below(abs(speed - ref_speed), THRESHOLD_RTOL * ref_speed, or_equal=True)
        lam = _reference_growth(ref_speed, W=w, m=m)
        assert_below(abs(float(h.whirl_ratio) - abs(lam.imag) / ref_speed), THRESHOLD_RTOL, or_equal=True)
        assert _eccentricity(_ocvirk(ref_speed, w, **RIGID)) == pytest.approx(e_expected, abs=0.005)
        radius, l1, crossing = _reference_radius(ref_speed, m, w)
        assert float(h.crossing) == pytest.approx(crossing, rel=CROSSING_RTOL)
        assert bool(h.supercritical) == supercritical == (l1 < 0)
        np.testing.assert_allclose(np.asarray(h.radius), radius, rtol=HOPF_RADIUS_RTOL)


# ---- bad input --------------------------------------------------------------------

@pytest.mark.parametrize("field, value", [("D", 0.0), ("L", -0.01), ("c", float("nan")), ("mu", float("inf"))])
def test_bad_geometry(field, value):
    raises_naming(lambda: rj.JournalBearing(0, **{**GEOM, field: value}),
                  f"JournalBearing.{field}={value!r}", "> 0")


@pytest.mark.parametrize("load, words", [
    (-5.0, ("JournalBearing.load=-5.0", "W > 0", "None")),
    ((0.0, 0.0), ("JournalBearing.load=[0.0, 0.0]", "not zero")),
    ((1.0, 2.0, 3.0), ("JournalBearing.load has shape (3,)", "(2,)")),
    ("heavy", ("JournalBearing.load='heavy'",)),
], ids=["negative", "zero", "shape", "string"])
def test_bad_load(load, words):
    raises_naming(lambda: rj.JournalBearing(0, **GEOM, load=load), *words)


def test_bad_node_and_flag():
    raises_naming(lambda: rj.JournalBearing(-1, **GEOM), "JournalBearing.n=-1")
    raises_naming(lambda: rj.JournalBearing(0, **GEOM, apply_load="yes"), "JournalBearing.apply_load='yes'")


# ---- model files ------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_load_round_trip(tmp_path, suffix):
    base = _rigid_rotor()
    elements = [base.nonlinear_elements[0],  # a scalar load (saved as its vector)
                rj.JournalBearing(1, **RIGID, load=(30.0, -40.0), apply_load=False),
                rj.JournalBearing(1, **RIGID)]  # unloaded, untagged
    rotor = rj.Rotor(base.shaft_elements, base.disk_elements, [], nonlinear_elements=elements)
    path = tmp_path / f"rotor{suffix}"
    rj.save(rotor, path)
    loaded = rj.load(path)
    assert jax.tree_util.tree_structure(loaded) == jax.tree_util.tree_structure(rotor)
    for x, y in zip(jax.tree_util.tree_leaves(loaded), jax.tree_util.tree_leaves(rotor), strict=True):
        assert np.asarray(x).dtype == np.asarray(y).dtype and np.asarray(x).tobytes() == np.asarray(y).tobytes()
    assert [e.apply_load for e in loaded.nonlinear_elements] == [True, False, True]
    assert loaded.nonlinear_elements[0].tag == "journal 0" and loaded.nonlinear_elements[2].load is None


def test_model_file_bad_journal_bearing(tmp_path):
    path = tmp_path / "r.toml"
    rj.save(_rigid_rotor(), path)
    text = path.read_text().replace("c = 5e-05", "c = -5e-05", 1)
    assert text != path.read_text()
    path.write_text(text)
    raises_naming(lambda: rj.load(path), "nonlinear[0]", "JournalBearing.c=-5e-05", "> 0")


# ---- from_ross ---------------------------------------------------------------------

PLAIN_JOURNAL = json.loads((Path(__file__).parent / "data" / "plain_journal_ross.json").read_text())


def test_from_ross_geometric_cylindrical_bearing():
    rs = pytest.importorskip("ross")
    steel = rs.Material(name="steel_jb", rho=7810.0, E=2.11e11, G_s=8.12e10)
    shaft = [rs.ShaftElement(0.25, 0.0, 0.05, material=steel) for _ in range(2)]
    disk = [rs.DiskElement(1, m=10.0, Id=0.02, Ip=0.04)]
    speeds = list(np.array([1500.0, 4000.0]) * RPM)
    bearings = [rs.CylindricalBearing(n, speed=speeds, weight=W, bearing_length=GEOM["L"],
                                      journal_diameter=GEOM["D"], radial_clearance=GEOM["c"],
                                      oil_viscosity=GEOM["mu"], tag=f"cyl {n}") for n in (0, 2)]
    ross_rotor = rs.Rotor(shaft, disk, bearings)
    geometric = rj.from_ross(ross_rotor, journal_bearings="geometric")
    assert geometric.bearing_elements == ()
    assert [type(e).__name__ for e in geometric.nonlinear_elements] == ["JournalBearing"] * 2
    for e, n in zip(geometric.nonlinear_elements, (0, 2)):
        assert e.n == n and e.tag == f"cyl {n}" and e.apply_load
        assert [float(getattr(e, k)) for k in ("D", "L", "c", "mu")] == [GEOM[k] for k in ("D", "L", "c", "mu")]
        np.testing.assert_array_equal(np.asarray(e.load), [0.0, -W])  # ROSS's weight acts along -y
    # Its coefficients at ROSS's speeds are ROSS's: test_coefficients_match_ross (the same inputs).
    table = rj.from_ross(ross_rotor)  # the default: ROSS's table, as before
    assert [type(b).__name__ for b in table.bearing_elements] == ["BearingElement"] * 2
    assert table.nonlinear_elements == ()
    raises_naming(lambda: rj.from_ross(ross_rotor, journal_bearings="exact"),
                  "journal_bearings='exact'", "'table'", "'geometric'")


def _plain_journal(rs, case, n, **changes):
    """ROSS's ``PlainJournal`` `case` of tests/data/plain_journal_ross.json at node `n`, rebuilt
    without ROSS's solve (1-3 min a bearing): its coefficient table through ROSS's BearingElement
    constructor, then the attributes from_ross reads as ROSS stored them (`changes` replaces some:
    a bearing ROSS would model otherwise)."""
    data = PLAIN_JOURNAL[case]
    b = object.__new__(rs.PlainJournal)
    rs.BearingElement.__init__(b, n, frequency=PLAIN_JOURNAL["speeds"], **data["table"])
    for k, v in {**data["state"], "n": n, "tag": f"{case} {n}", **changes}.items():
        setattr(b, k, np.asarray(v) if k == "thetaI" else v)
    return b


def test_from_ross_geometric_plain_journal():
    """ROSS's PlainJournal where its model is an isothermal plain cylindrical bearing (one pad over
    360 deg, circular, flooded, both tabulated viscosities equal) becomes the geometric
    `JournalBearing`: ROSS's geometry, viscosity and load, the half-Sommerfeld `FiniteFilm` on
    ROSS's grid with the pad's ends as its groove. Its film force is ROSS's at ROSS's equilibria
    and at general positions and motions (PLAIN_FILM_RTOL), and its coefficients are the central
    differences of ROSS's film (PLAIN_COEFF_RTOL), which ROSS's table also is except kyx and kyy:
    ROSS 2.3 scales those by ``|F| / (sqrt(2) |F_y|)``, 1/sqrt(2) under its vertical load. Where
    ROSS's model is another bearing (its THD film of ISOVG32, whose viscosity falls with the
    temperature; two pads; a lobe bore; a starved film) the element stays ROSS's table."""
    rs = pytest.importorskip("ross")
    steel = rs.Material(name="steel_pj", rho=7810.0, E=2.11e11, G_s=8.12e10)
    shaft = [rs.ShaftElement(0.2, 0.0, 0.05, material=steel) for _ in range(4)]
    bearings = [_plain_journal(rs, "isothermal", 0), _plain_journal(rs, "thermal", 1),
                _plain_journal(rs, "isothermal", 2, n_pad=2, betha_s_dg=176, thetaI=np.radians([2.0, 182.0])),
                _plain_journal(rs, "isothermal", 3, geometry="lobe", preload=0.5),
                _plain_journal(rs, "isothermal", 4, operating_type="starvation")]
    ross_rotor = rs.Rotor(shaft, [], bearings)
    rotor = rj.from_ross(ross_rotor, journal_bearings="geometric")
    assert [(type(b).__name__, b.n) for b in rotor.bearing_elements] == [("BearingElement", n) for n in (1, 2, 3, 4)]
    (jb,) = rotor.nonlinear_elements
    state = PLAIN_JOURNAL["isothermal"]["state"]
    assert type(jb) is rj.JournalBearing and jb.n == 0 and jb.tag == "isothermal 0" and jb.apply_load
    assert [float(x) for x in (jb.D, jb.L, jb.c, jb.mu)] == [2 * state["journal_radius"], state["axial_length"],
                                                             state["radial_clearance"], state["reference_viscosity"]]
    np.testing.assert_array_equal(np.asarray(jb.load), [state["fxs_load"], state["fys_load"]])
    f = jb.film
    assert (f.n_theta, f.n_z, f.cavitation, float(f.groove_angle)) == (48, 5, "half_sommerfeld", 0.0)
    assert [type(b).__name__ for b in rj.from_ross(ross_rotor).bearing_elements] == ["BearingElement"] * 5

    forces = PLAIN_JOURNAL["isothermal"]["forces"]
    q, v, speed, F_ross = (np.array([x[k] for x in forces]) for k in ("q", "v", "speed", "F"))
    speeds = np.array(PLAIN_JOURNAL["speeds"])
    first = [int(np.flatnonzero(speed == s)[0]) for s in speeds]  # ROSS's equilibrium at each speed

    @jax.jit
    def film(q, v, speed, q0):
        F = jax.vmap(jb.film_force)(q, v, speed)
        J = jax.vmap(lambda q0, s: jax.jacfwd(lambda x: -jb.film_force(x[:2], x[2:], s))(jnp.r_[q0, 0.0, 0.0]))
        return F, J(q0, speeds)

    F, K_C = film(q, v, speed, q[first])
    assert_below(float(np.max(np.linalg.norm(F - F_ross, axis=1) / np.linalg.norm(F_ross, axis=1))),
                 PLAIN_FILM_RTOL, or_equal=True)
    # ROSS's film carries the load at its equilibrium (its Nelder-Mead leaves 0.3 %): the load's sign
    np.testing.assert_allclose(-F_ross[first], [np.asarray(jb.load)] * 2, rtol=0,
                               atol=5e-3 * float(jnp.linalg.norm(jb.load)))
    h, table = PLAIN_JOURNAL["step"] * state["radial_clearance"], PLAIN_JOURNAL["isothermal"]["table"]
    for i, (s, differences) in enumerate(zip(PLAIN_JOURNAL["speeds"], np.split(np.array(
            [[d["F"] for d in pair] for pair in PLAIN_JOURNAL["isothermal"]["differences"]]), 2))):
        fd = -(differences[:, 0] - differences[:, 1]).T / (2 * h * np.array([1, 1, s, s]))  # ROSS's K | C
        for block in (slice(0, 2), slice(2, 4)):
            assert_below(_rel(K_C[i][:, block], fd[:, block]), PLAIN_COEFF_RTOL, or_equal=True)
        ross = np.array([[table[k][i] for k in row] for row in (("kxx", "kxy", "cxx", "cxy"),
                                                                 ("kyx", "kyy", "cyx", "cyy"))])
        np.testing.assert_allclose(ross / fd, [[1, 1, 1, 1], [2**-0.5, 2**-0.5, 1, 1]], rtol=ROSS_TABLE_RTOL)
