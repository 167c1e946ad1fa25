"""Shared fixtures of the rotorjax test suite.

``import rotorjax`` turns on float64 (``jax_enable_x64``, the package's one
documented numerical side effect); the `float64` fixture checks that policy once
per session. The public analyses compile themselves once per rotor *structure*
and static setting (`rotorjax._infra.compile.compiled`), so the `*_fn` fixtures are
the public functions themselves: the tests call them plainly, as a user does. BLAS threads
and the compilation cache are the library's own business (README, "Speed").

One environment setting is the suite's own: XLA compiles the tests' programs with LLVM's
optimisation off (`TEST_XLA_FLAGS`, appended to any ``XLA_FLAGS`` already set, before JAX starts
its backend, and inherited by the CLI subprocesses and notebook kernels). The suite is
compile-bound (README, "Speed": XLA's backend compile was ~55 % of its CPU time) and its programs
are small, so code generation costs far more than the code's speed saves: the threshold tests'
time halved, 79 -> 42 s; the suite's, 1622 -> 1128 s. Code generation runs in one thread (the two
xdist workers share two cores). The semantics are XLA's either way (no fast-math at any level),
so every assertion and its tolerance stand as written; the kept programs' bit-identity test
compares runs under the same flags. Benchmarks and users get XLA's default optimisation.
"""

import os

from importlib.metadata import version

TEST_XLA_FLAGS = ("--xla_backend_optimization_level=0 --xla_llvm_disable_expensive_passes=true "
                  "--xla_cpu_parallel_codegen_split_count=1")
# jaxlib 0.8's XLA:CPU also compiles faster with its classic fusion emitters (the onset and its
# gradient on the turbopump: backend compile 14.0 -> 10.9 s); later jaxlibs dropped the flag, and
# XLA aborts on an unknown one.
if tuple(int(p) for p in version("jaxlib").split(".")[:2]) < (0, 9):
    TEST_XLA_FLAGS += " --xla_cpu_use_fusion_emitters=false"
if TEST_XLA_FLAGS not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {TEST_XLA_FLAGS}".strip()

import gc  # noqa: E402

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import pytest  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax._infra.memory_maps import MAP_LIMIT, map_count  # noqa: E402

# the suite's record of how close each check came to its bound (tests/margins.py; the validation page's M figures)
from margins import (pytest_runtest_setup, pytest_runtest_teardown, pytest_sessionfinish,  # noqa: E402,F401
                     pytest_testnodedown)


@pytest.fixture(scope="session", autouse=True)
def float64():
    """The package's import-time float64 policy is in force for every test."""
    assert jax.config.jax_enable_x64, "import rotorjax must enable jax_enable_x64"
    assert jnp.zeros(()).dtype == jnp.float64


@pytest.fixture(scope="session")
def steel():
    return rj.examples.steel()


@pytest.fixture(scope="session")
def rotor_example():
    return rj.examples.rotor_example()


@pytest.fixture(scope="session")
def modal_fn():
    return rj.modal


@pytest.fixture(scope="session")
def campbell_fn():
    return rj.campbell


@pytest.fixture(scope="session")
def critical_speeds_fn():
    return rj.critical_speeds


@pytest.fixture(scope="session")
def unbalance_response_fn():
    return rj.unbalance_response


# The heaviest test files (CPU seconds on 2 cores, `--durations`, 2026-12-20), collected first.
# pytest-xdist's `--dist loadfile` (pyproject.toml) hands whole files to the two workers in
# collection order, so the longest files must start first or one of them ends the run alone
# (longest-processing-time-first scheduling). Every other file keeps its alphabetical place.
HEAVY_FIRST = ("test_notebooks.py", "test_paper_conclusions.py", "test_cli.py", "test_reduction.py",
               "test_reduction_threshold.py", "test_continuation.py", "test_onset_turbopump.py",
               "test_sensitivities.py", "test_nodal_force_onset.py", "test_design.py", "test_everyday.py",
               "test_level1.py", "test_audit.py", "test_journal_bearing.py", "test_journal_bearing_analyses.py",
               "test_finite_film.py", "test_ucs.py", "test_clearance.py", "test_compressor_ross.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(HEAVY_FIRST)))  # stable: order kept within


# Linux caps the memory maps of a process (`vm.max_map_count`, 65 530 by default) and XLA:CPU maps
# each compiled kernel separately, so a long-lived process that compiles many programs runs out
# (`rotorjax/_infra/memory_maps.py`): an xdist worker reached ~45 000 maps two thirds into the
# suite (2026-12-20), and at the cap mmap fails inside XLA (SIGSEGV in jaxlib 0.8.3, "Failed to
# materialize symbols" on jax 0.12.1). A worker that passes half the cap drops its compiled
# programs (`jax.clear_caches`, which unmaps them), below the library's warning at three quarters;
# the tests that follow compile what they need again. README, "Speed".
@pytest.fixture(autouse=True)
def _bounded_memory_maps():
    yield
    if MAP_LIMIT and map_count() > MAP_LIMIT // 2:
        jax.clear_caches()
        gc.collect()
