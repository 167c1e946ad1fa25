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
TURBOPUMP_LENGTHS = (0.025, 0.025, 0.030, 0.030, 0.040, 0.040, 0.030, 0.030, 0.025, 0.025)
TURBOPUMP_DIAMETERS = (0.025, 0.025, 0.030, 0.035, 0.035, 0.035, 0.035, 0.030, 0.030, 0.030)
TURBOPUMP_IMPELLER = dict(m=1.5, Id=2.0e-3, Ip=3.0e-3)
TURBOPUMP_TURBINE = dict(m=3.0, Id=4.0e-3, Ip=7.0e-3)
TURBOPUMP_PUMP_BEARING = 6.5e7
TURBOPUMP_DAMPERS = {3: 47.64, 5: 60.05, 7: 67.18, 8: 68.20}
TURBOPUMP_ETA_V = 1700.0
TURBOPUMP_ETA_H = 1.5e-4
# Design 2 (k = 1.5e7) relative to design 1 (k = 6.5e7), the paper's section 4.
DESIGN_K = (1.5e7, 6.5e7)
EXTERNAL_DAMPING_FACTOR = (2.5, 1.0)
INTERNAL_DAMPING_FACTOR = (0.26, 1.0)


def _design_factor(k, values):
    """Linear interpolation between the two published designs, held outside them."""
    import jax.numpy as jnp

    return jnp.interp(k, jnp.asarray(DESIGN_K), jnp.asarray(values))


def turbopump(k=6.5e7, seal=False):
    """The turbopump rotor of the paper at turbine-end support stiffness `k` (N/m).

    44 DOF (11 nodes); disks at nodes 3 (impeller) and 9 (turbine); bearings at
    node 4 (6.5e7 N/m) and node 7 (`k`); external dampers at nodes 3, 5, 7, 8
    and internal damping scaled between the paper's two designs (k = 6.5e7 and
    1.5e7) by linear interpolation in `k`. `k` may be traced (jit, grad, vmap).
    """
    import jax.numpy as jnp

    if seal:
        raise NotImplementedError("turbopump(seal=True) needs the seal model")
    mat = steel()
    fi = _design_factor(k, INTERNAL_DAMPING_FACTOR)
    fe = _design_factor(k, EXTERNAL_DAMPING_FACTOR)
    shaft = [ShaftElement(L, 0.0, d, mat, eta_v=TURBOPUMP_ETA_V * fi, eta_h=TURBOPUMP_ETA_H * fi)
             for L, d in zip(TURBOPUMP_LENGTHS, TURBOPUMP_DIAMETERS)]
    disks = [DiskElement(3, **TURBOPUMP_IMPELLER, tag="impeller"),
             DiskElement(9, **TURBOPUMP_TURBINE, tag="turbine")]
    bearings = [BearingElement(4, kxx=TURBOPUMP_PUMP_BEARING, cxx=0.0, tag="pump bearing"),
                BearingElement(7, kxx=jnp.asarray(k, dtype=float), cxx=0.0, tag="turbine bearing")]
    dampers = [BearingElement(n, kxx=0.0, cxx=c * fe, tag=f"damper {n}") for n, c in TURBOPUMP_DAMPERS.items()]
    return Rotor(shaft, disks, bearings + dampers)
