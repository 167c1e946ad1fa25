"""The suite's record of its margins (tests/margins.py), which the validation page's M figures draw.

The record must read what the checks compared and nothing else: a wrong fraction would put a wrong
figure on the validation page, and a recording that changed an assertion would change the suite.
"""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import margins

TESTS = Path(__file__).resolve().parent


def test_assert_below_checks_and_records_the_share_of_its_bound():
    key = margins._current
    before = margins._records.get(key, {}).get("checks", 0)
    margins.assert_below(3.2e-8, 1e-6)
    margins.assert_below(np.array([1e-9, 5e-8]), 1e-6)  # element by element: the largest is recorded
    margins.assert_below(1e-6, 1e-6, or_equal=True)
    margins.assert_below(3.0, 1e4)  # a bound with units (RTOL * a stiffness)
    margins.assert_below(-1e-9, 1e-6)  # a signed quantity: checked, not recorded
    margins.assert_below(np.array([1e-9]), np.array([1e-6, 2e-6]))  # a bound per element: checked, not recorded
    assert margins._records[key]["checks"] == before + 4
    assert margins._records[key]["fraction"] == 1.0
    with pytest.raises(AssertionError, match=r"1\.1e-06 is not < 1e-06 .*: the whirl"):
        margins.assert_below(1.1e-6, 1e-6, "the whirl")
    with pytest.raises(AssertionError):
        margins.assert_below(1e-6, 1e-6)  # strict
    with pytest.raises(AssertionError):
        margins.assert_below(np.nan, 1e-6)
    assert margins._records[key]["checks"] == before + 4  # a failed check records nothing


def test_assert_above_checks_a_lower_bound_and_records_its_share():
    key = margins._current
    margins.assert_above(np.array([3.0, 6.0]), 1.5)
    assert margins._records[key] == {"fraction": 0.5, "check": "assert_above(..., 1.5)", "checks": 1}
    with pytest.raises(AssertionError, match=r"1\.2 is not > 1\.5: growth"):
        margins.assert_above(1.2, 1.5, "growth")
    assert margins._records[key]["checks"] == 1


def test_allclose_fraction_is_the_largest_share_of_the_tolerance():
    actual, desired = np.array([1.0, 2.0 + 1e-6, np.inf, 5.0]), np.array([1.0, 2.0, np.inf, 5.0 + 2e-9])
    rtol, atol = 1e-6, 1e-9
    expected = max(1e-6 / (atol + rtol * 2.0), 2e-9 / (atol + rtol * (5.0 + 2e-9)))  # inf == inf left out
    assert margins._allclose_fraction(actual, desired, rtol, atol) == pytest.approx(expected, rel=1e-6)
    assert margins._allclose_fraction(np.zeros(3), np.zeros(3), 0.0, 0.0) == 0.0
    z = np.array([1 + 1e-8j])
    assert margins._allclose_fraction(z, np.array([1.0 + 0j]), 1e-7, 0.0) == pytest.approx(0.1, rel=1e-6)


def test_the_wrapped_assert_allclose_still_fails_and_records_only_what_passed():
    assert np.testing.assert_allclose is margins.assert_allclose  # the suite's tests call the wrapper
    key = margins._current
    assert key == "tests/test_margins.py::test_the_wrapped_assert_allclose_still_fails_and_records_only_what_passed"
    checks = margins._records.get(key, {}).get("checks", 0)
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(1.0, 1.1, rtol=1e-3)
    assert margins._records.get(key, {}).get("checks", 0) == checks
    np.testing.assert_allclose(1.0, 1.0 + 1e-9, rtol=1e-6)
    assert margins._records[key]["checks"] == checks + 1
    assert margins._records[key]["fraction"] == pytest.approx(1e-9 / (1e-6 * (1.0 + 1e-9)), rel=1e-6)


def test_a_run_on_two_workers_writes_the_merged_record(tmp_path):
    """A small suite, on two xdist workers as the README runs the real one: one record, both files' tests."""
    (tmp_path / "conftest.py").write_text(textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(TESTS)!r})
        from margins import pytest_runtest_setup, pytest_runtest_teardown, pytest_sessionfinish  # noqa
        from margins import pytest_testnodedown  # noqa
    """))
    (tmp_path / "test_one.py").write_text(textwrap.dedent("""
        from numpy.testing import assert_allclose
        def test_allclose():
            assert_allclose([1.0, 2.0], [1.0, 2.0 + 2e-7], rtol=1e-6)
            assert_allclose(3.0, 3.0, rtol=1e-12)
    """))
    (tmp_path / "test_two.py").write_text(textwrap.dedent("""
        import pytest
        from margins import assert_below
        @pytest.mark.parametrize("err", [1e-9, 4e-9])
        def test_bound(err):
            assert_below(err, 1e-8)
            assert_below(-1.0, 2.0)  # a signed quantity: not recorded
            assert err < 1e-8  # a plain assert: not read
    """))
    out = tmp_path / "record.json"
    env = {**os.environ, "ROTORJAX_MARGINS": str(out)}
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-n", "2", "-p", "no:cacheprovider", str(tmp_path)],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    tests = json.loads(out.read_text())["tests"]
    assert set(tests) == {"test_one.py::test_allclose", "test_two.py::test_bound"}
    assert tests["test_one.py::test_allclose"]["checks"] == 2
    assert tests["test_one.py::test_allclose"]["fraction"] == pytest.approx(2e-7 / (1e-6 * (2.0 + 2e-7)), rel=1e-9)
    assert tests["test_two.py::test_bound"]["checks"] == 2  # both parametrisations, one check each
    assert tests["test_two.py::test_bound"]["fraction"] == pytest.approx(0.4, rel=1e-12)
    assert tests["test_two.py::test_bound"]["check"] == "assert_below(..., 1e-08)"
