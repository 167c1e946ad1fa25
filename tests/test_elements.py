"""Element matrices, shear coefficients, input validation, tabulated supports.

Sources:
- Element matrices: REFERENCE.md §1.4, the ROSS element test values
  (petrobras/ross ``ross/tests/test_shaft_element.py``, commit 631a249) for a
  0.25 m, Ø50 mm steel element (E = 211 GPa, G = 81.2 GPa, rho = 7810 kg/m^3,
  Cowper kappa, Phi = 0.08795566), Timoshenko and Euler–Bernoulli; the matrix
  forms are Nelson, J. Mech. Des. 102 (1980) 793–803 in the ROSS / Friswell et
  al., *Dynamics of Rotating Machines* (CUP 2010) DOF order (REFERENCE.md §1.3).
- Shear coefficients of a hollow circle (REFERENCE.md §1.2): Cowper,
  J. Appl. Mech. 33 (1966) 335–340; Hutchinson, J. Appl. Mech. 68 (2001)
  87–92 (solid circle 6(1+nu)^2/(7+12nu+4nu^2), N.G. Stephen's Discussion,
  J. Appl. Mech. 68 (2001) 959); reference values at nu = 0.3 [own].
- Disk from geometry (REFERENCE.md §1.3 and §6.2, Friswell et al. 2010
  Ex. 5.9.1 as redone in ROSS ``docs/user_guide/example_3.ipynb``).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax._elements.shaft import shear_coefficient
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# Literature values are compared to half a unit of their last printed digit
# (the rounding of the printed table itself), computed per entry from the string.
PRINTED_HALF_UNIT = 0.5
# Phi = 0.08795566 in REFERENCE §1.4 is truncated, not rounded (the exact value
# is 0.0879556650...), so it gets one full unit of its last digit.
TRUNCATED_UNIT = 1.0
# Symmetry / skew-symmetry of matrices built from the same float64 entries:
# exact up to the einsum summation order, i.e. a few ulp of the largest entry.
STRUCTURE_RTOL = 1e-14
# jnp.interp vs np.interp on the same table: one multiply-add, a few ulp.
INTERP_RTOL = 1e-13
# Closed-form algebra (Hutchinson r = 0 limit, kappa recovered from K): the
# same float64 expressions reordered, ~10 ulp of the O(10) intermediate terms.
ALGEBRA_RTOL = 1e-12

L, OD = 0.25, 0.05
# Local DOF indices (x1, y1, alpha1, beta1, x2, y2, alpha2, beta2).
X1, A1, B1, A2, B2 = 0, 2, 3, 6, 7


def _printed(value: str, unit=PRINTED_HALF_UNIT):
    """(value, `unit` times one unit in its last printed digit)."""
    decimals = len(value.split(".")[1]) if "." in value else 0
    return float(value), unit * 10.0**-decimals


def _assert_printed(actual, printed, scale=1.0, unit=PRINTED_HALF_UNIT):
    for a, p in zip(np.atleast_1d(actual), np.atleast_1d(printed)):
        v, tol = _printed(p, unit)
        assert_below(abs(a * scale - v), tol, f"{a * scale!r} vs printed {p}", or_equal=True)


@pytest.fixture(scope="module")
def timoshenko(steel):
    return rj.ShaftElement(L, 0.0, OD, steel).matrices()


@pytest.fixture(scope="module")
def euler_bernoulli(steel):
    return rj.ShaftElement(L, 0.0, OD, steel, shear_effects=False, rotary_inertia=False).matrices()


# ---- element matrices vs ROSS test values (REFERENCE §1.4) -----------------


def test_timoshenko_mass(timoshenko):
    M = np.asarray(timoshenko["M"])
    _assert_printed(M[X1], ["1.42051", "0", "0", "0.04932", "0.49635", "0", "0", "-0.03055"])
    _assert_printed([M[A1, A1], M[B1, B1], M[A1, A2]], ["0.00231", "0.00231", "-0.00178"])


def test_timoshenko_stiffness(timoshenko):
    K = np.asarray(timoshenko["K"])
    _assert_printed(K[X1], ["4.56964", "0", "0", "0.57121", "-4.56964", "0", "0", "0.57121"], 1e-7)
    _assert_printed([K[B1, B1], K[B1, B2]], ["0.09729", "0.04551"], 1e-7)


def test_timoshenko_gyroscopic(timoshenko):
    G = np.asarray(timoshenko["G"])
    _assert_printed(G[X1], ["0", "19.43344", "-0.22681", "0", "0", "-19.43344", "-0.22681", "0"], 1e3)
    _assert_printed([G[A1, B1], G[A1, B2]], ["0.1524", "-0.04727"], 1e3)


def test_euler_bernoulli_mass_and_stiffness(euler_bernoulli):
    _assert_printed(np.asarray(euler_bernoulli["M"])[X1],
                    ["1.42395", "0", "0", "0.0502", "0.49291", "0", "0", "-0.02967"])
    _assert_printed(np.asarray(euler_bernoulli["K"])[X1],
                    ["4.97157", "0", "0", "0.62145", "-4.97157", "0", "0", "0.62145"], 1e-7)


def test_shear_parameter(steel, timoshenko):
    """Phi = 0.08795566 (REFERENCE §1.4), recovered from K[beta1, beta1] = EI (4+Phi)/((1+Phi) L)."""
    EI = float(steel.E) * np.pi * OD**4 / 64
    q = float(timoshenko["K"][B1, B1]) * L / EI
    _assert_printed((4 - q) / (q - 1), "0.08795566", unit=TRUNCATED_UNIT)


@pytest.mark.parametrize("name", ["M", "K", "C_v"])
def test_symmetric_element_matrices(steel, name):
    el = rj.ShaftElement(L, 0.01, OD, steel, eta_v=100.0, eta_h=0.01).matrices()
    X = np.asarray(el[name])
    np.testing.assert_allclose(X, X.T, rtol=0, atol=STRUCTURE_RTOL * np.abs(X).max())


@pytest.mark.parametrize("name", ["G", "K_v", "K_h"])
def test_skew_element_matrices(steel, name):
    el = rj.ShaftElement(L, 0.01, OD, steel, eta_v=100.0, eta_h=0.01).matrices()
    X = np.asarray(el[name])
    assert np.abs(X).max() > 0
    np.testing.assert_allclose(X, -X.T, rtol=0, atol=STRUCTURE_RTOL * np.abs(X).max())


def test_assembled_matrix_structure(rotor_example):
    sm = rj.assemble(rotor_example, 100.0)
    for X in (sm.M, sm.K):
        X = np.asarray(X)
        np.testing.assert_allclose(X, X.T, rtol=0, atol=STRUCTURE_RTOL * np.abs(X).max())
    G = np.asarray(sm.G)
    np.testing.assert_allclose(G, -G.T, rtol=0, atol=STRUCTURE_RTOL * np.abs(G).max())
    assert np.all(np.linalg.eigvalsh(np.asarray(sm.M)) > 0)


def test_disk_matrices_and_geometry(steel):
    """Friswell Ex. 5.9.1 disks (REFERENCE §6.2), bore 0.05 m, 0.07 m thick."""
    for o_d, printed in ((0.28, ["32.5897", "0.178089", "0.329564"]),
                         (0.35, ["51.5253", "0.423581", "0.805082"])):
        d = rj.DiskElement.from_geometry(0, steel, 0.07, 0.05, o_d)
        _assert_printed([float(d.m), float(d.Id), float(d.Ip)], printed)
        M, G = (np.asarray(a) for a in d.matrices())
        np.testing.assert_array_equal(M, np.diag([d.m, d.m, d.Id, d.Id]))
        expected_G = np.zeros((4, 4))
        expected_G[2, 3], expected_G[3, 2] = d.Ip, -d.Ip   # G[alpha, beta] = +Ip (ROSS sign)
        np.testing.assert_array_equal(G, expected_G)


def test_disk_mass_proportional_damping(steel, tmp_path):
    """``DiskElement(alpha=)`` adds ``alpha diag(m, m, Id, Id)`` to C at its node and
    nothing else (the disks' part of ROSS 3's rotor-level Rayleigh damping); a zero
    stores no leaf, so an undamped disk's tree is unchanged. Exact: one product."""
    shafts = [rj.ShaftElement(0.25, 0.0, 0.05, steel) for _ in range(2)]
    plain = rj.Rotor(shafts, [rj.DiskElement(1, 30.0, 0.2, 0.35)])
    damped = rj.Rotor(shafts, [rj.DiskElement(1, 30.0, 0.2, 0.35, alpha=4.0)])
    assert plain.disk_elements[0].alpha is None and len(jax.tree_util.tree_leaves(plain.disk_elements[0])) == 3
    a, b = rj.assemble(plain, 100.0), rj.assemble(damped, 100.0)
    dC = np.asarray(b.C) - np.asarray(a.C)
    expected = np.zeros_like(dC)
    expected[4:8, 4:8] = 4.0 * np.diag([30.0, 30.0, 0.2, 0.2])  # node 1: DOFs 4..7
    np.testing.assert_array_equal(dC, expected)
    for k in ("M", "K", "G"):
        np.testing.assert_array_equal(np.asarray(getattr(a, k)), np.asarray(getattr(b, k)))
    rj.save(damped, tmp_path / "damped.toml")  # a model file keeps it (written only when non-zero)
    assert bool(eqx.tree_equal(rj.load(tmp_path / "damped.toml"), damped))
    with pytest.raises(ValueError, match=r"DiskElement.alpha=-1.0 is invalid.*>= 0"):
        rj.DiskElement(1, 30.0, 0.2, 0.35, alpha=-1.0)


# ---- shear coefficients (REFERENCE §1.2) -----------------------------------

SHEAR_TABLE = [  # r = idl/odl, Cowper, Hutchinson at nu = 0.3 [own]
    (0.0, "0.886364", "0.925182"),
    (0.5, "0.620229", "0.657281"),
    (0.9, "0.532969", "0.567651"),
]


@pytest.mark.parametrize("r, cowper, hutchinson", SHEAR_TABLE)
def test_shear_coefficient_formulas(r, cowper, hutchinson):
    _assert_printed(float(shear_coefficient(r, 0.3, 0.0)), cowper)
    _assert_printed(float(shear_coefficient(r, 0.3, 1.0)), hutchinson)


def test_hutchinson_solid_limit():
    """r = 0: kappa = 6(1+nu)^2/(7+12nu+4nu^2) [Hutch]; ROSS 2.3 drops one (1+nu)."""
    for nu in (0.0, 0.25, 0.3, 0.45):
        expected = 6 * (1 + nu) ** 2 / (7 + 12 * nu + 4 * nu**2)
        np.testing.assert_allclose(float(shear_coefficient(0.0, nu, 1.0)), expected, rtol=ALGEBRA_RTOL)


@pytest.mark.parametrize("r, cowper, hutchinson", SHEAR_TABLE)
def test_shear_method_reaches_the_element(r, cowper, hutchinson):
    """`shear_method_calc` selects kappa: recover kappa = 12 EI/(Phi G A L^2) from K."""
    mat = rj.Material(rho=7810.0, E=211e9, Poisson=0.3)
    idl = r * OD
    A = np.pi * (OD**2 - idl**2) / 4
    I = np.pi * (OD**4 - idl**4) / 64
    E, G = float(mat.E), float(mat.G_s)
    for method, printed in (("cowper", cowper), ("hutchinson", hutchinson)):
        K = rj.ShaftElement(L, idl, OD, mat, shear_method_calc=method).matrices()["K"]
        q = float(K[B1, B1]) * L / (E * I)
        phi = (4 - q) / (q - 1)
        _assert_printed(12 * E * I / (phi * G * A * L**2), printed)


# ---- input validation ------------------------------------------------------


@pytest.mark.parametrize("kwargs, match", [
    (dict(L=-0.1), "ShaftElement.L"),
    (dict(L=0.0), "ShaftElement.L"),
    (dict(idl=0.05), "inner diameter must be smaller"),
    (dict(idl=0.06), "inner diameter must be smaller"),
    (dict(idl=-0.01), "ShaftElement.idl"),
    (dict(eta_v=-1.0), "ShaftElement.eta_v"),
    (dict(eta_h=-1e-3), "ShaftElement.eta_h"),
    (dict(shear_method_calc="timoshenko"), "shear_method_calc"),
    (dict(material="steel"), "material"),
])
def test_shaft_element_validation(steel, kwargs, match):
    args = dict(L=L, idl=0.0, odl=OD, material=steel) | kwargs
    with pytest.raises(ValueError, match=match):
        rj.ShaftElement(**args)


@pytest.mark.parametrize("kwargs, match", [
    (dict(E=211e9), "exactly two"),
    (dict(), "exactly two"),
    (dict(E=211e9, G_s=81.2e9, Poisson=0.3), "exactly two"),
    (dict(E=211e9, Poisson=0.6), "Poisson"),
    (dict(E=211e9, Poisson=-1.0), "Poisson"),
    (dict(E=-211e9, G_s=81.2e9), "Young"),
    (dict(E=211e9, G_s=-81.2e9), "shear modulus"),
])
def test_material_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        rj.Material(rho=7810.0, **kwargs)


def test_material_negative_density():
    with pytest.raises(ValueError, match="rho"):
        rj.Material(rho=-1.0, E=211e9, G_s=81.2e9)


def test_material_third_constant(steel):
    _assert_printed(float(steel.Poisson), "0.29926108")  # REFERENCE §1.4
    m = rj.Material(rho=7810.0, E=211e9, Poisson=float(steel.Poisson))
    np.testing.assert_allclose(float(m.G_s), 81.2e9, rtol=ALGEBRA_RTOL)


def _shaft(steel, n=2):
    return [rj.ShaftElement(L, 0.0, OD, steel) for _ in range(n)]


@pytest.mark.parametrize("field", ["disk", "bearing"])
def test_node_out_of_range(steel, field):
    disk = [rj.DiskElement(3, 1.0, 0.01, 0.02)] if field == "disk" else []
    bearing = [rj.BearingElement(3, kxx=1e6, cxx=0.0)] if field == "bearing" else []
    with pytest.raises(ValueError, match="out of range"):
        rj.Rotor(_shaft(steel), disk, bearing)


def test_unbalance_node_out_of_range(steel):
    rotor = rj.Rotor(_shaft(steel), [], [rj.BearingElement(0, kxx=1e6, cxx=0.0)])
    with pytest.raises(ValueError, match="out of range"):
        rj.unbalance_response(rotor, jnp.array([10.0]), node=5, magnitude=1e-3)


def test_negative_node_and_bad_shaft_numbering(steel):
    with pytest.raises(ValueError, match="node index"):
        rj.DiskElement(-1, 1.0, 0.01, 0.02)
    with pytest.raises(ValueError, match="node index"):
        rj.BearingElement(1.5, kxx=1e6, cxx=0.0)
    shaft = [rj.ShaftElement(L, 0.0, OD, steel, n=0), rj.ShaftElement(L, 0.0, OD, steel, n=2)]
    with pytest.raises(ValueError, match="consecutive"):
        rj.Rotor(shaft)
    with pytest.raises(ValueError, match="at least one"):
        rj.Rotor([])


def test_disk_validation(steel):
    with pytest.raises(ValueError, match="DiskElement.m"):
        rj.DiskElement(0, -1.0, 0.01, 0.02)
    with pytest.raises(ValueError, match="bore diameter must be smaller"):
        rj.DiskElement.from_geometry(0, steel, 0.07, 0.3, 0.28)
    with pytest.raises(ValueError, match="width"):
        rj.DiskElement.from_geometry(0, steel, 0.0, 0.05, 0.28)


def test_bearing_table_length_mismatch():
    with pytest.raises(ValueError, match="kxx has 3 values but frequency has 2"):
        rj.BearingElement(0, kxx=[1e6, 2e6, 3e6], cxx=0.0, frequency=[100.0, 200.0])
    with pytest.raises(ValueError, match="cyy has 3 values"):
        rj.BearingElement(0, kxx=1e6, cxx=0.0, cyy=[1.0, 2.0, 3.0], frequency=[100.0, 200.0])
    with pytest.raises(ValueError, match="kxy has 2 values but frequency has 1"):
        rj.BearingElement(0, kxx=1e6, cxx=0.0, kxy=[1.0, 2.0])


@pytest.mark.parametrize("frequency", [[100.0, 100.0, 300.0], [300.0, 200.0, 100.0]])
def test_bearing_frequency_not_increasing(frequency):
    with pytest.raises(ValueError, match="strictly increasing"):
        rj.BearingElement(0, kxx=[1e6, 2e6, 3e6], cxx=0.0, frequency=frequency)


def test_bearing_bad_options():
    with pytest.raises(ValueError, match="extrapolation"):
        rj.BearingElement(0, kxx=1e6, cxx=0.0, frequency=[1.0, 2.0], extrapolation="linear")
    with pytest.raises(ValueError, match="cxx"):
        rj.BearingElement(0, kxx=1e6, cxx=-1.0)


# ---- tabulated support coefficients ----------------------------------------

FREQ = np.array([100.0, 200.0, 400.0])
KXX = np.array([1e6, 2e6, 2.5e6])
CXX = np.array([100.0, 300.0, 200.0])
KXY = np.array([0.0, 1e5, -2e5])


def _table(policy):
    return rj.BearingElement(1, kxx=KXX, cxx=CXX, kyy=2e6, kxy=KXY, kyx=-KXY, cyy=50.0,
                             frequency=FREQ, extrapolation=policy)


@pytest.mark.parametrize("speed", [100.0, 150.0, 250.0, 399.0, 400.0])
def test_bearing_interpolation(speed):
    K, C, Mb = (np.asarray(a) for a in _table("raise").matrices(jnp.asarray(speed)))
    kxx, kxy, cxx = (np.interp(speed, FREQ, v) for v in (KXX, KXY, CXX))
    np.testing.assert_allclose(K, [[kxx, kxy], [-kxy, 2e6]], rtol=INTERP_RTOL, atol=1e-9)
    np.testing.assert_allclose(C, [[cxx, 0.0], [0.0, 50.0]], rtol=INTERP_RTOL)
    np.testing.assert_array_equal(Mb, 0.0)


def test_bearing_interpolation_is_assembled(steel):
    rotor = rj.Rotor(_shaft(steel), [], [_table("raise")])
    sm = rj.assemble(rotor, 300.0)
    i = np.array([4, 5])  # (x, y) of node 1
    base = rj.assemble(rj.Rotor(_shaft(steel)), 300.0)
    kxx, kxy = np.interp(300.0, FREQ, KXX), np.interp(300.0, FREQ, KXY)
    np.testing.assert_allclose(np.asarray(sm.K - base.K)[np.ix_(i, i)], [[kxx, kxy], [-kxy, 2e6]],
                               rtol=INTERP_RTOL)
    np.testing.assert_allclose(np.asarray(sm.C - base.C)[np.ix_(i, i)],
                               [[np.interp(300.0, FREQ, CXX), 0.0], [0.0, 50.0]], rtol=INTERP_RTOL)


@pytest.mark.parametrize("speed", [50.0, 500.0])
def test_extrapolation_raise_at_run_time(steel, speed):
    bearing = _table("raise")
    with pytest.raises(RuntimeError, match="outside the tabulated range"):
        np.asarray(bearing.matrices(jnp.asarray(speed))[0])
    rotor = rj.Rotor(_shaft(steel), [], [bearing, rj.BearingElement(0, kxx=1e6, cxx=0.0)])
    with pytest.raises(RuntimeError, match="outside the tabulated range"):
        np.asarray(rj.modal(rotor, speed, 4).wd)


def test_tables_interpolated_together_equal_each_bearing(steel):
    """`support_blocks` interpolates tabulated bearings of one table length together
    (`tabulated_blocks`); that equals each bearing's own `matrices` bit for bit (the same
    formula, compiled), and a grouped bearing with extrapolation="raise" still raises,
    naming its node."""
    from rotorjax._model.assembly import support_blocks

    other = rj.BearingElement(2, kxx=3 * KXX, cxx=CXX[::-1], kxy=-KXY, cyx=7.0, frequency=FREQ + 50.0,
                              extrapolation="hold")
    longer = rj.BearingElement(0, kxx=[1e6, 2e6, 3e6, 4e6], cxx=5.0, frequency=[0.0, 100.0, 300.0, 900.0])
    bearings = [_table("raise"), longer, other, rj.BearingElement(3, kxx=1e6, cxx=1.0)]
    rotor = rj.Rotor(_shaft(steel, n=3), [], bearings)
    together = jax.jit(lambda r, w: support_blocks(r, w)[1])
    each = jax.jit(lambda r, w: tuple(jnp.stack(m) for m in zip(*[b.matrices(w) for b in r.bearing_elements])))
    for speed in (150.0, 210.0, 400.0):
        for a, b in zip(together(rotor, speed), each(rotor, speed)):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    with pytest.raises(RuntimeError, match="node 1: speed outside the tabulated range"):
        np.asarray(rj.modal(rotor, 420.0, 4).wd)  # inside `other`'s table, outside node 1's


@pytest.mark.parametrize("speed, end", [(50.0, 0), (500.0, -1)])
def test_extrapolation_hold(speed, end):
    K, C, _ = (np.asarray(a) for a in _table("hold").matrices(jnp.asarray(speed)))
    np.testing.assert_allclose(K, [[KXX[end], KXY[end]], [-KXY[end], 2e6]], rtol=INTERP_RTOL)
    np.testing.assert_allclose(C[0, 0], CXX[end], rtol=INTERP_RTOL)


def test_constant_bearing_ignores_speed():
    b = rj.BearingElement(0, kxx=1e6, cxx=10.0, kyy=2e6, kxy=3e5, kyx=-4e5, cyy=20.0, cxy=1.0, cyx=2.0)
    for speed in (0.0, 1e4):
        K, C, _ = (np.asarray(a) for a in b.matrices(jnp.asarray(speed)))
        np.testing.assert_array_equal(K, [[1e6, 3e5], [-4e5, 2e6]])
        np.testing.assert_array_equal(C, [[10.0, 1.0], [2.0, 20.0]])


def test_replaced_builds_what_tree_at_builds():
    # The analyses' boundary swaps a rotor's supports for checked copies by `replaced` (no tree
    # walk): the same pytree as equinox.tree_at gives, and an unknown field is refused.
    from rotorjax._infra.checks import replaced

    rotor = rj.examples.rotor_example()
    held = tuple(rj.BearingElement(b.n, kxx=2e7, cxx=1e3) for b in rotor.bearing_elements)
    ours = replaced(rotor, bearing_elements=held)
    ref = eqx.tree_at(lambda r: r.bearing_elements, rotor, held)
    assert jax.tree.structure(ours) == jax.tree.structure(ref)
    for a, b in zip(jax.tree.leaves(ours), jax.tree.leaves(ref)):
        assert a is b
    assert rotor.bearing_elements is not held  # the original is untouched
    with pytest.raises(AttributeError, match="no field"):
        replaced(rotor, bearings=held)
