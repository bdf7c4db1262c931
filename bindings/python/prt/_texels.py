"""Texel bakes: the prt_texel_desc of Scene.bake_texels' atlas settings (checked), and
`TexelTransport`, the Transport prt_bake_texels returns, with its (height, width, channels,
(order+1)^2) texels and its coverage map as read-only views; it unpacks as (texels, coverage).
"""
from ._ffi import _check, _desc, _index, _view, lib
from ._transport import Transport


def texel_desc(width, height, uv=0, gutter=4):
    """The prt_texel_desc of Scene.bake_texels' width, height, uv (the UV set, 0 or 1) and gutter
    (0 .. 64; 0: none), each range-checked."""
    td = _desc("prt_texel_desc", width=_index("width", width, 1, 16384, "uint32"),
               height=_index("height", height, 1, 16384, "uint32"), uv_set=_index("uv", uv, 0, 1),
               gutter=_index("gutter", gutter, 0, 64))
    if td.gutter == 0:
        td.gutter = lib.PRT_GUTTER_NONE
    return td


class TexelTransport(Transport):
    """A texel bake (Scene.bake_texels): a Transport of width x height rows, with `texels`, a
    read-only (height, width, channels, (order+1)^2) float32 view of `data`, and `coverage`, a
    read-only (height, width) float32 view (1 baked, 0.5 gutter, 0 empty). Unpacks as
    (texels, coverage).

    >>> s = prt.Scene(ctx); _ = s.load_mesh("data/scenes/texels/texels.obj")
    >>> t = s.commit().bake_texels(16, 8, samples=8)
    >>> t
    <prt.TexelTransport order 2, 3 channel(s), radiance, 16 x 8 texels>
    >>> texels, coverage = t                        # row 0 is the top of the image (v = 1)
    >>> texels.shape, sorted(set(np.unique(coverage)) - {0.0, 0.5, 1.0})
    ((8, 16, 3, 9), [])
    """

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
