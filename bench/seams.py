"""The largest jump across every UV seam of a texel bake, before and after the stitch (issue 28 §2).

Two scenes: the demo's texel scene (data/scenes/texels/texels.obj, whose sphere has a seam), and a
UV sphere written as glTF (a longitude/latitude sphere whose seam column is duplicated with u = 0
and u = 1, as UV spheres are; generated here as glTF 2.0 with an embedded buffer, so that it goes
through prt's glTF loader; no public asset is reachable from the build machines) beside a wall whose shadow crosses the seam. The jump is the
library's own measure (prt_bake_stats.seam_jump_before / _after: the largest difference of the two
sides' bilinear T0 along a seam, docs/conventions.md section 6), with T0's mean for scale.

Usage: PYTHONPATH=bindings/python python3 bench/seams.py [SIZE] [SAMPLES]
"""
import math
import os
import sys
import tempfile

import numpy as np

import prt


def uv_sphere(rings=24, segs=48):
    p, uv, tris = [], [], []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segs + 1):  # column segs repeats column 0 with u = 1: the seam
            ph = 2 * math.pi * j / segs
            p.append((math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)))
            uv.append((0.01 + 0.98 * j / segs, 0.01 + 0.98 * i / rings))
    w = segs + 1
    for i in range(rings):
        for j in range(segs):
            a, b, c, d = i * w + j, (i + 1) * w + j, (i + 1) * w + j + 1, i * w + j + 1
            if i > 0:
                tris.append((a, d, c))
            if i < rings - 1:
                tris.append((a, c, b))
    return np.array(p, np.float32), np.array(uv, np.float32), np.array(tris, np.int64)


def write_gltf(path):
    """The sphere and the wall as a glTF 2.0 file (one buffer, embedded as a data URI)."""
    import base64
    import json
    p, uv, tris = uv_sphere()
    wall_p = np.array([[1.3, -1.5, -1.5], [1.3, 1.5, -1.5], [1.3, 1.5, 1.5], [1.3, -1.5, 1.5]], np.float32)
    wall_t = np.array([[0, 2, 1], [0, 3, 2]], np.uint32)
    blobs, views, accessors = [], [], []

    def add(array, kind, target):
        data = np.ascontiguousarray(array).tobytes()
        offset = sum(len(b) for b in blobs)
        blobs.append(data + b"\0" * (-len(data) % 4))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data), "target": target})
        acc = {"bufferView": len(views) - 1, "count": int(array.shape[0]),
               "componentType": 5126 if array.dtype == np.float32 else 5125, "type": kind}
        if kind == "VEC3" and array.dtype == np.float32:
            acc["min"], acc["max"] = array.min(0).tolist(), array.max(0).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    sphere = {"attributes": {"POSITION": add(p, "VEC3", 34962), "NORMAL": add(p, "VEC3", 34962),
                             "TEXCOORD_0": add(uv, "VEC2", 34962)},
              "indices": add(tris.astype(np.uint32).reshape(-1), "SCALAR", 34963)}
    wall = {"attributes": {"POSITION": add(wall_p, "VEC3", 34962)}, "indices": add(wall_t.reshape(-1), "SCALAR", 34963)}
    buf = b"".join(blobs)
    doc = {"asset": {"version": "2.0", "generator": "prt bench/seams.py"}, "scene": 0,
           "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"mesh": 1}],
           "meshes": [{"primitives": [sphere]}, {"primitives": [wall]}],
           "buffers": [{"byteLength": len(buf), "uri": "data:application/octet-stream;base64," +
                        base64.b64encode(buf).decode()}],
           "bufferViews": views, "accessors": accessors}
    with open(path, "w") as f:
        json.dump(doc, f)


def row(ctx, label, path, size, samples):
    s = prt.Scene(ctx)
    s.load_mesh(path)
    s.commit()
    t = s.bake_texels(size, size, uv=0, type="shadowed", samples=samples, seed=1)
    st = t.stats
    texels, coverage = t
    t0 = float(np.mean(texels[..., 0][coverage == 1]))
    print("| %s | %d² | %d | %d | %.2e | %.2e | %.3f |" % (label, size, samples, st["seams"], st["seam_jump_before"],
                                                         st["seam_jump_after"], t0))


def main():
    size = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    samples = int(sys.argv[2]) if len(sys.argv) > 2 else 256
    ctx = prt.Context()
    print("# bench/seams.py: prt %s, the largest T0 jump across a texel bake's UV seams, before and after the "
          "stitch (shadowed, order 2, seed 1)\n" % prt.version())
    print("| scene | atlas | samples | seams | largest jump before | after | mean T0 |")
    print("|---|---|---|---|---|---|---|")
    row(ctx, "demo texel scene (texels.obj)", "data/scenes/texels/texels.obj", size, samples)
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "uv_sphere.gltf")
        write_gltf(path)
        row(ctx, "glTF UV sphere beside a wall (generated)", path, size, samples)


if __name__ == "__main__":
    main()
