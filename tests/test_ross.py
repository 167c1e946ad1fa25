"""rotorjax vs ROSS (ross-rotordynamics, petrobras/ross: 2.3, or 3.x on Python >= 3.13) on the same rotors.

The same rotors are built in both codes: ROSS's ``rotor_example`` (6 x 0.25 m
Ø50 mm steel shaft, two Ø0.28 m disks at nodes 2 and 4, undamped anisotropic
bearings) and the same geometry on damped, cross-coupled bearings. ROSS 2.3
carries 6 DOF per node (x, y, z, alpha, beta, theta); its axial and torsional
DOFs are uncoupled from the lateral ones for these elements, so the lateral
modes are selected by their eigenvector share on (x, y, alpha, beta)
(1 for lateral, 0 for axial/torsional modes) and compared with rotorjax's
4-DOF model. Compared: element and global matrices (lateral blocks), lateral
eigenvalues at several speeds (ROSS ``run_modal(sparse=False)``'s eigenvalues), forward
synchronous critical speeds (ROSS ``run_critical_speed(rtol=1e-10)``) and the
unbalance response (ROSS ``run_unbalance_response``).

The brief asks for 1e-4 (frequencies) and 0.5 % (critical speeds, response);
both codes implement the same Nelson element (REFERENCE.md §1.3, checked there
against ROSS's matrices), so the comparison is held to round-off level, which
is tighter.

References: ROSS, https://github.com/petrobras/ross (Timbó et al., JOSS 2020);
Nelson, J. Mech. Des. 102 (1980) 793–803; Friswell et al., *Dynamics of
Rotating Machines*, CUP (2010).
"""

import numpy as np
import pytest

rs = pytest.importorskip("ross")

import rotorjax as rj  # noqa: E402
from margins import assert_below  # noqa: E402

# ---- tolerances (each named once) ------------------------------------------
# Element/global matrices: the same closed-form entries in two float64 codes,
# a few ulp of the largest entry of each matrix.
MATRIX_RTOL = 1e-12
# Eigenvalues: LAPACK on two different (but equivalent) 2n x 2n state matrices;
# observed agreement 1.3e-12 relative. 1e-8 leaves four orders of margin.
MODAL_RTOL = 1e-8
# Critical speeds: both are Newton/secant roots converged to ~1e-10 relative
# (ROSS: scipy newton rtol=1e-10, atol=1.48e-8 rad/s; rotorjax rtol=1e-10).
CRITICAL_RTOL = 1e-7
# Unbalance response: one complex linear solve per speed on the same matrices;
# round-off amplified by the condition number of the dynamic stiffness near
# resonance (~1e4 here). Relative to the largest amplitude of each DOF.
UNBALANCE_RTOL = 1e-8
# A mode is lateral in ROSS when this share of its displacement norm lies on
# (x, y, alpha, beta); the shares are exactly 0 or 1 (uncoupled), so 0.5 is safe.
LATERAL_SHARE = 0.5

SPEEDS = (0.0, 200.0, 500.0, 1000.0)                       # rad/s, modal comparison
UNBALANCE_SPEEDS = np.linspace(10.0, 1000.0, 12)           # rad/s, avoids exact criticals
UNBALANCE = dict(node=2, magnitude=1e-3, phase=0.3)        # kg m, rad
NUM_MODES = 12
NUM_CRITICAL = 3
CROSS_COUPLED = dict(kxx=1e6, kyy=0.8e6, kxy=2e5, kyx=-1.5e5, cxx=300.0, cyy=250.0, cxy=20.0, cyx=-15.0)
ROSS_DOF = 6
ROSS_LATERAL = np.array([0, 1, 3, 4])  # x, y, alpha, beta inside ROSS's 6 DOF per node


def _lateral(n_nodes):
    return (ROSS_DOF * np.arange(n_nodes)[:, None] + ROSS_LATERAL).ravel()


def _ross_rotor(bearing):
    steel = rs.materials.steel
    shaft = [rs.ShaftElement(0.25, 0.0, 0.05, material=steel, shear_effects=True, rotary_inertia=True,
                             gyroscopic=True) for _ in range(6)]
    disks = [rs.DiskElement.from_geometry(n=n, material=steel, width=0.07, i_d=0.05, o_d=0.28) for n in (2, 4)]
    return rs.Rotor(shaft, disks, [rs.BearingElement(n, **bearing) for n in (0, 6)])


def _rj_rotor(bearing):
    steel = rj.examples.steel()
    shaft = [rj.ShaftElement(0.25, 0.0, 0.05, steel) for _ in range(6)]
    disks = [rj.DiskElement.from_geometry(n, steel, 0.07, 0.05, 0.28) for n in (2, 4)]
    return rj.Rotor(shaft, disks, [rj.BearingElement(n, **bearing) for n in (0, 6)])


def _forward_share(shapes):
    """Per column of (n_dof_lateral, n_modes) shapes in (x, y, alpha, beta) order."""
    x, y = shapes[0::4], shapes[1::4]
    f, b = np.abs(x + 1j * y) ** 2, np.abs(x - 1j * y) ** 2
    return f.sum(0) / (f + b).sum(0)


def _ross_lateral_modes(rotor, speed):
    """ROSS's lateral eigenvalues (Im > 0, ascending) and their lateral shapes:
    ``Rotor._eigen(speed, sparse=False)``, which is what ``run_modal(speed,
    sparse=False)`` returns as ``evalues``/``evectors`` (ROSS 2.3 and 3.1
    ``rotor_assembly.py``) before its numba mode-shape post-processing (which
    ROSS 2.3 cannot compile under numpy 2.5, see `_ross_critical_speeds`)."""
    evalues, evectors = rotor._eigen(speed, num_modes=2 * rotor.ndof, sparse=False)
    shapes = evectors[: rotor.ndof]
    lat = _lateral(len(rotor.nodes))
    share = np.sum(np.abs(shapes[lat]) ** 2, 0) / np.sum(np.abs(shapes) ** 2, 0)
    keep = (share > LATERAL_SHARE) & (evalues.imag > 0)
    return evalues[keep], shapes[lat][:, keep]


def _ross_critical_speeds(rotor):
    """ROSS's ``run_critical_speed`` roots, or the reason it cannot run: it
    iterates ``run_modal``, whose numba kernel in ROSS 2.3 (``results.py``,
    ``np.argmax(lam)`` of a complex array) numba rejects when numpy is 2.5
    (Python >= 3.12: ROSS 2.3 with numpy 2.5.5, numba 0.68.1); ROSS 2.3 under
    numpy 2.4 and ROSS 3.1 under numpy 2.5 run it."""
    from numba.core.errors import TypingError

    try:
        return np.asarray(rotor.run_critical_speed(num_modes=16, rtol=1e-10).wd()), None
    except TypingError as err:
        return None, (f"ROSS {rs.__version__}'s run_critical_speed fails inside its own run_modal numba kernel "
                      f"under numpy {np.__version__} ({type(err).__name__}: {str(err).splitlines()[1].strip()})")


def _ross_results(bearing):
    rotor = _ross_rotor(bearing)
    evalues = {s: _ross_lateral_modes(rotor, s)[0][:NUM_MODES] for s in SPEEDS}
    crit, crit_skip = _ross_critical_speeds(rotor)
    # ROSS's classification at each root, from its own lateral mode shapes.
    crit_fwd = []
    for w in [] if crit is None else crit:
        lam, shapes = _ross_lateral_modes(rotor, w)
        k = np.argmin(np.abs(lam.imag - w))
        crit_fwd.append(abs(lam[k].imag - w) < CRITICAL_RTOL * w and _forward_share(shapes[:, [k]])[0] > 0.5)
    resp = rotor.run_unbalance_response(UNBALANCE["node"], UNBALANCE["magnitude"], UNBALANCE["phase"],
                                        UNBALANCE_SPEEDS).forced_resp
    lat = _lateral(len(rotor.nodes))
    return dict(rotor=rotor, evalues=evalues, critical=crit, critical_skip=crit_skip,
                critical_forward=np.array(crit_fwd, dtype=bool),
                response=resp[lat].T)  # (n_speeds, 4 n_nodes), rotorjax order


@pytest.fixture(scope="module")
def ross_cases():
    """Both ROSS rotors and all their results, built once (ROSS is slow)."""
    return {"rotor_example": _ross_results(dict(kxx=1e6, kyy=0.8e6, cxx=0.0)),
            "cross_coupled": _ross_results(CROSS_COUPLED)}


@pytest.fixture(scope="module")
def rj_cases():
    return {"rotor_example": rj.examples.rotor_example(), "cross_coupled": _rj_rotor(CROSS_COUPLED)}


CASES = ["rotor_example", "cross_coupled"]


# ---- matrices --------------------------------------------------------------


@pytest.mark.parametrize("kwargs", [dict(), dict(i_d=0.02), dict(shear_effects=False, rotary_inertia=False)])
def test_element_matrices(kwargs):
    i_d = kwargs.pop("i_d", 0.0)
    ours = rj.ShaftElement(0.25, i_d, 0.05, rj.examples.steel(), **kwargs).matrices()
    theirs = rs.ShaftElement(0.25, i_d, 0.05, material=rs.materials.steel, **kwargs)
    idx = _lateral(2)
    for name, ross_matrix in (("M", theirs.M()), ("K", theirs.K()), ("G", theirs.G())):
        expected = np.asarray(ross_matrix)[np.ix_(idx, idx)]
        np.testing.assert_allclose(np.asarray(ours[name]), expected, rtol=0,
                                   atol=MATRIX_RTOL * np.abs(expected).max(), err_msg=name)


@pytest.mark.parametrize("case", CASES)
def test_global_matrices(ross_cases, rj_cases, case):
    ross_rotor = ross_cases[case]["rotor"]
    sm = rj.assemble(rj_cases[case], 0.0)
    idx = _lateral(len(ross_rotor.nodes))
    for name, ours, theirs in (("M", sm.M, ross_rotor.M(0.0)), ("K", sm.K, ross_rotor.K(0.0)),
                               ("C", sm.C, ross_rotor.C(0.0)), ("G", sm.G, ross_rotor.G())):
        expected = np.asarray(theirs)[np.ix_(idx, idx)]
        np.testing.assert_allclose(np.asarray(ours), expected, rtol=0,
                                   atol=MATRIX_RTOL * max(np.abs(expected).max(), 1.0), err_msg=name)


# ---- lateral eigenvalues ---------------------------------------------------


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("speed", SPEEDS)
def test_lateral_eigenvalues(ross_cases, rj_cases, modal_fn, case, speed):
    ours = modal_fn(rj_cases[case], speed, NUM_MODES)
    theirs = ross_cases[case]["evalues"][speed]
    assert bool(np.all(ours.valid))
    lam = np.asarray(ours.evalues)
    np.testing.assert_allclose(lam, theirs, rtol=MODAL_RTOL)
    np.testing.assert_allclose(np.asarray(ours.wd), theirs.imag, rtol=MODAL_RTOL)
    np.testing.assert_allclose(np.asarray(ours.wn), np.abs(theirs), rtol=MODAL_RTOL)


# ---- forward critical speeds -----------------------------------------------


@pytest.mark.parametrize("case", CASES)
def test_forward_critical_speeds(ross_cases, rj_cases, critical_speeds_fn, case):
    if ross_cases[case]["critical"] is None:
        pytest.skip(ross_cases[case]["critical_skip"])
    ours = critical_speeds_fn(rj_cases[case], num_modes=NUM_CRITICAL)
    assert bool(np.all(ours.converged))
    ross_crit, ross_fwd = ross_cases[case]["critical"], ross_cases[case]["critical_forward"]
    # The forward roots among ROSS's (which mixes backward, axial/torsional and forward).
    forward = ross_crit[ross_fwd]
    assert len(forward) >= NUM_CRITICAL
    np.testing.assert_allclose(np.asarray(ours.speed), forward[:NUM_CRITICAL], rtol=CRITICAL_RTOL)


# ---- unbalance response ----------------------------------------------------


@pytest.mark.parametrize("case", CASES)
def test_unbalance_response(ross_cases, rj_cases, unbalance_response_fn, case):
    ours = np.asarray(unbalance_response_fn(rj_cases[case], UNBALANCE_SPEEDS, UNBALANCE["node"],
                                            UNBALANCE["magnitude"], UNBALANCE["phase"]).response)
    theirs = ross_cases[case]["response"]
    scale = np.abs(theirs).max(0, keepdims=True)
    # Amplitudes (the brief) and, since both use f = Re(F e^{i w t}) with a
    # forward force m e w^2 e^{i phase} (1, -i), the complex values themselves.
    np.testing.assert_allclose(np.abs(ours), np.abs(theirs), rtol=0, atol=UNBALANCE_RTOL * scale.max())
    assert_below(np.abs(ours - theirs), UNBALANCE_RTOL * scale, or_equal=True)
