"""prt.distributed: bakes sharded over a Dask cluster (docs/distributed.md).

    from dask.distributed import Client
    import prt.distributed
    client = Client("tcp://scheduler:8786")
    t = prt.distributed.bake(client, ["/shared/scene.obj"], type="interreflected", bounces=2,
                             samples=4096, chunk_vertices=100_000)   # a prt.Transport

Every worker loads the meshes once (from paths every worker can read; the scene is cached per
worker process) and bakes chunks of consecutive vertices (prt_bake_shard_create: per-vertex
seeding makes each chunk's rows the whole bake's). For interreflection there is one round per
bounce: the client gathers every chunk's bounce source (vertices x channels x (order+1)^2
floats), broadcasts it to the workers, and each chunk gathers the next bounce where its shard
(and its first hits) lives. A task lost with its worker is run again by Dask; a chunk whose
shard went with the worker is rebuilt from the bounces kept on the cluster (the same seeds, the
same hits), so the result is still the whole bake's bytes. `python -m prt.distributed bake`
is `prt bake` on a cluster.

A texel bake (bake(..., texels=(w, h))) shards the points of its atlas (prt_texel_atlas_*: they
are vertices of a copy of the scene, made once per worker process): chunks of points, or for
interreflection chunks of every vertex of that copy in the same rounds; the client's own atlas
makes the image from the points' rows (docs/distributed.md, "Texel bakes").
"""
import os
import threading
import time
import uuid

import numpy as np

from .. import _bake_settings
from .._context import Context
from .._ffi import _desc, _index, lib
from .._scene import Scene
from .._texels import texel_desc
from .._transport import Transport

__all__ = ["bake", "bake_fields", "bake_texels_on", "texel_fields", "DEFAULT_CHUNK_VERTICES"]

# Vertices per task: ~100k vertices x 1024 samples is seconds of work on one core, against a few
# milliseconds of scheduler overhead per task (bench/results/distributed.md).
DEFAULT_CHUNK_VERTICES = 65536

# ---------------------------------------------------------------------------------------------
# On the workers: module state, one per worker process.

_SCENES = {}   # (meshes, device) -> committed prt.Scene (its own Context)
_ATLASES = {}  # (meshes, device, texel fields, ray offset) -> prt TexelAtlas of that scene
_SHARDS = {}   # (bake id, first vertex) -> [BakeShard, bounces done]
_LOCK = threading.Lock()


def _scene(meshes, device):
    """The committed scene of `meshes`, loaded and its BVH built once per worker process."""
    key = (tuple(meshes), device)
    with _LOCK:
        scene = _SCENES.get(key)
        if scene is None:
            scene = Scene(Context(device))
            for m in meshes:
                scene.load_mesh(m)
            scene.commit()
            _SCENES[key] = scene
    return scene


def _texel_desc(texels):
    """The prt_texel_desc of a texel bake's fields (prt_texel_desc's own: width, height, uv_set,
    gutter)."""
    return _desc("prt_texel_desc", **texels)


def _atlas(meshes, device, fields, texels):
    """The texel atlas of `meshes` for `texels` (a dict of prt_texel_desc's fields), made once per
    worker process and kept: its points depend on the scene, the atlas and the ray offset only
    (rasterisation, and unocclude's rays from the offset)."""
    key = (tuple(meshes), device, tuple(sorted(texels.items())), fields.get("ray_offset", 0.0))
    with _LOCK:
        atlas = _ATLASES.get(key)
    if atlas is None:
        atlas = _scene(meshes, device).texel_atlas(fields, 0, 0, _texels=_texel_desc(texels))
        with _LOCK:
            atlas = _ATLASES.setdefault(key, atlas)
    return atlas


def _baking_scene(meshes, device, fields, texels):
    """What a chunk bakes: the scene, or for a texel bake its atlas's scene (the scene's vertices,
    then the points)."""
    return _scene(meshes, device) if texels is None else _atlas(meshes, device, fields, texels).scene


def _address():
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return None


def _vertex_count(meshes, device):
    return _scene(meshes, device).vertex_count


def _direct(meshes, device, fields, first, count, texels=None):
    """A chunk with nothing to exchange (no bounces): prt_bake of its range."""
    scene = _baking_scene(meshes, device, fields, texels)
    return _address(), scene._bake(_bake_settings.bake_desc_of_fields(fields, first, count))


def _start(bake_id, meshes, device, fields, first, count, texels=None):
    """Round 0 of an interreflection: the chunk's direct part; its shard stays here."""
    shard = _baking_scene(meshes, device, fields, texels).shard(fields, first, count)
    with _LOCK:
        _SHARDS[(bake_id, first)] = [shard, 0]
    return _address(), shard.source(), False


def _bounce(bake_id, meshes, device, fields, first, count, history, last, texels=None):
    """Round b = len(history): bounce b of the chunk from history[b-1] (every vertex's T_(b-1));
    the chunk's shard is this worker's when it ran round b-1 here, else it is rebuilt from the
    direct part and history. The last round returns the chunk's Transport."""
    b = len(history)
    with _LOCK:
        entry = _SHARDS.get((bake_id, first))
    rebuilt = entry is None or entry[1] != b - 1
    if rebuilt:
        shard = _baking_scene(meshes, device, fields, texels).shard(fields, first, count)
        for prev in history[:-1]:
            shard.bounce(prev)
        entry = [shard, b - 1]
        with _LOCK:
            _SHARDS[(bake_id, first)] = entry
    entry[0].bounce(history[-1])
    entry[1] = b
    if last:
        with _LOCK:
            _SHARDS.pop((bake_id, first), None)
        return _address(), entry[0].finish(), rebuilt
    return _address(), entry[0].source(), rebuilt


def _forget(bake_id):
    """Drops this worker's shards of a bake (finished, failed or abandoned)."""
    with _LOCK:
        for key in [k for k in _SHARDS if k[0] == bake_id]:
            del _SHARDS[key]


# ---------------------------------------------------------------------------------------------
# On the client

def bake_fields(order=2, type="shadowed", **options):
    """The prt_bake_desc settings (as Scene.bake takes and checks them) as the plain dict the
    workers are sent."""
    return _bake_settings.bake_fields(_bake_settings.bake_desc(order=order, type=type, **options))


def _meshes(meshes):
    if isinstance(meshes, (str, bytes, os.PathLike)):
        meshes = [meshes]
    out = [os.path.abspath(os.fsdecode(m)) for m in meshes]
    if not out:
        raise ValueError("meshes: give at least one mesh path")
    return out


class _Rounds:
    """Waits on each round's futures, showing progress as asked, and keeps what the bake did."""

    def __init__(self, client, progress, total):
        self.client, self.progress, self.total, self.done = client, progress, total, 0
        self.rounds = []  # per round: seconds, the worker of each chunk, chunks rebuilt

    # Submissions of a round after Dask cancelled its futures (a worker killed while it held a
    # dependency: "already forgotten"); the tasks are pure, so a resubmission gives the same bytes.
    ATTEMPTS = 3

    def wait(self, submit):
        """Runs one round: submit(attempt) -> its futures, in chunk order."""
        from distributed import as_completed
        from distributed import progress as dask_progress
        from distributed.client import FutureCancelledError
        t0 = time.perf_counter()
        counted = set()  # the chunks whose completion progress has shown
        for attempt in range(self.ATTEMPTS):
            futures = submit(attempt)
            try:
                if self.progress is True:
                    dask_progress(futures)  # Dask's own text progress bar (a notebook widget in Jupyter)
                elif callable(self.progress):
                    index = {f.key: i for i, f in enumerate(futures)}
                    for f in as_completed(futures):
                        if index[f.key] not in counted:
                            counted.add(index[f.key])
                            self.done += 1
                            self.progress(self.done / self.total)
                results = self.client.gather(futures)
                break
            except FutureCancelledError:
                if attempt + 1 == self.ATTEMPTS:
                    raise
        self.rounds.append({"seconds": time.perf_counter() - t0, "attempts": attempt + 1,
                            "workers": [r[0] for r in results],
                            "rebuilt": sum(1 for r in results if len(r) > 2 and r[2])})
        return results


def _refused(fields):
    """The settings no sharded bake has the single-process bake's bytes for; bounces (0 for a
    type without them)."""
    bounces = fields["bounces"] if fields["type"] == lib.PRT_TRANSPORT_INTERREFLECTED else 0
    if bounces < 0:
        raise ValueError("bounces 'auto' is not supported by prt.distributed: the stop is decided from sums over "
                         "every vertex after each bounce; give a number of bounces")
    if fields.get("denoise", lib.PRT_DENOISE_OFF) != lib.PRT_DENOISE_OFF:
        raise ValueError("denoise 'auto' is not supported by prt.distributed: the filter's neighbourhoods cross the "
                         "chunks' vertex ranges, so the chunks' rows would not be the single-machine bake's")
    return bounces


def _ranges(first, count, chunk):
    return [(f, min(chunk, first + count - f)) for f in range(first, first + count, chunk)]


def _bake_ranges(client, meshes, device, fields, ranges, bounces, progress, texels=None):
    """Bakes `ranges` ((first, count) of consecutive vertices) on the cluster: chunks of prt_bake,
    or for interreflection the rounds of shards exchanging every vertex's bounce source (the
    ranges then cover every vertex). Returns each range's Transport, the rounds and the bytes
    broadcast per bounce."""
    bake_id = uuid.uuid4().hex[:12]
    rounds = _Rounds(client, progress, len(ranges) * (1 + bounces))
    history, sent = [], 0
    try:
        if bounces == 0:
            parts = [r[1] for r in rounds.wait(lambda a: [
                client.submit(_direct, meshes, device, fields, f, n, texels, key="prt-%s-direct-%d-%d" % (bake_id, f, a))
                for f, n in ranges])]
        else:
            results = rounds.wait(lambda a: [
                client.submit(_start, bake_id, meshes, device, fields, f, n, texels,
                              key="prt-%s-b0-%d-%d" % (bake_id, f, a))
                for f, n in ranges])
            for b in range(1, bounces + 1):
                prev = np.concatenate([r[1] for r in results])
                # Every worker needs every vertex's rows: one broadcast, kept (for rebuilds) until
                # the bake ends.
                history.append(client.scatter(prev, broadcast=True, hash=False))
                sent += prev.nbytes
                last = b == bounces
                results = rounds.wait(lambda a, b=b, last=last, results=results: [
                    client.submit(_bounce, bake_id, meshes, device, fields, f, n, list(history), last, texels,
                                  key="prt-%s-b%d-%d-%d" % (bake_id, b, f, a),
                                  workers=[r[0]] if r[0] else None, allow_other_workers=True)
                    for (f, n), r in zip(ranges, results)])
            parts = [r[1] for r in results]
    finally:
        if bounces > 0:
            try:
                client.run(_forget, bake_id)
            except Exception:  # a worker gone: its shards went with it
                pass
        del history
    return parts, rounds.rounds, sent // bounces if bounces else 0


def bake_on(client, meshes, fields, vertex_count=None, chunk_vertices=None, progress=True, device=None):
    """bake() for settings already made (bake_fields' dict, as prt_homework_bake_desc.bake is
    given them); vertex_count None asks a worker."""
    meshes = _meshes(meshes)
    fields = dict(fields)
    if vertex_count is None:
        vertex_count = client.submit(_vertex_count, meshes, device, pure=False).result()
    chunk = DEFAULT_CHUNK_VERTICES if chunk_vertices is None else _index("chunk_vertices", chunk_vertices, 1)
    ranges = _ranges(0, vertex_count, chunk) or [(0, 0)]
    bounces = _refused(fields)
    started = time.perf_counter()
    parts, rounds, per_bounce = _bake_ranges(client, meshes, device, fields, ranges, bounces, progress)
    out = Transport.join(parts)
    out.distributed = {"chunks": len(ranges), "chunk_vertices": chunk, "rounds": rounds,
                       "bytes_per_bounce": per_bounce, "seconds": time.perf_counter() - started}
    return out


def texel_fields(width, height, uv=0, gutter=4):
    """The prt_texel_desc fields of bake_texels' atlas settings (checked as Scene.bake_texels
    checks them) as the plain dict the workers are sent.

    >>> prt.distributed.texel_fields(64, 32, gutter=0) == {"width": 64, "height": 32, "uv_set": 0, "gutter": -1}
    True
    """
    td = texel_desc(width, height, uv, gutter)
    return {"width": td.width, "height": td.height, "uv_set": td.uv_set, "gutter": td.gutter}


def bake_texels_on(client, meshes, fields, texels, atlas=None, chunk_vertices=None, progress=True, device=None):
    """A texel bake (texels: texel_fields' dict) for settings already made (bake_fields' dict):
    the client's atlas (built here from `meshes` unless given, a prt TexelAtlas of the same scene
    and settings) finishes the rows the workers bake with their own atlases of the same points.
    Shadowed and unshadowed: chunks of the points. Interreflected: chunks over every vertex of the
    atlas's scene (the scene's vertices, then the points, a chunk starting at the first point),
    exchanging their bounce sources each round; finish takes the points' rows of them.

    >>> from dask.distributed import Client, LocalCluster
    >>> client = Client(LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0"))
    >>> fields = prt.distributed.bake_fields(type="shadowed", samples=8)
    >>> t = prt.distributed.bake_texels_on(client, "data/scenes/texels/texels.obj", fields,
    ...                                    prt.distributed.texel_fields(16, 16), progress=False)
    >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj")
    >>> t.data.tobytes() == s.commit().bake_texels(16, 16, type="shadowed", samples=8).data.tobytes()
    True
    >>> client.close()
    """
    meshes = _meshes(meshes)
    fields, texels = dict(fields), dict(texels)
    bounces = _refused(fields)
    chunk = DEFAULT_CHUNK_VERTICES if chunk_vertices is None else _index("chunk_vertices", chunk_vertices, 1)
    started = time.perf_counter()
    if atlas is None:
        scene = Scene(Context(device))
        for m in meshes:
            scene.load_mesh(m)
        scene.commit()
        atlas = scene.texel_atlas(fields, 0, 0, _texels=_texel_desc(texels))
    atlas_seconds = time.perf_counter() - started
    first, points = atlas.first_point, atlas.points
    point_ranges = _ranges(first, points, chunk)
    ranges = point_ranges if bounces == 0 else _ranges(0, first, chunk) + point_ranges
    parts, rounds, per_bounce = [], [], 0
    if points > 0:
        parts, rounds, per_bounce = _bake_ranges(client, meshes, device, fields, ranges, bounces, progress, texels)
        # The points' rows (interreflected: the chunks after the scene's vertices, whose rays the
        # stats then leave out; docs/distributed.md, "What is equal").
        parts = parts[len(ranges) - len(point_ranges):]
    out = atlas.finish(Transport.join(parts) if parts else None)
    out.distributed = {"chunks": len(ranges), "chunk_vertices": chunk, "rounds": rounds,
                       "bytes_per_bounce": per_bounce, "points": points, "atlas_seconds": atlas_seconds,
                       "seconds": time.perf_counter() - started}
    return out


def bake(client, meshes, env=None, order=2, type="shadowed", samples=None, bounces=None, chunk_vertices=None,
         progress=True, device=None, texels=None, uv=0, gutter=4, **options):
    """Bakes `meshes` (a path, or paths every worker can read, in the order prt_scene_load_mesh
    would add them) on the Dask cluster of `client`; returns a prt.Transport whose data,
    std_error and .prtt file are Scene.bake's bytes for the same scene and settings, and whose
    stats are equal too but for the timings and bounce_tail, direct_error and bounce_error
    (None: sums over every vertex inside one bake; docs/distributed.md, "What is equal") (options: Scene.bake's sampler, estimator,
    seed, albedo, units, precision, ray_offset, target_error, min_samples). target_error is met
    per chunk (prt.h, "Sharded bakes"): the rows then depend on chunk_vertices. bounces "auto" is
    refused. chunk_vertices: vertices per task (default DEFAULT_CHUNK_VERTICES). progress: True
    for Dask's progress bar, a callable(fraction) called as tasks finish, False for none.
    device: the workers' prt device (None: their PRT_DEVICE, else the first CPU device). env
    (optional): an environment projected on the client at `order` into result.light.
    result.distributed says what the bake did: chunks, rounds (seconds, the worker of each
    chunk, chunks rebuilt after a lost worker), bytes_per_bounce, seconds.

    texels=(width, height) (with uv and gutter as Scene.bake_texels takes them): a texel bake,
    returning a prt.TexelTransport with Scene.bake_texels' bytes (data, std_error, coverage): the
    client builds the atlas (loads the meshes, rasterises, moves the points out of geometry;
    result.distributed's atlas_seconds), the workers bake chunks of its points (interreflected:
    chunks of every vertex of the atlas's scene, exchanging bounce sources) on atlases of their
    own, and the client finishes the image (gutter, seams) from the points' rows.

    >>> from dask.distributed import Client, LocalCluster
    >>> client = Client(LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0"))
    >>> t = prt.distributed.bake(client, "tests/data/meshes/teapot_1k.obj", samples=16, progress=False)
    >>> s = prt.Scene(ctx); _ = s.load_mesh("tests/data/meshes/teapot_1k.obj")
    >>> t.data.tobytes() == s.commit().bake(samples=16).data.tobytes()     # the local bake's rows
    True
    >>> client.close()
    """
    if bounces is not None and isinstance(bounces, str) and bounces == "auto":
        raise ValueError("bounces 'auto' is not supported by prt.distributed: the stop is decided from sums over "
                         "every vertex after each bounce; give a number of bounces")
    fields = bake_fields(order=order, type=type, samples=samples, bounces=bounces, **options)
    if texels is not None:
        width, height = texels
        out = bake_texels_on(client, meshes, fields, texel_fields(width, height, uv, gutter),
                             chunk_vertices=chunk_vertices, progress=progress, device=device)
    else:
        out = bake_on(client, meshes, fields, chunk_vertices=chunk_vertices, progress=progress, device=device)
    if env is not None:
        out.light = Context(device).project_file(env, order=order)
    return out


def model_seconds(vertices, samples, workers, rays_per_second, load_seconds, bvh_seconds, bounces=0,
                  exchange_seconds=0.0):
    """bench/results/distributed.md's model of a bake on N workers: scene load + BVH (each
    worker, in parallel) + vertices x samples / (N x rays/s) + bounces x exchange (vertices x
    samples: the rays; bench/dask_scaling.py passes the bake's ray count with samples 1)."""
    return (load_seconds + bvh_seconds + vertices * samples / (workers * rays_per_second)
            + bounces * exchange_seconds)
