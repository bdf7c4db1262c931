"""python -m prt.distributed bake: `prt bake` on a Dask cluster.

The same flags as `prt bake` (cli/bake.cpp), and the same files byte for byte (light.txt,
transport.txt, transport.prtt; --report's JSON with the same members): the homework's bake
policy is the library's prt_homework_bake, whose bake stage is handed to the cluster
(prt_homework_bake_desc.bake). --scheduler tcp://HOST:PORT joins a running cluster (`dask
scheduler`, `dask worker`); without it a LocalCluster of one single-threaded worker per core is
started for the run. The mesh path must be one every worker can read.
"""
import argparse
import json
import os
import sys
import time

from .._context import Context
from .._ffi import MAX_ORDER, VERSION, Error
from .._homework_api import homework_bake, read_homework_scene
from .._outputs import OutputSet
from . import DEFAULT_CHUNK_VERTICES, bake_on

_TYPES = {"unshadowed": "unshadowed", "shadowed": "shadowed", "interreflected": "interreflected",
          "interreflection": "interreflected"}


def _int_or_auto(lo, hi, what):
    def parse(text):
        if text == "auto":
            return "auto"
        try:
            v = int(text)
        except ValueError:
            v = None
        if v is None or not lo <= v <= hi:
            raise argparse.ArgumentTypeError("%s is neither %d..%d nor auto" % (text, lo, hi))
        return v
    parse.__name__ = what
    return parse


def _positive(text):
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not (v > 0 and v != float("inf")):
        raise argparse.ArgumentTypeError("'%s' is not a number > 0" % text)
    return v


def _albedo(text):
    parts = [p.strip() for p in text.split(",")]
    try:
        v = [float(p) for p in parts]
    except ValueError:
        v = []
    if len(v) not in (1, 3) or not all(0 <= x <= 1 for x in v):
        raise argparse.ArgumentTypeError("'%s': expected R or R,G,B in [0, 1]" % text)
    return v * 3 if len(v) == 1 else v


def parser():
    p = argparse.ArgumentParser(prog="python -m prt.distributed", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bake", help="Bake per-vertex transport on a Dask cluster, as `prt bake` does")
    b.add_argument("scene", nargs="?", metavar="SCENE", help="The homework's nori scene (prt.xml)")
    b.add_argument("--mesh", help="Mesh file (.obj .ply .off .stl .gltf .glb), readable by every worker")
    b.add_argument("--env", help="Environment: cube-map folder or lat-long .exr/.hdr (read on the client)")
    b.add_argument("--type", choices=sorted(_TYPES))
    b.add_argument("--bounces", type=_int_or_auto(0, 64, "bounces"), help="Indirect bounces: 0..64 (auto is refused)")
    b.add_argument("--samples", type=int)
    b.add_argument("--target-error", type=_positive, help="Met per chunk (docs/distributed.md)")
    b.add_argument("--min-samples", type=int)
    b.add_argument("--report", help="Also write prt bake's JSON report to FILE")
    b.add_argument("--error-map", action="store_true")
    b.add_argument("--order", "-l", default="2", type=_int_or_auto(0, MAX_ORDER, "order"))
    b.add_argument("--max-order", type=int)
    b.add_argument("--window", default="none", choices=["none", "hann", "lanczos", "nonneg"])
    b.add_argument("--window-width", type=float, default=0.0)
    b.add_argument("--albedo", type=_albedo)
    b.add_argument("--sampler", choices=["random", "stratified", "fibonacci", "hemisphere", "cosine"])
    b.add_argument("--estimator", choices=["default", "plain", "cv"])
    b.add_argument("--seed", type=int)
    b.add_argument("--layout", choices=["gl", "games202"])
    b.add_argument("--ldr", choices=["srgb", "gamma2.2", "linear"])
    b.add_argument("--precision", default="float", choices=["float", "double"])
    b.add_argument("-o", "--output", help="Output folder (default: the cube-map folder for prt.xml, else .)")
    b.add_argument("--progress", action="store_true", help="Dask's progress bar for each round")
    b.add_argument("--device", help="The workers' prt device (default: their PRT_DEVICE, else the first CPU device)")
    b.add_argument("--scheduler", help="tcp://HOST:PORT of a running Dask scheduler (default: a LocalCluster "
                                       "of all cores)")
    b.add_argument("--chunk-vertices", type=int, default=DEFAULT_CHUNK_VERTICES,
                   help="Vertices per task (default %(default)s)")
    return p


def _report(args, r, stats, sampler, seconds):
    """prt bake's --report (cli/bake.cpp, report_json): the same members in the same order."""
    window = args.window
    param = r["window_parameter"]
    order_auto = args.order == "auto"
    j = {"prt_version": VERSION, "type": r["type"], "order": r["order"],
         "order_mode": "auto" if order_auto else "fixed",
         "max_order": (args.max_order or 16) if order_auto or args.max_order else None,
         "truncation_error": r["truncation_error"],
         "truncation_metric": "sqrt(sum_vc (R_vc(order) - R_vc(max_order))^2 / sum_vc R_vc(max_order)^2), "
                              "R_vc(n) = sum_{k<(n+1)^2} L_kc T_vk: the exit radiance (albedo 1, light unwindowed) "
                              "of the sampled vertices",
         "truncation_vertices": r["truncation_vertices"], "window": window,
         "window_width": param if window in ("hann", "lanczos") else None,
         "window_t": param if window == "nonneg" else None,
         "vertices": r["vertex_count"], "texels": None, "exact_vertices": stats["exact_vertices"],
         "rays": stats["rays"],
         "samples_min": stats["samples_min"], "samples_mean": stats["samples_mean"],
         "samples_max": stats["samples_max"], "estimated_error": stats["estimated_error"],
         "target_error": args.target_error, "bounces": stats["bounces"], "bounce_tail": stats["bounce_tail"],
         "passes": stats["passes"], "bake_seconds": r["bake_seconds"], "sampler": sampler,
         "estimator": args.estimator or "default", "seed": args.seed or 0, "samples": args.samples,
         "min_samples": args.min_samples, "scene": args.scene, "mesh": args.mesh, "env": args.env,
         "output_dir": r["output_dir"], "error_map": r["error_map"], "files": r["files"], "gltf": None,
         "seconds": seconds}
    return "{\n" + ",\n".join("  %s: %s" % (json.dumps(k), json.dumps(v)) for k, v in j.items()) + "\n}\n"


def _summary(r, stats, target_error):
    """prt bake's one-line summary (cli/report.hpp, summary_line)."""
    def count(n):
        return "%d rays" % n if n < 1000 else "%.3g %s rays" % (
            n / 1e3 if n < 1e6 else n / 1e6 if n < 1e9 else n / 1e9, "k" if n < 1e6 else "M" if n < 1e9 else "G")
    e = stats["estimated_error"]
    line = "prt: %s order %d: estimated error %s" % (r["type"], r["order"], "unknown" if e is None else "%.1e" % e)
    if target_error:
        line += " (target %.3g)" % target_error
    line += ", %s, %d of %d vertices exact" % (count(stats["rays"]), stats["exact_vertices"], r["vertex_count"])
    if stats["samples_max"] == 0:
        line += ", no samples"
    elif stats["samples_min"] == stats["samples_max"]:
        line += ", samples %d" % stats["samples_min"]
    else:
        line += ", samples %d..%d (mean %.0f)" % (stats["samples_min"], stats["samples_max"], stats["samples_mean"])
    return line + ", bake %.2f s" % r["bake_seconds"]


def _client(args, stack):
    from distributed import Client, LocalCluster
    if args.scheduler:
        return stack.enter_context(Client(args.scheduler))
    cluster = stack.enter_context(LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                                               processes=True, dashboard_address=None))
    return stack.enter_context(Client(cluster))


def bake(args):
    import contextlib
    started = time.perf_counter()
    if args.bounces == "auto":
        raise SystemExit("prt.distributed: --bounces auto is not supported: the stop is decided from sums over "
                         "every vertex after each bounce; give a number of bounces")
    if args.order == "auto" and args.target_error is None:
        raise SystemExit("prt.distributed: --order auto needs --target-error E")
    if args.scene and (args.mesh or args.env):
        raise SystemExit("prt.distributed: bake: give either SCENE.xml or --mesh and --env, not both")
    if not args.scene and not (args.mesh and args.env):
        raise SystemExit("prt.distributed: bake: give SCENE.xml, or both --mesh FILE and --env ENV")
    ctx = Context()
    mesh = read_homework_scene(ctx, args.scene).mesh if args.scene else args.mesh
    sampler = args.sampler or ("stratified" if args.scene else "default")
    with contextlib.ExitStack() as stack:
        client = _client(args, stack)

        def on_cluster(fields, vertex_count):
            return bake_on(client, [mesh], fields, vertex_count, args.chunk_vertices, progress=args.progress,
                           device=args.device)

        estimator = {None: None, "default": "default", "plain": "plain", "cv": "control_variate"}[args.estimator]
        try:
            r = homework_bake(
                ctx, order=args.order, scene_xml=args.scene, mesh=args.mesh, env=args.env, output_dir=args.output,
                type=_TYPES[args.type] if args.type else None, bounces=args.bounces, samples=args.samples,
                sampler=args.sampler, estimator=estimator, seed=args.seed, albedo=args.albedo, layout=args.layout,
                ldr=args.ldr, precision=args.precision, target_error=args.target_error,
                min_samples=args.min_samples, error_map=args.error_map, window=args.window,
                window_width=args.window_width, max_order=args.max_order, bake=on_cluster)
        except Error as e:
            raise SystemExit("prt.distributed: %s" % e.message)
    if args.report:
        folder, name = os.path.split(os.path.abspath(args.report))
        with OutputSet(None, folder) as outs:
            with open(outs.stage(name), "w", encoding="utf-8") as f:
                f.write(_report(args, r, r["stats"], sampler, time.perf_counter() - started))
    for w in r["warnings"]:
        print("prt: warning: %s" % w, file=sys.stderr)
    print(_summary(r, r["stats"], args.target_error), file=sys.stderr)
    written = [os.path.join(r["output_dir"], n) for n in r["files"]] + ([args.report] if args.report else [])
    print("prt: wrote %s" % ", ".join(written), file=sys.stderr)
    return 0


def main(argv=None):
    args = parser().parse_args(argv)
    return bake(args)


if __name__ == "__main__":
    sys.exit(main())
