"""prt: Precomputed Radiance Transfer baker, Python bindings (cffi over prt.h).

    import prt
    ctx = prt.Context()
    light = ctx.project_file("data/env/studio.exr", order=2)          # (9, 3) float64
    scene = prt.Scene(ctx); scene.load_mesh("bunny.obj"); scene.commit()
    t = scene.bake(order=2, type="shadowed", samples=256, seed=1)     # Transport
    colours = t.radiance(light)                                       # (vertex_count, 3)

Failures raise prt.Error (status, status_name, message). See bindings/python/README.md.
The friendlier prt.xml -> files pipeline is in prt.homework.
"""
from ._context import (Context, ImageWarning, PilotWarning, RayOffsetWarning, RingingWarning, TargetErrorWarning,
                       TexelsWarning, Warning, devices)
from ._ffi import (MAX_ORDER, STATUS, VERSION, Error, FileNotFoundError, InvalidArgumentError, OSError, OutOfMemoryError,
                   PermissionError, ffi, header_path, lib, library_path)
from ._ffi import STATUS as _STATUS
from ._homework_api import HomeworkScene, read_homework_scene
from ._images import light_bands, light_range
from ._outputs import OutputSet, light_format, light_read, light_write, output_write, remove_temporaries
from ._scene import BakeShard, Scene, SceneData
from ._sh import rotation_axis_angle, sh_count, sh_eval, sh_rotate, sh_rotation_blocks, sh_rotation_matrix
from ._texels import TexelTransport
from ._transport import Transport

globals().update(_STATUS)  # prt.OK, prt.ERROR_IO, ... (the prt_status values)

__version__ = VERSION

# After the names above: homework imports prt._homework_api (never this package's names), so there
# is no cycle, and `import prt` is enough for prt.homework.bake(...).
from . import homework  # noqa: E402


def version():
    """The library's version string (prt_version).

    >>> prt.version() == prt.VERSION == prt.__version__
    True
    """
    return VERSION


__all__ = ["BakeShard", "Context", "Error", "FileNotFoundError", "InvalidArgumentError", "OSError", "OutOfMemoryError",
           "PermissionError", "HomeworkScene", "ImageWarning", "PilotWarning", "RayOffsetWarning", "RingingWarning", "TargetErrorWarning", "TexelsWarning", "Warning", "output_write", "MAX_ORDER", "OutputSet", "remove_temporaries", "STATUS", "Scene", "SceneData", "TexelTransport", "Transport",
           "VERSION", "devices", "light_bands", "light_format", "light_range", "light_read", "light_write", "read_homework_scene",
           "rotation_axis_angle", "sh_count", "sh_eval", "sh_rotate", "sh_rotation_blocks",
           "sh_rotation_matrix", "version", "homework"] + sorted(_STATUS)
