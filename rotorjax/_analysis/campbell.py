"""Campbell diagram: modes over a vector of speeds, tracked by MAC."""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax import Array

from .._infra.checks import check_num_modes, check_speeds
from .._infra.compile import compiled
from .._infra.results import RESULTS
from . import reduction as _reduction
from .modal import HYSTERETIC_DEFAULT, build_basis, effective_hysteretic, modal_core, reduced_modal
from .._elements.journal_bearing import check_supports_here


class CampbellResults(eqx.Module):
    """Modal results over speeds (leading axis = speed).

    - `speeds`: (n_speeds,) rad/s.
    - `wd`, `wn`, `log_dec`, `damping_ratio`: (n_speeds, num_modes), sorted by
      ``wd`` at each speed.
    - `whirl`: (n_speeds, num_modes) int (+1 forward, -1 backward, 0 mixed).
    - `order`: (n_speeds, num_modes) int; ``wd[s, order[s, j]]`` follows mode
      ``j`` of the first speed through the sweep (MAC tracking).
    - `mac`: (n_speeds, num_modes) MAC of each tracked mode with itself at the
      previous speed (1 = unchanged shape).
    - `error`: (n_speeds, num_modes) estimated relative eigenvalue error against the full
      model (0 for the full model; see `ModalResults.error`).
    - `result`: `RESULTS.successful`, or `RESULTS.reduction_inaccurate` where a valid mode
      at some speed has an `error` above `ModalReduction.rtol` (a mode outside the basis, or
      a speed far from the reference speed it was built at).
    """

    speeds: Array
    wd: Array
    wn: Array
    log_dec: Array
    damping_ratio: Array
    whirl: Array
    order: Array
    mac: Array
    error: Array
    result: RESULTS

    def tracked(self, field="wd"):
        """``field`` reordered so that column ``j`` follows one mode over speed."""
        values = getattr(self, field)
        return jnp.take_along_axis(values, self.order, axis=1)


def mac_matrix(a, b):
    """Modal assurance criterion between complex shapes ``a`` (m, n) and ``b`` (k, n)."""
    num = jnp.abs(jnp.conj(a) @ b.T) ** 2
    return num / (jnp.sum(jnp.abs(a) ** 2, -1)[:, None] * jnp.sum(jnp.abs(b) ** 2, -1)[None, :])


def _greedy_assign(mac):
    """Assign each previous mode (row) a distinct current mode (column), highest MAC first."""
    m = mac.shape[0]

    def body(_, carry):
        mac_left, assign, value = carry
        flat = jnp.argmax(mac_left)
        i, j = flat // m, flat % m
        assign = assign.at[i].set(j)
        value = value.at[i].set(mac_left[i, j])
        mac_left = mac_left.at[i, :].set(-1.0).at[:, j].set(-1.0)
        return mac_left, assign, value

    init = (mac, jnp.zeros(m, int), jnp.zeros(m))
    _, assign, value = jax.lax.fori_loop(0, m, body, init)
    return assign, value


def campbell(rotor, speeds, num_modes=12, hysteretic=HYSTERETIC_DEFAULT, reduction="auto") -> CampbellResults:
    """Modal analysis at every speed of `speeds` (rad/s) at once.

    All speeds are solved in one vectorised call (`jax.vmap`); each mode is
    then followed from speed to speed by the modal assurance criterion of its
    complex shape (greedy assignment, highest MAC first), so crossing and
    veering modes keep their identity (`CampbellResults.tracked`).

    **Arguments:** `rotor`; `speeds` (n_speeds,) rad/s, finite, non-empty;
    `num_modes` (static, as in `modal`); `hysteretic` as in `modal` (default
    ``"rotating_frame"``, the package's policy: ``rotorjax._analysis.modal``);
    `reduction` as in `modal` (a `ModalReduction` builds one basis, at the middle of
    `speeds`, and solves every speed on it; it keeps the supports' attachment directions whose
    coupling exceeds `ModalReduction.coupling_tol`, chosen before the program runs:
    ``rotorjax._analysis.reduction``, "Coupled attachments"). Compiled once per rotor structure, number
    of speeds, `num_modes`, policy and reduction.

    **Raises:** `ValueError` for bad `speeds`, `num_modes` or `hysteretic`.
    """
    check_speeds(speeds, "campbell")
    check_num_modes(num_modes, rotor, "campbell")
    hysteretic = effective_hysteretic(rotor, hysteretic, "campbell")
    reduction = _reduction.resolve(reduction, rotor, "campbell")
    rotor = check_supports_here(rotor, speeds, "campbell")
    reduction, prebuilt = _reduction.resolve_attachments(reduction, rotor, speeds, num_modes, "campbell")
    return _campbell_jit(rotor, jnp.asarray(speeds, dtype=float), num_modes, hysteretic, reduction, prebuilt)


@compiled
def _campbell_jit(rotor, speeds, num_modes, hysteretic, reduction=None, prebuilt=None):
    if reduction is None:
        res = jax.vmap(lambda s: modal_core(rotor, s, num_modes, hysteretic))(speeds)
    else:
        model = build_basis(rotor, reference_speed(speeds), num_modes, reduction, prebuilt=prebuilt)
        res = jax.vmap(lambda s: reduced_modal(model, rotor, s, num_modes, hysteretic, reduction.rtol))(speeds)
    order, mac = _track(res.mode_shapes)
    result = RESULTS.where(jnp.any(res.result != RESULTS.successful), RESULTS.reduction_inaccurate,
                           RESULTS.successful)
    return CampbellResults(speeds=speeds, wd=res.wd, wn=res.wn, log_dec=res.log_dec,
                           damping_ratio=res.damping_ratio, whirl=res.whirl, order=order, mac=mac,
                           error=res.error, result=result)


def reference_speed(speeds):
    """The speed a sweep's basis is built at: the middle of the range (rad/s)."""
    speeds = jax.lax.stop_gradient(speeds)
    return 0.5 * (jnp.min(speeds) + jnp.max(speeds))


def _track(shapes):
    """MAC tracking of (n_speeds, num_modes, ndof) shapes: (order, mac), both (n_speeds, num_modes).

    Greedy assignment only permutes rows along with the modes' previous
    positions, so each speed is matched against the untracked previous speed
    (all speeds at once) and the permutations are composed afterwards: mode
    ``j`` sits at ``order[s, j] = assign[s, order[s - 1, j]]``.
    """
    previous = jnp.concatenate([shapes[:1], shapes[:-1]])
    assign, value = jax.vmap(_greedy_assign)(jax.vmap(mac_matrix)(previous, shapes))

    def compose(order, step):
        a, v = step
        return a[order], (a[order], v[order])

    _, (order, mac) = jax.lax.scan(compose, jnp.arange(shapes.shape[1]), (assign, value))
    return order, mac
