"""Small nonlinear test rotors shared by the nonlinear-branch tests, and their closed forms.

The Duffing-Jeffcott rotor: an axisymmetric 4-element shaft on isotropic
bearings with a central disk and an isotropic radial cubic spring
``F = -(k1 + k3 |q|^2) q`` at the disk. Its synchronous response to a forward
unbalance is an exact circular forward whirl (every term of the equation is
isotropic), so the cubic spring acts as the linear spring ``k3 r^2`` of the
whirl radius ``r``. With the linear part condensed exactly onto the disk
node's forward whirl (``z_f``, the forward dynamic stiffness there, and
``F_c``, the condensed unbalance force), ``r^2 = u`` solves the cubic

    u |z_f + k3 u|^2 = |F_c|^2

in closed form (NumPy's polynomial roots): one or three positive roots. The
speeds where two roots merge are the folds of the response curve (the jump
speeds of the hysteresis), located here by bisection on the number of roots.
"""

import numpy as np

import rotorjax as rj

DISK_NODE = 2
K3 = 2e14  # N/m^3
UNBALANCE_ME = 2e-6  # kg m: folds at ~362 and ~460 rad/s (first critical 356 rad/s)


def duffing_jeffcott(k3=K3, kb=2e6, cb=60.0):
    """The rotor (nodes 0..4, disk at 2, bearings at 0 and 4, cubic spring at the disk)."""
    mat = rj.Material(rho=7810.0, E=2.1e11, G_s=8.1e10, name="steel")
    shaft = [rj.ShaftElement(0.15, 0.0, 0.03, mat) for _ in range(4)]
    disks = [rj.DiskElement(DISK_NODE, 8.0, 0.02, 0.035)]
    bearings = [rj.BearingElement(0, kxx=kb, cxx=cb), rj.BearingElement(4, kxx=kb, cxx=cb)]
    return rj.Rotor(shaft, disks, bearings, nonlinear_elements=[rj.CubicSpring(DISK_NODE, k3)])


def unbalance(me=UNBALANCE_ME):
    return (rj.Unbalance(DISK_NODE, me, 0.0),)


_MATRICES = {}


def _matrices(rotor):
    """``(M, C, G, K, K_v)`` of `rotor` (speed-independent supports: assembled once per rotor)."""
    key = id(rotor)
    if key not in _MATRICES:
        sm = rj.assemble(rotor, 0.0)  # the cubic spring's linearisation (k1 = 0) adds nothing
        _MATRICES[key] = (rotor, *(np.asarray(a) for a in (sm.M, sm.C, sm.G, sm.K, sm.K_v)))
    return _MATRICES[key][1:]


def _condensed(rotor, speed, me):
    """``(z_f, F_c)``: the forward dynamic stiffness at the disk and the condensed unbalance force."""
    M, C, G, K, K_v = _matrices(rotor)
    Z = K + speed * K_v - speed**2 * M + 1j * speed * (C + speed * G)
    n = M.shape[0]
    d = [4 * DISK_NODE, 4 * DISK_NODE + 1]
    o = np.setdiff1d(np.arange(n), d)
    Zc = Z[np.ix_(d, d)] - Z[np.ix_(d, o)] @ np.linalg.solve(Z[np.ix_(o, o)], Z[np.ix_(o, d)])
    fwd = np.array([1.0, -1j])  # forward whirl x -> y: y = -i x in Re(. e^{i w t})
    z_f = (Zc @ fwd)[0]
    F_c = me * speed**2  # the unbalance acts at the disk node itself: no condensation of the load
    return z_f, F_c


def radii(speed, k3=K3, me=UNBALANCE_ME, rotor=None):
    """All whirl radii (m), ascending, of the closed-form single-harmonic response at `speed`."""
    rotor = duffing_jeffcott(k3) if rotor is None else rotor
    z_f, F_c = _condensed(rotor, speed, me)
    a, b = z_f.real, z_f.imag
    # u (a + k3 u)^2 + u b^2 - F^2 = k3^2 u^3 + 2 a k3 u^2 + (a^2 + b^2) u - F^2
    roots = np.roots([k3**2, 2 * a * k3, a**2 + b**2, -F_c**2])
    u = np.sort(roots[(np.abs(roots.imag) <= 1e-9 * np.abs(roots)) & (roots.real > 0)].real)
    return np.sqrt(u)


def fold_speeds(lo=200.0, hi=2000.0, k3=K3, me=UNBALANCE_ME, n=400):
    """The two fold speeds (rad/s) bounding the three-solution range, by bisection."""
    rotor = duffing_jeffcott(k3)
    count = lambda w: len(radii(w, k3, me, rotor))
    grid = np.linspace(lo, hi, n)
    c = np.array([count(w) for w in grid])
    three = np.flatnonzero(c == 3)
    if three.size == 0:
        raise ValueError("no three-solution range in the grid")
    out = []
    for a, b in ((grid[three[0] - 1], grid[three[0]]), (grid[three[-1]], grid[three[-1] + 1])):
        ca = count(a)
        for _ in range(60):
            m = 0.5 * (a + b)
            if count(m) == ca:
                a = m
            else:
                b = m
        out.append(0.5 * (a + b))
    return tuple(out)
