"""`rotorjax.from_ross` / `rotorjax.to_ross` against ROSS 2.3 itself.

Every ROSS 2.3 example rotor is either converted and checked (lateral natural
frequencies, log decs and unbalance response against ROSS's own results) or
shown to raise an error that names the offending element:

- converted: ``rotor_example``, ``rotor_example_6dof`` (its kzz is axial and
  dropped), ``compressor_example`` (parallel shaft layers, tabulated bearings
  and seals), ``rotor_example_with_damping`` (shaft Rayleigh damping), a random
  rotor of ``ross.stochastic.st_rotor_example``, and a tapered rotor built here
  with tabulated bearing/seal coefficients and a ``CylindricalBearing``;
- raising: ``coaxrotor_example`` (second shaft, n_link support masses),
  ``rotor_amb_example`` (magnetic bearings),
  ``multi_rotor.two_shaft_rotor_example`` (gears).

``compressor_example``'s bearings and seals are tables that ROSS interpolates
with a smoothing spline and rotorjax linearly; it is converted with
``bearing_speeds`` = the compared speeds, so both codes hold the same
coefficients there (``rotorjax._ross``, "Bearing tables"). Its 91 elements
make every analysis a larger compilation, so it is compared at two speeds.

ROSS eigenvalues come from ``Rotor._eigen(speed, sparse=False)``: that is what
``run_modal(speed, sparse=False)`` returns as ``evalues`` (ROSS 2.3
``rotor_assembly.py``, ``run_modal``), without the mode-shape post-processing,
whose numba kernels compile for 15-30 s in every new process. ROSS's lateral
modes are picked by eigenvector share as in ``tests/test_ross.py``.
"""

import sys

import equinox as eqx
import jax
import numpy as np
import pytest

rs = pytest.importorskip("ross")

import rotorjax as rj  # noqa: E402

# ---- tolerances (each named once) ------------------------------------------
# Converted rotor vs ROSS: the brief's bound. Both codes assemble the same
# element matrices (agreement ~1e-15, tests/test_ross.py) and solve with LAPACK,
# so the observed error is ~1e-12; 1e-6 is the contract being checked.
MODAL_RTOL = 1e-6
# Log decs of undamped rotors are round-off (~1e-13) in both codes: an
# absolute floor where the relative error is meaningless.
LOG_DEC_ATOL = 1e-8
# Unbalance response: the brief's bound, relative to the peak amplitude.
UNBALANCE_RTOL = 1e-6
# to_ross(from_ross(r)) vs r in ROSS: the same floats rebuilt into the same
# ROSS matrices (bearing tables at their own speeds): round-off only.
ROUND_TRIP_RTOL = 1e-10
# An exported seal's matrices: the same numbers through one interpolation, a few ulp.
MATRIX_RTOL = 1e-12
# A ROSS mode is lateral when this share of its eigenvector norm lies on
# (x, y, alpha, beta); the shares are exactly 0 or 1 here (uncoupled DOFs).
LATERAL_SHARE = 0.5

NUM_MODES = 8                                      # one value: one compilation per structure
SPEEDS = (0.0, 400.0, 1000.0)                      # rad/s, modal comparison
UNBALANCE_SPEEDS = np.linspace(10.0, 1000.0, 8)    # rad/s, same count as TABLE_SPEEDS
TABLE_SPEEDS = np.linspace(100.0, 800.0, 8)        # rad/s, the built rotor's bearing tables
# rad/s: compressor_example's comparison speeds, inside all of its bearing and seal tables
COMPRESSOR_SPEEDS = np.array([523.5987755982989, 942.4777960769379])
UNBALANCE = dict(node=2, magnitude=1e-3, phase=0.3)  # kg m, rad
ROSS_DOF = 6
ROSS_LATERAL = np.array([0, 1, 3, 4])              # x, y, alpha, beta inside ROSS's 6 DOF per node


def _lateral(n_nodes):
    return (ROSS_DOF * np.arange(n_nodes)[:, None] + ROSS_LATERAL).ravel()


def _ross_lateral_evalues(rotor, speed):
    """ROSS's lateral eigenvalues with Im > 0, ascending in Im (as run_modal)."""
    evalues, evectors = rotor._eigen(speed, num_modes=2 * rotor.ndof, sparse=False)
    shapes = evectors[: rotor.ndof]
    lat = _lateral(len(rotor.nodes))
    share = np.sum(np.abs(shapes[lat]) ** 2, 0) / np.sum(np.abs(shapes) ** 2, 0)
    return evalues[(share > LATERAL_SHARE) & (evalues.imag > 0)][:NUM_MODES]


def _log_dec(evalues):
    """ROSS run_modal's log dec, from its damping ratio."""
    zeta = -evalues.real / np.abs(evalues)
    return 2 * np.pi * zeta / np.sqrt(1 - zeta**2)


def _ross_unbalance(rotor, speeds):
    resp = rotor.run_unbalance_response(UNBALANCE["node"], UNBALANCE["magnitude"], UNBALANCE["phase"], speeds)
    return resp.forced_resp[_lateral(len(rotor.nodes))].T  # (n_speeds, 4 n_nodes), rotorjax order


# ---- ROSS rotors -----------------------------------------------------------


def _tapered_ross_rotor():
    """Tapered solid and hollow elements (idl != idr, odl != odr), a disk, a
    CylindricalBearing and tabulated, cross-coupled BearingElement and
    SealElement coefficients (curved in speed, so ROSS's spline matters)."""
    steel = rs.materials.steel
    geometry = [(0.20, 0.0, 0.05, 0.0, 0.05), (0.25, 0.0, 0.05, 0.0, 0.07), (0.25, 0.01, 0.07, 0.02, 0.08),
                (0.25, 0.02, 0.08, 0.01, 0.06), (0.20, 0.0, 0.06, 0.0, 0.05), (0.20, 0.0, 0.05, 0.0, 0.05)]
    shafts = [rs.ShaftElement(L, idl, odl, idr=idr, odr=odr, material=steel) for L, idl, odl, idr, odr in geometry]
    disks = [rs.DiskElement.from_geometry(n=3, material=steel, width=0.07, i_d=0.08, o_d=0.30)]
    s = TABLE_SPEEDS / TABLE_SPEEDS[-1]
    bearing = rs.BearingElement(6, kxx=1e6 * (1 + s**2), kyy=0.8e6 * (1 + s**3), kxy=2e5 * s**2, kyx=-1.5e5 * s,
                                cxx=300 + 100 * s**2, cyy=250 * (1 + s), cxy=20 * s, cyx=-15 * s**2,
                                frequency=TABLE_SPEEDS)
    seal = rs.SealElement(2, kxx=2e5 * (1 + s**2), kxy=1e5 * s**1.5, kyx=-1e5 * s**1.5, cxx=80 + 40 * s**2,
                          frequency=TABLE_SPEEDS)
    journal = rs.CylindricalBearing(n=0, speed=TABLE_SPEEDS, weight=500.0, bearing_length=0.03,
                                    journal_diameter=0.05, radial_clearance=1e-4, oil_viscosity=0.02)
    return rs.Rotor(shafts, disks, [journal, seal, bearing])


def _st_rotor():
    import ross.stochastic as srs

    return next(iter(srs.st_rotor_example()))


# name: (build, modal speeds, unbalance speeds, from_ross keywords)
CONVERTIBLE = {
    "rotor_example": (rs.rotor_example, SPEEDS, UNBALANCE_SPEEDS, {}),
    "rotor_example_6dof": (rs.rotor_example_6dof, SPEEDS, UNBALANCE_SPEEDS, {}),
    "st_rotor_example": (_st_rotor, SPEEDS, UNBALANCE_SPEEDS, {}),
    "tapered_tables": (_tapered_ross_rotor, tuple(TABLE_SPEEDS[[0, 3, 7]]), TABLE_SPEEDS, {}),
    "compressor_example": (rs.compressor_example, tuple(COMPRESSOR_SPEEDS), COMPRESSOR_SPEEDS,
                           dict(bearing_speeds=COMPRESSOR_SPEEDS)),
    "rotor_example_with_damping": (rs.rotor_example_with_damping, SPEEDS, UNBALANCE_SPEEDS, {}),
}


@pytest.fixture(scope="module")
def ross_cases():
    """Each convertible ROSS rotor with its ROSS results, computed once."""
    cases = {}
    for name, (build, speeds, unbalance_speeds, kwargs) in CONVERTIBLE.items():
        rotor = build()
        cases[name] = dict(rotor=rotor, speeds=speeds, unbalance_speeds=unbalance_speeds, kwargs=kwargs,
                           evalues={w: _ross_lateral_evalues(rotor, w) for w in speeds},
                           response=_ross_unbalance(rotor, unbalance_speeds))
    return cases


@pytest.fixture(scope="module")
def converted(ross_cases):
    # "hold": every speed tested lies inside the tables, where the policies agree; a
    # "raise" table compiles a host callback (eqx.error_if), which JAX's persistent
    # compilation cache does not store, so each test process would compile it again.
    return {name: rj.from_ross(case["rotor"], extrapolation="hold", **case["kwargs"])
            for name, case in ross_cases.items()}


# ---- from_ross: results equal ROSS's -----------------------------------------


@pytest.mark.parametrize("case", CONVERTIBLE)
def test_modal_matches_ross(ross_cases, converted, case):
    for speed in ross_cases[case]["speeds"]:
        ours = rj.modal(converted[case], speed, num_modes=NUM_MODES)
        theirs = ross_cases[case]["evalues"][speed]
        assert bool(np.all(ours.valid)) and theirs.size == NUM_MODES
        np.testing.assert_allclose(np.asarray(ours.wn), np.abs(theirs), rtol=MODAL_RTOL, err_msg=f"{case} {speed}")
        np.testing.assert_allclose(np.asarray(ours.log_dec), _log_dec(theirs), rtol=MODAL_RTOL, atol=LOG_DEC_ATOL,
                                   err_msg=f"{case} {speed}")


@pytest.mark.parametrize("case", CONVERTIBLE)
def test_unbalance_response_matches_ross(ross_cases, converted, case):
    c = ross_cases[case]
    ours = np.asarray(rj.unbalance_response(converted[case], c["unbalance_speeds"], UNBALANCE["node"],
                                            UNBALANCE["magnitude"], UNBALANCE["phase"]).response)
    peak = np.abs(c["response"]).max()
    np.testing.assert_allclose(ours, c["response"], rtol=0, atol=UNBALANCE_RTOL * peak)


def test_conversion_content(ross_cases, converted):
    """Tapered stays tapered, uniform uniform; tables are ROSS's interpolant at
    its speeds, with policy "raise" by default."""
    ross_rotor = ross_cases["tapered_tables"]["rotor"]
    ours = rj.from_ross(ross_rotor)
    assert [e.tapered for e in ours.shaft_elements] == [False, True, True, True, True, False]
    np.testing.assert_array_equal([float(e.odr) for e in ours.shaft_elements[1:5]], [0.07, 0.08, 0.06, 0.05])
    for theirs, b in zip(ross_rotor.bearing_elements, ours.bearing_elements):
        assert b.n == theirs.n and b.extrapolation == "raise" and b.tag == theirs.tag
        np.testing.assert_array_equal(np.asarray(b.frequency), theirs.frequency)
        np.testing.assert_array_equal(np.asarray(b.coefficient("kxy")), theirs.kxy_interpolated(theirs.frequency))
    assert all(b.frequency is None for b in converted["rotor_example"].bearing_elements)


def test_conversion_layers_and_rayleigh_damping(ross_cases, converted):
    """Parallel layers keep ROSS's n (so their matrices add at one position);
    Rayleigh damping keeps alpha, beta; both survive to_ross."""
    theirs = ross_cases["compressor_example"]["rotor"]
    ours = converted["compressor_example"]
    assert ours.has_layers and ours.n_nodes == len(theirs.nodes)
    assert [e.n for e in ours.shaft_elements] == [e.n for e in theirs.shaft_elements]
    np.testing.assert_allclose(np.asarray(ours.nodes_pos), theirs.nodes_pos, rtol=1e-14, atol=0)
    assert [e.n for e in rj.to_ross(ours).shaft_elements] == [e.n for e in theirs.shaft_elements]
    damped = converted["rotor_example_with_damping"]
    ross_damped = ross_cases["rotor_example_with_damping"]["rotor"]
    for ours_el, theirs_el in zip(damped.shaft_elements, ross_damped.shaft_elements, strict=True):
        assert (float(ours_el.alpha), float(ours_el.beta)) == (theirs_el.alpha, theirs_el.beta)
    exported = rj.to_ross(damped).shaft_elements
    assert [(e.alpha, e.beta) for e in exported] == [(e.alpha, e.beta) for e in ross_damped.shaft_elements]


def test_point_mass_on_shaft_node():
    """A disk without inertia. (ROSS 2.3 gives such a point mass 3 extra,
    massless DOFs, so ROSS's own analyses of it fail; no ROSS result here.)"""
    ours = rj.from_ross(_small_ross_rotor(point_mass=rs.PointMass(n=2, m=3.0, tag="pm")))
    point = ours.disk_elements[0]
    assert (point.n, float(point.m), float(point.Id), float(point.Ip), point.tag) == (2, 3.0, 0.0, 0.0, "pm")


def test_bearing_speeds_and_extrapolation(ross_cases):
    ross_rotor = ross_cases["tapered_tables"]["rotor"]
    speeds = np.linspace(50.0, 900.0, 5)  # beyond ROSS's table: its own extrapolation
    ours = rj.from_ross(ross_rotor, bearing_speeds=speeds, extrapolation="hold")
    for theirs, b in zip(ross_rotor.bearing_elements, ours.bearing_elements):
        assert b.extrapolation == "hold"
        np.testing.assert_array_equal(np.asarray(b.coefficient("cxx")), theirs.cxx_interpolated(speeds))
    K, _, _ = ours.bearing_elements[2].matrices(2000.0)  # held
    np.testing.assert_array_equal(np.asarray(K[0, 0]), ross_rotor.bearing_elements[2].kxx_interpolated(900.0))
    with pytest.raises(ValueError, match="extrapolation"):
        rj.from_ross(ross_rotor, extrapolation="extrapolate")


# ---- from_ross: what raises --------------------------------------------------


def _two_shaft():
    from ross.multi_rotor import two_shaft_rotor_example

    return two_shaft_rotor_example()


@pytest.mark.parametrize("build, error, names", [
    (rs.coaxrotor_example, ValueError, ("CoAxialRotor", "second shaft", "n_link", "PointMass")),
    (rs.rotor_amb_example, NotImplementedError, ("MagneticBearingElement",)),
    (_two_shaft, NotImplementedError, ("MultiRotor", "GearElement")),
], ids=["coaxrotor_example", "rotor_amb_example", "two_shaft_rotor_example"])
def test_unconvertible_examples_raise(build, error, names):
    with pytest.raises(error) as info:
        rj.from_ross(build())
    for name in names:
        assert name in str(info.value)


def _small_ross_rotor(shaft=None, bearing=None, point_mass=None):
    steel = rs.materials.steel
    shafts = [rs.ShaftElement(0.25, 0.0, 0.05, material=steel, **(shaft or {})) for _ in range(2)]
    bearings = [rs.BearingElement(0, kxx=1e6, cxx=0.0), bearing or rs.BearingElement(2, kxx=1e6, cxx=0.0)]
    return rs.Rotor(shafts, [], bearings, [point_mass] if point_mass else [])


@pytest.mark.parametrize("kwargs, error, names", [
    (dict(shaft=dict(shear_method_calc="hutchinson")), NotImplementedError, ("ShaftElement", "hutchinson")),
    (dict(shaft=dict(axial_force=1e3)), NotImplementedError, ("ShaftElement", "axial_force")),
    (dict(point_mass=dict(n=2, mx=2.0, my=3.0)), NotImplementedError, ("PointMass", "mx != my")),
    (dict(bearing=dict(n=2, kxx=1e6, cxx=0.0, mxx=1.0)), NotImplementedError, ("BearingElement", "mxx")),
    (dict(bearing=dict(n=2, kxx=0.0, cxx=0.0, kzz=1e6)), NotImplementedError, ("BearingElement", "axial-only")),
    (dict(bearing=dict(n=2, kxx=1e6, cxx=0.0, n_link=1)), ValueError, ("BearingElement", "n_link=1")),
], ids=["hutchinson", "axial_force", "anisotropic_point_mass", "bearing_mass", "axial_only", "n_link"])
def test_unconvertible_elements_raise(kwargs, error, names):
    if "bearing" in kwargs:
        kwargs["bearing"] = rs.BearingElement(**kwargs["bearing"])
    if "point_mass" in kwargs:
        kwargs["point_mass"] = rs.PointMass(**kwargs["point_mass"])
    with pytest.raises(error) as info:
        rj.from_ross(_small_ross_rotor(**kwargs))
    for name in names:
        assert name in str(info.value)


def test_layers_of_different_lengths_raise():
    steel = rs.materials.steel
    shafts = [rs.ShaftElement(0.25, 0.0, 0.05, material=steel, n=0, tag="core"),
              rs.ShaftElement(0.20, 0.05, 0.07, material=steel, n=0, tag="sleeve"),
              rs.ShaftElement(0.25, 0.0, 0.05, material=steel, n=1)]
    bearings = [rs.BearingElement(0, kxx=1e6, cxx=0.0), rs.BearingElement(2, kxx=1e6, cxx=0.0)]
    with pytest.raises(ValueError) as info:
        rj.from_ross(rs.Rotor(shafts, [], bearings))
    for name in ("shaft_elements[1] (tag 'sleeve'", "L=0.2", "shaft_elements[0] (tag 'core'", "same L"):
        assert name in str(info.value)


def test_not_a_ross_rotor():
    with pytest.raises(TypeError, match="ross.Rotor"):
        rj.from_ross(rj.examples.rotor_example())


# ---- to_ross -----------------------------------------------------------------


@pytest.mark.parametrize("case", CONVERTIBLE)
def test_to_ross_of_from_ross_reproduces_ross(ross_cases, converted, case):
    exported = rj.to_ross(converted[case])
    for speed in ross_cases[case]["speeds"]:
        np.testing.assert_allclose(_ross_lateral_evalues(exported, speed), ross_cases[case]["evalues"][speed],
                                   rtol=ROUND_TRIP_RTOL, err_msg=f"{case} {speed}")


def _rj_rotor():
    """Uniform and tapered elements, disks, constant and tabulated bearings
    (both policies) in node order, unique tags: what to_ross can export."""
    steel = rj.examples.steel()
    shafts = [rj.ShaftElement(0.25, 0.0, 0.05, steel, tag="s0"),
              rj.ShaftElement(0.25, 0.0, 0.05, steel, idr=0.01, odr=0.07, tag="s1"),
              rj.ShaftElement(0.25, 0.01, 0.07, steel, odr=0.06, shear_effects=False, tag="s2"),
              rj.ShaftElement(0.25, 0.0, 0.06, steel, rotary_inertia=False, gyroscopic=False, tag="s3")]
    disks = [rj.DiskElement(2, 30.0, 0.2, 0.35, tag="d0"), rj.DiskElement(3, 1.5, 0.0, 0.0, tag="d1")]
    speeds = [100.0, 200.0, 400.0, 800.0]
    bearings = [rj.BearingElement(0, kxx=1e6, kyy=0.9e6, kxy=1e5, kyx=-1e5, cxx=100.0, cyx=5.0, tag="b0"),
                rj.BearingElement(1, kxx=0.0, cxx=[40.0, 45.0, 50.0, 60.0], frequency=speeds, extrapolation="hold",
                                  tag="b1"),
                rj.BearingElement(4, kxx=[1e6, 2e6, 3e6, 3.5e6], cxx=[100.0, 120.0, 130.0, 150.0],
                                  kxy=[0.0, 1e4, 3e4, 6e4], frequency=speeds, tag="b2")]
    return rj.Rotor(shafts, disks, bearings)


def test_from_ross_of_to_ross_is_identity():
    rotor = _rj_rotor()
    back = rj.from_ross(rj.to_ross(rotor))
    assert bool(eqx.tree_equal(back, rotor))
    # Without tags ROSS names the elements itself; the leaves still round-trip.
    plain = rj.examples.rotor_example()
    leaves = jax.tree_util.tree_leaves(rj.from_ross(rj.to_ross(plain)))
    expected = jax.tree_util.tree_leaves(plain)
    assert len(leaves) == len(expected)
    assert all(np.array_equal(a, b) for a, b in zip(leaves, expected))


def test_from_ross_outside_an_exported_raise_table():
    exported = rj.to_ross(_rj_rotor())
    with pytest.raises(ValueError, match=r"BearingElement bearing_elements\[2\] \(tag 'b2'.*not finite"):
        rj.from_ross(exported, bearing_speeds=[50.0, 100.0])


def test_missing_ross_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ross", None)
    with pytest.raises(ImportError, match=r'pip install "rotorjax\[ross\]"'):
        rj.to_ross(rj.examples.rotor_example())


def test_to_ross_tables_keep_rotorjax_interpolation():
    rotor = _rj_rotor()
    exported = rj.to_ross(rotor)
    hold, table = exported.bearing_elements[1], exported.bearing_elements[2]
    np.testing.assert_array_equal(table.kxx_interpolated([150.0, 600.0]), [1.5e6, 3.25e6])  # linear, not a spline
    assert np.isnan(table.kxx_interpolated(900.0))      # "raise": NaN outside the table
    np.testing.assert_array_equal(hold.cxx_interpolated([50.0, 900.0]), [40.0, 60.0])  # "hold"
    for ours, theirs in zip(rotor.bearing_elements, exported.bearing_elements):
        for speed in (100.0, 300.0, 800.0):
            K, C, _ = ours.matrices(speed)
            np.testing.assert_array_equal(np.asarray(K), theirs.K(speed)[:2, :2])
            np.testing.assert_array_equal(np.asarray(C), theirs.C(speed)[:2, :2])


def _rotor_with_seal():
    r = rj.examples.rotor_example()
    seal = rj.MuszynskaSeal(3, K0=2e5, D0=400.0, mf=0.5, tau0=0.45, b=0.5, n_exp=2.0, clearance=2e-4, tag="seal")
    return rj.Rotor(r.shaft_elements, r.disk_elements, r.bearing_elements, [seal])


def test_to_ross_exports_seal_linearisation():
    rotor = _rotor_with_seal()
    speeds = np.array([100.0, 300.0, 600.0])
    exported = rj.to_ross(rotor, seal_speeds=speeds)
    kinds = [type(b).__name__ for b in exported.bearing_elements]
    assert kinds == ["BearingElement", "SealElement", "BearingElement"]  # ROSS orders by node
    seal, theirs = rotor.seal_elements[0], exported.bearing_elements[1]
    for speed in speeds:
        for ours, their in zip(seal.matrices(speed), (theirs.K(speed), theirs.C(speed), theirs.M(speed))):
            np.testing.assert_allclose(np.asarray(ours), their[:2, :2], rtol=MATRIX_RTOL, err_msg=f"{speed}")
    assert np.isnan(theirs.kxy_interpolated(700.0))
    with pytest.raises(ValueError, match="seal_speeds"):
        rj.to_ross(rotor, seal_speeds=[100.0])


@pytest.mark.parametrize("build, error, names", [
    (rj.examples.turbopump, NotImplementedError, ("ShaftElement", "eta_v=", "eta_h=")),
    (lambda: rj.examples.turbopump(seal=True), NotImplementedError, ("BlackChildsSeal", "seal_speeds")),
    (_rotor_with_seal, NotImplementedError, ("MuszynskaSeal", "nonlinear")),
    (lambda: rj.Rotor([rj.ShaftElement(0.25, 0.0, 0.05, rj.examples.steel(), shear_method_calc="hutchinson")]),
     NotImplementedError, ("ShaftElement", "hutchinson")),
    (lambda: rj.Rotor([rj.ShaftElement(0.25, 0.0, 0.05, rj.examples.steel(), tag="a")] * 2),
     ValueError, ("ShaftElement", "unique tags")),
], ids=["internal_damping", "black_childs_seal", "muszynska_seal", "hutchinson", "duplicate_tags"])
def test_to_ross_raises(build, error, names):
    with pytest.raises(error) as info:
        rj.to_ross(build())
    for name in names:
        assert name in str(info.value)
