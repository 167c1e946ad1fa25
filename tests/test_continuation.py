"""Pseudo-arclength continuation of the synchronous branch and its bifurcations.

Independent references:

- the Duffing-Jeffcott rotor's closed-form circular whirl (`nonlinear_models`).
  Shooting integrates it with Newmark average acceleration, whose steady state
  of a harmonic motion ``q_k = Q z^k`` (``z = e^{i w dt}``) obeys exactly
  ``(K + k3 r^2 - W^2 M + i W D(w)) Q = F``, with the derivative operator's
  prewarped frequency ``W = (2 / dt) tan(w dt / 2) = w (N / pi) tan(pi / N)``
  (trapezoidal rule; ``D(w) = C + w G``, the unbalance force sampled exactly).
  The discrete orbit is as circular as the continuous one (the system is
  isotropic), so the same cubic in ``r^2`` with ``W`` in the inertia and damping
  terms is the *exact* closed form of the discrete model: fold speeds and
  radii are compared with it to round-off, and with the continuous closed form
  (`nonlinear_models.radii`, `fold_speeds`) within the step's O((pi / N)^2) shift;
- `onset_speed` (bracketing grid + secant) for the Neimark-Sacker point of the
  turbopump with its seal, on the same discrete model (same steps per period);
- central finite differences for the gradient of a fold speed, and the
  closed form's own finite differences.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from nonlinear_models import DISK_NODE, K3, UNBALANCE_ME, duffing_jeffcott, radii, unbalance

import rotorjax as rj
from rotorjax._periodic.bifurcation_speed import bifurcation_speed
from rotorjax._periodic.continuation import Bifurcation, continuation
from rotorjax._periodic.shooting import ShootingProblem
from rotorjax._periodic.harmonic_balance import HarmonicBalanceProblem
from rotorjax._infra.results import RESULTS
from margins import assert_below

STEPS = 32
SETTINGS = rj.ShootingSettings(steps_per_period=STEPS)
SPEED_RANGE = (300.0, 520.0)  # the folds are at ~362 and ~460 rad/s
# x_scale 2e-5 m (the amplitudes reach 6.5e-5 m at the upper fold) and h_max = 3
# balanced units keep the whole branch, both folds, within ~40 points.
BRANCH = dict(h0=1.0, h_max=3.0, max_points=60, x_scale=2e-5, throw=False)
# The prewarp of the derivative operator: W / w - 1 = (N / pi) tan(pi / N) - 1 = 3.2e-3 at N = 32.
PREWARP = STEPS / np.pi * np.tan(np.pi / STEPS) - 1.0

# The located folds against the discrete model's closed form: the contract's 1e-9 (the
# closed form is exact for the discrete orbit; bisection to 1e-15; measured ~1e-12).
FOLD_RTOL = 1e-9
# Against the continuous closed form: the discrete model is the continuous one with
# the inertia and damping terms at W = w (1 + PREWARP) while the force and the
# gyroscopic coefficient stay at w, so a fold moves by c PREWARP: c ~ 1 at the
# jump-up fold (stiffness against inertia); at the jump-down fold, where the
# damping-limited radius r ~ me w / c_d meets the backbone W^2 m = k + k3 r^2,
# c ~ m / (m - k3 me^2 / c_d^2) > 1 (measured 1.03 and 2.1): 3 PREWARP.
CONTINUOUS_FOLD_RTOL = 3 * PREWARP
# Radii along the branch against the discrete closed form: corrector tolerance 1e-10 in
# the balanced units (2e-15 m) and round-off of the period map (measured 3e-12).
RADIUS_RTOL = 1e-9
# A fold's critical multiplier is +1 up to the location's error (measured 2e-12).
FOLD_MULTIPLIER_ATOL = 1e-8
# Neimark-Sacker by continuation vs onset_speed: both solve |mu| = 1 on the same
# discrete model, to 1e-12 (onset) and 1e-10 balanced units (here: 2e-8 rad/s).
NS_RTOL = 1e-6
# Gradient vs central differences with relative step 1e-4 in k3: truncation (1e-4)^2
# times the curvature scale, plus relocation noise ~1e-12 w / 1e-4: well below 1e-5.
GRADIENT_RTOL = 1e-5
FD_STEP = 1e-4


# ---------------------------------------------------------------- closed forms of the discrete model


def _matrices(rotor):
    """``(M, K, C0, G)``: the assembled matrices, ``D(w) = C0 + w G`` (gyroscopic, linear in w)."""
    s0, s1 = rj.assemble(rotor, 0.0), rj.assemble(rotor, 1.0)
    C0 = np.asarray(s0.damping())
    return np.asarray(s0.M), np.asarray(s0.stiffness(0.0)), C0, np.asarray(s1.damping()) - C0


def _cubic(mats, speed, k3, me, steps):
    """The cubic in ``u = r^2`` (coefficients, highest first) of the Newmark orbit with `steps` per
    period (None: the continuous model): ``u |z_f + k3 u|^2 - F^2``."""
    M, K, C0, G = mats
    W = speed if steps is None else speed * steps / np.pi * np.tan(np.pi / steps)
    Z = K - W**2 * M + 1j * W * (C0 + speed * G)
    d = [4 * DISK_NODE, 4 * DISK_NODE + 1]
    o = np.setdiff1d(np.arange(M.shape[0]), d)
    Zc = Z[np.ix_(d, d)] - Z[np.ix_(d, o)] @ np.linalg.solve(Z[np.ix_(o, o)], Z[np.ix_(o, d)])
    z = (Zc @ np.array([1.0, -1j]))[0]
    return np.array([k3**2, 2 * z.real * k3, abs(z) ** 2, -(me * speed**2) ** 2])


def _positive_real(roots):
    return np.sort(roots[(np.abs(roots.imag) <= 1e-9 * np.abs(roots)) & (roots.real > 0)].real)


def discrete_radii(mats, speed, k3=K3, me=UNBALANCE_ME, steps=STEPS):
    """All whirl radii of the Newmark orbit with `steps` per period (None: the continuous model)."""
    return np.sqrt(_positive_real(np.roots(_cubic(mats, speed, k3, me, steps))))


def double_root_radii(mats, speed):
    """The radii where the cubic is stationary: at a fold speed, its double root (smooth in speed)."""
    return np.sqrt(_positive_real(np.roots(np.polyder(_cubic(mats, speed, K3, UNBALANCE_ME, STEPS)))))


def discrete_folds(mats, k3=K3, steps=STEPS, lo=SPEED_RANGE[0], hi=SPEED_RANGE[1], n=200):
    """The two fold speeds (ascending) bounding the three-radius range: the grid's changes of the
    root count, each bisected to round-off (as `nonlinear_models.fold_speeds`)."""
    count = lambda w: len(discrete_radii(mats, w, k3, steps=steps))
    grid = np.linspace(lo, hi, n)
    c = np.array([count(w) for w in grid])
    change = np.flatnonzero(c[1:] != c[:-1])
    assert len(change) == 2, c
    out = []
    for i in change:
        a, b, ca = grid[i], grid[i + 1], c[i]
        for _ in range(60):
            m = 0.5 * (a + b)
            a, b = (m, b) if count(m) == ca else (a, m)
        out.append(0.5 * (a + b))
    return np.array(out)


# ---------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def duffing():
    rotor = duffing_jeffcott()
    return rotor, _matrices(rotor)


@pytest.fixture(scope="module")
def branch(duffing):
    rotor, _ = duffing
    return continuation(ShootingProblem(rotor, unbalance(), SETTINGS), SPEED_RANGE, **BRANCH)


def _valid(res, field):
    return np.asarray(getattr(res, field))[: int(res.n_points)]


# ---------------------------------------------------------------- Duffing-Jeffcott: folds


def test_discrete_closed_form_reduces_to_the_shared_one(duffing):
    rotor, mats = duffing
    for w in (400.0, 450.0):  # the same cubic, continuous limit: round-off
        np.testing.assert_allclose(discrete_radii(mats, w, steps=None), radii(w, rotor=rotor), rtol=1e-12)


def test_branch_turns_around_both_folds(branch, duffing):
    rotor, mats = duffing
    res = branch
    assert bool(res.success), res.message()
    speed, ts = _valid(res, "speed"), _valid(res, "tangent_speed")
    # Up, back down, up again: the tangent's speed component changes sign exactly twice.
    signs = np.sign(ts)
    turns = np.flatnonzero(signs[1:] != signs[:-1])
    assert list(signs[[0, turns[0] + 1, turns[1] + 1]]) == [1, -1, 1] and len(turns) == 2
    assert speed[-1] >= SPEED_RANGE[1]
    folds = [b for b in res.bifurcations if b.kind == "fold"]
    assert len(folds) == 2 and len(res.bifurcations) == 2
    assert all(isinstance(b, Bifurcation) and bool(b.converged) for b in folds)
    # Located on the segments where the tangent turns, in that order: the jump-down fold first.
    assert [int(b.segment) for b in folds] == list(turns)
    upper, lower = (float(b.speed) for b in folds)
    np.testing.assert_allclose([lower, upper], discrete_folds(mats), rtol=FOLD_RTOL)
    # The continuous closed form (`nonlinear_models.fold_speeds`: the same bisection with W = w,
    # on the cubic checked against `radii` above) within the step's prewarp shift.
    np.testing.assert_allclose([lower, upper], discrete_folds(mats, steps=None), rtol=CONTINUOUS_FOLD_RTOL)
    for b in folds:
        assert_below(abs(complex(b.multiplier) - 1.0), FOLD_MULTIPLIER_ATOL)
        # The amplitude is the double root there; it moves linearly with the location error
        # along the branch (1e-10 balanced units = 2e-15 m): 1e-8 relative.
        r_ref = double_root_radii(mats, float(b.speed))
        assert_below(np.min(np.abs(r_ref - float(b.amplitude[0]))), 1e-8 * float(b.amplitude[0]), or_equal=True)


def test_middle_segment_unstable_outer_stable(branch):
    res = branch
    stable, ts = _valid(res, "stable"), _valid(res, "tangent_speed")
    # Between the folds (the tangent runs back in speed) one real multiplier is > 1.
    np.testing.assert_array_equal(stable, ts > 0)
    mu = _valid(res, "multipliers")
    back = mu[ts < 0]
    crit = back[np.arange(len(back)), np.argmax(np.abs(back), axis=1)]
    assert_below(np.abs(crit.imag) / np.abs(crit), 1e-6, or_equal=True)  # real multipliers: folds
    assert np.all(crit.real > 1)


def test_amplitudes_follow_the_closed_form(branch, duffing):
    _, mats = duffing
    res = branch
    for w, a in zip(_valid(res, "speed"), _valid(res, "amplitude")[:, 0]):
        assert_below(np.min(np.abs(discrete_radii(mats, w) - a)), RADIUS_RTOL * a, (w, a), or_equal=True)


# ---------------------------------------------------------------- the gradient of a fold


def test_fold_speed_gradient_matches_finite_differences(branch, duffing):
    _, mats = duffing
    fold = next(b for b in branch.bifurcations if b.kind == "fold")  # the upper (jump-down) fold

    def speed(k3):
        return bifurcation_speed(ShootingProblem(duffing_jeffcott(k3), unbalance(), SETTINGS), fold)

    w0 = float(speed(K3))
    np.testing.assert_allclose(w0, float(fold.speed), rtol=1e-12)  # located again: the same fold
    grad = float(jax.grad(speed)(jnp.asarray(K3)))
    h = FD_STEP * K3
    fd = (float(speed(K3 + h)) - float(speed(K3 - h))) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=GRADIENT_RTOL)
    # The closed form's own central difference (bisection to round-off): the same derivative.
    fd_ref = (discrete_folds(mats, K3 + h)[1] - discrete_folds(mats, K3 - h)[1]) / (2 * h)
    np.testing.assert_allclose(grad, fd_ref, rtol=GRADIENT_RTOL)


# ---------------------------------------------------------------- turbopump: Neimark-Sacker = onset


TURBO_SETTINGS = rj.ShootingSettings(steps_per_period=16)  # as tests/test_onset_turbopump.py
TURBO_RANGE = (8155.0, 8315.0)  # around w_s = 8238.2 rad/s at k = 1.5e7 N/m and 16 steps


def test_first_neimark_sacker_point_is_the_onset_speed():
    rotor = rj.examples.turbopump(1.5e7, seal=True)
    ub = tuple(rj.examples.turbopump_unbalance())
    res = continuation(ShootingProblem(rotor, ub, TURBO_SETTINGS), TURBO_RANGE, h0=0.45, h_max=0.45, max_points=6,
                       throw=False)
    assert bool(res.success), res.message()
    ns = [b for b in res.bifurcations if b.kind == "neimark_sacker"]
    assert ns and bool(ns[0].converged)
    onset = rj.onset_speed(rotor, ub, TURBO_RANGE, n_bracket=2, settings=TURBO_SETTINGS, tol=1e-12)
    np.testing.assert_allclose(float(ns[0].speed), float(onset.speed), rtol=NS_RTOL)
    assert_below(abs(abs(complex(ns[0].multiplier)) - 1.0), 1e-8)
    # Stable before it, unstable after: the branch's own multipliers.
    speed, stable = _valid(res, "speed"), _valid(res, "stable")
    np.testing.assert_array_equal(stable, speed < float(ns[0].speed))


# ---------------------------------------------------------------- inputs and failures


def test_bad_inputs_name_the_field(duffing):
    rotor, _ = duffing
    with pytest.raises(ValueError, match="speed_range"):
        continuation(ShootingProblem(rotor, unbalance()), (1700.0, 300.0))
    with pytest.raises(ValueError, match="h0"):
        continuation(ShootingProblem(rotor, unbalance()), SPEED_RANGE, h0=0.0)
    with pytest.raises(ValueError, match="h0"):
        continuation(ShootingProblem(rotor, unbalance()), SPEED_RANGE, h0=20.0, h_max=10.0)
    with pytest.raises(ValueError, match="problem"):
        continuation(rotor, SPEED_RANGE)  # a rotor, not a problem built from it
    with pytest.raises(ValueError, match="kind"):
        bifurcation_speed(ShootingProblem(rotor, unbalance()), eqx_replace_kind(Bifurcation, "cusp"))


def eqx_replace_kind(cls, kind):
    z = jnp.zeros(3)
    return cls(kind=kind, speed=jnp.asarray(1.0), amplitude=z, x=z, multiplier=jnp.asarray(1.0 + 0j),
               segment=jnp.asarray(0), converged=jnp.asarray(True), residual=jnp.asarray(0.0), tangent=z,
               x_scale=jnp.asarray(1.0), speed_scale=jnp.asarray(1.0))


def test_a_branch_that_cannot_start_reports_its_status(duffing):
    # corrector_tol = 0 can never be met (same compiled structure as the branch: tolerances
    # are traced values): the start fails, and says so.
    rotor, _ = duffing
    res = continuation(ShootingProblem(rotor, unbalance(), SETTINGS), SPEED_RANGE, **{**BRANCH, "corrector_tol": 0.0})
    assert res.result == RESULTS.start_failed and int(res.n_points) == 0
    assert res.message() == RESULTS[RESULTS.start_failed] and not res.bifurcations
    with pytest.raises(RuntimeError, match="did not converge at speed_range"):
        continuation(ShootingProblem(rotor, unbalance(), SETTINGS), SPEED_RANGE,
                     **{**BRANCH, "corrector_tol": 0.0, "throw": True})


# ---------------------------------------------------------------- the harmonic-balance corrector


@pytest.fixture(scope="module")
def hb_branch(duffing):
    rotor, _ = duffing
    return continuation(HarmonicBalanceProblem(rotor, unbalance(), harmonics=1), SPEED_RANGE, nodes=(DISK_NODE,),
                        h0=1.0, h_max=3.0, max_points=60, x_scale=2e-5, throw=False)


def test_harmonic_balance_branch_folds_equal_the_continuous_closed_form(duffing, hb_branch):
    # HB is the exact continuous periodic orbit here (a circular whirl: one harmonic is exact),
    # so its folds and radii equal the continuous closed form (`nonlinear_models.fold_speeds`,
    # `radii`) up to the corrector and locating tolerances (1e-10 balanced units): 1e-9.
    from nonlinear_models import fold_speeds

    rotor, _ = duffing
    res = hb_branch
    assert bool(res.success), res.message()
    folds = sorted(float(b.speed) for b in res.bifurcations if b.kind == "fold")
    assert len(folds) == 2
    np.testing.assert_allclose(folds, fold_speeds(), rtol=1e-9)
    for w, a in zip(_valid(res, "speed"), _valid(res, "amplitude")[:, 0]):
        assert_below(np.min(np.abs(radii(w, rotor=rotor) - a)), 1e-9 * a, (w, a), or_equal=True)
    # Stability from the PDIM monodromy of the reconstructed orbit (256 steps per period): the
    # middle branch, between the folds, is unstable; the outer ones stable.
    ts, stable = _valid(res, "tangent_speed"), _valid(res, "stable")
    inner = (ts < 0)
    assert np.all(~stable[inner]) and np.all(stable[~inner][[0, -1]])


def test_harmonic_balance_fold_gradient_equals_the_closed_form_derivative(hb_branch):
    # The fold speed's IFT derivative in k3 on the HB branch against the central difference of
    # the closed form's fold (bisection to round-off; step 1e-4 relative: truncation ~1e-8
    # relative): 1e-5, the contract's bound (measured 3e-8).
    from nonlinear_models import fold_speeds

    fold = next(b for b in hb_branch.bifurcations if b.kind == "fold")  # the upper (jump-down) fold

    def speed(k3):
        return bifurcation_speed(HarmonicBalanceProblem(duffing_jeffcott(k3), unbalance(), harmonics=1), fold)

    grad = float(jax.grad(speed)(jnp.asarray(K3)))
    h = FD_STEP * K3
    fd = (fold_speeds(k3=K3 + h)[1] - fold_speeds(k3=K3 - h)[1]) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=GRADIENT_RTOL)
    with pytest.raises(ValueError, match="pass the problem"):
        bifurcation_speed(ShootingProblem(duffing_jeffcott(), unbalance()), fold)  # an HB record given to shooting


def test_throw_raises_inside_jit(duffing):
    # throw=True means the same inside jax.jit: the traced failure raises the RESULTS message.
    rotor, _ = duffing

    @jax.jit
    def branch(tol):
        return continuation(ShootingProblem(rotor, unbalance(), SETTINGS), SPEED_RANGE,
                            **{**BRANCH, "corrector_tol": tol, "throw": True}).speed

    with pytest.raises((RuntimeError, ValueError), match="did not converge at speed_range"):
        jax.block_until_ready(branch(0.0))


def test_bifurcation_speed_throw_raises_inside_jit(hb_branch):
    # No secant iteration allowed: the fold cannot be located, and throw=True says so inside jit.
    fold = next(b for b in hb_branch.bifurcations if b.kind == "fold")

    @jax.jit
    def speed(k3):
        return bifurcation_speed(HarmonicBalanceProblem(duffing_jeffcott(k3), unbalance(), harmonics=1), fold,
                                 locate_max_iter=0, throw=True)

    with pytest.raises((RuntimeError, ValueError), match=RESULTS[RESULTS.bifurcation_not_located][:40]):
        jax.block_until_ready(speed(jnp.asarray(K3)))
