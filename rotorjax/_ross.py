"""Conversion between ROSS 2.3 rotors and rotorjax rotors: `from_ross` and `to_ross`.

ROSS (``ross-rotordynamics``, petrobras/ross) carries 6 DOF per node (x, y, z,
alpha, beta, theta); rotorjax carries the lateral 4 (x, y, alpha, beta) with the
same signs and order, so a converted rotor has the lateral matrices of the ROSS
rotor, entry for entry. ROSS's axial and torsional DOFs are uncoupled from the
lateral ones for every element converted here and are dropped. ROSS is imported
inside the functions only (the optional extra ``pip install "rotorjax[ross]"``).

**What converts (`from_ross`).** A `ross.Rotor` with one shaft whose elements
cover the positions ``n = 0, 1, ..., N-1`` in order, one element or several
parallel layers (elements sharing an ``n`` and their length, e.g. the sleeves
of ``compressor_example``; their matrices add in both codes) per position, and:

- `ross.ShaftElement` -> `ShaftElement`: n, L, idl, odl, material (rho, E,
  G_s, name), shear_effects, rotary_inertia, gyroscopic, shear_method_calc,
  Rayleigh damping ``alpha``, ``beta`` (``C = alpha M + beta K``, the same
  element matrices in both codes), tag. An element with ``idl != idr`` or
  ``odl != odr`` becomes a tapered element (the same Genta & Gugliotta conical
  element as ROSS), a uniform one a uniform one.
- `ross.DiskElement` (m, Id, Ip) -> `DiskElement(n, m, Id, Ip)`.
- `ross.PointMass` on a shaft node with ``mx == my`` -> `DiskElement` with
  ``Id = Ip = 0`` (``mz`` is axial and dropped). ROSS 2.3 itself gives such a
  point mass three extra, massless DOFs, so ROSS's own analyses of that rotor
  fail (singular mass matrix); the converted rotor is the evident model.
- `ross.BearingElement`, `ross.SealElement` and the ROSS classes that compute
  a coefficient table once, at construction, and whose linear model is that
  table (`BearingFluidFlow`, `BallBearingElement`, `RollerBearingElement`,
  `CylindricalBearing`, `PlainJournal`, `TiltingPad`, `SqueezeFilmDamper`,
  `LabyrinthSeal`, `HolePatternSeal`, `HybridSeal`) -> `BearingElement` with
  the 8 coefficients kxx..cyy (a seal is a speed-dependent linear support in
  rotorjax). The rotorjax element holds the table only: it does not recompute
  the fluid film or the seal at another load, clearance or temperature.
  ``kzz``, ``czz``, ``mzz`` are axial and dropped.

**Bearing tables.** ROSS interpolates a table with
``scipy.interpolate.UnivariateSpline`` (a *smoothing* cubic spline, which does
not pass exactly through its data: 1e-8 to 3e-3 relative at the tabulated
speeds of ``compressor_example``'s bearings and seals), or ``interp1d`` for 2-3
speeds, and extrapolates silently; rotorjax interpolates linearly. A converted
bearing is tabulated at `bearing_speeds` (default: the ROSS table's own
speeds) with the values of *ROSS's interpolant* there, so the converted rotor
reproduces ROSS's model exactly at those speeds; between them the two differ by
the spline's curvature (pass a finer `bearing_speeds` to shrink that). Outside
the tabulated range the converted bearing follows `extrapolation`: ``"raise"``
(default; a run-time error instead of ROSS's silent extrapolation) or
``"hold"``. Constant-coefficient bearings stay constant.

**What raises.** `ValueError` for a structure rotorjax cannot hold: parallel
layers of different lengths (ROSS then takes the shortest for the node
positions), a gap or a second shaft (`ross.CoAxialRotor`), an element or
``n_link`` on a node off the shaft (support systems). `NotImplementedError`
for content without a rotorjax equivalent: axial force or torque (geometric
stiffness), ROSS's ``"hutchinson"`` shear coefficient
(ROSS 2.3's formula lacks a factor (1 + nu); rotorjax's ``"hutchinson"`` is
the corrected one, a different model), `CouplingElement`, `GearElement` and
`MultiRotor`, `MagneticBearingElement` (its table is the linearised actuator
and controller response), `ThrustPad` and other axial-only supports, bearing
mass coefficients (mxx, myy, mxy, myx), point masses with ``mx != my``, and any
element class not listed above. All problems of a rotor are reported at once,
each naming the element (class, list and index, tag, node) and the reason; the
exception type is that of the first one.

**`to_ross`** is the inverse for shafts (uniform and tapered, parallel layers,
Rayleigh damping), disks and
bearings (`ross.BearingElement`; a table keeps rotorjax's linear interpolation,
installed as the element's interpolants: ``"hold"`` holds the end values,
``"raise"`` gives NaN outside the table, since ROSS evaluates some matrices at
speed 0 where an exception would break it). ROSS orders bearings by node, so
``from_ross(to_ross(r))`` returns r's bearings in that (stable) order. It
raises `NotImplementedError` for internal damping (``eta_v``, ``eta_h`` != 0),
``"hutchinson"`` with shear effects (see above) and seals (the Muszynska and
Black–Childs forces are nonlinear) unless `seal_speeds` is given: then each
seal is exported as a `ross.SealElement` tabulated at those speeds with its
linearisation about the centred position (stiffness, damping and added mass).
It also raises `NotImplementedError` for `Rotor.nonlinear_elements` (rub
contacts, squeeze-film dampers, cubic springs, user `NodalForce` laws): ROSS
has no nonlinear elements, and no linear stand-in is exported silently.
ROSS needs unique tags (duplicates raise `ValueError`) and material names
without spaces (spaces become ``_``). The installed linear interpolants live in
memory only: ROSS's ``save``/``load`` rebuild its smoothing splines.

**Validated** (``tests/test_ross_interop.py``): ``rotor_example``,
``rotor_example_6dof``, ``compressor_example`` (parallel layers, tabulated
bearings and seals, compared at table speeds), ``rotor_example_with_damping``
(shaft Rayleigh damping), a ``ross.stochastic.st_rotor_example`` rotor and a
tapered rotor with tabulated bearing, seal and ``CylindricalBearing``
coefficients give ROSS's lateral natural frequencies, log decs and unbalance
response to 1e-6, and ``to_ross(from_ross(r))`` ROSS's own eigenvalues;
``coaxrotor_example``, ``rotor_amb_example`` (magnetic bearings) and
``two_shaft_rotor_example`` raise naming their elements.
"""

import numpy as np

ROSS_INSTALL = 'pip install "rotorjax[ross]"'
# ROSS classes whose linear model is the coefficient table computed at construction.
TABLE_BEARINGS = ("BearingElement", "SealElement", "BearingFluidFlow", "BallBearingElement",
                  "RollerBearingElement", "CylindricalBearing", "PlainJournal", "TiltingPad",
                  "SqueezeFilmDamper", "LabyrinthSeal", "HolePatternSeal", "HybridSeal")
_COEFFICIENTS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
_MASSES = ("mxx", "mxy", "myx", "myy")
_AXIAL = ("kzz", "czz", "mzz")
_MAX_LISTED = 3  # elements named per reason
_WHY = dict(
    coaxial="a rotor of several coaxial shafts; rotorjax models one shaft",
    gears="shafts coupled by gears; rotorjax models one shaft and has no gear element",
    subclass="a ROSS Rotor subclass not reviewed for conversion",
    layer_length="is a parallel layer of another length; rotorjax needs the layers at one position to have "
                 "the same L",
    gap="a gap, a second shaft or elements out of order (rotorjax: one shaft, its positions in order)",
    shaft_class="no rotorjax equivalent (rotorjax has ShaftElement only)",
    prestress="(geometric stiffness) are not modelled in rotorjax",
    hutchinson="shear_method_calc='hutchinson' in ROSS 2.3 lacks a factor (1 + Poisson); rotorjax's "
               "'hutchinson' is the corrected coefficient, a different model (use 'cowper')",
    off_shaft="is not a shaft node; support-system nodes (n_link) are not modelled in rotorjax",
    disk_class="no rotorjax equivalent (rotorjax has rigid DiskElement only)",
    mass_class="no rotorjax equivalent",
    anisotropic="mx != my; a rotorjax disk has one mass",
    n_link="links it to another node; rotorjax supports act between a shaft node and the ground "
           "(support systems are not modelled)",
    bearing_mass="are non-zero; rotorjax bearings have no mass",
    axial_only="axial-only support (kzz, czz); rotorjax has no axial DOF",
    magnetic="an active magnetic bearing (actuator and controller): its coefficients are the controller's "
             "frequency response, and rotorjax has no active-bearing element",
    thrust="an axial (thrust) bearing; rotorjax has no axial DOF",
    bearing_class="a bearing class without a reviewed rotorjax equivalent",
    overrides="overrides BearingElement.K/C/M, so its model is not its table",
    not_finite="its coefficients are not finite at bearing_speeds (an element exported by to_ross with "
               "extrapolation='raise' is NaN outside its table)",
    duplicate_tag="ROSS needs unique tags",
    internal_damping="(internal damping) has no ROSS equivalent",
    rj_hutchinson="shear_method_calc='hutchinson' is the corrected Hutchinson coefficient; ROSS 2.3's "
                  "'hutchinson' differs by a factor (1 + Poisson)",
    seal="a nonlinear seal force has no ROSS equivalent; pass seal_speeds=[...] to export its "
         "linearisation as a ross.SealElement",
    nonlinear="a nonlinear nodal force has no ROSS equivalent (ROSS has no nonlinear elements); remove "
              "it for the export (its linearisation at the centre is element.matrices(speed), which a "
              "ross.BearingElement can hold)",
)


def _import_ross():
    try:
        import ross
    except ImportError as err:
        raise ImportError(f"rotorjax.from_ross / to_ross need ROSS 2.3 (ross-rotordynamics): {ROSS_INSTALL}") from err
    return ross


class _Problems:
    """The problems found in one conversion, raised together; elements with
    the same reason are listed on one line."""

    def __init__(self, what):
        self.what, self.groups = what, {}

    def add(self, kind, subject, reason):
        self.groups.setdefault((kind, reason), []).append(subject)

    @property
    def count(self):
        return sum(len(v) for v in self.groups.values())

    def raise_if_any(self):
        if not self.groups:
            return
        lines = []
        for (_, reason), subjects in self.groups.items():
            more = f" and {len(subjects) - _MAX_LISTED} more" if len(subjects) > _MAX_LISTED else ""
            lines.append(f"  - {'; '.join(subjects[:_MAX_LISTED])}{more}: {reason}")
        kind = next(iter(self.groups))[0]
        raise kind(f"{self.what} ({self.count} problem(s)):\n" + "\n".join(lines))


def _name(el, field, i):
    return f"{type(el).__name__} {field}[{i}] (tag {getattr(el, 'tag', None)!r}, n={getattr(el, 'n', None)})"


# ---- from_ross -------------------------------------------------------------


def from_ross(rotor, *, bearing_speeds=None, extrapolation="raise"):
    """A rotorjax `Rotor` equal to the lateral model of a ROSS 2.3 rotor.

    The rules (what converts, what raises, the bearing-table policy) are in the
    docstring of ``rotorjax._ross``.

    **Arguments:**

    - `rotor`: a `ross.Rotor`.
    - `bearing_speeds`: rotor speeds (rad/s, increasing) at which every
      frequency-dependent ROSS bearing is tabulated, with the values of ROSS's
      own interpolant (outside ROSS's table: its extrapolation). Default: each
      bearing's own ``frequency`` table.
    - `extrapolation`: the converted tables' policy outside their range,
      ``"raise"`` (default) or ``"hold"`` (see `BearingElement`). A bearing
      exported by `to_ross` keeps the policy it was exported with.

    **Returns:** a `rotorjax.Rotor` (no seal elements: ROSS seals are linear
    and become `BearingElement`s).

    **Raises:** `ImportError` without ROSS; `TypeError` for a non-ROSS rotor;
    `ValueError` for a structure rotorjax cannot hold and `NotImplementedError`
    for content without a rotorjax equivalent, naming every such element.
    """
    from ._elements.bearing import EXTRAPOLATION
    from ._rotor import Rotor

    rs = _import_ross()
    if not isinstance(rotor, rs.Rotor):
        raise TypeError(f"from_ross(rotor={type(rotor).__name__}) is invalid: pass a ross.Rotor")
    if extrapolation not in EXTRAPOLATION:
        raise ValueError(f"from_ross(extrapolation={extrapolation!r}) is invalid: use one of {EXTRAPOLATION}")
    problems = _Problems(f"from_ross: ROSS {type(rotor).__name__} {rotor.tag!r} has no rotorjax equivalent")
    _check_rotor_class(rs, rotor, problems)
    shafts, n_nodes = _convert_shafts(rs, rotor.shaft_elements, problems)
    disks = _convert_disks(rs, rotor.disk_elements, n_nodes, problems)
    disks += _convert_point_masses(rs, rotor.point_mass_elements, n_nodes, problems)
    speeds = None if bearing_speeds is None else np.asarray(bearing_speeds, dtype=float)
    bearings = [_convert_bearing(rs, b, i, n_nodes, speeds, extrapolation, problems)
                for i, b in enumerate(rotor.bearing_elements)]
    problems.raise_if_any()
    return Rotor(shafts, disks, bearings)


def _check_rotor_class(rs, rotor, problems):
    if isinstance(rotor, rs.CoAxialRotor):
        problems.add(ValueError, "CoAxialRotor", _WHY["coaxial"])
    elif isinstance(rotor, rs.MultiRotor):
        problems.add(NotImplementedError, type(rotor).__name__, _WHY["gears"])
    elif type(rotor) is not rs.Rotor:
        problems.add(NotImplementedError, type(rotor).__name__, _WHY["subclass"])


def _convert_shafts(rs, elements, problems):
    """The converted elements (parallel layers keep their shared n) and the shaft's node count."""
    out, expected, first = [], 0, {}  # first: position -> (index, element) of its first layer
    for i, sh in enumerate(elements):
        name = _name(sh, "shaft_elements", i)
        layer = sh.n in first and sh.n == expected - 1
        if not layer and sh.n != expected:
            problems.add(ValueError, name, f"starts at node {sh.n}, the shaft so far ends at node {expected}: "
                                           + _WHY["gap"])
        elif layer and sh.L != first[sh.n][1].L:
            j, other = first[sh.n]
            problems.add(ValueError, name, f"L={sh.L} at n={sh.n}, where {_name(other, 'shaft_elements', j)} "
                                           f"has L={other.L}: " + _WHY["layer_length"])
        elif type(sh) is not rs.ShaftElement:
            problems.add(NotImplementedError, name, _WHY["shaft_class"])
        elif _shaft_content_ok(sh, name, problems):
            out.append(_shaft(sh))
        if not layer:  # a new position (or the restart after a gap)
            first[sh.n] = (i, sh)
        expected = sh.n + 1
    return out, expected + 1


def _shaft_content_ok(sh, name, problems):
    before = problems.count
    if np.any(np.asarray(sh.axial_force) != 0) or np.any(np.asarray(sh.torque) != 0):
        problems.add(NotImplementedError, name, f"axial_force={sh.axial_force}, torque={sh.torque} "
                                                + _WHY["prestress"])
    if sh.shear_effects and sh.shear_method_calc == "hutchinson":
        problems.add(NotImplementedError, name, _WHY["hutchinson"])
    return problems.count == before


def _shaft(sh):
    from ._elements.shaft import SHEAR_METHODS, ShaftElement

    method = sh.shear_method_calc if sh.shear_method_calc in SHEAR_METHODS else "cowper"  # unused without shear
    ends = dict(idr=sh.idr, odr=sh.odr) if (sh.idl != sh.idr or sh.odl != sh.odr) else {}
    return ShaftElement(sh.L, sh.idl, sh.odl, _material(sh.material), n=sh.n, shear_effects=sh.shear_effects,
                        rotary_inertia=sh.rotary_inertia, gyroscopic=sh.gyroscopic, shear_method_calc=method,
                        tag=sh.tag, alpha=sh.alpha, beta=sh.beta, **ends)


def _material(mat):
    from ._material import Material

    return Material(rho=mat.rho, E=mat.E, G_s=mat.G_s, name=mat.name)


def _on_shaft(el, name, n_nodes, problems):
    if not 0 <= el.n < n_nodes:
        problems.add(ValueError, name, f"node {el.n} (shaft nodes 0..{n_nodes - 1}) " + _WHY["off_shaft"])
        return False
    return True


def _convert_disks(rs, elements, n_nodes, problems):
    from ._elements.disk import DiskElement

    out = []
    for i, d in enumerate(elements):
        name = _name(d, "disk_elements", i)
        if type(d) is not rs.DiskElement:
            problems.add(NotImplementedError, name, _WHY["disk_class"])
        elif _on_shaft(d, name, n_nodes, problems):
            out.append(DiskElement(d.n, d.m, d.Id, d.Ip, tag=d.tag))
    return out


def _convert_point_masses(rs, elements, n_nodes, problems):
    from ._elements.disk import DiskElement

    out = []
    for i, p in enumerate(elements):
        name = _name(p, "point_mass_elements", i)
        if type(p) is not rs.PointMass:
            problems.add(NotImplementedError, name, _WHY["mass_class"])
        elif p.mx != p.my:
            problems.add(NotImplementedError, name, _WHY["anisotropic"])
        elif _on_shaft(p, name, n_nodes, problems):
            out.append(DiskElement(p.n, p.mx, 0.0, 0.0, tag=p.tag))
    return out


def _convert_bearing(rs, b, i, n_nodes, speeds, extrapolation, problems):
    from ._elements.bearing import BearingElement

    name = _name(b, "bearing_elements", i)
    if not _bearing_class_ok(rs, b, name, problems):
        return None
    if getattr(b, "n_link", None) is not None:
        problems.add(ValueError, name, f"n_link={b.n_link} " + _WHY["n_link"])
        return None
    if not _on_shaft(b, name, n_nodes, problems):
        return None
    table = _bearing_speeds(b, speeds)
    values = {c: _sample(b, c, table) for c in _COEFFICIENTS + _MASSES + _AXIAL}
    if not _bearing_values_ok(values, name, problems):
        return None
    policy = getattr(getattr(b, "kxx_interpolated", None), "extrapolation", extrapolation)
    return BearingElement(b.n, **{c: values[c] for c in _COEFFICIENTS}, frequency=table,
                          extrapolation=policy, tag=b.tag)


def _bearing_class_ok(rs, b, name, problems):
    cls = type(b).__name__
    if cls == "MagneticBearingElement":
        problems.add(NotImplementedError, name, _WHY["magnetic"])
    elif cls == "ThrustPad":
        problems.add(NotImplementedError, name, _WHY["thrust"])
    elif cls not in TABLE_BEARINGS or not isinstance(b, rs.BearingElement):
        problems.add(NotImplementedError, name, _WHY["bearing_class"])
    elif any(getattr(type(b), m) is not getattr(rs.BearingElement, m) for m in ("K", "C", "M")):
        problems.add(NotImplementedError, name, _WHY["overrides"])
    else:
        return True
    return False


def _bearing_values_ok(values, name, problems):
    masses = [c for c in _MASSES if np.any(values[c] != 0)]
    if masses:
        problems.add(NotImplementedError, name, f"mass coefficients {masses} " + _WHY["bearing_mass"])
    elif all(np.all(values[c] == 0) for c in _COEFFICIENTS) and any(np.any(values[c] != 0) for c in _AXIAL):
        problems.add(NotImplementedError, name, _WHY["axial_only"])
    elif not all(np.all(np.isfinite(values[c])) for c in _COEFFICIENTS):
        problems.add(ValueError, name, _WHY["not_finite"])
    else:
        return True
    return False


def _bearing_speeds(b, speeds):
    """The speeds at which `b` is tabulated, or None for a constant bearing."""
    if b.frequency is None or np.size(b.frequency) < 2:  # ROSS: a 1-point table is constant
        return None
    return np.asarray(b.frequency, dtype=float) if speeds is None else speeds


def _sample(b, coefficient, table):
    """ROSS's value(s) of one coefficient: a scalar, or its interpolant at `table`."""
    if table is None:
        return np.asarray(getattr(b, coefficient), dtype=float).reshape(-1)[0]
    return np.asarray(getattr(b, f"{coefficient}_interpolated")(table), dtype=float).reshape(table.shape)


# ---- to_ross ---------------------------------------------------------------


class _LinearTable:
    """A ROSS coefficient interpolant with rotorjax's semantics: linear inside
    the table; ``"hold"`` holds the end values outside, ``"raise"`` gives NaN."""

    def __init__(self, frequency, values, extrapolation):
        self.frequency = np.asarray(frequency, dtype=float)
        self.values = np.asarray(values, dtype=float)
        self.extrapolation = extrapolation

    def __call__(self, x):
        x = np.asarray(x, dtype=float)
        y = np.interp(x, self.frequency, self.values)
        if self.extrapolation == "raise":
            y = np.where((x < self.frequency[0]) | (x > self.frequency[-1]), np.nan, y)
        return y


def to_ross(rotor, *, seal_speeds=None):
    """A ROSS 2.3 rotor with the same lateral model as a rotorjax `Rotor`.

    The rules are in the docstring of ``rotorjax._ross``; `from_ross` is the inverse.

    **Arguments:**

    - `rotor`: a `rotorjax.Rotor` of concrete (not traced) values.
    - `seal_speeds`: rotor speeds (rad/s, increasing, at least 2) at which to
      tabulate each seal's linearisation about the centred position as a
      `ross.SealElement`; default None raises for a rotor with seals.

    **Returns:** a `ross.Rotor` (ROSS orders its bearings by node).

    **Raises:** `ImportError` without ROSS; `TypeError` for a non-rotorjax
    rotor; `ValueError` for traced values, duplicate tags (ROSS needs unique
    tags) or bad `seal_speeds`; `NotImplementedError` for internal damping,
    ``"hutchinson"`` shear, seals without `seal_speeds` or nonlinear elements
    (`Rotor.nonlinear_elements`), naming every such element and field.
    """
    import jax

    from ._rotor import Rotor

    rs = _import_ross()
    if not isinstance(rotor, Rotor):
        raise TypeError(f"to_ross(rotor={type(rotor).__name__}) is invalid: pass a rotorjax.Rotor")
    if any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves(rotor)):
        raise ValueError("to_ross: the rotor holds traced values (inside jit/grad/vmap); convert a concrete rotor")
    speeds = None if seal_speeds is None else _check_seal_speeds(seal_speeds)
    problems = _Problems("to_ross: this rotorjax Rotor has no ROSS equivalent")
    _check_tags(rotor, problems)
    shafts = [_export_shaft(rs, sh, i, problems) for i, sh in enumerate(rotor.shaft_elements)]
    disks = [rs.DiskElement(n=d.n, m=float(d.m), Id=float(d.Id), Ip=float(d.Ip), tag=d.tag)
             for d in rotor.disk_elements]
    bearings = [_export_bearing(rs, b) for b in rotor.bearing_elements]
    seals = [_export_seal(rs, s, i, speeds, problems) for i, s in enumerate(rotor.seal_elements)]
    for i, e in enumerate(rotor.nonlinear_elements):
        problems.add(NotImplementedError, _name(e, "nonlinear_elements", i), _WHY["nonlinear"])
    problems.raise_if_any()
    return rs.Rotor(shafts, disks, bearings + seals)


def _check_seal_speeds(seal_speeds):
    speeds = np.asarray(seal_speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2 or np.any(np.diff(speeds) <= 0):
        raise ValueError(f"to_ross(seal_speeds={seal_speeds!r}) is invalid: give at least 2 increasing speeds (rad/s)")
    return speeds


def _check_tags(rotor, problems):
    seen = {}
    for field in ("shaft_elements", "disk_elements", "bearing_elements", "seal_elements"):
        for i, el in enumerate(getattr(rotor, field)):
            if el.tag is not None and el.tag in seen:
                problems.add(ValueError, _name(el, field, i), f"tag {el.tag!r} is also used by {seen[el.tag]}; "
                                                              + _WHY["duplicate_tag"])
            elif el.tag is not None:
                seen[el.tag] = f"{field}[{i}]"


def _export_shaft(rs, sh, i, problems):
    name = _name(sh, "shaft_elements", i)
    for field in ("eta_v", "eta_h"):
        if float(getattr(sh, field)) != 0:
            problems.add(NotImplementedError, name, f"{field}={float(getattr(sh, field))} " + _WHY["internal_damping"])
    if sh.shear_effects and sh.shear_method_calc == "hutchinson":
        problems.add(NotImplementedError, name, _WHY["rj_hutchinson"])
    mat = sh.material
    material = rs.Material(name=mat.name.replace(" ", "_"), rho=float(mat.rho), E=float(mat.E), G_s=float(mat.G_s))
    ends = dict(idr=float(sh.idr), odr=float(sh.odr)) if sh.tapered else {}
    rayleigh = {k: float(getattr(sh, k)) for k in ("alpha", "beta") if getattr(sh, k) is not None}
    return rs.ShaftElement(float(sh.L), float(sh.idl), float(sh.odl), material=material, n=sh.n,
                           shear_effects=sh.shear_effects, rotary_inertia=sh.rotary_inertia,
                           gyroscopic=sh.gyroscopic, shear_method_calc=sh.shear_method_calc, tag=sh.tag,
                           **rayleigh, **ends)


def _export_bearing(rs, b):
    c = np.asarray(b.coefficients, dtype=float)
    if b.frequency is None:
        return rs.BearingElement(b.n, **{k: float(c[j, 0]) for j, k in enumerate(_COEFFICIENTS)}, tag=b.tag)
    freq = np.asarray(b.frequency, dtype=float)
    values = {k: c[j] for j, k in enumerate(_COEFFICIENTS)}
    element = rs.BearingElement(b.n, **values, frequency=freq, tag=b.tag)
    return _with_linear_tables(element, freq, values, b.extrapolation)


def _with_linear_tables(element, frequency, values, extrapolation):
    """Replace ROSS's smoothing-spline interpolants of `element` by linear ones."""
    for k, v in values.items():
        setattr(element, f"{k}_interpolated", _LinearTable(frequency, v, extrapolation))
    return element


def _export_seal(rs, seal, i, speeds, problems):
    if speeds is None:
        problems.add(NotImplementedError, _name(seal, "seal_elements", i), _WHY["seal"])
        return None
    K, C, M = (np.stack(m) for m in zip(*[[np.asarray(x) for x in seal.matrices(w)] for w in speeds]))
    values = {}
    for prefix, mats in (("k", K), ("c", C), ("m", M)):
        for (a, b), s in zip(((0, 0), (0, 1), (1, 0), (1, 1)), ("xx", "xy", "yx", "yy")):
            values[prefix + s] = mats[:, a, b]
    element = rs.SealElement(seal.n, **values, frequency=speeds, tag=seal.tag)
    return _with_linear_tables(element, speeds, values, "raise")
