"""Reduced stability thresholds and critical speeds (`rj.ModalReduction`, issue 22) against the
full model (``reduction=None``).

`stability_threshold` and `critical_speeds` build one basis per call and solve every speed of
their searches on it, with the critical eigenvalue corrected by the full model's residual
(``rotorjax._analysis.reduction``). As in ``tests/test_reduction.py`` the rotors are small (44
DOFs) with a basis deliberately smaller than the model, so that the reduction, its estimates
and its reporting are exercised without large compiles; the 224-DOF ``compressor_example`` is
compared once. Few distinct programs are compiled: every call on the small rotor shares its
structure, and the parameter changes of the central differences reuse the compiled search.
"""

import warnings

import equinox as eqx
import jax
import numpy as np
import pytest

import rotorjax as rj
from rotorjax._infra.results import RESULTS

from random_rotors import random_rotor
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# The contract: the reduced analyses within 1e-6 (relative) of the full model.
REDUCED_RTOL = 1e-6
# The reported error estimate tracks the actual one; allow a factor on top of it (the
# estimate is the size of the next term of the correction, conservative on the compressor).
ESTIMATE_FACTOR = 10.0
# The full model's own threshold is exact to round-off only: the two full methods (GridBisection,
# BatchNewton) differ by 5.5e-9 relative on the rotor below (a growth-rate slope of 6e-4 1/s per
# rad/s turns Re lambda's round-off, ~3e-10 1/s, into 5e-7 rad/s).
FULL_ROUNDOFF = 1e-8
# Gradient vs central differences (STYLE rule 27 g) ≤ 1e-5. The step is 1e-3 relative, not 1e-6:
# the threshold itself is exact only to ~1e-9 relative (above), which a 1e-6 step would turn into
# a 1e-3 error of the difference; at 1e-3 that noise is ~2e-6 and the truncation error ~1e-7.
GRAD_RTOL = 1e-5
FD_STEP = 1e-3

# a basis of 24 undamped-mode vectors (+ two attachment vectors per support): 28 of 44 DOFs
SMALL = rj.ModalReduction(num_vectors=24)
# a basis of 12 vectors: it holds the first two forward critical speeds, not the third
TOO_SMALL = rj.ModalReduction(num_vectors=12)
SPEED_RANGE = (0.0, 3000.0)
NUM_MODES = 8


def _rotor(seed=0, scale=1.0):
    """`tests/random_rotors.py`'s rotor (tabulated cross-coupled bearings, no internal damping);
    `scale` multiplies the first bearing's coefficients (the parameter of the gradient test)."""
    return _scaled(random_rotor(seed), scale)


def _scaled(rotor, scale):
    return eqx.tree_at(lambda r: r.bearing_elements[0].coefficients, rotor,
                       rotor.bearing_elements[0].coefficients * scale)


def test_threshold_agrees_with_full():
    """Both methods on the reduced model against the full model's GridBisection (BatchNewton
    gives GridBisection's root to round-off, `rj.BatchNewton`)."""
    rotor = _rotor()
    full = rj.stability_threshold(rotor, SPEED_RANGE, num_modes=NUM_MODES, reduction=None)
    assert bool(full.success) and float(full.error) == 0.0
    for method in (rj.GridBisection(), rj.BatchNewton()):
        red = rj.stability_threshold(rotor, SPEED_RANGE, num_modes=NUM_MODES, method=method, reduction=SMALL)
        assert bool(red.result == RESULTS.successful), red.message()
        actual = abs(float(red.speed) - float(full.speed)) / float(full.speed)
        assert_below(actual, REDUCED_RTOL, or_equal=True)
        # the reported estimate bounds the actual error (within the full model's round-off)
        assert_below(actual, max(ESTIMATE_FACTOR * float(red.speed_error), FULL_ROUNDOFF), or_equal=True)
        assert 0.0 < float(red.error) <= SMALL.rtol and float(red.speed_error) <= SMALL.rtol
        np.testing.assert_allclose(float(red.whirl_frequency), float(full.whirl_frequency), rtol=REDUCED_RTOL)
        assert int(red.whirl) == int(full.whirl)


def test_threshold_gradient_matches_central_differences():
    """jax.grad of the reduced threshold (the implicit-function derivative, the basis held) vs
    central differences of the same reduced analysis, which rebuild the basis at each value."""
    threshold = lambda s: rj.stability_threshold(_rotor(scale=s), SPEED_RANGE, num_modes=NUM_MODES,
                                                 reduction=SMALL).speed
    g = float(jax.grad(threshold)(1.0))
    fd = (float(threshold(1.0 + FD_STEP)) - float(threshold(1.0 - FD_STEP))) / (2 * FD_STEP)
    assert abs(g) > 1.0  # a real sensitivity, not a zero gradient
    np.testing.assert_allclose(g, fd, rtol=GRAD_RTOL)


def test_critical_speeds_agree_and_a_mode_outside_the_basis_is_reported():
    """The reduced critical speeds against the full model; with a 12-vector basis the third
    forward critical speed lies outside what the basis holds: its estimate says so and the
    result is `reduction_inaccurate`, never a silently wrong speed."""
    rotor = _rotor()
    full = rj.critical_speeds(rotor, 3, reduction=None)
    assert bool(full.success) and np.all(np.asarray(full.error) == 0.0)
    red = rj.critical_speeds(rotor, 3, reduction=TOO_SMALL)
    assert bool(red.result == RESULTS.reduction_inaccurate) and bool(np.all(red.converged))
    actual = np.abs(np.asarray(red.speed) - np.asarray(full.speed)) / np.asarray(full.speed)
    held = np.asarray(red.speed_error) <= TOO_SMALL.rtol
    np.testing.assert_array_equal(held, [True, True, False])
    assert_below(actual[held], REDUCED_RTOL, or_equal=True)
    # the estimates track the actual errors, the one outside the basis included
    assert_below(actual, ESTIMATE_FACTOR * np.asarray(red.speed_error) + FULL_ROUNDOFF, or_equal=True)
    assert actual[2] > TOO_SMALL.rtol


def test_compressor_threshold_agrees_with_full():
    """ROSS's 224-DOF compressor (tabulated bearings and seals): the default (reduced)
    threshold against the full model. The full model's own threshold search compiles for about
    a minute (measured: 2003.76228793 rad/s, 6.3e-9 from the reduced one), so the full model is
    checked where it matters instead: its least-damped mode (``reduction=None``) is stable
    ``REDUCED_RTOL`` below the reduced threshold, unstable as far above it, and stable at the
    speeds of a coarse grid below: its first crossing lies within ``REDUCED_RTOL``."""
    ross = pytest.importorskip("ross")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rotor = rj.from_ross(ross.compressor_example(), extrapolation="hold")
    red = rj.stability_threshold(rotor, (100.0, 3000.0))
    assert bool(red.success), red.message()
    assert_below(float(red.speed_error), rj.ModalReduction().rtol, or_equal=True)
    w = float(red.speed)
    speeds = np.array([100.0, 600.0, 1100.0, 1600.0, 1900.0, w * (1 - REDUCED_RTOL), w * (1 + REDUCED_RTOL)])
    full = rj.campbell(rotor, speeds, num_modes=16, reduction=None)
    least = np.min(np.asarray(full.log_dec), axis=1)
    assert np.all(least[:-1] > 0) and least[-1] < 0, least
