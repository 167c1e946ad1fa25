"""FiniteFilm: JournalBearing's finite-length Reynolds film with Swift–Stieber cavitation (and the
half-Sommerfeld film: its short-bearing limit here, ROSS's PlainJournal in test_journal_bearing.py).

Sources (independent of the film's code path):
- Raimondi & Boyd (1958), full 360 deg bearing, L/D = 1, 1/2, 1/4: Sommerfeld number and attitude
  angle at e = 0.1-0.9, ``tests/data/raimondi_boyd.json`` (the citation, the transcriptions used
  and the reading uncertainty are in that file). Their film starts at ambient pressure on the line
  of maximum film thickness: the film is compared with `groove_angle` there.
- Short-bearing limit: the existing short pi-film (`JournalBearing`'s default, checked against the
  closed forms and `scipy.integrate.quad` in test_journal_bearing.py), for general motion.
- Long-bearing limit: the 1-D Reynolds equation in theta with the same conditions (fed at ambient
  pressure at h_max, Reynolds condition ``p = dp/dtheta = 0`` at rupture), solved here by
  `scipy.integrate.quad` and `scipy.optimize.brentq`: ``H^3 dP/dtheta = 6 (H - H_2)`` with the
  rupture angle ``theta_2`` the root of ``P(theta_2) = 0``; it reproduces Raimondi & Boyd's L/D =
  inf row (checked here).
- Grid convergence: the observed order from three grids (Richardson: ``log2((S_h - S_h/2) /
  (S_h/2 - S_h/4))``) against the scheme's 2 (second-order finite volumes and cell quadrature).
- Coefficients: central differences of the film force (its full active-set solve at each point).
- Rigid symmetric rotor in two identical bearings (as in test_journal_bearing.py): the cylindrical
  whirl ``m q'' + C q' + K q = 0`` per bearing, ``K``, ``C`` the element's at each speed, its
  least stable eigenvalue by numpy, the threshold by `scipy.optimize.brentq`; the threshold's
  gradient against central differences of the threshold.

Run: ``PYTHONPATH=. .venv/bin/python -m pytest tests/test_finite_film.py``.
"""

import json
import warnings
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import rotorjax as rj  # enables float64
from bad_input import raises_naming
from rotorjax._infra.results import RESULTS
from rotorjax._model.dofs import translation_dofs
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# Raimondi & Boyd's tables, the bound: the default grid is within 1.20 % (S) and 1.02 %
# (phi), a 288 x 40 grid within 1.35 % and 1.13 % (what is left is the tables' rounding and their
# 1958 grid: tests/data/raimondi_boyd.json).
RAIMONDI_BOYD_RTOL = 0.02
# The default film (no groove) against the same tables where the feed condition matters little
# (L/D <= 1/2; measured 1.78 %); at L/D = 1 its attitude angle is up to 5.5 % larger.
NO_GROOVE_RTOL = 0.02
# Short-bearing limit: the finite film's deviation from the pi-film is O((L/D)^2) (the
# circumferential pressure flow the short theory drops): the observed order between L/D = 0.1 and
# 0.05 (measured 1.94-1.98 over three general motions, on the 288 x 4 grid whose own error is
# ~1e-5 there; the half-Sommerfeld film 1.94-1.99), and the deviation at L/D = 0.05 (measured
# 0.14-1.1 %; half-Sommerfeld 0.18-1.1 %).
SHORT_ORDER_ATOL = 0.15
SHORT_LIMIT_RTOL = 0.015
# Long-bearing limit: the end leakage's share of the load falls like D/L, so the S error's local
# order tends to 1 from above (measured 1.44 at L/D = 2-4, 1.21 at 4-8: S 82.5, 30.4, 13.1 % above
# the long bearing); the attitude angle is within 0.5 % at L/D >= 4 (measured 0.23 %, 0.12 %).
# The 1-D reference vs Raimondi & Boyd's L/D = inf row: measured 0.6 % (their 3 figures).
LONG_ORDER_RANGE = (1.0, 1.5)
LONG_PHI_RTOL = 0.005
LONG_REFERENCE_RTOL = 0.01
# Grid convergence: observed order 1.90 and 1.96 here (measured). The rupture line crossing grid
# nodes makes it vary with the grid and the case, most at high eccentricity: from 0.6 to 3.5 at e =
# 0.7, L/D = 1/2, over base grids 24-48; within 0.1 of 2 at e = 0.3 (measured, no groove).
ORDER_ATOL = 0.25
# Autodiff coefficients vs central differences (relative steps 1e-6 c and 1e-6 c speed), the
# issue's bound (measured ~3e-10).
FD_RTOL = 1e-6
# Threshold gradient vs central differences, the bound (measured 5e-9, 5e-9, 2.1e-6 in
# c, L, mu). The relative step is 1e-4: the threshold hardly depends on mu here (relative
# sensitivity 4e-4), so a step of 1e-5 moves it by 1e-5 rad/s, near its own resolution (1e-9
# relative), while 1e-4 leaves a truncation error ~1e-8. The threshold vs the numpy/brentq
# reference: both bisect to ~1e-12.
GRAD_RTOL = 1e-5
THRESHOLD_RTOL = 1e-6
# Modal eigenvalue vs the 4 x 4 reference: the same K, C; the shaft's mass coupling ~1e-14.
MODAL_RTOL = 1e-8
# At rest with no unbalance: the equilibrium to Newton's 1e-13 c, the time steps to rtol 1e-12.
REST_ATOL_PER_C = 1e-10

GEOM = dict(D=0.1, c=1e-4, mu=0.02)
SPEED = 300.0  # rad/s: S and phi do not depend on it (the film is linear in the speed)
RB = json.loads((Path(__file__).parent / "data" / "raimondi_boyd.json").read_text())["tables"]
LD = {"1": 1.0, "1/2": 0.5, "1/4": 0.25}


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _sommerfeld_attitude(film, L, eps):
    """``(S, phi deg)`` of the static film at eccentricity ratio `eps`, journal below the centre
    (so h_max is at the top, theta = pi/2), from the film force ``F``: the load is ``-F``."""
    el = rj.JournalBearing(0, **GEOM, L=L, film=film)
    q = eps * GEOM["c"] * jnp.array([0.0, -1.0])
    F = el.film_force(q, jnp.zeros(2), SPEED)
    W = jnp.linalg.norm(F)
    u = -F / W
    S = GEOM["mu"] * SPEED / (2 * np.pi) * L * GEOM["D"] / W * (0.5 * GEOM["D"] / GEOM["c"]) ** 2
    return S, jnp.degrees(jnp.arctan2(u[0] * q[1] - u[1] * q[0], u @ q))


def _static_curves(films, ld, eps):
    """``[(S, phi)]`` per film at each (L/D, e) pair (the same pairs for every film, or a list of
    them per film), in one compiled program."""
    ld, eps = (x if isinstance(x[0], list | np.ndarray) else [x] * len(films) for x in (ld, eps))

    @jax.jit
    def curves(L, e):
        return [jax.vmap(lambda L, e: _sommerfeld_attitude(f, L, e))(Lf, ef) for f, Lf, ef in zip(films, L, e)]

    out = curves([jnp.asarray(x) * GEOM["D"] for x in ld], [jnp.asarray(x) for x in eps])
    return [tuple(np.asarray(x) for x in o) for o in out]


def _table_cases():
    ld, eps, S, phi = [], [], [], []
    for key, t in ((k, RB[k]) for k in LD):
        ld += [LD[key]] * len(t["eps"])
        eps += t["eps"]
        S += t["S"]
        phi += t["phi_deg"]
    return np.array(ld), np.array(eps), np.array(S), np.array(phi)


# ---- the film against the literature and its limits ---------------------------


def test_raimondi_boyd_tables():
    ld, eps, S_ref, phi_ref = _table_cases()
    # fed at h_max (the top: the journal sits below the centre), as they; and the default
    (S, phi), (S0, phi0) = _static_curves([rj.FiniteFilm(groove_angle=0.5 * np.pi), rj.FiniteFilm()], ld, eps)
    dS, dphi = np.abs(S / S_ref - 1), np.abs(phi / phi_ref - 1)
    for key in LD:  # per L/D, so a failure says which
        k = ld == LD[key]
        assert dS[k].max() <= RAIMONDI_BOYD_RTOL and dphi[k].max() <= RAIMONDI_BOYD_RTOL, (key, dS[k], dphi[k])
    # The default (no groove): the same S; the same phi where the feed matters little.
    short = ld <= 0.5
    assert_below(np.max(np.abs(S0 / S_ref - 1)), NO_GROOVE_RTOL, or_equal=True)
    assert_below(np.max(np.abs(phi0[short] / phi_ref[short] - 1)), NO_GROOVE_RTOL, or_equal=True)


def _pi_film_cases():
    rng = np.random.default_rng(5)
    c = GEOM["c"]
    cases = []
    for e in (0.3, 0.6, 0.85):
        a = rng.uniform(0, 2 * np.pi)
        cases.append((e * c * np.array([np.cos(a), np.sin(a)]), rng.normal(size=2) * c * SPEED))
    return jnp.array([q for q, _ in cases]), jnp.array([v for _, v in cases])


@pytest.mark.parametrize("cavitation", ["swift_stieber", "half_sommerfeld"])
def test_short_bearing_limit(cavitation):
    """As L/D -> 0 the finite film is the short pi-film, for any motion, at the rate (L/D)^2,
    with either cavitation condition (the short film's pressure is positive on exactly the half
    circle where the Reynolds condition keeps it, and where the half-Sommerfeld film does).

    On the grid the axial profile is the short film's parabola exactly (second differences are
    exact for it) and its trapezoid integral is ``2/3 - 1/(6 n_z^2)``: the limit is the pi-film
    times ``kappa = 1 - 1/(4 n_z^2)``."""
    n_z = 4
    film, kappa = rj.FiniteFilm(288, n_z, cavitation=cavitation), 1 - 1 / (4 * n_z**2)
    q, v = _pi_film_cases()

    @jax.jit
    def deviation(L):
        finite = rj.JournalBearing(0, **GEOM, L=L, film=film)
        short = rj.JournalBearing(0, **GEOM, L=L)
        F = jax.vmap(lambda a, b: finite.film_force(a, b, SPEED))(q, v)
        Fs = jax.vmap(lambda a, b: short.film_force(a, b, SPEED))(q, v)
        return jnp.linalg.norm(F - kappa * Fs, axis=1) / jnp.linalg.norm(Fs, axis=1)

    r = np.array([deviation(x * GEOM["D"]) for x in (0.1, 0.05)])  # one program: L is a value
    order = np.log2(r[0] / r[1])
    assert_below(np.abs(order - 2), SHORT_ORDER_ATOL, (order, r), or_equal=True)
    assert_below(r[1].max(), SHORT_LIMIT_RTOL, r, or_equal=True)


def _long_bearing(eps):
    """``(S, phi deg)`` of the infinitely long bearing fed at h_max with the Reynolds condition
    (module docstring), theta from h_max, ``H = 1 + eps cos(theta)``, ``P = p c^2 / (mu speed R^2)``."""
    kw = dict(epsabs=0, epsrel=1e-12, limit=200)

    def H(t):
        return 1 + eps * np.cos(t)

    def P(t, t2):
        return 6 * quad(lambda s: (H(s) - H(t2)) / H(s) ** 3, 0, t, **kw)[0]

    t2 = brentq(lambda t2: P(t2, t2), np.pi + 1e-6, 2 * np.pi - 1e-6, xtol=1e-14)
    Fc = quad(lambda t: P(t, t2) * np.cos(t), 0, t2, **kw)[0]
    Fs = quad(lambda t: P(t, t2) * np.sin(t), 0, t2, **kw)[0]
    # W = mu speed R^3 L / c^2 |F| per length L, S = mu N L D (R/c)^2 / W = 1 / (pi |F|)
    return 1 / (np.pi * np.hypot(Fc, Fs)), np.degrees(np.arctan2(abs(Fs), abs(Fc)))


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_long_bearing_limit():
    t = RB["inf"]
    for e, S_rb, phi_rb in zip(t["eps"], t["S"], t["phi_deg"]):  # the reference is Raimondi & Boyd's
        S, phi = _long_bearing(e)
        assert_below(abs(S / S_rb - 1), LONG_REFERENCE_RTOL, or_equal=True)
    assert_below(abs(phi / phi_rb - 1), LONG_REFERENCE_RTOL, or_equal=True)
    eps = 0.5
    S_ref, phi_ref = _long_bearing(eps)
    ratios = (4.0, 8.0)
    # The axial grid resolves the end zone (a width ~ D/L of the half length) alike at each L/D.
    films = [rj.FiniteFilm(72, int(4 * x), groove_angle=0.5 * np.pi) for x in ratios]
    out = _static_curves(films, [[x] for x in ratios], [[eps]] * 2)
    dS = np.array([S[0] / S_ref - 1 for S, _ in out])
    dphi = np.array([abs(phi[0] / phi_ref - 1) for _, phi in out])
    assert np.all(dS > 0) and dS[1] < dS[0], dS  # less load than the long bearing, less and less
    order = np.log2(dS[0] / dS[1])
    assert LONG_ORDER_RANGE[0] <= order <= LONG_ORDER_RANGE[1], (order, dS)
    assert_below(dphi, LONG_PHI_RTOL, dphi, or_equal=True)


def test_grid_convergence_order():
    # (L/D, e) of R&B's conditions, refined by 2 in both directions from 24 x 4
    ld, eps = [1.0, 0.5], [0.5, 0.5]
    films = [rj.FiniteFilm(24 * 2**k, 4 * 2**k, groove_angle=0.5 * np.pi) for k in range(3)]
    S = np.array([S for S, _ in _static_curves(films, ld, eps)])
    order = np.log2((S[0] - S[1]) / (S[1] - S[2]))
    assert_below(np.abs(order - 2), ORDER_ATOL, order, or_equal=True)


# ---- derivatives -----------------------------------------------------------------


def test_force_parameter_derivatives_and_vmap(monkeypatch):
    """d(force)/d(D, L, c, mu, groove angle, speed) by jax.jacfwd (through the implicit derivative,
    never the iterations; reverse mode: the threshold gradient below) vs central differences; vmap
    equals the plain call. Small grids solve each active-set step by one dense Cholesky, larger
    ones by block elimination over the axial lines: both give the same derivatives to round-off."""
    from rotorjax._elements import finite_film

    film = rj.FiniteFilm(36, 4, groove_angle=1.0)
    q, v = jnp.array([0.3, -0.5]) * GEOM["c"], jnp.array([0.004, -0.002])

    def force(p):
        f = eqx.tree_at(lambda f: f.groove_angle, film, p[4])
        el = rj.JournalBearing(0, D=p[0], L=p[1], c=p[2], mu=p[3], film=f)
        return el.film_force(q, v, p[5])

    p = np.array([GEOM["D"], 0.04, GEOM["c"], GEOM["mu"], 1.0, SPEED])
    h = 1e-6 * np.abs(p)
    steps = np.concatenate([np.diag(h), -np.diag(h)])

    @jax.jit
    def everything(p, points):  # one program
        return jax.jacfwd(force)(p), jax.vmap(force)(points), force(points[0])

    fwd, F, first = (np.asarray(x) for x in everything(jnp.asarray(p), jnp.asarray(p + steps)))
    fd = ((F[:6] - F[6:]) / (2 * h[:, None])).T
    assert _rel(fwd, fd) <= FD_RTOL, _rel(fwd, fd)
    np.testing.assert_allclose(F[0], first, rtol=1e-13, atol=0)  # vmap's lane is the plain call
    monkeypatch.setattr(finite_film, "DENSE_MAX_UNKNOWNS", 0)  # read when traced: the block solve
    block = np.asarray(jax.jit(jax.jacfwd(force))(jnp.asarray(p)))
    assert _rel(block, fwd) <= 1e-11, _rel(block, fwd)


def test_no_retrace_for_new_values():
    traces = []

    @eqx.filter_jit
    def force(bearing):
        traces.append(1)
        return bearing.film_force(jnp.array([0.2, -0.4]) * 1e-4, jnp.zeros(2), SPEED)

    for L, c, g in ((0.04, 1e-4, 0.5), (0.05, 1.2e-4, 2.0)):
        force(rj.JournalBearing(0, D=0.1, L=L, c=c, mu=0.02, film=rj.FiniteFilm(32, 4, groove_angle=g)))
    assert len(traces) == 1


# ---- rotors in finite-film bearings ----------------------------------------------

RIGID = dict(D=0.05, L=0.025, c=5e-5, mu=0.02)  # L/D = 1/2
M_DISK, RHO, L_SHAFT, D_SHAFT = 5.0, 1e-3, 0.2, 0.05
M_PER_BEARING = M_DISK + 0.5 * RHO * np.pi / 4 * D_SHAFT**2 * L_SHAFT
W_RIGID = M_PER_BEARING * 9.81
SMALL = rj.FiniteFilm(36, 4)  # the rotor tests exercise the logic: a small grid compiles and runs fast
RANGE = (600.0, 3000.0)


def _rigid_rotor(**geometry):
    """test_journal_bearing.py's rigid symmetric rotor in two finite-film bearings."""
    mat = rj.Material(rho=RHO, E=2.1e11, G_s=8.1e10)
    disks = [rj.DiskElement(n, M_DISK, 1e-3, 2e-3) for n in (0, 1)]
    geo = {**RIGID, **geometry}
    bearings = [rj.JournalBearing(n, **geo, load=W_RIGID, film=SMALL, tag=f"journal {n}") for n in (0, 1)]
    shaft = rj.ShaftElement(L_SHAFT, 0.0, D_SHAFT, mat, beta=4e-6)
    return rj.Rotor([shaft], disks, [], nonlinear_elements=bearings)


@pytest.fixture(scope="module")
def linearised():
    """The element's ``(equilibrium, K, C)`` at any speed, one compiled program."""
    el = rj.JournalBearing(0, **RIGID, load=W_RIGID, film=SMALL)
    lin = jax.jit(lambda s: el.linearise(s))

    def at(speed):
        eq, K, C = lin(speed)
        return eq, np.asarray(K), np.asarray(C)

    return at


def test_coefficients_match_central_differences(linearised):
    """The 8 coefficients (autodiff about the equilibrium, through the implicit derivative of
    the complementarity solve) vs central differences of the film force, each point solved anew."""
    el = rj.JournalBearing(0, **RIGID, load=W_RIGID, film=SMALL)
    speed = 25.0
    eq, K, C = linearised(speed)
    assert bool(eq.success) and 0.4 < float(eq.eccentricity) < 0.8
    q0 = np.asarray(eq.position)
    hq, hv = 1e-6 * RIGID["c"], 1e-6 * RIGID["c"] * speed
    steps = np.concatenate([np.eye(2), -np.eye(2)])
    q = np.concatenate([q0 + hq * steps, np.tile(q0, (4, 1))])
    v = np.concatenate([np.zeros((4, 2)), hv * steps])
    F = np.asarray(jax.jit(jax.vmap(lambda q, v: el.film_force(q, v, speed)))(jnp.asarray(q), jnp.asarray(v)))
    Kfd = -(F[:2] - F[2:4]).T / (2 * hq)
    Cfd = -(F[4:6] - F[6:]).T / (2 * hv)
    assert_below(_rel(K, Kfd), FD_RTOL, "K", or_equal=True)
    assert_below(_rel(C, Cfd), FD_RTOL, "C", or_equal=True)


def _growth(linearised, speed):
    _, K, C = linearised(speed)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K / M_PER_BEARING, -C / M_PER_BEARING]])
    lam = np.linalg.eigvals(A)
    return lam[np.argmax(lam.real)]


def test_no_equilibrium_at_rest_is_reported(linearised):
    """A load at zero speed: no film carries it (no equilibrium with e < 1), reported, not NaN."""
    eq, K, _ = linearised(0.0)
    assert eq.result == RESULTS.journal_equilibrium_failed and "static equilibrium was not found" in eq.message()


def test_rigid_rotor_threshold_and_gradient(linearised):
    p = np.array([RIGID["c"], RIGID["L"], RIGID["mu"]])

    def threshold(p):
        res = rj.stability_threshold(_rigid_rotor(c=p[0], L=p[1], mu=p[2]), RANGE)
        return res.speed, res

    value_and_grad = jax.jit(jax.value_and_grad(threshold, has_aux=True))
    (speed, res), grad = value_and_grad(jnp.asarray(p))
    assert res.result == RESULTS.successful
    ref = brentq(lambda w: _growth(linearised, w).real, *RANGE, xtol=1e-12, rtol=1e-15)
    assert_below(abs(float(speed) - ref), THRESHOLD_RTOL * ref, (float(speed), ref), or_equal=True)
    def value(x):  # the same compiled program at the perturbed values (no retrace)
        return float(value_and_grad(jnp.asarray(x))[0][0])

    for k in range(3):
        h = np.zeros(3)
        h[k] = 1e-4 * p[k]
        fd = (value(p + h) - value(p - h)) / (2 * h[k])
        assert_below(abs(float(grad[k]) - fd), GRAD_RTOL * abs(fd), (k, float(grad[k]), fd), or_equal=True)


def test_rigid_rotor_modal(linearised):
    res = rj.modal(_rigid_rotor(), 1500.0, num_modes=4)
    ref = _growth(linearised, 1500.0)
    got = np.asarray(res.evalues)
    assert np.min(np.abs(got - ref)) <= MODAL_RTOL * abs(ref)


def test_time_response_rests_at_equilibrium(linearised):
    """With no unbalance the finite film plus its load holds the rotor at the equilibrium that
    `matrices` linearises about (PDIM's Newton on the finite force, by jax.jacfwd)."""
    rotor = _rigid_rotor()
    speed = 1500.0
    q0 = np.zeros(rotor.ndof)
    pos = np.asarray(linearised(speed)[0].position)
    for n in (0, 1):
        q0[translation_dofs(n)] = pos
    out = rj.time_response(rotor, speed, 0.002, 1e-4, x0=(jnp.asarray(q0), jnp.zeros(rotor.ndof)),
                           solver=rj.PDIM(rtol=1e-12, atol=1e-18, max_iter=30))
    assert bool(out.success)
    assert np.max(np.abs(np.asarray(out.q) - q0)) <= REST_ATOL_PER_C * RIGID["c"]


def test_group_key_separates_grids():
    """Bearings of one film structure share one vectorised equilibrium (the rotor tests above: two
    bearings in one group, each against its own coefficients); another grid, a groove, the short
    film are other groups."""
    from rotorjax._elements.journal_bearing import journal_group_key

    key = journal_group_key(rj.JournalBearing(0, **RIGID, load=W_RIGID, film=SMALL))
    assert key == journal_group_key(rj.JournalBearing(1, **{**RIGID, "c": 6e-5}, load=3.0, film=SMALL))
    others = [rj.FiniteFilm(40, 4), rj.FiniteFilm(36, 4, groove_angle=1.0), rj.FiniteFilm(36, 4, max_iter=9), "short"]
    assert all(journal_group_key(rj.JournalBearing(0, **RIGID, load=W_RIGID, film=f)) != key for f in others)


# ---- the unloaded film, faults, bad input -------------------------------------------


def test_unloaded_film_linearises_by_symmetry():
    """About the centre the film is ``F = M v`` (rotational symmetry); against central differences
    of the film force along both axes there (the short film's closed form has the same shape)."""
    el = rj.JournalBearing(0, **GEOM, L=0.05, film=rj.FiniteFilm(40, 6))
    speed = 1500.0
    h = 1e-3 * GEOM["c"] * speed  # the film is homogeneous in v at the centre: any step

    @jax.jit
    def everything(speed):
        F = jax.vmap(lambda v: el.film_force(jnp.zeros(2), v, speed))(h * jnp.eye(2))
        return el.matrices(speed), F

    (K, C, M), F = everything(speed)
    Cfd = -np.asarray(F).T / h
    assert _rel(C, Cfd) <= 1e-10 and np.all(np.asarray(M) == 0)
    assert np.allclose(np.asarray(C), np.asarray(C)[0, 0] * np.eye(2), rtol=0, atol=1e-12 * abs(float(C[0, 0])))
    turn = np.array([[0.0, -1.0], [1.0, 0.0]])
    np.testing.assert_allclose(K, -0.5 * speed * np.asarray(C) @ turn, rtol=1e-14)
    grooved = rj.JournalBearing(0, **GEOM, L=0.05, film=rj.FiniteFilm(48, 6, groove_angle=1.0))
    raises_naming(lambda: grooved.matrices(speed), "groove_angle=1.0", "no linearisation about the centre",
                  "give the bearing its load")


def test_film_not_converged_is_reported():
    el = rj.JournalBearing(0, **GEOM, L=0.05, load=4000.0, film=rj.FiniteFilm(32, 4, max_iter=1))
    speed = 2000 * np.pi / 30

    @jax.jit
    def everything(speed):
        return el.linearise(speed)[0], el.film_force(jnp.array([0.0, -0.5]) * GEOM["c"], jnp.zeros(2), speed)

    eq, F = everything(speed)
    assert eq.result == RESULTS.journal_film_not_converged  # `matrices` raises it (throw_if_failed)
    assert "FiniteFilm.max_iter" in eq.message()
    assert np.all(np.isnan(np.asarray(F)))  # NaN, not a wrong force


@pytest.mark.parametrize("kwargs, words", [
    (dict(n_theta=8), ("FiniteFilm.n_theta=8", "too coarse", ">= 16")),
    (dict(n_theta=72.0), ("FiniteFilm.n_theta=72.0", "an integer >= 16")),
    (dict(n_theta=True), ("FiniteFilm.n_theta=True", "an integer")),
    (dict(n_z=1), ("FiniteFilm.n_z=1", "too coarse", ">= 2", "half length")),
    (dict(cavitation="elrod_adams"), ("FiniteFilm.cavitation='elrod_adams'", "swift_stieber", "not implemented")),
    (dict(groove_angle=float("nan")), ("FiniteFilm.groove_angle=nan", "finite")),
    (dict(max_iter=0), ("FiniteFilm.max_iter=0", ">= 1")),
], ids=["coarse", "float", "bool", "n_z", "cavitation", "groove", "max_iter"])
def test_bad_film(kwargs, words):
    raises_naming(lambda: rj.FiniteFilm(**kwargs), *words)


def test_bad_film_option():
    raises_naming(lambda: rj.JournalBearing(0, **GEOM, L=0.05, film="long"), "JournalBearing.film='long'",
                  "\"short\"", "FiniteFilm")


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_load_round_trip(tmp_path, suffix):
    elements = [rj.JournalBearing(0, **RIGID, load=W_RIGID, film=rj.FiniteFilm(40, 6, groove_angle=1.5, max_iter=20)),
                rj.JournalBearing(1, **RIGID, film=SMALL), rj.JournalBearing(1, **RIGID),
                rj.JournalBearing(0, **RIGID, film=rj.FiniteFilm(20, 3, cavitation="half_sommerfeld", groove_angle=0))]
    base = _rigid_rotor()
    rotor = rj.Rotor(base.shaft_elements, base.disk_elements, [], nonlinear_elements=elements)
    path = tmp_path / f"rotor{suffix}"
    rj.save(rotor, path)
    loaded = rj.load(path)
    assert jax.tree_util.tree_structure(loaded) == jax.tree_util.tree_structure(rotor)
    for x, y in zip(jax.tree_util.tree_leaves(loaded), jax.tree_util.tree_leaves(rotor), strict=True):
        assert np.asarray(x).tobytes() == np.asarray(y).tobytes()
    films = [e.film for e in loaded.nonlinear_elements]
    assert (films[0].n_theta, films[0].n_z, films[0].max_iter) == (40, 6, 20) and films[2] is None
    assert films[1].groove_angle is None and (films[1].n_theta, films[1].n_z) == (36, 4)
    assert [f.cavitation for f in films if f is not None] == ["swift_stieber"] * 2 + ["half_sommerfeld"]


def test_model_file_bad_film(tmp_path):
    path = tmp_path / "r.toml"
    rj.save(rj.Rotor(_rigid_rotor().shaft_elements, [], [], nonlinear_elements=[
        rj.JournalBearing(0, **RIGID, film=SMALL)]), path)
    text = path.read_text().replace("n_theta = 36", "n_theta = 6", 1)
    assert text != path.read_text()
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raises_naming(lambda: rj.load(path), "nonlinear[0]", "FiniteFilm.n_theta=6", ">= 16")
