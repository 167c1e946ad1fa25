"""`to_ross`: a rotorjax `Rotor` as a ROSS rotor (see `rotorjax._ross`)."""

import numpy as np

from .._elements.bearing import COEFFICIENT_NAMES as _COEFFICIENTS
from .._infra.checks import has_tracer

from .common import _WHY, _Problems, _import_ross, _name, _speed_axis_name


# ---- to_ross ---------------------------------------------------------------


class _LinearTable:
    """A ROSS coefficient interpolant with rotorjax's semantics: linear inside
    the table; ``"hold"`` holds the end values outside, ``"raise"`` gives NaN."""

    def __init__(self, frequency, values, extrapolation):
        self.frequency = np.asarray(frequency, dtype=float)
        self.values = np.asarray(values, dtype=float)
        self.extrapolation = extrapolation

    def __call__(self, frequency=None, speed=None):
        # ROSS 2.3 calls it with the rotor speed; ROSS 3 as (frequency, speed), the whirl frequency and the
        # rotor speed (speed=None: synchronous, frequency is the speed). The table is in the rotor speed.
        x = np.asarray(frequency if speed is None else speed, dtype=float)
        y = np.interp(x, self.frequency, self.values)
        if self.extrapolation == "raise":
            y = np.where((x < self.frequency[0]) | (x > self.frequency[-1]), np.nan, y)
        return y


def to_ross(rotor, *, seal_speeds=None):
    """A ROSS rotor (of the installed ROSS, 2.3 or 3.x) with the same lateral model as a rotorjax `Rotor`.

    The rules are in the docstring of ``rotorjax._ross``; `from_ross` is the inverse.

    **Arguments:**

    - `rotor`: a `rotorjax.Rotor` of concrete (not traced) values.
    - `seal_speeds`: rotor speeds (rad/s, increasing, at least 2) at which to
      tabulate each seal's linearisation about the centred position as a
      `ross.SealElement`; default None raises for a rotor with seals.

    **Returns:** a `ross.Rotor` (ROSS orders its bearings by node; on ROSS 3
    with ``alpha``, ``beta`` when the disks carry damping).

    **Raises:** `ImportError` without ROSS; `TypeError` for a non-rotorjax
    rotor; `ValueError` for traced values, duplicate tags (ROSS needs unique
    tags) or bad `seal_speeds`; `NotImplementedError` for internal damping,
    ``"hutchinson"`` shear, disk damping that is not one rotor-wide Rayleigh
    damping on ROSS 3, seals without `seal_speeds` or nonlinear elements
    (`Rotor.nonlinear_elements`), naming every such element and field.
    """

    from .._model.rotor import Rotor

    rs = _import_ross()
    if not isinstance(rotor, Rotor):
        raise TypeError(f"to_ross(rotor={type(rotor).__name__}) is invalid: pass a rotorjax.Rotor")
    if has_tracer(rotor):
        raise ValueError("to_ross: the rotor holds traced values (inside jit/grad/vmap); convert a concrete rotor")
    speeds = None if seal_speeds is None else _check_seal_speeds(seal_speeds)
    problems = _Problems(f"to_ross: this rotorjax Rotor has no ROSS {rs.__version__} equivalent")
    _check_tags(rotor, problems)
    rayleigh = _export_rayleigh(rs, rotor, problems)
    shafts = [_export_shaft(rs, sh, i, rayleigh, problems) for i, sh in enumerate(rotor.shaft_elements)]
    disks = [rs.DiskElement(n=d.n, m=float(d.m), Id=float(d.Id), Ip=float(d.Ip), tag=d.tag)
             for d in rotor.disk_elements]
    bearings = [_export_bearing(rs, b) for b in rotor.bearing_elements]
    seals = [_export_seal(rs, s, i, speeds, problems) for i, s in enumerate(rotor.seal_elements)]
    for i, e in enumerate(rotor.nonlinear_elements):
        problems.add(NotImplementedError, _name(e, "nonlinear_elements", i), _WHY["nonlinear"])
    problems.raise_if_any()
    rotor_level = {} if rayleigh is None else dict(alpha=rayleigh[0], beta=rayleigh[1])
    return rs.Rotor(shafts, disks, bearings + seals, **rotor_level)


def _export_rayleigh(rs, rotor, problems):
    """The rotor-level ``(alpha, beta)`` for ROSS 3 when a disk carries damping
    (ROSS disks have none), or None: the shafts then keep their own."""
    damped = [(i, d) for i, d in enumerate(rotor.disk_elements) if d.alpha is not None]
    if not damped:
        return None
    value = lambda x: 0.0 if x is None else float(x)
    alpha = value(damped[0][1].alpha)
    beta = value(rotor.shaft_elements[0].beta)
    uniform = ("speed" == _speed_axis_name(rs)
               and all(value(d.alpha) == alpha for d in rotor.disk_elements)
               and all((value(sh.alpha), value(sh.beta)) == (alpha, beta) for sh in rotor.shaft_elements))
    if not uniform:
        for i, d in damped:
            problems.add(NotImplementedError, _name(d, "disk_elements", i), f"alpha={float(d.alpha)} "
                                                                            + _WHY["disk_damping"])
        return None
    return alpha, beta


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


def _export_shaft(rs, sh, i, rayleigh, problems):
    name = _name(sh, "shaft_elements", i)
    for field in ("eta_v", "eta_h"):
        if float(getattr(sh, field)) != 0:
            problems.add(NotImplementedError, name, f"{field}={float(getattr(sh, field))} " + _WHY["internal_damping"])
    if sh.shear_effects and sh.shear_method_calc == "hutchinson":
        problems.add(NotImplementedError, name, _WHY["rj_hutchinson"])
    mat = sh.material
    material = rs.Material(name=mat.name.replace(" ", "_"), rho=float(mat.rho), E=float(mat.E), G_s=float(mat.G_s))
    ends = dict(idr=float(sh.idr), odr=float(sh.odr)) if sh.tapered else {}
    # rotor-level damping (rayleigh) replaces the elements' own, the same values (_export_rayleigh)
    own = {} if rayleigh is not None else {k: float(getattr(sh, k)) for k in ("alpha", "beta")
                                           if getattr(sh, k) is not None}
    return rs.ShaftElement(float(sh.L), float(sh.idl), float(sh.odl), material=material, n=sh.n,
                           shear_effects=sh.shear_effects, rotary_inertia=sh.rotary_inertia,
                           gyroscopic=sh.gyroscopic, shear_method_calc=sh.shear_method_calc, tag=sh.tag,
                           **own, **ends)


def _export_bearing(rs, b):
    c = np.asarray(b.coefficients, dtype=float)
    if b.frequency is None:
        return rs.BearingElement(b.n, **{k: float(c[j, 0]) for j, k in enumerate(_COEFFICIENTS)}, tag=b.tag)
    freq = np.asarray(b.frequency, dtype=float)
    values = {k: c[j] for j, k in enumerate(_COEFFICIENTS)}
    element = rs.BearingElement(b.n, **values, **_table_arguments(rs, freq), tag=b.tag)
    return _with_linear_tables(element, freq, values, b.extrapolation)


def _table_arguments(rs, speeds):
    """A ROSS speed table: ROSS 3's ``speed=`` with its linear interpolation (so
    that a saved and reloaded ROSS 3 model still interpolates linearly inside the
    table), ROSS 2.3's ``frequency=``."""
    if _speed_axis_name(rs) == "speed":
        return dict(speed=speeds, interpolation="linear")
    return dict(frequency=speeds)


def _with_linear_tables(element, frequency, values, extrapolation):
    """Replace ROSS's interpolants of `element` (2.3: smoothing splines, 3.x:
    PCHIP or linear with linear extrapolation) by rotorjax's linear table with its policy."""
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
    element = rs.SealElement(seal.n, **values, **_table_arguments(rs, speeds), tag=seal.tag)
    return _with_linear_tables(element, speeds, values, "raise")
