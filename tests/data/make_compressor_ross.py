"""Regenerate tests/data/compressor_ross.json (ROSS 2.3 references of tests/test_compressor_ross.py):

    cd <repo> && python tests/data/make_compressor_ross.py

On ``ross.compressor_example()`` (56 nodes; tilting-pad bearings "Bearing 0" at node 7 and
"Bearing 13" at node 48, the same tables, at 4000, 5000, ..., 11000 rpm; twelve seals):

- **UCS**: ROSS's ``Rotor.run_ucs`` on the stiffness exponents (6, 10), 5 points, num_modes=16 (4
  curves), at rest (not synchronous: each ROSS rotor build and run_modal of this rotor cost ~8 s on
  the shared 2-core machine): the grid frequencies and ROSS's own (polyline) intersection
  points; and, for every curve ``j`` and Bearing 0's ``kxx`` and ``kyy``, the exact intersection
  ROSS's frequencies give: the root in ``k`` of ``kb(w_j(k)) - k`` by scipy's brentq (rtol 4 eps),
  with ``w_j(k)`` what run_ucs computes for one grid point (`ucs_frequencies`: the shaft without
  proportional damping, every bearing an isotropic spring ``k``, no seals, run_modal at speed 0)
  and ``kb`` ROSS's bearing polyline, run_ucs's own ``x2``: the bearing's ``kxx_interpolated`` at
  its own table speeds, linear between them; past the table's ends held at its end values (as
  rotorjax's ``from_ross(..., extrapolation="hold")`` tables; run_ucs itself draws no curve
  there, so its polyline points exist only inside the table). The bracket is the first grid
  interval where ``kb(w_j) - k`` changes sign, as rotorjax's; where the curve meets the held end
  (``w_j(kb_end)`` past the table) the root is ``kb_end`` exactly, without brentq.
- **Level I**: ROSS's ``Rotor.run_level1`` with ``rated_w`` = 9000 rpm (942.478 rad/s, a table
  speed of both bearings and, through from_ross's tables, of every seal), the cross-coupling at
  node 27 (the impeller stack's middle, benchmarks/everyday_compressor.py), on
  np.linspace(0, 4e7, 5) N/m; ROSS's own Q_0: the root of its run_level1 log dec in Q by
  brentq (rtol 4 eps) in the sweep's bracket; and the damped frequency of that mode at Q_0 (as
  run_level1 selects it: the first mode whose whirl is not "Backward").

ROSS's modal results are built without their mode-shape orbits for the UCS (run_ucs reads only the
frequencies; its numba kernels compile for ~15 s), with them for Level I (its whirl directions
read them). Run as two processes in parallel: ``python tests/data/make_compressor_ross.py level1``
(writes tests/data/_level1.json) and then ``... ucs`` (reads it, writes the reference).
"""

import json
import sys
import time
import warnings
from copy import deepcopy
from pathlib import Path

import numpy as np
import ross as rs
from ross.rotor_assembly import convert_6dof_to_4dof
from scipy.optimize import brentq

UCS_EXPONENTS, UCS_NUM, UCS_MODES = (6.0, 10.0), 5, 16   # ROSS's num_modes: 4 eigenvalues per curve
CURVES = UCS_MODES // 4
RPM = np.pi / 30
SPEED, NODE, RANGE, NUM = 9000 * RPM, 27, (0.0, 4e7), 5  # Level I
RTOL = 4 * np.finfo(float).eps


def compressor():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return rs.compressor_example()


_SEEN = {}


def ucs_frequencies(theirs, k, synchronous):
    """ROSS's UCS frequencies at support stiffness `k`, as run_ucs computes them for a grid point."""
    if (k, synchronous) in _SEEN:
        return _SEEN[k, synchronous]
    shafts = deepcopy(theirs.shaft_elements)
    for sh in shafts:
        sh.alpha = sh.beta = 0
    bearings = [rs.BearingElement(b.n, kxx=k, cxx=0) for b in theirs.bearing_elements
                if not isinstance(b, rs.SealElement)]
    t = time.perf_counter()
    rotor = convert_6dof_to_4dof(rs.Rotor(shafts, theirs.disk_elements, bearings))
    wn = rotor.run_modal(speed=0, num_modes=UCS_MODES, synchronous=synchronous).wn[::2][:CURVES]
    print(f"  k = {k:.6e}: {time.perf_counter() - t:.2f} s", flush=True)
    _SEEN[k, synchronous] = wn
    return wn


def ucs(theirs):
    bearing0 = next(b for b in theirs.bearing_elements if not isinstance(b, rs.SealElement))
    table = np.asarray(bearing0.frequency, dtype=float)
    out = {"exponents": UCS_EXPONENTS, "num": UCS_NUM, "num_modes": UCS_MODES, "table_speeds": table.tolist(),
           "bearing_nodes": [b.n for b in theirs.bearing_elements if not isinstance(b, rs.SealElement)]}
    for synchronous in (False,):  # at rest only: each ROSS rotor build and run_modal costs ~8 s here
        t = time.perf_counter()
        ref = theirs.run_ucs(stiffness_range=UCS_EXPONENTS, num=UCS_NUM, num_modes=UCS_MODES, synchronous=synchronous)
        k_grid, wn = ref.stiffness_log, ref.wn  # wn: (CURVES, UCS_NUM)
        # the reference function is run_ucs's own at its grid points
        case = {"stiffness": k_grid.tolist(), "wn": wn.T.tolist(),
                "ross_points": {"x": list(ref.intersection_points["x"]), "y": list(ref.intersection_points["y"])},
                "intersections": []}
        for j in range(CURVES):
            for coeff in ("kxx", "kyy"):
                kb_table = getattr(bearing0, f"{coeff}_interpolated")(table)
                gap = lambda k: float(np.interp(ucs_frequencies(theirs, k, synchronous)[j], table, kb_table)) - k
                on_grid = np.interp(wn[j], table, kb_table) - k_grid
                change = np.flatnonzero((on_grid[:-1] >= 0) != (on_grid[1:] >= 0))
                if not change.size:
                    case["intersections"].append({"mode": j, "coeff": coeff, "found": False})
                    continue
                i = change[0]
                end = float(kb_table[-1])
                w_end = ucs_frequencies(theirs, end, synchronous)[j]
                if w_end >= table[-1] and k_grid[i] <= end <= k_grid[i + 1]:
                    k, w = end, float(w_end)  # past the table: the root is the held end value, exactly
                    assert np.interp(w_end, table, kb_table) - end == 0.0
                else:
                    k = brentq(gap, k_grid[i], k_grid[i + 1], xtol=1e-10 * k_grid[i], rtol=RTOL)
                    w = float(ucs_frequencies(theirs, k, synchronous)[j])
                case["intersections"].append({"mode": j, "coeff": coeff, "found": True, "stiffness": k, "speed": w,
                                              "inside_table": bool(table[0] <= w <= table[-1]),
                                              "crossings": int(change.size)})
        out["synchronous" if synchronous else "at_rest"] = case
        print(f"UCS synchronous={synchronous}: {time.perf_counter() - t:.1f} s", flush=True)
    return out


def level1(theirs):
    t = time.perf_counter()
    theirs.rated_w = SPEED
    res = theirs.run_level1(n=NODE, stiffness_range=RANGE, num=NUM)
    one = lambda q: float(theirs.run_level1(n=NODE, stiffness_range=(q, q), num=1).log_dec[0])
    ld = res.log_dec
    i = np.flatnonzero((ld[:-1] > 0) & (ld[1:] <= 0))[0]
    q0 = brentq(one, res.stiffness_range[i], res.stiffness_range[i + 1], xtol=1e-10 * RANGE[1], rtol=RTOL)
    # the selected mode at Q_0, as run_level1 builds the rotor and selects it
    bearings = [b for b in theirs.bearing_elements] + [rs.BearingElement(n=NODE, kxx=0, cxx=0, kxy=q0, kyx=-q0)]
    modal = rs.Rotor(theirs.shaft_elements, theirs.disk_elements, bearings).run_modal(speed=SPEED)
    whirl = np.asarray(modal.whirl_direction())
    non_backward = whirl != "Backward"
    assert whirl[non_backward][0] in ("Forward", "Mixed")  # a lateral mode (ROSS's axial/torsional: None)
    print(f"Level I: {time.perf_counter() - t:.1f} s", flush=True)
    return {"speed": SPEED, "node": NODE, "range": RANGE, "num": NUM, "stiffness": res.stiffness_range.tolist(),
            "log_dec": ld.tolist(), "q0": q0, "whirl_frequency": float(modal.wd[non_backward][0]),
            "whirl": str(whirl[non_backward][0])}


def main(part):
    if part == "level1":
        Path(__file__).with_name("_level1.json").write_text(json.dumps(level1(compressor())))
        return
    theirs = compressor()
    update = rs.results.ModalResults.update_mode_shapes
    rs.results.ModalResults.update_mode_shapes = lambda self: None  # UCS: frequencies only
    try:
        out = {"ross": rs.__version__, "ucs": ucs(theirs)}
    finally:
        rs.results.ModalResults.update_mode_shapes = update
    out["level1"] = json.loads(Path(__file__).with_name("_level1.json").read_text())  # run first, in parallel
    Path(__file__).with_name("compressor_ross.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "ucs")
