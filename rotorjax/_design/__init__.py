"""Seal design: maximise the onset speed over seal length and radius under a leakage limit.

`onset_method`: the onset-speed strategies (`AbstractOnsetMethod`).
`problem`: the design space, the leakage limit as a closed-form minimum length
and the objective, for a rotor builder the caller gives. `search`: the
optimiser and the brute-force grid.
"""

from .onset_method import AbstractOnsetMethod as AbstractOnsetMethod
from .onset_method import EigenvalueOnset as EigenvalueOnset
from .onset_method import FloquetOnset as FloquetOnset
from .problem import LEAKAGE_RTOL as LEAKAGE_RTOL
from .problem import SealDesignProblem as SealDesignProblem
from .search import SealDesignResults as SealDesignResults
from .search import SealGridResults as SealGridResults
from .search import default_optimiser as default_optimiser
from .search import optimise_seal as optimise_seal
from .search import seal_grid as seal_grid
