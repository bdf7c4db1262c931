"""python -m prt.distributed bake: `prt bake` on a Dask cluster.

The same options as `prt bake`, read from the library's own table (prt._job.options()), and the
same bake: the library's homework job (prt_homework_job_*) checks them, writes the files byte for
byte as `prt bake` does (light.txt, transport.txt, transport.prtt; with --texels
transport_texels.exr; --report, --gltf) and formats the summary line; only its bake stage is
handed to the cluster (a texel bake's atlas is made on the client, its points baked there). --scheduler tcp://HOST:PORT joins
a running cluster (`dask scheduler`, `dask worker`); without it a LocalCluster of one
single-threaded worker per core is started for the run. The mesh path must be one every worker
can read.
"""
import argparse
import os
import sys

from .. import _job
from .._context import Context
from .._ffi import Error
from .._homework_api import read_homework_scene
from . import DEFAULT_CHUNK_VERTICES, _texel_desc, bake_on, bake_texels_on


def parser():
    p = argparse.ArgumentParser(prog="python -m prt.distributed", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bake", help="Bake per-vertex (or, --texels, per-texel) transport on a Dask cluster, as "
                                    "`prt bake` does")
    for o in _job.options():
        if o["positional"]:
            b.add_argument(o["name"], nargs="?", metavar=o["value"], help=o["help"])
            continue
        flags = ["--" + o["name"].replace("_", "-")] + (["-" + o["short"]] if o["short"] else [])
        if o["value"] is None:
            b.add_argument(*flags, dest=o["name"], action="store_true", default=None, help=o["help"])
        else:
            b.add_argument(*flags, dest=o["name"], metavar=o["value"], help=o["help"])
    b.add_argument("--progress", action="store_true", help="Dask's progress bar for each round")
    b.add_argument("--device", help="The workers' prt device (default: their PRT_DEVICE, else the first CPU device)")
    b.add_argument("--scheduler", help="tcp://HOST:PORT of a running Dask scheduler (default: a LocalCluster "
                                       "of all cores)")
    b.add_argument("--chunk-vertices", type=int, default=DEFAULT_CHUNK_VERTICES,
                   help="Vertices (a texel bake's points) per task (default %(default)s)")
    return p


def _client(args, stack):
    from distributed import Client, LocalCluster
    if args.scheduler:
        return stack.enter_context(Client(args.scheduler))
    cluster = stack.enter_context(LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                                               processes=True, dashboard_address=":0"))
    return stack.enter_context(Client(cluster))


def bake(args):
    import contextlib
    if args.bounces == "auto":
        raise SystemExit("prt.distributed: --bounces auto is not supported: the stop is decided from sums over "
                         "every vertex after each bounce; give a number of bounces")
    opts = {}
    for o in _job.options():
        value = getattr(args, o["name"], None)
        if value is None or value is False:
            continue
        opts[o["name"]] = None if value is True else value
    ctx = Context()
    scene = getattr(args, "scene", None)
    try:
        mesh = read_homework_scene(ctx, scene).mesh if scene else args.mesh
    except Error as e:
        raise SystemExit("prt.distributed: %s" % e.message)
    held = []
    with contextlib.ExitStack() as stack:
        client = None

        def on_cluster(fields, vertex_count):
            return bake_on(client, [mesh], fields, vertex_count, args.chunk_vertices, progress=args.progress,
                           device=args.device)

        def texels_on_cluster(scene, fields, texels):
            # The job's scene is the client's: its atlas (made inside the job's call) finishes.
            atlas = scene.texel_atlas(fields, 0, 0, _texels=_texel_desc(texels), _held=True)
            return bake_texels_on(client, [mesh], fields, texels, atlas=atlas, chunk_vertices=args.chunk_vertices,
                                  progress=args.progress, device=args.device)

        def on_message(kind, text):
            if kind != "stage":
                held.append("prt: %s: %s" % (kind, text))

        if mesh:
            client = _client(args, stack)
        try:
            r = _job.run(ctx, opts, "flags", messages=on_message, bake=on_cluster, bake_texels=texels_on_cluster)
        except Error as e:
            raise SystemExit("prt.distributed: %s" % e.message)
    for line in held:
        print(line, file=sys.stderr)
    print(r["summary"], file=sys.stderr)
    print(r["written"], file=sys.stderr)
    return 0


def main(argv=None):
    args = parser().parse_args(argv)
    return bake(args)


if __name__ == "__main__":
    sys.exit(main())
