"""`rotorjax._studies.sweep.sweep`: chunked, sharded, resumable maps over designs (issue 14, item 3).

The sharded and multi-process runs need JAX set up before it starts (forced host devices,
`jax.distributed`), so they run this file as a script in subprocesses (the `__main__` block
below) and compare with the one-device result computed here. The per-design function is a
scalar Newton iteration that returns a `RESULTS` item (cheap to compile); one test maps
`rj.modal` of the example rotor over a bearing stiffness scale.
"""

import os
import socket
import subprocess
import sys
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax._studies.sweep import SweepResults, sweep

# Two forced host devices may split a chunk's lanes differently from one device; the
# lanes are independent, so the results agree to round-off (issue 14: "bit-identical or
# <= 1e-12"). A resumed sweep runs the same program on the same devices: bit-identical.
DEVICES_RTOL = 1e-12
# rj.modal batched by the sweep against one call per design: the vmapped eigen-solve is another
# XLA program than the single one (3e-12 apart on the example rotor's modes, relative).
MODAL_RTOL = 1e-10
SUBPROCESS_TIMEOUT_S = 180
N_DESIGNS, CHUNK = 11, 4  # three chunks, the last one padded (4 + 4 + 3)
SLOW_CHUNK_S = 0.4  # the kill test's function sleeps this long once per chunk


class Root(eqx.Module):
    """The square root of `a` by Newton from `x0`; `a < 0` does not converge."""

    x: jax.Array
    iterations: jax.Array
    result: rj.RESULTS


def newton_sqrt(design):
    a = design["a"]
    done = lambda c: (jnp.abs(c[0] ** 2 - a) <= 1e-12 * jnp.abs(a)) | (c[1] >= 50)
    x, k = jax.lax.while_loop(lambda c: ~done(c), lambda c: (0.5 * (c[0] + a / c[0]), c[1] + 1),
                              (design["x0"], 0))
    ok = jnp.abs(x**2 - a) <= 1e-12 * jnp.abs(a)
    return Root(x=x, iterations=k, result=rj.RESULTS.where(ok, rj.RESULTS.successful, rj.RESULTS.root_not_converged))


def _sleep(x):
    time.sleep(SLOW_CHUNK_S)
    return x


def slow_newton_sqrt(design):
    """`newton_sqrt` that takes `SLOW_CHUNK_S` per chunk (a host callback, once per batch)."""
    a = jax.pure_callback(_sleep, jax.ShapeDtypeStruct((), jnp.float64), design["a"], vmap_method="broadcast_all")
    return newton_sqrt({"a": a, "x0": design["x0"]})


def designs(n=N_DESIGNS):
    """`n` designs; the first two (a < 0) fail."""
    return {"a": np.linspace(-1.0, 5.0, n), "x0": np.linspace(1.0, 2.0, n)}


def _save(path, res):
    leaves = jax.tree_util.tree_leaves(res.values)
    np.savez(path, success=res.success, stats=np.array([res.stats["devices"], res.stats["processes"],
                                                        res.stats["computed"]]),
             **{f"leaf{j}": x for j, x in enumerate(leaves)})


def _load(path):
    z = np.load(path)
    leaves = [z[f"leaf{j}"] for j in range(len(z.files) - 2)]
    return leaves, z["success"], z["stats"]


def _leaves(res):
    return jax.tree_util.tree_leaves(res.values)


def _env(**extra):
    """The parent's environment (its ROTORJAX_CACHE_DIR and the suite's XLA flags too), without a
    forced device count unless `extra` asks for one."""
    flags = [f for f in os.environ.get("XLA_FLAGS", "").split()
             if not f.startswith("--xla_force_host_platform_device_count")]
    flags += extra.pop("XLA_FLAGS", "").split()
    return dict(os.environ, TF_CPP_MIN_LOG_LEVEL="3", XLA_FLAGS=" ".join(flags), **extra)


def _script(*args):
    return [sys.executable, os.path.abspath(__file__), *map(str, args)]


def _run(*args, **env):
    proc = subprocess.run(_script(*args), env=_env(**env), capture_output=True, text=True,
                          timeout=SUBPROCESS_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr[-3000:]


# The distributed worker imports rotorjax before jax.distributed.initialize, as a user would:
# importing rotorjax must not start an XLA backend (initialize refuses after that).
# Exit status INITIALIZE_FAILED: initialize itself failed.
INITIALIZE_FAILED = 77
_DISTRIBUTED = f"""
import sys, traceback
import jax
import rotorjax
port, pid, ckpt, out, tests = sys.argv[1:]
try:
    jax.distributed.initialize(coordinator_address="localhost:" + port, num_processes=2,
                               process_id=int(pid), initialization_timeout=60)
except Exception:
    traceback.print_exc()
    sys.exit({INITIALIZE_FAILED})
sys.path.insert(0, tests)
import test_sweep
test_sweep._main("distributed", ckpt, out)
jax.distributed.shutdown()
"""


def _free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def one_device():
    """The reference: one device, one process, no checkpoint."""
    res = sweep(newton_sqrt, designs(), chunk_size=CHUNK, progress=False)
    assert res.stats["devices"] == len(jax.local_devices())
    return res


def test_failed_design_kept_beside_others(one_device):
    res = one_device
    assert isinstance(res, SweepResults)
    np.testing.assert_array_equal(res.failed(), [0, 1])
    np.testing.assert_array_equal(res.success, np.arange(N_DESIGNS) >= 2)
    assert res.message()[0] == rj.RESULTS[rj.RESULTS.root_not_converged]
    assert res.message()[5] == rj.RESULTS[rj.RESULTS.successful]
    np.testing.assert_array_equal(np.asarray(res.result == rj.RESULTS.successful), res.success)
    a = designs()["a"]
    np.testing.assert_allclose(res.values.x[2:], np.sqrt(a[2:]), rtol=1e-12)
    assert res.values.x.shape == (N_DESIGNS,)
    assert res.stats["n_chunks"] == 3 and res.stats["computed"] == 3


def test_modal_sweep_equals_single_calls():
    rotor = rj.examples.rotor_example()

    def fn(d):
        r = eqx.tree_at(lambda r: r.bearing_elements[0].coefficients, rotor, replace_fn=lambda c: c * d["scale"])
        return rj.modal(r, d["speed"], num_modes=4)

    ds = {"scale": np.array([0.5, 1.0, 2.0, 4.0, 8.0]), "speed": np.linspace(0.0, 400.0, 5)}
    res = sweep(fn, ds, chunk_size=3, progress=False)
    # ModalResults carries its own result (RESULTS.reduction_inaccurate is possible): one per design
    assert res.result is not None and res.success.all()
    for i in range(5):
        one = fn(jax.tree.map(lambda x: x[i], ds))
        np.testing.assert_allclose(res.values.wn[i], one.wn, rtol=MODAL_RTOL)
        np.testing.assert_allclose(res.values.evalues[i], one.evalues, rtol=MODAL_RTOL)


def test_auto_chunk_size_follows_memory_budget():
    ds = designs(64)
    big = sweep(newton_sqrt, ds, progress=False)
    assert big.stats["chunk_size"] == 64 // 16 * len(jax.local_devices())  # the TARGET_CHUNKS cap
    small = sweep(newton_sqrt, ds, progress=False, memory_budget=1)
    assert small.stats["chunk_size"] == len(jax.local_devices())  # one design per device
    for x, y in zip(_leaves(big), _leaves(small)):
        np.testing.assert_array_equal(x, y)
    assert sweep(newton_sqrt, designs(3), chunk_size=100, progress=False).stats["chunk_size"] == 3


def test_concurrent_chunks_equal_one_at_a_time(one_device, monkeypatch):
    # On a CPU device the chunks run one per core at once, each one call of the same program:
    # the same numbers, bit for bit, as running them one after another.
    import rotorjax._studies.sweep as sweep_module

    per_device = len(os.sched_getaffinity(0)) // len(jax.local_devices())
    assert one_device.stats["workers"] == max(1, min(per_device, one_device.stats["n_chunks"]))
    monkeypatch.setattr(sweep_module, "_chunk_workers", lambda mesh: 1)
    serial = sweep(newton_sqrt, designs(), chunk_size=CHUNK, progress=False)
    assert serial.stats["workers"] == 1
    for x, y in zip(_leaves(serial), _leaves(one_device)):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(serial.success, one_device.success)


def test_second_sweep_of_same_fn_traces_nothing():
    # New design values of the same structure: the program of the first sweep (its jaxpr, its
    # compiled chunk) serves the second, as jax.jit's does; designs of another dtype trace again.
    traces = []

    def counted(d):
        traces.append(1)
        return newton_sqrt(d)

    first = sweep(counted, designs(), chunk_size=CHUNK, progress=False)
    n_first = len(traces)
    assert n_first >= 1
    second = sweep(counted, {k: v + 1.0 for k, v in designs().items()}, chunk_size=CHUNK, progress=False)
    assert len(traces) == n_first
    np.testing.assert_allclose(second.values.x[2:], np.sqrt(designs()["a"][2:] + 1.0), rtol=1e-12)
    assert first.failed().tolist() == [0, 1] and second.failed().tolist() == [0]
    sweep(counted, {k: v.astype(np.float32) for k, v in designs().items()}, chunk_size=CHUNK, progress=False)
    assert len(traces) > n_first


def test_two_forced_host_devices_equal_one(one_device, tmp_path):
    out = tmp_path / "two.npz"
    _run("devices", out, XLA_FLAGS="--xla_force_host_platform_device_count=2", JAX_PLATFORMS="cpu")
    leaves, success, stats = _load(out)
    assert stats[0] == 2  # the sweep sharded each chunk over 2 devices
    np.testing.assert_array_equal(success, one_device.success)
    for x, y in zip(leaves, _leaves(one_device)):
        np.testing.assert_allclose(x, y, rtol=DEVICES_RTOL, atol=0)


def test_two_processes_equal_one(one_device, tmp_path):
    port, ckpt = _free_port(), tmp_path / "ckpt"
    tests = os.path.dirname(os.path.abspath(__file__))
    procs = [subprocess.Popen([sys.executable, "-c", _DISTRIBUTED, str(port), str(i), str(ckpt),
                               str(tmp_path / f"p{i}.npz"), tests], env=_env(),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for i in range(2)]
    try:
        errs = [p.communicate(timeout=SUBPROCESS_TIMEOUT_S)[1] for p in procs]
    finally:
        for p in procs:
            p.kill() if p.poll() is None else None
    for p, err in zip(procs, errs):
        if p.returncode == INITIALIZE_FAILED:
            pytest.skip(f"jax.distributed.initialize cannot start two processes on localhost here: {err[-500:]}")
        assert p.returncode == 0, err[-3000:]
    for i in range(2):
        leaves, success, stats = _load(tmp_path / f"p{i}.npz")
        assert stats[1] == 2 and stats[2] in (1, 2)  # two processes, each computed its share
        np.testing.assert_array_equal(success, one_device.success)
        for x, y in zip(leaves, _leaves(one_device)):
            np.testing.assert_array_equal(x, y)
    assert sorted(f for f in os.listdir(ckpt) if f.startswith("chunk")) == [f"chunk_{i:06d}.npz" for i in range(3)]


def test_killed_sweep_resumes_bit_identical(tmp_path):
    ds, ckpt = designs(24), tmp_path / "ckpt"  # six chunks of 4, SLOW_CHUNK_S each
    proc = subprocess.Popen(_script("slow", ckpt), env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + SUBPROCESS_TIMEOUT_S
        while not (ckpt.exists() and any(f.startswith("chunk") for f in os.listdir(ckpt))):
            assert proc.poll() is None and time.monotonic() < deadline, "the sweep ended before writing a chunk"
            time.sleep(0.01)
        proc.kill()  # SIGKILL
        proc.wait()
    finally:
        proc.kill() if proc.poll() is None else None
    done = [f for f in os.listdir(ckpt) if f.startswith("chunk")]
    assert 1 <= len(done) < 6
    resumed = sweep(slow_newton_sqrt, ds, chunk_size=CHUNK, checkpoint=ckpt, progress=False)
    assert resumed.stats["loaded"] == len(done) and resumed.stats["computed"] == 6 - len(done)
    whole = sweep(slow_newton_sqrt, ds, chunk_size=CHUNK, progress=False)
    for x, y in zip(_leaves(resumed), _leaves(whole)):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(resumed.success, whole.success)


def test_mismatched_checkpoint_refused(tmp_path):
    ckpt = tmp_path / "ckpt"
    first = sweep(newton_sqrt, designs(), chunk_size=CHUNK, checkpoint=ckpt, progress=False)
    again = sweep(newton_sqrt, designs(), checkpoint=ckpt, progress=False)  # chunk size from the manifest
    assert again.stats["loaded"] == 3 and again.stats["computed"] == 0
    for x, y in zip(_leaves(first), _leaves(again)):
        np.testing.assert_array_equal(x, y)
    other = designs()
    other["a"] = other["a"] + 1.0
    with pytest.raises(ValueError, match=r"(?s)ckpt.*design values.*delete the directory"):
        sweep(newton_sqrt, other, chunk_size=CHUNK, checkpoint=ckpt, progress=False)
    with pytest.raises(ValueError, match="function's computation"):
        sweep(lambda d: newton_sqrt({"a": d["a"], "x0": 2 * d["x0"]}), designs(), chunk_size=CHUNK,
              checkpoint=ckpt, progress=False)
    with pytest.raises(ValueError, match="chunk size"):
        sweep(newton_sqrt, designs(), chunk_size=3, checkpoint=ckpt, progress=False)


def test_raising_fn_names_chunk_and_keeps_finished_chunks(tmp_path):
    def fn(d):  # an analysis called with throw=True: a failing lane raises for its chunk
        return eqx.error_if(d["a"], d["a"] > 4.0, "a > 4")

    with pytest.raises(RuntimeError, match=r"chunk 2 \(designs 8\.\.10\).*throw=False"):
        sweep(fn, designs(), chunk_size=CHUNK, checkpoint=tmp_path, progress=False)
    assert sorted(f for f in os.listdir(tmp_path) if f.startswith("chunk")) == ["chunk_000000.npz",
                                                                                  "chunk_000001.npz"]


def test_bad_designs_refused():
    with pytest.raises(ValueError, match="same, non-zero leading length"):
        sweep(newton_sqrt, {"a": np.ones(3), "x0": np.ones(4)}, progress=False)
    with pytest.raises(ValueError, match="chunk_size"):
        sweep(newton_sqrt, designs(), chunk_size=0, progress=False)


def _main(mode, *args):
    """The subprocess side of the tests above."""
    if mode == "devices":
        assert len(jax.local_devices()) == 2
        _save(args[0], sweep(newton_sqrt, designs(), chunk_size=CHUNK, progress=False))
    elif mode == "distributed":  # after jax.distributed.initialize (_DISTRIBUTED)
        assert jax.process_count() == 2
        ckpt, out = args
        _save(out, sweep(newton_sqrt, designs(), chunk_size=CHUNK, checkpoint=ckpt, progress=False))
    elif mode == "slow":
        sweep(slow_newton_sqrt, designs(24), chunk_size=CHUNK, checkpoint=args[0], progress=False)


if __name__ == "__main__":
    _main(*sys.argv[1:])
