"""Input checks: model constructors and the public analyses' arguments.

Models can be built inside ``jax.jit``/``jax.grad`` from traced parameters; a
traced value cannot be tested in Python, so checks run only on concrete values
(the usual case of a user building a model) and are skipped for tracers.

Every check raises a `ValueError` whose message starts with the field
(``ShaftElement.L=nan is invalid: ...``) and says what to pass instead; a
wrong *type* (a string for a length, a `BearingElement` given as a seal)
raises `InputTypeError`, which is both a `TypeError` and a `ValueError` (as
NumPy's ``AxisError`` is both a `ValueError` and an `IndexError`), so
``except ValueError`` catches every bad input.

The ``check_*`` functions are the analyses' argument checks, called first in
each public entry point (before anything compiles).
"""

import dataclasses
import numbers

import jax
import numpy as np


class InputTypeError(TypeError, ValueError):
    """An argument of the wrong type (also a `ValueError`: every bad input is one)."""


def concrete(x):
    """``x`` as a NumPy array, or ``None`` when it is (or contains) a tracer."""
    # The usual leaves first, without a tree walk: an analysis' boundary checks every element.
    if isinstance(x, jax.core.Tracer):
        return None
    if isinstance(x, (jax.Array, np.ndarray, np.generic, float, int)):
        return np.asarray(x)
    if has_tracer(x):
        return None
    return np.asarray(x)


def has_tracer(tree) -> bool:
    """Whether any leaf of `tree` is a tracer (it is inside a user's `jax.jit`, `vmap`, `grad`)."""
    return any(isinstance(leaf, jax.core.Tracer) for leaf in jax.tree_util.tree_leaves(tree))


def replaced(module, **changes):
    """`module` (an `equinox.Module`) with the fields `changes` replaced, built as unflattening
    a pytree builds it: no constructor, no check, no operation on its arrays.

    `equinox.tree_at` does the same by flattening the whole tree twice, which on a rotor of
    ~100 elements costs more than a warm analysis (6-10 ms on `compressor_example`);
    `dataclasses.replace` would run the constructor.
    """
    new = object.__new__(type(module))
    for f in dataclasses.fields(module):
        object.__setattr__(new, f.name, changes.pop(f.name) if f.name in changes else getattr(module, f.name))
    if changes:
        raise AttributeError(f"{type(module).__name__} has no field(s) {sorted(changes)}")
    return new


def _shown(v):
    return v.item() if v.ndim == 0 else v.tolist()


def _as_real(value, field: str):
    """``value`` as a real NumPy array, or ``None`` if traced; `InputTypeError` otherwise."""
    if isinstance(value, str | bytes):
        raise InputTypeError(f"{field}={value!r} is invalid: pass a real number, not a string")
    try:
        v = concrete(value)
    except (TypeError, ValueError) as err:  # ragged lists, objects NumPy cannot hold
        raise InputTypeError(f"{field}={value!r} is invalid: pass a real number or array ({err})") from None
    if v is not None and (v.dtype == bool or v.dtype.kind not in "iuf"):
        raise InputTypeError(f"{field}={value!r} is invalid: pass a real number (got dtype {v.dtype})")
    return v


def require(ok_fn, value, field: str, fix: str, *, shape=(), finite=True):
    """Raise ``ValueError`` naming ``field`` and ``value`` unless it is a valid value.

    Valid: a real number (not a bool, string or complex; else `InputTypeError`)
    of `shape` (``()`` a scalar, the default; ``None`` any shape), finite unless
    ``finite=False``, with ``ok_fn(value)`` true everywhere (``ok_fn`` receives
    a NumPy array; ``None`` checks only type, shape and finiteness). Skipped
    for traced values.
    """
    v = _as_real(value, field)
    if v is None:
        return
    if shape is not None and v.shape != tuple(shape):
        want = "a scalar" if shape == () else f"shape {tuple(shape)}"
        raise ValueError(f"{field} has shape {v.shape} but must be {want}: {fix}")
    if finite and not np.all(np.isfinite(v)):
        raise ValueError(f"{field}={_shown(v)!r} is invalid: it must be finite; {fix}")
    if ok_fn is not None and not np.all(ok_fn(v)):
        raise ValueError(f"{field}={_shown(v)!r} is invalid: {fix}")


def node_index(value, field: str) -> int:
    """``value`` as an int node index (an integer, or an integral float, ``>= 0``).

    **Raises:** `ValueError` naming `field` for a negative, fractional or
    non-finite value, `InputTypeError` for a bool, string or other non-number.
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real | np.ndarray | jax.Array):
        raise InputTypeError(f"{field}={value!r} is invalid: a node index is an integer >= 0")
    v = np.asarray(value)
    if v.shape != () or v.dtype.kind not in "iuf" or not np.isfinite(v) or v != np.floor(v) or v < 0:
        raise ValueError(f"{field}={value!r} is invalid: a node index is an integer >= 0")
    return int(v)


def check_type(value, kind, field: str, fix: str):
    """`InputTypeError` naming `field`, the type received and `fix` unless ``isinstance(value, kind)``."""
    if not isinstance(value, kind):
        raise InputTypeError(f"{field}={type(value).__name__} is invalid: {fix}")


def sequence(items, field: str) -> tuple:
    """`items` (a list, tuple or other iterable, not a single object) as a tuple."""
    if isinstance(items, str | bytes | dict) or not hasattr(items, "__iter__") or isinstance(items, jax.Array):
        raise InputTypeError(f"{field}={type(items).__name__} is invalid: pass a list or tuple of "
                             "elements (wrap a single element: [element])")
    return tuple(items)


# --- the public analyses' arguments ---------------------------------------------------------

def check_speed(speed, where: str, *, positive=False, name="speed"):
    """A finite scalar spin (rad/s); ``positive``: also ``> 0`` (a period ``2 pi / speed``)."""
    fix = "the spin must be > 0 rad/s" if positive else "the spin is a finite number, rad/s"
    require((lambda v: v > 0) if positive else None, speed, f"{where}: {name}", fix)


def check_speeds(speeds, where: str, name="speeds"):
    """A non-empty 1-D array (or a scalar) of finite speeds, rad/s."""
    v = _as_real(speeds, f"{where}: {name}")
    if v is None:
        return
    if v.ndim > 1 or v.size == 0:
        raise ValueError(f"{where}: {name} has shape {v.shape}: pass a non-empty 1-D array of speeds (rad/s)")
    require(None, speeds, f"{where}: {name}", "speeds are finite numbers, rad/s", shape=None)


def check_count(value, where: str, name: str, minimum=1, maximum=None, why=""):
    """An int (static) in ``[minimum, maximum]``; `why` says where the maximum comes from."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{where}: {name}={value!r} is invalid: pass an integer >= {minimum}")
    if value < minimum or (maximum is not None and value > maximum):
        upper = "" if maximum is None else f" and <= {maximum}{why}"
        raise ValueError(f"{where}: {name}={value!r} is invalid: pass an integer >= {minimum}{upper}")


def check_num_modes(num_modes, rotor, where: str, name="num_modes", *, maximum=None, why=None):
    """An int ``1 <= num_modes <= maximum``; default ``maximum = 2 ndof``, the eigenvalues of
    the first-order system (modes past the rotor's oscillatory ones are padding, ``valid``
    False). `why` explains another `maximum` in the message."""
    if maximum is None:
        maximum = 2 * rotor.ndof
        why = f" (2 ndof, the eigenvalues of this {rotor.n_nodes}-node rotor)"
    check_count(num_modes, where, name, 1, maximum, why or "")


def check_speed_range(speed_range, where: str, *, positive=True, name="speed_range"):
    """``(lo, hi)`` finite with ``lo < hi`` (and ``lo > 0`` when ``positive``), rad/s."""
    return check_range(speed_range, f"{where}: {name}", positive=positive)


def check_range(bounds, field: str, *, unit="rad/s", positive=True):
    """``(lo, hi)`` finite with ``lo < hi`` (and ``lo > 0`` when ``positive``), in `unit`.

    The one range check of rotorjax (speed ranges, design bounds); `field` names the
    argument in the message. Traced ends are checked for type only. **Returns:** ``(lo, hi)``.
    """
    try:
        lo, hi = bounds
    except (TypeError, ValueError):
        raise InputTypeError(f"{field}={bounds!r} is invalid: pass (lo, hi), {unit}") from None
    need = f"need 0 < lo < hi ({unit})" if positive else f"need lo < hi ({unit})"
    for v in (lo, hi):
        require(None, v, field, need)
    clo, chi = concrete(lo), concrete(hi)
    if clo is not None and chi is not None and not (clo < chi and (clo > 0 or not positive)):
        raise ValueError(f"{field}=({float(clo)}, {float(chi)}) is invalid: {need}")
    return lo, hi


def check_time_steps(t_end, dt, where="time_response"):
    """Concrete, finite, positive scalars `t_end` and `dt` (s)."""
    for name, v in (("t_end", t_end), ("dt", dt)):
        if concrete(v) is None:
            raise ValueError(f"{where}: {name} must be a concrete scalar (it fixes the number of steps); "
                             "vmap/jit over speeds or initial states instead")
        require(lambda x: x > 0, v, f"{where}: {name}", "it must be finite and > 0 (s)")
