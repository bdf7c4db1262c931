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
