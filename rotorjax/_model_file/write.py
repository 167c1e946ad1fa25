"""Writing a model file (`save`): the tables of a concrete rotor, written atomically."""

import json
from pathlib import Path

import numpy as np

from .._infra.checks import has_tracer
from .._infra.files import write_atomic
from .._elements.bearing import COEFFICIENT_NAMES as _COEFFICIENTS
from .._elements.journal_bearing import JournalBearing
from .._elements.nonlinear import CubicSpring, NodalForce
from .._elements.nonlinear_laws import RubContact, SqueezeFilmDamper
from .._elements.seal import BlackChildsSeal, MuszynskaSeal
from .._model.material import material_ids, material_key
from .._model.rotor import Rotor

from .schema import FORMAT, SCHEMA_VERSION, _suffix


def _value(where, field, x):
    """A leaf as a float (0-d) or a list of floats, for the file."""
    a = np.asarray(x, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        shown = a.item() if a.ndim == 0 else a.tolist()
        raise ValueError(f"rotorjax.save: {where}.{field}={shown!r} is not finite; fix: model files hold finite "
                         "numbers only")
    return float(a) if a.ndim == 0 else [float(v) for v in a.ravel()]


def _tagged(table, element, where):
    if element.tag is not None:
        if not isinstance(element.tag, str):
            raise ValueError(f"rotorjax.save: {where}.tag={element.tag!r} is not a string; fix: use a string tag")
        table["tag"] = element.tag
    return table


def _material_tables(rotor):
    """``([[materials]] tables, {material key: id})``, each distinct material once."""
    for i, e in enumerate(rotor.shaft_elements):
        if not isinstance(e.material.name, str):
            raise ValueError(f"rotorjax.save: shaft[{i}].material.name={e.material.name!r} is not a string; "
                             "fix: name the material with a string")
    ids, tables, seen = material_ids(rotor), [], set()
    for i, e in enumerate(rotor.shaft_elements):
        m, key = e.material, material_key(e.material)
        if key in seen:
            continue
        seen.add(key)
        mid = ids[key]
        where = f"shaft[{i}].material"
        table = dict(name=m.name, id=mid) if mid != m.name else dict(name=m.name)
        table.update(rho=_value(where, "rho", m.rho), E=_value(where, "E", m.E), G_s=_value(where, "G_s", m.G_s))
        tables.append(table)
    return tables, ids


def _shaft_table(e, i, ids, layered):
    where = f"shaft[{i}]"
    t = dict(n=e.n) if layered else {}
    t.update({k: _value(where, k, getattr(e, k)) for k in ("L", "idl", "odl")})
    t["material"] = ids[material_key(e.material)]
    if getattr(e, "tapered", False):
        t.update(idr=_value(where, "idr", e.idr), odr=_value(where, "odr", e.odr))
    t.update(eta_v=_value(where, "eta_v", e.eta_v), eta_h=_value(where, "eta_h", e.eta_h))
    for k in ("alpha", "beta"):  # None (a zero) is left out
        if getattr(e, k, None) is not None:
            t[k] = _value(where, k, getattr(e, k))
    t.update(shear_effects=e.shear_effects, rotary_inertia=e.rotary_inertia, gyroscopic=e.gyroscopic,
             shear_method_calc=e.shear_method_calc)
    return _tagged(t, e, where)


def _disk_table(d, i):
    where = f"disk[{i}]"
    t = dict(n=d.n, **{k: _value(where, k, getattr(d, k)) for k in ("m", "Id", "Ip")})
    if getattr(d, "alpha", None) is not None:  # None (a zero) is left out
        t["alpha"] = _value(where, "alpha", d.alpha)
    return _tagged(t, d, where)


def _coefficient(where, name, row, tabulated):
    """One bearing row: a number when constant (all values the same bits), else a list."""
    row = np.asarray(row, dtype=np.float64)
    same = np.all(row.view(np.int64) == row.view(np.int64)[0])
    return _value(where, name, row[0]) if same or not tabulated else _value(where, name, row)


def _bearing_table(b, i):
    where = f"bearing[{i}]"
    tabulated = b.frequency is not None
    t = dict(n=b.n)
    t.update({k: _coefficient(where, k, row, tabulated) for k, row in zip(_COEFFICIENTS, b.coefficients)})
    if tabulated:
        t["frequency"] = _value(where, "frequency", np.atleast_1d(b.frequency))
    if tabulated or b.extrapolation != "raise":
        t["extrapolation"] = b.extrapolation
    return _tagged(t, b, where)


def _seal_table(s, i):
    where = f"seal[{i}]"
    if type(s) is BlackChildsSeal:
        names = dict(L="L", R="R", c="clearance", dP="dP", rho="rho", nu="nu", z="z", n0="n0", m0="m0",
                     tau0="tau0", b="b", n_exp="n_exp")
        names.update({k: k for k in ("Re_a", "V") if getattr(s, k) is not None})  # a prescribed flow
        kind = "black_childs"
    elif type(s) is MuszynskaSeal:
        names = {k: k for k in ("K0", "D0", "mf", "tau0", "b", "n_exp", "clearance")}
        kind = "muszynska"
    else:
        raise ValueError(f"rotorjax.save: {where}={type(s).__name__} cannot be saved; fix: model files hold "
                         "MuszynskaSeal and BlackChildsSeal only")
    t = dict(kind=kind, n=s.n, **{k: _value(where, k, getattr(s, a)) for k, a in names.items()})
    return _tagged(t, s, where)


def _nonlinear_table(e, i):
    where = f"nonlinear_elements[{i}]"
    if type(e) is CubicSpring:
        kind, names = "cubic_spring", ("k3", "k1")
    elif type(e) is RubContact:
        kind, names = "rub", ("clearance", "k_contact", "mu", "radius", "smoothing") + (
            () if e.slip_velocity is None else ("slip_velocity",))
    elif type(e) is SqueezeFilmDamper:
        kind, names = "squeeze_film_damper", ("R", "L", "c", "mu")
    elif type(e) is JournalBearing:  # the load as its (2,) vector (a scalar W was (0, -W))
        kind, names = "journal_bearing", ("D", "L", "c", "mu") + (() if e.load is None else ("load",))
    elif isinstance(e, NodalForce):
        raise ValueError(f"rotorjax.save: {where}=NodalForce (n={e.n}) cannot be saved: its force law is a "
                         "Python function, which a model file cannot hold; fix: save the rotor without it "
                         "and add the NodalForce to the loaded rotor's nonlinear_elements in code")
    else:
        raise ValueError(f"rotorjax.save: {where}={type(e).__name__} cannot be saved; fix: model files hold "
                         "CubicSpring, RubContact, SqueezeFilmDamper and JournalBearing only (add others in code)")
    t = dict(kind=kind, n=e.n, **{k: _value(where, k, getattr(e, k)) for k in names})
    if kind == "squeeze_film_damper":
        t["cavitation"] = e.cavitation
    if kind == "journal_bearing" and not e.apply_load:
        t["apply_load"] = False
    if kind == "journal_bearing" and e.film is not None:  # the finite film: every setting it uses
        f = e.film
        t.update(film="finite", n_theta=f.n_theta, n_z=f.n_z, cavitation=f.cavitation, max_iter=f.max_iter)
        if f.groove_angle is not None:
            t["groove_angle"] = _value(where, "groove_angle", f.groove_angle)
    return _tagged(t, e, where)


def _tables(rotor):
    """The rotor as the file's top-level table (plain dicts, lists, floats, ints, bools, strings)."""
    if not isinstance(rotor, Rotor):
        raise ValueError(f"save: rotor={type(rotor).__name__} is invalid; fix: pass a rotorjax.Rotor")
    if has_tracer(rotor):
        raise ValueError("rotorjax.save: the rotor holds traced values (it is inside jax.jit, grad or vmap); "
                         "fix: save a concrete rotor, outside the transformation")
    materials, ids = _material_tables(rotor)
    layered = any(e.n != i for i, e in enumerate(rotor.shaft_elements))  # parallel layers: write n
    data = dict(format=FORMAT, schema_version=SCHEMA_VERSION, materials=materials,
                shaft=[_shaft_table(e, i, ids, layered) for i, e in enumerate(rotor.shaft_elements)])
    for name, elements, table in (("disk", rotor.disk_elements, _disk_table),
                                  ("bearing", rotor.bearing_elements, _bearing_table),
                                  ("seal", rotor.seal_elements, _seal_table),
                                  ("nonlinear", rotor.nonlinear_elements, _nonlinear_table)):
        if elements:
            data[name] = [table(e, i) for i, e in enumerate(elements)]
    return data


def save(rotor, path) -> None:
    """Write `rotor` to a model file; the suffix picks the format.

    **Arguments:**

    - `rotor`: a concrete `Rotor` (not one holding traced values).
    - `path`: the file to write, ``.toml`` or ``.json`` (str or `os.PathLike`);
      it is replaced atomically if it exists.

    **Raises:** `ValueError` for an unknown suffix, a rotor holding traced values
    (inside `jax.jit`, `jax.grad` or `jax.vmap`), a non-finite value, or an
    element the format does not hold (a `NodalForce`: its law is a Python
    function); `OSError` if the file cannot be written.
    """
    path = Path(path)
    suffix = _suffix(path)
    data = _tables(rotor)
    if suffix == ".json":
        text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    else:
        import tomli_w

        text = tomli_w.dumps(data)
    write_atomic(path, lambda f: f.write(text))
