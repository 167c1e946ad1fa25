"""Sensitivity of a scalar result to every physical parameter of a rotor.

`sensitivities` takes the exact gradient of ``quantity(rotor)`` (one reverse
pass, `jax.grad`) and lays it out as a ranked table with readable names:

- ``shaft[3].odl``, ``shaft[3].L``, ``shaft[3].eta_v`` (``idr``/``odr`` for a
  tapered element) — one entry per element;
- ``material[steel].E`` — a material's ``rho``, ``E`` and ``G_s`` once per
  material, summed over every element made of it (a change of the material
  changes every such element); materials are told apart by name and values,
  and named by their model-file id (``steel``, or ``steel#2`` for a second,
  different material that is also called "steel");
- ``disk[0].m``, ``disk[0].Id``, ``disk[0].Ip``;
- ``bearing[1].kxx``, or ``bearing[1].kxx@120`` for the value tabulated at
  120 rad/s when the coefficient varies over the table (a coefficient that is
  the same at every tabulated speed is one number in the model file, and one
  parameter here: the whole row moves together);
- ``seal[0].L``, ``seal[0].c``, ``seal[0].K0``, ... — the seal's keys.

Names are the model-file keys (`rotorjax.load`), so a row names the value to
edit: ``seal[0].L`` is a Black–Childs seal's length and ``seal[0].c`` its
clearance (``clearance`` for a `MuszynskaSeal`). The tabulated speeds of a bearing (``frequency``)
are coordinates, not parameters, and are left out.

Normalised sensitivities are ``d ln y / d ln p = (p / y) dy/dp``: the percent
change of the result per percent change of the parameter. A parameter whose
value is zero (a cross-coupled coefficient ``kxy = 0``, no internal damping)
has a normalised sensitivity of 0 by definition, however large its raw
derivative; the ranking therefore orders by the normalised value and then puts
the zero-valued parameters after, ordered by the raw one.
"""

import re

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .._elements.bearing import COEFFICIENT_NAMES
from .._model.material import material_ids, material_key

_ELEMENT_KINDS = {"shaft_elements": "shaft", "disk_elements": "disk",
                  "bearing_elements": "bearing", "seal_elements": "seal",
                  "nonlinear_elements": "nonlinear"}


class SensitivityResults(eqx.Module):
    """The gradient of a scalar result with respect to every physical parameter.

    **Fields** (one entry per parameter, in ranked order):

    - `label`: what the result is (free text).
    - `value`: the result ``y``.
    - `names`: the parameters' readable names (e.g. ``shaft[3].odl``).
    - `parameter`: their values ``p`` (SI units).
    - `raw`: ``dy/dp``.
    - `normalised`: ``d ln y / d ln p = (p / y) dy/dp``.
    """

    label: str = eqx.field(static=True)
    value: float = eqx.field(static=True)
    names: tuple = eqx.field(static=True)
    parameter: np.ndarray
    raw: np.ndarray
    normalised: np.ndarray

    def __getitem__(self, name):
        """``(raw, normalised)`` of one parameter by name."""
        i = self.names.index(name)
        return float(self.raw[i]), float(self.normalised[i])

    def table(self, n=None) -> str:
        """The ranked table as text (the first `n` rows; all by default)."""
        rows = [f"Sensitivities of {self.label} = {self.value:.6g}",
                f"{'rank':>4}  {'parameter':<28} {'value':>12} {'dy/dp':>13} {'dlny/dlnp':>11}"]
        for i in range(len(self.names) if n is None else min(n, len(self.names))):
            rows.append(f"{i + 1:4d}  {self.names[i]:<28} {self.parameter[i]:12.5g} {self.raw[i]:13.5g} "
                        f"{self.normalised[i]:11.4g}")
        return "\n".join(rows)

    def to_dict(self) -> dict:
        """Plain Python values, for JSON."""
        return dict(label=self.label, value=self.value, parameters=[
            dict(name=nm, value=float(p), raw=float(r), normalised=float(s))
            for nm, p, r, s in zip(self.names, self.parameter, self.raw, self.normalised)])


def sensitivities(quantity, rotor, label="y") -> SensitivityResults:
    """The exact gradient of ``quantity(rotor)`` with respect to every physical parameter.

    `quantity` is any differentiable scalar function of the rotor built from
    rotorjax analyses, for example::

        rj.sensitivities(lambda r: rj.critical_speeds(r, 1).speed[0], rotor, "wc1")
        rj.sensitivities(lambda r: rj.modal(r, 3000.0, 6).log_dec[0], rotor, "log dec")
        rj.sensitivities(lambda r: rj.onset_speed(r, unb, (3000.0, 9000.0)).speed, rotor, "w_s")

    The gradient is one reverse pass (`jax.grad`), exact to round-off, for
    all parameters at once; names and grouping as in the module docstring.

    **Arguments:**

    - `quantity`: ``rotor -> scalar``.
    - `rotor`: a `Rotor`.
    - `label`: what `quantity` is, for the table and the figure.

    **Returns:** `SensitivityResults`, ranked (see the module docstring).

    **Raises:** `ValueError` when `quantity` does not return a real scalar, and
    `FloatingPointError` when the value or a derivative is not finite (the
    analysis failed, or the result is not differentiable at this rotor).
    """
    value, grads = eqx.filter_value_and_grad(lambda r: _scalar(quantity(r)))(rotor)
    value = float(value)
    if not np.isfinite(value):
        raise FloatingPointError(f"sensitivities: {label} = {value} at this rotor; the analysis failed, "
                                 "so it has no derivative (call it with throw=True, or read its result and message())")
    names, params, raw = _collect(rotor, grads)
    bad = [nm for nm, r in zip(names, raw) if not np.isfinite(r)]
    if bad:
        raise FloatingPointError(f"sensitivities: d({label})/dp is not finite for {', '.join(bad[:5])}: "
                                 "the result is not differentiable at this rotor (e.g. a repeated root)")
    normalised = np.where(params != 0, params * raw / value if value != 0 else 0.0, 0.0)
    order = _rank(params, raw, normalised)
    return SensitivityResults(label, value, tuple(names[i] for i in order), params[order], raw[order],
                              normalised[order])


def _scalar(y):
    y = jnp.asarray(y)
    if y.shape != () or not jnp.issubdtype(y.dtype, jnp.floating):
        raise ValueError(f"sensitivities: quantity returned shape {y.shape} dtype {y.dtype}; it must return "
                         "one real scalar (index the result, e.g. .speed[0])")
    return y


def _rank(params, raw, normalised):
    nonzero = np.flatnonzero(params != 0)
    zero = np.flatnonzero(params == 0)
    return np.concatenate([nonzero[np.argsort(-np.abs(normalised[nonzero]), kind="stable")],
                           zero[np.argsort(-np.abs(raw[zero]), kind="stable")]]).astype(int)


def _collect(rotor, grads):
    """(names, values, derivatives), each material once (by its model-file id)."""
    ids = material_ids(rotor)
    entries = {}  # name -> [value, derivative]
    derivs = {jax.tree_util.keystr(p): d for p, d in jax.tree_util.tree_flatten_with_path(grads)[0]}
    for path, v in jax.tree_util.tree_flatten_with_path(rotor)[0]:
        v = np.asarray(v, dtype=float)
        d = derivs.get(jax.tree_util.keystr(path))
        d = np.zeros_like(v) if d is None else np.asarray(d, dtype=float)
        for name, vi, di in _name(rotor, path, v, d, ids):
            if name in entries and name.startswith("material["):
                entries[name][1] += di  # the same material in several elements
            elif name is not None:
                entries[name] = [vi, di]
    names = list(entries)
    return names, np.array([entries[n][0] for n in names]), np.array([entries[n][1] for n in names])


def _name(rotor, path, v, d, ids):

    """Readable names for one leaf (a bearing table gives several)."""
    keys = [getattr(k, "name", getattr(k, "idx", None)) for k in path]
    kind, i, field = _ELEMENT_KINDS[keys[0]], keys[1], keys[2]
    element = getattr(rotor, keys[0])[i]
    if field == "material":
        mid = ids[material_key(element.material)]
        return [(f"material[{mid}].{keys[3]}", float(v), float(d))]
    if kind == "bearing":
        if field == "frequency":
            return []
        out = []
        for r, coef in enumerate(COEFFICIENT_NAMES):
            if np.all(v[r] == v[r, 0]):  # one number in the file: the whole row moves together
                out.append((f"bearing[{i}].{coef}", float(v[r, 0]), float(np.sum(d[r]))))
                continue
            for j in range(v.shape[1]):
                out.append((f"bearing[{i}].{coef}@{float(element.frequency[j]):.6g}", float(v[r, j]), float(d[r, j])))
        return out
    if kind == "nonlinear" and field == "params":  # a NodalForce's own pytree: its keys
        prefix = f"nonlinear[{i}].params{jax.tree_util.keystr(tuple(path[3:]))}"
        if v.shape != ():
            return [(f"{prefix}[{j}]", float(x), float(y)) for j, (x, y) in enumerate(zip(v.ravel(), d.ravel()))]
        return [(prefix, float(v), float(d))]
    if kind == "nonlinear" and field == "scale":
        return []  # a tolerance scale, not physics
    if kind == "seal" and field == "clearance" and type(element).__name__ == "BlackChildsSeal":
        field = "c"  # the constructor's (and the file's) name
    if v.shape != ():
        return [(f"{kind}[{i}].{field}[{j}]", float(x), float(y)) for j, (x, y) in enumerate(zip(v.ravel(), d.ravel()))]
    return [(f"{kind}[{i}].{field}", float(v), float(d))]


def parse_name(name):
    """``"shaft[3].odl"`` -> ``("shaft", 3, "odl")`` (for tests and tools)."""
    m = re.fullmatch(r"(\w+)\[([^\]]+)\]\.(\w+)(@.*)?", name)
    if m is None:
        raise ValueError(f"parameter name {name!r} is invalid: expected kind[index].field")
    return m.group(1), m.group(2), m.group(3)
