"""A plain cylindrical journal bearing from its geometry: the short-bearing (Ocvirk) pi-film, or the
finite-length Reynolds film (`FiniteFilm`).

The film force of a plain journal bearing for general motion of the journal, its static
equilibrium under a load, and the 8 linear coefficients about that equilibrium by autodiff. The
short film is below; the finite film (``film=FiniteFilm(...)``: Reynolds' equation on a (theta, z)
grid with Swift–Stieber or half-Sommerfeld cavitation, the same ``q``, ``v`` and frame) is in
``finite_film``.

**The film.** Fixed frame, ``theta`` from the x axis, spin ``speed`` positive from x towards y,
journal centre at ``q = (x, y)`` relative to the bearing centre, moving at ``q'``. The film is
``h = c - x cos(theta) - y sin(theta)``. The short-bearing Reynolds equation (axial pressure
flow only, ``p = 0`` at both ends ``z = +-L/2``) is::

    d/dz (h^3 / (12 mu) dp/dz) = (speed / 2) dh/dtheta + dh/dt

and its right-hand side is ``-(v . n)`` with ``n = (cos(theta), sin(theta))`` and the effective
squeeze velocity::

    v = q' - (speed / 2) (-y, x) = (x' + speed y / 2, y' - speed x / 2)

so the axially integrated pressure is that of a squeeze-film damper moving at ``v``,
``P(theta) = mu L^3 (v . n) / h^3`` (`nonlinear_laws.short_film_force`), and the journal's
rotation enters only through ``v``: a journal whirling at half the spin on any orbit feels the
force of a journal at rest. The pi-film (Guembel) keeps the positive pressure only, the half
circle centred on the direction of ``v`` (``P > 0`` exactly there, ``h > 0``); its integrand
vanishes at both ends of that half circle and is analytic inside, so 256-node Gauss–Legendre
converges exponentially, with an error like ``exp(-256 acosh(1/e))`` (measured against the
closed forms and `scipy.integrate.quad`, relative to ``|F|``: round-off, < 1e-13, up to
``e = 0.99``; ``tests/test_journal_bearing.py``). Moving the half circle with ``v`` costs no
smoothness: the pressure is zero at its ends, so the force and all its derivatives are those of
the exact integral (the quadrature of the derivative of a smooth integrand), and at ``v = 0``
the force is linear in ``v`` (any half circle gives it).

Static position, ``q' = 0``, eccentricity ratio ``e = |q| / c``: the film force has the closed
forms (Childs 1993 ch. 3; Friswell et al. 2010 §5.5)::

    F_r = -(mu speed R L^3 / (2 c^2)) e^2 / (1 - e^2)^2          (towards the centre)
    F_t =  (mu speed R L^3 / (4 c^2)) pi e / (1 - e^2)^(3/2)    (in the spin direction)

**Equilibrium and coefficients.** Under a static load ``W`` (the force the bearing carries,
acting on the journal, e.g. ``(0, -m g / 2)``) the journal sits where ``F(q0, 0) + W = 0``:
displaced along the load, turned by the attitude angle ``phi`` (``tan phi = pi sqrt(1 - e^2) /
(4 e)``) in the spin direction, with the Ocvirk (modified Sommerfeld) number ``S_s = mu |speed|
D L^3 / (8 c^2 |W|) = (1 - e^2)^2 / (e sqrt(pi^2 (1 - e^2) + 16 e^2))``. `equilibrium` starts
from that closed form (``e`` by bisection of the monotone relation), refines ``q0`` by Newton on
the quadrature force ``F(q, 0) + W = 0`` (its Jacobian the closed form's, equal to the
quadrature's to round-off: `JournalBearing._static_jacobian`), and returns it through
`rotorjax._infra.implicit.implicit_root`, so its derivatives in ``D``, ``L``, ``c``, ``mu``, the
load and the speed are exact (implicit function theorem). `matrices` is ``K = -dF/dq``, ``C =
-dF/dq'`` of the quadrature force at ``(q0, 0)`` by autodiff. The finite film takes the same path:
the short bearing's closed form as the start, Newton with the finite force's own Jacobian
(`jax.jacfwd`, through its implicit-function derivative), each step kept inside the clearance
(at most halfway to ``e = 0.999``), then `implicit_root`; its coefficients are autodiff of the
finite force.

**References:** D. Childs, *Turbomachinery Rotordynamics*, Wiley (1993) ch. 3; M. I. Friswell,
J. E. T. Penny, S. D. Garvey, A. W. Lees, *Dynamics of Rotating Machines*, CUP (2010) §5.5
(p. 177: the short-bearing coefficients of ROSS's ``CylindricalBearing``); F. W. Ocvirk,
"Short-bearing approximation for full journal bearings", NACA TN 2808 (1952).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._infra.checks import concrete, replaced, require
from .._infra.compile import compiled
from .._infra.implicit import implicit_root
from .._infra.results import RESULTS, AbstractResults, messages, throw_if_failed, where
from .bearing import check_tables_here
from .nonlinear import AbstractNonlinearElement, check_node
from .finite_film import FiniteFilm
from .nonlinear_laws import SFD_E_CLIP, clipped, half_circle, short_film_force
from .seal import _safe_norm

# Gauss–Legendre nodes on the pi-film's half circle, four times the squeeze-film damper's 64:
# those lose digits above e = 0.9 (1e-9 at 0.95, 1e-5 at 0.98), where heavily loaded journals
# run; 256 stay at round-off to e = 0.99 (exp(-256 acosh(1/0.99)) = 2e-16), for a few hundred
# more flops per force and no more compile time.
JB_GAUSS_NODES = 256
# Bisection steps for the closed-form starting eccentricity on [0, 1] (2^-64: below float64's
# spacing near any e).
EQUILIBRIUM_BISECTIONS = 64
# Newton on the quadrature force from that start: stop when the step is below
# EQUILIBRIUM_RTOL c (the start is already within the quadrature error, so 1-3 steps do).
EQUILIBRIUM_RTOL = 1e-13
EQUILIBRIUM_MAX_ITER = 12
# The finite film starts from the short bearing's eccentricity, below its own (a finite film
# carries less load); Newton overshoots from there and is held inside the clearance: 4-8 steps
# over L/D = 1/4-2 and e = 0.02-0.99 (measured), so 30 is far above that.
FINITE_EQUILIBRIUM_MAX_ITER = 30

_XI, _WXI = np.polynomial.legendre.leggauss(JB_GAUSS_NODES)
_HALF_COS, _HALF_SIN = np.cos(0.5 * np.pi * _XI), np.sin(0.5 * np.pi * _XI)
_HALF_W = 0.5 * np.pi * _WXI


def _turned(u):
    """``u`` (2,) turned by +90 degrees (x -> y)."""
    return jnp.stack([-u[1], u[0]])


def _rotate(u, angle):
    c, s = jnp.cos(angle), jnp.sin(angle)
    return jnp.stack([c * u[0] - s * u[1], s * u[0] + c * u[1]])


def _positive(field, value, unit):
    require(lambda v: v > 0, value, f"JournalBearing.{field}", f"it must be finite and > 0 ({unit})")
    return jnp.asarray(value, dtype=float)


def _load_vector(load):
    """`load` as a (2,) float array: a scalar ``W > 0`` is ``(0, -W)`` (gravity along -y)."""
    if load is None:
        return None
    if np.ndim(load) == 0:
        require(lambda v: v > 0, load, "JournalBearing.load",
                "a scalar load is the weight W > 0 the bearing carries along -y, N (pass a (2,) "
                "vector for another direction, or None for the unloaded, centred bearing)")
        return jnp.stack([jnp.zeros(()), -jnp.asarray(load, dtype=float)])
    require(lambda v: np.any(v != 0), load, "JournalBearing.load",
            "the load is a (2,) force (Fx, Fy) on the journal, N, not zero (pass None for the "
            "unloaded, centred bearing)", shape=(2,))
    return jnp.asarray(load, dtype=float)


def ocvirk_eccentricity(modified_sommerfeld):
    """The short bearing's equilibrium eccentricity ratio for Ocvirk number ``S_s`` (>= 0):
    the root in [0, 1] of ``S_s e sqrt(pi^2 (1 - e^2) + 16 e^2) = (1 - e^2)^2`` (increasing in
    ``e``), by bisection (traceable, vmap-able; ``S_s = 0`` gives 1, the wall)."""
    s = jnp.asarray(modified_sommerfeld, dtype=float)

    def g(e):
        return s * e * jnp.sqrt(jnp.pi**2 * (1 - e**2) + 16 * e**2) - (1 - e**2) ** 2

    def step(_, ab):
        a, b = ab
        m = 0.5 * (a + b)
        up = g(m) < 0
        return jnp.where(up, m, a), jnp.where(up, b, m)

    a, b = jax.lax.fori_loop(0, EQUILIBRIUM_BISECTIONS, step, (jnp.zeros_like(s), jnp.ones_like(s)))
    return 0.5 * (a + b)


class JournalEquilibrium(AbstractResults):
    """The static equilibrium of a `JournalBearing` at one speed.

    - `position`: (2,) journal centre relative to the bearing centre, m.
    - `eccentricity`: ``e = |position| / c``.
    - `attitude_angle`: rad, from the load direction to `position`, positive in the spin
      direction (``arctan(pi sqrt(1 - e^2) / (4 e))`` for the short bearing).
    - `min_film_thickness`: ``h_min = c (1 - e)``, m.
    - `sommerfeld`: ``S = (mu N L D / |W|) (R / c)^2``, ``N = |speed| / (2 pi)`` rev/s
      (Raimondi & Boyd's, as ROSS's ``sommerfeld``).
    - `modified_sommerfeld`: ``S_s = mu |speed| D L^3 / (8 c^2 |W|)`` (the Ocvirk number, ROSS's
      ``modified_sommerfeld``).
    - `load`: (2,) the load, N.
    - `result`: `RESULTS.successful` or `RESULTS.journal_equilibrium_failed`.

    With no load (``load=None``) it is the centre: ``e = 0``, ``phi = pi/2`` (the limit of light
    load), ``h_min = c``, Sommerfeld numbers ``inf``.
    """

    position: Array
    eccentricity: Array
    attitude_angle: Array
    min_film_thickness: Array
    sommerfeld: Array
    modified_sommerfeld: Array
    load: Array
    result: RESULTS


def _equilibrium_residual(q, params):
    """``F(q, 0, speed) + W`` (2,): zero at the static equilibrium (a finite film on the
    pressurised set found there, `JournalBearing._film_on`)."""
    bearing, speed, load, pressurised = params
    return bearing._film_on(q, jnp.zeros(2), speed, pressurised) + load


def _film_setting(film):
    """`film` as the stored field: None for the short film, the `FiniteFilm` itself."""
    if isinstance(film, str) and film == "short":
        return None
    if isinstance(film, FiniteFilm):
        return film
    raise ValueError(f"JournalBearing.film={film!r} is invalid: pass \"short\" (the short-bearing "
                     "pi-film, the default) or rj.FiniteFilm(n_theta, n_z) (the finite-length Reynolds film)")


class JournalBearing(AbstractNonlinearElement):
    """A plain cylindrical journal bearing at node ``n``: short-bearing (Ocvirk) pi-film, or the
    finite-length Reynolds film.

    The film force on the journal for general motion (position and velocity relative to the
    bearing centre, spin ``speed``): by default the short-bearing film with Guembel's pi-film
    cavitation (closed forms, any L/D below about 1/2), or with ``film=FiniteFilm(...)``
    Reynolds' equation on a (theta, z) grid with Swift–Stieber (or half-Sommerfeld) cavitation
    (any L/D; `FiniteFilm`). Its static equilibrium under `load` (`equilibrium`) and the 8
    coefficients about it (`matrices`, by autodiff). See the module docstring for the equations.
    Differentiable in ``D``, ``L``, ``c``, ``mu``, the load and the speed (`jax.grad`,
    `jax.jacfwd`, `jax.vmap` through every analysis), with either film.

    **Load.** `load` is the static force the bearing carries, acting on the journal (gravity's
    share: ``(0, -W)``; a scalar ``W`` means that). The linear analyses (`modal`, `campbell`,
    `stability_threshold`, ...) use the linearisation about the equilibrium at each speed; with
    ``load=None`` about the centre: the zero-load limit, ``K = k0 [[0, 1], [-1, 0]]`` with
    ``k0 = pi mu speed R L^3 / (4 c^3)`` (no direct stiffness) and ``C = pi mu R L^3 / (2 c^3)
    I`` (a rotor on unloaded plain bearings whirls at half speed and is unstable at every
    speed). The time integrators have no static load of their own, so by default
    (``apply_load=True``) `force` is the film force *plus* the load, applied at the bearing's
    node: the time-domain model then rests at the same equilibrium that `matrices` linearises
    about (exact for a rotor whose load reaches the bearing through a rigid path, e.g. a rigid
    rotor or a load at the bearing node; on a flexible rotor put the load where it acts instead
    and pass ``apply_load=False``). Start a run from the equilibrium (``equilibrium(speed).
    position`` at the node) to avoid the drop from the centre.

    **Faults.** ``e = |q| / c >= 1`` (the journal at the wall) is the fault "journal bearing wall
    contact" that the integrators report; above ``e = 0.999`` the film is evaluated at the
    clipped position (a stiff, finite wall). An equilibrium that Newton does not find, or finds at
    ``e >= 0.999`` (any load at zero speed; a very heavy one at low speed) is
    `RESULTS.journal_equilibrium_failed`: `equilibrium` reports it in ``result``, `matrices` raises
    (inside `jax.jit` too), never a silent NaN. The short bearing carries any load as ``e -> 1``,
    so at a nonzero speed an equilibrium always exists. A finite film whose active-set iteration
    runs out of ``FiniteFilm.max_iter`` is NaN (`film_force`, so the integrators' Newton fails
    there and says so) and `RESULTS.journal_film_not_converged` at the equilibrium.

    **Arguments:**

    - `n`: node index (0-based).
    - `D`: journal diameter, m (> 0; ROSS's ``journal_diameter``).
    - `L`: bearing length, m (> 0; ROSS's ``bearing_length``; short-bearing theory wants ``L/D``
      below about 0.5).
    - `c`: radial clearance, m (> 0; ROSS's ``radial_clearance``).
    - `mu`: lubricant dynamic viscosity, Pa s (> 0; ROSS's ``oil_viscosity``; isothermal).
    - `load`: the static load on the journal, N: a (2,) vector, a scalar ``W > 0`` for ``(0, -W)``
      (ROSS's ``weight``), or None (default: the centred, unloaded bearing).
    - `apply_load`: `force` includes the load (default True; see **Load**).
    - `film`: ``"short"`` (default: the short-bearing pi-film) or a `FiniteFilm` (the
      finite-length Reynolds film on its grid; its settings are part of the compiled structure,
      the bearing's physical values are not).
    - `tag`: a label.

    **Raises:** `ValueError` naming ``JournalBearing.<field>`` for a bad node, a non-positive or
    non-finite `D`, `L`, `c` or `mu`, a bad `load` or `film`.

    **References:** Childs (1993) ch. 3; Friswell et al. (2010) §5.5; Ocvirk (1952); for the
    finite film Hamrock, Schmid & Jacobson (2004) and Raimondi & Boyd (1958) (`FiniteFilm`).
    """

    D: Array
    L: Array
    c: Array
    mu: Array
    load: Array | None
    film: FiniteFilm | None  # None: the short film
    n: int = eqx.field(static=True)
    apply_load: bool = eqx.field(static=True, default=True)
    tag: str | None = eqx.field(static=True, default=None)
    # True on the copies `check_journals_here` makes after checking the equilibria at an
    # analysis's concrete speeds: `matrices` then does not check them again inside the program
    # (a host callback, which `jax.export` cannot keep on disk)
    checked: bool = eqx.field(static=True, default=False)

    def __init__(self, n, D, L, c, mu, load=None, *, apply_load=True, film="short", tag=None):
        self.n = check_node("JournalBearing", n)
        self.D = _positive("D", D, "the journal diameter, m")
        self.L = _positive("L", L, "the bearing length, m")
        self.c = _positive("c", c, "the radial clearance, m")
        self.mu = _positive("mu", mu, "the dynamic viscosity, Pa s")
        self.load = _load_vector(load)
        if not isinstance(apply_load, bool):
            raise ValueError(f"JournalBearing.apply_load={apply_load!r} is invalid: pass True (force "
                             "includes the load) or False")
        self.apply_load = apply_load
        self.film = _film_setting(film)
        self.tag = tag
        self.checked = False

    # ---- the film ------------------------------------------------------------------------

    def film_force(self, q2, q2dot, speed):
        """The film force (2,) on the journal, N, at position `q2` (2,), m, velocity `q2dot`
        (2,), m/s, and spin `speed`, rad/s (no load); NaN where a finite film did not converge."""
        F, ok, _ = self._film(q2, q2dot, speed)
        return F if self.film is None else jnp.where(ok, F, jnp.nan)

    def _film(self, q2, q2dot, speed):
        """``(F, converged, pressurised)``: the film force, whether a finite film's solve
        converged, and its pressurised set (None for the short film)."""
        if self.film is None:
            return self._film_on(q2, q2dot, speed, None), jnp.asarray(True), None
        v = q2dot - 0.5 * speed * _turned(q2)  # the effective squeeze velocity
        pressurised, ok = self.film.pressurised_set(clipped(q2, self.c), v, 0.5 * self.D, self.L, self.c)
        return self._film_on(q2, q2dot, speed, pressurised), ok, pressurised

    def _film_on(self, q2, q2dot, speed, pressurised):
        """The film force with a finite film's pressurised set held (`FiniteFilm.force_on_set`):
        the analyses that differentiate the force at a point where the set is known (the
        equilibrium's implicit derivative, `linearise`) solve the complementarity problem once."""
        v = q2dot - 0.5 * speed * _turned(q2)  # the effective squeeze velocity
        if self.film is not None:
            return self.film.force_on_set(clipped(q2, self.c), v, 0.5 * self.D, self.L, self.c, self.mu,
                                          pressurised)
        nodes = half_circle(v, _HALF_COS, _HALF_SIN, _HALF_W)
        return short_film_force(clipped(q2, self.c), v, nodes, 0.5 * self.D, self.L, self.c, self.mu)

    def force(self, q2, q2dot, q2ddot, speed):
        """The force (2,) on the node's (x, y), N: the film force, plus the load when
        `apply_load` (the class docstring)."""
        del q2ddot
        F = self.film_force(q2, q2dot, speed)
        return F + self.load if self.apply_load and self.load is not None else F

    def eccentricity(self, q2):
        """Eccentricity ratio ``|q2| / c``: the journal touches the wall (a fault) at >= 1."""
        return _safe_norm(q2) / self.c

    @property
    def length_scale(self):
        """The radial clearance, m."""
        return self.c

    @property
    def fault_name(self) -> str:
        return "journal bearing wall contact"

    # ---- equilibrium and coefficients ----------------------------------------------------

    def _sommerfeld(self, speed, w):
        """``(S, S_s)`` at `speed` for load magnitude `w` (the `JournalEquilibrium` fields)."""
        base = self.mu * jnp.abs(speed) * self.D / (8 * self.c**2 * w)
        return base * self.L * self.D**2 / jnp.pi, base * self.L**3

    def _start(self, speed, load, w):
        """The closed-form equilibrium (2,): ``e`` from the Ocvirk number, turned from the load
        direction by the attitude angle in the spin direction."""
        _, s_s = self._sommerfeld(speed, w)
        e = ocvirk_eccentricity(s_s)
        phi = jnp.arctan2(jnp.pi * jnp.sqrt(1 - e**2), 4 * e)
        return e * self.c * _rotate(load / w, jnp.sign(speed) * phi)

    def _static_jacobian(self, q, speed):
        """``dF/dq`` (2, 2) of the closed-form static force ``F = F_r(e) e_r + sign(speed)
        F_t(e) e_t`` (module docstring) at `q` (2,), ``q != 0``::

            dF/dq = F_r' e_r e_r^T / c + F_r (I - e_r e_r^T) / |q|
                    + sign(speed) (F_t' e_t e_r^T / c + F_t J (I - e_r e_r^T) / |q|)

        with ``F_r' = -2 k e (1 + e^2) / (1 - e^2)^3``, ``F_t' = (pi k / 4) (1 + 2 e^2) / (1 -
        e^2)^(5/2)``, ``k = mu |speed| R L^3 / c^2``, ``J`` the +90 degree turn. Newton's
        Jacobian: the quadrature force's own equals it to the quadrature error (round-off up to
        e = 0.99), and a few dozen operations compile far faster than differentiating the
        quadrature inside the loop."""
        r = _safe_norm(q)
        e, er = r / self.c, q / r
        et = _turned(er)
        k = self.mu * jnp.abs(speed) * 0.5 * self.D * self.L**3 / self.c**2
        s2 = 1 - e**2
        Fr, dFr = -k * e**2 / s2**2, -2 * k * e * (1 + e**2) / s2**3
        Ft, dFt = 0.25 * jnp.pi * k * e / s2**1.5, 0.25 * jnp.pi * k * (1 + 2 * e**2) / s2**2.5
        P = jnp.eye(2) - jnp.outer(er, er)
        turn = jnp.array([[0.0, -1.0], [1.0, 0.0]])
        return (dFr * jnp.outer(er, er) / self.c + Fr * P / r
                + jnp.sign(speed) * (dFt * jnp.outer(et, er) / self.c + Ft * turn @ P / r))

    def _residual_and_jacobian(self, q, speed, load):
        """``(F(q, 0) + W, dF/dq, film converged, pressurised set)``: the closed-form Jacobian
        `_static_jacobian` for the short film, the finite film's own by `jax.jacfwd`."""
        if self.film is None:
            r = self.film_force(q, jnp.zeros(2), speed) + load
            return r, self._static_jacobian(q, speed), jnp.asarray(True), None

        def film(q):
            F, ok, pressurised = self._film(q, jnp.zeros(2), speed)
            return F, (F, ok, pressurised)

        J, (F, ok, pressurised) = jax.jacfwd(film, has_aux=True)(q)  # one active-set solve, two tangents
        return F + load, J, ok, pressurised

    def _newton(self, speed, load):
        """``(q, J, converged, film converged, pressurised set)`` of Newton on
        `_equilibrium_residual` (stopped values). Each step is held inside the clearance: at
        most halfway from ``|q|`` to ``SFD_E_CLIP c`` (the short film's closed-form start lies
        inside its basin, the finite film's below its root, and Newton overshoots from there)."""
        q = self._start(speed, load, _safe_norm(load))
        tol = EQUILIBRIUM_RTOL * self.c
        max_iter = EQUILIBRIUM_MAX_ITER if self.film is None else FINITE_EQUILIBRIUM_MAX_ITER

        def body(state):
            q, _, k, _, _, _ = state
            r, J, film_ok, pressurised = self._residual_and_jacobian(q, speed, load)
            new = q - jnp.linalg.solve(J, r)
            rn, cap = _safe_norm(new), 0.5 * (_safe_norm(q) + SFD_E_CLIP * self.c)
            new = new * jnp.where(rn > cap, cap / jnp.where(rn > cap, rn, 1.0), 1.0)
            return new, J, k + 1, jnp.max(jnp.abs(new - q)) <= tol, film_ok, pressurised

        def cond(state):
            _, _, k, done, _, _ = state
            return (k < max_iter) & ~done

        # J and the pressurised set of the last step (at a point within EQUILIBRIUM_RTOL c of
        # the root) serve the implicit derivative and the coefficients.
        empty = None if self.film is None else jax.tree.map(
            jnp.zeros_like, jax.eval_shape(lambda: self._film(q, jnp.zeros(2), speed)[2]))
        init = (q, jnp.eye(2), 0, False, jnp.asarray(True), empty)
        q, J, _, done, film_ok, pressurised = jax.lax.while_loop(cond, body, init)
        return q, J, done, film_ok, pressurised

    def equilibrium(self, speed) -> JournalEquilibrium:
        """The journal's static equilibrium at spin `speed` (rad/s) under `load`.

        Newton on ``F(q0, 0, speed) + load = 0`` from the closed form (module docstring), its
        derivative by the implicit function theorem (exact in every parameter and the speed).

        **Returns:** a `JournalEquilibrium`; ``result`` is `RESULTS.journal_equilibrium_failed`
        (and the numbers not to be used) if Newton did not converge or ``e >= 0.999``, and
        `RESULTS.journal_film_not_converged` if a finite film's solve did not converge there.
        """
        return self._equilibrium(jnp.asarray(speed, dtype=float))[0]

    def _equilibrium(self, speed):
        """``(JournalEquilibrium, pressurised set there)`` (None for the short film or no load)."""
        if self.load is None:
            inf = jnp.full((), jnp.inf)
            return JournalEquilibrium(position=jnp.zeros(2), eccentricity=jnp.zeros(()),
                                      attitude_angle=jnp.full((), 0.5 * jnp.pi),
                                      min_film_thickness=self.c, sommerfeld=inf,
                                      modified_sommerfeld=inf, load=jnp.zeros(2),
                                      result=RESULTS.successful), None
        stopped = jax.lax.stop_gradient((self, speed, self.load))
        q, J, done, film_ok, pressurised = stopped[0]._newton(stopped[1], stopped[2])
        q0 = implicit_root(_equilibrium_residual, q, J, (self, speed, self.load, pressurised))
        eq = journal_report(self, q0, self.load, speed, done)
        result = where(film_ok, eq.result, RESULTS.journal_film_not_converged)
        return eqx.tree_at(lambda r: r.result, eq, result), pressurised

    def static_force(self, q2, speed):
        """The film force (2,) at rest at `q2` (`film_force` with no velocity): `rotorjax.static`
        balances it against the rotor's weight, so the bearing's own `load` is left out."""
        return self.film_force(q2, jnp.zeros(2), speed)

    def static_stiffness(self, q2, speed):
        """``-d(static_force)/dq`` (2, 2), N/m: for the short film the closed form
        `_static_jacobian` (equal to the quadrature's to round-off), and at the centre its limit
        ``k0 [[0, 1], [-1, 0]]`` (class docstring); for a finite film by `jax.jacfwd`."""
        if self.film is not None:
            return super().static_stiffness(q2, speed)
        k0 = jnp.pi * self.mu * speed * 0.5 * self.D * self.L**3 / (4 * self.c**3)
        centre = k0 * jnp.array([[0.0, 1.0], [-1.0, 0.0]])
        off = _safe_norm(q2) > 1e-9 * self.c
        q = jnp.where(off, q2, jnp.array([self.c, 0.0]) * 1e-3)  # a safe point where not used
        return jnp.where(off, -self._static_jacobian(q, speed), centre)

    def position_under(self, load, speed):
        """The closed-form (Ocvirk) static position (2,), m, of the journal carrying `load` (2,),
        N, at `speed` (the centre for a zero load): Newton's start in `rotorjax.static` (for a
        finite film too: the short film's position, which Newton then refines)."""
        w = _safe_norm(load)
        loaded = w > 0
        safe_load = jnp.where(loaded, load, jnp.array([0.0, -1.0]))
        return jnp.where(loaded, self._start(speed, safe_load, _safe_norm(safe_load)), 0.0)

    def rest_position(self, speed):
        """The static equilibrium (2,), m, at `speed` when `force` includes the load (else the
        centre, where the film alone vanishes); the centre where the equilibrium fails (the
        failure is reported by `matrices`)."""
        if self.load is None or not self.apply_load:
            return jnp.zeros(2)
        eq = self.equilibrium(speed)
        return jnp.where(eq.success, eq.position, 0.0)

    def linearise(self, speed):
        """``(equilibrium, K, C)`` at spin `speed` (rad/s): the `JournalEquilibrium` and the
        coefficients about it, ``K = -dF/dq`` (2, 2), N/m, and ``C = -dF/dq'`` (2, 2), N s/m,
        by autodiff of the film force. Never raises: read ``equilibrium.result`` (the
        coefficients are meaningless where it failed).

        An unloaded finite film linearises about the centre by its rotational symmetry: there
        ``F = M v`` with ``M = [[f_x, -f_y], [f_y, f_x]]``, ``f`` the force per unit squeeze
        velocity along +x (the film is homogeneous in ``v``, and any direction is any other turned),
        so ``C = -M`` and ``K = (speed / 2) M J`` (``J`` the +90 degree turn), as the short film's
        closed form. A grooved film has no such symmetry, and no linearisation at the centre (its
        force is not differentiable in the velocity there): `ValueError`.
        """
        eq, pressurised = self._equilibrium(jnp.asarray(speed, dtype=float))
        if self.film is not None and self.load is None:
            if self.film.groove_angle is not None:
                angle = concrete(self.film.groove_angle)
                raise ValueError("JournalBearing(load=None) with a grooved FiniteFilm (groove_angle="
                                 f"{'a traced value' if angle is None else repr(float(angle))}) has no "
                                 "linearisation about the centre: its force is not differentiable in the "
                                 "velocity there; fix: give the bearing its load, or use groove_angle=None")
            f = self.film_force(jnp.zeros(2), jnp.array([1.0, 0.0]), jnp.zeros(()))
            M = jnp.array([[f[0], -f[1]], [f[1], f[0]]])
            turn = jnp.array([[0.0, -1.0], [1.0, 0.0]])
            return eq, 0.5 * speed * M @ turn, -M
        jq, jqd = jax.jacfwd(lambda q, qd: self._film_on(q, qd, speed, pressurised), argnums=(0, 1))(
            eq.position, jnp.zeros(2))
        return eq, -jq, -jqd

    def matrices(self, speed):
        """``(K, C, M)``, each (2, 2): ``K = -dF/dq`` (N/m), ``C = -dF/dq'`` (N s/m) at the
        static equilibrium at `speed` (rad/s), by autodiff (`linearise`); ``M = 0`` (no fluid
        inertia).

        **Raises:** `RuntimeError` (a traced call: the error JAX gives for a failed run-time
        check) when the equilibrium fails (`RESULTS.journal_equilibrium_failed`); a bearing that
        `check_journals_here` has checked at the analysis's speeds is not checked again.
        """
        eq, K, C = self.linearise(speed)
        if not self.checked:
            K = throw_if_failed(K, eq.result, True)
        return K, C, jnp.zeros((2, 2))

    def tabulate(self, speeds, extrapolation="raise"):
        """The bearing as a tabulated `BearingElement` at its node: the 8 coefficients of
        `linearise` at each of `speeds` (rad/s, strictly increasing), as ROSS's
        ``CylindricalBearing`` tabulates its own, for a model file or ROSS export that holds
        coefficient tables, or a faster linear model (between the speeds the coefficients are
        interpolated linearly, `BearingElement`'s rule; `extrapolation` as there).

        **Raises:** `RuntimeError` naming the speeds where the equilibrium fails (concrete
        speeds); `ValueError` from `BearingElement` for bad `speeds`."""
        from .bearing import BearingElement

        speeds = jnp.asarray(speeds, dtype=float)
        eq, K, C = jax.vmap(self.linearise)(speeds)
        ok = concrete(eq.success)
        if ok is not None and not np.all(ok):
            bad = np.asarray(speeds)[~np.asarray(ok)]
            raise RuntimeError(f"JournalBearing(n={self.n}).tabulate: no equilibrium at speeds {bad.tolist()} "
                               f"rad/s: {RESULTS[RESULTS.journal_equilibrium_failed]}")
        return BearingElement(self.n, kxx=K[:, 0, 0], cxx=C[:, 0, 0], kyy=K[:, 1, 1], kxy=K[:, 0, 1],
                              kyx=K[:, 1, 0], cyy=C[:, 1, 1], cxy=C[:, 0, 1], cyx=C[:, 1, 0], frequency=speeds,
                              extrapolation=extrapolation, tag=self.tag)


def journal_report(bearing, position, load, speed, converged=True) -> JournalEquilibrium:
    """The `JournalEquilibrium` of `bearing` with its journal at `position` (2,) carrying
    `load` (2,) at `speed`: failed unless `converged`, finite and ``e < 0.999``."""
    w = _safe_norm(load)
    w_safe = jnp.where(w > 0, w, 1.0)
    e = _safe_norm(position) / bearing.c
    u = load / w_safe
    phi = jnp.sign(speed) * jnp.arctan2(u[0] * position[1] - u[1] * position[0], u @ position)
    ok = converged & (e < SFD_E_CLIP) & jnp.all(jnp.isfinite(position))
    s, s_s = bearing._sommerfeld(speed, w_safe)
    return JournalEquilibrium(position=position, eccentricity=e, attitude_angle=phi,
                              min_film_thickness=bearing.c * (1 - e), sommerfeld=s,
                              modified_sommerfeld=s_s, load=load,
                              result=where(ok, RESULTS.successful, RESULTS.journal_equilibrium_failed))


@compiled
def _equilibrium_results(bearing, speeds):
    """The `JournalEquilibrium.result` (n,) of `bearing` at each of `speeds` (n,)."""
    return jax.vmap(lambda w: bearing.equilibrium(w).result)(speeds)


def _checked_copy(bearing):
    """`bearing` with ``checked=True``: its fields as they are (as a pytree's unflattening
    builds a module, no constructor and no operation on its arrays)."""
    return replaced(bearing, checked=True)


def check_journals_here(rotor, speeds, where_):
    """`rotor` with its loaded journal bearings' equilibria checked here, at the concrete `speeds`.

    A loaded `JournalBearing` checks its equilibrium inside the compiled program (`matrices`,
    an `equinox.error_if`: a host callback, so the program cannot be kept on disk by
    `jax.export`). An analysis whose speeds are all known before it runs (`modal`, `campbell`,
    `unbalance_response`, through `check_supports_here`) checks them here instead, with the same
    message and the bearing and speed that failed, and runs the bearings marked checked: the
    same program less the check, so the same numbers where every equilibrium exists. Traced
    speeds or bearings (a user's `jax.jit`/`vmap`/`grad`) leave `rotor` as it is.

    **Raises:** `RuntimeError` naming the analysis, the bearing (its tag, else its node) and the
    first speed without an equilibrium.
    """
    elements = rotor.nonlinear_elements
    journals = [i for i, e in enumerate(elements)
                if type(e) is JournalBearing and not e.checked and e.load is not None]
    if not journals:
        return rotor
    s = concrete(speeds)
    if s is None or any(concrete(x) is None for i in journals for x in jax.tree.leaves(elements[i])):
        return rotor
    s = np.atleast_1d(np.asarray(s, dtype=float)).ravel()
    new = list(elements)
    for i in journals:
        b = elements[i]
        res = _equilibrium_results(b, s)
        failed = np.atleast_1d(np.asarray(res != RESULTS.successful))
        if np.any(failed):
            name = repr(b.tag) if b.tag is not None else f"at node {b.n}"
            text = np.atleast_1d(np.asarray(messages(res), dtype=object))[failed][0]
            raise RuntimeError(f"{where_} at {s[failed][0]} rad/s: journal bearing {name}: {text}")
        new[i] = _checked_copy(b)
    return replaced(rotor, nonlinear_elements=tuple(new))


def check_supports_here(rotor, speeds, where_):
    """`rotor` with the run-time checks of its supports made here, at the concrete `speeds` of an
    analysis that knows them before it runs: the tabulated bearings' ranges (`check_tables_here`)
    and the loaded journal bearings' equilibria (`check_journals_here`), so that its compiled
    program holds no host callback and is kept on disk (`rotorjax/_infra/kept.py`).

    **Raises:** `RuntimeError` as those two do.
    """
    return check_journals_here(check_tables_here(rotor, speeds, where_), speeds, where_)


def journal_group_key(bearing):
    """The structure `journal_blocks` vectorises over: journal bearings with the same key share
    one traced program of `matrices` (None for any other support): the load's presence and the
    film's static settings (a finite film's grid is part of the traced program)."""
    if type(bearing) is not JournalBearing:
        return None
    film = bearing.film
    setting = None if film is None else (film.n_theta, film.n_z, film.cavitation, film.max_iter,
                                         film.groove_angle is None)
    return bearing.load is None, setting, bearing.checked


def journal_blocks(bearings, speed):
    """``matrices(speed)`` of `JournalBearing`s of one `journal_group_key`, vectorised.

    The equilibrium Newton, its implicit derivative and the coefficients are traced once for the
    group (`jax.vmap` over the stacked parameters), not once per bearing: the two bearings of a
    rotor compile like one. Returns ``(K, C, M)``, each (len(bearings), 2, 2), equal to stacking
    the bearings' `matrices` (`n` and `tag` do not enter them).
    """
    dynamic, static = eqx.partition(bearings[0], eqx.is_array)
    treedef = jax.tree.structure(dynamic)  # the first bearing's node and tag: unused by matrices
    leaves = [jax.tree.leaves(eqx.partition(b, eqx.is_array)[0]) for b in bearings]
    stacked = jax.tree.unflatten(treedef, [jnp.stack(ls) for ls in zip(*leaves)])
    return jax.vmap(lambda d: eqx.combine(d, static).matrices(speed))(stacked)
