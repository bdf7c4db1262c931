"""The homework's bake as a job of named options (prt_homework_job_*, prt_homework.h): what
`prt bake`, prt.homework.bake and `python -m prt.distributed bake` all run. The library owns the
option table (options()), checks every value, runs the stages, writes the files (with the report
and the glTF asset) and formats the summary line, the list of files written and the report; a
front end only spells the options (flags or keywords) and prints."""
import os

import numpy as np

from . import _homework_api
from ._bake_settings import bake_fields
from ._ffi import _check, _enum_name, ffi, lib
from ._scene import Scene
from ._texels import TexelTransport
from ._transport import Transport

__all__ = ["options", "run", "JobError"]

_STAGES = ("settings", "output_dir", "project", "load", "bake", "write", "done")
_SPELLINGS = {"fields": 0, "flags": 1, "keywords": 2}


JobError = _homework_api.HomeworkBakeError


class OptionError(JobError, ValueError):
    """An option's value the library refused (prt_homework_job_set): a ValueError too."""


def _text(s):
    return None if s == ffi.NULL else ffi.string(s).decode("utf-8", "replace")


def options():
    """The library's option table, in order: dicts with name (the keyword; the flag is --name
    with '-' for '_'), field, short (a one-letter flag or None), positional, value (the value's
    name, None for a flag) and help."""
    out = []
    for i in range(lib.prt_homework_option_count()):
        info = ffi.new("prt_homework_option_info *", {"size": ffi.sizeof("prt_homework_option_info")})
        _check(lib.prt_homework_option_get(i, info))
        short = info.short_name  # a C char: bytes of one byte (b"\\x00" for none)
        short = short.decode() if isinstance(short, bytes) else chr(short)
        short = short if short not in ("", "\x00") else None
        out.append({"name": _text(info.name), "field": _text(info.field), "short": short or None,
                    "positional": bool(info.positional), "value": _text(info.value_name), "help": _text(info.help)})
    return out


def _job_text(job, which):
    n = ffi.new("size_t *")
    _check(lib.prt_homework_job_text(job, which, ffi.NULL, 0, n))
    buf = ffi.new("char[]", n[0] + 1)
    _check(lib.prt_homework_job_text(job, which, buf, n[0] + 1, n))
    return ffi.string(buf).decode("utf-8", "replace")


def run(ctx, opts, spelling="keywords", progress=None, messages=None, bake=None, bake_texels=None):
    """Runs one bake of options `opts` ({name: text, or None for a flag given}), its messages
    naming the options as `spelling` does ("flags": --target-error, "keywords": target_error).
    progress(fraction) -> true cancels; messages(kind, text), kind "stage", "warning" or "note";
    bake(fields, vertex_count) -> Transport in place of prt_bake (prt.distributed's);
    bake_texels(scene, fields, texels) -> TexelTransport in place of prt_bake_texels (scene: the
    job's committed Scene, borrowed, whose context's calls the hook makes without its lock, as
    Scene.texel_atlas(..., _held=True) does; texels: prt_texel_desc's fields). Returns a
    dict: light ((order+1)^2, 3) float64, order, truncation_error, truncation_vertices,
    window_parameter, scene, transport (geometric; None for a texel bake), radiance, files (the
    bake's names), error_map, output_dir, vertex_count, bake_seconds, channels, type, stats,
    warnings, and summary, written (the lines every front end prints). Raises JobError."""
    raised, warnings = [], []
    job_p = ffi.new("prt_homework_job **")
    with ctx._lock:
        _check(lib.prt_homework_job_create(ctx._ptr, _SPELLINGS[spelling], job_p), ctx)
    job = ffi.gc(job_p[0], lib.prt_homework_job_destroy)

    def failed(status, stage="settings", cls=JobError):
        message = ffi.string(lib.prt_last_error(ctx._ptr)).decode("utf-8", "replace")
        return cls(status, message, stage, _text(lib.prt_homework_job_rejected(job)))

    for name, value in opts.items():
        text = ffi.NULL if value is None else ffi.new("char[]", os.fsencode(value) if not isinstance(value, bytes)
                                                      else value)
        with ctx._lock:
            status = lib.prt_homework_job_set(job, name.encode(), text)
            if status != lib.PRT_OK:
                raise failed(status, cls=OptionError)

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
            raise TypeError("the bake hook returned %r, not a prt.Transport" % (t,))
        # A copy the library owns (it destroys it): the Transport stays Python's.
        arr = ffi.new("const prt_transport *[1]", [t._ptr])
        _check(lib.prt_transport_join(arr, 1, out))
        return lib.PRT_OK

    def on_bake_texels(_user, scene, bake_desc, texel_desc, out):
        borrowed = Scene.__new__(Scene)  # the job's, never destroyed here
        borrowed._ptr, borrowed.context, borrowed._committed = scene, ctx, True
        texels = {k: getattr(texel_desc, k) for k in ("width", "height", "uv_set", "gutter")}
        t = bake_texels(borrowed, bake_fields(bake_desc), texels)
        if not isinstance(t, TexelTransport):
            raise TypeError("the bake_texels hook returned %r, not a prt.TexelTransport" % (t,))
        # Handed to the library (which destroys it): the Python object lets go of it.
        raw = t._ptr
        ffi.gc(raw, None)
        out[0] = raw
        return lib.PRT_OK

    def on_bake_error(_type, value, _traceback):
        raised.append(value)
        return lib.PRT_ERROR_CANCELLED

    hooks = ffi.new("prt_homework_job_hooks *", {"size": ffi.sizeof("prt_homework_job_hooks")})
    callbacks = [ffi.callback("prt_progress_fn", on_progress, error=1, onerror=on_error),
                 ffi.callback("prt_homework_message_fn", on_message, onerror=on_message_error)]
    hooks.progress, hooks.message = callbacks
    if bake is not None:
        callbacks.append(ffi.callback("prt_homework_bake_fn", on_bake, onerror=on_bake_error))
        hooks.bake = callbacks[-1]
    if bake_texels is not None:
        callbacks.append(ffi.callback("prt_homework_bake_texels_fn", on_bake_texels, onerror=on_bake_error))
        hooks.bake_texels = callbacks[-1]
    hooks.keep = 1
    result = ffi.new("prt_homework_bake_result *", {"size": ffi.sizeof("prt_homework_bake_result")})
    with ctx._lock:
        _check(lib.prt_homework_job_set_hooks(job, hooks), ctx)
        status = lib.prt_homework_job_run(job, result)
        error = None if status == lib.PRT_OK else failed(status, _STAGES[result.stage])
    try:
        if status == lib.PRT_OK:
            scene = Scene._adopt(ctx, result.scene)
            transport = Transport._adopt(result.transport) if result.transport != ffi.NULL else None
            radiance = Transport._adopt(result.radiance)
        if raised:
            raise raised[0]
        if error is not None:
            raise error
    finally:
        raised.clear()
    rgb, order = ffi.new("const double **"), ffi.new("int *")
    _check(lib.prt_homework_job_light(job, rgb, order))
    n = lib.prt_sh_count(order[0])
    light = np.frombuffer(ffi.buffer(rgb[0], 3 * n * 8), np.float64).reshape(n, 3).copy()
    names = [name for bit, name in ((lib.PRT_HOMEWORK_FILE_LIGHT, "light.txt"),
                                    (lib.PRT_HOMEWORK_FILE_TRANSPORT_TXT, "transport.txt"),
                                    (lib.PRT_HOMEWORK_FILE_PRTT, "transport.prtt"),
                                    (lib.PRT_HOMEWORK_FILE_TEXELS_EXR, "transport_texels.exr")) if result.files & bit]
    return {"light": light, "order": result.order,
            "truncation_error": None if result.truncation_error < 0 else result.truncation_error,
            "truncation_vertices": result.truncation_vertices, "window_parameter": result.window_parameter,
            "scene": scene, "transport": transport, "radiance": radiance, "files": names,
            "error_map": bool(result.files & lib.PRT_HOMEWORK_FILE_ERROR_MAP),
            "output_dir": os.fsdecode(ffi.string(result.output_dir)), "vertex_count": result.vertex_count,
            "bake_seconds": result.bake_seconds, "channels": result.channels,
            "type": _enum_name("type", result.type), "stats": (transport or radiance).stats,
            "warnings": warnings, "summary": _job_text(job, lib.PRT_HOMEWORK_TEXT_SUMMARY),
            "written": _job_text(job, lib.PRT_HOMEWORK_TEXT_WRITTEN)}
