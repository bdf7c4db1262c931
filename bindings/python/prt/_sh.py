"""Spherical harmonics on the host: sh_count, sh_eval (prt_sh_eval at one direction or rows of
them), rotations (prt_rotation_axis_angle) and the SH rotation matrix of a rotation, as band
blocks or one dense matrix, and sh_rotate (prt_sh_rotate) along any axis of an array.
"""
import numpy as np

from ._ffi import _check, _index, _order, _real, ffi, lib


def sh_count(order):
    """(order+1)^2, or 0 when order is outside [0, MAX_ORDER].

    >>> prt.sh_count(2), prt.sh_count(64)
    (9, 4225)
    """
    return lib.prt_sh_count(_index("order", order))


def sh_eval(order, direction):
    """prt_sh_eval: the (order+1)^2 real SH basis functions (conventions §1) at a direction (3,)
    -> ((order+1)^2,), or at each row of an (n, 3) array -> (n, (order+1)^2). float64.

    >>> prt.sh_eval(1, (0, 0, 1)).round(6) + 0     # Y00, Y1-1 = -0.488603 y, Y10 = 0.488603 z, Y11
    array([0.282095, 0.      , 0.488603, 0.      ])
    >>> prt.sh_eval(2, np.eye(3)).shape            # one row per direction
    (3, 9)
    """
    order = _order(order)
    d = _real(direction, "direction", np.float64)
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
    float64 (exact at multiples of 90 degrees).

    >>> prt.rotation_axis_angle((0, 0, 1), 90).round(6) @ (1, 0, 0)    # +x to +y
    array([0., 1., 0.])
    """
    x, y, z = (float(v) for v in np.asarray(axis, np.float64).reshape(3))
    out = np.empty((3, 3), np.float64)
    _check(lib.prt_rotation_axis_angle(x, y, z, float(degrees), ffi.from_buffer("double[]", out)))
    return out


def sh_rotation_blocks(order, rotation):
    """prt_sh_rotation_matrix: M(R) as its band blocks, a list of (2l+1, 2l+1) float64 views
    into the one packed buffer the C call fills; block l rotates coefficients l^2..(l+1)^2-1.
    Rotating an environment by R gives L'(w) = L(R^-1 w), coefficients L' = M(R) L.

    >>> [b.shape for b in prt.sh_rotation_blocks(2, np.eye(3))]
    [(1, 1), (3, 3), (5, 5)]
    """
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
    """M(R) as one dense ((order+1)^2, (order+1)^2) block-diagonal float64 matrix.

    >>> np.allclose(prt.sh_rotation_matrix(2, np.eye(3)), np.eye(9))
    True
    """
    blocks = sh_rotation_blocks(order, rotation)
    n = sh_count(order)
    m = np.zeros((n, n), np.float64)
    for l, b in enumerate(blocks):
        m[l * l:(l + 1) ** 2, l * l:(l + 1) ** 2] = b
    return m


def sh_rotate(coefficients, rotation, axis=0):
    """prt_sh_rotate: rotates SH coefficients along `axis` by R (L' = M(R) L): axis 0 for a
    ((order+1)^2, 3) light, -1 for a transport's (vertices, channels, (order+1)^2) data. One C
    call over every other axis as its channels; returns a new float64 array.

    >>> light = np.zeros((4, 3)); light[2] = 1                   # order 1, all along +z
    >>> R = prt.rotation_axis_angle((1, 0, 0), 90)              # +z to -y
    >>> prt.sh_rotate(light, R)[:, 0].round(6)                   # now along -y: the Y1-1 row
    array([0., 1., 0., 0.])
    """
    c = _real(coefficients, "coefficients", np.float64)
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
