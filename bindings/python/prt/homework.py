"""The GAMES202 homework pipeline on top of the thin binding: prt.xml -> light.txt,
transport.txt and transport.prtt, exactly as `prt bake SCENE.xml` writes them (same defaults,
same bytes), plus readers for the homework's two text files (light.txt through the C API,
transport.txt here: the C API writes it but has no reader).

    from prt import homework
    result = homework.bake("scenes/prt.xml", out_dir="out")   # files as `prt bake` writes them
    light, order = homework.read_light("out/light.txt")
"""
import dataclasses
import errno
import os
import tempfile

import numpy as np

from . import _api as prt

__all__ = ["BakeResult", "bake", "read_light", "read_transport_txt"]


@dataclasses.dataclass
class BakeResult:
    scene: object              # prt.Scene, committed
    light: np.ndarray          # ((order+1)^2, 3) float64
    transport: object          # prt.Transport in geometric units, as transport.txt holds it
    radiance_transport: object  # prt.Transport with albedo applied, as transport.prtt holds it
    settings: prt.HomeworkScene
    files: dict                # {"light": path, "transport": path, "binary": path}


def _output_folder(out_dir):
    """Makes sure the bake can write into out_dir before it starts, as `prt bake` does: a missing
    folder whose parent exists is created (one level, like mkdir); otherwise the error names the
    folder. Writability is checked by creating and removing a probe file."""
    if not os.path.isdir(out_dir):
        if os.path.exists(out_dir):
            raise NotADirectoryError(errno.ENOTDIR, "the output folder is not a folder", out_dir)
        parent = os.path.dirname(os.path.abspath(out_dir))
        if not os.path.isdir(parent):
            raise FileNotFoundError(errno.ENOENT, "the output folder does not exist and neither does "
                                    "its parent %s" % parent, out_dir)
        try:
            os.mkdir(out_dir)
        except FileExistsError:  # made meanwhile by someone else: fine if it is a folder
            if not os.path.isdir(out_dir):
                raise
        except OSError as e:
            raise type(e)(e.errno, "cannot create the output folder: %s" % e.strerror, out_dir) from e
    try:
        fd, probe = tempfile.mkstemp(prefix=".prt-write-check-", dir=out_dir)
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        raise type(e)(e.errno, "cannot create files in the output folder: %s" % e.strerror, out_dir) from e


def bake(xml_path, out_dir=None, ctx=None, order=2, type=None, bounces=None, samples=None,
         sampler=None, seed=None, albedo=None, layout="games202", ldr="gamma2.2",
         precision="float", progress=None):
    """Bakes the homework's scene as `prt bake xml_path` does: the xml's type, bounce and
    PRTSampleCount unless given here; the homework's stratified sampler, games202 cube-map
    layout and gamma 2.2 decoding by default; geometric units. Writes light.txt, transport.txt
    (not for a three-channel transport: a coloured interreflection) and transport.prtt (albedo
    applied) into out_dir (default: the cube-map folder, as the homework does); returns a
    BakeResult.

    out_dir is checked before anything is baked: created when missing and its parent exists,
    else FileNotFoundError (NotADirectoryError for a file) naming it; an OSError naming it when
    no file can be created there. bounces, samples, sampler and seed given here go to
    Scene.bake, which refuses those the type does not use (bounces except for interreflected;
    for unshadowed, the sampling options); the xml's values and the defaults are passed only
    where they apply."""
    ctx = ctx or prt.Context()
    hs = prt.read_homework_scene(ctx, xml_path)
    type = type or hs.type
    kind = prt._enum("type", type)
    if albedo is None:
        albedo = hs.albedo if hs.albedo is not None else (1.0, 1.0, 1.0)
    out_dir = hs.cubemap if out_dir is None else os.fspath(out_dir)
    _output_folder(out_dir)
    options = {}  # what the bake reads for this type, as `prt bake` passes it
    if kind == prt.lib.PRT_TRANSPORT_INTERREFLECTED:
        options["bounces"] = hs.bounce
    if kind != prt.lib.PRT_TRANSPORT_UNSHADOWED:
        options.update(samples=hs.sample_count, sampler="stratified", seed=0, precision=precision)
    given = {k: v for k, v in (("bounces", bounces), ("samples", samples), ("sampler", sampler),
                               ("seed", seed)) if v is not None}
    options.update(given)
    light = ctx.project_file(hs.cubemap, order=order, layout=layout, ldr=ldr, precision=precision)
    scene = prt.Scene(ctx)
    scene.load_mesh(hs.mesh)
    scene.commit()
    transport = scene.bake(order=order, type=type, albedo=albedo, units="geometric", progress=progress,
                           **options)
    radiance = transport.apply_albedo(scene, albedo)
    files = {"light": os.path.join(out_dir, "light.txt"), "transport": os.path.join(out_dir, "transport.txt"),
             "binary": os.path.join(out_dir, "transport.prtt")}
    # One set, as `prt bake` writes it: each file staged beside its name, then all of them moved
    # into place together (or, on any failure, none).
    with prt.OutputSet(ctx, out_dir) as outputs:
        prt.light_write(ctx, light, order, outputs.stage("light.txt"))
        if transport.channels == 1:
            transport.write_homework(scene, outputs.stage("transport.txt"))
        else:  # a coloured interreflection: the homework's format has one channel (as `prt bake`)
            files["transport"] = None
        radiance.write(outputs.stage("transport.prtt"), ctx)
    return BakeResult(scene, light, transport, radiance, hs, files)


def read_light(path):
    """light.txt -> (rgb ((order+1)^2, 3) float64, order): prt.light_read without a context."""
    return prt.light_read(None, path)


def read_transport_txt(path):
    """Reads transport.txt: returns (vertex_count, corners) with corners an (3 * triangles,
    (order+1)^2) float64 array, one row per triangle corner in the OBJ's face order."""
    with open(path, encoding="ascii") as f:
        first = f.readline()
        vertex_count = int(first)
        rows = [line.split() for line in f if line.strip()]
    if len(rows) % 3:
        raise ValueError("%s: %d corner lines is not a multiple of 3" % (path, len(rows)))
    return vertex_count, np.array(rows, np.float64).reshape(len(rows), -1)
