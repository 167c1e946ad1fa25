"""API 617 Level I stability screening (issue 25 item 4): `api_level1` and Wachel's `Impeller`.

References: ROSS 2.3's ``Rotor.run_level1`` on ``ross.rotor_example()`` (undamped, and with 300 N s/m
in both bearings) and ROSS's own Q_0 (brentq on its run_level1 log dec), stored in
``tests/data/level1_ross.json`` (regenerate: ``python tests/data/make_level1_ross.py``; ROSS's
first run_modal compiles numba kernels for ~15 s, so it is not run here); Wachel's formula by hand
and the value of the doctest of ROSS's former ``ross/api_report.py``; central differences.

One compiled structure for every primal call (rotor_example's 7 nodes, 2 bearings plus the applied
coupling, one impeller, n_grid = 5) and one forward-mode derivative.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from bad_input import raises_naming as _bad

import rotorjax as rj
from rotorjax import RESULTS
from margins import assert_below

rs = pytest.importorskip("ross")

# ---- tolerances (each named once) ------------------------------------------
# The sweep against ROSS, relative to the curve's largest |log dec|, and Q_0 against ROSS's brentq
# root: the bound. Both codes solve the same eigenproblem (element matrices equal to ~1e-15,
# tests/test_ross.py); measured 1e-9 (the sweep; ROSS's sparse shift-invert eigs) and 3e-11 (Q_0).
ROSS_RTOL = 1e-6
# Wachel's formula against its hand evaluation: the same arithmetic in another order.
HAND_RTOL = 1e-12
# Against the stage torque P / Omega: API's C = 9.55 rounds 60 / (2 pi) = 9.5493 (6e-5 relative).
TORQUE_RTOL = 1e-4
# Gradients against central differences (relative step FD_STEP): Q_0 converged to ~1e-12 of the
# range, so the quotient carries ~1e-8 of round-off plus O(FD_STEP^2) truncation; the bound.
GRAD_RTOL = 1e-5
FD_STEP = 1e-4

REF = json.loads((Path(__file__).parent / "data" / "level1_ross.json").read_text())
# One stage for Q_A (its numbers only set Q_A and the verdict, not the sweep).
STAGE = dict(power=2e5, speed=500.0, diameter=0.28, width=0.02, density_suction=10.0, density_discharge=15.0)


def _rotor(damping):
    """ross.rotor_example() through from_ross, its bearings' damping set to `damping` (N s/m) as the
    generator of the reference data builds it on the ROSS side."""
    r = rs.rotor_example()
    if damping:
        r = rs.Rotor(r.shaft_elements, r.disk_elements,
                     [rs.BearingElement(n, kxx=1e6, kyy=0.8e6, cxx=damping) for n in (0, 6)])
    return rj.from_ross(r)


def _level1(rotor, **kw):
    kw = {"cross_coupling_range": tuple(REF["range"]), "n_grid": REF["num"], "throw": False, **kw}
    return rj.api_level1(rotor, REF["node"], REF["speed"], [rj.Impeller(**STAGE)], **kw)


def _wachel(power, speed, diameter, width, density_suction, density_discharge):
    """q_A = B_c C P / (D_c H_c N) (rho_d / rho_s), B_c = 3, C = 9.55, N in rpm (by hand)."""
    return 3.0 * 9.55 * power / (diameter * width * speed * 30 / np.pi) * density_discharge / density_suction


def _relative(ours, theirs):
    return np.max(np.abs(np.asarray(ours) - theirs)) / np.max(np.abs(theirs))


def test_sweep_and_q0_match_ross(tmp_path):
    """The log dec sweep on both rotors and Q_0 of the damped one against ROSS 2.3; the figure."""
    from rotorjax import plotting

    for case, damping in (("undamped", 0.0), ("damped", REF["damping"])):
        res = _level1(_rotor(damping))
        np.testing.assert_array_equal(np.asarray(res.cross_coupling), REF[case]["stiffness"])
        assert_below(_relative(res.log_dec, REF[case]["log_dec"]), ROSS_RTOL, case, or_equal=True)
        np.testing.assert_allclose(float(res.qa), _wachel(**STAGE), rtol=HAND_RTOL)
    assert res.result == RESULTS.successful
    np.testing.assert_allclose(float(res.q0), REF["damped"]["q0"], rtol=ROSS_RTOL)
    np.testing.assert_allclose(float(res.ratio), REF["damped"]["q0"] / _wachel(**STAGE), rtol=ROSS_RTOL)
    # Q_A (3.2e5 N/m) is far above Q_0 (1.7e4 N/m): log dec negative there, Level II required.
    assert float(res.log_dec_qa) < 0 and bool(res.level2_required)
    plotting.level1_stability(res, path=tmp_path / "level1.png")
    assert (tmp_path / "level1.png").stat().st_size > 0


def test_undamped_rotor_is_neutral_not_unstable():
    """ross.rotor_example() has no damping: at Q = 0 its first forward mode's log dec is round-off
    (ROSS: 1e-16), inside the neutral band, so Q_0 is 0 with RESULTS.level1_neutral, not
    'unstable without coupling'; with throw=True that is raised with the message."""
    res = _level1(_rotor(0.0))
    assert abs(float(res.log_dec[0])) < 1e-9  # the band here: 2 pi 10 n eps rho / wd ~ 5e-10 ... 1e-9
    assert res.result == RESULTS.level1_neutral and float(res.q0) == 0.0
    assert bool(res.level2_required) and "neutral" in res.message()
    with pytest.raises(RuntimeError, match="neutral"):
        _level1(_rotor(0.0), throw=True)


def test_wachel_by_hand():
    """Two stages summed: the value of ROSS's former api_report.py doctest (D = 0.35 m, H = 0.08 m,
    P = 10 kW, 1000 rpm, density ratios 1.11 and 1.14: Q_A = 23022.32142857143 N/m), and each stage
    against the stage torque P / Omega form B_c T / (D_c H_c) (rho_d / rho_s)."""
    omega = 1000 * np.pi / 30
    stages = [rj.Impeller(1e4, omega, 0.35, 0.08, 1.0, ratio) for ratio in (1.11, 1.14)]
    total = sum(float(s.anticipated_cross_coupling()) for s in stages)
    np.testing.assert_allclose(total, 23022.32142857143, rtol=HAND_RTOL)
    for s, ratio in zip(stages, (1.11, 1.14)):
        np.testing.assert_allclose(float(s.anticipated_cross_coupling()), 3 * 1e4 / omega / (0.35 * 0.08) * ratio,
                                   rtol=TORQUE_RTOL)


def test_q0_gradient():
    """dQ_0/dc and d(log dec at Q_A)/dc in the bearings' damping c, forward mode (the implicit
    function theorem on the log dec root; the eigenvalue perturbation formula), against central
    differences."""
    import jax

    base = _rotor(REF["damping"])

    def outputs(c):
        bearings = [rj.BearingElement(n, kxx=1e6, kyy=0.8e6, cxx=c) for n in (0, 6)]
        res = _level1(rj.Rotor(base.shaft_elements, base.disk_elements, bearings),
                      cross_coupling_range=(0.0, 4e5))  # Q_A = 3.2e5 inside, Q_0 bracketed
        return res.q0, res.log_dec_qa

    c0 = REF["damping"]
    _, (dq0, dld) = jax.jvp(outputs, (c0,), (1.0,))
    h = FD_STEP * c0
    (qp, lp), (qm, lm) = outputs(c0 + h), outputs(c0 - h)
    np.testing.assert_allclose(float(dq0), (float(qp) - float(qm)) / (2 * h), rtol=GRAD_RTOL)
    np.testing.assert_allclose(float(dld), (float(lp) - float(lm)) / (2 * h), rtol=GRAD_RTOL)


def test_bad_input_names_the_field():
    rotor = _rotor(0.0)  # nodes 0..6
    _bad(lambda: rj.Impeller(**{**STAGE, "power": -1.0}), "Impeller.power=-1.0", "> 0 W")
    _bad(lambda: rj.Impeller(**{**STAGE, "density_suction": -2.0}), "Impeller.density_suction=-2.0", "> 0 kg/m³")
    _bad(lambda: rj.Impeller(**{**STAGE, "density_discharge": 0.0}), "Impeller.density_discharge=0.0")
    _bad(lambda: rj.Impeller(**{**STAGE, "width": float("nan")}), "Impeller.width", "finite")
    level1 = lambda **kw: rj.api_level1(**{**dict(rotor=rotor, node=3, speed=500.0,
                                                  impellers=[rj.Impeller(**STAGE)]), **kw})
    _bad(lambda: level1(node=9), "node=9", "off the shaft", "0..6")
    _bad(lambda: level1(speed=0.0), "api_level1: speed=0.0", "> 0 rad/s")
    _bad(lambda: level1(impellers=[]), "impellers is empty", "rj.Impeller")
    _bad(lambda: level1(impellers=[STAGE]), "impellers[0]=dict")
    _bad(lambda: level1(cross_coupling_range=(2e4, 1e4)), "cross_coupling_range", "lo < hi")
    _bad(lambda: level1(cross_coupling_range=(-1.0, 1e4)), "cross_coupling_range lo", "0 N/m")
