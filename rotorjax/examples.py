"""Example rotors shared by the docs, tests, benchmarks and the CLI."""

from ._elements.bearing import BearingElement
from ._elements.disk import DiskElement
from ._elements.shaft import ShaftElement
from ._material import Material
from ._rotor import Rotor


def steel() -> Material:
    """The steel of ROSS and Friswell et al. (2010): rho 7810, E 211 GPa, G 81.2 GPa."""
    return Material(rho=7810.0, E=211e9, G_s=81.2e9, name="steel")


def rotor_example() -> Rotor:
    """ROSS's ``rotor_example``, the same geometry and values.

    Six 0.25 m elements of a 50 mm steel shaft; two equal disks (70 mm thick,
    bore 50 mm, outer diameter 280 mm) at nodes 2 and 4; undamped bearings at
    nodes 0 and 6 with kxx = 1 MN/m, kyy = 0.8 MN/m.
    """
    mat = steel()
    shaft = [ShaftElement(0.25, 0.0, 0.05, mat) for _ in range(6)]
    disks = [DiskElement.from_geometry(2, mat, 0.07, 0.05, 0.28),
             DiskElement.from_geometry(4, mat, 0.07, 0.05, 0.28)]
    bearings = [BearingElement(0, kxx=1e6, kyy=0.8e6, cxx=0.0),
                BearingElement(6, kxx=1e6, kyy=0.8e6, cxx=0.0)]
    return Rotor(shaft, disks, bearings)


def duffing_jeffcott(k3=2e14, kb=2e6, cb=60.0) -> Rotor:
    """A Duffing-type Jeffcott rotor: hardening radial support at the disk (nodes 0..4).

    Four 0.15 m elements of a 30 mm steel shaft, an 8 kg disk at node 2 (the
    midspan), isotropic bearings ``kb`` (N/m) with damping ``cb`` (N s/m) at
    nodes 0 and 4, and a `CubicSpring` ``F = -k3 |q|^2 q`` (``k3`` in N/m^3) at
    the disk. Axisymmetric, so its response to a forward unbalance is a
    circular whirl and the single-harmonic response is exact: with ``2e-6 kg m``
    at the disk the curve bends right over the first critical (356 rad/s) and
    has two folds, at about 362 and 460 rad/s (the jump-up and jump-down speeds
    of the hysteresis). Used by notebook 06 and ``benchmarks/bench_branches.py``.
    """
    from ._elements.nonlinear import CubicSpring

    mat = Material(rho=7810.0, E=2.1e11, G_s=8.1e10, name="steel")
    shaft = [ShaftElement(0.15, 0.0, 0.03, mat) for _ in range(4)]
    disks = [DiskElement(2, 8.0, 0.02, 0.035)]
    bearings = [BearingElement(0, kxx=kb, cxx=cb), BearingElement(4, kxx=kb, cxx=cb)]
    return Rotor(shaft, disks, bearings, nonlinear_elements=[CubicSpring(2, k3)])


# --- The turbopump of Bai, Xu & Wang (the target paper) --------------------------
#
# Published: 10 Timoshenko elements / 11 nodes, impeller disk at node 3, turbine
# disk at node 9, bearings at nodes 4 (pump end, 6.5e7 N/m) and 7 (turbine end,
# stiffness k), external dampers 47.64, 60.05, 67.18, 68.20 N s/m at nodes 3, 5,
# 7, 8 (design k = 6.5e7), eta_v = 1700 N s/m^2, eta_h = 1.5e-4; at k = 1.5e7
# the external damping is "2-3 times" and the internal damping "about 26 %".
# NOT published: the shaft geometry and material, the disk data, the seal
# pressure drop and fluid. The values below are a documented first guess
# (total length 0.3 m, light short pump end), to be calibrated against the
# paper's Table 3.
def paper_tables():
    """The target paper's data, transcribed: Tables 1-3 of Bai, Xu & Wang
    (a copy of the project's ``shared/paper/tables.json``, shipped with the
    package as ``rotorjax/data/paper_tables.json``), as a dict."""
    import json
    from importlib import resources

    with resources.files("rotorjax").joinpath("data/paper_tables.json").open() as f:
        return json.load(f)


def _turbopump_geometry():
    """The turbopump geometry: the calibrated set shipped in
    ``rotorjax/data/turbopump.json`` (see its ``"source"`` entry)."""
    import json
    from importlib import resources

    with resources.files("rotorjax").joinpath("data/turbopump.json").open() as f:
        return json.load(f)


_GEOMETRY = _turbopump_geometry()
TURBOPUMP_ELEMENTS = 10  # shaft elements (11 nodes, 44 DOF)
TURBOPUMP_STEEL = dict(rho=7810.0, E=211e9, G_s=81.2e9)  # a geometry without "material"
TURBOPUMP_PUMP_BEARING = 6.5e7
TURBOPUMP_DAMPERS = {3: 47.64, 5: 60.05, 7: 67.18, 8: 68.20}
# eta_v: the paper's 1700 N s/m^2 times the geometry's "eta_v_factor", a
# calibration factor for the unknown distribution of internal damping (Table 2's
# w_s at k = 6.5e7 fixes it).
TURBOPUMP_ETA_V_PAPER = 1700.0
TURBOPUMP_ETA_H = 1.5e-4
# Design 2 (k = 1.5e7) relative to design 1 (k = 6.5e7), the paper's section 4:
# external damping "2-3 times", internal damping "about 26 %".
DESIGN_K = (1.5e7, 6.5e7)
EXTERNAL_DAMPING_FACTOR = (_GEOMETRY.get("external_damping_factor_design2", 2.5), 1.0)
INTERNAL_DAMPING_FACTOR = (_GEOMETRY.get("internal_damping_factor_design2", 0.26), 1.0)


def _design_factor(k, values):
    """Damping factor at stiffness `k`: the paper measured the damping only at
    its two designs (k = 1.5e7 and 6.5e7 N/m), so it is linear in k between
    them and held beyond them (the paper's reading: damping "determined
    according to the test data"), with a quadratic knee of width
    `DAMPING_KNEE` (in units of the design interval) just outside each design
    so that the factor, and every derivative with respect to k, is continuous:
    exact and linear on [1.5e7, 6.5e7], constant beyond the knees, where it is
    off the design value by half the knee (2.5 % of the span between the two
    designs' factors)."""
    import jax.numpy as jnp

    (k1, k2), (f1, f2) = DESIGN_K, values
    t = (k - k1) / (k2 - k1)
    d = DAMPING_KNEE
    lo = jnp.where(t < -d, -d / 2, t + t**2 / (2 * d))
    hi = jnp.where(t > 1 + d, 1 + d / 2, t - (t - 1) ** 2 / (2 * d))
    s = jnp.where(t < 0, lo, jnp.where(t > 1, hi, t))
    return f1 + (f2 - f1) * s


DAMPING_KNEE = 0.1


# Seal (paper Table 1) and the fluid, which the paper leaves unspecified: nu =
# 1.093e-6 m^2/s (Table 1) is water near 17 C, so rho = 1000 kg/m^3 is assumed;
# the pressure drop and inlet loss are assumptions too (calibrated later).
SEAL_NODE = 3
SEAL_LENGTH = 0.021
SEAL_RADIUS = 0.0453
SEAL_CLEARANCE = 0.15e-3
SEAL_TAU0, SEAL_B, SEAL_N = 0.49, 0.5, 2.5
SEAL_NU = 1.093e-6
SEAL_RHO = 1000.0
SEAL_DP = _GEOMETRY.get("seal", {}).get("dP", 3.0e6)
SEAL_Z = _GEOMETRY.get("seal", {}).get("z", 0.1)
UNBALANCE_ECCENTRICITY = 0.01e-3  # m, the pump-end (impeller) disk


def turbopump_seal(seal_length=SEAL_LENGTH, seal_radius=SEAL_RADIUS, dP=SEAL_DP, z=SEAL_Z):
    """The paper's impeller seal at node 3: Muszynska law with Black-Childs
    coefficients at the analysis speed; the clearance scales with the radius
    (constant clearance/radius ratio, as in the paper's Fig. 12 study)."""
    from ._elements.seal import BlackChildsSeal

    c = SEAL_CLEARANCE * seal_radius / SEAL_RADIUS
    return BlackChildsSeal(SEAL_NODE, seal_length, seal_radius, c, dP, SEAL_RHO, SEAL_NU,
                           z=z, tau0=SEAL_TAU0, b=SEAL_B, n_exp=SEAL_N, tag="impeller seal")


def turbopump_unbalance(geometry=None):
    """The paper's unbalance: 0.01 mm mass eccentricity of the impeller disk
    (of `geometry`, as in `turbopump`)."""
    from ._elements.unbalance import Unbalance

    g = _GEOMETRY if geometry is None else geometry
    return [Unbalance(3, g["impeller"]["m"] * UNBALANCE_ECCENTRICITY, 0.0)]


def turbopump(k=6.5e7, seal=False, seal_length=SEAL_LENGTH, seal_radius=SEAL_RADIUS, dP=None,
              geometry=None):
    """The turbopump rotor of the paper at turbine-end support stiffness `k` (N/m).

    44 DOF (11 nodes); disks at nodes 3 (impeller) and 9 (turbine); bearings at
    node 4 (6.5e7 N/m) and node 7 (`k`); external dampers at nodes 3, 5, 7, 8
    and internal damping scaled between the paper's two designs (k = 6.5e7 and
    1.5e7): linear in `k` between them, held beyond them (`_design_factor`).
    With ``seal=True`` the impeller seal
    (`turbopump_seal`) acts at node 3. `k`, `seal_length`, `seal_radius` and
    `dP` may be traced (jit, grad, vmap).

    `geometry`: the unpublished data, a dict in the format of the shipped
    ``rotorjax/data/turbopump.json`` (``lengths``, ``diameters``, ``impeller``
    and ``turbine`` {m, Id, Ip}, ``material`` {rho, E, G_s}, ``eta_v_factor``,
    ``seal`` {dP, z}); None is the calibrated, shipped set. Its values may be
    traced too (the calibration differentiates through them). `dP` (Pa)
    overrides the geometry's seal pressure drop.
    """
    import jax.numpy as jnp

    g = _GEOMETRY if geometry is None else geometry
    lengths, diameters = g["lengths"], g["diameters"]
    if len(lengths) != TURBOPUMP_ELEMENTS or len(diameters) != TURBOPUMP_ELEMENTS:
        raise ValueError(f"turbopump: geometry has {len(lengths)} lengths and {len(diameters)} diameters; "
                         f"the turbopump model has {TURBOPUMP_ELEMENTS} elements: give one of each per element")
    mat = Material(**g.get("material", TURBOPUMP_STEEL), name="turbopump shaft")
    eta_v = TURBOPUMP_ETA_V_PAPER * g.get("eta_v_factor", 1.0)
    seal_data = g.get("seal", {})
    dP = seal_data.get("dP", SEAL_DP) if dP is None else dP
    fi = _design_factor(k, INTERNAL_DAMPING_FACTOR)
    fe = _design_factor(k, EXTERNAL_DAMPING_FACTOR)
    shaft = [ShaftElement(L, 0.0, d, mat, eta_v=eta_v * fi, eta_h=TURBOPUMP_ETA_H * fi)
             for L, d in zip(lengths, diameters)]
    disks = [DiskElement(3, **g["impeller"], tag="impeller"),
             DiskElement(9, **g["turbine"], tag="turbine")]
    bearings = [BearingElement(4, kxx=TURBOPUMP_PUMP_BEARING, cxx=0.0, tag="pump bearing"),
                BearingElement(7, kxx=jnp.asarray(k, dtype=float), cxx=0.0, tag="turbine bearing")]
    dampers = [BearingElement(n, kxx=0.0, cxx=c * fe, tag=f"damper {n}") for n, c in TURBOPUMP_DAMPERS.items()]
    seals = [turbopump_seal(seal_length, seal_radius, dP, seal_data.get("z", SEAL_Z))] if seal else []
    return Rotor(shaft, disks, bearings + dampers, seals)
