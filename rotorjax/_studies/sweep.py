"""Chunked, sharded, resumable maps of one analysis over many designs (`sweep`).

A design study maps one analysis over 10^4 to 10^6 designs: more than one
`jax.vmap` call holds in memory, and more than one machine should wait for.
`sweep` splits the designs into chunks of a fixed size, runs each chunk as one
``jax.jit(jax.vmap(fn))`` sharded over this process's devices (a 1-D
`jax.sharding.Mesh`, the batch axis split by ``NamedSharding(mesh,
P("designs"))``), and, after `jax.distributed.initialize`, gives each process
every ``process_count``-th chunk and gathers the results on every process
(`jax.experimental.multihost_utils.process_allgather`). JAX does the
scheduling; nothing here is a scheduler of its own, except that on CPU devices
as many chunks run at once as there are cores per device (threads, each one call
of the same program; `_chunk_workers`): one XLA:CPU execution of a batched loop
keeps one core busy.

**One compiled program.** Every chunk, the last one included, is padded (with
copies of its last design) to the same size, ``chunk_size`` rounded up to a
multiple of the device count, and the padding is stripped from the results:
the sweep compiles once, whatever its length, and a later sweep of the same
`fn` over designs of the same structure reuses that program (as `jax.jit`
reuses a function's). The padding of the last chunk costs at most one chunk of
extra work; pass a `chunk_size` that divides the number of designs (and is a
multiple of the device count) to have none.

**Nothing lost.** With ``checkpoint=PATH`` each finished chunk is written to
``PATH/chunk_NNNNNN.npz`` atomically (a temporary file in the same directory,
then `os.replace`), and ``PATH/manifest.json`` records a fingerprint of `fn`
(its qualified name and a hash of its jaxpr and constants on one design) and of
the design set (a hash of every design array's bytes, shape and dtype, and the
chunk size). A sweep killed at any moment and started again loads the chunks
that exist and computes only the missing ones; chunks are computed by the same
program either way, so its result is bit-identical to an uninterrupted run on
the same devices. A checkpoint of another `fn` or design set is refused
(`ValueError`), never mixed.
"""

import collections
import concurrent.futures
import contextlib
import hashlib
import json
import os
import re
import sys
import time
from typing import Any

import equinox as eqx
import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding
from jax.sharding import PartitionSpec as P

from .._infra.files import write_atomic
from .._infra.results import RESULTS, messages

DESIGN_AXIS = "designs"  # the name of the default mesh's one axis
# Without `chunk_size`, a chunk is at most this fraction of the designs, so that the progress
# bar moves and a killed sweep loses little; the memory budget may make it smaller.
TARGET_CHUNKS = 16
# Without `memory_budget`: this fraction of a device's memory where it reports its size
# (`Device.memory_stats()["bytes_limit"]`, GPUs), else DEFAULT_MEMORY_BUDGET bytes (CPUs
# report nothing; 1 GiB per device keeps a sweep well inside a laptop's memory).
MEMORY_FRACTION = 0.5
DEFAULT_MEMORY_BUDGET = 2**30
MANIFEST = "manifest.json"
CHECKPOINT_FORMAT = "rotorjax.sweep/1"
_CHUNK_FILE = re.compile(r"chunk_(\d{6})\.npz")
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")  # object reprs in a printed jaxpr (callbacks)


class SweepResults(eqx.Module):
    """The results of `sweep`, one row per design.

    - `values`: `fn`'s output for every design, stacked on a leading axis of length
      ``n_designs`` (the same pytree as one design's output; NumPy leaves, on the host).
    - `success`: (n_designs,) bool: the design's `RESULTS` items are all successful (True
      for every design when `fn` returns none).
    - `result`: (n_designs,) `RESULTS` item, the first failing one of the design's output
      (in leaf order) or `RESULTS.successful`; None when `fn` returns no `RESULTS` item.
    - `stats`: dict: ``n_designs``, ``chunk_size``, ``n_chunks``, ``computed`` and
      ``loaded`` (chunks this process computed, or read from the checkpoint, in this call),
      ``devices`` (per process), ``processes``, ``workers`` (chunks run at once: the cores per
      device on CPUs, else 1), ``seconds``.
    """

    values: Any
    success: np.ndarray
    result: Any
    stats: dict

    def failed(self):
        """The indices of the designs that failed (int array)."""
        return np.flatnonzero(~self.success)

    def message(self):
        """What happened to each design (a list of strings, one per design)."""
        if self.result is None:
            return [RESULTS[RESULTS.successful]] * len(self.success)
        return messages(self.result)


def sweep(fn, designs, *, chunk_size=None, mesh=None, checkpoint=None, progress=True,
          memory_budget=None) -> SweepResults:
    """``fn`` of every design in `designs`, in chunks, over every device and host.

    `fn` maps one design (a pytree of arrays without the batch axis) to a pytree,
    typically a rotorjax results object of a rotor built from the design's values::

        def fn(d):  # d["k"], N/m, and d["L"], m: scalars here
            rotor = rj.examples.turbopump(d["k"], seal=True, seal_length=d["L"])
            return rj.stability_threshold(rotor, (10.0, 8000.0), throw=False)

        res = rj.sweep(fn, {"k": k_values, "L": L_values}, checkpoint="onset_map")

    Call the analysis with ``throw=False`` inside `fn`: under `jax.vmap` one failing
    design would otherwise raise for its whole chunk. Failed designs (not bracketed, not
    converged) are then kept, their `RESULTS` item beside their value (`SweepResults`).

    **Arguments:**

    - `fn`: a pure, traceable function of one design.
    - `designs`: a pytree of arrays, each with the same leading (batch) length, the number
      of designs.
    - `chunk_size`: designs per compiled call. Default: from `memory_budget` (below).
      Each chunk is padded to a multiple of the device count; a multiple of it that divides
      the number of designs wastes nothing.
    - `mesh`: a 1-D `jax.sharding.Mesh` of this process's devices; default all of them
      (`jax.local_devices`).
    - `checkpoint`: a directory (created if missing) where finished chunks are kept, so that
      a sweep started again after being killed computes only the missing chunks. Under
      `jax.distributed` it may be shared by the processes or local to each.
    - `progress`: show a progress bar (`tqdm`, on stderr) with the rate and time left.
    - `memory_budget`: bytes per device for the chunks that run at once (one per core on a
      CPU device, each then gets its share), used when `chunk_size` is None.
      Default: `MEMORY_FRACTION` of the device's memory where it says, else
      `DEFAULT_MEMORY_BUDGET`. The chunk is then at most ``n_designs / TARGET_CHUNKS``
      designs, and smaller where XLA's memory analysis of that program
      (``compiled.memory_analysis()``: arguments, outputs and temporaries) exceeds the
      budget: the per-design bytes scale it down, at the cost of a second compilation.
      Resuming a checkpoint reuses its chunk size.

    **Returns:** `SweepResults`.

    **Raises:** `ValueError` for designs without a common batch axis, a mesh that is not
    1-D or holds another process's devices, or a `checkpoint` written by another `fn` or
    design set (the message says what differs). `RuntimeError` when `fn` raises inside a
    chunk (call its analysis with ``throw=False``); the chunks finished before it are kept.
    """
    start = time.perf_counter()
    leaves, treedef, n = _design_leaves(designs)
    mesh = _local_mesh(mesh)
    sharding = NamedSharding(mesh, P(mesh.axis_names[0]))
    n_dev = mesh.devices.size
    program = _program(fn, treedef, leaves, sharding)
    jaxpr, out_struct = program.jaxpr, program.out_struct
    out_leaves, out_treedef = jax.tree_util.tree_flatten(out_struct)
    stored = _read_manifest(checkpoint)
    if chunk_size is None and stored is not None:
        chunk_size = stored.get("chunk_size")
    workers = _chunk_workers(mesh)
    if chunk_size is None:
        chunk_size = _auto_chunk_size(program, n, n_dev, memory_budget, mesh.devices.flat[0], workers)
    chunk_size = min(_check_chunk_size(chunk_size), n)  # no chunk of padding only
    padded = _round_up(chunk_size, n_dev)
    n_chunks = -(-n // chunk_size)
    if checkpoint is not None:
        _open_checkpoint(checkpoint, stored, _manifest(fn, jaxpr, leaves, treedef, n, chunk_size, n_chunks))

    n_proc, me = jax.process_count(), jax.process_index()
    mine = list(range(me, n_chunks, n_proc))
    chunks = {i: _load_chunk(_chunk_path(checkpoint, i), out_leaves, _size(i, chunk_size, n))
              for i in mine if checkpoint is not None and os.path.exists(_chunk_path(checkpoint, i))}
    todo = [i for i in mine if i not in chunks]
    total, done = (sum(_size(i, chunk_size, n) for i in c) for c in (mine, chunks))
    workers = min(workers, len(todo)) or 1
    with _progress_bar(progress, total, done, me, n_proc) as bar:
        def finished(i, out):
            chunks[i] = out
            if checkpoint is not None:
                _save_chunk(_chunk_path(checkpoint, i), out)
            bar.update(_size(i, chunk_size, n))

        _run_chunks(program, leaves, todo, chunk_size, n, padded, workers, finished)
    computed, loaded = len(todo), len(mine) - len(todo)
    if n_proc > 1:
        chunks = _gather(chunks, n_chunks, chunk_size, n, out_leaves, n_proc)
    stacked = [np.concatenate([chunks[i][j] for i in range(n_chunks)]) for j in range(len(out_leaves))]
    values = out_treedef.unflatten(stacked)
    success, result = _status(values, n)
    stats = dict(n_designs=n, chunk_size=chunk_size, n_chunks=n_chunks, computed=computed, loaded=loaded,
                 devices=n_dev, processes=n_proc, workers=workers, seconds=time.perf_counter() - start)
    return SweepResults(values=values, success=success, result=result, stats=stats)


def _chunk_workers(mesh):
    """How many chunks run at once in this process: on CPU devices, the cores per device.

    One XLA:CPU execution of a batched loop keeps about one core busy (it does not split the
    lanes of a `jax.vmap`-ed while loop over threads), so on a CPU the chunks of a sweep run
    concurrently, one per core, each still one call of the same compiled program: the results
    are those of running them one after another, bit for bit. Elsewhere (a GPU runs one
    program at a time) and with as many devices as cores, one at a time.
    """
    devices = list(mesh.devices.flat)
    if any(d.platform != "cpu" for d in devices):
        return 1
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, cores // len(devices))


def _run_chunks(program, leaves, todo, chunk_size, n, padded, workers, finished):
    """Run the chunks `todo`, `workers` at a time (one worker: in order), calling
    ``finished(i, out)`` (in this thread) as each completes. The first chunk that raises stops the
    others not yet started, and its error is raised once those running have finished (and been
    handed to `finished`)."""
    bounds = {i: (i * chunk_size, min(n, (i + 1) * chunk_size)) for i in todo}
    if todo:
        program.compile(padded)  # once, here, not by two threads at the same time
    pool = concurrent.futures.ThreadPoolExecutor(workers, thread_name_prefix="rotorjax-sweep")
    error = None
    try:
        futures = {pool.submit(program.run, leaves, i, *bounds[i], padded): i for i in todo}
        for fut in concurrent.futures.as_completed(futures):
            try:
                out = fut.result()
            except concurrent.futures.CancelledError:
                continue
            except RuntimeError as e:
                if error is None:
                    error = e
                    for f in futures:
                        f.cancel()
                continue
            finished(futures[fut], out)
    finally:
        # On an error or an interrupt (Ctrl-C) the chunks not yet started are dropped, and the at
        # most `workers` running ones finish: a sweep stops within one chunk's time.
        pool.shutdown(wait=True, cancel_futures=True)
    if error is not None:
        raise error


# The programs of recent sweeps, so that a sweep of the same `fn` over designs of the same
# structure (a refined map, a study's next batch) traces and compiles nothing again: the same
# rule as `jax.jit`'s, whose cache is keyed by the function too (values `fn` closes over are
# read when it is first traced). Bounded: the least recently used program is dropped.
_PROGRAMS: "collections.OrderedDict" = collections.OrderedDict()
MAX_PROGRAMS = 16


def _program(fn, treedef, leaves, sharding):
    """The `_Program` of `fn` for designs shaped like `leaves` (the batch axis aside) on `sharding`."""
    # `fn` by identity (the entry holds it, so its id is not reused): callables need not be hashable.
    key = (id(fn), treedef, tuple((x.shape[1:], x.dtype.str) for x in leaves), sharding)
    program = _PROGRAMS.pop(key, None)
    if program is None or program.fn is not fn:
        program = _Program(fn, treedef, leaves, sharding)
    _PROGRAMS[key] = program
    while len(_PROGRAMS) > MAX_PROGRAMS:
        _PROGRAMS.popitem(last=False)
    return program


class _Program:
    """``jax.jit(jax.vmap(fn))`` sharded on the batch axis, compiled once per padded chunk size, with
    `fn`'s jaxpr and output structure on one design (the checkpoint's fingerprint and chunk layout)."""

    def __init__(self, fn, treedef, leaves, sharding):
        self.fn, self.treedef, self.sharding = fn, treedef, sharding
        self.design = [jax.ShapeDtypeStruct(x.shape[1:], x.dtype) for x in leaves]
        self.jaxpr, self.out_struct = jax.make_jaxpr(fn, return_shape=True)(treedef.unflatten(self.design))
        self.jitted = jax.jit(jax.vmap(fn), in_shardings=sharding, out_shardings=sharding)
        self.compiled = {}

    def compile(self, size):
        if size not in self.compiled:
            args = self.treedef.unflatten([jax.ShapeDtypeStruct((size, *x.shape), x.dtype, sharding=self.sharding)
                                           for x in self.design])
            self.compiled[size] = self.jitted.lower(args).compile()
        return self.compiled[size]

    def run(self, leaves, i, lo, hi, size):
        """The output leaves (NumPy, padding stripped) of designs ``lo:hi`` (chunk `i`) of `leaves`."""
        # Pad with copies of the chunk's last design: valid inputs, whose lanes are dropped.
        idx = np.minimum(np.arange(lo, lo + size), hi - 1)
        chunk = jax.device_put(self.treedef.unflatten([x[idx] for x in leaves]), self.sharding)
        try:
            out = self.compile(size)(chunk)
            return [np.asarray(x)[: hi - lo] for x in jax.tree_util.tree_leaves(out)]
        except (jax.errors.JaxRuntimeError, eqx.EquinoxRuntimeError) as e:
            raise RuntimeError(
                f"sweep: fn raised in chunk {i} (designs {lo}..{hi - 1}); the chunks finished before it "
                f"are kept where a checkpoint is given. Call the analysis inside fn with throw=False so that a "
                f"failed design is kept beside the others (its `result` says why). The error: {e}") from e


def _design_leaves(designs):
    leaves, treedef = jax.tree_util.tree_flatten(designs)
    leaves = [np.asarray(x) for x in leaves]
    if not leaves or any(x.ndim == 0 for x in leaves):
        raise ValueError("sweep: designs must be a pytree of arrays, each with a leading batch axis "
                         "(one row per design)")
    sizes = {x.shape[0] for x in leaves}
    if len(sizes) != 1 or 0 in sizes:
        raise ValueError(f"sweep: every design array needs the same, non-zero leading length (the "
                         f"number of designs); got leading lengths {sorted(sizes)}")
    if any(x.dtype == object for x in leaves):
        raise ValueError("sweep: design arrays must be numeric (got an object array)")
    return leaves, treedef, sizes.pop()


def _local_mesh(mesh):
    if mesh is None:
        return Mesh(np.array(jax.local_devices()), (DESIGN_AXIS,))
    if not isinstance(mesh, Mesh) or len(mesh.axis_names) != 1:
        raise ValueError("sweep: mesh must be a 1-D jax.sharding.Mesh (one axis, over which the designs "
                         "are split); leave it None for all of this process's devices")
    me = jax.process_index()
    if any(d.process_index != me for d in mesh.devices.flat):
        raise ValueError("sweep: mesh holds devices of other processes; give each process a mesh of its own "
                         "devices (jax.local_devices()), or None: the chunks are shared among processes")
    return mesh


def _check_chunk_size(chunk_size):
    if isinstance(chunk_size, (bool, np.bool_)) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"sweep: chunk_size must be a positive int (designs per compiled call); got {chunk_size!r}")
    return int(chunk_size)


def _auto_chunk_size(program, n, n_dev, memory_budget, device, workers=1):
    """The largest chunk within `memory_budget` per device (shared by the `workers` chunks that run
    at once), at most ``n / TARGET_CHUNKS`` designs."""
    if memory_budget is None:
        limit = (device.memory_stats() or {}).get("bytes_limit")
        memory_budget = MEMORY_FRACTION * limit if limit else DEFAULT_MEMORY_BUDGET
    memory_budget = memory_budget / workers
    cap = _round_up(-(-n // TARGET_CHUNKS), n_dev)
    if cap == n_dev:
        return cap
    stats = program.compile(cap).memory_analysis()
    if stats is None:  # a backend without memory analysis: keep the cap
        return cap
    per_device = stats.argument_size_in_bytes + stats.output_size_in_bytes + stats.temp_size_in_bytes
    if per_device <= memory_budget:
        return cap
    per_design = per_device / (cap // n_dev)
    return n_dev * max(1, int(memory_budget // per_design))


def _round_up(m, k):
    """The least multiple of `k` that is at least `m`."""
    return -(-m // k) * k


def _size(i, chunk_size, n):
    return min(n, (i + 1) * chunk_size) - i * chunk_size


# ---- checkpoints


def _fingerprint_fn(fn, jaxpr):
    h = hashlib.sha256(_ADDRESS.sub("", str(jaxpr)).encode())
    for c in jaxpr.consts:  # closed-over arrays (a base rotor's values) are not in the text
        c = np.asarray(c)
        h.update(f"{c.dtype}{c.shape}".encode())
        h.update(np.ascontiguousarray(c).tobytes())
    name = getattr(fn, "__qualname__", None) or type(fn).__qualname__
    return name, h.hexdigest()


def _fingerprint_designs(leaves, treedef):
    h = hashlib.sha256(str(treedef).encode())
    for x in leaves:
        h.update(f"{x.dtype}{x.shape}".encode())
        h.update(np.ascontiguousarray(x).tobytes())
    return h.hexdigest()


def _manifest(fn, jaxpr, leaves, treedef, n, chunk_size, n_chunks):
    name, fn_hash = _fingerprint_fn(fn, jaxpr)
    return {"format": CHECKPOINT_FORMAT, "fn": name, "fn_jaxpr_sha256": fn_hash,
            "designs_sha256": _fingerprint_designs(leaves, treedef), "n_designs": n,
            "chunk_size": chunk_size, "n_chunks": n_chunks}


def _read_manifest(checkpoint):
    if checkpoint is None:
        return None
    path = os.path.join(os.fspath(checkpoint), MANIFEST)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


_WHAT = {"format": "the checkpoint format", "fn": "the function's name",
         "fn_jaxpr_sha256": "the function's computation (its jaxpr or closed-over values)",
         "designs_sha256": "the design values", "n_designs": "the number of designs",
         "chunk_size": "the chunk size", "n_chunks": "the number of chunks"}


def _open_checkpoint(checkpoint, stored, manifest):
    """Create the checkpoint directory with `manifest`, or check that it holds this sweep."""
    checkpoint = os.fspath(checkpoint)
    os.makedirs(checkpoint, exist_ok=True)
    if stored is None:
        write_atomic(os.path.join(checkpoint, MANIFEST), lambda f: f.write(json.dumps(manifest, indent=1) + "\n"))
        return
    short = lambda k, v: v[:12] + "..." if k.endswith("sha256") and isinstance(v, str) else v
    diffs = [f"{_WHAT.get(k, k)} ({k}: checkpoint {short(k, stored.get(k))!r}, this sweep {short(k, v)!r})"
             for k, v in manifest.items() if stored.get(k) != v]
    if diffs:
        raise ValueError(f"sweep: the checkpoint {checkpoint!r} was written by another sweep; it differs in "
                         + "; ".join(diffs) + ". Its chunks are not mixed with this sweep's: delete the "
                         "directory to start afresh, or pass another checkpoint path.")


def _chunk_path(checkpoint, i):
    return None if checkpoint is None else os.path.join(os.fspath(checkpoint), f"chunk_{i:06d}.npz")


def _save_chunk(path, leaves):
    write_atomic(path, lambda f: np.savez(f, **{f"leaf_{j:04d}": x for j, x in enumerate(leaves)}), binary=True)


def _load_chunk(path, out_leaves, size):
    with np.load(path) as z:
        leaves = [z[f"leaf_{j:04d}"] for j in range(len(out_leaves))] if len(z.files) == len(out_leaves) else None
    if leaves is None or any(x.shape != (size, *s.shape) or x.dtype != s.dtype for x, s in zip(leaves, out_leaves)):
        raise ValueError(f"sweep: {path!r} does not hold this sweep's output ({size} designs of fn's leaves); "
                         "delete the checkpoint directory to start afresh, or pass another checkpoint path")
    return leaves


# ---- several processes


def _gather(chunks, n_chunks, chunk_size, n, out_leaves, n_proc):
    """Every chunk on every process: each one's chunks packed in slots, all-gathered, unpacked."""
    from jax.experimental import multihost_utils

    slots = -(-n_chunks // n_proc)
    buffers = [np.zeros((slots * chunk_size, *s.shape), s.dtype) for s in out_leaves]
    for i, leaves in chunks.items():
        k = i // n_proc
        for buf, x in zip(buffers, leaves):
            buf[k * chunk_size: k * chunk_size + len(x)] = x
    gathered = [np.asarray(g) for g in multihost_utils.process_allgather(buffers)]
    out = {}
    for i in range(n_chunks):
        k, p, size = i // n_proc, i % n_proc, _size(i, chunk_size, n)
        out[i] = [g[p, k * chunk_size: k * chunk_size + size] for g in gathered]
    return out


# ---- results


def _status(values, n):
    """Per design: success, and the first failing `RESULTS` item of its output (or None)."""
    is_item = lambda x: isinstance(x, RESULTS)
    items = [x for x in jax.tree_util.tree_leaves(values, is_leaf=is_item) if is_item(x)]
    if not items:
        return np.ones(n, bool), None
    # One item of shape (n, k): every item's lanes side by side (pytree operations only).
    joined = jax.tree.map(lambda *v: np.concatenate([np.asarray(a).reshape(n, -1) for a in v], axis=1), *items)
    ok = np.asarray(joined == RESULTS.successful)
    first = jax.tree.map(lambda v: v[np.arange(n), np.argmax(~ok, axis=1)], joined)
    success = ok.all(axis=1)
    return success, jax.tree.map(lambda good, bad: np.where(success, good, bad).astype(np.int32),
                                 RESULTS.successful, first)


@contextlib.contextmanager
def _progress_bar(progress, total, initial, me, n_proc):
    """A `tqdm` bar on stderr over this process's designs, starting at those already checkpointed."""
    from tqdm import tqdm

    desc = "sweep" if n_proc == 1 else f"sweep (process {me + 1}/{n_proc})"
    with tqdm(total=total, initial=initial, desc=desc, unit="design", file=sys.stderr, disable=not progress,
              dynamic_ncols=True) as bar:
        yield bar
