"""Reduced eigen-analyses (`rj.ModalReduction`) against the full model (``reduction=None``).

The reduced model (``rotorjax._analysis.reduction``) projects the rotor on a basis of
undamped modes plus static attachment vectors at the supports (and unbalance nodes), then
corrects each eigenvalue and each forced response by the full model's residual. The full
model is the reference (REFERENCE.md §9: Friswell et al. 2010 ch. 6, ROSS 2.0's
``model_reduction.py``). The models are small (a few dozen DOFs) with a basis deliberately
smaller than the model, so that the reduction, its error estimate and its reporting are
exercised on every call without large compiles; the 224-DOF ``compressor_example`` is
compared once.
"""

import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax._analysis import reduction as _reduction
from rotorjax._infra.results import RESULTS

from random_rotors import random_rotor as _rotor
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# The contract: retained modes within 1e-6 (relative) in wn and log dec, the
# unbalance response within 1e-6 of its peak. Log dec: relative to max(|log dec|, 0.01)
# (a nearly undamped mode's log dec is ~0 and its relative error meaningless).
REDUCED_RTOL = 1e-6
LOG_DEC_FLOOR = 1e-2
# The reported error estimate tracks the actual one; allow a factor on top of it (the
# modal estimate is geometric, within a factor 2 on the compressor).
ESTIMATE_FACTOR = 10.0
# Gradient vs central differences (STYLE rule 27 g): step 1e-6 relative, error ~1e-8.
GRAD_RTOL = 1e-5
FD_STEP = 1e-6

# a basis of 24 undamped-mode vectors (+ two attachment vectors per support): 28 of 44 DOFs
SMALL = rj.ModalReduction(num_vectors=24)


def _assert_modes_agree(red, full):
    assert bool(red.result == RESULTS.successful), red.error
    valid = np.asarray(full.valid)
    np.testing.assert_allclose(np.asarray(red.wn)[valid], np.asarray(full.wn)[valid], rtol=REDUCED_RTOL)
    ld, ld_full = np.asarray(red.log_dec)[valid], np.asarray(full.log_dec)[valid]
    assert_below(np.abs(ld - ld_full), REDUCED_RTOL * np.maximum(np.abs(ld_full), LOG_DEC_FLOOR), or_equal=True)
    actual = np.abs(np.asarray(red.evalues) - np.asarray(full.evalues)) / np.abs(np.asarray(full.evalues))
    # the reported error is an estimate of the actual one (never far below it)
    assert_below(actual[valid], ESTIMATE_FACTOR * np.asarray(red.error)[valid] + 1e-12, or_equal=True)


@pytest.mark.parametrize("seed, kw", [(0, {}), (1, dict(eta_v=2e-4, eta_h=1.5e-4)),
                                      (2, dict(tabulated=False, eta_h=1e-3))])
def test_modal_and_campbell_agree_with_full(seed, kw):
    rotor = _rotor(seed, **kw)
    speeds = np.linspace(0.0, 1500.0, 4)
    full = rj.campbell(rotor, speeds, num_modes=6, reduction=None)
    red = rj.campbell(rotor, speeds, num_modes=6, reduction=SMALL)
    assert bool(red.result == RESULTS.successful)
    np.testing.assert_allclose(np.asarray(red.wn), np.asarray(full.wn), rtol=REDUCED_RTOL)
    floor = np.maximum(np.abs(np.asarray(full.log_dec)), LOG_DEC_FLOOR)
    assert_below(np.abs(np.asarray(red.log_dec) - np.asarray(full.log_dec)), REDUCED_RTOL * floor, or_equal=True)
    np.testing.assert_array_equal(np.asarray(red.whirl), np.asarray(full.whirl))
    _assert_modes_agree(rj.modal(rotor, 800.0, num_modes=6, reduction=SMALL),
                        rj.modal(rotor, 800.0, num_modes=6, reduction=None))


def test_seal_rotor_agrees_with_full():
    """The turbopump with its linearised Muszynska seal (a speed-dependent support)."""
    rotor = rj.examples.turbopump(6.5e7, seal=True)
    _assert_modes_agree(rj.modal(rotor, 4000.0, num_modes=4, reduction=SMALL),
                        rj.modal(rotor, 4000.0, num_modes=4, reduction=None))


def test_unbalance_response_agrees_with_full():
    rotor = _rotor(3, eta_v=1e-4)
    speeds = np.linspace(50.0, 2000.0, 40)
    unb = [rj.Unbalance(4, 1e-4, 0.3)]
    full = rj.unbalance_response(rotor, speeds, unbalance=unb, reduction=None)
    red = rj.unbalance_response(rotor, speeds, unbalance=unb, reduction=SMALL)
    assert bool(red.result == RESULTS.successful)
    peak = np.max(np.abs(np.asarray(full.response)))
    err = np.max(np.abs(np.asarray(red.response) - np.asarray(full.response)), axis=1) / peak
    assert_below(err, REDUCED_RTOL, or_equal=True)
    assert_below(err, ESTIMATE_FACTOR * np.asarray(red.error) + 1e-12, or_equal=True)


def test_mode_outside_the_basis_is_reported():
    """Asking for more modes than a two-vector basis resolves: the result says so."""
    rotor = _rotor(4)
    tiny = rj.ModalReduction(num_vectors=2, iterations=2)
    res = rj.modal(rotor, 500.0, num_modes=8, reduction=tiny)
    assert bool(res.result == RESULTS.reduction_inaccurate)
    assert np.max(np.asarray(res.error)) > tiny.rtol
    camp = rj.campbell(rotor, np.linspace(0.0, 1000.0, 3), num_modes=8, reduction=tiny)
    assert bool(camp.result == RESULTS.reduction_inaccurate)
    # more modes than the reduced model has: padding, invalid, and reported
    res = rj.modal(rotor, 500.0, num_modes=40, reduction=tiny)
    assert bool(res.result == RESULTS.reduction_inaccurate) and not bool(np.all(res.valid))


def test_gradients_match_central_differences():
    """jax.grad of a reduced frequency and jax.jacfwd of a reduced response vs central
    differences of the same reduced analyses, and vs the full model's gradient."""
    def wn(k, reduction):
        r = _rotor(5, tabulated=False)
        r = jax.tree_util.tree_map(lambda x: x, r)
        import equinox as eqx
        r = eqx.tree_at(lambda r: r.bearing_elements[0].coefficients, r,
                        r.bearing_elements[0].coefficients.at[0].set(k))
        return rj.modal(r, 700.0, num_modes=3, reduction=reduction).wn[1]

    def amp(k, reduction):
        import equinox as eqx
        r = _rotor(5, tabulated=False)
        r = eqx.tree_at(lambda r: r.bearing_elements[1].coefficients, r,
                        r.bearing_elements[1].coefficients.at[0].set(k))
        res = rj.unbalance_response(r, jnp.array([300.0, 900.0]), node=4, magnitude=1e-4, reduction=reduction)
        return jnp.abs(res.response[:, 16])

    k0 = 5e7
    h = FD_STEP * k0
    for f, d in ((wn, jax.grad), (amp, jax.jacfwd)):
        g = np.asarray(d(lambda k: f(k, SMALL))(k0))
        fd = (np.asarray(f(k0 + h, SMALL)) - np.asarray(f(k0 - h, SMALL))) / (2 * h)
        np.testing.assert_allclose(g, fd, rtol=GRAD_RTOL)
        np.testing.assert_allclose(g, np.asarray(d(lambda k: f(k, None))(k0)), rtol=GRAD_RTOL)


def test_auto_reduces_large_rotors_only():
    from rotorjax._analysis.reduction import AUTO_NDOF, resolve

    small = _rotor(6)
    assert small.ndof <= AUTO_NDOF and resolve("auto", small, "t") is None
    big = _rotor(6, n_el=AUTO_NDOF // 4 + 1)
    assert isinstance(resolve("auto", big, "t"), rj.ModalReduction)
    with pytest.raises(ValueError, match="reduction"):
        rj.modal(small, 0.0, num_modes=2, reduction="fast")
    with pytest.raises(ValueError, match="num_vectors"):
        rj.ModalReduction(num_vectors=0)
    for bad in (-1, 2.0, True):
        with pytest.raises(ValueError, match="num_attachments"):
            rj.ModalReduction(num_attachments=bad)
    for bad in (0.0, 1.5, "1e-3"):
        with pytest.raises(ValueError, match="coupling_tol"):
            rj.ModalReduction(coupling_tol=bad)


def test_coupled_attachments_are_chosen_on_concrete_values_only():
    """`resolve_attachments` computes the couplings only where it may fix a static count: a
    rotor with few support DOFs, a count given, ``coupling_tol=None`` and a traced rotor (a
    user's transform: shapes cannot follow values there) all keep the reduction as given."""
    from rotorjax._analysis.reduction import MIN_COUPLED_DOFS, attachment_dofs, resolve_attachments

    small = _rotor(6)
    assert attachment_dofs(small).size < MIN_COUPLED_DOFS
    red = rj.ModalReduction()
    assert resolve_attachments(red, small, 500.0, 6) == (red, None)
    many = _many_supports()
    assert attachment_dofs(many).size >= MIN_COUPLED_DOFS
    for given in (rj.ModalReduction(num_attachments=3), rj.ModalReduction(coupling_tol=None), None):
        assert resolve_attachments(given, many, 500.0, 6) == (given, None)
    seen = []
    jax.eval_shape(lambda r: seen.append(resolve_attachments(red, r, 500.0, 6)) or r.ndof, many)
    assert seen == [(red, None)]


def _many_supports():
    """A 44-DOF random rotor with three more (isotropic) supports: 10 support DOFs."""
    rotor = _rotor(6)
    extra = tuple(rj.BearingElement(n, kxx=2e6, cxx=50.0) for n in (2, 5, 8))
    return eqx.tree_at(lambda r: r.bearing_elements, rotor, rotor.bearing_elements + extra)


def test_compressor_example_agrees_with_full():
    """ROSS's 224-DOF compressor (tabulated bearings and seals): the default (reduced)
    modal analysis and unbalance response against the full model."""
    ross = pytest.importorskip("ross")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rotor = rj.from_ross(ross.compressor_example(), extrapolation="hold")
    _assert_modes_agree(rj.modal(rotor, 1101.0, num_modes=8), rj.modal(rotor, 1101.0, num_modes=8, reduction=None))
    # Campbell: the default keeps the most coupled of the 28 support directions
    # (``rotorjax._analysis.reduction``, "Coupled attachments"); the full model's modes at each
    # speed by the modal program compiled above. A basis with too few of them is reported.
    speeds = np.linspace(420.0, 1150.0, 4)
    assert _reduction.attachment_dofs(rotor).size == 28
    kept = _reduction.resolve_attachments(rj.ModalReduction(), rotor, 785.0, 8)[0].num_attachments
    assert kept is not None and 4 <= kept < 28, kept
    camp = rj.campbell(rotor, speeds, num_modes=8)
    assert bool(camp.result == RESULTS.successful), np.max(np.asarray(camp.error))
    for i, w in enumerate(speeds):
        full = rj.modal(rotor, w, num_modes=8, reduction=None)
        np.testing.assert_allclose(np.asarray(camp.wn[i]), np.asarray(full.wn), rtol=REDUCED_RTOL)
        ld, ld_full = np.asarray(camp.log_dec[i]), np.asarray(full.log_dec)
        assert_below(np.abs(ld - ld_full), REDUCED_RTOL * np.maximum(np.abs(ld_full), LOG_DEC_FLOOR), or_equal=True)
    few = rj.campbell(rotor, speeds, num_modes=8, reduction=rj.ModalReduction(num_attachments=2))
    assert bool(few.result == RESULTS.reduction_inaccurate), np.max(np.asarray(few.error))
    speeds = np.linspace(420.0, 1150.0, 12)
    full = rj.unbalance_response(rotor, speeds, node=29, magnitude=1e-4, reduction=None)
    red = rj.unbalance_response(rotor, speeds, node=29, magnitude=1e-4)
    assert bool(red.result == RESULTS.successful)
    peak = np.max(np.abs(np.asarray(full.response)))
    assert_below(np.max(np.abs(np.asarray(red.response) - np.asarray(full.response))), REDUCED_RTOL * peak,
                 or_equal=True)
