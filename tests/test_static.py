"""`rj.static`: a rotor's static equilibrium under gravity and static loads.

References: the Euler–Bernoulli beam's closed forms (simply supported: Roark's Formulas for
Stress and Strain, Table 8.1 cases 1e and 2e; continuous over three supports: the three-moment
equation, reactions 3/8, 10/8, 3/8 of one span's load); the short (Ocvirk) bearing's closed-form
equilibrium (Childs 1993 ch. 3) for a symmetric rotor; for a flexible shaft on three journal
bearings (statically indeterminate) a second method: SciPy's root finder on the equations written
here with the closed-form short-bearing static force instead of the library's quadrature.
"""

import numpy as np
import pytest
import scipy.optimize

import rotorjax as rj
import jax
import jax.numpy as jnp
from rotorjax._elements.journal_bearing import ocvirk_eccentricity
from margins import assert_below

G = 9.80665  # standard gravity, rj.static's default
RHO, E = 7810.0, 211e9
STEEL = rj.Material(rho=RHO, E=E, G_s=81.2e9)
D_SHAFT, SPAN, N_EL = 0.05, 1.0, 8
A = np.pi * D_SHAFT**2 / 4
EI = E * np.pi * D_SHAFT**4 / 64
W_LINE = RHO * A * G  # weight per unit length, N/m


def _beam(n_el=N_EL, length=SPAN, eta_h=0.0):
    """A slender Euler–Bernoulli shaft (no shear, no rotary inertia: the closed forms' beam)."""
    return [rj.ShaftElement(L=length / n_el, idl=0.0, odl=D_SHAFT, material=STEEL, shear_effects=False,
                            rotary_inertia=False, eta_h=eta_h) for _ in range(n_el)]


def _rigid_supports(nodes, k=1e13):
    return [rj.BearingElement(n, kxx=k, cxx=0.0) for n in nodes]


def test_simply_supported_beam_sags_as_the_closed_form():
    """Mid-span sag of a uniform load plus a central point load (a massive disk), on stiff
    supports whose own deflection is added: nodal values of the Hermite element are exact, so
    1e-9 relative (round-off of a 36-DOF solve)."""
    k, m = 1e9, 30.0
    rotor = rj.Rotor(_beam(), [rj.DiskElement(N_EL // 2, m=m, Id=0.0, Ip=0.0)], _rigid_supports((0, N_EL), k))
    res = rj.static(rotor, 100.0)
    P = m * G
    sag = 5 * W_LINE * SPAN**4 / (384 * EI) + P * SPAN**3 / (48 * EI) + (W_LINE * SPAN + P) / (2 * k)
    x, y = res.node(N_EL // 2)[:2]
    assert float(y) == pytest.approx(-sag, rel=1e-9)
    assert_below(abs(float(x)), 1e-12 * sag)
    # the supports carry the weight, half each, as loads along -y (what a bearing's `load` means)
    np.testing.assert_allclose(np.asarray(res.support_loads), [[0, -(W_LINE * SPAN + P) / 2]] * 2,
                               rtol=1e-10, atol=1e-9)
    assert res.support_nodes == (0, N_EL)
    # a user's static load alone (no gravity): the point-load closed form, sideways
    x, y = rj.static(rotor, 100.0, gravity=0.0, loads={N_EL // 2: (P, 0.0)}).node(N_EL // 2)[:2]
    assert float(x) == pytest.approx(P * SPAN**3 / (48 * EI) + P / (2 * k), rel=1e-9)


def test_hysteretic_damping_turns_the_sag_in_the_spin_direction():
    """A spinning shaft with a hysteretic loss angle g (eta = tan g): the complex stiffness
    ``k e^{i g}`` of a deflection fixed in space (seen backwards in the rotating frame) turns
    the sag by g towards the spin (from -y towards +x) at the same magnitude; at rest there is
    no cyclic strain and no turn. Stiff supports (1e13 N/m) leave 1e-7 of the sag."""
    eta = 0.2
    rotor = rj.Rotor(_beam(eta_h=eta), (), _rigid_supports((0, N_EL)))
    sag = 5 * W_LINE * SPAN**4 / (384 * EI)
    x, y = rj.static(rotor, 300.0).node(N_EL // 2)[:2]
    assert float(jnp.hypot(x, y)) == pytest.approx(sag, rel=1e-6)
    assert float(jnp.arctan2(x, -y)) == pytest.approx(np.arctan(eta), rel=1e-6)
    x0, y0 = rj.static(rotor, 0.0).node(N_EL // 2)[:2]
    assert float(-y0) == pytest.approx(sag / np.cos(np.arctan(eta)), rel=1e-6)  # cos(g) K only
    assert_below(abs(float(x0)), 1e-9 * sag)


def test_three_supports_share_the_load_as_the_three_moment_equation():
    """Statically indeterminate: a uniform beam continuous over three equally spaced stiff
    supports carries 3/8, 10/8 and 3/8 of one span's weight (1e-6: the supports' 1e13 N/m
    compliance against the beam's)."""
    rotor = rj.Rotor(_beam(2 * N_EL, 2 * SPAN), (), _rigid_supports((0, N_EL, 2 * N_EL)))
    loads = -np.asarray(rj.static(rotor, 50.0).support_loads)[:, 1]
    np.testing.assert_allclose(loads / (W_LINE * SPAN), [3 / 8, 10 / 8, 3 / 8], rtol=1e-6)


# ---- journal bearings ------------------------------------------------------------------------

JB = dict(D=0.05, L=0.02, mu=0.02)
C0 = 60e-6


def _journal_rotor(c=C0, nodes=(0, N_EL), n_el=N_EL, disk_mass=20.0):
    shaft = [rj.ShaftElement(L=0.6 / n_el, idl=0.0, odl=D_SHAFT, material=STEEL) for _ in range(n_el)]
    disks = [rj.DiskElement(n_el // 2, m=disk_mass, Id=0.1, Ip=0.2)]
    return rj.Rotor(shaft, disks, nonlinear_elements=[rj.JournalBearing(n, c=c, **JB) for n in nodes])


def test_symmetric_rotor_journals_sit_at_the_ocvirk_equilibrium():
    """Two equal short journal bearings under a symmetric rotor carry half its weight each, and
    each journal sits where the closed form puts it: e from the Ocvirk number, the attitude
    angle arctan(pi sqrt(1 - e^2) / (4 e)) in the spin direction (1e-10: the 256-node
    quadrature against the closed form is at round-off, module docstring)."""
    rotor, speed = _journal_rotor(), 300.0
    res = rj.static(rotor, speed)
    W = float(rotor.m) * G / 2
    s_s = JB["mu"] * speed * JB["D"] * JB["L"] ** 3 / (8 * C0**2 * W)
    e = float(ocvirk_eccentricity(s_s))
    for j in res.journals:
        assert float(j.eccentricity) == pytest.approx(e, rel=1e-10)
        assert float(j.attitude_angle) == pytest.approx(np.arctan2(np.pi * np.sqrt(1 - e**2), 4 * e), rel=1e-10)
        assert float(j.min_film_thickness) == pytest.approx(C0 * (1 - e), rel=1e-9)
        np.testing.assert_allclose(np.asarray(j.load), [0.0, -W], atol=1e-9 * W)
        assert float(j.position[0]) > 0  # turned from the load (-y) towards +x: the spin direction
    # `loaded` hands those loads to the journals: their own equilibria are then the rotor's
    loaded = res.loaded(rotor)
    for b, j in zip(loaded.nonlinear_elements, res.journals):
        np.testing.assert_allclose(np.asarray(b.equilibrium(speed).position), np.asarray(j.position),
                                   rtol=1e-9, atol=1e-9 * C0)
    assert rj.modal(loaded, speed, num_modes=4).wn.shape == (4,)


def _short_static_force(q, speed, c):
    """The short bearing's static film force (module docstring of journal_bearing.py), NumPy."""
    r = np.hypot(*q)
    e, er = r / c, q / r
    et = np.array([-er[1], er[0]])
    k = JB["mu"] * speed * 0.5 * JB["D"] * JB["L"] ** 3 / c**2
    Fr = -k * e**2 / (1 - e**2) ** 2
    Ft = 0.25 * np.pi * k * e / (1 - e**2) ** 1.5
    return Fr * er + Ft * et


def test_three_journal_bearings_agree_with_an_independent_root_find():
    """A flexible shaft on three journal bearings (statically indeterminate, the middle one
    loaded by the disk): the library's Newton against SciPy's `root` on the same equations
    with the closed-form film force (1e-8 relative in the journal positions: both at their
    solvers' tolerance, the quadrature at round-off)."""
    nodes = (0, N_EL // 2, N_EL)
    rotor, speed = _journal_rotor(nodes=nodes), 250.0
    res = rj.static(rotor, speed)
    sm = rj.assemble(rotor, speed, include_seals=False)
    K = np.asarray(sm.stiffness(-1.0))
    g = np.zeros(rotor.ndof)
    g[1::4] = -G
    F = np.asarray(sm.M) @ g
    journal = np.concatenate([[4 * n, 4 * n + 1] for n in nodes])

    def residual(q):
        f = np.zeros_like(q)
        for n in nodes:
            f[4 * n:4 * n + 2] += _short_static_force(q[4 * n:4 * n + 2], speed, C0)
        return (K @ q - f - F) / np.abs(F).max()

    ref = scipy.optimize.root(residual, np.asarray(res.displacement) * 0.9, method="hybr", tol=1e-14)
    assert ref.success
    np.testing.assert_allclose(np.asarray(res.displacement)[journal], ref.x[journal], rtol=1e-8, atol=1e-8 * C0)
    loads = np.asarray(res.support_loads)
    np.testing.assert_allclose(loads.sum(axis=0), [0.0, -float(rotor.m) * G], rtol=1e-10, atol=1e-9)
    assert loads[1, 1] < loads[0, 1]  # the middle bearing carries more than the ends


def test_journal_eccentricity_gradient_matches_central_differences():
    """d e / d c of the middle journal of the indeterminate rotor by the implicit function
    theorem against a central difference (h = 1e-3 c: truncation ~1e-7, so 1e-6)."""
    nodes = (0, N_EL // 2, N_EL)

    def e_mid(c):
        return rj.static(_journal_rotor(c, nodes), 250.0).journals[1].eccentricity

    g = float(jax.grad(e_mid)(C0))
    h = 1e-3 * C0
    fd = (float(e_mid(C0 + h)) - float(e_mid(C0 - h))) / (2 * h)
    np.testing.assert_allclose(g, fd, rtol=1e-6)


def test_failures_are_reported():
    """At rest a journal bearing carries nothing, so a rotor on journal bearings alone has no
    equilibrium: reported, never a silent NaN; bad input names the field."""
    rotor = _journal_rotor()
    with pytest.raises(RuntimeError, match="static equilibrium was not found"):
        rj.static(rotor, 0.0)
    res = rj.static(rotor, 0.0, throw=False)
    assert not bool(res.success) and "support the rotor" in res.message()
    with pytest.raises(ValueError, match="static: gravity"):
        rj.static(rotor, 300.0, gravity=float("nan"))
    with pytest.raises(ValueError, match=r"static: loads\[99\] is out of range"):
        rj.static(rotor, 300.0, loads={99: (0.0, 1.0)})
    with pytest.raises(ValueError, match="static: max_iter"):
        rj.static(rotor, 300.0, max_iter=0)


def test_time_response_rests_at_and_settles_to_the_static_equilibrium():
    """Gravity in the time domain (a second method for `rj.static`): started at the static
    equilibrium the rotor stays there (1e-12 of the deflection: round-off of 2 500 steps), PDIM
    equals the monolithic Newmark–Newton solve (1e-9, the bound of every nonlinear law), and
    dropped from the centre it settles onto the same equilibrium (1e-6 after 0.3 s: the
    journals' film damping decays the drop to ~7e-8 at the drop's 4e-5 s step, 2e-8 at 2e-5;
    Newmark's fixed point is the static equilibrium at any step)."""
    rotor, speed = _journal_rotor(), 300.0
    q_static = np.asarray(rj.static(rotor, speed).displacement)
    scale = np.abs(q_static).max()
    rest = rj.time_response(rotor, speed, 0.05, 2e-5, x0="static", gravity=G)
    np.testing.assert_allclose(np.asarray(rest.q), np.broadcast_to(q_static, rest.q.shape), atol=1e-12 * scale)
    mono = rj.time_response(rotor, speed, 0.05, 2e-5, x0="static", gravity=G, solver=rj.MonolithicNewmark())
    np.testing.assert_allclose(np.asarray(mono.q), np.asarray(rest.q), atol=1e-9 * scale)
    drop = rj.time_response(rotor, speed, 0.3, 4e-5, gravity=G, save_every=250)
    np.testing.assert_allclose(np.asarray(drop.q[-1]), q_static, atol=1e-6 * scale)
    assert np.abs(np.asarray(drop.q[1]) - q_static).max() > 0.1 * scale  # it did fall
    loaded = rj.Rotor(rotor.shaft_elements, rotor.disk_elements,
                      nonlinear_elements=[rj.JournalBearing(0, c=C0, load=100.0, **JB)])
    with pytest.raises(ValueError, match=r"time_response: JournalBearing\(n=0\) applies its own load"):
        rj.time_response(loaded, speed, 0.01, 1e-4, gravity=G)
