"""Shared fixtures of the rotorjax test suite.

``import rotorjax`` turns on float64 (``jax_enable_x64``, the package's one
documented numerical side effect); the `float64` fixture checks that policy once
per session. The public analyses compile themselves once per rotor *structure*
and static setting (`rotorjax._compile.compiled`), so the tests call them
plainly, as a user does; the fixtures below are kept so that test files can
share one rotor and the same calls. No environment is set here: BLAS threads
and the compilation cache are the library's own business (README, "Speed").
"""

import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj


def modal_jit(rotor, speed, num_modes=12, hysteretic="rotating_frame"):
    """`rotorjax.modal` (compiled at its boundary)."""
    return rj.modal(rotor, speed, num_modes, hysteretic)


def campbell_jit(rotor, speeds, num_modes=12, hysteretic="rotating_frame"):
    """`rotorjax.campbell` (compiled at its boundary)."""
    return rj.campbell(rotor, speeds, num_modes, hysteretic)


def critical_speeds_jit(rotor, num_modes=3, rtol=1e-10, max_iter=50):
    """`rotorjax.critical_speeds` (compiled at its boundary)."""
    return rj.critical_speeds(rotor, num_modes, rtol, max_iter)


def unbalance_response_jit(rotor, speeds, node, magnitude, phase=0.0):
    """`rotorjax.unbalance_response` for one unbalance (compiled at its boundary)."""
    return rj.unbalance_response(rotor, speeds, node, magnitude, phase)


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
