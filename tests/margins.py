"""How close each test came to its bound: the suite's record of its margins (the validation page's M figures).

tests/conftest.py imports the hooks below. While a test runs, every check it makes of a computed value
against a bound is recorded as the fraction of the bound it used:

- ``numpy.testing.assert_allclose(actual, desired, rtol, atol)``: the largest of
  ``|actual - desired| / (atol + rtol |desired|)`` over the elements (0 where both are exactly equal;
  matching non-finite elements are left out, as the assertion leaves them out);
- ``assert_below(value, bound)`` (below; the tests' form of ``assert err < bound``, for a difference
  against its bound, and only for that): ``max(value) / bound`` when ``value >= 0`` and the bound is
  one positive number; ``assert_above(value, bound)``, a lower bound (a growth ratio): ``bound / min(value)``.
  A plain ``assert err < bound`` is not read: pytest's
  ``pytest_assertion_pass`` hook could read it, but it formats every passing assertion's values and
  doubled the time of the tests tried (tests/test_fuzz.py and two more: 20 -> 38 s).

A fraction is at most 1 for a check that passed. Each test function (its parametrisations together)
keeps its largest fraction, the source of that check and the number of checks. With
``ROTORJAX_MARGINS=PATH`` set, the run writes them to PATH as JSON (the xdist workers' records
merged); .ci/run writes docs/data/validation_margins.json so that the site shows CI's own run.
Recording changes no assertion: the numbers are computed after the check passed, and a failure to
compute them is not recorded, never raised.
"""

import json
import os
import time

import numpy as np
import numpy.testing
import pytest

_original_assert_allclose = numpy.testing.assert_allclose
_current = None  # the running test's key ("tests/test_x.py::test_name")
_records = {}  # key -> {"fraction", "check", "checks"}


def _keep(records, key, fraction, check, checks):
    """Add `checks` checks to `records[key]`, keeping the largest fraction and its check."""
    record = records.setdefault(key, {"fraction": 0.0, "check": "", "checks": 0})
    record["checks"] += checks
    if fraction >= record["fraction"]:
        record["fraction"], record["check"] = float(fraction), check


def _note(fraction, check):
    if _current is not None and np.isfinite(fraction):
        _keep(_records, _current, fraction, check, 1)


def _numbers(x):
    x = np.asarray(x)
    return x.astype(complex if np.iscomplexobj(x) else float)


def _allclose_fraction(actual, desired, rtol, atol):
    actual, desired = np.broadcast_arrays(_numbers(actual), _numbers(desired))
    finite = np.isfinite(actual) & np.isfinite(desired)
    difference = np.abs(actual[finite] - desired[finite])
    if difference.size == 0:
        return 0.0
    scale = atol + rtol * np.abs(desired[finite])
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = np.where(difference == 0, 0.0, difference / scale)
    return float(np.max(fraction))


def assert_allclose(actual, desired, rtol=1e-7, atol=0, *args, **kwargs):
    _original_assert_allclose(actual, desired, rtol, atol, *args, **kwargs)
    try:
        _note(_allclose_fraction(actual, desired, rtol, atol), f"assert_allclose(rtol={rtol:g}, atol={atol:g})")
    except Exception:  # noqa: BLE001  (recording never fails a test)
        pass


assert_allclose.__doc__ = _original_assert_allclose.__doc__
numpy.testing.assert_allclose = assert_allclose  # before the test modules import it


def assert_below(value, bound, msg=None, *, or_equal=False):
    """``assert value < bound`` (``<=`` with `or_equal`), element by element, recording the margin.

    The tests' form of a check of a difference against its bound (``assert_below(err, 1e-6)``,
    ``assert_below(abs(f - ref), RTOL * abs(ref))``), where pytest's ``assert err < 1e-6`` records
    nothing; an ordering that is not an error bound stays a plain ``assert``. The record is
    ``max(value) / bound`` when ``value >= 0`` and the bound is one positive number.
    """
    v, b = np.asarray(value, dtype=float), np.asarray(bound, dtype=float)
    below = v <= b if or_equal else v < b
    if not np.all(below):
        worst = float(np.max(v - b))
        raise AssertionError(f"{np.max(v):.6g} is not {'<=' if or_equal else '<'} {np.min(b):.6g} "
                             f"(exceeded by {worst:.3g})" + (f": {msg}" if msg is not None else ""))
    try:
        if b.size == 1 and float(b) > 0 and v.size and np.all(v >= 0):
            _note(float(np.max(v)) / float(b), f"assert_below(..., {float(b):g})")
    except Exception:  # noqa: BLE001  (recording never fails a test)
        pass


def assert_above(value, bound, msg=None):
    """``assert value > bound``, element by element: a lower bound (a growth ratio, an order), recorded
    as ``bound / min(value)`` when both are positive and the bound is one number (1: at the bound)."""
    v, b = np.asarray(value, dtype=float), np.asarray(bound, dtype=float)
    if not np.all(v > b):
        raise AssertionError(f"{np.min(v):.6g} is not > {np.max(b):.6g}" + (f": {msg}" if msg is not None else ""))
    try:
        if b.size == 1 and float(b) > 0 and v.size and np.all(v > 0):
            _note(float(b) / float(np.min(v)), f"assert_above(..., {float(b):g})")
    except Exception:  # noqa: BLE001  (recording never fails a test)
        pass


def _key(item):
    return f"{item.path.relative_to(item.config.rootpath).as_posix()}::{getattr(item, 'originalname', item.name)}"


def pytest_runtest_setup(item):
    global _current
    _current = _key(item)


def pytest_runtest_teardown(item):
    global _current
    _current = None


def _merge(into, records):
    for key, record in records.items():
        _keep(into, key, record["fraction"], record["check"], record["checks"])


def pytest_sessionfinish(session):
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None:  # an xdist worker: its record goes to the controller
        workeroutput["rotorjax_margins"] = json.dumps(_records)
        return
    path = os.environ.get("ROTORJAX_MARGINS")
    if path:
        with open(path, "w") as f:
            json.dump({"written": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                       "tests": dict(sorted(_records.items()))}, f, indent=1)
            f.write("\n")


@pytest.hookimpl(optionalhook=True)  # an xdist hook: the controller collects each worker's record
def pytest_testnodedown(node, error):
    output = getattr(node, "workeroutput", {}).get("rotorjax_margins")
    if output:
        _merge(_records, json.loads(output))
