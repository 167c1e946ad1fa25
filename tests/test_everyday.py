"""The analyses of issue 25 ("the analyses rotordynamicists run every day"): neutral stability,
frequency and forced response with probes, amplification factors and separation margins.

Tiers (STYLE.md rule 27): analytic closed forms (the neutral band, the single-DOF and Jeffcott
amplification factors, API 617's separation-margin rule by hand), ROSS 2.3 as a reference
(``run_freq_response``, ``run_forced_response`` and its probe readings on ``rotor_example`` and
``compressor_example``), and gradients against central differences.
"""

from types import SimpleNamespace

import numpy as np
import pytest
from bad_input import raises_naming as _bad

import rotorjax as rj
from rotorjax import RESULTS
from margins import assert_below

rs = pytest.importorskip("ross")

# ---- tolerances (each named once) ------------------------------------------
# rotorjax vs ROSS 2.3 (FRF, forced response, probe readings): the bound, relative to the
# largest |value| of each compared curve. Both codes solve the same dynamic stiffness (the element
# matrices agree to ~1e-15, tests/test_ross.py) with LAPACK; observed 1e-14 (rotor_example) and
# 1.4e-12 (compressor_example).
ROSS_RTOL = 1e-6

# ---- neutral is not unstable -----------------------------------------------

def _readme_rotor(c=0.0, kxy=0.0):
    """The README's first example (an undamped 6-element rotor), with bearing damping `c` (N s/m)
    and cross-coupling `kxy` (N/m) added."""
    steel = rj.Material(rho=7810, E=211e9, G_s=81.2e9)
    shaft = [rj.ShaftElement(0.25, idl=0.0, odl=0.05, material=steel, eta_v=0.0) for _ in range(6)]
    disks = [rj.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28)]
    bearings = [rj.BearingElement(n, kxx=1e6, cxx=c, kxy=kxy) for n in (0, 6)]
    return rj.Rotor(shaft, disks, bearings)


@pytest.mark.parametrize("method", [rj.GridBisection(), rj.BatchNewton()], ids=["GridBisection", "BatchNewton"])
def test_neutral_stable_unstable_verdicts(method):
    """The README rotor undamped is neutral (not 'already unstable'); 1e-3 N s/m of bearing
    damping makes it stable and 1 N/m of cross-coupling (1e-6 of kxx) unstable. Both lie far
    outside the round-off band (about 7e-9 1/s here; the damped rotor's least-damped growth rate
    is -1.7e-6 1/s or less, test_neutral_band_is_round_off): the verdicts are not a tolerance's
    choice."""
    threshold = lambda rotor, speed_range, throw: rj.stability_threshold(rotor, speed_range, method=method,
                                                                        throw=throw)
    neutral = threshold(_readme_rotor(), (10.0, 5000.0), throw=False)
    assert neutral.result == RESULTS.neutral_in_range and np.isinf(float(neutral.speed))
    assert "neutral" in neutral.message()
    stable = threshold(_readme_rotor(c=1e-3), (10.0, 5000.0), throw=False)
    assert stable.result == RESULTS.stable_in_range
    unstable = threshold(_readme_rotor(kxy=1.0), (10.0, 5000.0), throw=False)
    assert unstable.result == RESULTS.unstable_at_start and float(unstable.speed) == 10.0


def test_neutral_band_is_round_off():
    """The band is NEUTRAL_EPS_MULTIPLE n eps max|lambda| (stability.py's docstring): the undamped
    rotor's round-off real parts (LAPACK geev on its first-order matrix, at three speeds) lie inside
    it with a margin of at least 10 (measured: 280), the damped rotor's least-damped growth rate more
    than 100 times outside it (measured: 240 to 430)."""
    from rotorjax._analysis.modal import state_matrix
    from rotorjax._analysis.stability import NEUTRAL_EPS_MULTIPLE
    from rotorjax._model.assembly import assemble_jit  # one program for both rotors (eager ops compile one by one)

    for c, inside in ((0.0, True), (1e-3, False)):
        rotor = _readme_rotor(c=c)
        for speed in (10.0, 1000.0, 5000.0):
            sm = assemble_jit(rotor, np.asarray(speed))  # an array: one trace for every speed
            lam = np.linalg.eigvals(np.asarray(state_matrix(sm.M, sm.damping(), sm.stiffness(0.0))))
            band = NEUTRAL_EPS_MULTIPLE * lam.size * np.finfo(float).eps * np.max(np.abs(lam))
            least = np.max(lam.real) if inside else np.max(lam.real[np.abs(lam.imag) > 0])
            if inside:  # an undamped rotor's round-off: at most a tenth of the band
                assert_below(np.max(np.abs(lam.real)), 0.1 * band, or_equal=True)
            else:
                assert least < -100 * band


# ---- frequency and forced response against ROSS 2.3 -------------------------

ROSS_DOF = {"x": 0, "y": 1, "alpha": 3, "beta": 4}  # rotorjax's DOF names in ROSS's 6 DOF per node
EXAMPLE_SPEEDS = np.linspace(10.0, 1000.0, 8)  # rad/s
# compressor_example at two of its bearing-table speeds (tests/test_ross_interop.py: COMPRESSOR_SPEEDS)
COMPRESSOR_SPEEDS = np.array([733.0382858376184, 942.4777960769379])


def _ross_index(node, name):
    return 6 * node + ROSS_DOF[name]


def _ross_lateral(n_nodes):
    return np.array([_ross_index(n, d) for n in range(n_nodes) for d in ("x", "y", "alpha", "beta")])


def _relative(ours, theirs):
    return np.max(np.abs(np.asarray(ours) - theirs)) / np.max(np.abs(theirs))


@pytest.fixture(scope="module")
def ross_example():
    theirs = rs.rotor_example()
    return theirs, rj.from_ross(theirs)


@pytest.fixture(scope="module")
def ross_compressor():
    theirs = rs.compressor_example()
    return theirs, rj.from_ross(theirs, extrapolation="hold")


def _check_frf(theirs, ours, speeds, inputs, outputs):
    """Every kind of FRF between `inputs` and `outputs` against ROSS's run_freq_response (whose
    freq_resp[o, i, k] is the response of DOF o to a unit force on DOF i at speed_range[k])."""
    ref = theirs.run_freq_response(speed_range=speeds)
    for kind, array in (("receptance", ref.freq_resp), ("mobility", ref.velc_resp), ("accelerance", ref.accl_resp)):
        res = rj.frequency_response(ours, speeds, inputs, outputs, kind=kind, reduction=None)
        assert bool(res.success)
        for i, a in enumerate(inputs):
            for o, b in enumerate(outputs):
                expected = array[_ross_index(*b), _ross_index(*a), :]
                assert_below(_relative(res.at(b, a), expected), ROSS_RTOL, (kind, a, b), or_equal=True)
                assert_below(_relative(res.response[:, o, i], expected), ROSS_RTOL, or_equal=True)


def _check_forced(theirs, ours, speeds, probe):
    """Two harmonic forces (x and y of one node, different phases) against run_forced_response,
    and the reading at `probe` against ROSS's Orbit.calculate_amplitude (what ROSS's
    data_magnitude / data_phase call per speed for a Probe), called on ROSS's own response."""
    node = probe.node
    F = np.zeros((theirs.ndof, len(speeds)), complex)
    F[_ross_index(node, "x")] = 10.0 * np.exp(0.4j)
    F[_ross_index(node, "y")] = 5.0 * np.exp(-0.2j)
    ref = theirs.run_forced_response(force=F, speed_range=speeds)
    res = rj.forced_response(ours, speeds, [rj.HarmonicForce(node, "x", 10.0, 0.4),
                                            rj.HarmonicForce(node, "y", 5.0, -0.2)], reduction=None)
    assert bool(res.success)
    assert_below(_relative(res.response, ref.forced_resp[_ross_lateral(ours.n_nodes)].T), ROSS_RTOL, or_equal=True)
    read = res.at(probe)
    ross_read = [rs.results.Orbit.calculate_amplitude(
        SimpleNamespace(ru_e=ref.forced_resp[_ross_index(node, "x"), k],
                        rv_e=ref.forced_resp[_ross_index(node, "y"), k]), float(probe.angle))
        for k in range(len(speeds))]
    amp, phase = (np.array(v) for v in zip(*ross_read))
    assert_below(_relative(read.peak, amp), ROSS_RTOL, or_equal=True)
    np.testing.assert_allclose(np.asarray(read.peak_to_peak), 2 * amp, rtol=ROSS_RTOL)
    # ROSS's phase lag 2 pi - mod(arg a, 2 pi) lies in (0, 2 pi]: the same angle modulo 2 pi
    assert_below(np.max(np.abs(np.angle(np.exp(1j * (np.asarray(read.phase) - phase))))), ROSS_RTOL, or_equal=True)


def test_frequency_and_forced_response_match_ross_rotor_example(ross_example):
    theirs, ours = ross_example
    _check_frf(theirs, ours, EXAMPLE_SPEEDS, [(2, "x"), (4, "y")], [(2, "x"), (3, "y"), (6, "beta")])
    _check_forced(theirs, ours, EXAMPLE_SPEEDS, rj.Probe(4, 0.7))


def test_figures(ross_example, tmp_path):
    """The three figures render and are written (programs compiled by the tests above)."""
    from rotorjax import plotting

    _, ours = ross_example
    frf = rj.frequency_response(ours, EXAMPLE_SPEEDS, [(2, "x")], [(2, "x"), (3, "y")], reduction=None)
    plotting.frequency_response_bode(frf, path=tmp_path / "frf.png")
    forced = rj.forced_response(ours, EXAMPLE_SPEEDS, [rj.HarmonicForce(4, "x", 10.0)], reduction=None)
    plotting.probe_response(forced, [rj.Probe(4, 0.7), rj.Probe(4, 0.7 + np.pi / 2)], path=tmp_path / "probe.png")
    rotor, wn = _case("single_dof", 0.05)
    plotting.separation_margins(_margins(rotor, wn, (0.3, 0.8)), path=tmp_path / "margins.png")
    assert all((tmp_path / name).stat().st_size > 0 for name in ("frf.png", "probe.png", "margins.png"))


def test_frequency_and_forced_response_match_ross_compressor(ross_compressor):
    """The 224-DOF compressor (tabulated bearings and seals, parallel layers) at two table speeds,
    on the full model; one input column, so the FRF and the forced response share one compiled
    program."""
    theirs, ours = ross_compressor
    ref = theirs.run_freq_response(speed_range=COMPRESSOR_SPEEDS)
    outputs = [(10, "x"), (20, "y"), (30, "y"), (30, "beta")]
    res = rj.frequency_response(ours, COMPRESSOR_SPEEDS, [(30, "y")], outputs, reduction=None)
    for o, b in enumerate(outputs):
        assert_below(_relative(res.response[:, o, 0], ref.freq_resp[_ross_index(*b), _ross_index(30, "y"), :]),
                     ROSS_RTOL, or_equal=True)
    _check_forced(theirs, ours, COMPRESSOR_SPEEDS, rj.Probe(30, -0.4))


# ---- amplification factors and separation margins ----------------------------------------------
#
# One 2-element rotor structure for every case (one compilation): a disk of mass J_M at the midspan
# node of a near-massless Euler-Bernoulli shaft, supports at both ends and a damper at the disk.
# - Jeffcott: a flexible shaft (k = 48 EI / L^3) on stiff pins, damped at the disk;
# - single-DOF-like: a near-rigid shaft (E x 1e3, 300 x the springs) on two soft springs, damped at the disk.
# By symmetry the disk does not tilt, so both are the single-DOF unbalance problem
# m x'' + c x' + k x = m e w^2 cos(w t), whose amplitude is m e r^2 / (m |1 - r^2 + 2 i zeta r|).

# AF against the exact half-power factor of the single-DOF unbalance response (roots by brentq):
# the finite-element model differs from it by the pins' and the shaft's residual mass and
# flexibility, measured 4e-8; 1e-6 leaves margin. Against 1/(2 zeta): the 1e-3, the
# closed form's own error being O(zeta^2) = 1e-4 at zeta = 0.01.
AF_EXACT_RTOL = 1e-6
AF_RTOL = 1e-3
# Separation margins (per cent) against API 617's rule by hand on the exact single-DOF peak and
# AF: the same 1e-6 model difference, in the per-cent units of the rule.
MARGIN_ATOL = 1e-4
# Gradients against central differences (relative step FD_STEP): the roots are converged to
# round-off (~1e-13), so the difference quotient carries ~1e-9 of round-off and O(FD_STEP^2)
# truncation; 1e-5 is the bound.
GRAD_RTOL = 1e-5
FD_STEP = 1e-4

J_E, J_D, J_L, J_M = 211e9, 0.02, 0.5, 10.0
J_EI = J_E * np.pi * J_D**4 / 64
J_PIN = 1e9  # N/m: 1600 x the shaft, and a dynamic stiffness conditioned well enough for differences
J_UNBALANCE = 1e-4  # kg m


def _two_node(c, k_support, E):
    mat = rj.Material(rho=1e-2, E=E, Poisson=0.3)
    shaft = [rj.ShaftElement(J_L / 2, 0.0, J_D, mat, shear_effects=False, rotary_inertia=False) for _ in range(2)]
    bearings = [rj.BearingElement(0, kxx=k_support, cxx=0.0), rj.BearingElement(2, kxx=k_support, cxx=0.0),
                rj.BearingElement(1, kxx=0.0, cxx=c)]
    return rj.Rotor(shaft, [rj.DiskElement(1, J_M, 0.05, 0.1)], bearings)


def _case(kind, zeta):
    """(rotor, natural frequency rad/s) of a Jeffcott or single-DOF-like rotor of damping ratio zeta."""
    if kind == "jeffcott":
        k, support, E = 1 / (J_L**3 / (48 * J_EI) + 1 / (2 * J_PIN)), J_PIN, J_E
    else:
        support, E = 2e6, 1e3 * J_E
        k = 1 / (J_L**3 / (48 * E * np.pi * J_D**4 / 64) + 1 / (2 * support))
    c = 2 * zeta * np.sqrt(k * J_M)
    return _two_node(c, support, E), np.sqrt(k / J_M)


def _exact(zeta):
    """Peak r_c = w_c / w_n and half-power AF of the single-DOF unbalance response."""
    from scipy.optimize import brentq

    a = lambda r: r**2 / np.hypot(1 - r**2, 2 * zeta * r)
    rc = 1 / np.sqrt(1 - 2 * zeta**2)
    r1 = brentq(lambda r: a(r) - a(rc) / np.sqrt(2), 0.2, rc)
    r2 = brentq(lambda r: a(r) - a(rc) / np.sqrt(2), rc, 5.0)
    return rc, rc / (r2 - r1)


def _margins(rotor, wn, operating):
    """separation_margins on 301 speeds over 0.2..2 w_n (the same shape for every case)."""
    speeds = np.linspace(0.2 * wn, 2.0 * wn, 301)
    return rj.separation_margins(rotor, speeds, [rj.Unbalance(1, J_UNBALANCE)], [rj.Probe(1, 0.0)],
                                 tuple(f * wn for f in operating), num_peaks=1)


def _api_rule(rc, af, lo, hi):
    """API 617's separation margin by hand (fractions of w_n): (required, actual) per cent."""
    if af < 2.5:
        return 0.0, (100 * (lo - rc) / lo if rc < lo else 100 * (rc - hi) / hi)
    if rc < lo:
        return 17 * (1 - 1 / (af - 1.5)), 100 * (lo - rc) / lo
    return 10 + 17 * (1 - 1 / (af - 1.5)), 100 * (rc - hi) / hi


@pytest.mark.parametrize("kind", ["single_dof", "jeffcott"])
def test_amplification_factor_closed_form(kind):
    zeta = 0.01
    rotor, wn = _case(kind, zeta)
    res = _margins(rotor, wn, (1.2, 1.5))
    rc, af = _exact(zeta)
    np.testing.assert_allclose(float(res.peak_speed[0, 0]), rc * wn, rtol=AF_EXACT_RTOL)
    np.testing.assert_allclose(float(res.amplification_factor[0, 0]), af, rtol=AF_EXACT_RTOL)
    np.testing.assert_allclose(float(res.amplification_factor[0, 0]), 1 / (2 * zeta), rtol=AF_RTOL)


@pytest.mark.parametrize("zeta, operating", [(0.01, (1.2, 1.5)),   # a peak below the operating range
                                             (0.05, (0.3, 0.8)),   # above it
                                             (0.25, (1.3, 1.6))])  # critically damped (AF ~ 2 < 2.5)
def test_separation_margin_by_hand(zeta, operating):
    rotor, wn = _case("single_dof", zeta)
    res = _margins(rotor, wn, operating)
    rc, af = _exact(zeta)
    required, actual = _api_rule(rc, af, *operating)
    np.testing.assert_allclose(float(res.required_margin[0, 0]), required, atol=MARGIN_ATOL)
    np.testing.assert_allclose(float(res.margin[0, 0]), actual, atol=MARGIN_ATOL)
    assert bool(res.passes[0, 0]) == (af < 2.5 or actual >= required)


def _central(fn, x):
    h = FD_STEP * x
    return (fn(x + h) - fn(x - h)) / (2 * h)


def test_separation_margin_gradient():
    """d(margin - required margin)/d(damper c) and d/d(support stiffness) of the single-DOF-like
    rotor's peak below the operating range: the peak speed, both half-power roots and the rule,
    all through the implicit function theorem."""
    import jax

    zeta, support = 0.01, 2e6
    _, wn = _case("single_dof", zeta)
    c0 = float(_case("single_dof", zeta)[0].bearing_elements[2].coefficients[4, 0])
    speeds = np.linspace(0.2 * wn, 2.0 * wn, 301)

    def excess(c, k):
        res = rj.separation_margins(_two_node(c, k, 1e3 * J_E), speeds, [rj.Unbalance(1, J_UNBALANCE)],
                                    [rj.Probe(1, 0.0)], (1.2 * wn, 1.5 * wn), num_peaks=1, throw=False)
        return res.margin[0, 0] - res.required_margin[0, 0]

    d_c, d_k = jax.grad(excess, argnums=(0, 1))(c0, support)
    np.testing.assert_allclose(float(d_c), _central(lambda c: float(excess(c, support)), c0), rtol=GRAD_RTOL)
    np.testing.assert_allclose(float(d_k), _central(lambda k: float(excess(c0, k)), support), rtol=GRAD_RTOL)


def test_frf_peak_gradient():
    """The largest sampled |H_xx| at the disk of the Jeffcott rotor (1 input, 301 frequencies at one
    speed) in the damper and the pins' stiffness: reverse mode through the vectorised solve."""
    import jax

    rotor, wn = _case("jeffcott", 0.02)
    c0 = float(rotor.bearing_elements[2].coefficients[4, 0])
    freqs = np.linspace(0.9 * wn, 1.1 * wn, 301)  # the shape of test_new_values_do_not_retrace's FRF

    def peak(c, k):
        res = rj.frequency_response(_two_node(c, k, J_E), 0.5 * wn, [(1, "x")], [(1, "x")], frequencies=freqs)
        return jnp.max(res.magnitude())

    import jax.numpy as jnp

    d_c, d_k = jax.grad(peak, argnums=(0, 1))(c0, J_PIN)
    np.testing.assert_allclose(float(d_c), _central(lambda c: float(peak(c, J_PIN)), c0), rtol=GRAD_RTOL)
    np.testing.assert_allclose(float(d_k), _central(lambda k: float(peak(c0, k)), J_PIN), rtol=GRAD_RTOL)


# ---- bad input: a ValueError naming the field, the value and the fix, before anything compiles --

def test_bad_input_names_the_field():
    rotor, wn = _case("jeffcott", 0.01)  # nodes 0..2
    speeds = np.linspace(0.2 * wn, 2.0 * wn, 301)
    unb, probe = [rj.Unbalance(1, J_UNBALANCE)], [rj.Probe(1, 0.0)]
    margins = lambda **kw: rj.separation_margins(**{**dict(rotor=rotor, speeds=speeds, unbalance=unb, probes=probe,
                                                           operating_range=(0.5 * wn, 1.5 * wn)), **kw})
    _bad(lambda: margins(operating_range=(0.1 * wn, 1.5 * wn)), "operating_range", "outside the analysed speeds",
         "widen speeds")
    _bad(lambda: margins(operating_range=(1.5 * wn, 0.5 * wn)), "operating_range", "N_min <= N_mc")
    _bad(lambda: margins(probes=[rj.Probe(7, 0.0)]), "Probe.node=7", "off the shaft", "nodes 0..2")
    _bad(lambda: margins(unbalance=[rj.Unbalance(5, 1e-4)]), "Unbalance.node=5", "off the shaft")
    _bad(lambda: margins(speeds=speeds[::-1]), "speeds", "increasing")
    _bad(lambda: rj.HarmonicForce(1, "z", 10.0), "HarmonicForce.direction='z'", "'x' or 'y'")
    _bad(lambda: rj.HarmonicForce(1, "x", -1.0), "HarmonicForce.magnitude", ">= 0")
    _bad(lambda: rj.forced_response(rotor, speeds, [rj.HarmonicForce(3, "x", 1.0)]), "HarmonicForce.node=3",
         "off the shaft")
    _bad(lambda: rj.forced_response(rotor, speeds, [rj.HarmonicForce(1, "x", 1.0)], frequency=-1.0), "frequency",
         ">= 0")
    _bad(lambda: rj.frequency_response(rotor, 10.0, [(1, "z")], [(1, "x")]), "inputs[0] direction='z'")
    _bad(lambda: rj.frequency_response(rotor, 10.0, [(4, "x")], [(1, "x")]), "inputs[0] node=4", "off the shaft")
    _bad(lambda: rj.frequency_response(rotor, 10.0, [(1, "x")], [rj.Probe(9, 0.0)]), "Probe.node=9")
    _bad(lambda: rj.frequency_response(rotor, 10.0, [(1, "x")], [(1, "x")], kind="compliance"), "kind='compliance'",
         "receptance")
    _bad(lambda: rj.frequency_response(rotor, [1.0, 2.0], [(1, "x")], [(1, "x")], frequencies=[1.0, 2.0, 3.0]),
         "speeds has 2 values and frequencies 3")
    _bad(lambda: rj.Probe(1, float("nan")), "Probe.angle")
    _bad(lambda: rj.api_unbalance(1, -5.0, 1000.0), "api_unbalance: mass")
    read = rj.ForcedResponseResults(speeds=speeds[:2], frequencies=speeds[:2], response=np.zeros((2, 12), complex),
                                    error=np.zeros(2), result=RESULTS.successful)
    _bad(lambda: read.at(rj.Probe(3, 0.0)), "Probe.node=3", "off the shaft")


def test_api_unbalance():
    """U = 6350 W / N g mm with W kg and N rpm: 100 kg at 10 000 rpm is 63.5 g mm = 6.35e-5 kg m."""
    u = rj.api_unbalance(3, 100.0, 10000 * 2 * np.pi / 60)
    assert u.node == 3
    np.testing.assert_allclose(float(u.magnitude), 6.35e-5, rtol=1e-12)
    np.testing.assert_allclose(float(rj.api_unbalance(3, 100.0, 10000 * 2 * np.pi / 60, factor=2).magnitude),
                               1.27e-4, rtol=1e-12)


def test_new_values_do_not_retrace():
    """A second call with new physical values (damping, force, frequency, operating range) reuses
    the compiled program: no new traces (JAX's trace events, as tests/test_compile.py counts them)."""
    import jax
    from jax import monitoring

    traces = []
    monitoring.register_event_duration_secs_listener(
        lambda name, duration, **kw: traces.append(name) if name == "/jax/core/compile/jaxpr_trace_duration" else None)
    (r1, wn), (r2, _) = _case("single_dof", 0.05), _case("single_dof", 0.02)
    speeds = np.linspace(0.2 * wn, 2.0 * wn, 301)
    calls = [
        lambda r, a: rj.frequency_response(r, speeds, [(1, "x")], [(1, "x"), rj.Probe(1, a)], frequencies=a * wn),
        lambda r, a: rj.forced_response(r, speeds, [rj.HarmonicForce(1, "y", 3.0 * a, a)], frequency=a * wn).at(
            rj.Probe(1, a)).peak,
        lambda r, a: _margins(r, wn, (0.3 * a + 0.9, 1.5)).margin,
    ]
    for call in calls:
        jax.block_until_ready(call(r1, 0.5))
        before = len(traces)
        jax.block_until_ready(call(r2, 0.7))
        assert len(traces) == before, f"{len(traces) - before} new traces"
