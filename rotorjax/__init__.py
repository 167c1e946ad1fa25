"""rotorjax: differentiable rotordynamics in JAX.

Importing rotorjax turns on JAX's float64 mode (``jax_enable_x64``):
rotordynamic eigenproblems and stiff time integration need double precision,
and a silent float32 result would be wrong. This is the one global side effect.
"""

import jax as _jax

_jax.config.update("jax_enable_x64", True)

from . import examples as examples  # noqa: E402
from ._analysis.modal import ModalResults as ModalResults  # noqa: E402
from ._analysis.modal import modal as modal  # noqa: E402
from ._assembly import SystemMatrices as SystemMatrices  # noqa: E402
from ._assembly import assemble as assemble  # noqa: E402
from ._dofs import DOF_NAMES as DOF_NAMES  # noqa: E402
from ._elements.bearing import BearingElement as BearingElement  # noqa: E402
from ._elements.disk import DiskElement as DiskElement  # noqa: E402
from ._elements.shaft import ShaftElement as ShaftElement  # noqa: E402
from ._material import Material as Material  # noqa: E402
from ._rotor import Rotor as Rotor  # noqa: E402

__version__ = "0.1.0"
