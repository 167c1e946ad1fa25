"""Seal design: maximise the onset speed over seal length and radius under a leakage limit.

`problem`: the design space, the leakage limit as a closed-form minimum length,
the onset-speed strategies and the objective. `search`: the optimiser and the
brute-force grid.
"""

from .problem import EigenvalueOnset as EigenvalueOnset
from .problem import FloquetOnset as FloquetOnset
from .problem import SealDesignProblem as SealDesignProblem
from .search import SealDesignResult as SealDesignResult
from .search import SealGridResult as SealGridResult
from .search import default_optimiser as default_optimiser
from .search import optimise_seal as optimise_seal
from .search import seal_grid as seal_grid
