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
