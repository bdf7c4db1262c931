"""Albedo into scenes: add_mesh takes a grey value, (r, g, b) or one row per vertex, as bake
does; add_trimesh reads trimesh's colours (vertex, face and material) as load_mesh reads the
file's (8-bit values / 255, OBJ Kd linear)."""
import os
import types

import numpy as np
import pytest

import prt

from conftest import REPO

CORNELL = os.path.join(REPO, "data", "scenes", "cornell", "cornell_box_tess.obj")


def quad():
    """Two triangles of a unit square in z = 0, facing +z, sharing the diagonal 0-2."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    return positions, np.array([[0, 1, 2], [0, 2, 3]], np.uint32)


def test_add_mesh_broadcasts_grey_and_rgb_albedo(ctx):
    for albedo, row in ((0.5, [0.5] * 3), ([0.25, 0.5, 0.75], [0.25, 0.5, 0.75]), ((1, 0, 0), [1, 0, 0])):
        scene = prt.Scene(ctx)
        scene.add_mesh(*quad(), albedo=albedo)
        d = scene.data
        assert d.has_albedo.all()
        assert np.array_equal(d.albedo, np.tile(np.float32(row), (4, 1))), albedo
    for bad in ([0.5, 0.5], np.ones((3, 3)), np.ones((4, 2))):
        with pytest.raises(ValueError, match="albedo"):
            prt.Scene(ctx).add_mesh(*quad(), albedo=bad)


def fake_trimesh(visual, positions=None, faces=None):
    p, f = quad()
    return types.SimpleNamespace(vertices=p if positions is None else positions,
                                 faces=f if faces is None else faces, vertex_normals=None, visual=visual)


def test_trimesh_vertex_colours_are_albedo(ctx):
    rgba = np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 128], [51, 102, 153, 0]], np.uint8)
    scene = prt.Scene(ctx)
    scene.add_trimesh(fake_trimesh(types.SimpleNamespace(kind="vertex", vertex_colors=rgba)))
    d = scene.data
    assert d.has_albedo.all()
    assert np.array_equal(d.albedo, rgba[:, :3] / np.float32(255))  # linear, as load_mesh's PLY colours
    # albedo= overrides what the mesh has.
    over = prt.Scene(ctx)
    over.add_trimesh(fake_trimesh(types.SimpleNamespace(kind="vertex", vertex_colors=rgba)), albedo=0.5)
    assert np.array_equal(over.data.albedo, np.full((4, 3), 0.5, np.float32))


def test_trimesh_face_colours_split_the_vertices_they_disagree_on(ctx):
    faces = np.array([[255, 0, 0, 255], [0, 0, 255, 255]], np.uint8)
    scene = prt.Scene(ctx)
    scene.add_trimesh(fake_trimesh(types.SimpleNamespace(kind="face", face_colors=faces)))
    d = scene.data
    # Vertices 0 and 2 are on both faces: each gets a copy per colour (6 vertices), the others keep one.
    assert scene.vertex_count == 6 and d.has_albedo.all()
    for t, colour in zip(d.corners, faces[:, :3] / np.float32(255)):
        assert np.array_equal(d.albedo[t], np.tile(colour, (3, 1)))
    assert np.array_equal(d.positions[d.corners], quad()[0][quad()[1]])
    np.testing.assert_allclose(d.normals, np.tile([0, 0, 1], (6, 1)), atol=1e-7)
    # One colour per vertex: nothing to split.
    same = prt.Scene(ctx)
    same.add_trimesh(fake_trimesh(types.SimpleNamespace(kind="face", face_colors=faces[[0, 0]])))
    assert same.vertex_count == 4 and np.array_equal(same.data.albedo, np.tile([1, 0, 0], (4, 1)).astype(np.float32))


def test_trimesh_material_colour_is_albedo(ctx):
    material = types.SimpleNamespace(main_color=np.array([128, 64, 255, 255], np.uint8), image=None)
    scene = prt.Scene(ctx)
    scene.add_trimesh(fake_trimesh(types.SimpleNamespace(kind="texture", material=material)))
    assert np.array_equal(scene.data.albedo, np.tile(np.float32([128, 64, 255]) / 255, (4, 1)))
    # No colour (trimesh's kind None: the mesh defines none) leaves the vertices without albedo.
    plain = prt.Scene(ctx)
    plain.add_trimesh(fake_trimesh(types.SimpleNamespace(kind=None)))
    assert not plain.data.has_albedo.any()


def test_real_trimesh_colours(ctx):
    trimesh = pytest.importorskip("trimesh", reason="trimesh is optional (pip install trimesh)")
    box = trimesh.creation.box()
    box.visual.vertex_colors = [255, 128, 0, 255]
    scene = prt.Scene(ctx)
    scene.add_trimesh(box)
    assert np.array_equal(scene.data.albedo, np.tile(np.float32([255, 128, 0]) / 255, (len(box.vertices), 1)))
    box = trimesh.creation.box()
    box.visual.face_colors = np.repeat(np.eye(3, 4, dtype=np.uint8) * 255 + [0, 0, 0, 255], 4, axis=0)
    scene = prt.Scene(ctx)
    scene.add_trimesh(box)
    d = scene.data
    assert d.has_albedo.all()
    np.testing.assert_array_equal(d.albedo[d.corners[:, 0]], box.visual.face_colors[:, :3] / np.float32(255))


def test_the_cornell_box_through_trimesh_has_its_kd(ctx):
    trimesh = pytest.importorskip("trimesh", reason="trimesh is optional (pip install trimesh)")
    through = prt.Scene(ctx)
    through.add_trimesh(trimesh.load(CORNELL))
    loaded = prt.Scene(ctx)
    loaded.load_mesh(CORNELL)
    a, b = through.data, loaded.data
    assert a.has_albedo.all() and b.has_albedo.all()
    assert through.vertex_count == loaded.vertex_count
    # trimesh merges and regroups by material, so compare (position, albedo) rows as sets.
    rows = [np.unique(np.hstack([d.positions, d.albedo]), axis=0) for d in (a, b)]
    assert np.array_equal(rows[0], rows[1])
    assert {tuple(r) for r in np.unique(a.albedo, axis=0)} == {(1, 1, 1), (1, 0, 0), (0, 1, 0)}


def _coloured_sphere(trimesh):
    mesh = trimesh.creation.icosphere(subdivisions=2)
    # Positions in 1/64ths: exact in float32 and in the OBJ's 8 decimals, so that the two files
    # hold the same positions and differ only in how they write the colours.
    mesh.vertices = np.round(mesh.vertices * 128) / 64
    mesh.visual.vertex_colors = np.random.RandomState(7).randint(0, 256, (len(mesh.vertices), 4)).astype(np.uint8)
    return mesh


def test_obj_vertex_colours_are_albedo_as_the_same_mesh_through_ply(ctx, tmp_path):
    # Issue 27, item 1. Before: trimesh's `v x y z r g b` lines were read for their positions
    # only: has_albedo False, one channel, no warning. Now the colour is the albedo, and a
    # trimesh-written OBJ bakes the bytes of the same mesh written as PLY (8-bit colours).
    trimesh = pytest.importorskip("trimesh", reason="trimesh is optional (pip install trimesh)")
    mesh = _coloured_sphere(trimesh)
    obj, ply = str(tmp_path / "sphere.obj"), str(tmp_path / "sphere.ply")
    mesh.export(obj, include_normals=False)
    mesh.export(ply)
    assert " ".join(open(obj).read().split("\nv ")[1].split()[:6]).count(".") == 6  # x y z r g b
    bakes = []
    for path in (obj, ply):
        scene = prt.Scene(ctx)
        scene.load_mesh(path)
        scene.commit()
        assert scene.warnings == [] and scene.data.has_albedo.all()
        bakes.append(scene.bake(order=2, type="interreflected", bounces=1, samples=32, seed=3))
    assert bakes[0].channels == 3
    np.testing.assert_array_equal(prt.Scene(ctx).data.albedo, np.zeros((0, 3), np.float32))
    assert bakes[0].data.tobytes() == bakes[1].data.tobytes()
    assert bakes[0].std_error.tobytes() == bakes[1].std_error.tobytes()


def test_obj_vertex_colours_times_kd_and_their_warnings(ctx, tmp_path):
    # The rules of docs/conventions.md section 5: colour x Kd, 1 where a line has none (a
    # warning), values outside [0, 1] clamped (a warning naming the line), other counts of
    # numbers after x y z read as x y z only (a warning), a colour that is not a number an error.
    (tmp_path / "m.mtl").write_text("newmtl half\nKd 0.5 0.5 0.5\n")
    (tmp_path / "a.obj").write_text(
        "mtllib m.mtl\nv 0 0 0 1 0.5 0.25\nv 1 0 0 2 1 1\nv 1 1 0\nv 0 1 0 0.2 0.2 0.2 0.2\n"
        "usemtl half\nf 1 2 3\nf 1 3 4\n")
    scene = prt.Scene(ctx)
    scene.load_mesh(str(tmp_path / "a.obj"))
    d = scene.data
    np.testing.assert_array_equal(d.albedo[:4], np.float32([[0.5, 0.25, 0.125], [0.5, 0.5, 0.5], [0.5] * 3, [0.5] * 3]))
    text = "\n".join(scene.warnings)
    assert "a.obj: line 3: 1 vertex colour values outside [0, 1] clamped" in text
    assert "line 5: 1 `v` lines have 7 numbers: only x y z read" in text
    assert "2 of 4 `v` lines have no colour: albedo 1 for them (times their face's Kd)" in text
    (tmp_path / "b.obj").write_text("v 0 0 0 1 red 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(prt.Error, match=r"b\.obj: line 1: vertex 1: colour 'red' is not a number"):
        prt.Scene(ctx).load_mesh(str(tmp_path / "b.obj"))
