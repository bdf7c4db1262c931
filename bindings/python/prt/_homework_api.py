"""The homework's calls (prt_homework.h): `homework_bake` (prt_homework_bake: the homework's bake
policy, as `prt bake` runs it, with its progress, message and bake callbacks), its errors
(`HomeworkBakeError`, naming the stage and any rejected setting), and `read_homework_scene`
(prt_homework_scene_read: the nori prt.xml as a `HomeworkScene`). prt.homework reads the binding
through this module (`from . import _homework_api as prt`), so Context and light_read are here
too.
"""
import dataclasses
import os

import numpy as np

from ._bake_settings import bake_fields
from ._context import Context  # noqa: F401  (prt.homework's prt.Context)
from ._ffi import MAX_ORDER, Error, _check, _desc, _enum, _enum_name, _index, _order, _path, _width, ffi, lib
from ._outputs import light_read  # noqa: F401  (prt.homework's prt.light_read)
from ._scene import Scene
from ._transport import Transport


@dataclasses.dataclass(frozen=True)
class HomeworkScene:
    """What a bake needs from the homework's prt.xml (prt_homework_scene). Paths are resolved
    relative to the xml; albedo is None when the file gives none."""
    type: str
    bounce: int
    sample_count: int
    cubemap: str
    mesh: str
    albedo: tuple = None


_HOMEWORK_SET = {name: getattr(lib, "PRT_HOMEWORK_SET_" + name.upper())
                 for name in ("type", "bounces", "samples", "sampler", "estimator", "seed", "albedo", "layout", "ldr",
                              "target_error", "min_samples")}


class HomeworkBakeError(Error):
    """prt_homework_bake failed: `stage` is where ("settings", "output_dir", "project", "load",
    "bake", "write") and `rejected` the setting the type does not use (None if not that)."""

    def __init__(self, status, message, stage, rejected):
        super().__init__(status, message)
        self.stage = stage
        self.rejected = rejected


_STAGES = ("settings", "output_dir", "project", "load", "bake", "write", "done")


def homework_bake(ctx, order=2, scene_xml=None, mesh=None, env=None, output_dir=None, type=None, bounces=None,
                  samples=None, sampler=None, estimator=None, seed=None, albedo=None, layout=None, ldr=None,
                  precision="float", transport_precision="float", progress=None, messages=None,
                  target_error=None, min_samples=None, error_map=False, window="none", window_width=0.0,
                  max_order=None, bake=None, asset_root=None):
    """prt_homework_bake: the homework's bake policy (prt_homework.h), as `prt bake` runs it.
    Settings left None take the xml's value or the library's default; target_error and
    min_samples as in Scene.bake; error_map=True writes transport.prtt with its error map.
    order="auto" (with target_error) takes the smallest order whose truncation leaves the exit
    radiance of a sample of vertices within target_error of max_order's (default 16); a fixed
    order below a max_order given has its truncation error measured (docs/lighting.md section
    4). window, window_width: the light's band window, as Context.project_file's. asset_root:
    as Scene.load_mesh's, for the mesh (prt_homework_bake_desc.asset_root).
    Returns a dict: light ((order+1)^2, 3) float64, scene (committed), transport (geometric),
    radiance, files (the names written), error_map (whether transport.prtt has one),
    output_dir, vertex_count, bake_seconds, channels, type, stats (the bake's, as
    Transport.stats), warnings (the warning texts, also passed to messages(kind, text) with the
    stage and note texts when given). Raises HomeworkBakeError (a prt.Error) naming the stage
    and any rejected setting.

    bake (prt_homework_bake_desc.bake): None, or bake(fields, vertex_count) -> Transport run in
    place of prt_bake, with the settings prt_bake would be given (bake_fields' dict) and the
    scene's vertex count; it must return what prt_bake would (prt.distributed bakes it on a
    cluster). What it raises propagates."""
    keep = []  # the strings the descriptor points to
    def cstr(v):
        if v is None:
            return ffi.NULL
        c = ffi.new("char[]", _path(v))
        keep.append(c)
        return c
    auto = isinstance(order, str) and order == "auto"
    if isinstance(order, str) and not auto:
        raise ValueError("order must be an int or \"auto\", not %r" % (order,))
    desc = _desc("prt_homework_bake_desc", order=lib.PRT_ORDER_AUTO if auto else _order(order), keep=1,
                 precision=_enum("precision", precision),
                 transport_precision=_enum("precision", transport_precision),
                 window=_enum("window", window), window_width=_width(window_width),
                 max_order=0 if max_order is None else _index("max_order", max_order, 1, MAX_ORDER))
    desc.scene_xml, desc.mesh, desc.env, desc.output_dir = cstr(scene_xml), cstr(mesh), cstr(env), cstr(output_dir)
    desc.asset_root = cstr(asset_root)
    given = {"type": None if type is None else _enum("type", type),
             "bounces": None if bounces is None else _index("bounces", bounces, 0, 64),
             "samples": None if samples is None else _index("samples", samples, 1, 2 ** 26, "uint32"),
             "sampler": None if sampler is None else _enum("sampler", sampler),
             "estimator": None if estimator is None else _enum("estimator", estimator),
             "seed": None if seed is None else _index("seed", seed, ctype="uint64"),
             "layout": None if layout is None else _enum("layout", layout),
             "ldr": None if ldr is None else _enum("ldr", ldr),
             "target_error": None if target_error is None else float(target_error),
             "min_samples": None if min_samples is None else _index("min_samples", min_samples, 1, 2 ** 26,
                                                                     "uint32")}
    desc.error_map = 1 if error_map else 0
    for name, value in given.items():
        if value is not None:
            desc.set |= _HOMEWORK_SET[name]
            setattr(desc, name, value)
    if albedo is not None:
        desc.set |= _HOMEWORK_SET["albedo"]
        desc.albedo = np.broadcast_to(np.asarray(albedo, np.float32), (3,)).tolist()
    light = np.zeros((lib.prt_sh_count(desc.max_order or 16) if auto else lib.prt_sh_count(desc.order), 3),
                     np.float64)
    desc.light = ffi.cast("double *", light.ctypes.data)
    raised, warnings = [], []

    def on_progress(_user, fraction):  # as Scene.bake's: Ctrl-C and exceptions cancel
        return 1 if progress is not None and progress(fraction) else 0

    def on_error(_type, value, _traceback):
        raised.append(value)
        return 1

    def on_message(_user, kind, text):
        text = ffi.string(text).decode("utf-8", "replace")
        if kind == lib.PRT_HOMEWORK_MESSAGE_WARNING:
            warnings.append(text)
        if messages is not None:
            messages({lib.PRT_HOMEWORK_MESSAGE_STAGE: "stage", lib.PRT_HOMEWORK_MESSAGE_WARNING: "warning"}.get(
                kind, "note"), text)

    def on_message_error(_type, value, _traceback):
        raised.append(value)

    def on_bake(_user, scene, bake_desc, out):
        count = ffi.new("size_t *")
        _check(lib.prt_scene_vertex_count(scene, count))
        t = bake(bake_fields(bake_desc), count[0])
        if not isinstance(t, Transport):
            raise TypeError("homework_bake's bake returned %r, not a prt.Transport" % (t,))
        # A copy the library owns (it destroys it): the Transport stays Python's.
        arr = ffi.new("const prt_transport *[1]", [t._ptr])
        _check(lib.prt_transport_join(arr, 1, out))
        return lib.PRT_OK

    def on_bake_error(_type, value, _traceback):
        raised.append(value)
        return lib.PRT_ERROR_CANCELLED

    progress_cb = ffi.callback("prt_progress_fn", on_progress, error=1, onerror=on_error)
    message_cb = ffi.callback("prt_homework_message_fn", on_message, onerror=on_message_error)
    desc.progress = progress_cb
    desc.message = message_cb
    if bake is not None:
        bake_cb = ffi.callback("prt_homework_bake_fn", on_bake, onerror=on_bake_error)
        desc.bake = bake_cb
    result = _desc("prt_homework_bake_result")
    with ctx._lock:
        status = lib.prt_homework_bake(ctx._ptr, desc, result)
        message = ffi.string(lib.prt_last_error(ctx._ptr)).decode("utf-8", "replace")
    try:
        if status == lib.PRT_OK:
            scene = Scene._adopt(ctx, result.scene)
            transport = Transport._adopt(result.transport)
            radiance = Transport._adopt(result.radiance)
        if raised:
            raise raised[0]
        if status != lib.PRT_OK:
            rejected = [k for k, bit in _HOMEWORK_SET.items() if bit == result.rejected]
            raise HomeworkBakeError(status, message, _STAGES[result.stage], rejected[0] if rejected else None)
    finally:
        raised.clear()
    names = [n for bit, n in ((lib.PRT_HOMEWORK_FILE_LIGHT, "light.txt"),
                              (lib.PRT_HOMEWORK_FILE_TRANSPORT_TXT, "transport.txt"),
                              (lib.PRT_HOMEWORK_FILE_PRTT, "transport.prtt")) if result.files & bit]
    light = light[:lib.prt_sh_count(result.order)]
    return {"light": light, "order": result.order,
            "truncation_error": None if result.truncation_error < 0 else result.truncation_error,
            "truncation_vertices": result.truncation_vertices, "window_parameter": result.window_parameter,
            "scene": scene, "transport": transport, "radiance": radiance, "files": names,
            "error_map": bool(result.files & lib.PRT_HOMEWORK_FILE_ERROR_MAP),
            "output_dir": os.fsdecode(ffi.string(result.output_dir)), "vertex_count": result.vertex_count,
            "bake_seconds": result.bake_seconds, "channels": result.channels,
            "type": _enum_name("type", result.type), "stats": transport.stats, "warnings": warnings}


def read_homework_scene(ctx, path):
    """prt_homework_scene_read: the homework's nori scene file. ctx may be None."""
    out = _desc("prt_homework_scene")
    if ctx is None:
        _check(lib.prt_homework_scene_read(ffi.NULL, _path(path), out))
    else:
        with ctx._lock:
            _check(lib.prt_homework_scene_read(ctx._ptr, _path(path), out), ctx)
    return HomeworkScene(
        type=_enum_name("type", out.type),
        bounce=out.bounce, sample_count=out.sample_count,
        cubemap=os.fsdecode(ffi.string(out.cubemap)), mesh=os.fsdecode(ffi.string(out.mesh)),
        albedo=tuple(float(a) for a in out.albedo) if out.has_albedo else None)
