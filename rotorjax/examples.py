"""Example rotors shared by the docs, tests, benchmarks and the CLI.

The paper's turbopump (`turbopump`, its seal, unbalance, constants and seal
design problem) and the paper's tables live with the paper study in
`rotorjax.paper`; they are re-exported here, so ``rj.examples.turbopump(...)``
is the short way to build it.
"""

from ._elements.bearing import BearingElement
from ._elements.disk import DiskElement
from ._elements.shaft import ShaftElement
from ._material import Material
from ._rotor import Rotor

# The paper's turbopump and data (rotorjax/paper/turbopump.py, rotorjax/paper/tables.py).
from .paper.tables import paper_tables as paper_tables
from .paper.turbopump import DAMPING_KNEE as DAMPING_KNEE
from .paper.turbopump import DESIGN_K as DESIGN_K
from .paper.turbopump import EXTERNAL_DAMPING_FACTOR as EXTERNAL_DAMPING_FACTOR
from .paper.turbopump import GEOMETRY as GEOMETRY
from .paper.turbopump import INTERNAL_DAMPING_FACTOR as INTERNAL_DAMPING_FACTOR
from .paper.turbopump import SEAL_B as SEAL_B
from .paper.turbopump import SEAL_CLEARANCE as SEAL_CLEARANCE
from .paper.turbopump import SEAL_DP as SEAL_DP
from .paper.turbopump import SEAL_LENGTH as SEAL_LENGTH
from .paper.turbopump import SEAL_LENGTH_BOUNDS as SEAL_LENGTH_BOUNDS
from .paper.turbopump import SEAL_N as SEAL_N
from .paper.turbopump import SEAL_NODE as SEAL_NODE
from .paper.turbopump import SEAL_NU as SEAL_NU
from .paper.turbopump import SEAL_RADIUS as SEAL_RADIUS
from .paper.turbopump import SEAL_RADIUS_BOUNDS as SEAL_RADIUS_BOUNDS
from .paper.turbopump import SEAL_RHO as SEAL_RHO
from .paper.turbopump import SEAL_TAU0 as SEAL_TAU0
from .paper.turbopump import SEAL_Z as SEAL_Z
from .paper.turbopump import TURBOPUMP_DAMPERS as TURBOPUMP_DAMPERS
from .paper.turbopump import TURBOPUMP_ELEMENTS as TURBOPUMP_ELEMENTS
from .paper.turbopump import TURBOPUMP_ETA_H as TURBOPUMP_ETA_H
from .paper.turbopump import TURBOPUMP_ETA_V_PAPER as TURBOPUMP_ETA_V_PAPER
from .paper.turbopump import TURBOPUMP_PUMP_BEARING as TURBOPUMP_PUMP_BEARING
from .paper.turbopump import TURBOPUMP_STEEL as TURBOPUMP_STEEL
from .paper.turbopump import UNBALANCE_ECCENTRICITY as UNBALANCE_ECCENTRICITY
from .paper.turbopump import design_factor as design_factor
from .paper.turbopump import turbopump as turbopump
from .paper.turbopump import turbopump_geometry as turbopump_geometry
from .paper.turbopump import turbopump_seal as turbopump_seal
from .paper.turbopump import turbopump_seal_problem as turbopump_seal_problem
from .paper.turbopump import turbopump_seal_rotor as turbopump_seal_rotor
from .paper.turbopump import turbopump_unbalance as turbopump_unbalance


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
