"""prt.distributed on this machine (bench/results/distributed.md): 1 against 2 Dask workers, each
pinned to its own core (taskset) as a one-core "machine", on bunny_5k: shadowed and
interreflected (2 bounces) bakes, the scene load + BVH per worker, the bytes moved and the time
per bounce exchange, the scheduler overhead per chunk, and the model

    time(N) = load + BVH + vertices x samples / (N x rays/s) + bounces x exchange

with rays/s one pinned worker's, checked against the 1- and 2-worker runs. Prints Markdown.

    python3 bench/dask_scaling.py   (needs dask[distributed]; the library: prt/_loader.py finds build/)
"""
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(REPO, "bindings", "python"))
import prt  # noqa: E402
import prt.distributed  # noqa: E402
from distributed import Client  # noqa: E402

MESH = os.path.join(REPO, "tests", "data", "meshes", "bunny_5k.obj")
SHADOWED = dict(type="shadowed", samples=4096, sampler="cosine", seed=1)
INTERREFLECTED = dict(type="interreflected", bounces=2, samples=1024, sampler="cosine", seed=1, albedo=0.8)
REPEATS = 3
CHUNK = 320  # vertices per task: 8 chunks of bunny_5k's 2,501 vertices


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(REPO, "bindings", "python") + os.pathsep + env.get("PYTHONPATH", "")
    env["PRT_LIBRARY"] = prt.library_path
    env.setdefault("POCL_CACHE_DIR", os.path.join(REPO, "build", "pocl-cache"))
    return env


def _port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    def __init__(self, workers, log):
        self.procs = []
        self.address = "tcp://127.0.0.1:%d" % _port()
        self._spawn([], ["scheduler", "--host", "127.0.0.1", "--port", self.address.rsplit(":", 1)[1],
                         "--no-dashboard"], log)
        for i in range(workers):  # worker i on core i: one core per "machine"
            self._spawn(["taskset", "-c", str(i)], ["worker", self.address, "--host", "127.0.0.1", "--nthreads", "1",
                                                    "--no-nanny", "--no-dashboard", "--memory-limit", "0"], log)
        self.client = Client(self.address, timeout=60)
        self.client.wait_for_workers(workers, timeout=60)

    def _spawn(self, pin, args, log):
        self.procs.append(subprocess.Popen(pin + [sys.executable, "-m", "dask"] + args, env=_env(), stdout=log,
                                           stderr=subprocess.STDOUT))

    def close(self):
        self.client.close()
        for p in reversed(self.procs):
            if p.poll() is None:
                os.kill(p.pid, signal.SIGTERM)
                p.wait(10)


def _load_time():
    t0 = time.perf_counter()
    s = prt.Scene(prt.Context())
    s.load_mesh(MESH)
    t1 = time.perf_counter()
    s.commit()
    return t1 - t0, time.perf_counter() - t1


def _noop(i):
    return i


def run(workers, log):
    c = Cluster(workers, log)
    try:
        out = {}
        loads = c.client.run(_load_time)  # each worker: its own load and BVH (cached scenes are others)
        out["load"] = max(v[0] for v in loads.values())
        out["bvh"] = max(v[1] for v in loads.values())
        prt.distributed.bake(c.client, MESH, chunk_vertices=CHUNK, progress=False, type="unshadowed")  # warm: scene cached
        for name, settings in (("shadowed", SHADOWED), ("interreflected", INTERREFLECTED)):
            times = []
            for _ in range(REPEATS):  # the least of a few: the machine is shared
                t0 = time.perf_counter()
                t = prt.distributed.bake(c.client, MESH, chunk_vertices=CHUNK, progress=False, **settings)
                times.append(time.perf_counter() - t0)
            out[name] = min(times)
            out[name + "_rays"] = t.stats["rays"]
            out[name + "_info"] = t.distributed
            out[name + "_bytes"] = t.data.tobytes()
            out["vertices"] = t.vertex_count
        # Scheduler overhead: 200 tasks that do nothing, per task.
        t0 = time.perf_counter()
        c.client.gather(c.client.map(_noop, range(200), pure=False))
        out["per_task"] = (time.perf_counter() - t0) / 200
        # One bounce's exchange: the gathered rows broadcast to every worker.
        prev = np.zeros(t.vertex_count * t.channels * t.coefficient_count, np.float32)
        t0 = time.perf_counter()
        for _ in range(10):
            c.client.scatter(prev, broadcast=True, hash=False)
        out["exchange"] = (time.perf_counter() - t0) / 10
        out["prev_bytes"] = prev.nbytes
        return out
    finally:
        c.close()


def single_core_rays_per_second():
    """rays/s of one pinned core, from a local bake (no Dask) under taskset, in a child process."""
    code = ("import sys, prt; s = prt.Scene(prt.Context()); s.load_mesh(%r); s.commit(); "
            "t = s.bake(**%r); st = t.stats; print(st['rays'] / st['bake_seconds'], st['bake_seconds'])"
            % (MESH, SHADOWED))
    out = subprocess.run(["taskset", "-c", "0", sys.executable, "-c", code], env=_env(), capture_output=True,
                         text=True, check=True).stdout.split()
    return float(out[0]), float(out[1])


def main():
    load = os.getloadavg()[0]
    with tempfile.TemporaryFile("w+") as log:
        rate, local = single_core_rays_per_second()
        one, two = run(1, log), run(2, log)
    for name in ("shadowed", "interreflected"):
        assert one[name + "_bytes"] == two[name + "_bytes"], "1 and 2 workers baked different bytes"
    v = one["vertices"]
    print("# prt.distributed: 1 against 2 Dask workers on this machine\n")
    print("bunny_5k (%d vertices), chunks of %d vertices; each worker pinned to its own core (taskset -c i, "
          "`dask worker --nthreads 1 --no-nanny`), a scheduler on 127.0.0.1. The 2 cores are shared with "
          "the scheduler, the client and whatever else runs (noisy): the least of %d runs each; load average %.1f before the run, "
          "%.1f after. `python3 bench/dask_scaling.py`.\n" % (v, CHUNK, REPEATS, load, os.getloadavg()[0]))
    print("| bake | 1 worker (s) | 2 workers (s) | ratio | model 1 (s) | model 2 (s) |")
    print("|---|---|---|---|---|---|")
    for name, settings in (("shadowed", SHADOWED), ("interreflected", INTERREFLECTED)):
        rays = one[name + "_rays"]
        bounces = settings.get("bounces", 0)
        # The model with the measured parts (the scene is cached by the warm-up: no load in the time).
        tasks = one[name + "_info"]["chunks"] * (1 + bounces)
        m = [prt.distributed.model_seconds(rays, 1, n, rate, 0.0, 0.0, bounces, r["exchange"]) + r["per_task"] * tasks / n
             for n, r in ((1, one), (2, two))]
        print("| %s, %d samples%s, %.3g M rays | %.2f | %.2f | %.2f | %.2f | %.2f |" % (
            name, settings["samples"], ", %d bounces" % bounces if bounces else "", rays / 1e6, one[name], two[name],
            one[name] / two[name], m[0], m[1]))
    print()
    print("| part | measured |")
    print("|---|---|")
    print("| one pinned core, local `Scene.bake` (shadowed above) | %.3g M rays/s (%.2f s) |" % (rate / 1e6, local))
    print("| scene load per worker (OBJ parse) | %.3f s |" % one["load"])
    print("| BVH build per worker | %.3f s |" % one["bvh"])
    print("| scheduler overhead per task (no-op tasks, 1 / 2 workers) | %.2f / %.2f ms |" % (
        1e3 * one["per_task"], 1e3 * two["per_task"]))
    print("| bytes per bounce: gathered to the client | %d (vertices x channels x (order+1)^2 x 4) |" % one["prev_bytes"])
    print("| bytes per bounce: broadcast (x workers) | %d / %d |" % (one["prev_bytes"], 2 * two["prev_bytes"]))
    print("| broadcast of one bounce's rows, 1 / 2 workers | %.2f / %.2f ms |" % (
        1e3 * one["exchange"], 1e3 * two["exchange"]))
    for name in ("shadowed", "interreflected"):
        r = two[name + "_info"]["rounds"]
        print("| %s rounds, 2 workers (s) | %s |" % (name, ", ".join("%.2f" % x["seconds"] for x in r)))


if __name__ == "__main__":
    main()
