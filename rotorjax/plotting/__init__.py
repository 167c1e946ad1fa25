"""Matplotlib figures of rotorjax results (imported lazily; uses the Agg backend
when no display is available). Every function returns the matplotlib Figure
and, given `path`, saves it there."""

from ._linear import campbell_diagram as campbell_diagram
from ._linear import critical_speed_map as critical_speed_map
from ._linear import mode_shapes as mode_shapes
from ._linear import unbalance_bode as unbalance_bode
