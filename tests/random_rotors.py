"""The random rotor of the reduced-model tests (`tests/test_reduction.py`,
`tests/test_reduction_threshold.py`): one builder, so both files compile the same structures."""

import numpy as np

import rotorjax as rj


def random_rotor(seed, *, tabulated=True, eta_v=0.0, eta_h=0.0, n_el=10):
    """A random rotor: shaft of `n_el` elements, two disks, two cross-coupled bearings
    (speed tables when `tabulated`), internal damping `eta_v`, `eta_h`."""
    rng = np.random.default_rng(seed)
    steel = rj.Material(rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rj.ShaftElement(float(rng.uniform(0.08, 0.15)), idl=0.0, odl=float(rng.uniform(0.04, 0.07)),
                             material=steel, eta_v=eta_v, eta_h=eta_h) for _ in range(n_el)]
    disks = [rj.DiskElement.from_geometry(n=int(n), material=steel, width=0.05, i_d=0.05,
                                          o_d=float(rng.uniform(0.2, 0.35))) for n in (3, n_el - 3)]
    freq = np.array([0.0, 500.0, 1000.0, 2000.0])
    k = float(rng.uniform(2e7, 8e7))
    kw = dict(frequency=freq, kxx=k * (1 + 0.3 * freq / 2000), kyy=1.2 * k * (1 + 0.2 * freq / 2000),
              kxy=0.05 * k * freq / 2000, kyx=-0.05 * k * freq / 2000, cxx=float(rng.uniform(1e3, 5e3)) + 0 * freq,
              extrapolation="hold") if tabulated else dict(kxx=k, kyy=1.2 * k, kxy=0.05 * k, cxx=2e3)
    bearings = [rj.BearingElement(0, **kw), rj.BearingElement(n_el, **kw)]
    return rj.Rotor(shaft, disks, bearings)
