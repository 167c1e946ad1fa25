"""The rotor model: shaft, disks, linear supports and seals."""

import dataclasses

import equinox as eqx
import jax.numpy as jnp

from ._checks import concrete
from ._dofs import DOF_PER_NODE
from ._elements.bearing import BearingElement
from ._elements.disk import DiskElement
from ._elements.shaft import ShaftElement


class Rotor(eqx.Module):
    """A rotor: shaft elements in a line, rigid disks, linear supports and seals.

    Nodes are numbered 0..N-1 from left to right; shaft element ``i`` joins nodes
    ``i`` and ``i + 1``. The model is an immutable pytree: every physical value
    (lengths, diameters, masses, support coefficients, damping) is a JAX array
    leaf that can be traced by `jax.grad`, `jax.jacfwd` and `jax.vmap`; the
    topology (node count, element kinds, node indices) is static.

    **Arguments:**

    - `shaft_elements`: sequence of `ShaftElement`, left to right.
    - `disk_elements`: sequence of `DiskElement`.
    - `bearing_elements`: sequence of `BearingElement` (supports and external
      dampers; several at one node add up).
    - `seal_elements`: sequence of seal elements (e.g. `MuszynskaSeal`); the
      linear analyses use their linearisation about the centred position.

    **Raises:** `ValueError` for an empty shaft, element node numbers that are
    not consecutive, or a disk/bearing/seal node outside ``0..N-1``.
    """

    shaft_elements: tuple
    disk_elements: tuple
    bearing_elements: tuple
    seal_elements: tuple
    n_nodes: int = eqx.field(static=True)

    def __init__(self, shaft_elements, disk_elements=(), bearing_elements=(), seal_elements=()):
        shaft_elements = tuple(shaft_elements)
        if not shaft_elements:
            raise ValueError("Rotor.shaft_elements=() is invalid: give at least one ShaftElement")
        numbered = []
        for i, el in enumerate(shaft_elements):
            if not isinstance(el, ShaftElement):
                raise ValueError(f"Rotor.shaft_elements[{i}]={type(el).__name__} is invalid: "
                                 "pass ShaftElement objects")
            if el.n is not None and el.n != i:
                raise ValueError(
                    f"Rotor.shaft_elements[{i}].n={el.n} is invalid: elements must be given left to "
                    f"right with consecutive nodes, so element {i} must have n={i} (or n=None)")
            numbered.append(el if el.n == i else dataclasses.replace(el, n=i))
        n_nodes = len(shaft_elements) + 1
        for field, items, kind in (("disk_elements", disk_elements, DiskElement),
                                   ("bearing_elements", bearing_elements, BearingElement),
                                   ("seal_elements", seal_elements, None)):
            for j, el in enumerate(items):
                if kind is not None and not isinstance(el, kind):
                    raise ValueError(f"Rotor.{field}[{j}]={type(el).__name__} is invalid: "
                                     f"pass {kind.__name__} objects")
                if not 0 <= el.n < n_nodes:
                    raise ValueError(
                        f"Rotor.{field}[{j}].n={el.n} is out of range: this shaft has nodes "
                        f"0..{n_nodes - 1}; use a node index in that range")
        self.shaft_elements = tuple(numbered)
        self.disk_elements = tuple(disk_elements)
        self.bearing_elements = tuple(bearing_elements)
        self.seal_elements = tuple(seal_elements)
        self.n_nodes = n_nodes

    def save(self, path) -> None:
        """Write this rotor to a model file, ``.toml`` or ``.json`` by the suffix.

        `rotorjax.load` reads it back bit for bit (format: ``rotorjax/_model_file.py``,
        README "Model files").

        **Arguments:**

        - `path`: the file to write (str or `os.PathLike`); replaced atomically.

        **Raises:** `ValueError` for an unknown suffix or a rotor holding traced
        values (inside `jax.jit`, `jax.grad`, `jax.vmap`).
        """
        from ._model_file import save

        save(self, path)

    @property
    def ndof(self) -> int:
        """Number of degrees of freedom, ``4 * n_nodes``."""
        return DOF_PER_NODE * self.n_nodes

    @property
    def nodes_pos(self):
        """Axial position of every node, m (node 0 at z = 0)."""
        L = jnp.stack([e.L for e in self.shaft_elements])
        return jnp.concatenate([jnp.zeros(1), jnp.cumsum(L)])

    @property
    def has_hysteretic_damping(self) -> bool:
        """False only when every element's ``eta_h`` is a concrete zero."""
        for e in self.shaft_elements:
            v = concrete(e.eta_h)
            if v is None or v != 0:
                return True
        return False

    @property
    def m(self):
        """Total mass, kg (shaft plus disks; a tapered element is an exact hollow frustum)."""
        shaft = sum(e.material.rho * jnp.pi * e.L / 12 * (e.odl**2 + e.odl * e.odr + e.odr**2
                                                           - (e.idl**2 + e.idl * e.idr + e.idr**2))
                    if e.tapered else e.material.rho * jnp.pi * (e.odl**2 - e.idl**2) / 4 * e.L
                    for e in self.shaft_elements)
        return shaft + sum(d.m for d in self.disk_elements)
