"""Transports: `Transport` (prt_transport), a read-only numpy view over the C buffer with its
standard errors and stats; joined, encoded and pickled; written as .prtt, glTF, texel EXR and
the homework's transport.txt, and read back; apply_albedo and the outgoing radiance under a
light. (Texel bakes are its subclass TexelTransport, in _texels.)
"""
import numpy as np

from ._ffi import Error, _check, _desc, _enum, _enum_name, _path, _real, _view, ffi, lib
from ._images import _light_array


def _is_scene(obj):
    """Whether obj is a prt.Scene, told by the prt_scene handle it holds (_scene imports this
    module, so the class is not imported here)."""
    ptr = getattr(obj, "_ptr", None)
    return isinstance(ptr, ffi.CData) and ffi.typeof(ptr) == ffi.typeof("prt_scene *")


_STATS_FIELDS = ("order", "vertices", "exact_vertices", "rays", "samples_min", "samples_max", "samples_mean",
                 "estimated_error", "target_error", "bounces", "passes", "bake_seconds", "bounce_tail",
                 "direct_rays", "bounce_rays", "direct_error", "bounce_error", "direct_seconds", "bounce_seconds",
                 "texels_moved", "texels_invalid", "seams", "seam_jump_before", "seam_jump_after",
                 "estimated_error_raw")


class Transport:
    """prt_transport: per-vertex transport. `data` is a read-only (vertex_count, channels,
    (order+1)^2) float32 numpy view over the C buffer (no copy), valid as long as it is
    referenced, even after the Transport itself is dropped. `std_error` is the estimated standard
    error of each value of `data`, a view of the same shape, or None when not known (a transport
    read from a file without an error map).

    >>> t = scene.bake(order=2, samples=16)
    >>> t
    <prt.Transport order 2, 1 channel(s), radiance, 2501 vertices>
    >>> t.data.flags.writeable, t.std_error.shape
    (False, (2501, 1, 9))
    """

    def __init__(self):
        raise TypeError("Transports come from Scene.bake, Transport.read or Transport.apply_albedo")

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
        when not known), and per term (the direct light, the bounces) direct_rays, bounce_rays,
        direct_error, bounce_error (relative to the whole transport, their squares adding up to
        estimated_error's; None for joined parts), direct_seconds and bounce_seconds; for a
        texel bake texels_moved and texels_invalid (points moved out from behind geometry, texels
        dropped as enclosed by it), seams, seam_jump_before and seam_jump_after (its UV seams and
        the largest T0 jump across them before and after their stitch: docs/conventions.md
        section 6; 0 otherwise); and estimated_error_raw (the unfiltered estimate's error:
        estimated_error's unless the bake had denoise="auto"; None when not known).

        >>> st = scene.bake(samples=16).stats
        >>> st["type"], st["vertices"], st["samples_max"], st["bounce_tail"]
        ('shadowed', 2501, 16, None)
        """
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
        for name in ("direct_error", "bounce_error"):
            if out[name] < 0:
                out[name] = None
        if out["estimated_error_raw"] < 0 or out["estimated_error"] is None or (
                out["estimated_error_raw"] == 0 and out["estimated_error"] > 0):  # read from a file
            out["estimated_error_raw"] = None
        return out

    @classmethod
    def join(cls, parts):
        """prt_transport_join: the Transports of consecutive vertex ranges of one bake, in order,
        as one (the whole bake's bytes when they cover it; stats added up).

        >>> t = scene.bake(samples=16)
        >>> a = prt.Transport.from_array(t.data[:1000], "radiance"); b = prt.Transport.from_array(t.data[1000:], "radiance")
        >>> prt.Transport.join([a, b]).data.tobytes() == t.data.tobytes()
        True
        """
        parts = list(parts)
        if not all(isinstance(p, Transport) for p in parts):
            raise TypeError("Transport.join takes prt.Transports")
        arr = ffi.new("const prt_transport *[]", [p._ptr for p in parts] or 1)
        out = ffi.new("prt_transport **")
        _check(lib.prt_transport_join(arr, len(parts), out))
        return cls._adopt(out[0])

    def encode(self):
        """prt_transport_encode: everything the transport holds as bytes, for another process of
        the same prt build (Transports pickle through it).

        >>> t = scene.bake(samples=16)
        >>> prt.Transport.decode(t.encode()).data.tobytes() == t.data.tobytes()
        True
        """
        n = ffi.new("size_t *")
        _check(lib.prt_transport_encode(self._ptr, ffi.NULL, 0, n))
        buf = bytearray(n[0])
        _check(lib.prt_transport_encode(self._ptr, ffi.from_buffer(buf), len(buf), n))
        return bytes(buf)

    @classmethod
    def decode(cls, data):
        """prt_transport_decode: a Transport from encode()'s bytes.

        >>> import pickle
        >>> t = scene.bake(samples=16)
        >>> pickle.loads(pickle.dumps(t)).stats == t.stats          # pickles through encode / decode
        True
        """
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
        """(order+1)^2: the last axis of data.

        >>> scene.bake(order=3, samples=8).coefficient_count
        16
        """
        return lib.prt_sh_count(self.order)

    def write(self, path, ctx=None, error_map=False):
        """prt_transport_write: the binary .prtt file (docs/formats.md), atomically. With
        error_map=True, prt_transport_write_error_map: the file holds std_error too (an Error
        PRT_ERROR_INVALID_ARGUMENT when it is None).

        >>> t = scene.bake(samples=16)
        >>> t.write(os.path.join(tmp, "t.prtt"), error_map=True)
        >>> prt.Transport.read(ctx, os.path.join(tmp, "t.prtt")).std_error.tobytes() == t.std_error.tobytes()
        True
        """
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
        recorded in the primitive's extras.prt with its order L.

        >>> light = ctx.project_file("data/env/studio.exr", order=2, window="nonneg")
        >>> scene.bake(samples=16).write_gltf(os.path.join(tmp, "bunny.glb"), scene, light=light)
        >>> open(os.path.join(tmp, "bunny.glb"), "rb").read(4)
        b'glTF'
        """
        self._write_with_light(scene, light, lambda ctx, ptr, order: lib.prt_transport_write_gltf(
            ctx._ptr, self._ptr, scene._ptr, ptr, order, _path(path)))

    def write_gltf_texels(self, path, scene, image, light=None):
        """prt_transport_write_gltf_texels: a texel bake inside a glTF 2.0 asset (docs/formats.md,
        "glTF output"): the geometry with its UV set, a diffuse material, and extras.prt naming
        the light map `image` (its URI relative to the asset, e.g. "transport_texels.exr").

        >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj")
        >>> t = s.commit().bake_texels(16, 16, samples=8)
        >>> t.write_gltf_texels(os.path.join(tmp, "texels.gltf"), s, "transport_texels.exr")
        >>> import json; json.load(open(os.path.join(tmp, "texels.gltf")))["meshes"][0]["primitives"][0]["extras"]["prt"]["texels"]["image"]
        'transport_texels.exr'
        """
        self._write_with_light(scene, light, lambda ctx, ptr, order: lib.prt_transport_write_gltf_texels(
            ctx._ptr, self._ptr, scene._ptr, ptr, order, str(image).encode(), _path(path)))

    @staticmethod
    def _write_with_light(scene, light, call):
        """The glTF writers' common part: scene checked, light (None or ((L+1)^2, 3)) as a C
        array and its order, the call under the scene's context lock."""
        if not _is_scene(scene):
            raise TypeError("scene must be a prt.Scene, not %r" % (scene,))
        if light is None:
            ptr, order, keep = ffi.NULL, 0, None
        else:
            keep, order = _light_array(light)
            ptr = ffi.from_buffer("double[]", keep)
        ctx = scene.context
        with ctx._lock:
            _check(call(ctx, ptr, order), ctx)
        del keep  # the light's array lives until the call returned

    def write_exr(self, path, ctx=None):
        """prt_transport_write_exr: a texel bake as transport_texels.exr (docs/formats.md,
        "Texel transport"), atomically; a per-vertex transport is an Error
        PRT_ERROR_INVALID_ARGUMENT.

        >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj")
        >>> s.commit().bake_texels(16, 16, samples=8).write_exr(os.path.join(tmp, "texels.exr"))
        >>> prt.Transport.read_exr(None, os.path.join(tmp, "texels.exr")).texels.shape
        (16, 16, 3, 9)
        """
        if ctx is None:
            _check(lib.prt_transport_write_exr(ffi.NULL, self._ptr, _path(path)))
        else:
            with ctx._lock:
                _check(lib.prt_transport_write_exr(ctx._ptr, self._ptr, _path(path)), ctx)

    @classmethod
    def read(cls, ctx, path):
        """prt_transport_read: a .prtt file, every field validated. ctx may be None.

        >>> scene.bake(samples=16).write(os.path.join(tmp, "t.prtt"))
        >>> prt.Transport.read(None, os.path.join(tmp, "t.prtt")).vertex_count
        2501
        """
        out = ffi.new("prt_transport **")
        if ctx is None:
            _check(lib.prt_transport_read(ffi.NULL, _path(path), out), path=path)
        else:
            with ctx._lock:
                _check(lib.prt_transport_read(ctx._ptr, _path(path), out), ctx, path)
        return cls._adopt(out[0])

    @classmethod
    def from_array(cls, data, units="geometric"):
        """prt_transport_create: a transport of (vertex_count, channels, (order+1)^2) values
        (channels 1 or 3), with no recorded type or statistics (as a version 1 .prtt).

        >>> t = prt.Transport.from_array(np.zeros((4, 1, 9), np.float32))
        >>> t.order, t.units, t.std_error is None
        (2, 'geometric', True)
        """
        a = np.ascontiguousarray(_real(data, "data"), np.float32)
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
    def read_exr(cls, ctx, path):
        """prt_transport_read_exr: a texel bake's transport_texels.exr as a TexelTransport, every
        attribute and channel validated. ctx may be None.

        >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj")
        >>> s.commit().bake_texels(8, 8, samples=8).write_exr(os.path.join(tmp, "t.exr"))
        >>> texels, coverage = prt.Transport.read_exr(ctx, os.path.join(tmp, "t.exr"))
        >>> float(coverage.max())
        1.0
        """
        out = ffi.new("prt_transport **")
        if ctx is None:
            _check(lib.prt_transport_read_exr(ffi.NULL, _path(path), out), path=path)
        else:
            with ctx._lock:
                _check(lib.prt_transport_read_exr(ctx._ptr, _path(path), out), ctx, path)
        from ._texels import TexelTransport  # a subclass of this one: imported when called
        return TexelTransport._adopt(out[0])

    @classmethod
    def read_homework(cls, path, scene):
        """prt_transport_read_homework: the homework's transport.txt, for the vertices of `scene`
        (the scene it was baked from: its corners map lines to vertices, and a vertex's corners
        must agree). One channel, geometric units. Errors name the file and line (Error
        PRT_ERROR_BAD_INPUT, PRT_ERROR_IO).

        >>> t = scene.bake(samples=16, units="geometric")
        >>> t.write_homework(scene, os.path.join(tmp, "transport.txt"))
        >>> back = prt.Transport.read_homework(os.path.join(tmp, "transport.txt"), scene)
        >>> bool(np.allclose(back.data, t.data, rtol=1e-6))      # 9 significant digits
        True
        """
        ctx = scene.context
        out = ffi.new("prt_transport **")
        with ctx._lock:
            _check(lib.prt_transport_read_homework(ctx._ptr, _path(path), scene._ptr, out), ctx, path)
        return cls._adopt(out[0])

    def write_homework(self, scene, path):
        """prt_transport_write_homework: the homework's transport.txt for a geometric-units
        transport baked from `scene` (one line per triangle corner).

        >>> scene.bake(samples=16, units="geometric").write_homework(scene, os.path.join(tmp, "transport.txt"))
        >>> open(os.path.join(tmp, "transport.txt")).readline()       # the vertex count, then 3 lines per triangle
        '2501\\n'
        """
        ctx = scene.context
        with ctx._lock:
            _check(lib.prt_transport_write_homework(ctx._ptr, self._ptr, scene._ptr, _path(path)), ctx)

    def apply_albedo(self, scene, albedo=None):
        """prt_transport_apply_albedo: radiance-units transport from this geometric one, with each
        vertex's own albedo, else `albedo` (None: 1, 1, 1; a grey value or (r, g, b)).

        >>> g = scene.bake(samples=16, units="geometric")
        >>> r = g.apply_albedo(scene, albedo=(0.8, 0.5, 0.2))        # rho / pi per channel
        >>> r.units, r.channels, bool(np.allclose(r.data[:, 1], g.data[:, 0] * np.float32(0.5 / np.pi)))
        ('radiance', 3, True)
        """
        rho = ffi.NULL if albedo is None else ffi.new(
            "float[3]", np.broadcast_to(_real(albedo, "albedo", np.float32), (3,)).tolist())
        out = ffi.new("prt_transport **")
        ctx = scene.context
        with ctx._lock:
            _check(lib.prt_transport_apply_albedo(self._ptr, scene._ptr, rho, out), ctx)
        return Transport._adopt(out[0])

    def radiance(self, light):
        """Outgoing radiance per vertex, (vertex_count, 3) float64: sum_k L_k T_k per channel,
        for light coefficients ((order+1)^2, 3) as the project_* calls return (radiance units
        only: apply_albedo a geometric transport first).

        >>> light = ctx.project_file("data/env/studio.exr", order=2, window="nonneg")     # (9, 3)
        >>> scene.bake(samples=16).radiance(light).shape               # grey: (V, 1, 9) against (9, 3)
        (2501, 3)
        >>> coloured = scene.bake(samples=16, albedo=(0.8, 0.5, 0.2), type="interreflected")
        >>> coloured.data.shape                                        # one transport per channel
        (2501, 3, 9)
        >>> rgb = coloured.radiance(light)                             # rgb[v, c] = sum_k T[v, c, k] light[k, c]
        >>> bool(np.allclose(rgb, np.einsum("vck,kc->vc", coloured.data, light)))
        True
        """
        if self.units != "radiance":
            raise ValueError("radiance() needs a radiance-units transport; call apply_albedo(scene) first")
        light = _real(light, "light", np.float64)
        if light.shape != (self.coefficient_count, 3):
            k = light.shape[0] if light.ndim == 2 else None
            given = ("a light of order %d" % (round(k ** 0.5) - 1) if k and round(k ** 0.5) ** 2 == k
                     else "shape %s" % (light.shape,))
            raise ValueError("light must have shape (%d, 3) for this order-%d transport, got %s, %s: project "
                             "the light at order=%d (or slice light[:%d] of a higher order's)" % (
                                 self.coefficient_count, self.order, light.shape, given, self.order,
                                 self.coefficient_count))
        t = self.data.astype(np.float64)
        if self.channels == 1:
            return t[:, 0, :] @ light
        return np.einsum("vck,kc->vc", t, light)
