"""Exact gradients of the onset speed w_s on the turbopump with the nonlinear seal.

dw_s/dL, dw_s/dR (seal length and radius, Black–Childs coefficients through
`examples.turbopump(..., seal_length, seal_radius)`) and dw_s/dk (turbine-end
support stiffness) from `jax.jacfwd` of `onset_speed` (implicit function theorem on the shooting fixed point and on
max|mu| = 1) against central finite differences of w_s, each w_s solved to a
relative tolerance of 1e-12, at the paper's two designs k = 1.5e7 and 6.5e7 N/m.
The finite-difference values are plain calls: one compiled search serves all.
"""

import jax
import jax.numpy as jnp
import numpy as np

import rotorjax as rj

# Central differences with relative step 1e-4 in L and R: truncation ~ (1e-4)^2
# times the curvature scale, plus root noise 1e-12 w_s / (1e-4 p): well below
# 1e-4. In k the step is 1e-6: the designs sit at the ends of the damping
# factors' C1 knee (`examples.design_factor`), where the curvature jumps, so
# a central difference has a first-order error h / (4 knee) in the factor's
# slope (3e-4 relative at h = 1e-4 k); at 1e-6 it is 3e-6, and the root noise
# 1e-12 / 1e-6 = 1e-6.
GRADIENT_RTOL = 1e-4
FD_STEP = np.array([1e-4, 1e-4, 1e-6])
# Few steps per period keep the test fast; the gradient check is of the same
# discrete model either way.
SETTINGS = rj.ShootingSettings(steps_per_period=16)
UNBALANCE = tuple(rj.examples.turbopump_unbalance())


def onset(p):
    L, R, k = p
    rotor = rj.examples.turbopump(k, seal=True, seal_length=L, seal_radius=R)
    return rj.onset_speed(rotor, UNBALANCE, (2500.0, 12000.0), n_bracket=5, settings=SETTINGS,
                          tol=1e-12, throw=False).speed


def test_onset_gradients_match_finite_differences():
    base = np.array([[0.021, 0.0453, 1.5e7], [0.021, 0.0453, 6.5e7]])
    values = np.zeros((2, 3, 2))
    for b, p in enumerate(base):
        for i in range(3):
            for s, sign in enumerate((1, -1)):
                q = p.copy()
                q[i] += sign * FD_STEP[i] * p[i]
                values[b, i, s] = float(onset(jnp.asarray(q)))
    fd = (values[..., 0] - values[..., 1]) / (2 * FD_STEP * base)
    assert np.all(np.isfinite(values))
    forward = np.stack([np.asarray(jax.jacfwd(onset)(jnp.asarray(p))) for p in base])
    np.testing.assert_allclose(forward, fd, rtol=GRADIENT_RTOL)

