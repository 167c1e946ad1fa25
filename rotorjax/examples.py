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
    """ROSS's ``rotor_example`` (Friswell et al. 2010, example 5.9.1).

    Six 0.25 m elements of a 50 mm steel shaft; disks (70 mm thick, bore 50 mm,
    280 and 350 mm outer diameter) at nodes 2 and 4; isotropic 1 MN/m bearings
    at nodes 0 and 6 with no damping.
    """
    mat = steel()
    shaft = [ShaftElement(0.25, 0.0, 0.05, mat) for _ in range(6)]
    disks = [DiskElement.from_geometry(2, mat, 0.07, 0.05, 0.28),
             DiskElement.from_geometry(4, mat, 0.07, 0.05, 0.35)]
    bearings = [BearingElement(0, kxx=1e6, cxx=0.0), BearingElement(6, kxx=1e6, cxx=0.0)]
    return Rotor(shaft, disks, bearings)
