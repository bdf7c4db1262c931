"""The library's writers and readers of the homework's light.txt (light_format, light_write,
light_read), output sets (`OutputSet`, prt_output_set: files that replace their old versions
together, or not at all) and prt_remove_temporaries.
"""
import os

import numpy as np

from ._ffi import MAX_ORDER, _check, _order, _path, _real, ffi, lib
from ._sh import sh_count


def _coefficients(rgb, order=None):
    """rgb as a C-contiguous float64 ((order+1)^2, 3) array; order inferred when None."""
    arr = np.ascontiguousarray(_real(rgb, "coefficients"), dtype=np.float64)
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


def light_format(rgb, order=None):
    """prt_light_format: the homework's light.txt text for coefficients ((order+1)^2, 3).

    >>> print(prt.light_format(np.ones((1, 3))), end="")
    1 1 1
    """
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

    >>> with prt.OutputSet(ctx, tmp) as outs:
    ...     prt.light_write(ctx, np.ones((1, 3)), 0, outs.stage("light.txt"))
    >>> os.path.exists(os.path.join(tmp, "light.txt"))
    True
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
        """prt_output_set_stage: the temporary path to write output `name` to.

        >>> outs = prt.OutputSet(ctx, tmp); path = outs.stage("a.txt"); outs.close()
        >>> os.path.dirname(path) == tmp
        True
        """
        out = ffi.new("const char **")
        self._call(lib.prt_output_set_stage, os.fsencode(name), out)
        return os.fsdecode(ffi.string(out[0]))

    def commit(self):
        """prt_output_set_commit: every staged file onto its name, together.

        >>> outs = prt.OutputSet(ctx, tmp)
        >>> with open(outs.stage("b.txt"), "w") as f: _ = f.write("b")
        >>> outs.commit(); outs.close(); open(os.path.join(tmp, "b.txt")).read()
        'b'
        """
        self._call(lib.prt_output_set_commit)

    def close(self):
        """Removes the staged files of an uncommitted set (prt_output_set_destroy).

        >>> outs = prt.OutputSet(ctx, tmp); _ = outs.stage("c.txt"); outs.close()
        >>> os.path.exists(os.path.join(tmp, "c.txt"))
        False
        """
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
    """prt_remove_temporaries: removes the temporary files this process's writers hold now.

    >>> prt.remove_temporaries()
    """
    lib.prt_remove_temporaries()


def output_write(ctx, path, data):
    """prt_output_write: bytes written to path by the output rule (atomically replaced, links
    followed, devices written directly; docs/reliability.md section 10).

    >>> prt.output_write(ctx, os.path.join(tmp, "d.bin"), b"prt")
    >>> open(os.path.join(tmp, "d.bin"), "rb").read()
    b'prt'
    """
    data = bytes(data)

    def produce(_user, stream):
        return lib.prt_output_stream_write(stream, data, len(data))

    cb = ffi.callback("prt_output_fn", produce, error=lib.PRT_ERROR_INTERNAL)
    ptr = ctx._ptr if ctx is not None else ffi.NULL
    _check(lib.prt_output_write(ptr, _path(path), cb, ffi.NULL), ctx)


def light_write(ctx, rgb, order, path):
    """prt_light_write: the homework's light.txt, atomically. ctx may be None.

    >>> prt.light_write(ctx, np.ones((9, 3)), 2, os.path.join(tmp, "light.txt"))
    """
    arr, order = _coefficients(rgb, order)
    ptr = ffi.from_buffer("double[]", arr)
    if ctx is None:
        _check(lib.prt_light_write(ffi.NULL, ptr, order, _path(path)))
    else:
        with ctx._lock:
            _check(lib.prt_light_write(ctx._ptr, ptr, order, _path(path)), ctx)


def light_read(ctx, path):
    """prt_light_read: the homework's light.txt (its 6-digit files or prt's 9-digit ones).
    Returns (rgb ((order+1)^2, 3) float64, order). ctx may be None.

    >>> prt.light_write(None, np.ones((9, 3)), 2, os.path.join(tmp, "light.txt"))
    >>> rgb, order = prt.light_read(None, os.path.join(tmp, "light.txt")); rgb.shape, order
    ((9, 3), 2)
    """
    buf = np.empty((sh_count(MAX_ORDER), 3), np.float64)  # what any valid file fits in
    order = ffi.new("int *")
    args = (_path(path), ffi.from_buffer("double[]", buf), buf.size, order)
    if ctx is None:
        _check(lib.prt_light_read(ffi.NULL, *args), path=path)
    else:
        with ctx._lock:
            _check(lib.prt_light_read(ctx._ptr, *args), ctx, path)
    return buf[:sh_count(order[0])], order[0]
