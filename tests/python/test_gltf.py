"""glTF through the binding: Scene.load_mesh reads .glb and .gltf as prt_scene_load_mesh does
(lib/mesh/gltf.cpp; the C tests are tests/test_gltf.cpp)."""
import os

import numpy as np

import prt
from conftest import TEST_DATA


def test_load_mesh_reads_a_glb(ctx):
    # gltfpack's quantised bunny (tests/data/gltf/README.md): the OBJ's 2,501 vertices, 4,998
    # triangles, no albedo (no material), no warning.
    scene = prt.Scene(ctx)
    first = scene.load_mesh(os.path.join(TEST_DATA, "gltf", "bunny_5k_gltfpack.glb"))
    assert first == 0
    assert scene.vertex_count == 2501
    assert scene.warnings == []
    d = scene.data
    assert len(d.positions) == 2501 and len(d.triangles) == 4998 and not d.has_albedo.any()
    np.testing.assert_allclose(np.linalg.norm(d.normals, axis=1), 1, atol=1e-6)


def _traversal_layout(tmp_path):
    """tmp/secret.bin (a triangle whose vertex 1 is x = 7) beside tmp/assets/scene.gltf, whose
    buffer is ../secret.bin (docs/reliability.md section 11)."""
    import json
    import struct
    (tmp_path / "secret.bin").write_bytes(struct.pack("<9f4H", 0, 0, 0, 7, 0, 0, 0, 1, 0, 0, 1, 2, 0))
    with open(os.path.join(TEST_DATA, "malformed", "gltf_uri_traversal.gltf")) as f:
        g = json.load(f)
    g["buffers"][0] = {"byteLength": 44, "uri": "../secret.bin"}
    (tmp_path / "assets").mkdir()
    scene = tmp_path / "assets" / "scene.gltf"
    scene.write_text(json.dumps(g))
    return scene


def test_load_mesh_refuses_a_uri_outside_the_folder_and_asset_root_widens_it(ctx, tmp_path):
    scene_path = _traversal_layout(tmp_path)
    scene = prt.Scene(ctx)
    try:
        scene.load_mesh(scene_path)
        raise AssertionError("a buffer outside the asset's folder was read")
    except prt.Error as e:
        assert e.status_name == "PRT_ERROR_BAD_INPUT"
        assert "buffer 0 uri '../secret.bin' resolves outside the asset's folder" in e.message
    assert scene.vertex_count == 0
    assert scene.load_mesh(scene_path, asset_root=tmp_path) == 0  # a path-like root
    assert scene.data.positions[1][0] == 7.0
    other = tmp_path / "other"
    other.mkdir()
    try:
        prt.Scene(ctx).load_mesh(str(scene_path), asset_root=str(other))
        raise AssertionError("a root that is not above the buffer let it load")
    except prt.Error as e:
        assert "resolves outside the asset root" in e.message


def test_homework_bake_takes_asset_root(ctx, tmp_path):
    from conftest import STUDIO
    scene_path = _traversal_layout(tmp_path)
    try:
        prt._homework_api.homework_bake(ctx, order=1, mesh=str(scene_path), env=STUDIO, type="unshadowed",
                          output_dir=str(tmp_path / "out"))
        raise AssertionError("a buffer outside the asset's folder was read")
    except prt.Error as e:
        assert "resolves outside the asset's folder" in e.message
    r = prt._homework_api.homework_bake(ctx, order=1, mesh=str(scene_path), env=STUDIO, type="unshadowed",
                          output_dir=str(tmp_path / "out"), asset_root=str(tmp_path))
    assert r["vertex_count"] == 3
