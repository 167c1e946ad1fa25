"""Traced size of a compiled analysis, by source line: where its compile time goes.

    python benchmarks/trace_size.py threshold    # stability_threshold's core on the turbopump
    python benchmarks/trace_size.py modal        # the reduced modal core on ROSS's compressor (needs ross)

XLA's compile time follows the number of operations in the traced program closely, so a
program that compiles slowly is read here by where its operations come from: the innermost
three rotorjax frames of each operation, counted over the whole jaxpr (loop bodies, branches
and custom rules once each). 2026-12-21: a tabulated bearing's eight `jnp.interp` calls were
92 % of the reduced compressor modal program (now 6 240 operations); the turbopump threshold
went from 10 600 to 7 300 (one LU in the state matrix, the grid by lax.map, one Newton body), and
its largest single source is now the hysteretic shift's `jnp.linalg.solve` (modal.py, ~470).
"""

import collections
import sys
import warnings

import rotorjax as rj  # before jax: float64

import equinox as eqx
import jax


def _sub_jaxprs(eqn):
    for p in eqn.params.values():
        for q in p if isinstance(p, (tuple, list)) else (p,):
            if hasattr(q, "jaxpr") and hasattr(q.jaxpr, "eqns"):
                yield q.jaxpr
            elif hasattr(q, "eqns"):
                yield q


def count(jaxpr, by_source, by_primitive):
    """Operations of `jaxpr` and its sub-jaxprs, tallied into the two counters; returns the total."""
    total = 0
    for e in jaxpr.eqns:
        total += 1
        by_primitive[e.primitive.name] += 1
        tb = e.source_info.traceback
        frames = [f for f in (tb.frames if tb else []) if "/rotorjax/" in f.file_name]
        by_source[" < ".join(f"{f.file_name.split('rotorjax/')[-1]}:{f.line_num}" for f in frames[:3]) or "?"] += 1
        total += sum(count(j, by_source, by_primitive) for j in _sub_jaxprs(e))
    return total


def report(fn, *args, top=25):
    """Print the traced size of ``fn(*args)`` by source line and by primitive."""
    by_source, by_primitive = collections.Counter(), collections.Counter()
    total = count(jax.make_jaxpr(fn)(*args).jaxpr, by_source, by_primitive)
    print(f"{total} traced operations; primitives: {by_primitive.most_common(8)}")
    for where, n in by_source.most_common(top):
        print(f"{n:7d}  {where}")


def _threshold():
    from rotorjax._analysis.stability import _threshold_jit

    rotor = rj.examples.turbopump(6.5e7, seal=True)
    dyn, static = eqx.partition(rotor, eqx.is_array)
    core = _threshold_jit.__wrapped__
    report(lambda d, lo, hi: core(eqx.combine(d, static), lo, hi, 64, rotor.ndof, "rotating_frame", 60),
           dyn, 1000.0, 9000.0)


def _modal():
    import ross

    from rotorjax._analysis.modal import modal_core
    from rotorjax._analysis.reduction import resolve

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rotor = rj.from_ross(ross.compressor_example(), extrapolation="hold")
    reduction = resolve("auto", rotor, "modal")
    dyn, static = eqx.partition(rotor, eqx.is_array)
    report(lambda d, w: modal_core(eqx.combine(d, static), w, 8, "rotating_frame", reduction), dyn, 1101.0)


if __name__ == "__main__":
    {"threshold": _threshold, "modal": _modal}[sys.argv[1] if len(sys.argv) > 1 else "threshold"]()
