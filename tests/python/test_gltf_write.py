"""Transport.write_gltf and `prt bake --gltf` (issue 16 section 2), read back by independent
readers: trimesh's glTF loader for the vertex attributes, and the GLB container parsed here
(struct + json) for the primitive's extras."""
import json
import os
import struct
import subprocess

import numpy as np
import pytest

import prt
from conftest import BUNNY, STUDIO, TEST_DATA

# Every test here reads the written asset back with trimesh, an optional dependency: without it
# the module is skipped, not a collection error (pip install "./bindings/python[test]").
trimesh = pytest.importorskip("trimesh", reason="trimesh reads the glTF back (pip install trimesh)")


def glb_json(path):
    """The JSON chunk of a .glb (glTF 2.0 section 4.4)."""
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and length == len(data)
    chunk_length, chunk_type = struct.unpack_from("<II", data, 12)
    assert chunk_type == 0x4E4F534A  # "JSON"
    return json.loads(data[20:20 + chunk_length])


def primitive(path):
    scene = trimesh.load(str(path), process=False)
    (geometry,) = scene.geometry.values()
    return geometry


def test_write_gltf_matches_the_transport_bit_for_bit(tmp_path, ctx):
    scene = prt.Scene(ctx)
    scene.load_mesh(BUNNY)
    scene.commit()
    t = scene.bake(order=2, type="shadowed", samples=64)
    light = ctx.project_file(STUDIO, order=2, window="nonneg")
    path = tmp_path / "bunny.glb"
    t.write_gltf(path, scene, light=light)
    g = primitive(path)
    values = t.data.reshape(t.data.shape[0], -1)  # (vertices, channels * 9): a vertex's row
    assert values.shape[1] == 9
    got = np.concatenate([np.asarray(g.vertex_attributes["_PRT_T%d" % a], np.float32) for a in range(3)], axis=1)
    assert got.shape == (values.shape[0], 12)
    np.testing.assert_array_equal(got[:, :9], values)  # bit for bit: float32 both
    assert not got[:, 9:].any()  # the last attribute's padding
    assert "_PRT_T3" not in g.vertex_attributes
    data = scene.data
    np.testing.assert_array_equal(np.asarray(g.vertices, np.float32), data.positions)
    extras = glb_json(path)["meshes"][0]["primitives"][0]["extras"]["prt"]
    assert extras["order"] == 2 and extras["channels"] == 1 and extras["coefficients_per_channel"] == 9
    assert extras["units"] == "radiance" and extras["type"] == "shadowed" and extras["attributes"] == 3
    np.testing.assert_array_equal(np.array(extras["light"]), light)  # shortest round-trip doubles
    # Same inputs, same bytes.
    t.write_gltf(tmp_path / "again.glb", scene, light=light)
    assert (tmp_path / "again.glb").read_bytes() == path.read_bytes()
    with pytest.raises(TypeError):
        t.write_gltf(tmp_path / "x.glb", "not a scene")
    with pytest.raises(ValueError, match="light"):
        t.write_gltf(tmp_path / "x.glb", scene, light=np.zeros((5, 3)))


def test_prt_bake_gltf_writes_it_with_the_other_outputs(tmp_path):
    # The tool beside the library when PRT_CLI (which ctest sets) is not, as conftest's cli: a bare
    # `pytest tests/python` runs this too.
    cli = os.environ.get("PRT_CLI") or os.path.join(os.path.dirname(os.path.dirname(prt.library_path)), "bin", "prt")
    assert os.access(cli, os.X_OK), "set PRT_CLI to the command-line tool (%s is not there)" % cli
    cornell = os.path.join(TEST_DATA, "meshes", "cornell_box.obj")
    out = tmp_path / "out"
    r = subprocess.run([cli, "bake", "--mesh", cornell, "--env", STUDIO, "--type", "interreflected", "--bounces", "1",
                        "--samples", "64", "-o", str(out), "--gltf", str(out / "cornell.glb"), "--report",
                        str(out / "r.json")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    g = primitive(out / "cornell.glb")
    t = prt.Transport.read(None, str(out / "transport.prtt"))
    values = t.data.reshape(t.data.shape[0], -1)  # 27: R's 9, G's 9, B's 9
    got = np.concatenate([np.asarray(g.vertex_attributes["_PRT_T%d" % a], np.float32) for a in range(7)], axis=1)
    np.testing.assert_array_equal(got[:, :27], values)  # equal to the .prtt bit for bit
    assert "COLOR_0" in glb_json(out / "cornell.glb")["meshes"][0]["primitives"][0]["attributes"]
    light = np.loadtxt(out / "light.txt")
    extras = glb_json(out / "cornell.glb")["meshes"][0]["primitives"][0]["extras"]["prt"]
    np.testing.assert_allclose(np.array(extras["light"]), light, rtol=1e-8)  # light.txt has 9 digits
    assert json.loads((out / "r.json").read_text())["gltf"] == str(out / "cornell.glb")
