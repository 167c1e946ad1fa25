"""The Muszynska seal in the time domain.

1. The Jeffcott-rotor seal threshold (REFERENCE.md §3.2; Muszynska 1986):
   w_th = (1/tau) sqrt((K_r + K) / [M rho^2 + m_f (1 - rho)^2]), rho = D/(D + D_r),
   reproduced by the linear eigenvalues of an FE Jeffcott rotor and by long
   nonlinear time responses (decaying below w_th, growing above).
2. A linear rotor's steady-state time response equals `unbalance_response`.
"""

import numpy as np
import pytest

import rotorjax as rj
from margins import assert_above, assert_below

# REFERENCE.md §3.2 example: M = 50 kg, K_r = 2e7 N/m, D_r = 300 N s/m,
# K = 1e7 N/m, D = 2000 N s/m, m_f = 0.8 kg, tau = 0.45 -> 1979.1686 rad/s.
M, K_R, D_R, K0, D0, MF, TAU = 50.0, 2e7, 300.0, 1e7, 2000.0, 0.8, 0.45
W_TH = 1979.1686
# The FE Jeffcott rotor has a stiff but not rigid shaft (its bending adds
# compliance in series with K_r ~ 1e-5) and a light shaft (0.1 % of M):
# the threshold agrees with the 2-DOF closed form to 2e-4.
THRESHOLD_RTOL = 2e-4
NEWTON = dict(rtol=1e-10, atol=1e-16, max_iter=30)
# Steady state vs frequency domain: Newmark's phase error (w dt)^2/12 at 400
# steps per period is 2e-5; allow 1e-4 (the tolerance).
STEADY_RTOL = 1e-4


def jeffcott(seal=True):
    """Disk M at the middle node of a stiff, light 2-element shaft on two
    bearings (K_r/2, D_r/2 each); the seal at the disk node."""
    mat = rj.Material(rho=1.0, E=2e14, G_s=8e13)
    shaft = [rj.ShaftElement(0.1, 0.0, 0.05, mat) for _ in range(2)]
    disks = [rj.DiskElement(1, M, 0.5, 0.6)]
    bearings = [rj.BearingElement(0, kxx=K_R / 2, cxx=D_R / 2), rj.BearingElement(2, kxx=K_R / 2, cxx=D_R / 2)]
    seals = [rj.MuszynskaSeal(1, K0, D0, MF, TAU, 0.5, 2.0, 1e-3)] if seal else []
    return rj.Rotor(shaft, disks, bearings, seals)


def test_threshold_from_eigenvalues():
    res = rj.stability_threshold(jeffcott(), (500.0, 5000.0))
    np.testing.assert_allclose(float(res.speed), W_TH, rtol=THRESHOLD_RTOL)


def envelope_growth(speed, revolutions=400, steps=64):
    """Ratio of the seal-node orbit radius over the last and the first 20 revolutions."""
    rotor = jeffcott()
    dt = 2 * np.pi / speed / steps
    q0 = np.zeros(rotor.ndof)
    q0[4] = 1e-6  # 1 um initial displacement of the disk, no unbalance
    resp = rj.time_response(rotor, speed, revolutions * steps * dt, dt, (), (q0, np.zeros(rotor.ndof)),
                            save_every=4, solver=rj.PDIM(**NEWTON))
    r = np.hypot(np.asarray(resp.q[:, 4]), np.asarray(resp.q[:, 5]))
    n = 20 * steps // 4
    return r[-n:].max() / r[:n].max()


@pytest.mark.parametrize("factor, grows", [(0.97, False), (1.05, True)])
def test_threshold_from_long_time_response(factor, grows):
    growth = envelope_growth(factor * W_TH)
    # Growth rates at 0.97 and 1.05 w_th are about -1.3 and +1.1 1/s over ~1.2 s.
    if grows:
        assert_above(growth, 1.5)
    else:
        assert_below(growth, 0.5)


def test_time_response_steady_state_equals_unbalance_response():
    mat = rj.examples.steel()
    shaft = [rj.ShaftElement(0.25, 0.0, 0.05, mat) for _ in range(4)]
    rotor = rj.Rotor(shaft, [rj.DiskElement(2, 20.0, 0.1, 0.2)],
                     [rj.BearingElement(0, kxx=1e6, cxx=2000.0), rj.BearingElement(4, kxx=1e6, cxx=2000.0)])
    speed, unb = 150.0, [rj.Unbalance(2, 1e-3, 0.3)]
    Q = np.asarray(rj.unbalance_response(rotor, [speed], unbalance=unb).response[0])
    x0 = (np.real(Q), np.real(1j * speed * Q))
    dt = 2 * np.pi / speed / 400
    resp = rj.time_response(rotor, speed, 4000 * dt, dt, unb, x0, save_every=10)
    t = np.asarray(resp.t)
    ref = np.real(Q[None, :] * np.exp(1j * speed * t)[:, None])
    err = np.max(np.abs(np.asarray(resp.q) - ref)) / np.max(np.abs(ref))
    assert_below(err, STEADY_RTOL, or_equal=True)
