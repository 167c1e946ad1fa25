"""Published rotor examples: natural frequencies vs the literature.

Sources:
- M.I. Friswell, J.E.T. Penny, S.D. Garvey, A.W. Lees, *Dynamics of Rotating
  Machines*, Cambridge University Press (2010), examples 5.9.1 (isotropic
  supports, disks Ø0.28 and Ø0.35 m), 5.9.2 (anisotropic supports) and 5.9.9
  (overhung disk). Values as reproduced by ROSS (petrobras/ross, commit
  631a249): ``docs/user_guide/example_3.ipynb`` (5.9.1),
  ``ross/tests/test_rotor_assembly.py::test_campbell`` (5.9.2, rotor4) and
  ``docs/user_guide/example_8.ipynb`` (5.9.9), collected in REFERENCE.md §6.2
  and reproduced there with an independent NumPy element [own].
- Nelson & McVaugh, J. Eng. Ind. 98 (1976) 593–600, rotor data from
  Nidish96/rotordynamics-octave ``CHECK_FORMNS/nelsonvaugh.m`` (REFERENCE.md
  §6.1). The published whirl-speed table could not be retrieved; the values
  below are REFERENCE's [own] Rayleigh-beam results, so this part is a
  cross-implementation check, not a literature comparison.

Left out: Friswell Ex. 5.9.4 (cross-coupled supports). ROSS's
``example_5.ipynb`` sets only kxy = 0.5 MN/m (a one-sided, circulatory
coupling) and its printed values at 0 rpm are those of a defective K; the
book's own choice of coupling could not be verified (REFERENCE.md §6.2), so
there is no reliable target.

The brief asks for 0.1 %; every value here is matched to half a unit of its
last printed digit, which is tighter.
"""

import numpy as np
import pytest

import rotorjax as rj
from margins import assert_below

# ---- tolerances (each named once) ------------------------------------------
# Printed values: half a unit of the last printed digit (<= 6e-6 relative for
# Friswell's 3-decimal rad/s values, well inside the 0.1 % of the book's figures).
PRINTED_HALF_UNIT = 0.5

RPM = np.pi / 30  # rad/s per rpm
HZ = 2 * np.pi    # rad/s per Hz


def _assert_printed(actual, printed, scale=1.0):
    assert len(actual) == len(printed)
    for a, p in zip(np.asarray(actual) / scale, printed):
        tol = PRINTED_HALF_UNIT * 10.0 ** -(len(p.split(".")[1]) if "." in p else 0)
        assert_below(abs(a - float(p)), tol, f"{a!r} vs printed {p}", or_equal=True)


def friswell_rotor(steel, kyy):
    """Ex. 5.9.1/5.9.2: 6 x 0.25 m, Ø50 mm; disks at nodes 2 (Ø0.28) and 4 (Ø0.35)."""
    shaft = [rj.ShaftElement(0.25, 0.0, 0.05, steel) for _ in range(6)]
    disks = [rj.DiskElement.from_geometry(2, steel, 0.07, 0.05, 0.28),
             rj.DiskElement.from_geometry(4, steel, 0.07, 0.05, 0.35)]
    bearings = [rj.BearingElement(n, kxx=1e6, kyy=kyy, cxx=0.0) for n in (0, 6)]
    return rj.Rotor(shaft, disks, bearings)


# ---- Friswell Ex. 5.9.1: isotropic supports ---------------------------------

EX_591 = {  # rpm: natural frequencies, rad/s
    0: ["86.658", "86.658", "274.313", "274.313", "716.786", "716.786"],
    2000: ["86.041", "87.242", "263.282", "284.801", "657.499", "774.399"],
    4000: ["85.389", "87.796", "251.785", "294.713", "600.179", "827.075"],
}


@pytest.mark.parametrize("rpm", sorted(EX_591))
def test_friswell_5_9_1(modal_fn, steel, rpm):
    res = modal_fn(friswell_rotor(steel, 1e6), rpm * RPM, 12)
    _assert_printed(np.asarray(res.wd)[:6], EX_591[rpm])
    if rpm:  # gyroscopic split: backward below forward in each pair
        np.testing.assert_array_equal(np.asarray(res.whirl)[:6], [-1, 1, -1, 1, -1, 1])


def test_friswell_5_9_1_hz(modal_fn, steel):
    """The 4000 rpm row in Hz, as Friswell et al. print it."""
    res = modal_fn(friswell_rotor(steel, 1e6), 4000 * RPM, 12)
    _assert_printed(np.asarray(res.wd)[:6], ["13.590", "13.973", "40.073", "46.905", "95.522", "131.633"], HZ)


# ---- Friswell Ex. 5.9.2: anisotropic supports -------------------------------

EX_592 = {  # rad/s: natural frequencies, rad/s (ROSS test_campbell, axial 650.408 dropped)
    0.0: ["82.65303734", "86.65811435", "254.52047828", "274.31285391", "679.48903239"],
    150.0: ["82.60929602", "86.68625235", "251.70037114", "276.87787937", "652.85679897"],
    300.0: ["82.48132723", "86.76734307", "245.49092844", "282.33294699", "614.05536277"],
}


@pytest.mark.parametrize("speed", sorted(EX_592))
def test_friswell_5_9_2(modal_fn, steel, speed):
    res = modal_fn(friswell_rotor(steel, 0.8e6), speed, 12)
    _assert_printed(np.asarray(res.wd)[:5], EX_592[speed])


# ---- Friswell Ex. 5.9.9: overhung disk --------------------------------------


def overhung_rotor(steel, n_span, n_overhang):
    """1.5 m Ø50 mm shaft, 10 MN/m bearings at 0 and 1.0 m, Ø0.35 x 0.07 m disk at 1.5 m."""
    shaft = ([rj.ShaftElement(1.0 / n_span, 0.0, 0.05, steel) for _ in range(n_span)]
             + [rj.ShaftElement(0.5 / n_overhang, 0.0, 0.05, steel) for _ in range(n_overhang)])
    tip = n_span + n_overhang
    disks = [rj.DiskElement.from_geometry(tip, steel, 0.07, 0.05, 0.35)]
    bearings = [rj.BearingElement(n, kxx=1e7, cxx=0.0) for n in (0, n_span)]
    return rj.Rotor(shaft, disks, bearings)


def test_friswell_5_9_9_two_elements(modal_fn, steel):
    res = modal_fn(overhung_rotor(steel, 1, 1), 0.0, 6)
    _assert_printed(np.asarray(res.wd), ["14.3469", "14.3469", "109.3168", "109.3168", "134.0519", "134.0519"], HZ)


@pytest.mark.parametrize("rpm, printed", [
    (0, ["14.3467", "14.3467", "100.348", "100.348", "132.148", "132.148"]),
    (4000, ["12.126", "16.538", "90.073", "100.905", "103.058", "186.784"]),
])
def test_friswell_5_9_9_converged(modal_fn, steel, rpm, printed):
    """30 elements (20 + 10), REFERENCE's converged [own] values."""
    res = modal_fn(overhung_rotor(steel, 20, 10), rpm * RPM, 6)
    _assert_printed(np.asarray(res.wd), printed, HZ)


# ---- Nelson & McVaugh (1976) rotor, Rayleigh beam ---------------------------

NM_POS_CM = [0.00, 1.27, 5.08, 7.62, 8.89, 10.16, 10.67, 11.43, 12.70, 13.46, 16.51, 19.05, 22.86,
             26.67, 28.70, 30.48, 31.50, 34.54, 35.81]
NM_INNER_CM = [0, 0, 0, 0, 0, 0, 1.52, 1.78, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1.52]
NM_OUTER_CM = [0.51, 1.02, 0.76, 2.03, 2.03, 3.30, 3.30, 2.54, 2.54, 1.27, 1.27, 1.52, 1.52, 1.27, 1.27,
               3.81, 2.03, 2.03]
NM_CASES = {  # rpm: first six whirl speeds, rpm [own]
    "A": {0: ["16269.4", "16269.4", "47706.4", "47706.4", "76220.8", "76220.8"],
          1000: ["16217.8", "16321.0", "47671.3", "47741.4", "76017.5", "76424.8"],
          4000: ["16063.1", "16476.0", "47565.2", "47845.6", "75411.1", "77039.8"],
          10000: ["15754.8", "16786.5", "47349.5", "48050.9", "74215.7", "78283.5"],
          20000: ["15244.7", "17303.8", "46979.4", "48383.6", "72281.5", "80388.3"]},
    "B": {0: ["14098.8", "16269.9", "39577.5", "47708.6", "66546.5", "76224.0"],
          4000: ["14083.4", "16285.4", "39576.0", "47707.9", "66477.9", "76304.6"]},
}


def nelson_mcvaugh(case):
    """18 Rayleigh elements (shear off), disk at node 4, bearings at nodes 10 and 14 (0-based)."""
    mat = rj.Material(rho=7806.0, E=2.078e11, Poisson=0.3)
    pos = np.array(NM_POS_CM) / 100
    shaft = [rj.ShaftElement(L, 2 * ri / 100, 2 * ro / 100, mat, shear_effects=False)
             for L, ri, ro in zip(np.diff(pos), NM_INNER_CM, NM_OUTER_CM)]
    disk = [rj.DiskElement(4, 1.401, 0.00136, 0.00203)]
    if case == "A":
        bearings = [rj.BearingElement(n, kxx=4.378e7, cxx=0.0) for n in (10, 14)]
    else:
        bearings = [rj.BearingElement(n, kxx=3.503e7, kxy=-0.8756e7, kyx=-0.8756e7, cxx=0.0) for n in (10, 14)]
    return rj.Rotor(shaft, disk, bearings)


def test_nelson_mcvaugh_mass():
    rotor = nelson_mcvaugh("A")
    _assert_printed([float(rotor.m)], ["3.848"])
    _assert_printed([float(rotor.m) - 1.401], ["2.447"])


@pytest.mark.parametrize("case, rpm", [(c, r) for c in NM_CASES for r in NM_CASES[c]])
def test_nelson_mcvaugh_whirl_speeds(modal_fn, case, rpm):
    res = modal_fn(nelson_mcvaugh(case), rpm * RPM, 6)
    _assert_printed(np.asarray(res.wd), NM_CASES[case][rpm], RPM)
