"""A flexible rotor in two loaded journal bearings through the public analyses (issue 24).

One small rotor (4 shaft elements, a disk between two short `JournalBearing`s whose loads come
from `rj.static`), so one compiled structure per analysis. Each analysis is checked against a
second path that does not go through it: `campbell` against `modal` at each speed, a critical
speed against the definition (a forward mode whose damped frequency equals the speed), the
unbalance and frequency responses against direct complex solves of the assembled matrices, `rj.sweep`
against a Python loop, and the sensitivities of a natural frequency to the bearing's clearance
against a central difference; `rj.calibrate` recovers a known clearance. The threshold, the
periodic analyses (shooting, Floquet, the onset, harmonic balance, continuation,
`bifurcation_speed`, `hopf`), PDIM and model files with journal bearings are checked in
`tests/test_journal_bearing.py`, the static equilibrium in `tests/test_static.py`.
"""

import equinox as eqx
import jax
import numpy as np
import pytest

import rotorjax as rj
import jax.numpy as jnp
from margins import assert_below

STEEL = rj.Material(rho=7810.0, E=211e9, G_s=81.2e9)
SPEED = 400.0


def _with_clearance(rotor, c):
    """`rotor` with both journals' clearance `c` (their loads, from `rj.static`, do not depend on
    it on two bearings)."""
    return eqx.tree_at(lambda r: (r.nonlinear_elements[0].c, r.nonlinear_elements[1].c), rotor, (c, c))


def _free(c=80e-6, L=0.025):
    """The rotor with unloaded journals, as `rj.static` takes it."""
    shaft = [rj.ShaftElement(L=0.15, idl=0.0, odl=0.05, material=STEEL) for _ in range(4)]
    disks = [rj.DiskElement(2, m=25.0, Id=0.12, Ip=0.22)]
    bearings = [rj.JournalBearing(n, D=0.05, L=L, c=c, mu=0.015, tag=f"journal {n}") for n in (0, 4)]
    return rj.Rotor(shaft, disks, nonlinear_elements=bearings)


def _rotor(c=80e-6, L=0.025):
    free = _free(c, L)
    return rj.static(free, SPEED).loaded(free)


@pytest.fixture(scope="module")
def rotor():
    return _rotor()


def test_campbell_equals_modal_at_each_speed(rotor):
    """The Campbell diagram's columns are the modal analyses at its speeds (1e-10; both the
    journals' linearisation about their equilibria at each speed)."""
    speeds = jnp.array([200.0, 400.0, 600.0])
    camp = rj.campbell(rotor, speeds, num_modes=4)
    for i, s in enumerate(speeds):
        m = rj.modal(rotor, s, num_modes=4)
        np.testing.assert_allclose(np.asarray(camp.wd[i]), np.asarray(m.wd), rtol=1e-10)
        np.testing.assert_allclose(np.asarray(camp.log_dec[i]), np.asarray(m.log_dec), rtol=1e-8, atol=1e-10)


def test_critical_speed_is_where_a_forward_mode_meets_the_speed(rotor):
    """The first bending mode's critical speed ``w_c``: a mode of the rotor at ``w_c`` has
    damped frequency ``w_c`` (1e-7 relative: the search's rtol 1e-10, the mode's matching).
    The two lowest modes are the journals' whirl (``wd`` near half the speed): they never meet
    the speed line, and the search says so instead of returning a speed."""
    crit = rj.critical_speeds(rotor, 3)
    assert not bool(crit.converged[0]) and bool(crit.converged[2])
    wc = float(crit.speed[2])
    m = rj.modal(rotor, wc, num_modes=8)
    assert_below(np.min(np.abs(np.asarray(m.wd) - wc)) / wc, 1e-7)
    assert 0.4 < float(rj.modal(rotor, 700.0, num_modes=4).wd[0]) / 700.0 < 0.6


def test_unbalance_response_equals_a_direct_solve(rotor):
    """At each speed the synchronous response solves ``(K_s + i w C(w) - w^2 M) q = F`` with
    the journals' coefficients at ``w`` (NumPy solve of `rj.assemble`'s matrices; 1e-9)."""
    unb = [rj.Unbalance(2, 1e-4)]
    speeds = jnp.array([300.0, 500.0])
    resp = rj.unbalance_response(rotor, speeds, unbalance=unb)
    for i, w in enumerate(np.asarray(speeds)):
        sm = rj.assemble(rotor, w)
        A = (np.asarray(sm.stiffness(-1.0)) + 1j * w * np.asarray(sm.damping()) - w**2 * np.asarray(sm.M))
        F = np.zeros(rotor.ndof, complex)
        F[8], F[9] = 1e-4 * w**2, -1j * 1e-4 * w**2  # forward: Fy a quarter period behind Fx
        q = np.linalg.solve(A, F)
        np.testing.assert_allclose(np.asarray(resp.response[i]), q, rtol=1e-9, atol=1e-9 * np.abs(q).max())


def test_frequency_response_equals_a_direct_solve(rotor):
    """The receptance at the disk, x to x, with the journals linearised at each speed: the same
    dynamic stiffness solved for a unit force at a fixed excitation frequency (1e-9)."""
    speeds, f = jnp.array([300.0, 500.0]), 350.0
    frf = rj.frequency_response(rotor, speeds, [(2, "x")], [(2, "x")], frequencies=jnp.full(2, f))
    for i, w in enumerate(np.asarray(speeds)):
        sm = rj.assemble(rotor, w)
        A = (np.asarray(sm.stiffness(-1.0)) + 1j * f * np.asarray(sm.damping()) - f**2 * np.asarray(sm.M))
        q = np.linalg.solve(A, np.eye(rotor.ndof)[:, 8])
        np.testing.assert_allclose(complex(frf.response[i, 0, 0]), q[8], rtol=1e-9)


def test_known_speed_analyses_check_the_journals_first_and_are_kept(rotor):
    """`modal` (as `campbell` and `unbalance_response`) checks the journals' equilibria at its
    concrete speed before the compiled program (`check_journals_here`), so the program holds no
    host callback and is kept (exported; a new process would load it): the same numbers as the
    program that checks inside, the core inlined into a user's own `jax.jit` (1e-12: two
    compilations of one computation). A speed without an equilibrium raises before the program,
    naming the analysis, the speed and the bearing."""
    from rotorjax._infra import kept

    before = dict(kept.counts)
    m = rj.modal(rotor, 450.0, num_modes=3)  # a structure of its own here (num_modes): counted once
    assert kept.counts["built"] + kept.counts["loaded"] == before["built"] + before["loaded"] + 1, kept.counts
    assert kept.counts["not_kept"] == before["not_kept"]
    inlined = jax.jit(lambda r: rj.modal(r, 450.0, num_modes=3).evalues)(rotor)
    np.testing.assert_allclose(np.asarray(m.evalues), np.asarray(inlined), rtol=1e-12)
    with pytest.raises(RuntimeError, match=r"modal at 0.0 rad/s: journal bearing 'journal 0': a journal "
                                           r"bearing's static equilibrium was not found"):
        rj.modal(rotor, 0.0, num_modes=3)


def test_sweep_equals_a_loop_and_sensitivities_rank_the_bearing():
    """`rj.sweep` over the clearance equals a loop of plain calls (1e-12), and the
    sensitivities of the first natural frequency name the journals' geometry, their
    derivative equal to a central difference in ``c`` (1e-5)."""
    cs = jnp.array([60e-6, 80e-6, 100e-6])
    base = _rotor()

    def wn1(c):
        return rj.modal(_with_clearance(base, c), SPEED, num_modes=4).wn[0]

    swept = rj.sweep(lambda d: wn1(d["c"]), {"c": cs}, progress=False)
    looped = np.array([float(wn1(c)) for c in cs])
    np.testing.assert_allclose(np.asarray(swept.values), looped, rtol=1e-12)

    sens = rj.sensitivities(lambda r: rj.modal(r, SPEED, num_modes=4).wn[0], base, "wn1")
    names = list(sens.names)
    assert {"nonlinear[0].c", "nonlinear[0].L", "nonlinear[0].D", "nonlinear[0].mu"} <= set(names)
    h = 1e-4 * 80e-6
    fd = (float(wn1(80e-6 + h)) - float(wn1(80e-6 - h))) / (2 * h)
    # both journals share c in the loop; the table has one row per journal
    total = sens["nonlinear[0].c"][0] + sens["nonlinear[1].c"][0]
    assert float(total) == pytest.approx(fd, rel=1e-5)


def test_calibrate_recovers_the_clearance():
    """`rj.calibrate` fits the journals' clearance to a natural frequency computed at a known
    one (70 um, from 90 um; 1e-8 relative: an exact target, Levenberg–Marquardt to ftol)."""
    base = _rotor()

    def build(p, condition):
        del condition
        return _with_clearance(base, p["c"])

    target = float(rj.modal(build({"c": jnp.asarray(70e-6)}, None), SPEED, num_modes=4).wn[0])
    cal = rj.calibrate(build, {"c": 90e-6}, [rj.Target(rj.NaturalFrequency(0, speed=SPEED), target, sigma=0.1,
                                                       condition=1.0)], bounds={"c": (30e-6, 150e-6)})
    np.testing.assert_allclose(cal.params["c"], 70e-6, rtol=1e-8)


def test_tabulated_coefficients_give_the_same_modes(rotor):
    """`JournalBearing.tabulate` at three speeds: a rotor on those `BearingElement` tables has,
    at a tabulated speed, the modes of the rotor on the journals (1e-10: the same coefficients,
    through the table's interpolation at a node of it); a speed without an equilibrium is named."""
    speeds = jnp.array([200.0, 400.0, 600.0])
    tables = [b.tabulate(speeds) for b in rotor.nonlinear_elements]
    tabulated = rj.Rotor(rotor.shaft_elements, rotor.disk_elements, tables)
    ref, got = rj.modal(rotor, 400.0, num_modes=4), rj.modal(tabulated, 400.0, num_modes=4)
    np.testing.assert_allclose(np.asarray(got.evalues), np.asarray(ref.evalues), rtol=1e-10)
    with pytest.raises(RuntimeError, match=r"no equilibrium at speeds \[0.0\]"):
        rotor.nonlinear_elements[0].tabulate(jnp.array([0.0, 100.0]))


def _assert_identical(a, b):
    """Same tree structure and every leaf equal bit for bit."""
    assert jax.tree_util.tree_structure(a) == jax.tree_util.tree_structure(b)
    for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b), strict=True):
        assert np.asarray(x).dtype == np.asarray(y).dtype and np.asarray(x).tobytes() == np.asarray(y).tobytes()


def test_model_file_round_trip_gives_the_same_static(rotor, tmp_path):
    """Saved and loaded (TOML and JSON), the rotor comes back leaf by leaf, with unloaded journals
    and with the loads `rj.static` gave them, and `rj.static` of the loaded rotor is the
    original's bit for bit (the program the fixture compiled: the same structure). Every
    JournalBearing and FiniteFilm field round-trips in tests/test_journal_bearing.py and
    tests/test_finite_film.py (``test_save_load_round_trip``)."""
    free = _free()
    before = rj.static(free, SPEED)
    for suffix in (".toml", ".json"):
        path = tmp_path / f"r{suffix}"
        rj.save(rotor, path)
        _assert_identical(rj.load(path), rotor)
        rj.save(free, path)
        loaded = rj.load(path)
        _assert_identical(loaded, free)
        _assert_identical(rj.static(loaded, SPEED), before)
