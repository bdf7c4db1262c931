"""Devices and contexts: the OpenCL devices (prt_device_get), `Context` (prt_context) with its
device, its warnings and the environment projections it runs (prt_env_project_file, _cube,
_latlong) and prt_light_window, and the lock that lets Python threads share a Context (prt allows
one thread at a time per context, and its error message is read under the same hold).
"""
import threading
import warnings

import numpy as np

from ._ffi import _check, _desc, _enum, _index, _order, _path, _width, ffi, lib
from ._images import _image, _light_array


def _device_dict(info):
    return {
        "platform_index": info.platform_index,
        "device_index": info.device_index,
        "is_cpu": bool(info.is_cpu),
        "has_fp64": bool(info.has_fp64),
        "compute_units": info.compute_units,
        "platform_name": ffi.string(info.platform_name).decode("utf-8", "replace"),
        "device_name": ffi.string(info.device_name).decode("utf-8", "replace"),
        "device_version": ffi.string(info.device_version).decode("utf-8", "replace"),
    }


def devices():
    """The OpenCL devices over all platforms, as dicts (prt_device_get); [] without a runtime.

    >>> isinstance(prt.devices(), list)
    True
    """
    count = ffi.new("int *")
    _check(lib.prt_device_count(count))
    result = []
    for i in range(count[0]):
        info = _desc("prt_device_info")
        _check(lib.prt_device_get(i, info))
        result.append(_device_dict(info))
    return result


class _ContextLock:
    """prt allows one thread at a time per context; calls release the GIL, so Python threads
    sharing a Context take turns here. The call and the read of its error message happen under
    the same hold, so a message is never another thread's. Re-entering from the thread that holds
    it (a progress callback using the baking context) is an error rather than a deadlock."""

    def __init__(self):
        self._lock = threading.Lock()
        self._owner = None

    def __enter__(self):
        if self._owner == threading.get_ident():
            raise RuntimeError("this Context is in use by a call on this thread (a progress "
                               "callback must not use the context it is baking in)")
        self._lock.acquire()
        self._owner = threading.get_ident()

    def __exit__(self, *exc):
        self._owner = None
        self._lock.release()


class Warning(UserWarning):
    """A warning of the library (prt_context_warning); its subclass says its kind
    (prt_context_warning_kind), so that a filter needs no text."""


class RingingWarning(Warning):
    """PRT_WARNING_RINGING: the light's reconstruction dips below -1% of its maximum."""


class ImageWarning(Warning):
    """PRT_WARNING_IMAGE: an image projected as given that looks wrong (a lat-long not 2:1)."""


class TargetErrorWarning(Warning):
    """PRT_WARNING_TARGET_ERROR: a bake's target_error not reached within its caps."""


class PilotWarning(Warning):
    """PRT_WARNING_PILOT: an adaptive bake's pilot too small to see every occluder."""


class RayOffsetWarning(Warning):
    """PRT_WARNING_RAY_OFFSET: the ray offset is large or small against the scene's size."""


class TexelsWarning(Warning):
    """PRT_WARNING_TEXELS: a texel bake's atlas (overlapping charts, corners without UVs)."""


_WARNING_CATEGORIES = {1: RingingWarning, 2: ImageWarning, 3: TargetErrorWarning, 4: PilotWarning,
                       5: RayOffsetWarning, 6: TexelsWarning}


class _Warning(str):
    """A warning's text with its category."""

    def __new__(cls, text, kind):
        self = super().__new__(cls, text)
        self.category = _WARNING_CATEGORIES.get(kind, Warning)
        return self


class Context:
    """prt_context: an OpenCL device with the kernels built, and an Embree device.

    device: None ($PRT_DEVICE, else the first CPU device), "cpu", "gpu", "P:D" or part of the
    "platform / device" name. threads: Embree host threads, 0 = all cores.

    >>> ctx = prt.Context()              # or prt.Context("host"), prt.Context("gpu"), threads=4
    >>> sorted(ctx.device)[:3]
    ['compute_units', 'device_index', 'device_name']
    """

    def __init__(self, device=None, threads=0):
        dev = ffi.new("char[]", device.encode()) if device is not None else ffi.NULL
        desc = _desc("prt_context_desc", device=dev, threads=_index("threads", threads, 0))
        out = ffi.new("prt_context **")
        _check(lib.prt_context_create(desc, out))
        self._ptr = ffi.gc(out[0], lib.prt_context_destroy)
        self._lock = _ContextLock()

    def __repr__(self):
        d = self.device
        return "<prt.Context %s / %s>" % (d["platform_name"], d["device_name"])

    @property
    def device(self):
        """The selected device (prt_context_device) as a dict.

        >>> ctx.device["is_cpu"] in (True, False)
        True
        """
        info = _desc("prt_device_info")
        with self._lock:
            _check(lib.prt_context_device(self._ptr, info), self)
        return _device_dict(info)

    # --- environment projection: each returns ((order+1)^2, 3) float64, out[k, c] = L_k of c.

    def _project(self, call, arg, order, layout, ldr, precision, window="none", window_width=0.0, path=None):
        desc = _desc("prt_project_desc", order=_order(order), layout=_enum("layout", layout),
                     ldr=_enum("ldr", ldr), precision=_enum("precision", precision),
                     window=_enum("window", window), window_width=_width(window_width))
        out = np.empty((max(lib.prt_sh_count(desc.order), 1), 3), np.float64)
        with self._lock:
            _check(call(self._ptr, arg, desc, ffi.from_buffer("double[]", out)), self, path)
            found = self._warnings()
        for w in found:  # the library's warnings (a lat-long that is not 2:1, ringing), as Python warnings
            warnings.warn(w, w.category, stacklevel=3)
        return out

    def _warnings(self):
        """prt_context_warning_count / prt_context_warning: what the last call found suspicious."""
        n = ffi.new("size_t *")
        _check(lib.prt_context_warning_count(self._ptr, n))
        out = []
        for i in range(n[0]):
            msg = ffi.new("const char **")
            kind = ffi.new("prt_warning_kind *")
            _check(lib.prt_context_warning(self._ptr, i, msg))
            _check(lib.prt_context_warning_kind(self._ptr, i, kind))
            out.append(_Warning(ffi.string(msg[0]).decode("utf-8", "replace"), int(kind[0])))
        return out

    # window= on the project_* calls: "none" (default), "hann", "lanczos" or "nonneg"
    # (docs/lighting.md); window_width: W of hann and lanczos (0: the order). With "none", a
    # light that rings below -1% of its maximum warns (UserWarning), naming the window that
    # removes it.

    def project_file(self, path, order=2, layout="gl", ldr="srgb", precision="float", window="none",
                     window_width=0.0):
        """prt_env_project_file: a cube-map folder (posx..negz images) or one lat-long file.

        >>> light = ctx.project_file("data/env/studio.exr", order=2, window="nonneg")
        >>> light.shape, light.dtype                    # light[k, c]: coefficient k of channel c
        ((9, 3), dtype('float64'))
        """
        return self._project(lib.prt_env_project_file, _path(path), order, layout, ldr, precision, window,
                             window_width, path)

    def project_cube(self, faces, order=2, layout="gl", precision="float", ldr=None, window="none",
                     window_width=0.0):
        """prt_env_project_cube: six faces (posx, negx, posy, negy, posz, negz, or a dict with
        those keys), each (n, n), (n, n, 1), (n, n, 3) or (n, n, 4). float16/32/64 faces are
        linear radiance (ldr must be left out); uint8 and uint16 faces are decoded as the
        library decodes PNG files: ldr "srgb" (the default), "gamma2.2" or "linear", over
        code / 255 or code / 65535. Other pixel types are a TypeError.

        >>> face = np.full((8, 8, 3), 0.5, np.float32)              # linear radiance 0.5 everywhere
        >>> light = ctx.project_cube([face] * 6, order=1)
        >>> round(float(light[0, 0] / (0.5 * 2 * np.sqrt(np.pi))), 6)     # L00 = 0.5 * sqrt(4 pi)
        1.0
        """
        if isinstance(faces, dict):
            faces = [faces[k] for k in ("posx", "negx", "posy", "negy", "posz", "negz")]
        faces = list(faces)
        if len(faces) != 6:
            raise ValueError("project_cube needs 6 faces, got %d" % len(faces))
        images = ffi.new("prt_image[6]")
        keep = []  # the face arrays and their pointers, alive until the call returns
        for i, face in enumerate(faces):
            fields, arr = _image(face, "face %d" % i, ldr)
            keep.append((fields["pixels"], arr))
            for k, v in fields.items():
                setattr(images[i], k, v)
        return self._project(lib.prt_env_project_cube, images, order, layout, "srgb", precision, window,
                             window_width)

    def project_latlong(self, image, order=2, precision="float", ldr=None, window="none", window_width=0.0):
        """prt_env_project_latlong: one equirectangular image (conventions §2.2), pixel types
        as project_cube. A width other than twice the height is projected as given (each
        pixel's solid angle follows its row) but warns (UserWarning): it is most likely not a
        lat-long map.

        >>> image = np.ones((16, 32, 3), np.float32)                # 2:1, radiance 1
        >>> round(float(ctx.project_latlong(image, order=2)[0, 0]), 6)    # sqrt(4 pi)
        3.544908
        >>> pixels = np.full((16, 32, 3), 255, np.uint8)            # 8-bit: decoded as sRGB, as a PNG
        >>> round(float(ctx.project_latlong(pixels, order=0)[0, 0]), 6)
        3.544908
        """
        fields, arr = _image(image, "image", ldr)
        img = ffi.new("prt_image *", fields)
        return self._project(lib.prt_env_project_latlong, img, order, "gl", "srgb", precision, window,
                             window_width)

    def light_window(self, light, window, window_width=0.0):
        """prt_light_window: (windowed light, weights w_0..w_order, parameter) for a light
        ((order+1)^2, 3) as the project_* calls return; parameter is W (hann, lanczos), t
        (nonneg: w_l = exp(-t l(l+1))) or 0 (none, which warns as a projection does).

        >>> light = ctx.project_file("data/env/studio.exr", order=2)    # ringing: a RingingWarning
        >>> windowed, weights, t = ctx.light_window(light, "nonneg")
        >>> float(weights[0]), bool(weights[2] < weights[1] < 1)
        (1.0, True)
        """
        arr, order = _light_array(light)
        w = np.empty(order + 1, np.float64)
        p = ffi.new("double *")
        with self._lock:
            _check(lib.prt_light_window(self._ptr, order, _enum("window", window), _width(window_width),
                                        ffi.from_buffer("double[]", arr), ffi.from_buffer("double[]", w), p), self)
            found = self._warnings()
        for msg in found:
            warnings.warn(msg, msg.category, stacklevel=2)
        return arr, w, p[0]
