"""Scene.bake_texels and TexelTransport.write_exr (issue 16 sections 3 and 5): the texel array's
layout, its coverage and gutter, a glTF's TEXCOORD_0 as the UV set, and the EXR the C writer makes
(and Transport.read_exr reads back)."""
import os
import warnings

import numpy as np
import pytest

import prt


def floor(ctx, uv_scale=1.0, overlap=False):
    """A unit floor quad with UV (x, y) * uv_scale, and a quad above it without UVs (occluder)."""
    s = prt.Scene(ctx)
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    s.add_mesh(p, [[0, 1, 2], [0, 2, 3]], normals=np.tile([0, 0, 1], (4, 1)), uv=p[:, :2] * uv_scale)
    if overlap:  # a second floor beside it on the same UVs
        s.add_mesh(p + [2, 0, 0], [[0, 1, 2], [0, 2, 3]], normals=np.tile([0, 0, 1], (4, 1)), uv=p[:, :2] * uv_scale)
    top = np.array([[0.3, 0.3, 0.4], [0.7, 0.3, 0.4], [0.7, 0.7, 0.4], [0.3, 0.7, 0.4]], np.float32)
    s.add_mesh(top, [[0, 2, 1], [0, 3, 2]], normals=np.tile([0, 0, -1], (4, 1)))
    s.commit()
    return s


def test_bake_texels_layout_coverage_and_closed_form():
    ctx = prt.Context()
    s = floor(ctx, uv_scale=0.5)  # the floor fills the atlas' bottom-left quarter (v up)
    t = s.bake_texels(16, 16, order=2, type="unshadowed", units="geometric", gutter=2)
    texels, coverage = t
    assert isinstance(t, prt.TexelTransport)
    assert texels.shape == (16, 16, 1, 9) and texels.dtype == np.float32
    assert coverage.shape == (16, 16)
    # v up: the chart is rows 8..15 (the image's bottom half), columns 0..7.
    assert (coverage[8:, :8] == 1).all()
    assert (coverage[6:8, :10] == 0.5).all() and (coverage[8:, 8:10] == 0.5).all()  # the 2-texel gutter
    assert (coverage[:6] == 0).all() and (coverage[:, 10:] == 0).all()
    # Unshadowed: the closed form A_l Y_lm(+z) at every baked texel, and the gutter copies it.
    y = prt.sh_eval(2, (0, 0, 1))
    a = np.array([np.pi] + [2 * np.pi / 3] * 3 + [np.pi / 4] * 5)
    np.testing.assert_allclose(texels[coverage > 0][:, 0, :], np.broadcast_to(a * y, (int((coverage > 0).sum()), 9)),
                               atol=3e-7)  # float rounding of values ~1
    assert (texels[coverage == 0] == 0).all()


def test_bake_texels_shadowed_sees_the_occluder_and_writes_an_exr(tmp_path):
    ctx = prt.Context()
    s = floor(ctx)
    t = s.bake_texels(32, 32, order=2, samples=256, sampler="hemisphere")
    texels, coverage = t
    assert (coverage == 1).all()
    l00 = texels[:, :, 0, 0]
    # Under the occluder (texels 10..21 in x and y: x, y in 0.3..0.7) less light than at the corners.
    assert l00[16, 16] < 0.9 * l00[1, 1]  # the occluder takes ~20% of the cosine-weighted sky at the centre
    path = tmp_path / "t.exr"
    t.write_exr(str(path), ctx)
    data = open(path, "rb").read()
    assert data[:4] == b"\x76\x2f\x31\x01"  # the OpenEXR magic
    for name in (b"prt.order", b"prt.units", b"radiance", b"shadowed", b"coverage", b"T8"):
        assert name in data
    back = prt.Transport.read_exr(ctx, str(path))  # prt_transport_read_exr: the same bits
    assert isinstance(back, prt.TexelTransport) and (back.width, back.height) == (32, 32)
    assert back.texels.tobytes() == texels.tobytes() and back.coverage.tobytes() == coverage.tobytes()
    with pytest.raises(prt.Error) as e:
        s.bake(order=2, samples=16).write_exr(str(tmp_path / "v.exr"))
    assert e.value.status_name == "PRT_ERROR_INVALID_ARGUMENT"
    assert not os.path.exists(tmp_path / "v.exr")


def test_overlapping_charts_warn_and_bad_arguments_raise():
    ctx = prt.Context()
    s = floor(ctx, overlap=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s.bake_texels(8, 8, order=1, type="unshadowed")
    assert any("64 texels have their centre in two or more triangles" in str(w.message) for w in caught)
    with pytest.raises(ValueError, match="width"):
        s.bake_texels(0, 8)
    with pytest.raises(ValueError, match="uv"):
        s.bake_texels(8, 8, uv=2)
    with pytest.raises(prt.Error, match="no mesh of the scene has UV set 1"):
        s.bake_texels(8, 8, uv=1, type="unshadowed")


def test_a_gltf_texcoord_is_the_uv_set(tmp_path):
    """A .gltf with TEXCOORD_0 (written here by the spec: v down, its origin the image's top
    left): prt flips it to v up, so the chart lands where the UVs put it in the image's rows."""
    import base64
    import json
    import struct
    ctx = prt.Context()
    p = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]
    uv = [0, 0, 0.5, 0, 0.5, 0.5, 0, 0.5]  # glTF v down: the image's top-left quarter
    idx = [0, 1, 2, 0, 2, 3]
    blob = struct.pack("<12f", *p) + struct.pack("<8f", *uv) + struct.pack("<6H", *idx)
    doc = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                        {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    }
    path = tmp_path / "floor.gltf"
    path.write_text(json.dumps(doc))
    s = prt.Scene(ctx)
    s.load_mesh(str(path))
    s.commit()
    _, coverage = s.bake_texels(8, 8, type="unshadowed", gutter=0)
    assert (coverage[:4, :4] == 1).all()  # the image's top-left quarter: rows 0..3
    assert coverage.sum() == 16


def test_texels_under_a_box_are_counted_and_dropped():
    """A closed box standing on the floor (sides at 8.3 and 15.6 texels of a 32 x 32 atlas each
    way): its ring of 28 texels moves out, the 6 x 6 inside it are dropped (coverage 0 without a
    gutter), as stats say (docs/conventions.md section 6)."""
    ctx = prt.Context()
    s = prt.Scene(ctx)
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    s.add_mesh(p, [[0, 1, 2], [0, 2, 3]], normals=np.tile([0, 0, 1], (4, 1)), uv=p[:, :2])
    x0, x1, y0, y1 = 8.3 / 32, 15.6 / 32, 8.3 / 32, 15.6 / 32
    corners, faces, normals = [], [], []
    for axis in range(3):
        for side in (0, 1):
            lo3, hi3 = np.array([x0, y0, 0.0]), np.array([x1, y1, 0.25])
            u, v = (axis + 1) % 3, (axis + 2) % 3
            c = np.where(side, hi3, lo3)
            quad = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                q = c.copy()
                q[u], q[v] = (lo3[u], hi3[u])[a], (lo3[v], hi3[v])[b]
                quad.append(q)
            nrm = np.zeros(3)
            nrm[axis] = 1 if side else -1
            base = len(corners)
            corners += quad
            normals += [nrm] * 4
            tri = [[0, 1, 2], [0, 2, 3]]
            if np.dot(np.cross(quad[1] - quad[0], quad[2] - quad[0]), nrm) < 0:
                tri = [[0, 2, 1], [0, 3, 2]]
            faces += [[base + i for i in t] for t in tri]
    s.add_mesh(np.array(corners, np.float32), np.array(faces, np.uint32), normals=np.array(normals, np.float32))
    s.commit()
    t = s.bake_texels(32, 32, order=2, type="shadowed", samples=64, gutter=0)
    assert t.stats["texels_moved"] == 28
    assert t.stats["texels_invalid"] == 36
    assert t.stats["seams"] == 0  # one chart: no seam to stitch
    _, coverage = t
    # Rows 16..23 (y = 8.3/32 .. 15.6/32, v up) and columns 8..15 are under the box: the 6 x 6
    # inside the ring are empty.
    assert (coverage[17:23, 9:15] == 0).all()
    assert (coverage[16:24, 8:16] == 1).sum() == 28


def test_a_texel_bake_in_a_gltf_names_its_light_map(tmp_path):
    """TexelTransport.write_gltf_texels: TEXCOORD_0, a diffuse material, extras.prt.texels."""
    import json
    ctx = prt.Context()
    s = floor(ctx)
    t = s.bake_texels(8, 8, order=1, type="unshadowed")
    t.write_gltf_texels(tmp_path / "f.gltf", s, "transport_texels.exr")
    j = json.loads((tmp_path / "f.gltf").read_text())
    p = j["meshes"][0]["primitives"][0]
    assert "TEXCOORD_0" in p["attributes"] and not any(a.startswith("_PRT_T") for a in p["attributes"])
    assert j["materials"][p["material"]]["pbrMetallicRoughness"]["metallicFactor"] == 0
    tx = p["extras"]["prt"]["texels"]
    assert (tx["image"], tx["width"], tx["height"], tx["uv_set"]) == ("transport_texels.exr", 8, 8, 0)


def test_the_demo_scene_bakes_the_same_bytes_on_one_thread_or_two():
    """The demo's texel scene (a box standing on the floor: texels moved and dropped; a UV
    sphere: its seams stitched) at 96 x 96: the same texels, coverage and counts on 1 or 2
    threads."""
    mesh = os.path.join(os.path.dirname(__file__), "..", "..", "data", "scenes", "texels", "texels.obj")
    out = []
    for threads in (1, 2):
        ctx = prt.Context(threads=threads)
        s = prt.Scene(ctx)
        s.load_mesh(mesh)
        s.commit()
        t = s.bake_texels(96, 96, order=2, type="shadowed", samples=32)
        texels, coverage = t
        st = t.stats
        assert st["texels_moved"] > 0 and st["texels_invalid"] > 0 and st["seams"] > 0
        out.append((np.array(texels).tobytes(), np.array(coverage).tobytes(), st["texels_moved"],
                    st["texels_invalid"], st["seams"], st["seam_jump_after"]))
    assert out[0] == out[1]


def _textured_floor_trimesh(trimesh):
    """The floor of floor() as a trimesh.Trimesh with TextureVisuals (uv = (x, y)), no material."""
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float64)
    return trimesh.Trimesh(p, [[0, 1, 2], [0, 2, 3]], process=False,
                           visual=trimesh.visual.TextureVisuals(uv=p[:, :2]))


def test_a_trimesh_with_uvs_bakes_texels_as_add_mesh_uv(ctx):
    # Issue 27, item 2. Before: add_trimesh dropped TextureVisuals.uv, and the texel bake failed
    # with "no mesh of the scene has UV set 0".
    trimesh = pytest.importorskip("trimesh", reason="trimesh is optional (pip install trimesh)")
    mesh = _textured_floor_trimesh(trimesh)
    scene = prt.Scene.from_trimesh(ctx, mesh, albedo=1.0)
    reference = prt.Scene(ctx)
    reference.add_mesh(mesh.vertices, mesh.faces, albedo=1.0, uv=mesh.visual.uv)
    reference.commit()
    got = scene.bake_texels(8, 8, type="unshadowed")
    want = reference.bake_texels(8, 8, type="unshadowed")
    assert got.texels.tobytes() == want.texels.tobytes() and got.coverage.tobytes() == want.coverage.tobytes()
    assert (got.coverage == 1).sum() > 0


def test_a_trimesh_scene_with_a_texture_and_a_transform_needs_no_dump(ctx, monkeypatch):
    # Issue 27, item 2: Scene.dump() copies each geometry, and copying a textured material needs
    # PIL (and other trimesh calls scipy), which `pip install trimesh` does not bring: a
    # from_trimesh of such a trimesh.Scene failed inside trimesh. The binding places the
    # geometries itself, as trimesh's apply_transform would (a reflection reverses the winding).
    trimesh = pytest.importorskip("trimesh", reason="trimesh is optional (pip install trimesh)")
    mesh = _textured_floor_trimesh(trimesh)
    shift = np.diag([-1.0, 1, 1, 1])
    shift[:3, 3] = (3, 0, 0)
    tscene = trimesh.Scene()
    tscene.add_geometry(mesh, transform=shift)
    monkeypatch.setattr(type(tscene), "dump", lambda *a, **k: pytest.fail("Scene.dump() was called"))
    scene = prt.Scene.from_trimesh(ctx, tscene, albedo=1.0)
    d = scene.data
    np.testing.assert_array_equal(d.positions, trimesh.transformations.transform_points(mesh.vertices, shift).astype(np.float32))
    np.testing.assert_array_equal(d.corners, np.fliplr(mesh.faces))  # the winding of a reflection, reversed
    np.testing.assert_allclose(d.normals, np.tile([0, 0, 1], (4, 1)), atol=1e-7)  # still facing up
    texels, coverage = scene.bake_texels(8, 8, type="unshadowed")
    assert (coverage == 1).sum() > 0


def test_uv_set_1_on_an_obj_does_not_tie_obj_to_set_1(bunny):
    # Issue 27, item 3. Before: "no mesh of the scene has UV set 1 (OBJ vt, glTF TEXCOORD_1, ...)".
    with pytest.raises(prt.Error, match=r"UV set 1 \(glTF TEXCOORD_1; OBJ files and add_mesh\(uv=\) have set 0 only\)"):
        bunny.bake_texels(8, 8, uv=1, samples=4)
