"""Shared fixtures of the rotorjax test suite.

``import rotorjax`` turns on float64 (``jax_enable_x64``, the package's one
documented import side effect); the `float64` fixture checks that policy once
per session. Compiled analyses are shared through session fixtures wrapping
``eqx.filter_jit``: a jitted function compiles once per rotor *structure*
(node count, element kinds, static flags) and is reused by every test file,
as long as speeds and parameters are passed as arrays (equinox treats Python
floats as static, so a float speed would recompile on every new value).

BLAS threads: jaxlib's CPU LAPACK kernels and NumPy/SciPy (hence ROSS) share
SciPy's OpenBLAS. On a small, shared machine its worker threads spin against
the other jobs: a 56x56 triangular solve then takes ~12-16 ms instead of
~30 us, which makes every modal analysis ~20x slower. The suite therefore runs
OpenBLAS single-threaded unless OPENBLAS_NUM_THREADS is already set (it must
be set before NumPy loads, hence here, first).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import equinox as eqx  # noqa: E402
import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import pytest  # noqa: E402

import rotorjax as rj  # noqa: E402

_modal = eqx.filter_jit(rj.modal)
_campbell = eqx.filter_jit(rj.campbell)
_critical_speeds = eqx.filter_jit(rj.critical_speeds)
_unbalance_response = eqx.filter_jit(rj.unbalance_response)


def modal_jit(rotor, speed, num_modes=12, hysteretic="rotating_frame"):
    """`rotorjax.modal`, compiled once per rotor structure, `num_modes` and policy."""
    return _modal(rotor, jnp.asarray(speed, dtype=float), num_modes, hysteretic)


def campbell_jit(rotor, speeds, num_modes=12, hysteretic="rotating_frame"):
    """`rotorjax.campbell`, compiled once per rotor structure and shape of `speeds`."""
    return _campbell(rotor, jnp.asarray(speeds, dtype=float), num_modes, hysteretic)


def critical_speeds_jit(rotor, num_modes=3, rtol=1e-10, max_iter=50):
    """`rotorjax.critical_speeds`, compiled once per rotor structure and settings."""
    return _critical_speeds(rotor, num_modes, rtol, max_iter)


def unbalance_response_jit(rotor, speeds, node, magnitude, phase=0.0):
    """`rotorjax.unbalance_response` for one unbalance, compiled once per structure."""
    return _unbalance_response(rotor, jnp.asarray(speeds, dtype=float), node,
                               jnp.asarray(magnitude, dtype=float), jnp.asarray(phase, dtype=float))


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
    return modal_jit


@pytest.fixture(scope="session")
def campbell_fn():
    return campbell_jit


@pytest.fixture(scope="session")
def critical_speeds_fn():
    return critical_speeds_jit


@pytest.fixture(scope="session")
def unbalance_response_fn():
    return unbalance_response_jit
