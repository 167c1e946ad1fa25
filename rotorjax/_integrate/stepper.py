"""The time-stepper interface: what `time_response` and the period integrals call.

A time stepper is a strategy object (``time_response(..., solver=PDIM())``):
it builds, once per (rotor, speed, dt), the data its steps need (a
"system", e.g. `PDIMSystem` with its factorisations), and then advances a
`NewmarkState` one step at a time inside `jax.lax.scan`. Both methods must be
pure and traceable (`jax.jit`, `jax.vmap`, `jax.jacfwd`).

The integrators (`time_response.integration_system`, `integrate_saved`,
`integrate_period`) call exactly these two methods; the system they return
must carry ``model`` (the `LinearModel`), ``coeffs`` (`NewmarkCoefficients`,
whose ``dt`` sets the time grid) and ``newton`` (`NewtonSettings`), which the
integrators read for the time grid and the fault report.
"""

import abc

import equinox as eqx

from .._checks import InputTypeError


class AbstractTimeStepper(eqx.Module):
    """A fixed-step time-stepping strategy for the nonlinear equation of motion.

    Subclasses (`PDIM`, `MonolithicNewmark`) implement:

    - ``build(model, dt, newton) -> system``: everything the steps need for
      `model` (a `LinearModel`), step `dt` (s) and the `NewtonSettings` of the
      nonlinear solve; the system has fields ``model``, ``coeffs``, ``newton``.
    - ``step(system, state, t) -> (new state, StepInfo)``: one step of the
      `NewmarkState` `state` from time `t` (s) to ``t + dt``.
    """

    @abc.abstractmethod
    def build(self, model, dt, newton):
        """The system of `model` (`LinearModel`) for step `dt` (s) and `newton` (`NewtonSettings`)."""

    @abc.abstractmethod
    def step(self, system, state, t):
        """One step from `t` (s): ``(new NewmarkState, StepInfo)``."""


def check_stepper(value, where: str, name="solver"):
    """`InputTypeError` (a `TypeError` and a `ValueError`) unless `value` is an
    `AbstractTimeStepper` instance: the message names ``where``'s argument
    `name`, the type received and the fix.
    """
    if isinstance(value, AbstractTimeStepper):
        return
    got = f"the class {value.__name__}" if isinstance(value, type) else type(value).__name__
    hint = " (instantiate it: add ())" if isinstance(value, type) and issubclass(value, AbstractTimeStepper) else ""
    raise InputTypeError(
        f"{where}: {name}={got} is invalid{hint}: pass a time stepper, rotorjax.PDIM() (the default) or "
        "rotorjax.MonolithicNewmark(), or an instance of your own AbstractTimeStepper subclass")
