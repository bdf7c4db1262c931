"""The GAMES202 homework pipeline on top of the thin binding: prt.xml -> light.txt,
transport.txt and transport.prtt, exactly as `prt bake SCENE.xml` writes them (same defaults,
same bytes: both run prt_homework_bake), plus readers for the homework's two text files
(prt_light_read and prt_transport_read_homework).

    from prt import homework
    result = homework.bake("scenes/prt.xml", out_dir="out")   # files as `prt bake` writes them
    light, order = homework.read_light("out/light.txt")
"""
import dataclasses
import errno
import os

import numpy as np

from . import _homework_api as prt

__all__ = ["BakeResult", "bake", "read_light", "read_transport_txt"]


@dataclasses.dataclass
class BakeResult:
    scene: object              # prt.Scene, committed
    light: np.ndarray          # ((order+1)^2, 3) float64
    transport: object          # prt.Transport in geometric units, as transport.txt holds it
    radiance_transport: object  # prt.Transport with albedo applied, as transport.prtt holds it
    settings: prt.HomeworkScene
    files: dict                # {"light": path, "transport": path, "binary": path}


def _folder_error(e, out_dir):
    """The library's output-folder error as the OSError subclass a Python caller expects (and a
    prt.Error still: status and message as the library gave them)."""
    if not os.path.exists(out_dir) and not os.path.isdir(os.path.dirname(os.path.abspath(out_dir))):
        base, code = FileNotFoundError, errno.ENOENT
    elif os.path.exists(out_dir) and not os.path.isdir(out_dir):
        base, code = NotADirectoryError, errno.ENOTDIR
    else:
        base, code = OSError, errno.EACCES
    cls = type("OutputFolderError", (prt.HomeworkBakeError, base), {})
    err = cls.__new__(cls)
    OSError.__init__(err, code, e.message, out_dir)
    err.status, err.status_name, err.message = e.status, e.status_name, e.message
    err.stage, err.rejected = e.stage, e.rejected
    return err


def bake(xml_path, out_dir=None, ctx=None, order=2, type=None, bounces=None, samples=None,
         sampler=None, seed=None, albedo=None, layout="games202", ldr="gamma2.2",
         precision="float", progress=None, target_error=None, min_samples=None, error_map=False):
    """Bakes the homework's scene as `prt bake xml_path` does, through the same library call
    (prt_homework_bake, prt_homework.h): the xml's type, bounce and PRTSampleCount unless given
    here; the homework's stratified sampler, games202 cube-map layout and gamma 2.2 decoding by
    default; geometric units. Writes light.txt, transport.txt (not for a three-channel
    transport: a coloured interreflection) and transport.prtt (albedo applied) into out_dir
    (default: the cube-map folder, as the homework does) as one set; returns a BakeResult.
    precision is the projection's and the transport kernel's. target_error and min_samples are
    Scene.bake's (with target_error, samples is the per-vertex cap and the xml's PRTSampleCount
    does not apply); error_map=True writes transport.prtt with its error map (std_error).

    out_dir is checked before anything is baked: created when missing and its parent exists,
    else FileNotFoundError (NotADirectoryError for a file) naming it; an OSError naming it when
    no file can be created there (each also a prt.Error with the library's message). bounces,
    samples, sampler and seed given here that the type does not use are a ValueError (bounces
    except for interreflected; for unshadowed, the sampling options).

    >>> r = prt.homework.bake("tests/data/games202/prt.xml", out_dir=tmp, ctx=ctx, samples=16)
    >>> r.light.shape, r.transport.units, sorted(r.files)
    ((9, 3), 'geometric', ['binary', 'light', 'transport'])
    """
    ctx = ctx or prt.Context()
    hs = prt.read_homework_scene(ctx, xml_path)
    try:
        r = prt.homework_bake(ctx, order=order, scene_xml=xml_path, output_dir=out_dir, type=type,
                              bounces=bounces, samples=samples, sampler=sampler, seed=seed, albedo=albedo,
                              layout=layout, ldr=ldr, precision=precision, transport_precision=precision,
                              progress=progress, target_error=target_error, min_samples=min_samples,
                              error_map=error_map)
    except prt.HomeworkBakeError as e:
        if e.rejected is not None:
            raise ValueError(e.message + ": leave it out") from e
        if e.stage == "output_dir":
            raise _folder_error(e, hs.cubemap if out_dir is None else os.fspath(out_dir)) from None
        raise
    folder = r["output_dir"]
    files = {"light": os.path.join(folder, "light.txt"),
             "transport": os.path.join(folder, "transport.txt") if "transport.txt" in r["files"] else None,
             "binary": os.path.join(folder, "transport.prtt")}
    return BakeResult(r["scene"], r["light"], r["transport"], r["radiance"], hs, files)


def read_light(path):
    """light.txt -> (rgb ((order+1)^2, 3) float64, order): prt.light_read without a context.

    >>> _ = prt.homework.bake("tests/data/games202/prt.xml", out_dir=tmp, ctx=ctx, samples=16)
    >>> rgb, order = prt.homework.read_light(os.path.join(tmp, "light.txt")); order
    2
    """
    return prt.light_read(None, path)


def read_transport_txt(path, scene):
    """Reads transport.txt for the vertices of `scene` (the scene it was baked from), through
    prt_transport_read_homework: a prt.Transport, one channel, geometric units. Errors name the
    file and line (prt.Error PRT_ERROR_BAD_INPUT).

    >>> r = prt.homework.bake("tests/data/games202/prt.xml", out_dir=tmp, ctx=ctx, samples=16)
    >>> t = prt.homework.read_transport_txt(r.files["transport"], r.scene)
    >>> t.vertex_count == r.scene.vertex_count, t.channels
    (True, 1)
    """
    return prt.Transport.read_homework(path, scene)
