#!/usr/bin/env python3
# Writes the hand-made malformed glTF files of tests/data/malformed/ (their MANIFEST.tsv rows say
# what loading each must give): python3 tests/data/gltf/make_malformed.py. Each is one triangle
# with an embedded (data-URI) buffer, broken in one place. glb_meshopt_compression.glb is not
# made here: it is gltfpack's (README.md next to this file).
import base64
import copy
import json
import os
import struct

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "malformed")


def triangle(positions=(0, 0, 0, 1, 0, 0, 0, 1, 0), indices=(0, 1, 2)):
    pos = struct.pack("<9f", *positions)
    idx = struct.pack("<3H", *indices) + b"\0\0"
    data = pos + idx
    return {
        "asset": {"version": "2.0", "generator": "prt tests/data/gltf/make_malformed.py"},
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }


def write(name, g):
    with open(os.path.join(out, name), "w") as f:
        json.dump(g, f)


g = triangle(); g["accessors"][0]["bufferView"] = 7
write("gltf_bad_buffer_view.gltf", g)
g = triangle(); g["accessors"][0]["count"] = 30
write("gltf_accessor_past_view.gltf", g)
write("gltf_index_out_of_range.gltf", triangle(indices=(0, 1, 5)))
g = triangle(); g["buffers"][0]["uri"] = "missing.bin"
write("gltf_missing_buffer.gltf", g)
g = triangle(); g["extensionsUsed"] = g["extensionsRequired"] = ["KHR_draco_mesh_compression"]
write("gltf_required_draco.gltf", g)
g = triangle(); g["meshes"][0]["primitives"][0]["mode"] = 0
write("gltf_points_only.gltf", g)
with open(os.path.join(out, "gltf_bad_json.gltf"), "w") as f:
    f.write(json.dumps(triangle())[:200])
write("gltf_nan_position.gltf", triangle(positions=(0, 0, 0, float("nan"), 0, 0, 0, 1, 0)))
g = triangle()
g["images"] = [{"uri": "missing.png"}]
g["textures"] = [{"source": 0}]
g["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
g["meshes"][0]["primitives"][0]["material"] = 0
write("gltf_missing_texture.gltf", g)
g = triangle()
# A sparse POSITION whose one substitution names element 9 of 3 (indices: the index view's
# first ushort is 0, so point the sparse indices at a view holding 9: reuse bytes of a new buffer).
sp = struct.pack("<H", 9) + b"\0\0" + struct.pack("<3f", 1, 1, 0)
g["buffers"].append({"byteLength": len(sp),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(sp).decode()})
g["bufferViews"] += [{"buffer": 1, "byteOffset": 0, "byteLength": 2},
                     {"buffer": 1, "byteOffset": 4, "byteLength": 12}]
g["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": 2, "componentType": 5123},
                               "values": {"bufferView": 3}}
write("gltf_bad_sparse_index.gltf", g)
g = triangle(); g["nodes"][0]["children"] = [0]
write("gltf_node_cycle.gltf", g)

# External references that leave the asset's folder (docs/reliability.md, "Asset references"):
# each must be refused before a byte is read, with an error naming the URI. The traversal's
# byteLength is that of a typical /etc/passwd; it does not matter, since nothing is read.
up = "../" * 16  # more than any checkout is deep: the walk ends at /
g = triangle(); g["buffers"][0] = {"byteLength": 1221, "uri": up + "etc/passwd"}
write("gltf_uri_traversal.gltf", g)
g = triangle(); g["buffers"][0] = {"byteLength": 1221, "uri": "%2e%2e/" * 16 + "etc/passwd"}
write("gltf_uri_percent_traversal.gltf", g)
g = triangle(); g["buffers"][0] = {"byteLength": 1221, "uri": "/etc/passwd"}
write("gltf_uri_absolute.gltf", g)
g = triangle(); g["buffers"][0] = {"byteLength": 1221, "uri": "file:///etc/passwd"}
write("gltf_uri_file_scheme.gltf", g)
g = triangle(); g["buffers"][0] = {"byteLength": 44, "uri": "http://example.com/triangle.bin"}
write("gltf_uri_http.gltf", g)
g = triangle()
g["images"] = [{"uri": up + "etc/passwd"}]
g["textures"] = [{"source": 0}]
g["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
g["meshes"][0]["primitives"][0]["material"] = 0
write("gltf_image_traversal.gltf", g)
# The same in a .glb: an external buffer named by the JSON chunk, no BIN chunk.
g = triangle(); g["buffers"][0] = {"byteLength": 1221, "uri": up + "etc/passwd"}
js = json.dumps(g).encode()
js += b" " * (-len(js) % 4)
with open(os.path.join(out, "glb_uri_traversal.glb"), "wb") as f:
    f.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js)) + struct.pack("<I4s", len(js), b"JSON") + js)
