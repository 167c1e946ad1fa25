"""Hypothesis strategies shared by the property-based tests (``test_fuzz.py``).

Invalid values come in classes matching the constructors' rules: a field
that must be positive rejects `bad_positive`, one that may be zero rejects
`bad_nonnegative`, one that may have any sign rejects `bad_finite`; every
class includes non-finite numbers, non-scalars and values of the wrong type.
`fixed_rotors` draws valid rotors of one structure (4 nodes, a disk, two
bearings), varying only values, so an analysis compiles once for all examples.
"""

import numpy as np
from hypothesis import strategies as st

import rotorjax as rj


def floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


nonfinite = st.sampled_from([np.nan, np.inf, -np.inf])
negative = floats(-1e12, -1e-12)
wrong_shape = st.sampled_from([[1.0, 2.0], np.ones((2, 2)), np.ones(3)])
wrong_type = st.sampled_from(["1.0", b"1", 1.0 + 1.0j, True, np.array(["a"]), object()])
bad_finite = nonfinite | wrong_shape | wrong_type
bad_nonnegative = bad_finite | negative
bad_positive = bad_nonnegative | st.just(0.0) | st.just(0)
bad_node = (st.integers(-1000, -1) | floats(-1e6, 1e6).filter(lambda v: v != int(v)) | nonfinite
            | st.sampled_from(["0", None, True, False, 1.0 + 0j, [0]]))
bad_speed = bad_finite
bad_count = (st.integers(-100, 0) | st.sampled_from([1.5, 2.0, "3", True, None, np.nan]))


@st.composite
def materials(draw):
    return rj.Material(draw(floats(1000, 20000)), E=draw(floats(5e10, 4e11)), Poisson=draw(floats(0.2, 0.35)))


@st.composite
def fixed_rotors(draw):
    """A valid rotor of one structure: 3 uniform shaft elements, a disk at node 1,
    bearings at nodes 0 and 3."""
    mat = draw(materials())
    shaft = []
    for _ in range(3):
        odl = draw(floats(0.02, 0.1))
        shaft.append(rj.ShaftElement(draw(floats(0.1, 0.5)), odl * draw(floats(0, 0.8)), odl, mat))
    m = draw(floats(0.5, 50))
    Ip = draw(floats(1e-4, 0.5))
    disk = rj.DiskElement(1, m, Ip * draw(floats(1.0, 3.0)), Ip)  # Id >= Ip: forward criticals exist
    bearings = [rj.BearingElement(n, draw(floats(1e6, 1e9)), draw(floats(0, 1e3)),
                                  kyy=draw(floats(1e6, 1e9)), kxy=draw(floats(-1e5, 1e5)))
                for n in (0, 3)]
    return rj.Rotor(shaft, [disk], bearings)
