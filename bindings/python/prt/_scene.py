"""Scenes: `Scene` (prt_scene) and what goes into it (add_mesh from numpy arrays, load_mesh
from files, add_trimesh and from_trimesh through _mesh's adapters), what it holds (`SceneData`,
its warnings), and its bakes: prt_bake and prt_bake_texels with the progress callback (Ctrl-C
and exceptions cancel), and the shards of a sharded bake (`BakeShard`).
"""
import dataclasses
import warnings

import numpy as np

from ._bake_settings import bake_desc, bake_desc_of_fields
from ._context import Context, TexelsWarning
from ._ffi import Error, _check, _desc, _path, _pointer, _real, _view, ffi, lib
from ._mesh import _albedo_rows, _rows, _trimesh_arrays, _trimesh_parts, _triangles
from ._texels import TexelTransport, texel_desc
from ._transport import Transport


@dataclasses.dataclass(frozen=True)
class SceneData:
    """Scene.data: a scene's flattened meshes (prt_scene_data).

    >>> positions, normals, albedo, has_albedo, triangles, corners = scene.data
    >>> positions.shape, triangles.dtype
    ((2501, 3), dtype('uint32'))
    """
    positions: np.ndarray
    normals: np.ndarray
    albedo: np.ndarray
    has_albedo: np.ndarray
    triangles: np.ndarray
    corners: np.ndarray

    def __iter__(self):
        return (getattr(self, f.name) for f in dataclasses.fields(self))  # astuple would deep-copy


class Scene:
    """prt_scene: triangle meshes traced by Embree. Keeps its Context alive.

    >>> s = prt.Scene(ctx)
    >>> s.load_mesh("tests/data/meshes/bunny_5k.obj")
    0
    >>> s.commit().vertex_count
    2501
    """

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
        indices: (m, 3) uint32 (other integer types are converted). prt copies the mesh.

        >>> p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
        >>> s = prt.Scene(ctx)
        >>> s.add_mesh(p, [[0, 1, 2], [0, 2, 3]], albedo=(0.8, 0.5, 0.2), uv=p[:, :2])
        0
        >>> s.add_mesh(p + (0, 0, 1), [[0, 2, 1], [0, 3, 2]])                # a second mesh: its first vertex
        4
        """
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
            tex = np.ascontiguousarray(_real(uv, "uv"), np.float32)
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
        outside is a prt.Error (PRT_ERROR_BAD_INPUT) naming its URI.

        >>> s = prt.Scene(ctx)
        >>> s.load_mesh("data/scenes/cornell/cornell_box_tess.obj") == 0      # its MTL Kd is the albedo
        True
        >>> bool(s.data.has_albedo.all())
        True
        """
        first = ffi.new("uint32_t *")
        if asset_root is None:
            with self.context._lock:
                _check(lib.prt_scene_load_mesh(self._ptr, _path(path), first), self.context, path)
            return first[0]
        root = ffi.new("char[]", _path(asset_root))
        desc = _desc("prt_mesh_load_desc", asset_root=root)
        with self.context._lock:
            _check(lib.prt_scene_load_mesh_with(self._ptr, _path(path), desc, first), self.context, path)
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
        vertex order is not prt's load_mesh order. Returns the first vertex index.

        >>> import trimesh
        >>> sphere = trimesh.creation.icosphere(subdivisions=2)
        >>> sphere.visual.vertex_colors = (255, 128, 0, 255)
        >>> s = prt.Scene(ctx); s.add_trimesh(sphere)
        0
        >>> s.data.albedo[0]
        array([1.       , 0.5019608, 0.       ], dtype=float32)
        """
        first = None
        for part, transform in _trimesh_parts(mesh):
            positions, faces, nrm, colours, uv = _trimesh_arrays(part, normals, albedo is None, transform)
            f = self.add_mesh(positions, faces, normals=nrm, albedo=colours if albedo is None else albedo, uv=uv)
            first = f if first is None else first
        return first if first is not None else self.vertex_count

    @classmethod
    def from_trimesh(cls, ctx, mesh, albedo=None, normals=False, commit=True):
        """A new scene holding `mesh` (see add_trimesh), committed unless commit=False.

        >>> import trimesh
        >>> prt.Scene.from_trimesh(ctx, trimesh.creation.box()).vertex_count
        8
        """
        scene = cls(ctx)
        scene.add_trimesh(mesh, albedo=albedo, normals=normals)
        if commit:
            scene.commit()
        return scene

    def commit(self):
        """prt_scene_commit: builds the BVH. Call after the last mesh, before baking.

        >>> s = prt.Scene(ctx); s.load_mesh("tests/data/meshes/bunny_5k.obj")
        0
        >>> s.commit() is s                        # so that Scene(ctx).load_mesh(...) ... .commit().bake()
        True
        """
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
        copies before, since adding a mesh would move the memory.

        >>> d = scene.data
        >>> d.albedo.shape, bool(d.has_albedo.any()), d.corners.shape    # the bunny has no colour
        ((2501, 3), False, (4998, 3))
        """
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
        albedo"). Not errors.

        >>> scene.warnings                          # the bunny loads clean
        []
        """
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
        """prt_scene_vertex_count: the scene's vertices (the rows of its bakes).

        >>> scene.vertex_count
        2501
        """
        count = ffi.new("size_t *")
        with self.context._lock:
            _check(lib.prt_scene_vertex_count(self._ptr, count), self.context)
        return count[0]

    def bake(self, order=2, type="shadowed", samples=None, sampler=None, estimator=None,
             seed=None, albedo=None, units="radiance", precision=None, bounces=None,
             monte_carlo_unshadowed=None, ray_offset=None, progress=None, target_error=None,
             min_samples=None, denoise=None, _texels=None):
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
        denoise: "off" (not given) or "auto": the transport filtered over the mesh, its strength
        chosen from the bake's own replicates; stats["estimated_error"] is then the filtered
        transport's cross-validated error and stats["estimated_error_raw"] the unfiltered one's
        (shadowed, or unshadowed with monte_carlo_unshadowed; samplers cosine, hemisphere,
        random; docs/accuracy.md section 7).

        An option the chosen type does not use is a ValueError rather than silently ignored
        (lib/bake/bake.cpp): bounces except for interreflected; monte_carlo_unshadowed except
        for unshadowed; for unshadowed, estimator and ray_offset (no rays are traced), and
        unless monte_carlo_unshadowed=True also samples, sampler, seed and precision (the
        closed form). Out-of-range integers are ValueErrors naming the range.

        progress(fraction) runs on the thread that called bake; returning True cancels (Error
        PRT_ERROR_CANCELLED), raising cancels and the exception propagates from bake(). Ctrl-C
        also cancels a bake (it raises KeyboardInterrupt).

        >>> t = scene.bake(order=2, type="shadowed", samples=64, seed=1)
        >>> t.data.shape, t.data.dtype                        # (vertices, channels, (order+1)^2)
        ((2501, 1, 9), dtype('float32'))
        >>> t = scene.bake(type="interreflected", bounces=1, samples=16, albedo=(0.8, 0.6, 0.4))
        >>> t.data.shape                                      # a coloured albedo: three channels
        (2501, 3, 9)
        >>> t = scene.bake(type="shadowed", target_error=0.05, samples=256)   # as many samples as needed
        >>> t.stats["estimated_error"] <= 0.05
        True
        """
        desc = bake_desc(order=order, type=type, samples=samples, sampler=sampler, estimator=estimator, seed=seed,
                         albedo=albedo, units=units, precision=precision, bounces=bounces,
                         monte_carlo_unshadowed=monte_carlo_unshadowed, ray_offset=ray_offset,
                         target_error=target_error, min_samples=min_samples, denoise=denoise)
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
            if w.category is TexelsWarning:  # what the atlas has wrong (overlaps, missing UVs)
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
        1 baked, 0.5 gutter, 0 empty. Overlapping charts are a UserWarning with the texel count.

        >>> s = prt.Scene(ctx)
        >>> s.load_mesh("data/scenes/texels/texels.obj")       # its vt are UV set 0
        0
        >>> texels, coverage = s.commit().bake_texels(32, 32, type="shadowed", samples=16)
        >>> texels.shape, coverage.shape                      # (height, width, channels, (order+1)^2)
        ((32, 32, 3, 9), (32, 32))
        """
        return self.bake(_texels=texel_desc(width, height, uv, gutter), **bake_options)

    def texel_atlas(self, fields, width, height, uv=0, gutter=4, _texels=None, _held=False):
        """prt_texel_atlas_create: the atlas of bake_texels(width, height, uv, gutter) for a bake
        whose settings are `fields` (bake_fields' dict), rasterised and its points moved out of
        geometry here; a TexelAtlas, whose `scene` bakes any range of its points (prt.distributed).

        >>> from prt._bake_settings import bake_desc, bake_desc_of_fields, bake_fields
        >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj"); _ = s.commit()
        >>> fields = bake_fields(bake_desc(type="shadowed", samples=8))
        >>> atlas = s.texel_atlas(fields, 16, 16)
        >>> f, n = atlas.first_point, atlas.points
        >>> parts = [atlas.scene._bake(bake_desc_of_fields(fields, f, 10)),
        ...          atlas.scene._bake(bake_desc_of_fields(fields, f + 10, n - 10))]
        >>> t = atlas.finish(prt.Transport.join(parts))
        >>> t.data.tobytes() == s.bake_texels(16, 16, type="shadowed", samples=8).data.tobytes()
        True
        """
        return TexelAtlas(self, bake_desc_of_fields(fields, 0, 0),
                          texel_desc(width, height, uv, gutter) if _texels is None else _texels, _held)

    def shard(self, fields, first_vertex, vertex_count):
        """prt_bake_shard_create: a BakeShard of vertices [first_vertex, first_vertex +
        vertex_count) for a bake whose settings are `fields` (bake_fields' dict). Its direct part
        is baked here.

        >>> from prt._bake_settings import bake_desc, bake_fields
        >>> fields = bake_fields(bake_desc(type="shadowed", samples=16))
        >>> parts = [scene.shard(fields, 0, 1000).finish(), scene.shard(fields, 1000, 1501).finish()]
        >>> whole = scene.bake(type="shadowed", samples=16)
        >>> prt.Transport.join(parts).data.tobytes() == whole.data.tobytes()
        True
        """
        desc = bake_desc_of_fields(fields, first_vertex, vertex_count)
        out = ffi.new("prt_bake_shard **")
        with self.context._lock:
            _check(lib.prt_bake_shard_create(self._ptr, desc, out), self.context)
        return BakeShard(self, out[0])


class TexelAtlas:
    """prt_texel_atlas (prt_bake.h): a texel bake's points as vertices [first_point, first_point
    + points) of `scene`, a committed Scene (the scene's vertices, then the points, sharing its
    BVH) on which Scene._bake and Scene.shard bake any range of them as bake_texels does;
    finish(rows) makes the rows of all the points (joined in order) the TexelTransport
    bake_texels returns, byte for byte (docs/distributed.md, "Texel bakes")."""

    def __init__(self, scene, desc, texels, held=False):
        self.context = ctx = scene.context
        # held: called from inside a call on the context (a homework job's hook), whose lock this
        # thread holds already.
        self._held = held
        out = ffi.new("prt_texel_atlas **")
        with self._locked():
            _check(lib.prt_texel_atlas_create(scene._ptr, desc, texels, out), ctx)
            found = ctx._warnings()
        for w in [] if held else found:  # held: the job reports the context's warnings itself
            if w.category is TexelsWarning:
                warnings.warn(w, w.category, stacklevel=3)
        # The atlas's BVH is the context's device's: the context outlives it (as a Scene's does).
        self._ptr = ffi.gc(out[0], lambda p, _ctx=ctx._ptr, _destroy=lib.prt_texel_atlas_destroy: _destroy(p))
        raw, first, points = ffi.new("prt_scene **"), ffi.new("size_t *"), ffi.new("size_t *")
        with self._locked():
            _check(lib.prt_texel_atlas_scene(self._ptr, raw, first, points), ctx)
        self.first_point, self.points = first[0], points[0]
        # Borrowed from the atlas (never destroyed on its own), which it keeps alive.
        self.scene = Scene.__new__(Scene)
        self.scene._ptr, self.scene._atlas = raw[0], self._ptr
        self.scene.context, self.scene._committed = ctx, True

    def _locked(self):
        import contextlib
        return contextlib.nullcontext() if self._held else self.context._lock

    def finish(self, rows):
        """prt_texel_atlas_finish: the TexelTransport of `rows`, a Transport of every point's rows
        in order (None when points is 0).

        >>> from prt._bake_settings import bake_desc, bake_desc_of_fields, bake_fields
        >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj"); _ = s.commit()
        >>> fields = bake_fields(bake_desc(type="unshadowed"))
        >>> atlas = s.texel_atlas(fields, 8, 8)
        >>> atlas.finish(atlas.scene._bake(bake_desc_of_fields(fields, atlas.first_point, atlas.points)))
        <prt.TexelTransport order 2, 3 channel(s), radiance, 8 x 8 texels>
        """
        out = ffi.new("prt_transport **")
        with self._locked():
            _check(lib.prt_texel_atlas_finish(self._ptr, ffi.NULL if rows is None else rows._ptr, out), self.context)
        return TexelTransport._adopt(out[0])

    def __repr__(self):
        return "<prt.TexelAtlas %d points after %d vertices>" % (self.points, self.first_point)


class BakeShard:
    """prt_bake_shard: one vertex range of a sharded bake (prt.h, "Sharded bakes"). For an
    interreflected bake with bounces, each bounce takes every shard's `source()` joined in
    vertex order (`bounce(prev)`); `finish()` gives the range's Transport, the whole bake's rows
    byte for byte.

    >>> from prt._bake_settings import bake_desc, bake_fields
    >>> fields = bake_fields(bake_desc(type="interreflected", bounces=1, samples=8))
    >>> shards = [scene.shard(fields, 0, 1000), scene.shard(fields, 1000, 1501)]
    >>> prev = np.concatenate([s.source() for s in shards])    # every vertex's T_0
    >>> for s in shards: s.bounce(prev)
    >>> t = prt.Transport.join([s.finish() for s in shards])
    >>> t.data.tobytes() == scene.bake(type="interreflected", bounces=1, samples=8).data.tobytes()
    True
    """

    def __init__(self, scene, raw):
        self._scene = scene  # the scene outlives its shards
        self._ptr = ffi.gc(raw, lambda p, _s=scene._ptr, _destroy=lib.prt_bake_shard_destroy: _destroy(p))

    def source(self):
        """prt_bake_shard_source: the range's bounce source, a float32 copy (vertices x channels x
        (order+1)^2 values, flat).

        >>> from prt._bake_settings import bake_desc, bake_fields
        >>> shard = scene.shard(bake_fields(bake_desc(type="interreflected", samples=8)), 0, 10)
        >>> shard.source().shape                             # 10 vertices x 1 channel x 9
        (90,)
        """
        rows, floats = ffi.new("const float **"), ffi.new("size_t *")
        ctx = self._scene.context
        with ctx._lock:
            _check(lib.prt_bake_shard_source(self._ptr, rows, floats), ctx)
            return np.array(_view(self, rows[0], (floats[0],), "<f4"))

    def bounce(self, prev):
        """prt_bake_shard_bounce: one bounce from `prev`, every shard's source joined in order.

        >>> from prt._bake_settings import bake_desc, bake_fields
        >>> shard = scene.shard(bake_fields(bake_desc(type="interreflected", samples=8)), 0, 2501)
        >>> shard.bounce(shard.source())                     # one shard covering the scene: its own source
        """
        prev = np.ascontiguousarray(prev, np.float32)
        ctx = self._scene.context
        with ctx._lock:
            _check(lib.prt_bake_shard_bounce(self._ptr, ffi.from_buffer("float[]", prev), prev.size), ctx)

    def finish(self):
        """prt_bake_shard_finish: the range's Transport (once, after every bounce).

        >>> from prt._bake_settings import bake_desc, bake_fields
        >>> scene.shard(bake_fields(bake_desc(type="shadowed", samples=8)), 0, 10).finish().vertex_count
        10
        """
        out = ffi.new("prt_transport **")
        ctx = self._scene.context
        with ctx._lock:
            _check(lib.prt_bake_shard_finish(self._ptr, out), ctx)
        return Transport._adopt(out[0])
