"""The homework's calls (prt_homework.h): `homework_bake` (the homework's bake as `prt bake` runs
it: its keywords are the library's option table, run as a job by prt._job), its errors
(`HomeworkBakeError`, naming the stage and the option a failure names), and
`read_homework_scene` (prt_homework_scene_read: the nori prt.xml as a `HomeworkScene`).
prt.homework reads the binding through this module (`from . import _homework_api as prt`), so
Context, Transport and light_read are here too.
"""
import dataclasses
import os

import numpy as np

from ._context import Context  # noqa: F401  (prt.homework's prt.Context)
from ._ffi import Error, _check, _desc, _enum_name, _path, ffi, lib
from ._outputs import light_read  # noqa: F401  (prt.homework's prt.light_read)
from ._transport import Transport  # noqa: F401  (prt.homework's prt.Transport)


@dataclasses.dataclass(frozen=True)
class HomeworkScene:
    """What a bake needs from the homework's prt.xml (prt_homework_scene). Paths are resolved
    relative to the xml; albedo is None when the file gives none.

    >>> hs = prt.read_homework_scene(None, "tests/data/games202/prt.xml")
    >>> hs.type, hs.bounce, hs.sample_count, os.path.basename(hs.mesh)
    ('shadowed', 1, 100, 'mary.obj')
    """
    type: str
    bounce: int
    sample_count: int
    cubemap: str
    mesh: str
    albedo: tuple = None


class HomeworkBakeError(Error):
    """A homework bake failed: `stage` is where ("settings", "output_dir", "project", "load",
    "bake", "write") and `rejected` the option the failure names (None if it names none)."""

    def __init__(self, status, message, stage, rejected):
        super().__init__(status, message)
        self.stage = stage
        self.rejected = rejected

    def __reduce__(self):  # Error's keeps only the status and message
        return (type(self), (self.status, self.message, self.stage, self.rejected))


_STAGES = ("settings", "output_dir", "project", "load", "bake", "write", "done")


def homework_bake(ctx, order=2, scene_xml=None, mesh=None, env=None, output_dir=None, type=None, bounces=None,
                  samples=None, sampler=None, estimator=None, seed=None, albedo=None, layout=None, ldr=None,
                  precision="float", transport_precision="float", progress=None, messages=None,
                  target_error=None, min_samples=None, error_map=False, window="none", window_width=0.0,
                  max_order=None, bake=None, asset_root=None, report=None, gltf=None, texels=None, uv=None,
                  gutter=None, denoise=None):
    """The homework's bake (prt_homework_job_*, prt_homework.h), as `prt bake` runs it: each
    keyword is the option of the same name (prt._job.options()), checked by the library, whose
    messages name the keywords. Settings left None take the xml's value or the library's
    default; order="auto" (with target_error) takes the smallest order whose truncation leaves
    the exit radiance of a sample of vertices within target_error of max_order's (default 16);
    report and gltf: the bake's report and glTF asset, written with the other outputs; texels
    "WxH": a texel bake (uv, gutter). Returns prt._job.run's dict. Raises HomeworkBakeError (a
    prt.Error) naming the stage and the option a failure names (`rejected`).

    bake: None, or bake(fields, vertex_count) -> Transport run in place of prt_bake, with the
    settings prt_bake would be given (bake_fields' dict) and the scene's vertex count; it must
    return what prt_bake would (prt.distributed bakes it on a cluster). What it raises propagates.

    >>> from prt._homework_api import homework_bake
    >>> r = homework_bake(ctx, mesh="tests/data/meshes/bunny_5k.obj", env="data/env/studio.exr",
    ...                   window="nonneg", samples=16, output_dir=tmp)
    >>> sorted(r["files"]), r["vertex_count"]
    (['light.txt', 'transport.prtt', 'transport.txt'], 2501)
    """
    from . import _job
    opts = {}
    for name, value in (("scene", scene_xml), ("mesh", mesh), ("env", env), ("output", output_dir),
                        ("asset_root", asset_root), ("type", type), ("bounces", bounces), ("samples", samples),
                        ("sampler", sampler), ("estimator", estimator), ("seed", seed), ("layout", layout),
                        ("ldr", ldr), ("precision", precision), ("transport_precision", transport_precision),
                        ("target_error", target_error), ("min_samples", min_samples), ("window", window),
                        ("window_width", window_width), ("max_order", max_order), ("order", order),
                        ("report", report), ("gltf", gltf), ("texels", texels), ("uv", uv), ("gutter", gutter),
                        ("denoise", denoise)):
        if value is None:
            continue
        if isinstance(value, (bool, np.bool_)) or (name in ("bounces", "samples", "seed", "min_samples", "max_order",
                                                            "uv", "gutter") and not isinstance(value, (int, np.integer))):
            raise TypeError("%s must be an int, not %r" % (name, value))
        opts[name] = os.fspath(value) if isinstance(value, os.PathLike) else repr(float(value)) \
            if isinstance(value, float) else str(value)
    if albedo is not None:
        opts["albedo"] = ",".join(repr(float(v)) for v in np.broadcast_to(np.asarray(albedo, np.float64), (3,)))
    if error_map:
        opts["error_map"] = None
    return _job.run(ctx, opts, "keywords", progress=progress, messages=messages, bake=bake)


def read_homework_scene(ctx, path):
    """prt_homework_scene_read: the homework's nori scene file. ctx may be None.

    >>> prt.read_homework_scene(ctx, "tests/data/games202/prt.xml").albedo is None
    True
    """
    out = _desc("prt_homework_scene")
    if ctx is None:
        _check(lib.prt_homework_scene_read(ffi.NULL, _path(path), out), path=path)
    else:
        with ctx._lock:
            _check(lib.prt_homework_scene_read(ctx._ptr, _path(path), out), ctx, path)
    return HomeworkScene(
        type=_enum_name("type", out.type),
        bounce=out.bounce, sample_count=out.sample_count,
        cubemap=os.fsdecode(ffi.string(out.cubemap)), mesh=os.fsdecode(ffi.string(out.mesh)),
        albedo=tuple(float(a) for a in out.albedo) if out.has_albedo else None)
