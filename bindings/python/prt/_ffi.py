"""The bottom of the binding: libprt and prt.h loaded into cffi (ABI mode), and what every other
module of the package uses to call it: `Error` and `_check` (a failed prt_status raised with the
message prt_last_error() keeps), the enum tables (Python strings for the header's values), the
argument checks (paths, integers in their C ranges, orders), descriptors (`_desc`), and pointers
into numpy arrays and numpy views of C-owned memory. Calls run in cffi's ABI mode, which releases
the GIL around every C call (bakes and projections included). Of the package it imports only
_loader: every other module builds on this one.
"""
import operator
import os

import numpy as np

from ._loader import load

ffi, lib, _CONSTANTS, library_path, header_path = load()

MAX_ORDER = _CONSTANTS["PRT_MAX_ORDER"]
VERSION = ffi.string(lib.prt_version()).decode()

# Status codes, from the header: prt.ERROR_IO == lib.PRT_ERROR_IO == 3, ...
_STATUS_NAMES = [n for n in dir(lib) if n == "PRT_OK" or n.startswith("PRT_ERROR_")]
STATUS = {n[len("PRT_"):]: getattr(lib, n) for n in _STATUS_NAMES}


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


def _order(order):
    """A C int order; outside [0, MAX_ORDER] but within an int the library reports it."""
    return _index("order", order, 0, MAX_ORDER, strict=False)


def _width(v):
    """window_width as a float; anything else is a TypeError naming it."""
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise TypeError("window_width must be a number, not %r" % (v,)) from None
    return v


def _desc(ctype, **fields):
    """A new zeroed `ctype` descriptor with its size field set and `fields` filled in."""
    d = ffi.new(ctype + " *")
    d.size = ffi.sizeof(ctype)
    for k, v in fields.items():
        setattr(d, k, v)
    return d


# ---------------------------------------------------------------------------------------------
# Memory: numpy arrays to C pointers, C buffers to numpy views

def _pointer(ctype, arr):
    """A `ctype *` to arr's first element, without a copy. from_buffer (which keeps arr alive
    with the pointer) for contiguous arrays; strided views (rows of an interleaved buffer) are
    addressed directly and the caller keeps arr alive for the call."""
    if arr.flags.c_contiguous:
        return ffi.from_buffer(ctype + "[]", arr)
    return ffi.cast(ctype + " *", arr.__array_interface__["data"][0])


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
