"""The binding proper: one Python name per prt.h entry point, nothing more.

Every C call that can fail goes through `_check()`, which raises `Error` with the library's status
and the message prt_last_error() keeps. Handles are cffi pointers under `ffi.gc`, so C lifetimes
follow Python's; numpy arrays cross the boundary without copies wherever their dtype and layout
already match what prt.h asks for. Calls run in cffi's ABI mode, which releases the GIL around
every C call (bakes and projections included).
"""
import dataclasses
import operator
import os
import threading
import warnings

import numpy as np

from ._loader import load

ffi, lib, _CONSTANTS, library_path, header_path = load()

MAX_ORDER = _CONSTANTS["PRT_MAX_ORDER"]
VERSION = ffi.string(lib.prt_version()).decode()

# Status codes, from the header: prt.ERROR_IO == lib.PRT_ERROR_IO == 3, ...
_STATUS_NAMES = [n for n in dir(lib) if n == "PRT_OK" or n.startswith("PRT_ERROR_")]
STATUS = {n[len("PRT_"):]: getattr(lib, n) for n in _STATUS_NAMES}
globals().update(STATUS)


class Error(Exception):
    """A prt call failed. `status` is the prt_status value, `status_name` its name
    ("PRT_ERROR_IO", ...) and `message` what prt_last_error() said."""

    def __init__(self, status, message):
        self.status = int(status)
        self.status_name = ffi.string(lib.prt_status_string(self.status)).decode()
        self.message = message
        super().__init__("%s: %s" % (self.status_name, message))


def _check(status, ctx=None):
    """Raises Error for a failed status. `ctx` is the Context whose message slot the call used,
    or None for calls that report on the calling thread (no context)."""
    if status == lib.PRT_OK:
        return
    message = ffi.string(lib.prt_last_error(ctx._ptr if ctx is not None else ffi.NULL))
    raise Error(status, message.decode("utf-8", "replace"))


# ---------------------------------------------------------------------------------------------
# Enumerations: Python strings for the C enum values (values read from the header).

def _enum_table(**names):
    return {k: getattr(lib, v) for k, v in names.items()}


_ENUMS = {
    "type": _enum_table(unshadowed="PRT_TRANSPORT_UNSHADOWED", shadowed="PRT_TRANSPORT_SHADOWED",
                        interreflected="PRT_TRANSPORT_INTERREFLECTED",
                        interreflection="PRT_TRANSPORT_INTERREFLECTED"),
    "sampler": _enum_table(default="PRT_SAMPLER_DEFAULT", random="PRT_SAMPLER_RANDOM",
                           stratified="PRT_SAMPLER_STRATIFIED", fibonacci="PRT_SAMPLER_FIBONACCI",
                           hemisphere="PRT_SAMPLER_HEMISPHERE", cosine="PRT_SAMPLER_COSINE"),
    "estimator": _enum_table(default="PRT_ESTIMATOR_DEFAULT", plain="PRT_ESTIMATOR_PLAIN",
                             control_variate="PRT_ESTIMATOR_CONTROL_VARIATE",
                             cv="PRT_ESTIMATOR_CONTROL_VARIATE"),
    "units": _enum_table(radiance="PRT_UNITS_RADIANCE", geometric="PRT_UNITS_GEOMETRIC"),
    "precision": _enum_table(float="PRT_PRECISION_FLOAT", double="PRT_PRECISION_DOUBLE"),
    "layout": _enum_table(gl="PRT_LAYOUT_GL", games202="PRT_LAYOUT_GAMES202"),
    "window": _enum_table(none="PRT_WINDOW_NONE", hann="PRT_WINDOW_HANN", lanczos="PRT_WINDOW_LANCZOS",
                          nonneg="PRT_WINDOW_NONNEG"),
    "ldr": _enum_table(srgb="PRT_LDR_SRGB", gamma22="PRT_LDR_GAMMA22", **{"gamma2.2": "PRT_LDR_GAMMA22"},
                       linear="PRT_LDR_LINEAR"),
}


def _enum(kind, value):
    table = _ENUMS[kind]
    if isinstance(value, str) and value.lower() in table:
        return table[value.lower()]
    raise ValueError("%s must be one of %s, not %r" % (kind, ", ".join(repr(k) for k in table), value))


def _enum_name(kind, value):
    for k, v in _ENUMS[kind].items():
        if v == value:
            return k
    return int(value)


# ---------------------------------------------------------------------------------------------
# Arguments

def _path(path):
    b = os.fsencode(os.fspath(path))
    if b"\0" in b:
        raise ValueError("path %r contains a NUL byte" % (path,))
    return b


_CTYPE_RANGE = {"int": (-2 ** 31, 2 ** 31 - 1), "uint32": (0, 2 ** 32 - 1), "uint64": (0, 2 ** 64 - 1)}


def _index(name, value, lo=None, hi=None, ctype="int", strict=True):
    """value as a Python int for a C `ctype` field or argument. Outside [lo, hi] (strict) or
    outside what the C type holds (always: cffi would raise OverflowError) it is a ValueError
    naming the option and its allowed range [lo, hi] (the C type's where not given). strict=False
    leaves in-range-for-C values outside [lo, hi] to the library's own check (its message)."""
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError("%s must be an integer, not %r" % (name, value)) from None
    c_lo, c_hi = _CTYPE_RANGE[ctype]
    lo = c_lo if lo is None else lo
    hi = c_hi if hi is None else hi
    if (strict and not lo <= v <= hi) or not c_lo <= v <= c_hi:
        raise ValueError("%s must be in [%d, %d], got %d" % (name, lo, hi, v))
    return v


def _bounces(bounces):
    """bounces= of a bake: 0 .. 64, or "auto" (PRT_BOUNCES_AUTO, with target_error)."""
    if isinstance(bounces, str):
        if bounces != "auto":
            raise ValueError("bounces %r is neither 0 .. 64 nor 'auto'" % bounces)
        return lib.PRT_BOUNCES_AUTO
    return _index("bounces", 1 if bounces is None else bounces, 0, 64)


def _order(order):
    """A C int order; outside [0, MAX_ORDER] but within an int the library reports it."""
    return _index("order", order, 0, MAX_ORDER, strict=False)


def _pointer(ctype, arr):
    """A `ctype *` to arr's first element, without a copy. from_buffer (which keeps arr alive
    with the pointer) for contiguous arrays; strided views (rows of an interleaved buffer) are
    addressed directly and the caller keeps arr alive for the call."""
    if arr.flags.c_contiguous:
        return ffi.from_buffer(ctype + "[]", arr)
    return ffi.cast(ctype + " *", arr.__array_interface__["data"][0])


def _rows(a, name, rows=None):
    """An (n, 3) float32 array the C API can read with a row stride: returned as it is when its
    dtype is native float32 and each row's 3 floats are packed (any positive row stride), else
    converted to a packed copy. Returns (array, byte stride)."""
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("%s must have shape (n, 3), got %s" % (name, arr.shape))
    if rows is not None and arr.shape[0] != rows:
        raise ValueError("%s has %d rows but positions has %d" % (name, arr.shape[0], rows))
    f4 = np.dtype(np.float32)
    if not (arr.dtype == f4 and arr.flags.aligned and arr.strides[1] == 4 and arr.strides[0] >= 12):
        arr = np.ascontiguousarray(arr, dtype=f4)
    return arr, (0 if arr.flags.c_contiguous else arr.strides[0])


def _triangles(a):
    """An (m, 3) C-contiguous uint32 index array, converted (range-checked) when needed."""
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("indices must have shape (m, 3), got %s" % (arr.shape,))
    if arr.dtype.kind not in "iu":
        raise TypeError("indices must be integers, not %s" % arr.dtype)
    u4 = np.dtype(np.uint32)
    if arr.dtype != u4:
        if arr.size and (arr.min() < 0 or arr.max() > 0xFFFFFFFF):
            raise ValueError("indices must be in [0, 2^32)")
        arr = arr.astype(u4)
    return np.ascontiguousarray(arr)


def _decode_curve(ldr, c):
    """lib/image/image.cpp's decode_ldr, in double: code value fraction c -> linear radiance."""
    if ldr == lib.PRT_LDR_SRGB:
        return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))
    if ldr == lib.PRT_LDR_GAMMA22:
        return np.power(c, 2.2)
    return c


_LDR_TABLES = {}


def _ldr_table(ldr, bits):
    """Code value -> float32 radiance, as the library decodes 8-bit and 16-bit PNG/JPEG pixels
    (lib/image/image.cpp ldr_table): code / (2^bits - 1) in double, the curve, then float."""
    key = (ldr, bits)
    if key not in _LDR_TABLES:
        codes = np.arange(1 << bits, dtype=np.float64) / float((1 << bits) - 1)
        table = _decode_curve(ldr, codes).astype(np.float32)
        table.flags.writeable = False
        _LDR_TABLES[key] = table
    return _LDR_TABLES[key]


def _pixels(a, name, ldr):
    """The pixel array as prt takes it: float16/32/64 as linear radiance (ldr must be None);
    uint8 and uint16 decoded with `ldr` (None: srgb), as the library decodes PNG files. Any
    other dtype is a TypeError naming it."""
    arr = np.asarray(a)
    kind, size = arr.dtype.kind, arr.dtype.itemsize
    if kind == "f" and size in (2, 4, 8):
        if ldr is not None:
            raise ValueError("ldr=%r applies to uint8 and uint16 images only; %s is %s, which is "
                             "linear radiance (leave ldr out)" % (ldr, name, arr.dtype.name))
        return arr
    if kind == "u" and size in (1, 2):
        table = _ldr_table(_enum("ldr", "srgb" if ldr is None else ldr), 8 * size)
        return table[arr]
    raise TypeError("%s has pixel type %s; expected float16, float32 or float64 (linear radiance) "
                    "or uint8 or uint16 (decoded with ldr=)" % (name, arr.dtype.name))


def _image(a, name, ldr=None):
    """A prt_image over a (h, w), (h, w, 1), (h, w, 3) or (h, w, 4) array (float32 used in place;
    other floats converted; uint8/uint16 decoded, see _pixels), and the array it points into.
    Rows may be strided (a crop of a bigger image); pixels within a row must be packed, else
    the image is copied."""
    arr = np.asarray(a)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3 or arr.shape[2] not in (1, 3, 4):
        raise ValueError("%s must have shape (h, w), (h, w, 1), (h, w, 3) or (h, w, 4), got %s"
                         % (name, np.shape(a)))
    arr = _pixels(arr, name, ldr)
    h, w, c = arr.shape
    f4 = np.dtype(np.float32)
    if not (arr.dtype == f4 and arr.flags.aligned and arr.strides[2] == 4 and arr.strides[1] == 4 * c
            and arr.strides[0] >= 4 * c * w):
        arr = np.ascontiguousarray(arr, dtype=f4)
    img = {"pixels": _pointer("float", arr), "width": w, "height": h, "channels": c,
           "row_stride": arr.strides[0]}
    return img, arr


def _albedo_rows(albedo, n):
    """A grey value or (r, g, b) broadcast to (n, 3); (n, 3) rows as they are."""
    arr = np.asarray(albedo)
    if arr.ndim == 0 or arr.shape == (3,):
        return np.broadcast_to(arr.astype(np.float32), (n, 3))
    if arr.ndim == 1:
        raise ValueError("albedo must be a grey value, (r, g, b) or (n, 3) rows, got shape %s" % (arr.shape,))
    return arr


def _colour_rows(c, what):
    """trimesh colours (uint8 RGBA rows, or one row) -> linear float32 RGB: code / 255 in float,
    as lib/mesh/mesh.cpp divides 8-bit vertex colours. Float colours are taken as they are."""
    arr = np.asarray(c)
    if arr.dtype == np.uint8:
        return arr[..., :3].astype(np.float32) / np.float32(255)
    if arr.dtype.kind == "f":
        return arr[..., :3].astype(np.float32)
    raise TypeError("%s has dtype %s; expected uint8 or float colours" % (what, arr.dtype.name))


def _area_weighted_normals(positions, faces):
    """Per-vertex sum of the adjacent triangles' (double) cross products, normalised; (0, 0, 1)
    for a vertex without area (prt's rule for computed normals)."""
    p = positions.astype(np.float64)
    cross = np.cross(p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]])
    acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(acc, faces[:, k], cross)
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    out = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    np.divide(acc, length, out=out, where=length > 0)
    return out


def _trimesh_arrays(part, normals, want_colours):
    """positions, faces, normals or None, albedo or None for one trimesh geometry."""
    positions = np.asarray(part.vertices)
    faces = np.asarray(part.faces)
    nrm = np.asarray(part.vertex_normals) if normals else None
    visual = getattr(part, "visual", None) if want_colours else None
    kind = getattr(visual, "kind", None)
    if kind == "vertex":
        return positions, faces, nrm, _colour_rows(visual.vertex_colors, "vertex_colors")
    if kind == "texture":
        material = getattr(visual, "material", None)
        colour = getattr(material, "main_color", None)
        if getattr(material, "image", None) is not None:
            warnings.warn("add_trimesh: the mesh's texture is not sampled; its material colour "
                          "is the albedo", stacklevel=3)
        return positions, faces, nrm, None if colour is None else _colour_rows(colour, "main_color")
    if kind != "face":
        return positions, faces, nrm, None  # no colours (kind None), or a kind we do not know
    # Face colours: one vertex per (vertex, colour) pair that a face uses.
    palette, colour_of_face = np.unique(_colour_rows(visual.face_colors, "face_colors"), axis=0,
                                        return_inverse=True)
    colour_of_face = colour_of_face.reshape(-1)
    faces = faces.astype(np.int64)
    keys, new_faces = np.unique(faces * len(palette) + colour_of_face[:, None], return_inverse=True)
    vertex, colour = keys // len(palette), keys % len(palette)
    if len(keys) == len(np.unique(faces)):  # every vertex has one colour: nothing to split
        albedo = np.ones((len(positions), 3), np.float32)  # unused vertices: any valid value
        albedo[vertex] = palette[colour]
        return positions, faces, nrm, albedo
    nrm = (nrm if nrm is not None else _area_weighted_normals(positions, faces))[vertex]
    return positions[vertex], new_faces.reshape(faces.shape), nrm, palette[colour]


def _coefficients(rgb, order=None):
    """rgb as a C-contiguous float64 ((order+1)^2, 3) array; order inferred when None."""
    arr = np.ascontiguousarray(rgb, dtype=np.float64)
    if arr.ndim == 1 and arr.size % 3 == 0:
        arr = arr.reshape(-1, 3)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("coefficients must have shape ((order+1)^2, 3), got %s" % (np.shape(rgb),))
    if order is None:
        order = int(round(np.sqrt(arr.shape[0]))) - 1
        if (order + 1) ** 2 != arr.shape[0]:
            raise ValueError("%d rows is not (order+1)^2" % arr.shape[0])
    order = _order(order)
    if lib.prt_sh_count(order) and lib.prt_sh_count(order) != arr.shape[0]:
        raise ValueError("order %d needs %d rows of coefficients, got %d"
                         % (order, lib.prt_sh_count(order), arr.shape[0]))
    return arr, order


def _desc(ctype, **fields):
    d = ffi.new(ctype + " *")
    d.size = ffi.sizeof(ctype)
    for k, v in fields.items():
        setattr(d, k, v)
    return d


# ---------------------------------------------------------------------------------------------
# Devices and contexts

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
    """The OpenCL devices over all platforms, as dicts (prt_device_get); [] without a runtime."""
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


_WARNING_CATEGORIES = {1: RingingWarning, 2: ImageWarning}


class _Warning(str):
    """A warning's text with its category."""

    def __new__(cls, text, kind):
        self = super().__new__(cls, text)
        self.category = _WARNING_CATEGORIES.get(kind, Warning)
        return self


class Context:
    """prt_context: an OpenCL device with the kernels built, and an Embree device.

    device: None ($PRT_DEVICE, else the first CPU device), "cpu", "gpu", "P:D" or part of the
    "platform / device" name. threads: Embree host threads, 0 = all cores."""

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
        """The selected device (prt_context_device) as a dict."""
        info = _desc("prt_device_info")
        with self._lock:
            _check(lib.prt_context_device(self._ptr, info), self)
        return _device_dict(info)

    # --- environment projection: each returns ((order+1)^2, 3) float64, out[k, c] = L_k of c.

    def _project(self, call, arg, order, layout, ldr, precision, window="none", window_width=0.0):
        desc = _desc("prt_project_desc", order=_order(order), layout=_enum("layout", layout),
                     ldr=_enum("ldr", ldr), precision=_enum("precision", precision),
                     window=_enum("window", window), window_width=_width(window_width))
        out = np.empty((max(lib.prt_sh_count(desc.order), 1), 3), np.float64)
        with self._lock:
            _check(call(self._ptr, arg, desc, ffi.from_buffer("double[]", out)), self)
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
        """prt_env_project_file: a cube-map folder (posx..negz images) or one lat-long file."""
        return self._project(lib.prt_env_project_file, _path(path), order, layout, ldr, precision, window,
                             window_width)

    def project_cube(self, faces, order=2, layout="gl", precision="float", ldr=None, window="none",
                     window_width=0.0):
        """prt_env_project_cube: six faces (posx, negx, posy, negy, posz, negz, or a dict with
        those keys), each (n, n), (n, n, 1), (n, n, 3) or (n, n, 4). float16/32/64 faces are
        linear radiance (ldr must be left out); uint8 and uint16 faces are decoded as the
        library decodes PNG files: ldr "srgb" (the default), "gamma2.2" or "linear", over
        code / 255 or code / 65535. Other pixel types are a TypeError."""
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
        lat-long map."""
        fields, arr = _image(image, "image", ldr)
        img = ffi.new("prt_image *", fields)
        return self._project(lib.prt_env_project_latlong, img, order, "gl", "srgb", precision, window,
                             window_width)

    def light_window(self, light, window, window_width=0.0):
        """prt_light_window: (windowed light, weights w_0..w_order, parameter) for a light
        ((order+1)^2, 3) as the project_* calls return; parameter is W (hann, lanczos), t
        (nonneg: w_l = exp(-t l(l+1))) or 0 (none, which warns as a projection does)."""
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


def _width(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise TypeError("window_width must be a number, not %r" % (v,)) from None
    return v


def _light_array(light):
    """A C-contiguous float64 copy of a ((order+1)^2, 3) light and its order."""
    arr = np.array(light, np.float64, order="C", copy=True)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("light must have shape ((order+1)^2, 3), got %s" % (arr.shape,))
    order = int(round(np.sqrt(arr.shape[0]))) - 1
    if order < 0 or (order + 1) ** 2 != arr.shape[0]:
        raise ValueError("light has %d rows, not a square (order+1)^2" % arr.shape[0])
    return arr, order


def light_bands(light):
    """prt_light_bands: (energy, irradiance), each (order+1, 3): per band l and channel,
    sum_m L_lm^2 and sum_m (A_l L_lm)^2 (clamped-cosine A_l: a diffuse receiver's irradiance)."""
    arr, order = _light_array(light)
    e = np.empty((order + 1, 3), np.float64)
    irr = np.empty((order + 1, 3), np.float64)
    _check(lib.prt_light_bands(order, ffi.from_buffer("double[]", arr), ffi.from_buffer("double[]", e),
                               ffi.from_buffer("double[]", irr)))
    return e, irr


def light_range(light):
    """prt_light_range: (min, max), each (3,), of the light's reconstruction over the window
    check grid (8(L+1) x 16(L+1) directions, poles included)."""
    arr, order = _light_array(light)
    lo = np.empty(3, np.float64)
    hi = np.empty(3, np.float64)
    _check(lib.prt_light_range(order, ffi.from_buffer("double[]", arr), ffi.from_buffer("double[]", lo),
                               ffi.from_buffer("double[]", hi)))
    return lo, hi


# ---------------------------------------------------------------------------------------------
# Scenes

@dataclasses.dataclass(frozen=True)
class SceneData:
    """Scene.data: a scene's flattened meshes (prt_scene_data)."""
    positions: np.ndarray
    normals: np.ndarray
    albedo: np.ndarray
    has_albedo: np.ndarray
    triangles: np.ndarray
    corners: np.ndarray

    def __iter__(self):
        return (getattr(self, f.name) for f in dataclasses.fields(self))  # astuple would deep-copy


def bake_desc(order=2, type="shadowed", samples=None, sampler=None, estimator=None, seed=None, albedo=None,
              units="radiance", precision=None, bounces=None, monte_carlo_unshadowed=None, ray_offset=None,
              target_error=None, min_samples=None):
    """The prt_bake_desc (cdata) of Scene.bake's settings, checked as Scene.bake checks them
    (prt.distributed ships it to its workers as bake_fields)."""
    kind = _enum("type", type)
    given = {k: v for k, v in (("samples", samples), ("sampler", sampler), ("estimator", estimator),
                               ("seed", seed), ("precision", precision), ("bounces", bounces),
                               ("monte_carlo_unshadowed", monte_carlo_unshadowed),
                               ("ray_offset", ray_offset), ("target_error", target_error),
                               ("min_samples", min_samples)) if v is not None}
    name = _enum_name("type", kind)
    unused = {}  # option -> why the library would not read it for this type
    if kind != lib.PRT_TRANSPORT_INTERREFLECTED:
        unused["bounces"] = "applies to type 'interreflected' only, not %r" % name
    if kind != lib.PRT_TRANSPORT_UNSHADOWED:
        unused["monte_carlo_unshadowed"] = "applies to type 'unshadowed' only, not %r" % name
    else:
        unused["target_error"] = unused["min_samples"] = (
            "applies to types 'shadowed' and 'interreflected' only (the unshadowed closed form is exact)")
        for k in ("estimator", "ray_offset"):
            unused[k] = ("does not apply to type 'unshadowed', with or without "
                         "monte_carlo_unshadowed (no rays are traced)")
        if not given.get("monte_carlo_unshadowed"):
            for k in ("samples", "sampler", "seed", "precision"):
                unused[k] = ("does not apply to type 'unshadowed' without monte_carlo_unshadowed=True "
                             "(the closed form samples nothing)")
    if "min_samples" in given and "target_error" not in given:
        unused.setdefault("min_samples", "applies with target_error only (the pilot's samples per vertex)")
    for k in given:
        if k in unused:
            raise ValueError("%s %s: leave it out" % (k, unused[k]))
    if target_error is not None:
        target_error = float(target_error)
        if not (np.isfinite(target_error) and target_error > 0):
            raise ValueError("target_error must be a finite number > 0, got %r" % (target_error,))
    if albedo is None:
        rho = (0.0, 0.0, 0.0)
    else:
        rho = np.broadcast_to(np.asarray(albedo, np.float32), (3,)).tolist()
    desc = _desc("prt_bake_desc", order=_order(order), type=kind,
                 bounces=_bounces(bounces)
                 if kind == lib.PRT_TRANSPORT_INTERREFLECTED else 0,
                 samples=0 if samples is None else _index("samples", samples, 1, 2 ** 26, "uint32"),
                 sampler=_enum("sampler", sampler or "default"),
                 estimator=_enum("estimator", estimator or "default"),
                 seed=_index("seed", 0 if seed is None else seed, ctype="uint64"),
                 monte_carlo_unshadowed=int(bool(monte_carlo_unshadowed)),
                 albedo=rho, units=_enum("units", units), ray_offset=float(ray_offset or 0.0),
                 precision=_enum("precision", precision or "float"),
                 target_error=0.0 if target_error is None else target_error,
                 min_samples=0 if min_samples is None else _index("min_samples", min_samples, 1, 2 ** 26,
                                                                  "uint32"))
    return desc


class Scene:
    """prt_scene: triangle meshes traced by Embree. Keeps its Context alive."""

    def __init__(self, ctx):
        if not isinstance(ctx, Context):
            raise TypeError("Scene(ctx) needs a prt.Context, not %r" % (ctx,))
        out = ffi.new("prt_scene **")
        with ctx._lock:
            _check(lib.prt_scene_create(ctx._ptr, out), ctx)
        # The destructor holds the context's pointer: the scene goes first, whatever the order in
        # which Python drops the two objects (prt.h: a scene is destroyed before its context).
        self._ptr = ffi.gc(out[0], lambda p, _ctx=ctx._ptr, _destroy=lib.prt_scene_destroy: _destroy(p))
        self.context = ctx
        self._committed = False

    @classmethod
    def _adopt(cls, ctx, raw, committed=True):
        """A Scene owning `raw`, a prt_scene made in ctx (prt_homework_bake's kept scene)."""
        if raw == ffi.NULL:
            raise Error(lib.PRT_ERROR_INTERNAL, "prt returned no scene")
        self = cls.__new__(cls)
        self._ptr = ffi.gc(raw, lambda p, _ctx=ctx._ptr, _destroy=lib.prt_scene_destroy: _destroy(p))
        self.context = ctx
        self._committed = committed
        return self

    def __repr__(self):
        return "<prt.Scene %d vertices>" % self.vertex_count

    def add_mesh(self, positions, indices, normals=None, albedo=None, uv=None):
        """prt_scene_add_mesh; returns the index of the mesh's first vertex. positions, normals:
        (n, 3) float32 (strided rows fine; other dtypes/layouts are converted); albedo: None
        (no albedo of its own: the bake's applies), a grey value, (r, g, b) or (n, 3), each in
        [0, 1]; uv: None or (n, 2) texture coordinates, v up (UV set 0 of bake_texels);
        indices: (m, 3) uint32 (other integer types are converted). prt copies the mesh."""
        pos, pos_stride = _rows(positions, "positions")
        n = pos.shape[0]
        tri = _triangles(indices)
        desc = _desc("prt_mesh_desc", positions=_pointer("float", pos), position_stride=pos_stride,
                     vertex_count=n, indices=ffi.from_buffer("uint32_t[]", tri),
                     triangle_count=tri.shape[0])
        keep = [pos, tri]
        if normals is not None:
            nrm, desc.normal_stride = _rows(normals, "normals", n)
            desc.normals = _pointer("float", nrm)
            keep.append(nrm)
        if albedo is not None:
            alb, desc.albedo_stride = _rows(_albedo_rows(albedo, n), "albedo", n)
            desc.albedo = _pointer("float", alb)
            keep.append(alb)
        if uv is not None:
            tex = np.ascontiguousarray(uv, np.float32)
            if tex.shape != (n, 2):
                raise ValueError("uv must be (%d, 2), one (u, v) per vertex, not %r" % (n, tex.shape))
            desc.uv = _pointer("float", tex)
            keep.append(tex)
        first = ffi.new("uint32_t *")
        with self.context._lock:
            _check(lib.prt_scene_add_mesh(self._ptr, desc, first), self.context)
        del keep  # the arrays the descriptor points into lived until here
        return first[0]

    def load_mesh(self, path, asset_root=None):
        """prt_scene_load_mesh (.obj .ply .off .stl .gltf .glb); returns the index of its first vertex.

        The files the mesh file names (a glTF's buffer and image URIs, an OBJ's mtllib) are read
        only when they resolve inside its own folder (after normalising, through symlinks);
        asset_root, a folder, widens that for a trusted pipeline (prt_scene_load_mesh_with,
        prt_mesh_load_desc.asset_root; docs/reliability.md, "Asset references"). A reference
        outside is a prt.Error (PRT_ERROR_BAD_INPUT) naming its URI."""
        first = ffi.new("uint32_t *")
        if asset_root is None:
            with self.context._lock:
                _check(lib.prt_scene_load_mesh(self._ptr, _path(path), first), self.context)
            return first[0]
        root = ffi.new("char[]", _path(asset_root))
        desc = _desc("prt_mesh_load_desc", asset_root=root)
        with self.context._lock:
            _check(lib.prt_scene_load_mesh_with(self._ptr, _path(path), desc, first), self.context)
        del root  # the string the descriptor points to lived until here
        return first[0]

    def add_trimesh(self, mesh, albedo=None, normals=False):
        """Adds a trimesh.Trimesh (or every geometry of a trimesh.Scene, transforms applied).

        Albedo: `albedo` when given (a grey value, (r, g, b) or one row per vertex), else the
        mesh's colours, as load_mesh reads a file's: vertex colours (trimesh's ColorVisuals,
        uint8 RGBA) and face colours as code / 255, linear, like load_mesh's PLY/COFF colours (no
        sRGB decode; alpha ignored); a material's colour (TextureVisuals: `material.main_color`,
        which is the OBJ Kd * 255 for trimesh's OBJ loader, so the Kd back within 1/255, and
        the glTF baseColorFactor) for every vertex; textures are not sampled (a warning).
        trimesh gives a mesh with UVs but no material a default grey material (0.4): pass
        albedo= to override it. A mesh without colours (trimesh's visual.kind None) has no
        albedo of its own. Face colours split each vertex shared by faces of different colours
        into one vertex per colour (as load_mesh does at material boundaries); their normals
        stay those of the shared vertex (area-weighted over all its faces unless normals=True).

        normals=True passes trimesh's vertex normals; False lets prt compute area-weighted ones
        as load_mesh does. Note trimesh merges vertices on load unless process=False, so its
        vertex order is not prt's load_mesh order. Returns the first vertex index."""
        if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
            parts = [mesh]
        elif hasattr(mesh, "dump"):
            parts = list(mesh.dump())
        else:
            raise TypeError("expected a trimesh.Trimesh or trimesh.Scene, not %r" % type(mesh).__name__)
        first = None
        for part in parts:
            positions, faces, nrm, colours = _trimesh_arrays(part, normals, albedo is None)
            f = self.add_mesh(positions, faces, normals=nrm, albedo=colours if albedo is None else albedo)
            first = f if first is None else first
        return first if first is not None else self.vertex_count

    @classmethod
    def from_trimesh(cls, ctx, mesh, albedo=None, normals=False, commit=True):
        """A new scene holding `mesh` (see add_trimesh), committed unless commit=False."""
        scene = cls(ctx)
        scene.add_trimesh(mesh, albedo=albedo, normals=normals)
        if commit:
            scene.commit()
        return scene

    def commit(self):
        """prt_scene_commit: builds the BVH. Call after the last mesh, before baking."""
        with self.context._lock:
            _check(lib.prt_scene_commit(self._ptr), self.context)
        self._committed = True
        return self

    @property
    def data(self):
        """prt_scene_get_data: the scene's flattened meshes as a SceneData of numpy arrays:
        positions, normals (unit), albedo (V, 3) float32; has_albedo (V,) bool; triangles (the
        traced ones) and corners (every triangle as given, transport.txt's order) (T, 3) uint32.
        Read-only views of the scene's memory once it is committed (it cannot change any more);
        copies before, since adding a mesh would move the memory."""
        d = _desc("prt_scene_data")
        with self.context._lock:
            _check(lib.prt_scene_get_data(self._ptr, d), self.context)
            v, t, c = d.vertex_count, d.triangle_count, d.corner_triangle_count
            arrays = SceneData(
                positions=_view(self._ptr, d.positions, (v, 3), np.float32),
                normals=_view(self._ptr, d.normals, (v, 3), np.float32),
                albedo=_view(self._ptr, d.albedo, (v, 3), np.float32),
                has_albedo=_view(self._ptr, d.has_albedo, (v,), np.uint8).view(np.bool_),
                triangles=_view(self._ptr, d.triangles, (t, 3), np.uint32),
                corners=_view(self._ptr, d.corners, (c, 3), np.uint32))
            if not self._committed:
                arrays = SceneData(*(a.copy() for a in arrays))
        return arrays

    @property
    def warnings(self):
        """prt_scene_warning: what loading the meshes dropped or repaired, as a list of str,
        each starting with the mesh's path (e.g. "mary.obj: mtllib Marry.mtl not found: no
        albedo"). Not errors."""
        count = ffi.new("size_t *")
        message = ffi.new("const char **")
        out = []
        with self.context._lock:
            _check(lib.prt_scene_warning_count(self._ptr, count), self.context)
            for i in range(count[0]):
                _check(lib.prt_scene_warning(self._ptr, i, message), self.context)
                out.append(ffi.string(message[0]).decode("utf-8", "replace"))
        return out

    @property
    def vertex_count(self):
        count = ffi.new("size_t *")
        with self.context._lock:
            _check(lib.prt_scene_vertex_count(self._ptr, count), self.context)
        return count[0]

    def bake(self, order=2, type="shadowed", samples=None, sampler=None, estimator=None,
             seed=None, albedo=None, units="radiance", precision=None, bounces=None,
             monte_carlo_unshadowed=None, ray_offset=None, progress=None, target_error=None,
             min_samples=None, _texels=None):
        """prt_bake on the committed scene; returns a Transport.

        type: unshadowed, shadowed, interreflected ("interreflection" is accepted too);
        samples: directions per vertex, 1 .. 2^26 (not given: 1024; with target_error, the most
        per vertex, not given: the library's 65536); sampler: default, random, stratified,
        fibonacci, hemisphere, cosine; estimator: default, plain, control_variate; target_error:
        a finite number > 0, the estimated relative RMS error to reach (Transport.stats) by a
        pilot of min_samples per vertex (1 .. 2^26, not given: 64; only with target_error) and
        more where the error is (shadowed and interreflected only); seed: 0 ..
        2^64-1 (not given: 0); units: radiance, geometric; precision: float, double (not given:
        float); bounces: interreflected only, 0 .. 64 or "auto" (with target_error: as many as the
        target needs; not given: 1, as `prt bake`);
        ray_offset: >= 0, a fraction of the scene's diagonal (not given or 0: the library's
        1e-5); albedo: None (1, 1, 1), a grey value or (r, g, b), for vertices without their own.

        An option the chosen type does not use is a ValueError rather than silently ignored
        (lib/bake/bake.cpp): bounces except for interreflected; monte_carlo_unshadowed except
        for unshadowed; for unshadowed, estimator and ray_offset (no rays are traced), and
        unless monte_carlo_unshadowed=True also samples, sampler, seed and precision (the
        closed form). Out-of-range integers are ValueErrors naming the range.

        progress(fraction) runs on the thread that called bake; returning True cancels (Error
        PRT_ERROR_CANCELLED), raising cancels and the exception propagates from bake(). Ctrl-C
        also cancels a bake (it raises KeyboardInterrupt)."""
        desc = bake_desc(order=order, type=type, samples=samples, sampler=sampler, estimator=estimator, seed=seed,
                         albedo=albedo, units=units, precision=precision, bounces=bounces,
                         monte_carlo_unshadowed=monte_carlo_unshadowed, ray_offset=ray_offset,
                         target_error=target_error, min_samples=min_samples)
        return self._bake(desc, progress, _texels)

    def _bake(self, desc, progress=None, _texels=None):
        """prt_bake with a prt_bake_desc made (Scene.bake) or shipped (bake_fields) already."""
        raised = []

        # Always installed: Python runs signal handlers only while Python code runs, so this is
        # where Ctrl-C reaches a bake (and cancels it) even without a user callback. Whatever
        # the callback raises, even before its first line runs (a KeyboardInterrupt), lands in
        # on_error: the bake is cancelled (return 1) and the exception re-raised below.
        def on_progress(_user, fraction):
            return 1 if progress is not None and progress(fraction) else 0

        def on_error(_type, value, _traceback):
            raised.append(value)
            return 1

        callback = ffi.callback("prt_progress_fn", on_progress, error=1, onerror=on_error)
        desc.progress = callback
        out = ffi.new("prt_transport **")
        with self.context._lock:
            if _texels is None:
                status = lib.prt_bake(self._ptr, desc, out)
            else:
                status = lib.prt_bake_texels(self._ptr, desc, _texels, out)
            try:
                if raised:
                    if out[0] != ffi.NULL:  # not expected (a cancel fails the bake), but no leak
                        lib.prt_transport_destroy(out[0])
                    raise raised[0]
                _check(status, self.context)
            finally:
                raised.clear()  # the traceback refers to this frame: no cycle through `raised`
            found = [] if _texels is None else self.context._warnings()
        for w in found:
            if w.startswith("prt_bake_texels: "):  # what the atlas has wrong (overlaps, missing UVs)
                warnings.warn(w, w.category, stacklevel=3)
        return (Transport if _texels is None else TexelTransport)._adopt(out[0])

    def bake_texels(self, width, height, uv=0, gutter=4, **bake_options):
        """prt_bake_texels: transport at the texel centres of a width x height UV atlas
        (docs/conventions.md section 6) instead of at vertices, with the options of bake() (every
        type, target_error included). uv: the meshes' UV set, 0 (OBJ vt, glTF TEXCOORD_0,
        add_mesh's uv) or 1 (TEXCOORD_1); meshes without it only occlude. gutter: rings of empty
        texels filled around the charts, 0 .. 64 (0: none). Returns a TexelTransport, which
        unpacks as `texels, coverage = scene.bake_texels(...)`: texels (height, width, channels,
        (order+1)^2) float32, row 0 the top of the image (v = 1); coverage (height, width) float32,
        1 baked, 0.5 gutter, 0 empty. Overlapping charts are a UserWarning with the texel count."""
        td = _desc("prt_texel_desc", width=_index("width", width, 1, 16384, "uint32"),
                   height=_index("height", height, 1, 16384, "uint32"), uv_set=_index("uv", uv, 0, 1),
                   gutter=_index("gutter", gutter, 0, 64))
        if td.gutter == 0:
            td.gutter = lib.PRT_GUTTER_NONE
        return self.bake(_texels=td, **bake_options)

    def shard(self, fields, first_vertex, vertex_count):
        """prt_bake_shard_create: a BakeShard of vertices [first_vertex, first_vertex +
        vertex_count) for a bake whose settings are `fields` (bake_fields' dict). Its direct part
        is baked here."""
        desc = bake_desc_of_fields(fields, first_vertex, vertex_count)
        out = ffi.new("prt_bake_shard **")
        with self.context._lock:
            _check(lib.prt_bake_shard_create(self._ptr, desc, out), self.context)
        return BakeShard(self, out[0])


# The prt_bake_desc fields a bake's settings are (no range, no callback): what prt.distributed
# ships to its workers, and what prt_homework_bake_desc.bake is given.
BAKE_FIELDS = ("order", "type", "bounces", "samples", "sampler", "estimator", "seed", "monte_carlo_unshadowed",
               "albedo", "units", "ray_offset", "precision", "target_error", "min_samples")


def bake_fields(desc):
    """The settings of a prt_bake_desc (cdata) as a dict of plain values (BAKE_FIELDS)."""
    out = {k: getattr(desc, k) for k in BAKE_FIELDS}
    out["albedo"] = [float(a) for a in desc.albedo]
    return out


def bake_desc_of_fields(fields, first_vertex=0, vertex_count=0):
    """A prt_bake_desc of bake_fields' dict and a vertex range."""
    unknown = set(fields) - set(BAKE_FIELDS)
    if unknown:
        raise ValueError("not prt_bake_desc settings: %s" % ", ".join(sorted(unknown)))
    return _desc("prt_bake_desc", first_vertex=_index("first_vertex", first_vertex, 0, ctype="uint64"),
                 vertex_count=_index("vertex_count", vertex_count, 0, ctype="uint64"), **fields)


class BakeShard:
    """prt_bake_shard: one vertex range of a sharded bake (prt.h, "Sharded bakes"). For an
    interreflected bake with bounces, each bounce takes every shard's `source()` joined in
    vertex order (`bounce(prev)`); `finish()` gives the range's Transport, the whole bake's rows
    byte for byte."""

    def __init__(self, scene, raw):
        self._scene = scene  # the scene outlives its shards
        self._ptr = ffi.gc(raw, lambda p, _s=scene._ptr, _destroy=lib.prt_bake_shard_destroy: _destroy(p))

    def source(self):
        """prt_bake_shard_source: the range's bounce source, a float32 copy (vertices x channels x
        (order+1)^2 values, flat)."""
        rows, floats = ffi.new("const float **"), ffi.new("size_t *")
        ctx = self._scene.context
        with ctx._lock:
            _check(lib.prt_bake_shard_source(self._ptr, rows, floats), ctx)
            return np.array(_view(self, rows[0], (floats[0],), "<f4"))

    def bounce(self, prev):
        """prt_bake_shard_bounce: one bounce from `prev`, every shard's source joined in order."""
        prev = np.ascontiguousarray(prev, np.float32)
        ctx = self._scene.context
        with ctx._lock:
            _check(lib.prt_bake_shard_bounce(self._ptr, ffi.from_buffer("float[]", prev), prev.size), ctx)

    def finish(self):
        """prt_bake_shard_finish: the range's Transport (once, after every bounce)."""
        out = ffi.new("prt_transport **")
        ctx = self._scene.context
        with ctx._lock:
            _check(lib.prt_bake_shard_finish(self._ptr, out), ctx)
        return Transport._adopt(out[0])


# ---------------------------------------------------------------------------------------------
# Transports

class _View:
    """What a numpy view of C-owned memory points into: it holds the owning object's gc'd
    pointer, so the C buffer lives as long as any view of it, and exposes the buffer to numpy
    read-only (the C API hands out const pointers)."""

    def __init__(self, owner, pointer, shape, typestr):
        self._owner = owner
        self.__array_interface__ = {"shape": shape, "typestr": typestr, "version": 3,
                                    "data": (int(ffi.cast("uintptr_t", pointer)), True)}


def _view(owner, pointer, shape, dtype):
    """A read-only numpy array over C memory at `pointer`, keeping `owner` alive."""
    dtype = np.dtype(dtype)
    if pointer == ffi.NULL or 0 in shape:
        return np.empty(shape, dtype)  # an empty std::vector's data() may be NULL
    return np.asarray(_View(owner, pointer, shape, dtype.str))


_STATS_FIELDS = ("order", "vertices", "exact_vertices", "rays", "samples_min", "samples_max", "samples_mean",
                 "estimated_error", "target_error", "bounces", "passes", "bake_seconds", "bounce_tail")


class Transport:
    """prt_transport: per-vertex transport. `data` is a read-only (vertex_count, channels,
    (order+1)^2) float32 numpy view over the C buffer (no copy), valid as long as it is
    referenced, even after the Transport itself is dropped. `std_error` is the estimated standard
    error of each value of `data`, a view of the same shape, or None when not known (a transport
    read from a file without an error map)."""

    def __init__(self):
        raise TypeError("Transports come from Scene.bake, Transport.read or Transport.apply_albedo")

    @classmethod
    def from_array(cls, data, units="geometric"):
        """prt_transport_create: a transport of (vertex_count, channels, (order+1)^2) values
        (channels 1 or 3), with no recorded type or statistics (as a version 1 .prtt)."""
        a = np.ascontiguousarray(data, np.float32)
        if a.ndim != 3 or a.shape[1] not in (1, 3):
            raise ValueError("data must be (vertex_count, 1 or 3, (order+1)^2), not %s" % (a.shape,))
        order = int(round(a.shape[2] ** 0.5)) - 1
        if (order + 1) ** 2 != a.shape[2]:
            raise ValueError("%d coefficients is not (order+1)^2" % a.shape[2])
        d = _desc("prt_transport_data", order=order, channels=a.shape[1], units=_enum("units", units),
                  vertex_count=a.shape[0])
        d.data = ffi.cast("const float *", a.ctypes.data)
        out = ffi.new("prt_transport **")
        _check(lib.prt_transport_create(d, out))
        return cls._adopt(out[0])

    @classmethod
    def _adopt(cls, raw):
        if raw == ffi.NULL:
            raise Error(lib.PRT_ERROR_INTERNAL, "prt returned no transport")
        self = cls.__new__(cls)
        self._ptr = ffi.gc(raw, lib.prt_transport_destroy)
        info = _desc("prt_transport_info")
        _check(lib.prt_transport_get(self._ptr, info))
        self.order = info.order
        self.channels = info.channels
        self.units = _enum_name("units", info.units)
        self.vertex_count = info.vertex_count
        shape = (info.vertex_count, info.channels, lib.prt_sh_count(info.order))
        self.data = _view(self._ptr, info.data, shape, "<f4")
        self.std_error = None if info.std_error == ffi.NULL else _view(self._ptr, info.std_error, shape, "<f4")
        return self

    @property
    def stats(self):
        """prt_transport_stats: what the bake did and the error it left, as a dict of the
        prt_bake_stats fields: type (a string), order, vertices, exact_vertices, rays,
        samples_min, samples_max, samples_mean, estimated_error (the relative RMS error
        sqrt(sum se^2) / sqrt(sum T^2); None when not known: read from a file without an error
        map), target_error (None when the bake had none), bounces, passes, bake_seconds (0 when
        read from a file), bounce_tail (the estimated relative RMS of the bounces not done; None
        when not known)."""
        st = _desc("prt_bake_stats")
        _check(lib.prt_transport_stats(self._ptr, st))
        out = {"type": _enum_name("type", st.type)}
        for name in _STATS_FIELDS:
            out[name] = getattr(st, name)
        if out["estimated_error"] < 0:
            out["estimated_error"] = None
        if out["target_error"] == 0:
            out["target_error"] = None
        if out["bounce_tail"] < 0:
            out["bounce_tail"] = None
        return out

    @classmethod
    def join(cls, parts):
        """prt_transport_join: the Transports of consecutive vertex ranges of one bake, in order,
        as one (the whole bake's bytes when they cover it; stats added up)."""
        parts = list(parts)
        if not all(isinstance(p, Transport) for p in parts):
            raise TypeError("Transport.join takes prt.Transports")
        arr = ffi.new("const prt_transport *[]", [p._ptr for p in parts] or 1)
        out = ffi.new("prt_transport **")
        _check(lib.prt_transport_join(arr, len(parts), out))
        return cls._adopt(out[0])

    def encode(self):
        """prt_transport_encode: everything the transport holds as bytes, for another process of
        the same prt build (Transports pickle through it)."""
        n = ffi.new("size_t *")
        _check(lib.prt_transport_encode(self._ptr, ffi.NULL, 0, n))
        buf = bytearray(n[0])
        _check(lib.prt_transport_encode(self._ptr, ffi.from_buffer(buf), len(buf), n))
        return bytes(buf)

    @classmethod
    def decode(cls, data):
        """prt_transport_decode: a Transport from encode()'s bytes."""
        data = bytes(data)
        out = ffi.new("prt_transport **")
        _check(lib.prt_transport_decode(ffi.from_buffer(data), len(data), out))
        return cls._adopt(out[0])

    def __reduce__(self):
        return (Transport.decode, (self.encode(),))

    def __repr__(self):
        return "<prt.Transport order %d, %d channel(s), %s, %d vertices>" % (
            self.order, self.channels, self.units, self.vertex_count)

    @property
    def coefficient_count(self):
        return lib.prt_sh_count(self.order)

    def write(self, path, ctx=None, error_map=False):
        """prt_transport_write: the binary .prtt file (docs/formats.md), atomically. With
        error_map=True, prt_transport_write_error_map: the file holds std_error too (an Error
        PRT_ERROR_INVALID_ARGUMENT when it is None)."""
        call = lib.prt_transport_write_error_map if error_map else lib.prt_transport_write
        if ctx is None:
            _check(call(ffi.NULL, self._ptr, _path(path)))
        else:
            with ctx._lock:
                _check(call(ctx._ptr, self._ptr, _path(path)), ctx)

    def write_gltf(self, path, scene, light=None):
        """prt_transport_write_gltf: the bake inside a glTF 2.0 asset (docs/formats.md, "glTF
        output"): a .glb for a path ending in .glb, else a .gltf with its buffer embedded. scene
        is the Scene it was baked from (all of it); light (None, or a ((L+1)^2, 3) array) is
        recorded in the primitive's extras.prt with its order L."""
        if not isinstance(scene, Scene):
            raise TypeError("scene must be a prt.Scene, not %r" % (scene,))
        if light is None:
            ptr, order, keep = ffi.NULL, 0, None
        else:
            keep, order = _light_array(light)
            ptr = ffi.from_buffer("double[]", keep)
        ctx = scene.context
        with ctx._lock:
            _check(lib.prt_transport_write_gltf(ctx._ptr, self._ptr, scene._ptr, ptr, order, _path(path)), ctx)

    def write_exr(self, path, ctx=None):
        """prt_transport_write_exr: a texel bake as transport_texels.exr (docs/formats.md,
        "Texel transport"), atomically; a per-vertex transport is an Error
        PRT_ERROR_INVALID_ARGUMENT."""
        if ctx is None:
            _check(lib.prt_transport_write_exr(ffi.NULL, self._ptr, _path(path)))
        else:
            with ctx._lock:
                _check(lib.prt_transport_write_exr(ctx._ptr, self._ptr, _path(path)), ctx)

    @classmethod
    def read(cls, ctx, path):
        """prt_transport_read: a .prtt file, every field validated. ctx may be None."""
        out = ffi.new("prt_transport **")
        if ctx is None:
            _check(lib.prt_transport_read(ffi.NULL, _path(path), out))
        else:
            with ctx._lock:
                _check(lib.prt_transport_read(ctx._ptr, _path(path), out), ctx)
        return cls._adopt(out[0])

    @classmethod
    def read_exr(cls, ctx, path):
        """prt_transport_read_exr: a texel bake's transport_texels.exr as a TexelTransport, every
        attribute and channel validated. ctx may be None."""
        out = ffi.new("prt_transport **")
        if ctx is None:
            _check(lib.prt_transport_read_exr(ffi.NULL, _path(path), out))
        else:
            with ctx._lock:
                _check(lib.prt_transport_read_exr(ctx._ptr, _path(path), out), ctx)
        return TexelTransport._adopt(out[0])

    @classmethod
    def read_homework(cls, path, scene):
        """prt_transport_read_homework: the homework's transport.txt, for the vertices of `scene`
        (the scene it was baked from: its corners map lines to vertices, and a vertex's corners
        must agree). One channel, geometric units. Errors name the file and line (Error
        PRT_ERROR_BAD_INPUT, PRT_ERROR_IO)."""
        ctx = scene.context
        out = ffi.new("prt_transport **")
        with ctx._lock:
            _check(lib.prt_transport_read_homework(ctx._ptr, _path(path), scene._ptr, out), ctx)
        return cls._adopt(out[0])

    def write_homework(self, scene, path):
        """prt_transport_write_homework: the homework's transport.txt for a geometric-units
        transport baked from `scene` (one line per triangle corner)."""
        ctx = scene.context
        with ctx._lock:
            _check(lib.prt_transport_write_homework(ctx._ptr, self._ptr, scene._ptr, _path(path)), ctx)

    def apply_albedo(self, scene, albedo=None):
        """prt_transport_apply_albedo: radiance-units transport from this geometric one, with each
        vertex's own albedo, else `albedo` (None: 1, 1, 1; a grey value or (r, g, b))."""
        rho = ffi.NULL if albedo is None else ffi.new(
            "float[3]", np.broadcast_to(np.asarray(albedo, np.float32), (3,)).tolist())
        out = ffi.new("prt_transport **")
        ctx = scene.context
        with ctx._lock:
            _check(lib.prt_transport_apply_albedo(self._ptr, scene._ptr, rho, out), ctx)
        return Transport._adopt(out[0])

    def radiance(self, light):
        """Outgoing radiance per vertex, (vertex_count, 3) float64: sum_k L_k T_k per channel,
        for light coefficients ((order+1)^2, 3) as the project_* calls return (radiance units
        only: apply_albedo a geometric transport first)."""
        if self.units != "radiance":
            raise ValueError("radiance() needs a radiance-units transport; call apply_albedo(scene) first")
        light = np.asarray(light, np.float64)
        if light.shape != (self.coefficient_count, 3):
            raise ValueError("light must have shape (%d, 3), got %s" % (self.coefficient_count, light.shape))
        t = self.data.astype(np.float64)
        if self.channels == 1:
            return t[:, 0, :] @ light
        return np.einsum("vck,kc->vc", t, light)


# ---------------------------------------------------------------------------------------------
# Spherical harmonics on the host

class TexelTransport(Transport):
    """A texel bake (Scene.bake_texels): a Transport of width x height rows, with `texels`, a
    read-only (height, width, channels, (order+1)^2) float32 view of `data`, and `coverage`, a
    read-only (height, width) float32 view (1 baked, 0.5 gutter, 0 empty). Unpacks as
    (texels, coverage)."""

    @classmethod
    def _adopt(cls, raw):
        self = super()._adopt(raw)
        info = _desc("prt_transport_info")
        _check(lib.prt_transport_get(self._ptr, info))
        self.width, self.height = info.texel_width, info.texel_height
        self.texels = self.data.reshape(self.height, self.width, self.channels, self.coefficient_count)
        self.coverage = _view(self._ptr, info.coverage, (self.height, self.width), "<f4")
        return self

    def __iter__(self):
        return iter((self.texels, self.coverage))

    def __repr__(self):
        return "<prt.TexelTransport order %d, %d channel(s), %s, %d x %d texels>" % (
            self.order, self.channels, self.units, self.width, self.height)


def sh_count(order):
    """(order+1)^2, or 0 when order is outside [0, MAX_ORDER]."""
    return lib.prt_sh_count(_order(order))


def sh_eval(order, direction):
    """prt_sh_eval: the (order+1)^2 real SH basis functions (conventions §1) at a direction (3,)
    -> ((order+1)^2,), or at each row of an (n, 3) array -> (n, (order+1)^2). float64."""
    order = _order(order)
    d = np.asarray(direction, np.float64)
    if d.shape[-1:] != (3,) or d.ndim > 2:
        raise ValueError("direction must have shape (3,) or (n, 3), got %s" % (d.shape,))
    rows = d.reshape(-1, 3)
    k = max(lib.prt_sh_count(order), 1)
    out = np.empty((rows.shape[0], k), np.float64)
    base = ffi.from_buffer("double[]", out)
    for i, (x, y, z) in enumerate(rows.tolist()):
        _check(lib.prt_sh_eval(order, x, y, z, base + i * k))
    return out[0] if d.ndim == 1 else out


def _rotation(rotation):
    """A 3x3 rotation as the C API takes it: 9 doubles, row-major, acting on column vectors."""
    r = np.ascontiguousarray(rotation, np.float64)
    if r.shape not in ((3, 3), (9,)):
        raise ValueError("rotation must be a 3x3 matrix, got shape %s" % (r.shape,))
    return r


def rotation_axis_angle(axis, degrees):
    """prt_rotation_axis_angle: the right-handed rotation by `degrees` about `axis`, (3, 3)
    float64 (exact at multiples of 90 degrees)."""
    x, y, z = (float(v) for v in np.asarray(axis, np.float64).reshape(3))
    out = np.empty((3, 3), np.float64)
    _check(lib.prt_rotation_axis_angle(x, y, z, float(degrees), ffi.from_buffer("double[]", out)))
    return out


def sh_rotation_blocks(order, rotation):
    """prt_sh_rotation_matrix: M(R) as its band blocks, a list of (2l+1, 2l+1) float64 views
    into the one packed buffer the C call fills; block l rotates coefficients l^2..(l+1)^2-1.
    Rotating an environment by R gives L'(w) = L(R^-1 w), coefficients L' = M(R) L."""
    order = _order(order)
    r = _rotation(rotation)
    packed = np.empty(max(lib.prt_sh_rotation_size(order), 1), np.float64)
    _check(lib.prt_sh_rotation_matrix(order, ffi.from_buffer("double[]", r), ffi.from_buffer("double[]", packed)))
    blocks, start = [], 0
    for l in range(order + 1):
        n = 2 * l + 1
        blocks.append(packed[start:start + n * n].reshape(n, n))
        start += n * n
    return blocks


def sh_rotation_matrix(order, rotation):
    """M(R) as one dense ((order+1)^2, (order+1)^2) block-diagonal float64 matrix."""
    blocks = sh_rotation_blocks(order, rotation)
    n = sh_count(order)
    m = np.zeros((n, n), np.float64)
    for l, b in enumerate(blocks):
        m[l * l:(l + 1) ** 2, l * l:(l + 1) ** 2] = b
    return m


def sh_rotate(coefficients, rotation, axis=0):
    """prt_sh_rotate: rotates SH coefficients along `axis` by R (L' = M(R) L): axis 0 for a
    ((order+1)^2, 3) light, -1 for a transport's (vertices, channels, (order+1)^2) data. One C
    call over every other axis as its channels; returns a new float64 array."""
    c = np.asarray(coefficients, np.float64)
    moved = np.moveaxis(c, axis, 0)
    n = moved.shape[0]
    order = int(round(np.sqrt(n))) - 1
    if (order + 1) ** 2 != n:
        raise ValueError("axis %d has %d entries, not (order+1)^2" % (axis, n))
    flat = np.ascontiguousarray(moved.reshape(n, -1))  # in[channels * k + c]
    out = np.empty_like(flat)
    r = _rotation(rotation)
    _check(lib.prt_sh_rotate(order, flat.shape[1], ffi.from_buffer("double[]", r),
                             ffi.from_buffer("double[]", flat), ffi.from_buffer("double[]", out)))
    return np.moveaxis(out.reshape(moved.shape), 0, axis)


# ---------------------------------------------------------------------------------------------
# The homework's files

def light_format(rgb, order=None):
    """prt_light_format: the homework's light.txt text for coefficients ((order+1)^2, 3)."""
    arr, order = _coefficients(rgb, order)
    ptr = ffi.from_buffer("double[]", arr)
    length = ffi.new("size_t *")
    _check(lib.prt_light_format(ptr, order, ffi.NULL, 0, length))
    buf = ffi.new("char[]", length[0] + 1)
    _check(lib.prt_light_format(ptr, order, buf, length[0] + 1, length))
    return ffi.string(buf, length[0]).decode()


class OutputSet:
    """prt_output_set: files that replace their old versions together, or not at all.

        with prt.OutputSet(ctx, "out") as outs:       # creates "out" (one level), checks it
            prt.light_write(ctx, light, 2, outs.stage("light.txt"))
            t.write(outs.stage("transport.prtt"), ctx)
        # committed at the end of the block (under a lock on the folder); on an exception
        # nothing is replaced and the staged files are removed.
    """

    def __init__(self, ctx, folder):
        self._ctx = ctx
        p = ffi.new("prt_output_set **")
        if ctx is None:
            _check(lib.prt_output_set_create(ffi.NULL, _path(folder), p))
        else:
            with ctx._lock:
                _check(lib.prt_output_set_create(ctx._ptr, _path(folder), p), ctx)
        self._ptr = ffi.gc(p[0], lib.prt_output_set_destroy)
        self.folder = os.fspath(folder)

    def _call(self, fn, *args):
        if self._ctx is None:
            _check(fn(self._ptr, *args))
        else:
            with self._ctx._lock:
                _check(fn(self._ptr, *args), self._ctx)

    def stage(self, name):
        """prt_output_set_stage: the temporary path to write output `name` to."""
        out = ffi.new("const char **")
        self._call(lib.prt_output_set_stage, os.fsencode(name), out)
        return os.fsdecode(ffi.string(out[0]))

    def commit(self):
        """prt_output_set_commit: every staged file onto its name, together."""
        self._call(lib.prt_output_set_commit)

    def close(self):
        """Removes the staged files of an uncommitted set (prt_output_set_destroy)."""
        if self._ptr is not None:
            ffi.release(self._ptr)
            self._ptr = None

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                self.commit()
        finally:
            self.close()


def remove_temporaries():
    """prt_remove_temporaries: removes the temporary files this process's writers hold now."""
    lib.prt_remove_temporaries()


def output_write(ctx, path, data):
    """prt_output_write: bytes written to path by the output rule (atomically replaced, links
    followed, devices written directly; docs/reliability.md section 10)."""
    data = bytes(data)

    def produce(_user, stream):
        return lib.prt_output_stream_write(stream, data, len(data))

    cb = ffi.callback("prt_output_fn", produce, error=lib.PRT_ERROR_INTERNAL)
    ptr = ctx._ptr if ctx is not None else ffi.NULL
    _check(lib.prt_output_write(ptr, _path(path), cb, ffi.NULL), ctx)


def light_write(ctx, rgb, order, path):
    """prt_light_write: the homework's light.txt, atomically. ctx may be None."""
    arr, order = _coefficients(rgb, order)
    ptr = ffi.from_buffer("double[]", arr)
    if ctx is None:
        _check(lib.prt_light_write(ffi.NULL, ptr, order, _path(path)))
    else:
        with ctx._lock:
            _check(lib.prt_light_write(ctx._ptr, ptr, order, _path(path)), ctx)


def light_read(ctx, path):
    """prt_light_read: the homework's light.txt (its 6-digit files or prt's 9-digit ones).
    Returns (rgb ((order+1)^2, 3) float64, order). ctx may be None."""
    buf = np.empty((sh_count(MAX_ORDER), 3), np.float64)  # what any valid file fits in
    order = ffi.new("int *")
    args = (_path(path), ffi.from_buffer("double[]", buf), buf.size, order)
    if ctx is None:
        _check(lib.prt_light_read(ffi.NULL, *args))
    else:
        with ctx._lock:
            _check(lib.prt_light_read(ctx._ptr, *args), ctx)
    return buf[:sh_count(order[0])], order[0]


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


class HomeworkBakeError(Error):
    """A homework bake failed: `stage` is where ("settings", "output_dir", "project", "load",
    "bake", "write") and `rejected` the option the failure names (None if it names none)."""

    def __init__(self, status, message, stage, rejected):
        super().__init__(status, message)
        self.stage = stage
        self.rejected = rejected


_STAGES = ("settings", "output_dir", "project", "load", "bake", "write", "done")


def homework_bake(ctx, order=2, scene_xml=None, mesh=None, env=None, output_dir=None, type=None, bounces=None,
                  samples=None, sampler=None, estimator=None, seed=None, albedo=None, layout=None, ldr=None,
                  precision="float", transport_precision="float", progress=None, messages=None,
                  target_error=None, min_samples=None, error_map=False, window="none", window_width=0.0,
                  max_order=None, bake=None, asset_root=None, report=None, gltf=None, texels=None, uv=None,
                  gutter=None):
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
    return what prt_bake would (prt.distributed bakes it on a cluster). What it raises propagates."""
    from . import _job
    opts = {}
    for name, value in (("scene", scene_xml), ("mesh", mesh), ("env", env), ("output", output_dir),
                        ("asset_root", asset_root), ("type", type), ("bounces", bounces), ("samples", samples),
                        ("sampler", sampler), ("estimator", estimator), ("seed", seed), ("layout", layout),
                        ("ldr", ldr), ("precision", precision), ("transport_precision", transport_precision),
                        ("target_error", target_error), ("min_samples", min_samples), ("window", window),
                        ("window_width", window_width), ("max_order", max_order), ("order", order),
                        ("report", report), ("gltf", gltf), ("texels", texels), ("uv", uv), ("gutter", gutter)):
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
