"""Images and the lights projected from them, as the C API reads them: 8- and 16-bit pixels
decoded through the library's own LDR decode table (prt_ldr_decode_table, read once per curve
and bit depth), numpy images as prt_image views (`_image`, for Context.project_cube and
project_latlong), ((order+1)^2, 3) light arrays, and the context-free light calls light_bands and
light_range. (Context.light_window and the projections themselves are Context methods.)
"""
import numpy as np

from ._ffi import _check, _enum, _pointer, _real, ffi, lib

_LDR_TABLES = {}


def _ldr_table(ldr, bits):
    """Code value -> float32 radiance for 8-bit or 16-bit pixels: the library's own table
    (prt_ldr_decode_table), the floats it decodes PNG and JPEG pixels to. Read from the library
    once per (ldr, bits) and kept, read-only."""
    key = (ldr, bits)
    table = _LDR_TABLES.get(key)
    if table is None:
        table = np.empty(1 << bits, np.float32)
        _check(lib.prt_ldr_decode_table(ldr, bits, ffi.from_buffer("float[]", table), table.size))
        table.flags.writeable = False
        table = _LDR_TABLES.setdefault(key, table)  # another thread's, if it was first
    return table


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


def _light_array(light):
    """A C-contiguous float64 copy of a ((order+1)^2, 3) light and its order."""
    arr = np.array(_real(light, "light"), np.float64, order="C", copy=True)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("light must have shape ((order+1)^2, 3), got %s" % (arr.shape,))
    order = int(round(np.sqrt(arr.shape[0]))) - 1
    if order < 0 or (order + 1) ** 2 != arr.shape[0]:
        raise ValueError("light has %d rows, not a square (order+1)^2" % arr.shape[0])
    return arr, order


def light_bands(light):
    """prt_light_bands: (energy, irradiance), each (order+1, 3): per band l and channel,
    sum_m L_lm^2 and sum_m (A_l L_lm)^2 (clamped-cosine A_l: a diffuse receiver's irradiance).

    >>> energy, irradiance = prt.light_bands(np.ones((9, 3)))
    >>> energy[:, 0]                                   # sum_m L_lm^2 per band
    array([1., 3., 5.])
    """
    arr, order = _light_array(light)
    e = np.empty((order + 1, 3), np.float64)
    irr = np.empty((order + 1, 3), np.float64)
    _check(lib.prt_light_bands(order, ffi.from_buffer("double[]", arr), ffi.from_buffer("double[]", e),
                               ffi.from_buffer("double[]", irr)))
    return e, irr


def light_range(light):
    """prt_light_range: (min, max), each (3,), of the light's reconstruction over the window
    check grid (8(L+1) x 16(L+1) directions, poles included).

    >>> lo, hi = prt.light_range(np.r_[[[1.0, 1, 1]], np.zeros((3, 3))])   # a constant light
    >>> bool((hi - lo).max() < 1e-12)
    True
    """
    arr, order = _light_array(light)
    lo = np.empty(3, np.float64)
    hi = np.empty(3, np.float64)
    _check(lib.prt_light_range(order, ffi.from_buffer("double[]", arr), ffi.from_buffer("double[]", lo),
                               ffi.from_buffer("double[]", hi)))
    return lo, hi
