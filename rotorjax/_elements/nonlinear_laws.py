"""Built-in nonlinear laws: a rotor–stator rub contact and a short squeeze-film damper.

Both act on the lateral translations ``(x, y)`` of one node and implement
`AbstractNonlinearElement` (see ``nonlinear``), so the time integrators,
shooting, Floquet and `onset_speed` apply them like a seal. Spin is positive
from x towards y (forward whirl runs x -> y); angles ``theta`` are measured in
the fixed frame from the x axis.

- `RubContact`: a penalty contact at a radial clearance with regularised
  Coulomb friction, defined (and smooth) for every displacement, so it is not
  a fault; `contact_state` reads its contact history off a `TimeResponseResults`.
- `SqueezeFilmDamper`: the short-bearing (Ocvirk) squeeze-film force for
  general, not only circular, motion of the journal, with a cavitated
  (pi-film) or full (2pi-film) film; it bottoms (a fault) when the film closes.

**References:** rub: F. F. Ehrich (ed.), *Handbook of Rotordynamics*,
McGraw-Hill (1992) ch. 5; A. Muszynska, *Rotordynamics*, CRC (2005) §6.6
(penalty contact, Coulomb friction, dry-friction backward whirl).
Squeeze-film damper: J. M. Vance, F. Zeidan, B. Murphy, *Machinery Vibration
and Rotordynamics*, Wiley (2010) §5 (short-bearing SFD, circular centred
orbit); L. San Andrés, *Squeeze Film Dampers: Operation, Models and Technical
Issues*, Texas A&M Modern Lubrication notes 13 (2010) eq. (13)-(16).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from .._infra.checks import require
from .._model.dofs import translation_dofs
from .nonlinear import AbstractNonlinearElement, check_node
from .seal import _safe_norm

# RubContact: the default softplus width is this fraction of the clearance.
SMOOTHING_PER_CLEARANCE = 1e-3
# RubContact: the default friction velocity scale is v_s = smoothing x
# max(|speed|, SLIP_RATE_FLOOR); the floor (rad/s) keeps the law smooth at
# standstill, where smoothing x |speed| would vanish.
SLIP_RATE_FLOOR = 1.0
# SqueezeFilmDamper quadrature: Gauss-Legendre nodes on the pi-film's half
# circle, periodic-trapezoid nodes on the 2pi-film's full circle. Worst errors
# over random positions and velocity directions against scipy.integrate.quad,
# relative to max|F| (measured; tests/test_nonlinear_elements.py checks them):
#   e = 0.5: 2e-15 (pi), 1e-15 (2pi);  e = 0.9: 3e-14, 2e-15;
#   e = 0.95: 1e-9, 9e-15;  e = 0.98: 1e-5, 3e-8.
# They grow like exp(-N acosh(1/e)) towards e = 1, where the film's poles
# (h = 0) approach the real theta axis.
SFD_GAUSS_NODES = 64
SFD_TRAPEZOID_NODES = 128
# Above this eccentricity ratio the film is evaluated at the clipped position
# (a very stiff wall, (1 - 0.999)^-3 = 1e9 times the centred film force) so
# the force stays finite until the integrator reports e >= 1 as bottoming.
SFD_E_CLIP = 0.999

_XI, _WXI = np.polynomial.legendre.leggauss(SFD_GAUSS_NODES)
_HALF_COS, _HALF_SIN = np.cos(0.5 * np.pi * _XI), np.sin(0.5 * np.pi * _XI)
_HALF_W = 0.5 * np.pi * _WXI
_FULL_THETA = 2 * np.pi * np.arange(SFD_TRAPEZOID_NODES) / SFD_TRAPEZOID_NODES
_FULL_W = np.full(SFD_TRAPEZOID_NODES, 2 * np.pi / SFD_TRAPEZOID_NODES)


def _unit(v):
    """``(v / |v|, |v| > 0)`` with a zero direction at ``v = 0`` and derivatives defined there."""
    r = _safe_norm(v)
    live = r > 0
    return jnp.where(live, v / jnp.where(live, r, 1.0), 0.0), live


def half_circle(v, base_cos, base_sin, base_w):
    """``(cos, sin, weights)`` of quadrature nodes on the half circle centred on the direction of
    `v` (2,), rotated from nodes ``base_*`` on the half circle around +x (the direction is +x at
    ``v = 0``: there a pi-film's force is linear in `v` and any half circle gives it exactly)."""
    d, _ = _unit(v)
    d = jnp.where(jnp.any(d != 0), d, jnp.array([1.0, 0.0]))
    return d[0] * base_cos - d[1] * base_sin, d[1] * base_cos + d[0] * base_sin, jnp.asarray(base_w)


def clipped(q, c):
    """`q` (2,), moved back to ``SFD_E_CLIP c`` from the centre when it lies farther (a stiff,
    finite wall: the film force stays finite until the integrator reports ``|q| / c >= 1``)."""
    e = _safe_norm(q) / c
    return q * jnp.where(e > SFD_E_CLIP, SFD_E_CLIP / jnp.where(e > SFD_E_CLIP, e, 1.0), 1.0)


def short_film_force(q, v, nodes, R, L, c, mu):
    """The short-bearing film force (2,) on a journal at `q` (2,), m, with squeeze velocity `v`
    (2,), m/s, integrated over the quadrature `nodes` ``(cos, sin, weights)`` of theta.

    The axially integrated pressure of the short-bearing Reynolds equation is
    ``P(theta) = mu L^3 (v . n) / h^3`` with ``n = (cos theta, sin theta)`` and ``h = c - q . n``;
    the force is ``-R int P n dtheta`` over the nodes' range. (A rotating journal enters through
    its effective squeeze velocity: `JournalBearing`.)
    """
    cos, sin, w = nodes
    h = c - q[0] * cos - q[1] * sin
    P = mu * L**3 * (v[0] * cos + v[1] * sin) / h**3
    return -R * jnp.stack([jnp.sum(w * P * cos), jnp.sum(w * P * sin)])


def _positive(cls, field, value, unit):
    require(lambda v: v > 0, value, f"{cls}.{field}", f"must be finite and > 0 ({unit})")
    return jnp.asarray(value, dtype=float)


class RubContact(AbstractNonlinearElement):
    """A rotor–stator rub at radial clearance ``c``: penalty contact with Coulomb friction.

    With ``r = |q|`` the radial displacement of the node, the penetration is
    ``delta = r - c`` and, along the outward normal ``n = q / r`` and the
    tangent ``t = (-n_y, n_x)`` (the x -> y sense)::

        F_n = k_contact s(delta),   s(delta) = w softplus(delta / w)
        F   = -F_n n - mu F_n tanh(v_rel / v_s) t
        v_rel = q' . t + radius speed

    ``v_rel`` is the sliding velocity of the rotor surface on the stator: the
    tangential whirl velocity plus the spin's surface speed; friction opposes
    it (forward whirl and spin give a backward-driving friction, the origin
    of dry-friction backward whirl).

    **Smoothing.** ``s`` is a smoothed positive part of width ``w`` (default
    ``1e-3 c``): ``s -> delta`` deep in contact (``s - delta = w log(1 +
    exp(-delta/w))``, below ``1e-12 w`` for ``delta > 28 w``), ``s(0) = w log 2``
    at first touch (a force ``k_contact w log 2`` instead of the kink of the
    exact penalty law), and ``s = w exp(delta / w)`` inside the clearance, which
    vanishes far from contact (``< 1e-12 k_contact c`` for ``delta < -21 w`` with the default ``w``;
    exactly 0 in float64 at the centre for the default ``w``). The law is smooth
    everywhere, so Newton converges and `matrices` (the linearisation at the
    centre) is zero when ``w << c``.

    **Friction regularisation.** ``tanh(v_rel / v_s)`` replaces ``sign(v_rel)``;
    ``v_s`` is `slip_velocity` if given, else ``w max(|speed|, 1 rad/s)``:
    the surface speed of a radius ``w`` at the spin, three orders below the
    whirl velocities ``~ c speed`` of a synchronous orbit, so the friction is
    Coulomb's except within a narrow band around sliding reversal.

    The law is defined for every displacement: it is not a fault
    (`eccentricity` is 0); use `contact_state` for the contact history.

    **Arguments:**

    - `n`: node index (0-based).
    - `clearance`: radial clearance ``c``, m (> 0).
    - `k_contact`: contact (penalty) stiffness, N/m (> 0).
    - `mu`: Coulomb friction coefficient (>= 0; default 0, frictionless).
    - `radius`: the rotor's radius at the contact, m (>= 0; default 0: only
      the whirl velocity slides).
    - `smoothing`: softplus width ``w``, m (> 0; default ``1e-3 c``).
    - `slip_velocity`: friction velocity scale ``v_s``, m/s (> 0; default
      None: ``w max(|speed|, 1 rad/s)``).
    - `tag`: a label.

    **Raises:** `ValueError` for a bad node, a non-positive `clearance`,
    `k_contact`, `smoothing` or `slip_velocity`, or a negative `mu` or `radius`.

    **References:** Ehrich (1992) ch. 5; Muszynska (2005) §6.6.
    """

    clearance: Array
    k_contact: Array
    mu: Array
    radius: Array
    smoothing: Array
    slip_velocity: Array | None
    n: int = eqx.field(static=True)
    tag: str | None = eqx.field(static=True, default=None)

    def __init__(self, n, clearance, k_contact, mu=0.0, radius=0.0, smoothing=None,
                 slip_velocity=None, tag=None):
        self.n = check_node("RubContact", n)
        self.clearance = _positive("RubContact", "clearance", clearance, "m")
        self.k_contact = _positive("RubContact", "k_contact", k_contact, "N/m")
        for name, v, unit in (("mu", mu, "a friction coefficient"), ("radius", radius, "m")):
            require(lambda x: x >= 0, v, f"RubContact.{name}",
                    f"must be finite and >= 0 ({unit})")
        self.mu = jnp.asarray(mu, dtype=float)
        self.radius = jnp.asarray(radius, dtype=float)
        self.smoothing = (SMOOTHING_PER_CLEARANCE * self.clearance if smoothing is None
                          else _positive("RubContact", "smoothing", smoothing, "m; default 1e-3 clearance"))
        self.slip_velocity = (None if slip_velocity is None else
                              _positive("RubContact", "slip_velocity", slip_velocity, "m/s"))
        self.tag = tag

    def penetration(self, q2):
        """``delta = |q2| - c``, m, of the (2,) displacement `q2` (> 0 in contact)."""
        return _safe_norm(q2) - self.clearance

    def in_contact(self, q2):
        """True where the (2,) displacement `q2` is past the clearance (``delta > 0``)."""
        return self.penetration(q2) > 0

    def normal_force(self, q2):
        """The smoothed normal contact force ``F_n = k_contact s(delta) >= 0``, N."""
        w = self.smoothing
        return self.k_contact * w * jax.nn.softplus(self.penetration(q2) / w)

    def slip_scale(self, speed):
        """The friction velocity scale ``v_s``, m/s, at spin `speed` (rad/s)."""
        if self.slip_velocity is not None:
            return self.slip_velocity
        return self.smoothing * jnp.maximum(jnp.abs(speed), SLIP_RATE_FLOOR)

    def force(self, q2, q2dot, q2ddot, speed):
        """The contact force (2,) on (x, y), N (see the class docstring)."""
        del q2ddot
        nrm, _ = _unit(q2)
        tng = jnp.stack([-nrm[1], nrm[0]])
        Fn = self.normal_force(q2)
        v_rel = q2dot @ tng + self.radius * speed
        Ft = -self.mu * Fn * jnp.tanh(v_rel / self.slip_scale(speed))
        return -Fn * nrm + Ft * tng

    @property
    def length_scale(self):
        """The radial clearance, m (it scales the Newton tolerance at the node)."""
        return self.clearance


class ContactState(eqx.Module):
    """The contact history of one `RubContact` over a `TimeResponseResults`' saved samples.

    - `index`: the element's position in `Rotor.nonlinear_elements`; `n`: its node.
    - `in_contact`: (n_saved,) bool, ``delta > 0`` at each saved sample.
    - `penetration`: (n_saved,) ``delta = |q| - c``, m (negative: a gap).
    - `contact_fraction`: the fraction of saved samples in contact.
    - `first_contact_time`: the time of the first saved sample in contact, s
      (NaN if none).

    A batched response (under `jax.vmap`) gives the batch axes in front.
    Contact between two saved samples is not seen: save every step
    (``save_every=1``) to resolve brief impacts.
    """

    in_contact: Array
    penetration: Array
    contact_fraction: Array
    first_contact_time: Array
    index: int = eqx.field(static=True)
    n: int = eqx.field(static=True)


def contact_state(rotor, response) -> tuple:
    """The contact history of every `RubContact` of `rotor` in `response`.

    **Arguments:**

    - `rotor`: the `Rotor` that was integrated.
    - `response`: its `TimeResponseResults` (fields ``t`` (n_saved,), ``q``
      (n_saved, ndof); batch axes in front are kept).

    **Returns:** a tuple of `ContactState`, one per `RubContact` in
    `rotor.nonlinear_elements`, in that order.

    **Raises:** `ValueError` if `rotor` has no `RubContact` or `response.q`
    does not have ``rotor.ndof`` columns.
    """
    rubs = [(i, e) for i, e in enumerate(rotor.nonlinear_elements) if isinstance(e, RubContact)]
    if not rubs:
        raise ValueError("contact_state: rotor has no RubContact in nonlinear_elements; fix: add "
                         "RubContact(n, clearance, k_contact) to Rotor(nonlinear_elements=[...])")
    q, t = jnp.asarray(response.q), jnp.asarray(response.t)
    if q.shape[-1] != rotor.ndof:
        raise ValueError(f"contact_state: response.q has {q.shape[-1]} columns but the rotor has "
                         f"ndof={rotor.ndof}; fix: pass the response of this rotor")
    out = []
    for i, e in rubs:
        qx, qy = (q[..., int(k)] for k in translation_dofs(e.n))
        delta = jnp.hypot(qx, qy) - e.clearance
        touch = delta > 0
        first = jnp.take_along_axis(jnp.broadcast_to(t, touch.shape),
                                    jnp.argmax(touch, axis=-1)[..., None], axis=-1)[..., 0]
        out.append(ContactState(in_contact=touch, penetration=delta,
                                contact_fraction=jnp.mean(touch, axis=-1, dtype=float),
                                first_contact_time=jnp.where(jnp.any(touch, axis=-1), first, jnp.nan),
                                index=i, n=e.n))
    return tuple(out)


class SqueezeFilmDamper(AbstractNonlinearElement):
    """A short squeeze-film damper at node ``n``, for general motion of the journal.

    Fixed frame, ``theta`` from the x axis, journal at ``q = (x, y)`` moving at
    ``q' = (x', y')``. The film is ``h = c - x cos(theta) - y sin(theta)``;
    the short-bearing Reynolds equation (no rotation of the journal: the
    damper's journal does not spin) gives
    ``p(theta, z) = (6 mu / h^3) (dh/dt) (z^2 - L^2/4)`` with
    ``dh/dt = -(x' cos(theta) + y' sin(theta))``, so the axially integrated
    pressure is::

        P(theta) = int p dz = mu L^3 (x' cos(theta) + y' sin(theta)) / h^3

    and the force on the journal is ``F = -R int P (cos(theta), sin(theta)) dtheta``:

    - ``cavitation="pi"`` (default, the cavitated pi-film): over the half
      circle where ``P > 0``, ``theta`` in ``[phi_v - pi/2, phi_v + pi/2]``,
      ``phi_v`` the direction of ``q'``; integrated by 64-node Gauss–Legendre
      (the integrand is analytic there: it vanishes at both ends, so the
      convergence is exponential);
    - ``cavitation="2pi"`` (full film): over the whole circle, by the
      128-node periodic trapezoid rule (exponential for a periodic integrand).

    Quadrature error against `scipy.integrate.quad` (worst over positions and
    velocity directions, relative to ``|F|``): below 1e-13 up to ``e = 0.9``
    for both films; at ``e = 0.95`` 1e-9 (pi) and 1e-14 (2pi); at ``e = 0.98``
    1e-5 and 3e-8. It grows like ``exp(-N acosh(1/e))`` towards ``e = 1``.

    For a circular centred orbit of radius ``e c`` and whirl rate ``psi'`` the
    pi-film gives the classical ``F_r = -mu R L^3 / c^2 2 e^2 psi' / (1 -
    e^2)^2`` and ``F_t = -mu R L^3 / c^2 pi e psi' / (2 (1 - e^2)^(3/2))``
    (the 2pi-film: ``F_r = 0``, twice that ``F_t``), and at the centre the
    linear damping ``C = pi mu R L^3 / (2 c^3)`` (pi) or ``pi mu R L^3 / c^3``
    (2pi) in both directions (`matrices`; no stiffness, no added mass).

    **Conventions.** At exactly ``q' = 0`` the force is 0; off the centre the
    pi-film is not differentiable there (its film side follows the velocity
    direction), and `force_jacobians` takes the film on the half circle around
    +x; at the centre the force is linear in ``q'`` and this is exact. Above
    ``e = 0.999`` the film is evaluated at the clipped position ``0.999 c
    q/|q|`` (a stiff, finite wall); ``e >= 1`` (the film closes) is the fault
    "squeeze-film damper bottoming" that the integrators report.

    **Arguments:**

    - `n`: node index (0-based).
    - `R`: damper journal radius, m (> 0).
    - `L`: damper land length, m (> 0; short-bearing theory wants ``L/(2R)``
      below about 0.5).
    - `c`: radial clearance, m (> 0).
    - `mu`: lubricant dynamic viscosity, Pa s (> 0).
    - `cavitation`: ``"pi"`` (default) or ``"2pi"``.
    - `tag`: a label.

    **Raises:** `ValueError` for a bad node, a non-positive `R`, `L`, `c` or
    `mu`, or an unknown `cavitation`.

    **References:** Vance, Zeidan & Murphy (2010) §5; San Andrés (2010)
    eq. (13)-(16).
    """

    R: Array
    L: Array
    c: Array
    mu: Array
    n: int = eqx.field(static=True)
    cavitation: str = eqx.field(static=True, default="pi")
    tag: str | None = eqx.field(static=True, default=None)

    def __init__(self, n, R, L, c, mu, cavitation="pi", tag=None):
        self.n = check_node("SqueezeFilmDamper", n)
        self.R = _positive("SqueezeFilmDamper", "R", R, "m")
        self.L = _positive("SqueezeFilmDamper", "L", L, "m")
        self.c = _positive("SqueezeFilmDamper", "c", c, "the radial clearance, m")
        self.mu = _positive("SqueezeFilmDamper", "mu", mu, "the dynamic viscosity, Pa s")
        if not isinstance(cavitation, str) or cavitation not in ("pi", "2pi"):
            raise ValueError(f"SqueezeFilmDamper.cavitation={cavitation!r} is invalid: use \"pi\" "
                             "(cavitated film, the default) or \"2pi\" (full film)")
        self.cavitation = cavitation
        self.tag = tag

    def _directions(self, q2dot):
        """``(cos, sin, weights)`` of the quadrature nodes ``theta_k``."""
        if self.cavitation == "2pi":
            return jnp.cos(_FULL_THETA), jnp.sin(_FULL_THETA), jnp.asarray(_FULL_W)
        return half_circle(q2dot, _HALF_COS, _HALF_SIN, _HALF_W)

    def force(self, q2, q2dot, q2ddot, speed):
        """The film force (2,) on (x, y), N (see the class docstring); `speed` is unused."""
        del q2ddot, speed
        cos, sin, w = self._directions(q2dot)
        return short_film_force(clipped(q2, self.c), q2dot, (cos, sin, w), self.R, self.L, self.c, self.mu)

    def eccentricity(self, q2):
        """Eccentricity ratio ``|q2| / c``: the damper bottoms (a fault) at >= 1."""
        return _safe_norm(q2) / self.c

    @property
    def length_scale(self):
        """The radial clearance, m."""
        return self.c

    @property
    def fault_name(self) -> str:
        return "squeeze-film damper bottoming"

    def centred_damping(self):
        """The linear damping at the centre, N s/m: ``pi mu R L^3 / (2 c^3)`` (pi-film) or
        ``pi mu R L^3 / c^3`` (2pi-film), the closed form `matrices` reproduces."""
        full = jnp.pi * self.mu * self.R * self.L**3 / self.c**3
        return full if self.cavitation == "2pi" else 0.5 * full
