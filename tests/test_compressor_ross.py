"""`rj.ucs` and `rj.api_level1` on ROSS's ``compressor_example`` against ROSS 2.3 (issue 25's
validation: "UCS intersections and the Level I Q_0 sweep, <= 1e-6 relative" on ``compressor_example``;
``rotor_example``'s cases are in tests/test_ucs.py and tests/test_level1.py).

References: ROSS 2.3's ``run_ucs`` and ``run_level1`` on ``ross.compressor_example()``, ROSS's exact
UCS intersections and its Q_0 (brentq on its own frequencies and log dec), stored in
``tests/data/compressor_ross.json`` (regenerate: ``python tests/data/make_compressor_ross.py``, which
states the settings). ROSS's model is loaded here only to be converted
(``rj.from_ross(..., extrapolation="hold")``, as tests/test_ross_interop.py converts it; "hold": the
UCS intersections of the modes above the bearings' 4000-11000 rpm tables read the tables' end
values, as the reference does).

Both analyses run on the full model: neither `ucs` (its planar 112-DOF eigenproblem) nor
`api_level1` takes a `reduction` (tests/test_reduction.py covers the reduced modal analyses of
this rotor). One compiled structure per analysis: `ucs` on the bearings-only rotor (at rest: ROSS's
reference costs ~8 s a stiffness here, so its synchronous map is not generated), `api_level1` with
one impeller and n_grid = 5.

The compressor's bearing and seal tables are compared at their own speeds (tests/test_ross_interop.py):
ROSS interpolates them with a spline, rotorjax linearly through ROSS's values at every table speed.
The UCS intersections read Bearing 0's polyline through its table speeds, which is what ROSS's
run_ucs intersects (its ``x2 = kxx_interpolated(bearing.frequency)``), and Level I runs at 9000 rpm, a
table speed of both bearings (and, through from_ross's tables, of every seal).
"""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import rotorjax as rj
from rotorjax import RESULTS
from margins import assert_below

rs = pytest.importorskip("ross")

# ---- tolerances (each named once) ------------------------------------------
# The bound, for every comparison below. Both codes solve the same undamped (UCS) or damped
# (Level I) eigenproblem on the same element matrices (~1e-15, tests/test_ross.py) and the same
# tables at their speeds; the roots on both sides are converged far below it (rotorjax: rtol 1e-10
# in the UCS, 1e-12 of the range for Q_0; ROSS's brentq: 4 eps). Observed (2026-12-21): UCS grid
# frequencies 1.8e-10, intersections 8e-12 (stiffness) and 1.4e-11 (speed); Level I sweep 1.4e-11
# (of the largest |log dec|), Q_0 3.6e-12, whirl frequency at Q_0 2.3e-12.
ROSS_RTOL = 1e-6
# The stiffness grid: the same log-spaced numbers computed in another order.
GRID_RTOL = 1e-14

REF = json.loads((Path(__file__).parent / "data" / "compressor_ross.json").read_text())
# One stage for Q_A (it sets only Q_A and the verdict, not the sweep nor Q_0): stage 1 of
# benchmarks/everyday_compressor.py's assumed stages.
STAGE = dict(power=400e3, speed=REF["level1"]["speed"], diameter=0.33, width=0.018, density_suction=8.0,
             density_discharge=8.0 * 1.18)


def _relative(ours, theirs):
    return np.max(np.abs(np.asarray(ours) - theirs)) / np.max(np.abs(theirs))


@pytest.fixture(scope="module")
def compressor():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return rj.from_ross(rs.compressor_example(), extrapolation="hold")


def test_ucs_matches_ross(compressor):
    """The map's frequencies at ROSS's grid and every intersection of each curve with Bearing 0's
    kxx and kyy (both bearings: the same table) against ROSS's exact intersections; the grid
    crossings and the intersections inside the table against ROSS's run_ucs."""
    ucs_ref = REF["ucs"]
    ref = ucs_ref["at_rest"]  # the synchronous map is compared on rotor_example only (tests/test_ucs.py)
    # the bearings only, as ROSS's run_ucs leaves the seals out
    bare = rj.Rotor(compressor.shaft_elements, compressor.disk_elements,
                    [b for b in compressor.bearing_elements if b.tag.startswith("Bearing")])
    assert [b.n for b in bare.bearing_elements] == ucs_ref["bearing_nodes"]
    res = rj.ucs(bare, tuple(10.0**e for e in ucs_ref["exponents"]), num_modes=ucs_ref["num_modes"] // 4,
                 num=ucs_ref["num"], throw=False)
    np.testing.assert_allclose(np.asarray(res.stiffness), ref["stiffness"], rtol=GRID_RTOL)
    np.testing.assert_allclose(np.asarray(res.wn), ref["wn"], rtol=ROSS_RTOL)
    assert res.result == RESULTS.successful
    table = ucs_ref["table_speeds"]
    inside = 0
    for point in ref["intersections"]:
        j, d = point["mode"], ("kxx", "kyy").index(point["coeff"])
        assert np.all(np.asarray(res.found[j, :, d]) == point["found"]), point
        if not point["found"]:
            continue
        assert np.all(np.asarray(res.crossings[j, :, d]) == point["crossings"]), point
        for b in range(2):
            np.testing.assert_allclose(float(res.intersection_stiffness[j, b, d]), point["stiffness"], rtol=ROSS_RTOL)
            np.testing.assert_allclose(float(res.intersection_speed[j, b, d]), point["speed"], rtol=ROSS_RTOL)
        inside += table[0] <= float(res.intersection_speed[j, 0, d]) <= table[-1]
    # run_ucs's own points: the chords of its 5-point grid meeting the bearing polyline, hence only
    # inside the table, and off the curve by the chord's error (not compared): one per exact root there
    polyline = {(round(x), round(y, 6)) for x, y in zip(ref["ross_points"]["x"], ref["ross_points"]["y"])}
    assert inside == len(polyline) > 0


def test_level1_matches_ross(compressor):
    """The first forward mode's log dec over ROSS's sweep, Q_0 and the whirl frequency there,
    against ROSS's run_level1 and the brentq root of its log dec."""
    ref = REF["level1"]
    res = rj.api_level1(compressor, ref["node"], ref["speed"], [rj.Impeller(**STAGE)],
                        cross_coupling_range=tuple(ref["range"]), n_grid=ref["num"], throw=False)
    assert res.result == RESULTS.successful
    np.testing.assert_array_equal(np.asarray(res.cross_coupling), ref["stiffness"])
    assert_below(_relative(res.log_dec, ref["log_dec"]), ROSS_RTOL, or_equal=True)
    np.testing.assert_allclose(float(res.q0), ref["q0"], rtol=ROSS_RTOL)
    np.testing.assert_allclose(float(res.whirl_frequency), ref["whirl_frequency"], rtol=ROSS_RTOL)
    # one assumed stage: Q_A ~ 2.5e5 N/m, far below Q_0 ~ 3e7 N/m, the log dec there well above 0.1
    assert not bool(res.level2_required)
