"""The public API as a user calls it: first call (compile) and warm call, fresh processes, ROSS alongside.

Run: ``.venv/bin/python benchmarks/bench_api.py [--quick] [--full] [--skip-paper] [--json FILE]``
(CPU). ``--quick`` runs only the ``rotor_example`` child (about a minute); the default run,
everything but the full paper, is meant to take ~6-8 minutes once the persistent cache works; ``--full``
adds the full ``rotorjax paper`` run (target <= 10 min).

Every analysis is the public function called plainly, exactly as a user writes it: Python
floats and NumPy arrays, no ``eqx.filter_jit`` wrapper, no ``jnp.asarray`` by the benchmark,
no performance environment variables (``OPENBLAS_NUM_THREADS`` and the like are inherited
untouched and printed if set). Its per-call set-up is therefore part of every timing.

Each measurement runs in a fresh child process (``bench_api.py --child CASE``, which prints
one JSON line). The persistent compilation cache is isolated through rotorjax's documented
switch: every child gets ``ROTORJAX_CACHE_DIR=<a fresh tempfile.mkdtemp()>`` for its
*empty-cache* run, then a second fresh process with the *same* directory for its
*warm-cache* run (first calls only). ``JAX_COMPILATION_CACHE_DIR`` is removed from the
children's environment (rotorjax defers to a JAX cache directory the user has already set,
which would defeat the isolation). Before the cache exists the variable is simply ignored
and the two runs compile alike.

Children (each run twice, empty then warm cache):

1. ``linear``: ``rj.examples.rotor_example()`` against ROSS 2.3 ``ross.rotor_example()``
   (the same rotor; 28 vs 42 DOF): ``modal(ex, 500.0, num_modes=12)`` vs ``run_modal``;
   ``campbell(ex, np.linspace(0, 1000, 30))`` vs ``run_campbell``;
   ``unbalance_response(ex, np.linspace(0, 1000, 200), node=2, magnitude=1e-3)`` vs
   ``run_unbalance_response``; ``critical_speeds(ex, 3)`` (ROSS ``run_critical_speed()``
   shown, not like for like: it solves wn and wd of 6 modes to rtol 5e-3); linear
   ``time_response(ex, 500.0, n * 1e-4, 1e-4, [Unbalance(3, 1e-3)])`` vs ROSS
   ``run_time_response(method="newmark")`` with the same forward unbalance force, per step
   (``--steps`` 20000 vs ``--ross-steps`` 2000, as ``bench_pdim.py`` part 2). Warm times:
   rotorjax and ROSS alternately, one call each per round, min over ``--rounds``; ROSS's
   memoised ``run_modal`` and frequency response are cleared before every ROSS call (untimed).
2. ``turbopump``, in this order: ``onset_speed(tp, unb, (2500.0, 12000.0))`` on
   ``tp = turbopump(6.5e7, seal=True)``; ``jax.grad`` of ``onset_speed(...).speed`` with
   respect to the support stiffness; ``critical_speeds(turbopump(6.5e7, seal=True), 3)``.
3. ``nonlinear``: ``stability_threshold`` (turbopump without seal), ``periodic_response``
   and ``floquet`` at 4000 rad/s, and ``time_response`` of the turbopump with its seal
   (4000 rad/s, 20 periods, dt = T/64), no targets.
4. ``floquet_map``: the Floquet w_s map of README "Large studies" over ``--map-designs`` designs
   (support stiffness x seal length, each bracketed at 0.7-1.6 x its linear threshold, 32 steps a
   period): ``rj.sweep`` of ``onset_speed`` on one device in chunks of ``--map-chunk`` (8; on a
   CPU one chunk per core runs at once) against the loop of the same call, alternately, min over
   ``--heavy-rounds``; target >= 2.5x (issue 26, item 4).

Then ``rotorjax onset MODEL --unbalance 3:1e-5:0 --range 3000 9000`` (the README's command) on
the turbopump's model file (``rotorjax export-example``) twice,
one new cache: the second run is what a user re-running the command gets (target <= 5 s). Then
``rotorjax paper --quick --out DIR --json DIR/paper.json`` as a subprocess, empty then
warm cache (``--skip-paper`` skips it), and with ``--full`` ``rotorjax paper --out DIR`` with
an empty cache. A first call's time covers the call alone: the rotor is built before it and
timed as its own row, except where the target's expression builds the rotor inside the call
(``critical_speeds(turbopump(...))``, the gradient).
"""

import argparse
import importlib.metadata
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MARK = "@@bench_api "
CACHE_ENV = "ROTORJAX_CACHE_DIR"
PERF_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "XLA_FLAGS",
            "JAX_PLATFORMS", "JAX_ENABLE_X64", "TF_CPP_MIN_LOG_LEVEL")

ONSET_RANGE = (2500.0, 12000.0)
LIN_SPEED, LIN_DT = 500.0, 1e-4
NL_SPEED, NL_STEPS_PER_PERIOD, NL_PERIODS = 4000.0, 64, 20
NEWTON_FALLBACK = dict(rtol=1e-12, atol=1.5e-16, max_iter=30)  # the stepper's fields: rj.PDIM(**NEWTON_FALLBACK)


# --------------------------------------------------------------------------- child side

def _now():
    return time.perf_counter()


def _record(out, name, fn, block, first_only, rounds, note=None):
    """Time `fn()` once (its first call) and, unless `first_only`, its warm minimum over `rounds`."""
    entry = out.setdefault(name, {})
    if note:
        entry["note"] = note
    try:
        t0 = _now()
        value = block(fn())
        entry["first"] = _now() - t0
    except Exception as exc:  # report and go on: one broken analysis must not hide the rest
        entry["error"] = f"{type(exc).__name__}: {exc}"[:500]
        return None
    if not first_only:
        warm = []
        for _ in range(rounds):
            t0 = _now()
            block(fn())
            warm.append(_now() - t0)
        entry["warm"] = min(warm)
        entry["warm_all"] = warm
    return value


def _cache_in_use():
    import jax

    return jax.config.jax_compilation_cache_dir or None


def _import_rotorjax(res):
    t0 = _now()
    import jax
    import numpy as np

    import rotorjax as rj
    res["import rotorjax"] = {"first": _now() - t0}
    res["_cache_in_use"] = _cache_in_use()
    return jax, np, rj


def _silenced_import_ross():
    """ROSS prints REFPROP warnings on import (some from C): keep them off stdout."""
    import warnings

    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        os.dup2(null.fileno(), 2)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                import ross
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
    return ross


def child_linear(args):
    res = {}
    jax, np, rj = _import_rotorjax(res)
    block = jax.block_until_ready

    t0 = _now()
    ex = rj.examples.rotor_example()
    ub = [rj.Unbalance(3, 1e-3)]
    res["rotor_example() build"] = {"first": _now() - t0}
    n = args.steps
    ours = {
        "modal": lambda: rj.modal(ex, 500.0, num_modes=12),
        "campbell": lambda: rj.campbell(ex, np.linspace(0, 1000, 30)),
        "unbalance_response": lambda: rj.unbalance_response(ex, np.linspace(0, 1000, 200), node=2,
                                                            magnitude=1e-3),
        "critical_speeds": lambda: rj.critical_speeds(ex, 3),
        "time_response linear": lambda: rj.time_response(ex, LIN_SPEED, n * LIN_DT, LIN_DT, ub),
    }
    for name, fn in ours.items():  # first calls, in order, before ROSS is even imported
        _record(res, name, fn, block, True, 0)
    res["time_response linear"]["steps"] = n
    crit = res.get("critical_speeds", {})
    if "error" not in crit:
        crit["value"] = [float(w) for w in rj.critical_speeds(ex, 3).speed]
    if args.first_only:
        return res

    import warnings
    import contextlib
    import io

    rs = _silenced_import_ross()
    rrotor = rs.rotor_example()

    def clear():
        rrotor.run_modal.cache_clear()
        rrotor._run_freq_response.cache_clear()

    m = args.ross_steps
    t = np.arange(m + 1) * LIN_DT
    F = np.zeros((len(t), rrotor.ndof))
    a = 1e-3 * LIN_SPEED**2  # the same forward unbalance force as rotorjax's Unbalance(3, 1e-3)
    F[:, rrotor.number_dof * 3 + 0] = a * np.cos(LIN_SPEED * t)
    F[:, rrotor.number_dof * 3 + 1] = a * np.sin(LIN_SPEED * t)
    camp_speeds, unb_speeds = np.linspace(0, 1000, 30), np.linspace(0, 1000, 200)

    def quiet(fn):
        def run():
            with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
                warnings.simplefilter("ignore")
                return fn()
        return run

    theirs = {
        "modal": quiet(lambda: rrotor.run_modal(speed=500.0, num_modes=12)),
        "campbell": quiet(lambda: rrotor.run_campbell(camp_speeds)),
        "unbalance_response": quiet(lambda: rrotor.run_unbalance_response(2, 1e-3, 0.0, unb_speeds)),
        "critical_speeds": quiet(lambda: rrotor.run_critical_speed()),
        "time_response linear": quiet(lambda: rrotor.run_time_response(LIN_SPEED, F, t,
                                                                       method="newmark")),
    }
    ross = {}
    for name, fn in theirs.items():
        clear()
        t0 = _now()
        try:
            fn()
            ross[name] = {"first": _now() - t0, "warm_all": []}
        except Exception as exc:
            ross[name] = {"error": f"{type(exc).__name__}: {exc}"[:500]}
    res["time_response linear"]["ross_steps"] = m
    mine = {name: [] for name in ours if "error" not in res[name]}
    for _ in range(args.rounds):  # alternately, so that load from other jobs falls on both alike
        for name in ours:
            if name in mine:
                t0 = _now()
                block(ours[name]())
                mine[name].append(_now() - t0)
            if "error" not in ross[name]:
                clear()
                t0 = _now()
                theirs[name]()
                ross[name]["warm_all"].append(_now() - t0)
    for name, warm in mine.items():
        res[name]["warm"], res[name]["warm_all"] = min(warm), warm
    for name, r in ross.items():
        if r.get("warm_all"):
            r["warm"] = min(r["warm_all"])
        res.setdefault(name, {})["ross"] = r
    res["_ross_version"] = rs.__version__
    return res


def child_turbopump(args):
    res = {}
    jax, np, rj = _import_rotorjax(res)

    def block(x):
        return jax.block_until_ready(x)

    t0 = _now()
    rotor = rj.examples.turbopump(6.5e7, seal=True)
    unb = rj.examples.turbopump_unbalance()
    res["turbopump build"] = {"first": _now() - t0}
    r = args.heavy_rounds
    fo = args.first_only
    onset = _record(res, "onset_speed", lambda: rj.onset_speed(rotor, unb, (2500.0, 12000.0)),
                    block, fo, r)
    if onset is not None:
        res["onset_speed"]["value"] = float(onset.speed)
    grad = _record(res, "grad onset_speed", lambda: jax.grad(
        lambda k: rj.onset_speed(rj.examples.turbopump(k, seal=True), unb, (2500.0, 12000.0),
                                 throw=False).speed)(6.5e7), block, fo, r)
    if grad is not None:
        res["grad onset_speed"]["value"] = float(grad)
    crit = _record(res, "critical_speeds turbopump",
                   lambda: rj.critical_speeds(rj.examples.turbopump(6.5e7, seal=True), 3),
                   block, fo, max(r, args.rounds))
    if crit is not None:
        res["critical_speeds turbopump"]["value"] = [float(w) for w in crit.speed]
    return res


def child_nonlinear(args):
    res = {}
    jax, np, rj = _import_rotorjax(res)
    block = jax.block_until_ready
    t0 = _now()
    tp = rj.examples.turbopump(6.5e7)
    tps = rj.examples.turbopump(6.5e7, seal=True)
    unb = rj.examples.turbopump_unbalance()
    res["turbopump build"] = {"first": _now() - t0}
    r, fo = args.heavy_rounds, args.first_only
    st = _record(res, "stability_threshold",
                 lambda: rj.stability_threshold(tp, (10.0, 5000.0), throw=False), block, fo, r)
    if st is not None:
        res["stability_threshold"]["value"] = float(st.speed)
    per = _record(res, "periodic_response", lambda: rj.periodic_response(tps, 4000.0, unb),
                  block, fo, r)
    if per is not None:
        res["periodic_response"]["value"] = float(abs(per.multipliers[0]))
        flo = _record(res, "floquet", lambda: rj.floquet(per, tps), block, fo, max(r, args.rounds))
        if flo is not None:
            res["floquet"]["value"] = float(flo.modulus)
    dt = 2 * np.pi / NL_SPEED / NL_STEPS_PER_PERIOD
    t_end = NL_PERIODS * NL_STEPS_PER_PERIOD * dt
    kwargs, notes = {}, []

    def seal_run():  # default Newton tolerances if the API has them, else the documented ones
        try:
            return rj.time_response(tps, NL_SPEED, t_end, dt, unb, **kwargs)
        except ValueError as exc:  # raised by the argument check, before anything compiles
            if kwargs or "newton" not in str(exc).lower():
                raise
            kwargs.update(solver=rj.PDIM(**NEWTON_FALLBACK))
            notes.append("PDIM(rtol, atol, max_iter) passed explicitly: the call without them "
                         "raises")
            return rj.time_response(tps, NL_SPEED, t_end, dt, unb, **kwargs)

    _record(res, "time_response seal", seal_run, block, fo, max(r, args.rounds))
    if notes:
        res["time_response seal"]["note"] = notes[0]
    return res


def child_floquet_map(args):
    """The Floquet w_s map (README, "Large studies"; `benchmarks/design_maps.py`'s formulation): the
    turbopump with its seal over `--map-designs` designs (support stiffness x seal length), each
    bracketed around its own linear threshold, 32 steps a period, by `rj.sweep` on one device in
    chunks of `--map-chunk` (on a CPU one chunk per core runs at once), against the loop of the same
    `onset_speed` call."""
    res = {}
    jax, np, rj = _import_rotorjax(res)
    n = args.map_designs
    settings = rj.ShootingSettings(steps_per_period=32)
    unb = rj.examples.turbopump_unbalance()
    designs = dict(k=np.geomspace(1e7, 7e7, n), L=np.linspace(0.01, 0.04, n)[np.random.default_rng(0).permutation(n)])

    def rotor(k, L):
        return rj.examples.turbopump(k, seal=True, seal_length=L)

    designs["lin"] = np.array([float(rj.stability_threshold(rotor(k, L), (500.0, 20000.0)).speed)
                               for k, L in zip(designs["k"], designs["L"])])

    def onset(d):
        return rj.onset_speed(rotor(d["k"], d["L"]), unb, (0.7 * d["lin"], 1.6 * d["lin"]), n_bracket=4,
                              settings=settings, throw=False)

    one = [{name: v[i] for name, v in designs.items()} for i in range(n)]
    chunk = args.map_chunk
    entry = res.setdefault("floquet map", {"designs": n, "chunk_size": chunk})
    try:
        t0 = _now()
        jax.block_until_ready(onset(one[0]))
        loop_first = _now() - t0
        t0 = _now()
        rj.sweep(onset, designs, chunk_size=chunk, progress=False)
        entry["first"] = _now() - t0
        if args.first_only:
            return res
        loop, vmapped = [], []
        for _ in range(args.heavy_rounds):
            t0 = _now()
            singles = [jax.block_until_ready(onset(d)) for d in one]
            loop.append(_now() - t0)
            t0 = _now()
            batch = rj.sweep(onset, designs, chunk_size=chunk, progress=False)
            vmapped.append(_now() - t0)
        entry.update(warm=min(vmapped), warm_all=vmapped, workers=batch.stats["workers"],
                     baseline=dict(name="loop", warm=min(loop), warm_all=loop, first=loop_first))
        ref = np.array([float(s.speed) for s in singles])
        same = np.array([bool(s.success) for s in singles]) == np.asarray(batch.success)
        ok = np.asarray(batch.success)
        entry["value"] = dict(max_rel_diff=float(np.max(np.abs(np.asarray(batch.values.speed)[ok] / ref[ok] - 1)))
                              if ok.any() else None, failed=int((~ok).sum()), same_status=bool(same.all()))
    except Exception as exc:
        entry["error"] = f"{type(exc).__name__}: {exc}"[:500]
    return res


CHILDREN = {"linear": child_linear, "turbopump": child_turbopump, "nonlinear": child_nonlinear,
            "floquet_map": child_floquet_map}


def run_child(args):
    res = CHILDREN[args.child](args)
    print(MARK + json.dumps(res), flush=True)


# --------------------------------------------------------------------------- parent side

def _fmt(s):
    if s is None or (isinstance(s, float) and math.isnan(s)):
        return "-"
    if s < 1e-3:
        return f"{s * 1e6:.2f} us"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def _dir_size(path):
    files, size = 0, 0
    for root, _, names in os.walk(path):
        for n in names:
            files += 1
            try:
                size += os.path.getsize(os.path.join(root, n))
            except OSError:
                pass
    return files, size


def _child_env(cache_dir):
    env = dict(os.environ)
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    env[CACHE_ENV] = cache_dir
    return env


def _tail(path, n=25):
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    keep = [ln for ln in lines if "cpu_aot_loader" not in ln]  # XLA's AOT feature-mismatch spam
    return "\n".join(keep[-n:])


def spawn_child(case, cache_dir, first_only, args, logdir):
    cmd = [sys.executable, os.path.abspath(__file__), "--child", case, "--rounds", str(args.rounds),
           "--heavy-rounds", str(args.heavy_rounds), "--steps", str(args.steps),
           "--ross-steps", str(args.ross_steps), "--map-designs", str(args.map_designs),
           "--map-chunk", str(args.map_chunk)]
    if first_only:
        cmd.append("--first-only")
    tag = f"{case}-{'warm' if first_only else 'empty'}"
    err_path = Path(logdir) / f"{tag}.stderr"
    print(f"[bench_api] child {case}, {'warm' if first_only else 'empty'} cache ...", file=sys.stderr,
          flush=True)
    t0 = _now()
    with open(err_path, "w") as err:
        try:
            proc = subprocess.run(cmd, env=_child_env(cache_dir), stdout=subprocess.PIPE,
                                  stderr=err, text=True, timeout=args.child_timeout)
            stdout, rc = proc.stdout, proc.returncode
        except subprocess.TimeoutExpired as exc:
            stdout, rc = exc.stdout or "", "timeout"
            if isinstance(stdout, bytes):
                stdout = stdout.decode(errors="replace")
    wall = _now() - t0
    res = None
    for line in stdout.splitlines():
        if line.startswith(MARK):
            res = json.loads(line[len(MARK):])
    files, size = _dir_size(cache_dir)
    info = {"rc": rc, "wall": wall, "cache_files": files, "cache_bytes": size}
    if res is None:
        info["error"] = f"child {tag} failed (rc {rc}); stderr tail:\n{_tail(err_path)}"
        print(info["error"], file=sys.stderr, flush=True)
        res = {}
    print(f"[bench_api] child {tag}: {wall:.1f} s, cache {files} files, {size / 1e6:.1f} MB",
          file=sys.stderr, flush=True)
    return res, info


def _rotorjax_cmd():
    exe = Path(sys.executable).with_name("rotorjax")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("rotorjax")
    return [found] if found else [sys.executable, "-m", "rotorjax"]


def run_onset_cli(cache_dir, timeout, logdir):
    """``rotorjax onset MODEL`` twice on the turbopump's model file, one cache: (first, second)."""
    out = tempfile.mkdtemp(prefix="bench_api_onset_")
    model = os.path.join(out, "turbopump.toml")
    subprocess.run(_rotorjax_cmd() + ["export-example", "turbopump", model], env=_child_env(cache_dir),
                   check=True, capture_output=True)
    runs = []
    for tag in ("first", "second"):
        cmd = _rotorjax_cmd() + ["onset", model, "--unbalance", "3:1e-5:0", "--range", "3000", "9000",
                                 "--out", os.path.join(out, tag)]
        err_path = Path(logdir) / f"onset-cli-{tag}.stderr"
        print(f"[bench_api] {' '.join(cmd)} ({tag}) ...", file=sys.stderr, flush=True)
        t0 = _now()
        with open(err_path, "w") as err:
            try:
                rc = subprocess.run(cmd, env=_child_env(cache_dir), stdout=subprocess.DEVNULL,
                                    stderr=err, timeout=timeout).returncode
            except subprocess.TimeoutExpired:
                rc = "timeout"
        info = {"cmd": cmd, "rc": rc, "wall": _now() - t0}
        if rc != 0:
            info["error"] = f"rotorjax onset ({tag}) failed (rc {rc}); stderr tail:\n{_tail(err_path)}"
        print(f"[bench_api] onset CLI {tag}: {info['wall']:.1f} s (rc {rc})", file=sys.stderr, flush=True)
        runs.append(info)
    shutil.rmtree(out, ignore_errors=True)
    return runs


def run_paper(quick, cache_dir, timeout, logdir, tag):
    out = tempfile.mkdtemp(prefix=f"bench_api_paper_{tag}_")
    cmd = _rotorjax_cmd() + ["paper"] + (["--quick"] if quick else []) + ["--out", out]
    if quick:
        cmd += ["--json", os.path.join(out, "paper.json")]
    err_path = Path(logdir) / f"paper-{tag}.stderr"
    print(f"[bench_api] {' '.join(cmd)} ({tag}) ...", file=sys.stderr, flush=True)
    t0 = _now()
    with open(err_path, "w") as err, open(Path(logdir) / f"paper-{tag}.stdout", "w") as so:
        try:
            rc = subprocess.run(cmd, env=_child_env(cache_dir), stdout=so, stderr=err,
                                timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            rc = "timeout"
    wall = _now() - t0
    info = {"cmd": cmd, "rc": rc, "wall": wall}
    if quick:
        info["json_written"] = os.path.exists(os.path.join(out, "paper.json"))
    if rc != 0 or (quick and not info["json_written"]):
        info["error"] = f"rotorjax paper ({tag}) failed (rc {rc}); stderr tail:\n{_tail(err_path)}"
        print(info["error"], file=sys.stderr, flush=True)
    files, size = _dir_size(cache_dir)
    info.update(cache_files=files, cache_bytes=size)
    print(f"[bench_api] paper {tag}: {wall:.1f} s (rc {rc})", file=sys.stderr, flush=True)
    shutil.rmtree(out, ignore_errors=True)
    return info


# Rows of the final table: (label, child, key in the child's result, per-step divisor key, targets).
# A target is (column, op, value, text): column "first" / "cached" (s), "warm" (s), "ratio" (x).
ROWS = [
    ("import rotorjax", "linear", "import rotorjax", None, []),
    ("modal(ex, 500.0, num_modes=12)", "linear", "modal", None,
     [("cached", "<=", 0.3, "warm cache<=0.3s"), ("ratio", ">=", 10.0, ">=10x ROSS")]),
    ("campbell(ex, 30 speeds)", "linear", "campbell", None,
     [("cached", "<=", 0.3, "warm cache<=0.3s"), ("ratio", ">=", 30.0, ">=30x ROSS")]),
    ("unbalance_response(ex, 200 speeds)", "linear", "unbalance_response", None,
     [("cached", "<=", 0.3, "warm cache<=0.3s"), ("ratio", ">=", 30.0, ">=30x ROSS")]),
    ("critical_speeds(ex, 3) [ROSS*]", "linear", "critical_speeds", None,
     [("cached", "<=", 0.5, "warm cache<=0.5s"), ("warm", "<=", 0.050, "warm<=50ms")]),
    ("time_response(ex) linear [warm: per step]", "linear", "time_response linear", "steps",
     [("ratio", ">=", 40.0, ">=40x ROSS/step")]),
    ("turbopump(6.5e7, seal=True) build", "turbopump", "turbopump build", None, []),
    ("onset_speed(tp_seal, unb, (2500, 12000))", "turbopump", "onset_speed", None,
     [("first", "<=", 5.0, "empty<=5s"), ("cached", "<=", 1.0, "warm cache<=1s")]),
    ("grad k -> onset_speed(...).speed", "turbopump", "grad onset_speed", None,
     [("first", "<=", 10.0, "empty<=10s more"), ("cached", "<=", 2.0, "warm cache<=2s")]),
    ("critical_speeds(turbopump(6.5e7, seal=True), 3)", "turbopump", "critical_speeds turbopump",
     None, [("first", "<=", 5.0, "empty<=5s"), ("cached", "<=", 0.5, "warm cache<=0.5s")]),
    ("stability_threshold(tp, (10, 5000))", "nonlinear", "stability_threshold", None, []),
    ("periodic_response(tp_seal, 4000.0, unb)", "nonlinear", "periodic_response", None, []),
    ("floquet(per, tp_seal)", "nonlinear", "floquet", None, []),
    ("time_response(tp_seal) 20 T, dt=T/64", "nonlinear", "time_response seal", None, []),
    ("Floquet w_s map, rj.sweep of onset_speed [loop*]", "floquet_map", "floquet map", None,
     [("ratio", ">=", 2.5, ">=2.5x its loop")]),
]


COLUMN_NAMES = {"first": "first call (empty cache)", "cached": "first call (warm cache)",
                "warm": "warm", "ratio": "ROSS warm / rotorjax warm"}


def _check(value, op, target):
    if value is None:
        return "MISS"
    return "PASS" if (value >= target if op == ">=" else value <= target) else "MISS"


def build_rows(results, papers):
    rows = []
    for label, child, key, per, targets in ROWS:
        if child not in results:
            continue
        empty, warm = results[child]
        e, w = empty.get(key, {}), warm.get(key, {})
        if not e and not w:
            continue
        ross = e.get("ross", e.get("baseline", {}))  # a row without ROSS: its own baseline
        div = e.get(per, 1) if per else 1
        rdiv = e.get("ross_steps", 1) if per else 1
        row = {"case": label, "first": e.get("first"), "cached": w.get("first"),
               "warm": e["warm"] / div if "warm" in e else None,
               "ross_warm": ross["warm"] / rdiv if "warm" in ross else None,
               "ross_first": ross.get("first"), "error": e.get("error") or w.get("error"),
               "note": e.get("note") or w.get("note"), "value": e.get("value", w.get("value"))}
        row["ratio"] = (row["ross_warm"] / row["warm"]
                        if row["ross_warm"] is not None and row["warm"] else None)
        row["targets"] = [dict(column=c, op=op, target=t, text=txt, value=row[c],
                               verdict=_check(row[c], op, t)) for c, op, t, txt in targets]
        rows.append(row)
    if "onset-cli" in papers:
        first, second = papers["onset-cli"]
        ok = first.get("error") is None and second.get("error") is None
        row = {"case": "rotorjax onset MODEL (process; empty, then again)",
               "first": first["wall"] if ok else None, "cached": second["wall"] if ok else None,
               "warm": None, "ross_warm": None, "ratio": None,
               "error": first.get("error") or second.get("error"), "note": None, "value": None}
        row["targets"] = [dict(column="cached", op="<=", target=5.0, text="second run<=5s",
                               value=row["cached"], verdict=_check(row["cached"], "<=", 5.0))]
        rows.append(row)
    for tag, label, target in (("quick-empty", "rotorjax paper --quick (process)", 90.0),
                               ("full-empty", "rotorjax paper (full, process)", 600.0)):
        if tag not in papers:
            continue
        p = papers[tag]
        ok = p.get("error") is None
        first = p["wall"] if ok else None
        row = {"case": label, "first": first, "cached": None, "warm": None, "ross_warm": None,
               "ratio": None, "error": p.get("error"), "note": None, "value": None}
        targets = [("first", target, f"empty<={target:.0f}s")]
        if tag == "quick-empty" and "quick-warm" in papers:
            q = papers["quick-warm"]
            row["cached"] = q["wall"] if q.get("error") is None else None
            row["error"] = row["error"] or q.get("error")
            targets.append(("cached", 30.0, "warm cache<=30s"))
        row["targets"] = [dict(column=c, op="<=", target=t, text=txt, value=row[c],
                               verdict=_check(row[c], "<=", t)) for c, t, txt in targets]
        rows.append(row)
    return rows


def _version(dist):
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def print_table(rows, header):
    cols = ("case", "first call (empty cache)", "first call (warm cache)", "warm", "ROSS warm",
            "ratio", "target", "PASS/MISS")
    cells = []
    for r in rows:
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.1f}x"
        tgt = ", ".join(t["text"] for t in r["targets"]) or "-"
        verdict = " ".join(t["verdict"] for t in r["targets"]) or "-"
        if r.get("error"):
            verdict += " (ERROR)"
        cells.append((r["case"], _fmt(r["first"]), _fmt(r["cached"]), _fmt(r["warm"]),
                      _fmt(r["ross_warm"]), ratio, tgt, verdict))
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    print(header)
    line = " | ".join(c.ljust(widths[i]) if i == 0 else c.rjust(widths[i]) for i, c in enumerate(cols))
    print(line)
    print("-" * len(line))
    for row in cells:
        print(" | ".join(c.ljust(widths[i]) if i == 0 else c.rjust(widths[i])
                         for i, c in enumerate(row)))


def run_parent(args):
    logdir = tempfile.mkdtemp(prefix="bench_api_logs_")
    load0 = os.getloadavg()
    t_start = _now()
    children = ["linear"] if args.quick else ["linear", "turbopump", "nonlinear", "floquet_map"]
    results, infos, caches = {}, {}, {}
    for case in children:
        cache = tempfile.mkdtemp(prefix=f"bench_api_cache_{case}_")
        caches[case] = cache
        empty, i_empty = spawn_child(case, cache, False, args, logdir)
        warm, i_warm = spawn_child(case, cache, True, args, logdir)
        results[case], infos[case] = (empty, warm), {"empty": i_empty, "warm": i_warm}
    papers = {}
    if not args.quick:
        cache = tempfile.mkdtemp(prefix="bench_api_cache_onset_")
        caches["onset-cli"] = cache
        papers["onset-cli"] = run_onset_cli(cache, args.paper_timeout, logdir)
    if not (args.quick or args.skip_paper):
        cache = tempfile.mkdtemp(prefix="bench_api_cache_paper_")
        caches["paper"] = cache
        papers["quick-empty"] = run_paper(True, cache, args.paper_timeout, logdir, "quick-empty")
        papers["quick-warm"] = run_paper(True, cache, args.paper_timeout, logdir, "quick-warm")
        if args.full:
            cache = tempfile.mkdtemp(prefix="bench_api_cache_paperfull_")
            caches["paper-full"] = cache
            papers["full-empty"] = run_paper(False, cache, args.full_timeout, logdir, "full-empty")
    total = _now() - t_start
    load1 = os.getloadavg()

    rows = build_rows(results, papers)
    ross_v = next((e.get("_ross_version") for e, _ in results.values() if e.get("_ross_version")),
                  _version("ross-rotordynamics"))
    nproc = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    perf_env = {k: os.environ[k] for k in PERF_ENV if k in os.environ}
    header = (f"rotorjax {_version('rotorjax')} | jax {_version('jax')} | jaxlib {_version('jaxlib')} "
              f"| ROSS {ross_v} | python {sys.version.split()[0]} | nproc {nproc} | load "
              f"{load0[0]:.1f} -> {load1[0]:.1f} | total {total:.0f} s\n"
              f"environment: {perf_env or 'no performance variables set'}"
              + (" (JAX_COMPILATION_CACHE_DIR removed for the children)"
                 if "JAX_COMPILATION_CACHE_DIR" in os.environ else "") + "\n"
              f"warm = min of {args.rounds} rounds (nonlinear/turbopump analyses: "
              f"{args.heavy_rounds}); ROSS and rotorjax alternate per round; ratio = ROSS warm / "
              f"rotorjax warm; 'warm cache' = a second fresh process on the same "
              f"{CACHE_ENV}\n")
    print()
    print_table(rows, header)

    print("\nTargets:")
    n_pass = n_all = 0
    for r in rows:
        for t in r["targets"]:
            n_all += 1
            n_pass += t["verdict"] == "PASS"
            v = t["value"]
            shown = "-" if v is None else (f"{v:.1f}x" if t["column"] == "ratio" else _fmt(v))
            goal = f"{t['target']:g}x" if t["column"] == "ratio" else _fmt(t["target"])
            print(f"  {t['verdict']}  {r['case']}: {COLUMN_NAMES[t['column']]} {shown} "
                  f"(target {t['op']} {goal})")
    print(f"  {n_pass}/{n_all} targets met")

    print("\nProcesses (wall time incl. interpreter start and imports; cache after the run):")
    for case, info in infos.items():
        used = [results[case][j].get("_cache_in_use") for j in (0, 1)]
        for j, which in enumerate(("empty", "warm")):
            i = info[which]
            print(f"  {case:<10} {which:<5} cache: {i['wall']:7.1f} s, rc {i['rc']}, cache "
                  f"{i['cache_files']} files {i['cache_bytes'] / 1e6:.1f} MB, jax cache dir in use: "
                  f"{'yes' if used[j] else 'no'}")
    for tag, p in papers.items():
        if tag == "onset-cli":
            for which, q in zip(("first", "second"), p):
                print(f"  onset CLI {which:<6}: {q['wall']:7.1f} s, rc {q['rc']}")
            continue
        print(f"  paper {tag:<11}: {p['wall']:7.1f} s, rc {p['rc']}, cache {p['cache_files']} files "
              f"{p['cache_bytes'] / 1e6:.1f} MB")
    notes = [(r["case"], r["note"]) for r in rows if r.get("note")]
    values = [(r["case"], r["value"]) for r in rows if r.get("value") is not None]
    for case, note in notes:
        print(f"  note: {case}: {note}")
    if values:
        print("Values (sanity): " + "; ".join(f"{c}: {v}" for c, v in values))
    errors = [(r["case"], r["error"]) for r in rows if r.get("error")]
    for case, err in errors:
        print(f"ERROR {case}: {err}")
    if any(r["case"].endswith("[loop*]") for r in rows):
        print("* the Floquet map: the ROSS column is the loop of the single onset_speed calls, the ratio "
              f"loop / rj.sweep (one device, chunks of {args.map_chunk}, one per core at once on a CPU); "
              "first call: the sweep's compile and run")
    if any(r["case"].endswith("[ROSS*]") for r in rows):
        print("* ROSS run_critical_speed(): wn and wd of 6 modes by secant steps to rtol 5e-3 "
              "(not like for like; no target on the ratio)")
    print(f"child logs (stderr): {logdir}")
    args.logdir = logdir

    if args.json:
        data = dict(versions=dict(rotorjax=_version("rotorjax"), jax=_version("jax"),
                                  jaxlib=_version("jaxlib"), ross=ross_v,
                                  python=sys.version.split()[0]),
                    nproc=nproc, loadavg=dict(start=load0, end=load1), total_s=total,
                    environment=perf_env, args=vars(args), rows=rows,
                    children={c: dict(empty=results[c][0], warm=results[c][1], process=infos[c])
                              for c in results},
                    paper=papers, targets_met=n_pass, targets_total=n_all)
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(data, indent=1, default=str))
        print(f"wrote {args.json}")
    if not args.keep_cache:
        for c in caches.values():
            shutil.rmtree(c, ignore_errors=True)
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="only the rotor_example child (trials)")
    p.add_argument("--full", action="store_true", help="also time the full `rotorjax paper`")
    p.add_argument("--skip-paper", action="store_true", help="skip the `rotorjax paper` runs")
    p.add_argument("--json", type=Path, default=None, help="write every number here")
    p.add_argument("--rounds", type=int, default=10, help="warm rounds of the fast analyses")
    p.add_argument("--heavy-rounds", type=int, default=2,
                   help="warm rounds of onset_speed, its gradient, shooting, stability_threshold")
    p.add_argument("--steps", type=int, default=20000, help="rotorjax linear time_response steps")
    p.add_argument("--ross-steps", type=int, default=2000, help="ROSS newmark steps")
    p.add_argument("--map-designs", type=int, default=16, help="designs of the Floquet w_s map")
    p.add_argument("--map-chunk", type=int, default=8, help="its rj.sweep chunk size")
    p.add_argument("--child-timeout", type=float, default=1200.0, help="s per child process")
    p.add_argument("--paper-timeout", type=float, default=900.0, help="s per `paper --quick` run")
    p.add_argument("--full-timeout", type=float, default=3600.0, help="s for the full paper run")
    p.add_argument("--keep-cache", action="store_true", help="keep the temporary cache folders")
    p.add_argument("--child", choices=sorted(CHILDREN), help=argparse.SUPPRESS)
    p.add_argument("--first-only", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        run_child(args)
        return 0
    return run_parent(args)


if __name__ == "__main__":
    sys.exit(main())
