"""The GAMES202 homework pipeline on top of the thin binding: prt.xml -> light.txt,
transport.txt and transport.prtt, exactly as `prt bake SCENE.xml` writes them (same defaults,
same bytes), plus readers for the homework's two text files (light.txt through the C API,
transport.txt here: the C API writes it but has no reader).

    from prt import homework
    result = homework.bake("scenes/prt.xml", out_dir="out")   # files as `prt bake` writes them
    light, order = homework.read_light("out/light.txt")
"""
import dataclasses
import os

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


def bake(xml_path, out_dir=None, ctx=None, order=2, type=None, bounces=None, samples=None,
         sampler="stratified", seed=0, albedo=None, layout="games202", ldr="gamma2.2",
         precision="float", progress=None):
    """Bakes the homework's scene as `prt bake xml_path` does: the xml's type, bounce and
    PRTSampleCount unless given here; the homework's stratified sampler, games202 cube-map
    layout and gamma 2.2 decoding by default; geometric units. Writes light.txt, transport.txt
    (not for a three-channel transport: a coloured interreflection) and transport.prtt (albedo
    applied) into out_dir (default: the cube-map folder, as the homework does); returns a
    BakeResult."""
    ctx = ctx or prt.Context()
    hs = prt.read_homework_scene(ctx, xml_path)
    type = type or hs.type
    if albedo is None:
        albedo = hs.albedo if hs.albedo is not None else (1.0, 1.0, 1.0)
    out_dir = hs.cubemap if out_dir is None else os.fspath(out_dir)
    light = ctx.project_file(hs.cubemap, order=order, layout=layout, ldr=ldr, precision=precision)
    scene = prt.Scene(ctx)
    scene.load_mesh(hs.mesh)
    scene.commit()
    transport = scene.bake(order=order, type=type, bounces=hs.bounce if bounces is None else bounces,
                           samples=hs.sample_count if samples is None else samples, sampler=sampler,
                           seed=seed, albedo=albedo, units="geometric", precision=precision,
                           progress=progress)
    radiance = transport.apply_albedo(scene, albedo)
    files = {"light": os.path.join(out_dir, "light.txt"), "transport": os.path.join(out_dir, "transport.txt"),
             "binary": os.path.join(out_dir, "transport.prtt")}
    prt.light_write(ctx, light, order, files["light"])
    if transport.channels == 1:
        transport.write_homework(scene, files["transport"])
    else:  # a coloured interreflection: the homework's format has one channel (as `prt bake`)
        files["transport"] = None
    radiance.write(files["binary"], ctx)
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
