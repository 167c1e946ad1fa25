"""The rotor model: shaft, disks, linear supports and seals."""

import dataclasses

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .._infra.checks import check_type, concrete, sequence
from .dofs import DOF_PER_NODE
from .._elements.bearing import AbstractLinearSupport
from .._elements.disk import DiskElement
from .._elements.nonlinear import AbstractNonlinearElement
from .._elements.shaft import ShaftElement


class Rotor(eqx.Module):
    """A rotor: shaft elements in a line, rigid disks, linear supports and seals.

    Nodes are numbered 0..N-1 from left to right; a shaft element with ``n = k``
    joins nodes ``k`` and ``k + 1`` (position ``k``). Without explicit ``n`` the
    elements are consecutive: element ``i`` joins nodes ``i`` and ``i + 1``.

    **Parallel shaft layers.** Several elements with the same ``n`` are layers
    between nodes ``n`` and ``n + 1`` (e.g. a sleeve shrunk over the shaft, as
    in ROSS's ``compressor_example``): their matrices add, as in ROSS. The rules:

    - `shaft_elements` are given in non-decreasing ``n``, starting at 0, with
      every position ``0..N-2`` covered (no gaps);
    - an element with ``n=None`` takes the position after the previous
      element's (0 for the first one), so all-``None`` is the consecutive shaft
      and a layer needs an explicit ``n`` equal to its predecessor's;
    - the layers at one position have the same length ``L`` (checked for
      concrete values); `nodes_pos` uses the first layer's.

    ``N = n_nodes = (last element's n) + 2``. The stored elements all carry
    their ``n``. The model is an immutable pytree: every physical value
    (lengths, diameters, masses, support coefficients, damping) is a JAX array
    leaf that can be traced by `jax.grad`, `jax.jacfwd` and `jax.vmap`; the
    topology (node count, element kinds, node indices) is static.

    **Arguments:**

    - `shaft_elements`: sequence of `ShaftElement`, left to right (layers at one
      position next to each other).
    - `disk_elements`: sequence of `DiskElement`.
    - `bearing_elements`: sequence of linear supports, `AbstractLinearSupport`
      (`BearingElement`: supports and external dampers; several at one node add up).
    - `seal_elements`: sequence of seal elements (e.g. `MuszynskaSeal`; any
      `AbstractNonlinearElement`); the linear analyses use their linearisation
      about the centred position.
    - `nonlinear_elements`: sequence of other nonlinear nodal forces
      (`NodalForce`, `CubicSpring`, `RubContact`, `SqueezeFilmDamper`,
      `JournalBearing`, any `AbstractNonlinearElement`). Seals may be given here
      too: they join `seal_elements` (in order after it). The time integrators,
      shooting, Floquet, `onset_speed`, `harmonic_balance` and `continuation`
      apply them as nonlinear forces; the linear analyses use their linearisation
      (``matrices``) about the centred rest position, or a loaded journal
      bearing's static equilibrium. Several nonlinear elements may share a node:
      their forces add.

    **Raises:** `ValueError` for an empty shaft, a shaft element whose ``n`` is
    below its predecessor's or leaves a gap (the message names the element and
    the missing span), layers at one position with different ``L`` (naming
    both), or a disk/bearing/seal/nonlinear node outside ``0..N-1``;
    `rotorjax._infra.checks.InputTypeError` (a `TypeError` and a `ValueError`) naming
    the field and index (``Rotor.bearing_elements[2]``), the type received and
    what to pass, for an element of the wrong kind: not a `ShaftElement`,
    `DiskElement`, `AbstractLinearSupport` (bearing_elements) or
    `AbstractNonlinearElement` (seal_elements, nonlinear_elements), or a field
    that is not a sequence.
    """

    shaft_elements: tuple
    disk_elements: tuple
    bearing_elements: tuple
    seal_elements: tuple
    nonlinear_elements: tuple
    n_nodes: int = eqx.field(static=True)

    def __init__(self, shaft_elements, disk_elements=(), bearing_elements=(), seal_elements=(),
                 nonlinear_elements=()):
        from .._elements.seal import AbstractMuszynskaSeal

        numbered, n_nodes = number_shafts(shaft_elements)
        disk_elements = sequence(disk_elements, "Rotor.disk_elements")
        bearing_elements = sequence(bearing_elements, "Rotor.bearing_elements")
        seal_elements = sequence(seal_elements, "Rotor.seal_elements")
        nonlinear_elements = sequence(nonlinear_elements, "Rotor.nonlinear_elements")
        for field, items, kind in (("disk_elements", disk_elements, DiskElement),
                                   ("bearing_elements", bearing_elements, AbstractLinearSupport),
                                   ("seal_elements", seal_elements, AbstractNonlinearElement),
                                   ("nonlinear_elements", nonlinear_elements, AbstractNonlinearElement)):
            for j, el in enumerate(items):
                check_type(el, kind, f"Rotor.{field}[{j}]", _FIXES[field] + _elsewhere(el))
        seal_elements = seal_elements + tuple(
            e for e in nonlinear_elements if isinstance(e, AbstractMuszynskaSeal))
        nonlinear_elements = tuple(e for e in nonlinear_elements
                                   if not isinstance(e, AbstractMuszynskaSeal))
        for field, items in (("disk_elements", disk_elements), ("bearing_elements", bearing_elements),
                             ("seal_elements", seal_elements), ("nonlinear_elements", nonlinear_elements)):
            for j, el in enumerate(items):
                if not 0 <= el.n < n_nodes:
                    raise ValueError(
                        f"Rotor.{field}[{j}].n={el.n} is out of range: this shaft has nodes "
                        f"0..{n_nodes - 1}; use a node index in that range")
        self.shaft_elements = tuple(numbered)
        self.disk_elements = tuple(disk_elements)
        self.bearing_elements = tuple(bearing_elements)
        self.seal_elements = tuple(seal_elements)
        self.nonlinear_elements = nonlinear_elements
        self.n_nodes = n_nodes

    @property
    def nonlinear_forces(self) -> tuple:
        """Every element the time integrators apply as a nonlinear force: the seals, then
        `nonlinear_elements`."""
        return self.seal_elements + self.nonlinear_elements

    @property
    def ndof(self) -> int:
        """Number of degrees of freedom, ``4 * n_nodes``."""
        return DOF_PER_NODE * self.n_nodes

    @property
    def has_layers(self) -> bool:
        """True when some position holds several (parallel) shaft elements."""
        return len(self.shaft_elements) != self.n_nodes - 1

    @property
    def nodes_pos(self):
        """Axial position of every node, m (node 0 at z = 0); one length per
        position (its first layer's)."""
        els = self.shaft_elements
        L = jnp.stack([e.L for k, e in enumerate(els) if k == 0 or e.n != els[k - 1].n])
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


_FIXES = {
    "disk_elements": "pass DiskElement objects",
    "bearing_elements": "pass linear supports (BearingElement, or your own AbstractLinearSupport subclass)",
    "seal_elements": "pass seals (MuszynskaSeal, BlackChildsSeal) or other AbstractNonlinearElement objects",
    "nonlinear_elements": "pass nonlinear elements (NodalForce, CubicSpring, RubContact, "
                          "SqueezeFilmDamper, a seal, or your own AbstractNonlinearElement subclass)",
}


def _elsewhere(el):
    """Where `el` belongs when it is a model element given in the wrong field."""
    if isinstance(el, AbstractLinearSupport):
        return f"; a {type(el).__name__} goes in bearing_elements"
    if isinstance(el, AbstractNonlinearElement):
        return f"; a {type(el).__name__} goes in seal_elements or nonlinear_elements"
    if isinstance(el, DiskElement | ShaftElement):
        return f"; a {type(el).__name__} goes in {'disk' if isinstance(el, DiskElement) else 'shaft'}_elements"
    return ""


def _at(i, el, field=None, value=None):
    """``Rotor.shaft_elements[i].field=value (tag 't')`` for messages."""
    tag = "" if el.tag is None else f" (tag {el.tag!r})"
    what = "" if field is None else f".{field}={value!r}"
    return f"Rotor.shaft_elements[{i}]{what}{tag}"


def number_shafts(shaft_elements):
    """``(elements with their n set, n_nodes)``, checked against the rules of
    `Rotor` (non-decreasing ``n`` from 0, no gaps, equal ``L`` per position);
    ``ValueError`` naming the element(s) otherwise."""
    shaft_elements = sequence(shaft_elements, "Rotor.shaft_elements")
    if not shaft_elements:
        raise ValueError("Rotor.shaft_elements=() is invalid: give at least one ShaftElement")
    numbered = []
    for i, el in enumerate(shaft_elements):
        check_type(el, ShaftElement, f"Rotor.shaft_elements[{i}]", "pass ShaftElement objects" + _elsewhere(el))
        prev = numbered[-1] if numbered else None
        n = (0 if prev is None else prev.n + 1) if el.n is None else el.n
        if prev is None and n != 0:
            raise ValueError(
                f"{_at(i, el, 'n', n)} is invalid: the shaft starts at node 0, so the span of nodes "
                f"0..{n} has no element; give the first element n=0 (or n=None)")
        if prev is not None and n < prev.n:
            raise ValueError(
                f"{_at(i, el, 'n', n)} is invalid: it is below {_at(i - 1, prev, 'n', prev.n)}; give the "
                "elements left to right in non-decreasing n (the layers at one position together)")
        if prev is not None and n > prev.n + 1:
            raise ValueError(
                f"{_at(i, el, 'n', n)} is invalid: {_at(i - 1, prev, 'n', prev.n)} ends at node {prev.n + 1}, "
                f"so the span of nodes {prev.n + 1}..{n} has no element (a gap: positions must be "
                f"consecutive); give n={prev.n + 1} or add the missing elements")
        if prev is not None and n == prev.n:
            first = next(k for k in range(i) if numbered[k].n == n)
            a, b = concrete(numbered[first].L), concrete(el.L)
            if a is not None and b is not None and not np.array_equal(a, b):
                raise ValueError(
                    f"{_at(i, el, 'L', b.item())} is invalid: it is a parallel layer at n={n} with "
                    f"{_at(first, numbered[first], 'L', a.item())}; the layers at one position must have "
                    "the same length")
        numbered.append(el if el.n == n else dataclasses.replace(el, n=n))
    return tuple(numbered), numbered[-1].n + 2
