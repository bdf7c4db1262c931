"""The bottom of the binding: libprt and prt.h loaded into cffi (ABI mode), and what every other
module of the package uses to call it: `Error` and `_check` (a failed prt_status raised with the
message prt_last_error() keeps), the enum tables (Python strings for the header's values), the
argument checks (paths, integers in their C ranges, orders), descriptors (`_desc`), and pointers
into numpy arrays and numpy views of C-owned memory. Calls run in cffi's ABI mode, which releases
the GIL around every C call (bakes and projections included). Of the package it imports only
_loader: every other module builds on this one.
"""
import builtins
import errno
import operator
import os
import re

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
    ("PRT_ERROR_IO", ...), `message` what prt_last_error() said with the C names the binding
    knows in their Python spelling ("order=65 ..." for "prt_bake_desc.order 65 ...", "Scene.commit()"
    for "prt_scene_commit"), and `c_message` the library's own text.

    Failures are raised as a subclass that is also the built-in exception a Python caller
    catches (`Error` stays the base of them all):

    - `prt.InvalidArgumentError` (a `ValueError`): PRT_ERROR_INVALID_ARGUMENT, and every
      out-of-range integer the binding checks before the call;
    - `prt.FileNotFoundError` (a `FileNotFoundError`): a file or folder to read that is not there
      (PRT_ERROR_IO);
    - `prt.PermissionError` (a `PermissionError`) and `prt.OSError` (an `OSError`): the other
      PRT_ERROR_IO failures;
    - `prt.OutOfMemoryError` (a `MemoryError`): PRT_ERROR_OUT_OF_MEMORY.

    >>> import prt
    >>> issubclass(prt.InvalidArgumentError, ValueError), issubclass(prt.FileNotFoundError, FileNotFoundError)
    (True, True)
    >>> try:
    ...     prt.Scene(prt.Context()).load_mesh("no/such/mesh.obj")
    ... except FileNotFoundError as e:
    ...     print(e.status_name, e.filename)
    PRT_ERROR_IO no/such/mesh.obj
    """

    def __init__(self, status, message, c_message=None):
        self.status = int(status)
        self.status_name = ffi.string(lib.prt_status_string(self.status)).decode()
        self.message = message
        self.c_message = message if c_message is None else c_message
        super().__init__("%s: %s" % (self.status_name, message))

    def __str__(self):  # before OSError's "[Errno 2] ..." in the OSError subclasses
        return "%s: %s" % (self.status_name, self.message)

    def __reduce__(self):
        return (_error, (self.status, self.c_message))


class InvalidArgumentError(Error, ValueError):
    """PRT_ERROR_INVALID_ARGUMENT (a value out of range, an option that does not apply), and the
    binding's own range checks: a prt.Error and a ValueError."""


class OutOfMemoryError(Error, MemoryError):
    """PRT_ERROR_OUT_OF_MEMORY: a prt.Error and a MemoryError."""


class OSError(Error, builtins.OSError):
    """PRT_ERROR_IO: a file could not be opened, read or written. A prt.Error and an OSError
    (`errno`, `strerror` the library's message, `filename` the path of the call when known)."""

    def __init__(self, status, message, c_message=None, errno=None, filename=None):
        Error.__init__(self, status, message, c_message)
        self.errno, self.strerror, self.filename = errno, message, filename


class FileNotFoundError(OSError, builtins.FileNotFoundError):
    """A file or folder to read is not there (PRT_ERROR_IO): a prt.Error and a FileNotFoundError."""


class PermissionError(OSError, builtins.PermissionError):
    """A file or folder prt may not open (PRT_ERROR_IO): a prt.Error and a PermissionError."""


_STATUS_CLASSES = {}  # filled below, once the status values are known


# The library's C names, as the Python call spells them: (pattern, replacement), in order.
_PY_NAMES = [(re.compile(p), r) for p, r in (
    (r"\bprt_bake_desc\.bounces PRT_BOUNCES_AUTO\b", "bounces='auto'"),
    (r"\bprt_bake_desc\.first_vertex and vertex_count\b", "first_vertex and vertex_count"),
    (r"\bprt_(?:bake|texel)_desc\.uv_set (?=[-+\d])", "uv="),
    (r"\bprt_(?:bake|texel)_desc\.uv_set\b", "uv"),
    (r"\bprt_(?:bake|texel|project|context)_desc\.(\w+) (?=[-+\d])", r"\1="),
    (r"\bprt_(?:bake|texel|project|context)_desc\.(\w+)", r"\1"),
    (r"\bprt_mesh_desc\.(\w+)", r"add_mesh(\1=)"),
    (r"\(prt_scene_commit\)", "(call Scene.commit() first)"),
    (r"\bprt_scene_commit\b", "Scene.commit()"),
    (r"\bprt_bake_texels\b", "Scene.bake_texels"),
    (r"\bprt_bake\b(?!_)", "Scene.bake"),
)]


def _python_names(text):
    """The library's message with the C entry points and descriptor fields the binding knows in
    the spelling of the Python call ("prt_bake_desc.order 65" -> "order=65"); the rest as it is."""
    for pattern, repl in _PY_NAMES:
        text = pattern.sub(repl, text)
    return text


def _error(status, c_message, path=None):
    """The Error subclass for a failed status and the library's message (see Error)."""
    message = _python_names(c_message)
    if status != lib.PRT_ERROR_IO:
        return _STATUS_CLASSES.get(int(status), Error)(status, message, c_message)
    low = c_message.lower()
    filename = None if path is None else os.fsdecode(path)
    if "no such file" in low or (filename is not None and not os.path.lexists(filename)):
        return FileNotFoundError(status, message, c_message, errno.ENOENT, filename)
    if "permission denied" in low:
        return PermissionError(status, message, c_message, errno.EACCES, filename)
    return OSError(status, message, c_message, None, filename)


def _check(status, ctx=None, path=None):
    """Raises the Error (subclass) for a failed status. `ctx` is the Context whose message slot
    the call used, or None for calls that report on the calling thread (no context); `path` the
    file the call reads, if any (a missing one is a FileNotFoundError naming it)."""
    if status == lib.PRT_OK:
        return
    message = ffi.string(lib.prt_last_error(ctx._ptr if ctx is not None else ffi.NULL))
    raise _error(status, message.decode("utf-8", "replace"), path)


for _cls in (Error, InvalidArgumentError, OutOfMemoryError, OSError, FileNotFoundError, PermissionError):
    _cls.__module__ = "prt"  # as prt exports them: prt.FileNotFoundError, ...
_STATUS_CLASSES.update({lib.PRT_ERROR_INVALID_ARGUMENT: InvalidArgumentError,
                        lib.PRT_ERROR_OUT_OF_MEMORY: OutOfMemoryError})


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
    "denoise": _enum_table(off="PRT_DENOISE_OFF", auto="PRT_DENOISE_AUTO"),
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
        raise InvalidArgumentError(lib.PRT_ERROR_INVALID_ARGUMENT, "%s must be in [%d, %d], got %d" % (name, lo, hi, v))
    return v


def _order(order, name="order"):
    """An order in [0, MAX_ORDER]: anything else is an InvalidArgumentError (a ValueError)."""
    return _index(name, order, 0, MAX_ORDER)


def _real(a, name, dtype=None):
    """np.asarray(a[, dtype]) for an argument of real numbers: a complex array (which numpy would
    cast by dropping the imaginary part) or one of strings or objects is a TypeError naming it."""
    arr = np.asarray(a)
    if arr.dtype.kind not in "biuf":
        raise TypeError("%s must hold real numbers, not %s" % (name, arr.dtype.name))
    return arr if dtype is None else arr.astype(dtype, copy=False)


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
