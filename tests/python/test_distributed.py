"""prt.distributed on a real Dask cluster (docs/distributed.md): a `dask scheduler` and two
`dask worker` processes on 127.0.0.1, started here as users start them and stopped by pid at the
end. Shadowed and interreflected (2 bounces) bakes through `python -m prt.distributed bake` write
`prt bake`'s files byte for byte; a worker killed by its pid during a bake leaves the result the
whole bake's bytes.

Skipped without dask.distributed (scripts/install-deps.sh installs it), and under
scripts/sanitize.sh (PRT_SANITIZE set, or an ASan runtime in LD_PRELOAD): worker processes with a
preloaded ASan runtime are not what this tests.
"""
import json
import os
import signal
import socket
import subprocess
import sys

import pytest

import prt
from conftest import REPO, STUDIO, TEST_DATA, read_bytes

if os.environ.get("PRT_SANITIZE") or "asan" in os.environ.get("LD_PRELOAD", ""):
    pytest.skip("Dask worker processes are not run under the sanitizers (scripts/sanitize.sh)", allow_module_level=True)
distributed = pytest.importorskip("distributed", reason="prt.distributed needs dask.distributed (pip install \"dask[distributed]\")")
import prt.distributed  # noqa: E402

pytestmark = pytest.mark.dask

TEAPOT = os.path.join(TEST_DATA, "meshes", "teapot_1k.obj")
BINDINGS = os.path.join(REPO, "bindings", "python")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = BINDINGS + os.pathsep + env.get("PYTHONPATH", "")
    env["PRT_LIBRARY"] = prt.library_path  # the library under test, in every worker
    env["DASK_DISTRIBUTED__WORKER__DAEMON"] = "False"
    return env


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc):
    """Stops a process this module started, by its pid: SIGTERM, then SIGKILL."""
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()


class Cluster:
    """A scheduler and workers on 127.0.0.1 on free ports, each a process of ours."""

    def __init__(self, tmp, workers=2):
        self.procs, self.workers = [], []
        self.log = open(os.path.join(tmp, "dask.log"), "w")
        port = _free_port()
        self.address = "tcp://127.0.0.1:%d" % port
        self._spawn(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])
        for _ in range(workers):
            self.add_worker()
        self.client = distributed.Client(self.address, timeout=60)
        self.client.wait_for_workers(workers, timeout=60)

    def _spawn(self, args):
        p = subprocess.Popen([sys.executable, "-m", "dask"] + args, env=_env(), stdout=self.log,
                             stderr=subprocess.STDOUT, cwd=REPO)
        self.procs.append(p)
        return p

    def add_worker(self):
        # --no-nanny: the worker is this process itself, so its pid is the one to kill.
        p = self._spawn(["worker", self.address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny",
                         "--no-dashboard", "--memory-limit", "0"])
        self.workers.append(p)
        return p

    def worker_pid(self, address):
        return self.client.run(os.getpid, workers=[address])[address]

    def close(self):
        try:
            self.client.close()
        finally:
            for p in reversed(self.procs):
                _stop(p)
            self.log.close()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(str(tmp_path_factory.mktemp("dask")))
    yield c
    c.close()


@pytest.mark.parametrize("kind", [["--type", "shadowed", "--samples", "128", "--sampler", "hemisphere"],
                                  ["--type", "interreflected", "--bounces", "2", "--samples", "64",
                                   "--albedo", "0.8", "--error-map"]], ids=["shadowed", "interreflected"])
def test_cli_writes_prt_bakes_files(cluster, cli, tmp_path, kind):
    args = ["--mesh", TEAPOT, "--env", STUDIO, "--seed", "5"] + kind
    a, b = str(tmp_path / "prt"), str(tmp_path / "dask")
    cli("bake", *args, "-o", a, "--report", os.path.join(a, "report.json"))
    subprocess.run([sys.executable, "-m", "prt.distributed", "bake", *args, "-o", b, "--report",
                    os.path.join(b, "report.json"), "--scheduler", cluster.address, "--chunk-vertices", "64"],
                   env=_env(), check=True, capture_output=True, text=True, timeout=120)
    for name in ("light.txt", "transport.txt", "transport.prtt"):
        assert read_bytes(os.path.join(a, name)) == read_bytes(os.path.join(b, name)), name
    ra, rb = (json.load(open(os.path.join(d, "report.json"))) for d in (a, b))
    assert list(ra) == list(rb)
    for k in ("type", "order", "vertices", "exact_vertices", "rays", "samples_min", "samples_max", "samples_mean",
              "bounces", "passes", "files", "error_map"):
        assert ra[k] == rb[k], k
    assert rb["estimated_error"] == ra["estimated_error"]  # the same bits (issue 27)


# What a bake on a cluster cannot equal (docs/distributed.md, "What is equal"): the timings
# (measured: no two bakes agree), and the stats made of sums over every vertex inside one bake
# (the bounce series' tail, the direct/bounce split of the error): None from a sharded bake.
NOT_EQUAL = {"bake_seconds": None, "direct_seconds": None, "bounce_seconds": None,
             "bounce_tail": None, "direct_error": None, "bounce_error": None}


def assert_same_bake(t, whole):
    """t (from the cluster) is `whole` (Scene.bake) byte for byte but for NOT_EQUAL: the .prtt
    file and encode()'s bytes after its stats, and every other stat exactly."""
    head = 8 + prt.ffi.sizeof("prt_bake_stats")  # encode(): "PRTX", the stats' size, the stats, the .prtt
    assert t.encode()[head:] == whole.encode()[head:]
    a, b = t.stats, whole.stats
    assert {k: v for k, v in a.items() if k not in NOT_EQUAL} == {k: v for k, v in b.items() if k not in NOT_EQUAL}
    for k in ("bounce_tail", "direct_error", "bounce_error"):
        assert a[k] is None
    assert a["estimated_error"] is not None  # before issue 27 it differed in the ninth digit


def _both_workers(result):
    return len(set(result.distributed["rounds"][0]["workers"])) == 2


def test_api_bake_equals_scene_bake_and_uses_both_workers(cluster, ctx):
    scene = prt.Scene(ctx)
    scene.load_mesh(TEAPOT)
    scene.commit()
    settings = dict(type="interreflected", bounces=2, samples=64, albedo=(0.9, 0.6, 0.3), seed=2)
    whole = scene.bake(**settings)
    fractions = []
    t = prt.distributed.bake(cluster.client, TEAPOT, chunk_vertices=50, progress=fractions.append, **settings)
    assert t.data.tobytes() == whole.data.tobytes()
    assert t.std_error.tobytes() == whole.std_error.tobytes()
    assert t.channels == 3
    assert_same_bake(t, whole)
    assert _both_workers(t)
    assert len(t.distributed["rounds"]) == 3  # the direct part and two bounces
    assert t.distributed["bytes_per_bounce"] == 530 * 3 * 9 * 4
    assert fractions[-1] == 1.0 and len(fractions) == 11 * 3
    with pytest.raises(ValueError, match="bounces 'auto' is not supported"):
        prt.distributed.bake(cluster.client, TEAPOT, type="interreflected", bounces="auto", target_error=0.1)


def _kill_busiest_worker(cluster, killed):
    """SIGKILLs the worker holding the most finished tasks (one that has baked: a worker still
    starting its first task would leave nothing to recompute); (address, pid) joins `killed`."""
    held = cluster.client.run(lambda dask_worker: sum(
        1 for ts in dask_worker.state.tasks.values() if ts.state == "memory"))
    victim = max(sorted(held), key=lambda w: held[w])
    pid = cluster.worker_pid(victim)
    os.kill(pid, signal.SIGKILL)
    killed.append((victim, pid))


def _replace_killed_worker(cluster, killed):
    """A worker again for the next test, started as the others were."""
    for p in cluster.workers:
        if p.pid == killed[0][1]:
            p.wait(10)
    cluster.add_worker()
    cluster.client.wait_for_workers(2, timeout=60)


@pytest.mark.parametrize("bounces", [0, 2], ids=["shadowed", "interreflected"])
def test_a_worker_killed_during_the_bake_leaves_the_same_bytes(cluster, ctx, bounces):
    scene = prt.Scene(ctx)
    scene.load_mesh(TEAPOT)
    scene.commit()
    settings = dict(type="interreflected", bounces=2, samples=256) if bounces else dict(type="shadowed", samples=512)
    whole = scene.bake(seed=9, **settings)
    chunks = 27  # 530 vertices in chunks of 20
    killed = []

    def kill_one(fraction):
        # After the first task of the last round (of the only one, shadowed) finishes: the other
        # worker holds chunks of this round, and for interreflection the shards of earlier ones.
        if not killed and fraction * chunks * (1 + bounces) >= chunks * bounces + 1:
            _kill_busiest_worker(cluster, killed)

    with distributed.get_task_stream(cluster.client) as stream:
        t = prt.distributed.bake(cluster.client, TEAPOT, chunk_vertices=20, progress=kill_one, seed=9, **settings)
    assert killed, "no worker was killed"
    assert killed[0][0] in {task["worker"] for task in stream.data}  # it had baked chunks when it died
    assert t.data.tobytes() == whole.data.tobytes()
    assert t.std_error.tobytes() == whole.std_error.tobytes()
    assert_same_bake(t, whole)
    rounds = t.distributed["rounds"]
    assert killed[0][0] not in rounds[-1]["workers"]  # the last round's results came from the survivor
    if bounces:
        assert len(set(rounds[0]["workers"])) == 2  # both baked direct parts before the kill
        # The killed worker's shards were rebuilt on the survivor from the kept bounces: not
        # asserted from the rounds' counts, which are those of the results first gathered; Dask
        # may instead recompute an earlier round's lost results (the rebuild then happens there,
        # uncounted). The bytes above are what must not change either way.
    _replace_killed_worker(cluster, killed)


# Texel bakes (docs/distributed.md, "Texel bakes"): the client's atlas finishes the rows the
# workers bake on atlases of their own (chunks of points; interreflected, chunks of every vertex
# of the atlas's scene exchanging their bounce sources).
TEXELS_OBJ = os.path.join(REPO, "data", "scenes", "texels", "texels.obj")


@pytest.mark.parametrize("settings", [dict(type="shadowed", samples=32, seed=3),
                                      dict(type="interreflected", bounces=2, samples=16, albedo=(0.8, 0.6, 0.4))],
                         ids=["shadowed", "interreflected"])
def test_texel_bake_equals_scene_bake_texels(cluster, ctx, settings):
    scene = prt.Scene(ctx)
    scene.load_mesh(TEXELS_OBJ)
    scene.commit()
    whole = scene.bake_texels(48, 40, gutter=2, **settings)
    t = prt.distributed.bake(cluster.client, TEXELS_OBJ, texels=(48, 40), gutter=2, chunk_vertices=250,
                             progress=False, **settings)
    assert isinstance(t, prt.TexelTransport)
    assert (t.width, t.height, t.channels, t.order) == (whole.width, whole.height, whole.channels, whole.order)
    assert t.data.tobytes() == whole.data.tobytes()
    assert t.std_error.tobytes() == whole.std_error.tobytes()
    assert t.coverage.tobytes() == whole.coverage.tobytes()
    # Every stat but NOT_EQUAL's, and, interreflected, the rays: the points' chunks' own (the
    # scene's vertices' chunks baked rays too, for the bounces).
    rays = {"rays", "direct_rays", "bounce_rays"} if settings["type"] == "interreflected" else set()
    differ = {k for k in whole.stats if t.stats[k] != whole.stats[k]}
    assert differ <= set(NOT_EQUAL) | rays, differ
    assert {"texels_moved", "seams", "estimated_error", "samples_mean", "exact_vertices"} <= set(whole.stats) - differ
    d = t.distributed
    points = d["points"]
    assert points == whole.stats["vertices"]
    rounds = d["rounds"]
    if settings["type"] == "interreflected":
        # Every vertex of the atlas's scene: the scene's 1251 in chunks, then the points' from the first point.
        assert d["chunks"] == -(-1251 // 250) + -(-points // 250)
        assert len(rounds) == 3
        assert d["bytes_per_bounce"] == (1251 + points) * 3 * 9 * 4
    else:
        assert d["chunks"] == -(-points // 250) and len(rounds) == 1
    assert len(set(rounds[0]["workers"])) == 2


def test_a_worker_killed_during_a_texel_bake_leaves_the_same_bytes(cluster, ctx):
    """As the vertex test above, for the points' chunks of a texel bake: the lost chunks are
    baked again on the survivor's own atlas (the same points: the atlas is deterministic)."""
    scene = prt.Scene(ctx)
    scene.load_mesh(TEXELS_OBJ)
    scene.commit()
    settings = dict(type="shadowed", samples=64, seed=11)
    whole = scene.bake_texels(48, 40, **settings)
    chunks = -(-whole.stats["vertices"] // 60)
    killed = []

    def kill_one(fraction):
        if not killed and fraction * chunks >= 1:  # after the first chunk: the other worker holds some
            _kill_busiest_worker(cluster, killed)

    t = prt.distributed.bake(cluster.client, TEXELS_OBJ, texels=(48, 40), chunk_vertices=60, progress=kill_one,
                             **settings)
    assert killed, "no worker was killed"
    assert t.data.tobytes() == whole.data.tobytes()
    assert t.std_error.tobytes() == whole.std_error.tobytes()
    assert t.coverage.tobytes() == whole.coverage.tobytes()
    assert killed[0][0] not in t.distributed["rounds"][-1]["workers"]  # the results came from the survivor
    _replace_killed_worker(cluster, killed)


def test_texel_bake_refuses_denoise(cluster):
    with pytest.raises(ValueError, match="denoise 'auto' is not supported"):
        prt.distributed.bake(cluster.client, TEXELS_OBJ, texels=(16, 16), type="shadowed", sampler="hemisphere",
                             denoise="auto", progress=False)


def test_cli_texels_writes_prt_bakes_files(cluster, cli, tmp_path):
    args = ["--mesh", TEXELS_OBJ, "--env", STUDIO, "--seed", "5", "--type", "shadowed", "--samples", "16",
            "--texels", "40x32", "--gutter", "3"]
    a, b = str(tmp_path / "prt"), str(tmp_path / "dask")
    os.makedirs(a), os.makedirs(b)
    cli("bake", *args, "-o", a, "--gltf", os.path.join(a, "scene.gltf"))
    run = subprocess.run([sys.executable, "-m", "prt.distributed", "bake", *args, "-o", b, "--gltf",
                          os.path.join(b, "scene.gltf"), "--scheduler", cluster.address, "--chunk-vertices", "200"],
                         env=_env(), capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert sorted(os.listdir(a)) == sorted(os.listdir(b))
    assert {"light.txt", "transport_texels.exr", "scene.gltf"} <= set(os.listdir(b))
    for name in os.listdir(a):
        assert read_bytes(os.path.join(a, name)) == read_bytes(os.path.join(b, name)), name
    assert "prt: shadowed" in run.stderr


def test_texel_chunks_rebuilt_after_a_lost_worker_are_the_same(ctx):
    """The rounds' tasks run here, in order, and every shard dropped before the last bounce (as
    when its worker dies): each chunk is rebuilt on the atlas's scene from the kept sources."""
    import numpy as np
    from prt.distributed import _bounce, _forget, _ranges, _start, bake_fields, texel_fields
    scene = prt.Scene(ctx)
    scene.load_mesh(TEXELS_OBJ)
    scene.commit()
    settings = dict(type="interreflected", bounces=2, samples=8, seed=4)
    whole = scene.bake_texels(24, 24, **settings)
    fields, texels = bake_fields(**settings), texel_fields(24, 24)
    atlas = scene.texel_atlas(fields, 24, 24)
    ranges = _ranges(0, atlas.first_point, 500) + _ranges(atlas.first_point, atlas.points, 100)
    results = [_start("rebuild", [TEXELS_OBJ], None, fields, f, n, texels) for f, n in ranges]
    history = [np.concatenate([r[1] for r in results])]
    results = [_bounce("rebuild", [TEXELS_OBJ], None, fields, f, n, history, False, texels) for f, n in ranges]
    history.append(np.concatenate([r[1] for r in results]))
    _forget("rebuild")
    results = [_bounce("rebuild", [TEXELS_OBJ], None, fields, f, n, history, True, texels) for f, n in ranges]
    assert all(r[2] for r in results)  # every chunk rebuilt
    rows = prt.Transport.join([r[1] for (f, _), r in zip(ranges, results) if f >= atlas.first_point])
    t = atlas.finish(rows)
    assert t.data.tobytes() == whole.data.tobytes()
    assert t.std_error.tobytes() == whole.std_error.tobytes()
